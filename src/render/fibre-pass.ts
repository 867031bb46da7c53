import * as twgl from 'twgl.js';
import { mat4, vec3 } from 'gl-matrix';
import { colormapRow, COLORMAP_NAMES } from '../colour/colormaps.js';
import { FIELD_OF_VIEW_DEG, type CameraMatrices } from '../scene/camera.js';
import fibreVert2 from '../../glsl/fibre.vert';
import fibreFrag2 from '../../glsl/fibre.frag';
import fibreVert1 from '../../glsl/webgl1/fibre.vert';
import fibreFrag1 from '../../glsl/webgl1/fibre.frag';
import { testHooks } from '../test-hooks.js';
import type { GL } from './capabilities.js';
import {
  FIBRE_SIMPLIFY_MM,
  FIBRE_VERTEX_BYTES,
  PADDING_VERTICES,
  draftTracts,
  lineChunks16,
  type FibreGeometry,
  type IndexChunk,
} from '../tracts/fibre-geometry.js';
import type { TractColourMode } from '../tracts/tract-layer-style.js';
import type { GpuResourceRegistry } from './gpu-resources.js';
import type { PeelInputs } from './mesh-pass.js';
import type { ColourDepthTargets } from './render-targets.js';
import type { TractFrameState } from './frame-state.js';
import { withDefines } from './shader-source.js';
import { disableAttributes, trackedBuffer, trackedProgram } from './twgl-tracking.js';

/**
 * How the index buffer is drawn: LINES with 32-bit indices (WebGL2, or WebGL1 with
 * OES_element_index_uint), or 16-bit indices in chunks of 65536 vertices.
 */
export type FibreIndexMode = 'lines32' | 'lines16';

/** The simplified tracts are drawn where a pixel spans at least this many times FIBRE_SIMPLIFY_MM. */
const SIMPLIFIED_MIN_PIXEL_TOLERANCES = 2;

/** `u_colourMode` of glsl/fibre-main.glsl and fibre-frag-main.glsl. */
const COLOUR_MODE: Record<TractColourMode['mode'], number> = { direction: 0, random: 0, uniform: 1, local: 2, scalar: 3 };

/** One viewer's tract layer on the GPU: a vertex buffer, its index buffers, and its scalars, in that viewer's registry. */
export class FibreBuffers {
  readonly vertices: WebGLBuffer;
  readonly indices: WebGLBuffer;
  /** LINES of the simplified tracts (32-bit), drawn when pixels are large; null with 16-bit chunks. */
  readonly simplified: WebGLBuffer | null;
  /** One float per vertex for the scalar colour modes, or null. */
  readonly scalars: WebGLBuffer | null;
  /** 16-bit chunks (WebGL1 without 32-bit indices), else null. */
  readonly chunks: IndexChunk[] | null;
  readonly geometry: Pick<FibreGeometry, 'boxMin' | 'boxSize' | 'maxLengthMm' | 'lineStarts' | 'simplifiedStarts' | 'tractCount'>;
  /** Tracts an interactive draft draws from the simplified buffer. */
  readonly draftTracts: number;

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
    this.chunks = chunks;
    this.simplified = mode === 'lines16' ? null : trackedBuffer(gl, registry, gl.ELEMENT_ARRAY_BUFFER, geometry.simplifiedLines);
    this.scalars = geometry.scalars ? trackedBuffer(gl, registry, gl.ARRAY_BUFFER, geometry.scalars) : null;
    const { boxMin, boxSize, maxLengthMm, lineStarts, simplifiedStarts, tractCount } = geometry;
    this.geometry = { boxMin, boxSize, maxLengthMm, lineStarts, simplifiedStarts, tractCount };
    this.draftTracts = draftTracts(geometry);
  }

  dispose(): void {
    this.registry.release(this.vertices);
    this.registry.release(this.indices);
    if (this.simplified) this.registry.release(this.simplified);
    if (this.scalars) this.registry.release(this.scalars);
  }
}

/** A tract layer to draw: its buffers and its state this frame. */
export interface FibreDraw {
  buffers: FibreBuffers;
  state: TractFrameState;
}

/** One FibrePass.draw: which layers, into which target's corner, seen from where. */
export interface FibrePassDraw {
  targets: ColourDepthTargets;
  /** The corner of the targets drawn into, device pixels. */
  widthPx: number;
  heightPx: number;
  layers: FibreDraw[];
  camera: CameraMatrices;
  /** Depth peeling of translucent layers; null for opaque ones. */
  peel: PeelInputs | null;
}

/**
 * Pass (b): each tract layer of a viewer from its vertex buffer and one index buffer (one draw call
 * a layer, or one per 65536-vertex chunk on WebGL1 without 32-bit indices) into a colour + depth
 * target: opaque layers into the geometry target the raymarch stops at, translucent ones peeled into
 * the layer targets it composes in depth order. Colour modes, colour map, range, threshold, minimum
 * length, offset, transform and the subset shown are uniforms or draw counts: changing them uploads nothing.
 */
export class FibrePass {
  private readonly program: twgl.ProgramInfo;
  /** The same draw writing the packed window depth (targets without depth textures, and peel layers). */
  private readonly depthProgram: twgl.ProgramInfo;
  private readonly tractsToWorld = mat4.create();

  constructor(
    private readonly gl: GL,
    registry: GpuResourceRegistry,
    readonly mode: FibreIndexMode,
    /** The colour-map lookup texture (src/colour/colormaps.ts). */
    private readonly colormaps: WebGLTexture,
    /** A 1x1 texture bound to the peel's depth samplers when there is nothing to peel against. */
    private readonly emptyTexture2d: WebGLTexture,
  ) {
    const webgl2 = typeof WebGL2RenderingContext !== 'undefined' && gl instanceof WebGL2RenderingContext;
    const [vertex, fragment] = webgl2 ? [fibreVert2, fibreFrag2] : [fibreVert1, fibreFrag1];
    this.program = trackedProgram(gl, registry, vertex, fragment);
    this.depthProgram = trackedProgram(gl, registry, vertex, withDefines(fragment, { BVV_PACK_DEPTH: true }));
  }

  /**
   * Draws the layers into the corner of the targets with depth test and depth writes; where the
   * depth is packed (no depth textures, peel layers) a second draw writes it.
   */
  draw(request: FibrePassDraw): void {
    const { targets, widthPx, heightPx, layers } = request;
    if (layers.length === 0) return;
    const gl = this.gl;
    gl.enable(gl.DEPTH_TEST);
    gl.depthMask(true);
    gl.depthFunc(gl.LESS);
    targets.colour.bind(widthPx, heightPx);
    for (const layer of layers) this.drawLayer(this.program, layer, request);
    if (targets.packed) {
      // Same geometry, same depths: LEQUAL keeps exactly the nearest fragment of each pixel.
      targets.packed.bind(widthPx, heightPx);
      gl.depthFunc(gl.LEQUAL);
      gl.depthMask(false);
      for (const layer of layers) this.drawLayer(this.depthProgram, layer, request);
      gl.depthMask(true);
    }
    gl.disable(gl.DEPTH_TEST);
  }

  private drawLayer(program: twgl.ProgramInfo, { buffers, state }: FibreDraw, { camera, peel, heightPx }: FibrePassDraw): void {
    const gl = this.gl;
    const style = state.style;
    const { geometry, chunks } = buffers;
    if (style.transform) mat4.copy(this.tractsToWorld, style.transform);
    else mat4.identity(this.tractsToWorld);
    const pixelMm = tractPixelMm(buffers, state, camera, heightPx);
    const simplified =
      buffers.simplified !== null && (state.draft || (testHooks.fibreSimplification && !state.fullDetail && pixelMm >= SIMPLIFIED_MIN_PIXEL_TOLERANCES * FIBRE_SIMPLIFY_MM));
    const tracts = state.draft ? Math.min(state.tractsShown, buffers.draftTracts) : state.tractsShown;
    const indexCount = simplified ? geometry.simplifiedStarts[tracts]! : geometry.lineStarts[tracts]!;
    if (indexCount === 0) return;
    const colour = style.colour;
    const range = state.scalarRange ?? [0, 1];
    const empty = this.emptyTexture2d;
    gl.useProgram(program.program);
    twgl.setUniforms(program, {
      u_worldToClip: camera.worldToClip,
      u_eyeWorld: camera.eye,
      u_tractsToWorld: this.tractsToWorld,
      u_boxMinMm: geometry.boxMin,
      u_boxSizeMm: geometry.boxSize,
      u_maxLengthMm: geometry.maxLengthMm,
      u_minTractLengthMm: style.minLengthMm,
      u_tractOffsetMm: style.offsetMm,
      u_colourMode: buffers.scalars || colour.mode !== 'scalar' ? COLOUR_MODE[colour.mode] : 0,
      u_uniformColour: colour.mode === 'uniform' ? colour.rgb : [1, 1, 1],
      u_colormaps: this.colormaps,
      u_colormapCount: COLORMAP_NAMES.length,
      u_colormapRow: colormapRow(style.colormap),
      u_scalarRange: range,
      u_thresholded: style.threshold !== null && buffers.scalars !== null,
      u_threshold: style.threshold ?? [0, 0],
      u_lighting: style.lighting,
      u_opacity: peel ? style.opacity : 1,
      u_peel: peel !== null,
      u_hasPrevious: (peel?.previousDepth ?? null) !== null,
      u_previousDepth: peel?.previousDepth ?? empty,
      u_opaqueDepth: peel?.opaqueDepth ?? empty,
      u_previousPacked: true,
      u_opaquePacked: peel?.opaquePacked ?? false,
      u_targetPx: peel?.targetSize ?? [1, 1],
    });
    gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, simplified ? buffers.simplified : buffers.indices);
    if (!chunks || simplified) {
      this.bindVertices(program, buffers, 0);
      gl.drawElements(gl.LINES, indexCount, gl.UNSIGNED_INT, 0);
    } else {
      for (const chunk of chunks) {
        if (chunk.firstIndex >= indexCount) break;
        this.bindVertices(program, buffers, chunk.baseVertex);
        gl.drawElements(gl.LINES, Math.min(chunk.count, indexCount - chunk.firstIndex), gl.UNSIGNED_SHORT, chunk.firstIndex * 2);
      }
    }
    disableAttributes(gl, program);
  }

  /**
   * Points the attributes at the buffers so that index 0 is the vertex of index `baseIndex`: the
   * vertex itself, the ones before and after it (the buffer's padding vertices make both exist for
   * every drawn vertex), and its scalar (a constant 0 without scalars).
   */
  private bindVertices(program: twgl.ProgramInfo, buffers: FibreBuffers, baseIndex: number): void {
    const gl = this.gl;
    const buffer = buffers.vertices;
    const baseVertex = baseIndex + PADDING_VERTICES;
    const at = (vertex: number) => vertex * FIBRE_VERTEX_BYTES;
    const position = (offset: number) => ({ buffer, numComponents: 4, type: gl.UNSIGNED_SHORT, normalize: true, stride: FIBRE_VERTEX_BYTES, offset });
    // No `indices` here: twgl leaves the element buffer binding alone.
    twgl.setBuffersAndAttributes(gl, program, {
      numElements: 0,
      attribs: {
        a_positionLength: position(at(baseVertex)),
        a_previous: position(at(baseVertex - 1)),
        a_next: position(at(baseVertex + 1)),
        a_colourFlags: { buffer, numComponents: 4, type: gl.UNSIGNED_BYTE, normalize: true, stride: FIBRE_VERTEX_BYTES, offset: at(baseVertex) + 8 },
        // NOTE: twgl sets a constant attribute for `value` (its types do not say so).
        a_scalar: buffers.scalars
          ? { buffer: buffers.scalars, numComponents: 1, type: gl.FLOAT, stride: 4, offset: baseVertex * 4 }
          : ({ value: [0] } as unknown as twgl.AttribInfo),
      },
    });
  }
}

/**
 * The fewest mm a pixel spans on a tract layer this frame: at the point of its (transformed, offset)
 * bounding box nearest to the eye, for the perspective camera of src/scene/camera.ts; 0 when the eye
 * is inside the box.
 */
export function tractPixelMm(buffers: FibreBuffers, state: TractFrameState, camera: CameraMatrices, heightPx: number): number {
  const { boxMin, boxSize } = buffers.geometry;
  const { transform, offsetMm } = state.style;
  const min = [Infinity, Infinity, Infinity];
  const max = [-Infinity, -Infinity, -Infinity];
  const corner = vec3.create();
  for (let c = 0; c < 8; c++) {
    vec3.set(corner, boxMin[0] + (c & 1 ? boxSize[0] : 0), boxMin[1] + (c & 2 ? boxSize[1] : 0), boxMin[2] + (c & 4 ? boxSize[2] : 0));
    if (transform) vec3.transformMat4(corner, corner, transform);
    for (let a = 0; a < 3; a++) {
      const v = corner[a]! + offsetMm[a]!;
      min[a] = Math.min(min[a]!, v);
      max[a] = Math.max(max[a]!, v);
    }
  }
  const eye = camera.eye;
  const gap = [0, 1, 2].map((a) => Math.max(min[a]! - eye[a]!, 0, eye[a]! - max[a]!));
  const distance = Math.hypot(gap[0]!, gap[1]!, gap[2]!);
  return (2 * distance * Math.tan((FIELD_OF_VIEW_DEG * Math.PI) / 360)) / Math.max(1, heightPx);
}
