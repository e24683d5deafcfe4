// The time bar of mission.html: play / pause, a slider and the time. A step moves every
// AUV marker and obstacle sphere to one frame's positions.
//
// A step redraws only what moves. plotly animates a 3-D scene by redrawing the whole
// figure (Plotly.animate with redraw, Plotly.restyle and Plotly.react alike: every
// trace's defaults, the seabed's mesh sent to WebGL again, the legend, the colour bar).
// Here a step updates the moving traces' WebGL objects in plotly's scene in place and
// draws the scene once. gd.data and gd._fullData get the same values, so what plotly
// draws at its next full redraw (a legend click, the currents menu, a resize) and what
// hover shows are that frame's too; a trace hidden from the legend has no WebGL object
// and gets its values only.
//
// plotly.io.to_html runs this after Plotly.newPlot, with the plot's div id filled in (and
// time_controls the JSON element's). The frames come from that element: {frames: [{name,
// traces, data}], label}. gd.auvfleet = {show(k), play(), pause(), frame, frames} serves
// scripts and tests.
(function (gd, steps) {
  'use strict';
  const frames = steps.frames;
  const last = frames.length - 1;
  // While playing, a frame every PLAY_MS at most (as plotly's play button did).
  const PLAY_MS = 60;
  let current = 0;
  let timer = null;

  function button(text) {
    const b = document.createElement('button');
    b.type = 'button';
    b.textContent = text;
    b.style.cssText = 'font: inherit; padding: 3px 10px; cursor: pointer';
    return b;
  }

  const bar = document.createElement('div');
  bar.className = 'auvfleet-time';
  bar.style.cssText = 'position: fixed; left: 0; right: 0; bottom: 0; height: 44px; ' +
    'display: flex; align-items: center; gap: 8px; padding: 0 12px; z-index: 1001; ' +
    'background: rgba(255, 255, 255, 0.92); font: 14px sans-serif; color: #222';
  const playButton = button('\u25B6 play');
  const pauseButton = button('\u275A\u275A pause');
  const slider = document.createElement('input');
  slider.type = 'range';
  slider.min = '0';
  slider.max = String(last);
  slider.step = '1';
  slider.value = '0';
  slider.setAttribute('aria-label', 'mission time');
  slider.style.cssText = 'flex: 1; min-width: 100px';
  const time = document.createElement('span');
  time.style.cssText = 'min-width: 16em; white-space: nowrap';
  time.textContent = 't = ' + frames[0].name + steps.label;
  bar.append(playButton, pauseButton, slider, time);
  document.body.appendChild(bar);

  function show(k) {
    const frame = frames[k];
    const scene = gd._fullLayout.scene._scene;
    frame.traces.forEach(function (index, j) {
      const values = frame.data[j];
      Object.assign(gd.data[index], values);
      const full = gd._fullData[index];
      Object.assign(full, values);
      const object = scene.traces[full.uid];
      if (object) object.update(full);
    });
    scene.glplot.redraw();
    current = k;
    slider.value = String(k);
    time.textContent = 't = ' + frame.name + steps.label;
    gd.dispatchEvent(new CustomEvent('auvfleet-step', {detail: {frame: k}}));
  }

  function play() {
    if (timer !== null) return;
    if (current === last) show(0);
    const tick = function () {
      if (current >= last) {
        timer = null;
        return;
      }
      const start = performance.now();
      show(current + 1);
      timer = setTimeout(tick, Math.max(0, PLAY_MS - (performance.now() - start)));
    };
    timer = setTimeout(tick, PLAY_MS);
  }

  function pause() {
    clearTimeout(timer);
    timer = null;
  }

  playButton.addEventListener('click', play);
  pauseButton.addEventListener('click', pause);
  slider.addEventListener('input', function () {
    pause();
    show(Number(slider.value));
  });

  gd.auvfleet = {
    show: show,
    play: play,
    pause: pause,
    frames: frames,
    get frame() {
      return current;
    },
  };
})(
  document.getElementById('{plot_id}'),
  JSON.parse(document.getElementById('{steps_id}').textContent)
);
