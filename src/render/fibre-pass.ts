import * as twgl from 'twgl.js';
import { mat4 } from 'gl-matrix';
import fibreVert from '../../glsl/fibre.vert';
import fibreFrag from '../../glsl/fibre.frag';
import { FIBRE_VERTEX_BYTES, type FibreGeometry } from './fibre-geometry.js';
import type { GpuResourceRegistry } from './gpu-resources.js';
import type { RenderTarget } from './render-targets.js';
import type { TractFrameState } from './frame-state.js';
import { trackedProgram } from './twgl-tracking.js';

/** Fibres on the GPU: one vertex buffer and one index buffer. */
interface FibreBuffers {
  info: twgl.BufferInfo;
  geometry: Pick<FibreGeometry, 'boxMin' | 'boxSize' | 'maxLengthMm'>;
}

/**
 * Pass (b): every tract in one draw call, as line strips separated by primitive restart, into the
 * geometry target's colour and depth. The minimum length and the offset are uniforms, so moving
 * those sliders uploads nothing.
 */
export class FibrePass {
  private readonly program: twgl.ProgramInfo;
  private buffers: FibreBuffers | null = null;
  private readonly worldToClip = mat4.create();

  constructor(
    private readonly gl: WebGL2RenderingContext,
    private readonly registry: GpuResourceRegistry,
  ) {
    this.program = trackedProgram(gl, registry, fibreVert, fibreFrag);
  }

  get hasFibres(): boolean {
    return this.buffers !== null;
  }

  /** Uploads new tracts (replacing the old ones), or removes them with null. */
  setGeometry(geometry: FibreGeometry | null): void {
    const gl = this.gl;
    if (this.buffers) {
      this.registry.release(this.buffers.info.attribs!.a_positionLength!.buffer);
      this.registry.release(this.buffers.info.indices);
      this.buffers = null;
    }
    if (!geometry || geometry.tractCount === 0) return;
    const vertexBuffer = this.registry.track('buffer', gl.createBuffer()!, geometry.vertices.byteLength);
    gl.bindBuffer(gl.ARRAY_BUFFER, vertexBuffer);
    gl.bufferData(gl.ARRAY_BUFFER, geometry.vertices, gl.STATIC_DRAW);
    const indexBuffer = this.registry.track('buffer', gl.createBuffer()!, geometry.stripIndices.byteLength);
    gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, indexBuffer);
    gl.bufferData(gl.ELEMENT_ARRAY_BUFFER, geometry.stripIndices, gl.STATIC_DRAW);
    gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, null);
    const info: twgl.BufferInfo = {
      numElements: geometry.stripIndices.length,
      elementType: gl.UNSIGNED_INT,
      indices: indexBuffer,
      attribs: {
        a_positionLength: {
          buffer: vertexBuffer,
          numComponents: 4,
          type: gl.UNSIGNED_SHORT,
          normalize: true,
          stride: FIBRE_VERTEX_BYTES,
          offset: 0,
        },
        a_colour: {
          buffer: vertexBuffer,
          numComponents: 4,
          type: gl.UNSIGNED_BYTE,
          normalize: true,
          stride: FIBRE_VERTEX_BYTES,
          offset: 8,
        },
      },
    };
    this.buffers = { info, geometry: { boxMin: geometry.boxMin, boxSize: geometry.boxSize, maxLengthMm: geometry.maxLengthMm } };
  }

  /** Clears the target to "nothing here" (alpha 0, depth 1) and draws the tracts when there are any. */
  draw(target: RenderTarget, worldToClip: mat4, tracts: TractFrameState | null): void {
    const gl = this.gl;
    target.bind();
    gl.clearColor(0, 0, 0, 0);
    gl.clearDepth(1);
    gl.depthMask(true);
    gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
    if (!this.buffers || !tracts) return;
    const { info, geometry } = this.buffers;
    if (tracts.transform) mat4.multiply(this.worldToClip, worldToClip, tracts.transform);
    else mat4.copy(this.worldToClip, worldToClip);
    gl.enable(gl.DEPTH_TEST);
    gl.depthFunc(gl.LESS);
    gl.useProgram(this.program.program);
    twgl.setBuffersAndAttributes(gl, this.program, info);
    twgl.setUniforms(this.program, {
      u_worldToClip: this.worldToClip,
      u_boxMinMm: geometry.boxMin,
      u_boxSizeMm: geometry.boxSize,
      u_maxLengthMm: geometry.maxLengthMm,
      u_minTractLengthMm: tracts.minLengthMm,
      u_tractOffsetMm: tracts.offsetMm,
    });
    twgl.drawBufferInfo(gl, info, gl.LINE_STRIP);
    gl.disable(gl.DEPTH_TEST);
  }
}
