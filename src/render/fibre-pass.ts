import * as twgl from 'twgl.js';
import { mat4, vec3 } from 'gl-matrix';
import { FIELD_OF_VIEW_DEG, type CameraMatrices } from '../scene/camera.js';
import fibreVert2 from '../../glsl/fibre.vert';
import fibreFrag2 from '../../glsl/fibre.frag';
import fibreVert1 from '../../glsl/webgl1/fibre.vert';
import fibreFrag1 from '../../glsl/webgl1/fibre.frag';
import fibreDepthFrag1 from '../../glsl/webgl1/fibre-depth.frag';
import { testHooks } from '../test-hooks.js';
import type { GL } from './capabilities.js';
import { FIBRE_SIMPLIFY_MM, FIBRE_VERTEX_BYTES, lineChunks16, type FibreGeometry, type IndexChunk } from '../tracts/fibre-geometry.js';
import type { GpuResourceRegistry } from './gpu-resources.js';
import type { ColourDepthTargets } from './render-targets.js';
import type { TractFrameState } from './frame-state.js';
import { disableAttributes, trackedBuffer, trackedProgram } from './twgl-tracking.js';

/**
 * How the index buffer is drawn: LINES with 32-bit indices (WebGL2, or WebGL1 with
 * OES_element_index_uint), or 16-bit indices in chunks of 65536 vertices.
 */
export type FibreIndexMode = 'lines32' | 'lines16';

/** The simplified tracts are drawn where a pixel spans at least this many times FIBRE_SIMPLIFY_MM. */
const SIMPLIFIED_MIN_PIXEL_TOLERANCES = 2;

/** One FibrePass.draw. */
export interface FibrePassDraw {
  targets: ColourDepthTargets;
  /** The corner of the targets drawn into, device pixels. */
  widthPx: number;
  heightPx: number;
  /** The viewer's tracts, or null to clear only. */
  buffers: FibreBuffers | null;
  worldToClip: mat4;
  tracts: TractFrameState | null;
  /** Smallest mm a pixel spans anywhere on the tracts (their box's nearest point to the eye): picks the level of detail. */
  pixelMm: number;
}

/** One viewer's tracts on the GPU: one vertex buffer and one index buffer, in that viewer's registry. */
export class FibreBuffers {
  readonly vertices: WebGLBuffer;
  readonly indices: WebGLBuffer;
  readonly indexCount: number;
  /** LINES of the simplified tracts (32-bit), drawn when pixels are large; null with 16-bit chunks. */
  readonly simplified: { indices: WebGLBuffer; count: number } | null;
  /** LINES of every n-th simplified tract, for interactive drafts; null with 16-bit chunks. */
  readonly draft: { indices: WebGLBuffer; count: number } | null;
  /** 16-bit chunks (WebGL1 without 32-bit indices), else null. */
  readonly chunks: IndexChunk[] | null;
  readonly geometry: Pick<FibreGeometry, 'boxMin' | 'boxSize' | 'maxLengthMm'>;

  constructor(
    gl: GL,
    private readonly registry: GpuResourceRegistry,
    geometry: FibreGeometry,
    mode: FibreIndexMode,
  ) {
    let indexData: Uint32Array | Uint16Array = geometry.lineIndices;
    let chunks: IndexChunk[] | null = null;
    if (mode === 'lines16') ({ indices: indexData, chunks } = lineChunks16(geometry.lineIndices));
    this.vertices = trackedBuffer(gl, registry, gl.ARRAY_BUFFER, geometry.vertices);
    this.indices = trackedBuffer(gl, registry, gl.ELEMENT_ARRAY_BUFFER, indexData);
    this.indexCount = indexData.length;
    this.chunks = chunks;
    const lines32 = (indices: Uint32Array) =>
      mode === 'lines16' ? null : { indices: trackedBuffer(gl, registry, gl.ELEMENT_ARRAY_BUFFER, indices), count: indices.length };
    this.simplified = lines32(geometry.simplifiedLines);
    this.draft = lines32(geometry.draftLines);
    this.geometry = { boxMin: geometry.boxMin, boxSize: geometry.boxSize, maxLengthMm: geometry.maxLengthMm };
  }

  dispose(): void {
    this.registry.release(this.vertices);
    this.registry.release(this.indices);
    if (this.simplified) this.registry.release(this.simplified.indices);
    if (this.draft) this.registry.release(this.draft.indices);
  }
}

/**
 * Pass (b): every tract of a viewer from one vertex buffer and one index buffer (one draw call, or
 * one per 65536-vertex chunk on WebGL1 without 32-bit indices) into the geometry target's colour and
 * depth. The minimum length and the offset are uniforms, so moving those sliders uploads nothing.
 */
export class FibrePass {
  private readonly program: twgl.ProgramInfo;
  /** WebGL1 without depth textures: writes the packed window depth in a second draw. */
  private readonly depthProgram: twgl.ProgramInfo | null;
  private readonly tractsToWorld = mat4.create();

  constructor(
    private readonly gl: GL,
    registry: GpuResourceRegistry,
    readonly mode: FibreIndexMode,
    packedDepth = false,
  ) {
    const webgl2 = typeof WebGL2RenderingContext !== 'undefined' && gl instanceof WebGL2RenderingContext;
    this.program = trackedProgram(gl, registry, webgl2 ? fibreVert2 : fibreVert1, webgl2 ? fibreFrag2 : fibreFrag1);
    this.depthProgram = packedDepth ? trackedProgram(gl, registry, fibreVert1, fibreDepthFrag1) : null;
  }

  /**
   * Clears the corner of the targets to "nothing here" (alpha 0, depth 1) and draws the tracts when
   * there are any; without depth textures a second draw packs their depth.
   */
  draw({ targets, widthPx: width, heightPx: height, buffers, worldToClip, tracts, pixelMm }: FibrePassDraw): void {
    const gl = this.gl;
    const depthTarget = targets.packed;
    gl.clearColor(0, 0, 0, 0);
    gl.clearDepth(1);
    gl.depthMask(true);
    if (depthTarget) {
      depthTarget.bind(width, height);
      gl.clear(gl.COLOR_BUFFER_BIT);
    }
    targets.colour.bind(width, height);
    gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
    if (!buffers || !tracts) return;
    if (tracts.transform) mat4.copy(this.tractsToWorld, tracts.transform);
    else mat4.identity(this.tractsToWorld);
    gl.enable(gl.DEPTH_TEST);
    gl.depthFunc(gl.LESS);
    const simplified = testHooks.fibreSimplification && !tracts.fullDetail && pixelMm >= SIMPLIFIED_MIN_PIXEL_TOLERANCES * FIBRE_SIMPLIFY_MM;
    this.drawWith(this.program, buffers, worldToClip, tracts, simplified);
    if (depthTarget && this.depthProgram) {
      // Same geometry, same depths: LEQUAL keeps exactly the nearest fragment of each pixel.
      depthTarget.bind(width, height);
      gl.depthFunc(gl.LEQUAL);
      gl.depthMask(false);
      this.drawWith(this.depthProgram, buffers, worldToClip, tracts, simplified);
      gl.depthMask(true);
    }
    gl.disable(gl.DEPTH_TEST);
  }

  private drawWith(program: twgl.ProgramInfo, buffers: FibreBuffers, worldToClip: mat4, tracts: TractFrameState, simplified: boolean): void {
    const gl = this.gl;
    const { vertices, chunks, geometry } = buffers;
    const lod = tracts.draft && buffers.draft ? buffers.draft : simplified ? buffers.simplified : null;
    const indices = lod ? lod.indices : buffers.indices;
    const indexCount = lod ? lod.count : buffers.indexCount;
    gl.useProgram(program.program);
    twgl.setUniforms(program, {
      u_worldToClip: worldToClip,
      u_tractsToWorld: this.tractsToWorld,
      u_boxMinMm: geometry.boxMin,
      u_boxSizeMm: geometry.boxSize,
      u_maxLengthMm: geometry.maxLengthMm,
      u_minTractLengthMm: tracts.minLengthMm,
      u_tractOffsetMm: tracts.offsetMm,
    });
    gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, indices);
    if (!chunks || lod) {
      this.bindVertices(program, vertices, 0);
      gl.drawElements(gl.LINES, indexCount, gl.UNSIGNED_INT, 0);
    } else {
      for (const chunk of chunks) {
        this.bindVertices(program, vertices, chunk.baseVertex);
        gl.drawElements(gl.LINES, chunk.count, gl.UNSIGNED_SHORT, chunk.firstIndex * 2);
      }
    }
    disableAttributes(gl, program);
  }

  /** Points the two interleaved attributes at the vertex buffer, starting at `baseVertex`. */
  private bindVertices(program: twgl.ProgramInfo, buffer: WebGLBuffer, baseVertex: number): void {
    const base = baseVertex * FIBRE_VERTEX_BYTES;
    // No `indices` here: twgl leaves the element buffer binding alone.
    twgl.setBuffersAndAttributes(this.gl, program, {
      numElements: 0,
      attribs: {
        a_positionLength: { buffer, numComponents: 4, type: this.gl.UNSIGNED_SHORT, normalize: true, stride: FIBRE_VERTEX_BYTES, offset: base },
        a_colour: { buffer, numComponents: 4, type: this.gl.UNSIGNED_BYTE, normalize: true, stride: FIBRE_VERTEX_BYTES, offset: base + 8 },
      },
    });
  }
}

/**
 * The fewest mm a pixel spans on the tracts this frame: at the point of their (transformed, offset)
 * bounding box nearest to the eye, for the perspective camera of src/scene/camera.ts; 0 when the eye
 * is inside the box.
 */
export function tractPixelMm(buffers: FibreBuffers, tracts: TractFrameState, camera: CameraMatrices, heightPx: number): number {
  const { boxMin, boxSize } = buffers.geometry;
  const min = [Infinity, Infinity, Infinity];
  const max = [-Infinity, -Infinity, -Infinity];
  const corner = vec3.create();
  for (let c = 0; c < 8; c++) {
    vec3.set(corner, boxMin[0] + (c & 1 ? boxSize[0] : 0), boxMin[1] + (c & 2 ? boxSize[1] : 0), boxMin[2] + (c & 4 ? boxSize[2] : 0));
    if (tracts.transform) vec3.transformMat4(corner, corner, tracts.transform);
    for (let a = 0; a < 3; a++) {
      const v = corner[a]! + tracts.offsetMm[a]!;
      min[a] = Math.min(min[a]!, v);
      max[a] = Math.max(max[a]!, v);
    }
  }
  const eye = camera.eye;
  const gap = [0, 1, 2].map((a) => Math.max(min[a]! - eye[a]!, 0, eye[a]! - max[a]!));
  const distance = Math.hypot(gap[0]!, gap[1]!, gap[2]!);
  return (2 * distance * Math.tan((FIELD_OF_VIEW_DEG * Math.PI) / 360)) / Math.max(1, heightPx);
}
