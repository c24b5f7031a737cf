// Moves what the C++ side drew of a planar motion: the mechanism, its link
// shapes and the working mode's loci follow the player's frame.
(function () {
  'use strict';
  const data = JSON.parse(document.getElementById('data').textContent);
  const frames = data.frames;
  const byId = (id) => document.getElementById(id);
  const modeLabel = byId('mode');
  const links = data.sketch.links.map((points, l) => ({ points, el: byId('pose-link-' + l) }));
  const joints = data.sketch.joints.map((point, j) => ({ point, el: byId('pose-joint-' + j) }));
  const loads = data.sketch.loads.map((point, k) => ({ point, el: byId('pose-load-' + k) }));
  const shaped = data.sketch.shaped.map((link) => byId('pose-shapes-' + link));
  const loci = data.mode_labels.map((label, m) => byId('locus-' + m));
  let shownMode = -1;

  function xy(pose, i) { return [pose[2 * i], pose[2 * i + 1]]; }

  function drawScene(k) {
    const pose = frames.poses[k];
    for (const link of links) {
      if (!link.el) continue;
      const points = link.points.length > 2 ? link.points.concat([link.points[0]]) : link.points;
      link.el.setAttribute('points', points.map((i) => xy(pose, i).join(',')).join(' '));
    }
    const frame = frames.shapes[k];
    shaped.forEach((el, i) => {
      if (el) el.setAttribute('transform', 'translate(' + frame[3 * i] + ' ' + frame[3 * i + 1] + ') rotate(' + frame[3 * i + 2] + ')');
    });
    for (const mark of joints.concat(loads)) {
      const [x, y] = xy(pose, mark.point);
      mark.el.setAttribute('cx', x);
      mark.el.setAttribute('cy', y);
    }
    const mode = frames.modes[k];
    if (mode !== shownMode) {
      loci.forEach((el, m) => { if (el) el.setAttribute('display', m === mode ? 'inline' : 'none'); });
      modeLabel.textContent = 'working mode ' + data.mode_labels[mode] +
        ' (its forward singularities in red)';
      shownMode = mode;
    }
  }

  kinoatlasPlayer(data, drawScene);
})();
