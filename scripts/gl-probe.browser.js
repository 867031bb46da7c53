// Loaded by web-test-runner before the render suite (web-test-runner.config.mjs). It holds no tests:
// it only reports which WebGL2 implementation the engine gives, through the bvv-gl-info command
// (scripts/gl-info.mjs), so that `npm test` can print it beside each engine's results.
import { executeServerCommand } from '@web/test-runner-commands';

function probe() {
  const canvas = document.createElement('canvas');
  canvas.width = canvas.height = 8;
  const gl = canvas.getContext('webgl2');
  if (!gl) return { webgl2: false, userAgent: navigator.userAgent };
  const info = gl.getExtension('WEBGL_debug_renderer_info');
  const result = {
    webgl2: true,
    userAgent: navigator.userAgent,
    vendor: gl.getParameter(gl.VENDOR),
    renderer: gl.getParameter(gl.RENDERER),
    version: gl.getParameter(gl.VERSION),
    unmaskedVendor: info ? gl.getParameter(info.UNMASKED_VENDOR_WEBGL) : null,
    unmaskedRenderer: info ? gl.getParameter(info.UNMASKED_RENDERER_WEBGL) : null,
    maxTextureSize: gl.getParameter(gl.MAX_TEXTURE_SIZE),
    max3dTextureSize: gl.getParameter(gl.MAX_3D_TEXTURE_SIZE),
    viewport: [innerWidth, innerHeight, devicePixelRatio],
  };
  gl.getExtension('WEBGL_lose_context')?.loseContext();
  return result;
}

await executeServerCommand('bvv-gl-info', probe());
