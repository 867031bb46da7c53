import * as twgl from 'twgl.js';
import { mat4, vec3 } from 'gl-matrix';
import { colormapRow, COLORMAP_NAMES } from '../colour/colormaps.js';
import { FIELD_OF_VIEW_DEG, type CameraMatrices } from '../scene/camera.js';
import fibreVert2 from '../../glsl/fibre.vert';
import fibreFrag2 from '../../glsl/fibre.frag';
import fibreVert1 from '../../glsl/webgl1/fibre.vert';
import fibreFrag1 from '../../glsl/webgl1/fibre.frag';
import segmentVert2 from '../../glsl/fibre-segment.vert';
import segmentFrag2 from '../../glsl/fibre-segment.frag';
import segmentVert1 from '../../glsl/webgl1/fibre-segment.vert';
import segmentFrag1 from '../../glsl/webgl1/fibre-segment.frag';
import dotVert2 from '../../glsl/fibre-dot.vert';
import dotFrag2 from '../../glsl/fibre-dot.frag';
import dotVert1 from '../../glsl/webgl1/fibre-dot.vert';
import dotFrag1 from '../../glsl/webgl1/fibre-dot.frag';
import { testHooks } from '../test-hooks.js';
import type { GL, Instancing } from './capabilities.js';
import {
  FIBRE_SIMPLIFY_MM,
  FIBRE_VERTEX_BYTES,
  PADDING_VERTICES,
  tractsInFrame,
  lineChunks16,
  vertexSelection,
  type FibreGeometry,
  type IndexChunk,
} from '../tracts/fibre-geometry.js';
import type { TractColourMode } from '../tracts/tract-layer-style.js';
import type { GpuResourceRegistry } from './gpu-resources.js';
import { peelUniforms, type PeelInputs } from './mesh-pass.js';
import { drawWithDepth, type ColourDepthTargets, type GeometryOutput } from './render-targets.js';
import type { TractFrameState } from './frame-state.js';
import { withDefines } from './shader-source.js';
import { byteTexture, createVertexTextures, type BufferTexture, type VertexTextures } from './vertex-textures.js';
import { disableAttributes, trackedBuffer, trackedProgram, type ShaderPair } from './twgl-tracking.js';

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
  /** The simplified tracts' vertices one after another (wide lines, tubes and dots when pixels are large), and their scalars. */
  readonly simplifiedVertices: WebGLBuffer;
  readonly simplifiedScalars: WebGLBuffer | null;
  /** 16-bit chunks (WebGL1 without 32-bit indices), else null. */
  readonly chunks: IndexChunk[] | null;
  readonly geometry: Pick<
    FibreGeometry,
    'boxMin' | 'boxSize' | 'maxLengthMm' | 'lineStarts' | 'simplifiedStarts' | 'vertexStarts' | 'simplifiedVertexStarts' | 'tractCount' | 'sourceStreamline'
  >;
  /**
   * The regions' selection, or null without one: a byte per vertex of each vertex buffer (255 where
   * the vertex's tract is selected), by the vertex buffer it goes with; and, made on first use, their
   * R8 texture copies for pulled segments.
   */
  private selection: Map<WebGLBuffer, WebGLBuffer> | null = null;
  private readonly selectionTextures = new Map<WebGLBuffer, BufferTexture | null>();
  /** The scalars are per point (dpv, TSF): the colour changes along a tract, which simplification would smear. */
  readonly perPointScalars: boolean;
  /** Vertices (padding included) in each vertex buffer. */
  private readonly vertexCounts: Map<WebGLBuffer, number>;
  /** Texture copies of a vertex buffer for WebGL2's pulled segments, made on first use (null: too large). */
  private readonly textures = new Map<WebGLBuffer, VertexTextures | null>();

  constructor(
    private readonly gl: GL,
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
    this.simplifiedVertices = trackedBuffer(gl, registry, gl.ARRAY_BUFFER, geometry.simplifiedVertices);
    this.simplifiedScalars = geometry.simplifiedScalars ? trackedBuffer(gl, registry, gl.ARRAY_BUFFER, geometry.simplifiedScalars) : null;
    const { boxMin, boxSize, maxLengthMm, lineStarts, simplifiedStarts, vertexStarts, simplifiedVertexStarts, tractCount, sourceStreamline } = geometry;
    this.geometry = { boxMin, boxSize, maxLengthMm, lineStarts, simplifiedStarts, vertexStarts, simplifiedVertexStarts, tractCount, sourceStreamline };
    this.perPointScalars = geometry.scalarInfo?.perPoint ?? false;
    this.vertexCounts = new Map([
      [this.vertices, geometry.vertices.byteLength / FIBRE_VERTEX_BYTES],
      [this.simplifiedVertices, geometry.simplifiedVertices.byteLength / FIBRE_VERTEX_BYTES],
    ]);
  }

  /** The textures holding `source` for pulled segments (WebGL2), made on first use; null when they cannot be. */
  vertexTextures(source: VertexSource): VertexTextures | null {
    if (!this.textures.has(source.vertices)) {
      const count = this.vertexCounts.get(source.vertices)!;
      this.textures.set(source.vertices, createVertexTextures(this.gl as WebGL2RenderingContext, this.registry, source.vertices, source.scalars, count));
    }
    return this.textures.get(source.vertices)!;
  }

  /**
   * Sets the regions' selection (a byte per streamline of the file, nonzero: selected), or with null
   * removes it: a byte per vertex of both vertex buffers, uploaded (about 1/12 of the vertices' bytes);
   * the vertices themselves are not touched.
   */
  setSelection(selected: Uint8Array | null): void {
    this.releaseSelection();
    if (!selected) return;
    const gl = this.gl;
    const { vertexStarts, simplifiedVertexStarts } = this.geometry;
    this.selection = new Map([
      [this.vertices, trackedBuffer(gl, this.registry, gl.ARRAY_BUFFER, vertexSelection(this.geometry, vertexStarts, selected))],
      [this.simplifiedVertices, trackedBuffer(gl, this.registry, gl.ARRAY_BUFFER, vertexSelection(this.geometry, simplifiedVertexStarts, selected))],
    ]);
  }

  /** The selection bytes that go with a vertex buffer, or null without a selection. */
  selectionOf(vertices: WebGLBuffer): WebGLBuffer | null {
    return this.selection?.get(vertices) ?? null;
  }

  /** The R8 texture copy of a vertex buffer's selection bytes (WebGL2's pulled segments), made on first use; null without a selection or when it cannot be. */
  selectionTexture(vertices: WebGLBuffer): BufferTexture | null {
    const bytes = this.selectionOf(vertices);
    if (!bytes) return null;
    if (!this.selectionTextures.has(vertices)) {
      const count = this.vertexCounts.get(vertices)!;
      this.selectionTextures.set(vertices, byteTexture(this.gl as WebGL2RenderingContext, this.registry, bytes, count));
    }
    return this.selectionTextures.get(vertices)!;
  }

  private releaseSelection(): void {
    for (const buffer of this.selection?.values() ?? []) this.registry.release(buffer);
    for (const texture of this.selectionTextures.values()) this.registry.release(texture?.texture);
    this.selection = null;
    this.selectionTextures.clear();
  }

  dispose(): void {
    this.releaseSelection();
    for (const buffer of [this.vertices, this.indices, this.simplified, this.scalars, this.simplifiedVertices, this.simplifiedScalars]) {
      if (buffer) this.registry.release(buffer);
    }
    for (const textures of this.textures.values()) {
      this.registry.release(textures?.vertices.texture);
      this.registry.release(textures?.scalars?.texture);
    }
    this.textures.clear();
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
  /** Device pixels per CSS pixel (line widths are in CSS pixels). */
  pixelRatio: number;
  layers: FibreDraw[];
  camera: CameraMatrices;
  /** Depth peeling of translucent layers; null for opaque ones. */
  peel: PeelInputs | null;
  /** The uniforms of glsl/cut.glsl for tracts (src/scene/scene-cuts.ts, cutUniforms). */
  cuts: Record<string, unknown>;
}

/** How FibrePass is built on a context. */
export interface FibrePassOptions {
  mode: FibreIndexMode;
  /** The colour-map lookup texture (src/colour/colormaps.ts). */
  colormaps: WebGLTexture;
  /** A 1x1 texture bound to the peel's depth samplers when there is nothing to peel against. */
  emptyTexture2d: WebGLTexture;
  /** Instanced drawing (wide lines, tubes), or null: those shapes are then drawn as 1-pixel lines. */
  instancing: Instancing | null;
  /** Tubes and dots can write their surface's depth (WebGL2, or WebGL1 with EXT_frag_depth). */
  fragDepth: boolean;
}

/** The programs of the fibre pass: the shape drawn. */
type FibreShape = 'lines' | 'wide' | 'tubes' | 'dots';

const SHADERS: Record<FibreShape, { webgl2: ShaderPair; webgl1: ShaderPair; defines?: Record<string, boolean> }> = {
  lines: { webgl2: { vertex: fibreVert2, fragment: fibreFrag2 }, webgl1: { vertex: fibreVert1, fragment: fibreFrag1 } },
  wide: { webgl2: { vertex: segmentVert2, fragment: segmentFrag2 }, webgl1: { vertex: segmentVert1, fragment: segmentFrag1 } },
  tubes: { webgl2: { vertex: segmentVert2, fragment: segmentFrag2 }, webgl1: { vertex: segmentVert1, fragment: segmentFrag1 }, defines: { BVV_TUBES: true } },
  dots: { webgl2: { vertex: dotVert2, fragment: dotFrag2 }, webgl1: { vertex: dotVert1, fragment: dotFrag1 } },
};

/** Corners of a segment's quad (x: 0 start, 1 end; y: the side), a triangle strip. */
const QUAD_CORNERS = new Float32Array([0, -1, 0, 1, 1, -1, 1, 1]);
/** An endpoint dot's radius: this many times a tube's radius, or a line's half width (at least DOT_MIN_RADIUS_PX). */
export const DOT_RADIUS_SCALE = 2;
const DOT_MIN_RADIUS_PX = 2;

/**
 * Pass (b): each tract layer of a viewer into a colour + depth target: opaque layers into the
 * geometry target the raymarch stops at, translucent ones peeled into the layer targets it composes
 * in depth order. 1-pixel lines are LINES from the vertex buffer and one index buffer (one draw call
 * a layer, or one per 65536-vertex chunk on WebGL1 without 32-bit indices); wider lines and tubes are
 * a quad per segment of consecutive vertices (WebGL2: two triangles whose corners fetch the segment
 * by gl_VertexID from a texture copy of the vertices; WebGL1: instanced); endpoint dots are POINTS. Colour modes,
 * colour map, range, threshold, minimum length, offset, transform, shape and the subset shown are
 * uniforms, programs or draw counts: changing them uploads nothing.
 */
export class FibrePass {
  /** Programs by shape and output (colour, or packed depth), compiled when first drawn. */
  private readonly programs = new Map<string, twgl.ProgramInfo>();
  private readonly webgl2: boolean;
  private readonly corners: WebGLBuffer;
  private readonly maxPointSizePx: number;
  private readonly tractsToWorld = mat4.create();
  private readonly viewToWorldMatrix = mat4.create();
  readonly mode: FibreIndexMode;

  constructor(
    private readonly gl: GL,
    private readonly registry: GpuResourceRegistry,
    private readonly options: FibrePassOptions,
  ) {
    this.mode = options.mode;
    this.webgl2 = typeof WebGL2RenderingContext !== 'undefined' && gl instanceof WebGL2RenderingContext;
    this.corners = trackedBuffer(gl, registry, gl.ARRAY_BUFFER, QUAD_CORNERS);
    this.maxPointSizePx = (gl.getParameter(gl.ALIASED_POINT_SIZE_RANGE) as Float32Array)[1] ?? 1;
    // The 1-pixel lines are compiled now: a context that cannot build them fails at once, not mid-frame.
    this.program('lines', false, false, false);
  }

  /** Segments of `shape` fetch their vertices by gl_VertexID from textures (WebGL2) rather than per instance. */
  private pulls(shape: FibreShape): boolean {
    return this.webgl2 && (shape === 'tubes' || shape === 'wide');
  }

  /** Whether `tubes` and wide `lines` are drawn as such on this context (else as 1-pixel lines). */
  get drawsQuads(): boolean {
    return this.options.instancing !== null;
  }

  /** `packDepth`: the second draw of a packed target; `mrt`: colour and packed depth in one draw. */
  private program(shape: FibreShape, packDepth: boolean, mrt: boolean, pull: boolean): twgl.ProgramInfo {
    const key = `${shape}:${packDepth}:${mrt}:${pull}`;
    let program = this.programs.get(key);
    if (!program) {
      const shaders = SHADERS[shape];
      const { vertex, fragment } = this.webgl2 ? shaders.webgl2 : shaders.webgl1;
      const defines = {
        ...shaders.defines,
        BVV_PACK_DEPTH: packDepth,
        BVV_MRT_DEPTH: mrt,
        BVV_FRAG_DEPTH: !this.webgl2 && this.options.fragDepth,
        BVV_PULL: pull,
      };
      program = trackedProgram(this.gl, this.registry, withDefines(vertex, defines), withDefines(fragment, defines));
      this.programs.set(key, program);
    }
    return program;
  }

  /**
   * Draws the layers into the corner of the targets with depth test and depth writes; where the
   * depth is packed (no depth textures, peel layers) a second draw writes it.
   */
  draw(request: FibrePassDraw): void {
    const { targets, widthPx, heightPx, layers } = request;
    if (layers.length === 0) return;
    drawWithDepth(this.gl, targets, widthPx, heightPx, (output) => {
      for (const layer of layers) this.drawLayer(output, layer, request);
    });
  }

  /** The shape a layer's tracts are drawn with on this context. */
  private shapeOf(state: TractFrameState, pixelRatio: number): FibreShape {
    const { shape, widthPx } = state.style;
    if (!this.options.instancing) return 'lines';
    if (shape === 'tubes') return 'tubes';
    return widthPx * pixelRatio > 1 ? 'wide' : 'lines';
  }

  private drawLayer(output: GeometryOutput, { buffers, state }: FibreDraw, request: FibrePassDraw): void {
    const { camera, peel, widthPx, heightPx, pixelRatio } = request;
    const style = state.style;
    const { geometry } = buffers;
    if (style.transform) mat4.copy(this.tractsToWorld, style.transform);
    else mat4.identity(this.tractsToWorld);
    const pixelMm = tractPixelMm(buffers, state, camera, heightPx);
    // The simplified tracts keep every point's position within FIBRE_SIMPLIFY_MM, not its colour: colours
    // that change along a tract (local direction, per-point scalars) take the full tracts but in drafts.
    const perVertexColour = style.colour.mode === 'local' || (style.colour.mode === 'scalar' && buffers.perPointScalars);
    const simplified =
      state.draft ||
      (testHooks.fibreSimplification && !state.fullDetail && !perVertexColour && pixelMm >= SIMPLIFIED_MIN_PIXEL_TOLERANCES * FIBRE_SIMPLIFY_MM);
    const tracts = tractsInFrame(state);
    if (tracts === 0) return;
    const colour = style.colour;
    const range = state.scalarRange ?? [0, 1];
    const empty = this.options.emptyTexture2d;
    const halfWidthPx = Math.max(0.5, (style.widthPx * pixelRatio) / 2);
    const uniforms = {
      u_worldToClip: camera.worldToClip,
      u_worldToView: camera.view,
      u_viewToClip: camera.projection,
      u_nearMm: camera.near,
      u_viewportPx: [widthPx, heightPx],
      u_eyeWorld: camera.eye,
      u_tractsToWorld: this.tractsToWorld,
      u_boxMinMm: geometry.boxMin,
      u_boxSizeMm: geometry.boxSize,
      u_maxLengthMm: geometry.maxLengthMm,
      u_minTractLengthMm: style.minLengthMm,
      u_tractOffsetMm: style.offsetMm,
      u_colourMode: buffers.scalars || colour.mode !== 'scalar' ? COLOUR_MODE[colour.mode] : 0,
      u_uniformColour: colour.mode === 'uniform' ? colour.rgb : [1, 1, 1],
      u_radiusMm: style.radiusMm,
      u_halfWidthPx: halfWidthPx,
      u_dotInMm: style.shape === 'tubes' && this.drawsQuads,
      u_dotRadiusMm: DOT_RADIUS_SCALE * style.radiusMm,
      u_dotRadiusPx: Math.max(DOT_MIN_RADIUS_PX * pixelRatio, DOT_RADIUS_SCALE * halfWidthPx),
      u_maxPointSizePx: this.maxPointSizePx,
      u_colormaps: this.options.colormaps,
      u_colormapCount: COLORMAP_NAMES.length,
      u_colormapRow: colormapRow(style.colormap),
      u_scalarRange: range,
      u_thresholded: style.threshold !== null && buffers.scalars !== null,
      u_threshold: style.threshold ?? [0, 0],
      u_lighting: style.lighting,
      u_opacity: peel ? style.opacity : 1,
      u_dimUnselected: style.unselected === 'dim',
      ...peelUniforms(peel, empty),
      ...request.cuts,
      u_viewToWorld: this.viewToWorld(camera),
    };
    const shape = this.shapeOf(state, pixelRatio);
    const vertices = simplified ? this.simplifiedVertexSource(buffers) : this.vertexSource(buffers);
    const vertexCount = (simplified ? geometry.simplifiedVertexStarts : geometry.vertexStarts)[tracts]!;
    if (shape === 'lines') this.drawLines(this.use(shape, output, uniforms), buffers, simplified, tracts);
    else if (this.pulls(shape)) this.drawPulledSegments(shape, output, uniforms, buffers, vertices, vertexCount);
    else this.drawSegments(this.use(shape, output, uniforms), vertices, vertexCount);
    if (style.endpoints) this.drawDots(this.use('dots', output, uniforms), vertices, vertexCount);
  }

  private viewToWorld(camera: CameraMatrices): mat4 {
    return mat4.invert(this.viewToWorldMatrix, camera.view) ?? mat4.identity(this.viewToWorldMatrix);
  }

  private use(shape: FibreShape, output: GeometryOutput, uniforms: Record<string, unknown>, pull = this.pulls(shape)): twgl.ProgramInfo {
    const program = this.program(shape, output === 'packed-depth', output === 'mrt', pull);
    this.gl.useProgram(program.program);
    twgl.setUniforms(program, uniforms);
    return program;
  }

  private vertexSource(buffers: FibreBuffers): VertexSource {
    return { vertices: buffers.vertices, scalars: buffers.scalars, selected: buffers.selectionOf(buffers.vertices) };
  }

  private simplifiedVertexSource(buffers: FibreBuffers): VertexSource {
    return { vertices: buffers.simplifiedVertices, scalars: buffers.simplifiedScalars, selected: buffers.selectionOf(buffers.simplifiedVertices) };
  }

  /** 1-pixel LINES: the full or the simplified index buffer over the full vertex buffer. */
  private drawLines(program: twgl.ProgramInfo, buffers: FibreBuffers, simplified: boolean, tracts: number): void {
    const gl = this.gl;
    const { geometry, chunks } = buffers;
    const useSimplified = simplified && buffers.simplified !== null;
    const indexCount = useSimplified ? geometry.simplifiedStarts[tracts]! : geometry.lineStarts[tracts]!;
    if (indexCount === 0) return;
    gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, useSimplified ? buffers.simplified : buffers.indices);
    const source = this.vertexSource(buffers);
    if (!chunks || useSimplified) {
      this.bindVertices(program, source, 0);
      gl.drawElements(gl.LINES, indexCount, gl.UNSIGNED_INT, 0);
    } else {
      for (const chunk of chunks) {
        if (chunk.firstIndex >= indexCount) break;
        this.bindVertices(program, source, chunk.baseVertex);
        gl.drawElements(gl.LINES, Math.min(chunk.count, indexCount - chunk.firstIndex), gl.UNSIGNED_SHORT, chunk.firstIndex * 2);
      }
    }
    disableAttributes(gl, program);
  }

  /** Wide lines and tubes: a quad per pair of consecutive vertices among the first `vertexCount` (pairs that join two tracts are culled). */
  private drawSegments(program: twgl.ProgramInfo, source: VertexSource, vertexCount: number): void {
    const instancing = this.options.instancing!;
    const instances = vertexCount - 1;
    if (instances <= 0) return;
    const gl = this.gl;
    const { vertices, scalars, selected } = source;
    const at = (vertex: number) => (vertex + PADDING_VERTICES) * FIBRE_VERTEX_BYTES;
    const position = (offset: number) => ({ buffer: vertices, numComponents: 4, type: gl.UNSIGNED_SHORT, normalize: true, stride: FIBRE_VERTEX_BYTES, offset });
    const colourFlags = (offset: number) => ({ buffer: vertices, numComponents: 4, type: gl.UNSIGNED_BYTE, normalize: true, stride: FIBRE_VERTEX_BYTES, offset });
    const perInstance: Record<string, twgl.AttribInfo> = {
      a_before: position(at(-1)),
      a_start: position(at(0)),
      a_end: position(at(1)),
      a_after: position(at(2)),
      a_startColourFlags: colourFlags(at(0) + 8),
      a_endColourFlags: colourFlags(at(1) + 8),
      // Two consecutive floats: the start's scalar and the end's.
      a_scalars: scalars
        ? { buffer: scalars, numComponents: 2, type: gl.FLOAT, stride: 4, offset: PADDING_VERTICES * 4 }
        : ({ value: [0, 0] } as unknown as twgl.AttribInfo),
      a_selected: selectedAttribute(gl, selected, PADDING_VERTICES),
    };
    twgl.setBuffersAndAttributes(gl, program, {
      numElements: 0,
      attribs: { ...perInstance, a_corner: { buffer: this.corners, numComponents: 2, type: gl.FLOAT } },
    });
    const divided: number[] = [];
    for (const name of Object.keys(perInstance)) {
      const location = program.attribLocations[name];
      if (location === undefined || (name === 'a_scalars' && !scalars) || (name === 'a_selected' && !selected)) continue;
      instancing.divisor(location, 1);
      divided.push(location);
    }
    instancing.drawArraysInstanced(gl.TRIANGLE_STRIP, 0, 4, instances);
    // Divisors are vertex-array state: the next pass's attributes at these locations read per vertex again.
    for (const location of divided) instancing.divisor(location, 0);
    disableAttributes(gl, program);
  }

  /**
   * WebGL2 wide lines and tubes: six corners (two triangles) per pair of consecutive vertices among the
   * first `vertexCount`, each corner fetching its segment's vertices from the buffer's texture copy by
   * gl_VertexID; without the textures (too many vertices for one texture), instanced quads.
   */
  private drawPulledSegments(shape: FibreShape, output: GeometryOutput, uniforms: Record<string, unknown>, buffers: FibreBuffers, source: VertexSource, vertexCount: number): void {
    const segments = vertexCount - 1;
    if (segments <= 0) return;
    const textures = buffers.vertexTextures(source);
    if (!textures) {
      this.drawSegments(this.use(shape, output, uniforms, false), source, vertexCount);
      return;
    }
    // With a selection, its texture copy too (instanced quads when it cannot be made).
    const selected = buffers.selectionTexture(source.vertices);
    if (source.selected && !selected) {
      this.drawSegments(this.use(shape, output, uniforms, false), source, vertexCount);
      return;
    }
    this.use(shape, output, {
      ...uniforms,
      u_vertexData: textures.vertices.texture,
      u_scalarData: textures.scalars?.texture ?? this.options.emptyTexture2d,
      u_pullScalars: textures.scalars !== null,
      u_selectedData: selected?.texture ?? this.options.emptyTexture2d,
      u_pullSelected: selected !== null,
    });
    this.gl.drawArrays(this.gl.TRIANGLES, 0, 6 * segments);
  }

  /** Endpoint dots: POINTS over the first `vertexCount` vertices; the shader culls all but each tract's ends. */
  private drawDots(program: twgl.ProgramInfo, source: VertexSource, vertexCount: number): void {
    if (vertexCount === 0) return;
    this.bindVertices(program, source, 0);
    this.gl.drawArrays(this.gl.POINTS, 0, vertexCount);
    disableAttributes(this.gl, program);
  }

  /**
   * Points the attributes at a vertex buffer so that index 0 is the vertex of index `baseIndex`: the
   * vertex itself, the ones before and after it (the buffer's padding vertices make both exist for
   * every drawn vertex), and its scalar (a constant 0 without scalars).
   */
  private bindVertices(program: twgl.ProgramInfo, { vertices: buffer, scalars, selected }: VertexSource, baseIndex: number): void {
    const gl = this.gl;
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
        a_scalar: scalars
          ? { buffer: scalars, numComponents: 1, type: gl.FLOAT, stride: 4, offset: baseVertex * 4 }
          : ({ value: [0] } as unknown as twgl.AttribInfo),
        a_selected: selectedAttribute(gl, selected, baseVertex),
      },
    });
  }
}

/** The `a_selected` attribute from a selection byte buffer starting at `vertex`, or the constant 1 (selected) without one. */
function selectedAttribute(gl: GL, selected: WebGLBuffer | null, vertex: number): twgl.AttribInfo {
  // NOTE: twgl sets a constant attribute for `value` (its types do not say so).
  return selected
    ? { buffer: selected, numComponents: 1, type: gl.UNSIGNED_BYTE, normalize: true, stride: 1, offset: vertex }
    : ({ value: [1] } as unknown as twgl.AttribInfo);
}

/** A vertex buffer (full or simplified), its scalars and the regions' selection bytes. */
export interface VertexSource {
  vertices: WebGLBuffer;
  scalars: WebGLBuffer | null;
  selected: WebGLBuffer | null;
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
