import { expect } from '@esm-bundle/chai';
import cubeVert from '../../glsl/smoke.vert';

it('has WebGL2 and draws', () => {
  const c = document.createElement('canvas');
  c.width = c.height = 8;
  const gl = c.getContext('webgl2', { preserveDrawingBuffer: true })!;
  expect(gl, 'webgl2 context').to.not.equal(null);
  gl.clearColor(1, 0, 0, 1);
  gl.clear(gl.COLOR_BUFFER_BIT);
  const px = new Uint8Array(4);
  gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, px);
  expect(Array.from(px)).to.deep.equal([255, 0, 0, 255]);
  expect(cubeVert).to.contain('void main');
  console.log(gl.getParameter(gl.VERSION), gl.getParameter(gl.MAX_3D_TEXTURE_SIZE), gl.getSupportedExtensions()?.join(' '));
});
