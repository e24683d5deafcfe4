// mission.html and plan.html, before plotly makes its WebGL context. Where WebGL is
// drawn in software (no GPU: SwiftShader, as in headless Chromium, or Mesa's llvmpipe),
// the multisampled antialiasing plotly asks for doubles the cost of drawing the scene,
// at every slider step and camera move; the page asks for WebGL contexts without it
// there. With a GPU, where it costs little, nothing changes.
(function () {
  'use strict';
  const probe = document.createElement('canvas').getContext('webgl');
  if (!probe) return;
  const info = probe.getExtension('WEBGL_debug_renderer_info');
  const renderer = String(probe.getParameter(info ? info.UNMASKED_RENDERER_WEBGL : probe.RENDERER));
  const lose = probe.getExtension('WEBGL_lose_context');
  if (lose) lose.loseContext();
  if (!/swiftshader|llvmpipe|softpipe|software/i.test(renderer)) return;
  const getContext = HTMLCanvasElement.prototype.getContext;
  HTMLCanvasElement.prototype.getContext = function (type, attributes) {
    if (/webgl/.test(type) && attributes) {
      attributes = Object.assign({}, attributes, {antialias: false});
    }
    return getContext.call(this, type, attributes);
  };
})();
