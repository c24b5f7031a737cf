// Moves what the C++ side drew: the mechanism, its link shapes, the working
// mode's loci and the plot cursors follow the time, which plays, pauses and scrubs.
(function () {
  'use strict';
  const data = JSON.parse(document.getElementById('data').textContent);
  const frames = data.frames;
  const t0 = frames.t[0];
  const t1 = frames.t[frames.t.length - 1];
  const root = document.documentElement;
  const byId = (id) => document.getElementById(id);
  const playButton = byId('play');
  const speedSelect = byId('speed');
  const scrub = byId('scrub');
  const timeLabel = byId('time');
  const modeLabel = byId('mode');
  const links = data.sketch.links.map((points, l) => ({ points, el: byId('pose-link-' + l) }));
  const joints = data.sketch.joints.map((point, j) => ({ point, el: byId('pose-joint-' + j) }));
  const loads = data.sketch.loads.map((point, k) => ({ point, el: byId('pose-load-' + k) }));
  const shaped = data.sketch.shaped.map((link) => byId('pose-shapes-' + link));
  const cursors = data.plots.map((kind) => byId('cursor-' + kind));
  const loci = data.mode_labels.map((label, m) => byId('locus-' + m));

  let time = t0;
  let playing = false;
  let lastNow = null;
  let shownMode = -1;

  // The last frame at or before t.
  function frameAt(t) {
    let lo = 0;
    let hi = frames.t.length - 1;
    while (lo < hi) {
      const mid = (lo + hi + 1) >> 1;
      if (frames.t[mid] <= t) lo = mid; else hi = mid - 1;
    }
    return lo;
  }

  function xy(pose, i) { return [pose[2 * i], pose[2 * i + 1]]; }

  function draw() {
    const k = frameAt(time);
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
    const c = data.cursor;
    const x = c.left + (time - t0) / Math.max(t1 - t0, 1e-9) * (c.right - c.left);
    for (const cursor of cursors) {
      cursor.setAttribute('x1', x);
      cursor.setAttribute('x2', x);
    }
    timeLabel.textContent = 't = ' + time.toFixed(2) + ' s';
    root.dataset.time = time.toFixed(3);
    if (document.activeElement !== scrub) {
      scrub.value = String(Math.round(1000 * (time - t0) / Math.max(t1 - t0, 1e-9)));
    }
  }

  function setPlaying(on) {
    playing = on;
    lastNow = null;
    playButton.textContent = on ? 'Pause' : 'Play';
    if (on && time >= t1) time = t0;
  }

  // A 60 Hz timer rather than requestAnimationFrame: timers also run in a
  // headless browser, where the page is tested.
  function tick() {
    if (!playing) return;
    const now = performance.now();
    if (lastNow !== null) time += (now - lastNow) / 1000 * Number(speedSelect.value);
    lastNow = now;
    if (time >= t1) time = t0 + (time - t1);  // loop
    draw();
  }

  playButton.addEventListener('click', () => setPlaying(!playing));
  scrub.addEventListener('input', () => {
    time = t0 + (t1 - t0) * Number(scrub.value) / 1000;
    draw();
  });
  // page.html#t=2.5 opens at that time, page.html#play plays at once.
  const at = /^#t=([0-9.]+)$/.exec(location.hash);
  if (at) time = Math.min(Math.max(Number(at[1]), t0), t1);
  draw();
  setInterval(tick, 1000 / 60);
  if (location.hash === '#play') setPlaying(true);
  root.dataset.ready = '1';
})();
