// The time of a page: it plays, pauses and scrubs; the plot cursors follow
// it, and drawScene(k) shows frame k (the last at or before the time).
function kinoatlasPlayer(data, drawScene) {
  'use strict';
  const frames = data.frames;
  const t0 = frames.t[0];
  const t1 = frames.t[frames.t.length - 1];
  const root = document.documentElement;
  const byId = (id) => document.getElementById(id);
  const playButton = byId('play');
  const speedSelect = byId('speed');
  const scrub = byId('scrub');
  const timeLabel = byId('time');
  const cursors = data.plots.map((kind) => byId('cursor-' + kind));

  let time = t0;
  let playing = false;
  let lastNow = null;
  let ticks = 0;  // timer ticks while playing (the browser test reads them)

  function frameAt(t) {
    let lo = 0;
    let hi = frames.t.length - 1;
    while (lo < hi) {
      const mid = (lo + hi + 1) >> 1;
      if (frames.t[mid] <= t) lo = mid; else hi = mid - 1;
    }
    return lo;
  }

  function draw() {
    drawScene(frameAt(time));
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
    // From now: the first tick already moves (a loaded headless browser may
    // give the page only a few).
    lastNow = on ? performance.now() : null;
    playButton.textContent = on ? 'Pause' : 'Play';
    if (on && time >= t1) time = t0;
  }

  // A 60 Hz timer rather than requestAnimationFrame: timers also run in a
  // headless browser, where the page is tested.
  function tick() {
    if (!playing) return;
    const now = performance.now();
    time += (now - lastNow) / 1000 * Number(speedSelect.value);
    lastNow = now;
    root.dataset.ticks = String(++ticks);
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
  // What the page loaded besides itself (nothing, when it is self-contained).
  root.dataset.resources = String(performance.getEntriesByType('resource').length);
  root.dataset.ready = '1';
}
