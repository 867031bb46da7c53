import * as twgl from 'twgl.js';
import { mat4 } from 'gl-matrix';
import type { GL } from './capabilities.js';
import type { GpuResourceRegistry } from './gpu-resources.js';
import type { RenderTarget } from './render-targets.js';
import { disableAttributes, trackedBufferInfo, trackedProgram, type ShaderPair } from './twgl-tracking.js';

/** The unit cube's 8 corners and 12 triangles, wound counter-clockwise seen from outside. */
const CUBE_CORNERS = [0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0, 0, 0, 1, 1, 0, 1, 0, 1, 1, 1, 1, 1];
const CUBE_TRIANGLES = [
  0, 2, 1, 1, 2, 3, // z = 0
  4, 5, 6, 5, 7, 6, // z = 1
  0, 1, 4, 1, 5, 4, // y = 0
  2, 6, 3, 3, 6, 7, // y = 1
  0, 4, 2, 2, 4, 6, // x = 0
  1, 3, 5, 3, 7, 5, // x = 1
];

/** Pass (a): the colour cube's back faces give each pixel its ray's exit point in texture space. */
export class CubePass {
  private readonly program: twgl.ProgramInfo;
  private readonly cube: twgl.BufferInfo;
  private readonly textureToClip = mat4.create();

  constructor(
    private readonly gl: GL,
    registry: GpuResourceRegistry,
    shaders: ShaderPair,
  ) {
    this.program = trackedProgram(gl, registry, shaders.vertex, shaders.fragment);
    this.cube = trackedBufferInfo(gl, registry, {
      a_texCoord: { numComponents: 3, data: new Float32Array(CUBE_CORNERS) },
      indices: { numComponents: 3, data: new Uint16Array(CUBE_TRIANGLES) },
    });
  }

  /** Draws into the width x height corner of `target`; pixels the cube does not cover stay at alpha 0. */
  draw(target: RenderTarget, width: number, height: number, worldToClip: mat4, textureToWorld: mat4 | null): void {
    const gl = this.gl;
    target.bind(width, height);
    gl.clearColor(0, 0, 0, 0);
    gl.clear(gl.COLOR_BUFFER_BIT);
    if (!textureToWorld) return;
    mat4.multiply(this.textureToClip, worldToClip, textureToWorld);
    // A mirroring affine (det < 0, e.g. LAS storage) flips the winding, so which faces are "back"
    // follows the determinant.
    const mirrored = mat4.determinant(textureToWorld) < 0;
    gl.disable(gl.DEPTH_TEST);
    gl.enable(gl.CULL_FACE);
    gl.cullFace(mirrored ? gl.BACK : gl.FRONT);
    gl.useProgram(this.program.program);
    twgl.setBuffersAndAttributes(gl, this.program, this.cube);
    twgl.setUniforms(this.program, { u_textureToClip: this.textureToClip });
    twgl.drawBufferInfo(gl, this.cube);
    disableAttributes(gl, this.program);
    gl.disable(gl.CULL_FACE);
  }
}
