import * as twgl from 'twgl.js';
import resampleVert from '../../glsl/overlay-resample.vert';
import resampleFrag from '../../glsl/overlay-resample.frag';
import { COLORMAP_NAMES } from '../colour/colormaps.js';
import type { Volume } from '../loaders/types.js';
import { frameVoxelCount } from '../volume/intensity-window.js';
import { volumeTextureData } from '../volume/volume-texture.js';
import { colourTexels } from '../volume/colour-volume.js';
import type { OverlayFrameState } from './frame-state.js';
import type { GpuResourceRegistry } from './gpu-resources.js';
import { disableAttributes, trackedBufferInfo, trackedProgram } from './twgl-tracking.js';

/** Texels per row of a label colour texture (labels past it wrap to the next rows). */
export const LUT_WIDTH = 4096;
/** What one overlay puts on the GPU: one frame of its values, and for a label volume its colour table. */
export interface OverlayData {
  volume: Volume;
  frame: number;
  /** RGBA8 per label (label l at 4 l), labels not shown with alpha 0; null: a scalar overlay. */
  labelColours: Uint8Array | null;
}

/** One overlay on the GPU as a resample pass reads it (OverlaySource on WebGL2, OverlayMosaicSource on WebGL1). */
export interface OverlayUpload {
  /** Changes with every upload: the composite is redrawn when it does. */
  readonly version: number;
  /** Uploads what differs from what is on the GPU; throws RangeError if the device cannot hold it. */
  update(data: OverlayData): void;
  /** The resample shader's uniforms for the values and colour table. */
  uniforms(): Record<string, unknown>;
  dispose(): void;
}

/**
 * What both paths' overlay uploads share: one frame of values (the subclass's texture), uploaded
 * again only when the volume, frame or label mode changes, and a label colour texture.
 */
export abstract class OverlayUploadBase implements OverlayUpload {
  protected values: WebGLTexture | null = null;
  protected lut: WebGLTexture | null = null;
  protected uploaded: { volume: Volume; frame: number; labels: boolean; colour: boolean } | null = null;
  protected lutSize = 0;
  protected lutRows = 1;
  version = 0;

  constructor(
    protected readonly gl: WebGLRenderingContext | WebGL2RenderingContext,
    protected readonly registry: GpuResourceRegistry,
  ) {}

  update(data: OverlayData): void {
    const labels = data.labelColours !== null;
    const up = this.uploaded;
    if (!up || up.volume !== data.volume || up.frame !== data.frame || up.labels !== labels) {
      const colour = data.volume.components === 3;
      const { texture, bytes } = this.uploadValues(data.volume, data.frame, labels && !colour, colour);
      this.registry.release(this.values);
      this.values = this.registry.track('texture', texture, bytes);
      this.uploaded = { volume: data.volume, frame: data.frame, labels, colour };
    }
    if (labels) this.uploadLut(data.labelColours!);
    this.version++;
  }

  abstract uniforms(): Record<string, unknown>;

  /** One frame of values on the GPU: a colour overlay's colours, a label overlay's labels (nearest), else its values. */
  protected abstract uploadValues(volume: Volume, frame: number, labels: boolean, colour: boolean): { texture: WebGLTexture; bytes: number };

  dispose(): void {
    this.registry.release(this.values);
    this.registry.release(this.lut);
    this.values = null;
    this.lut = null;
    this.uploaded = null;
  }

  private uploadLut(colours: Uint8Array): void {
    const gl = this.gl;
    const size = colours.length / 4;
    const rows = Math.max(1, Math.ceil(size / LUT_WIDTH));
    const texels = new Uint8Array(LUT_WIDTH * rows * 4);
    texels.set(colours);
    const texture = twgl.createTexture(gl, { width: LUT_WIDTH, height: rows, format: gl.RGBA, type: gl.UNSIGNED_BYTE, src: texels, auto: false, minMag: gl.NEAREST, wrap: gl.CLAMP_TO_EDGE });
    this.registry.release(this.lut);
    this.lut = this.registry.track('texture', texture, texels.length);
    this.lutSize = size;
    this.lutRows = rows;
  }
}

/**
 * WebGL2: one overlay's frame of values in a 3D texture (scalars: the base volume's formats,
 * trilinear; labels: float32, nearest, exact up to 2^24) and a label colour texture.
 * Switching frames or labels uploads only what changed.
 */
export class OverlaySource extends OverlayUploadBase {
  texelToValue: [number, number] = [1, 0];

  constructor(
    protected override readonly gl: WebGL2RenderingContext,
    registry: GpuResourceRegistry,
    private readonly floatLinear: boolean,
    private readonly max3dTextureSize: number,
  ) {
    super(gl, registry);
  }

  uniforms(): Record<string, unknown> {
    return {
      u_values: this.values,
      u_lut: this.lut,
      u_lutWidth: LUT_WIDTH,
      u_lutSize: this.lutSize,
      u_labels: this.uploaded?.labels ?? false,
      u_rgb: this.uploaded?.colour ?? false,
      u_texelToValue: this.texelToValue,
    };
  }

  protected uploadValues(volume: Volume, frame: number, labels: boolean, colour: boolean): { texture: WebGLTexture; bytes: number } {
    const gl = this.gl;
    const [width, height, depth] = [volume.dims[0] ?? 1, volume.dims[1] ?? 1, volume.dims[2] ?? 1];
    if (Math.max(width, height, depth) > this.max3dTextureSize) {
      throw new RangeError(`an overlay of ${width}×${height}×${depth} voxels exceeds this device's 3D texture limit of ${this.max3dTextureSize}`);
    }
    let texture: WebGLTexture;
    let bytes: number;
    if (colour) {
      // Its own colours (RGBA8: R, G, B and their largest, the coverage), interpolated.
      const n = frameVoxelCount(volume);
      const { texels } = colourTexels({ ...volume, data: volume.data.subarray(frame * 3 * n, (frame + 1) * 3 * n) });
      texture = this.texture3d(width, height, depth, gl.RGBA8, gl.UNSIGNED_BYTE, texels, gl.LINEAR, gl.RGBA);
      bytes = n * 4;
      this.texelToValue = [1, 0];
    } else if (labels) {
      // Labels as their values, exactly (float32 holds every label up to 2^24), never interpolated.
      const n = frameVoxelCount(volume);
      const values = new Float32Array(n);
      const raw = volume.data;
      const offset = frame * n;
      for (let i = 0; i < n; i++) {
        const v = raw[offset + i]! * volume.slope + volume.inter;
        values[i] = Number.isFinite(v) ? Math.round(v) : 0;
      }
      texture = this.texture3d(width, height, depth, gl.R32F, gl.FLOAT, values, gl.NEAREST);
      bytes = n * 4;
      this.texelToValue = [1, 0];
    } else {
      const data = volumeTextureData(volume, this.floatLinear, frame);
      const formats = { r8: [gl.R8, gl.UNSIGNED_BYTE, 1], r16f: [gl.R16F, gl.FLOAT, 2], r32f: [gl.R32F, gl.FLOAT, 4] } as const;
      const [internalFormat, type, texelBytes] = formats[data.format];
      texture = this.texture3d(width, height, depth, internalFormat, type, data.texels, gl.LINEAR);
      bytes = width * height * depth * texelBytes;
      this.texelToValue = [data.rawPerTexel * volume.slope, volume.inter];
    }
    return { texture, bytes };
  }

  private texture3d(width: number, height: number, depth: number, internalFormat: number, type: number, src: ArrayBufferView, filter: number, format: number = this.gl.RED): WebGLTexture {
    const gl = this.gl;
    gl.pixelStorei(gl.UNPACK_ALIGNMENT, 1);
    // auto: false with explicit filtering: twgl would otherwise build mipmaps (or pick NEAREST for floats).
    const texture = twgl.createTexture(gl, { target: gl.TEXTURE_3D, width, height, depth, internalFormat, format, type, src: src as Float32Array, auto: false, minMag: filter, wrap: gl.CLAMP_TO_EDGE });
    gl.pixelStorei(gl.UNPACK_ALIGNMENT, 4);
    return texture;
  }
}

/** The overlays' colour for the ray caster and slices this frame: the uniforms that bind it. */
export interface OverlayColours {
  uniforms: Record<string, unknown>;
}

/**
 * The overlays' colour in a grid over the base volume's cube (the base's grid, or finer for finer
 * overlays): RGBA8, the overlays laid over each other, premultiplied. A 3D texture on WebGL2, a
 * mosaic on WebGL1. One per viewer; redrawn only when an overlay, its style or the base changes, so
 * the ray caster pays one texture read per sample for any number of overlays.
 */
export class OverlayComposite {
  texture: WebGLTexture | null = null;
  /** The texture's kind and size. */
  private shape = '';
  /** What the texture was drawn from (compared before each frame). */
  drawnFrom = '';

  constructor(private readonly registry: GpuResourceRegistry) {}

  /** The 3D texture at `dims` (a new one, undrawn, when the size changed). */
  ensure(gl: WebGL2RenderingContext, dims: [number, number, number]): WebGLTexture {
    return this.ensureShape(`3d:${dims.join('x')}`, dims[0] * dims[1] * dims[2] * 4, () => {
      const [width, height, depth] = dims;
      return twgl.createTexture(gl, { target: gl.TEXTURE_3D, width, height, depth, internalFormat: gl.RGBA8, format: gl.RGBA, type: gl.UNSIGNED_BYTE, auto: false, minMag: gl.LINEAR, wrap: gl.CLAMP_TO_EDGE });
    });
  }

  /** The 2D texture of a `width` x `height` mosaic (a new one, undrawn, when the size changed). */
  ensureMosaic(gl: WebGLRenderingContext, width: number, height: number): WebGLTexture {
    return this.ensureShape(`2d:${width}x${height}`, width * height * 4, () =>
      twgl.createTexture(gl, { width, height, format: gl.RGBA, type: gl.UNSIGNED_BYTE, auto: false, minMag: gl.LINEAR, wrap: gl.CLAMP_TO_EDGE }),
    );
  }

  private ensureShape(shape: string, bytes: number, create: () => WebGLTexture): WebGLTexture {
    if (this.texture && this.shape === shape) return this.texture;
    this.dispose();
    this.texture = this.registry.track('texture', create(), bytes);
    this.shape = shape;
    return this.texture;
  }

  dispose(): void {
    this.registry.release(this.texture);
    this.texture = null;
    this.shape = '';
    this.drawnFrom = '';
  }
}

/**
 * What both resample passes share: the composite is drawn again only when the base, an overlay's
 * upload or style, or the grid changed; the subclass draws it (one full-screen triangle per overlay
 * and layer of the grid, blended over the ones before).
 */
export abstract class OverlayResamplePass<Layout> {
  protected readonly program: twgl.ProgramInfo;
  protected readonly triangle: twgl.BufferInfo;
  protected readonly framebuffer: WebGLFramebuffer;
  /** Layers drawn so far (tests check that a frame with unchanged overlays draws none). */
  layersDrawn = 0;

  constructor(
    protected readonly gl: WebGLRenderingContext | WebGL2RenderingContext,
    registry: GpuResourceRegistry,
    shaders: { vertex: string; fragment: string },
    protected readonly colormaps: WebGLTexture,
    /** Bound to u_lut for scalar overlays (every sampler gets a texture). */
    protected readonly emptyTexture2d: WebGLTexture,
  ) {
    this.program = trackedProgram(gl, registry, shaders.vertex, shaders.fragment);
    this.triangle = trackedBufferInfo(gl, registry, { a_ndc: { numComponents: 2, data: new Float32Array([-1, -1, 3, -1, -1, 3]) } });
    this.framebuffer = registry.track('framebuffer', gl.createFramebuffer()!);
  }

  /**
   * The overlays' colour for this frame over a base grid of `layout` (`shape` names it), drawn again
   * only when what it is drawn from changed; null when no overlay is drawn.
   */
  update(composite: OverlayComposite, sources: ReadonlyMap<string, OverlayUpload>, overlays: readonly OverlayFrameState[], layout: Layout, shape: string, baseIdentity: string): OverlayColours | null {
    const drawn = overlays.filter((o) => sources.has(o.key));
    if (drawn.length === 0) {
      composite.dispose();
      return null;
    }
    const identity = `${baseIdentity}|${shape}|${drawn.map((o) => `${o.key}@${sources.get(o.key)!.version}:${JSON.stringify(o.style)}:${Array.from(o.baseToOverlay).join(',')}`).join('|')}`;
    const texture = this.ensure(composite, layout);
    if (composite.drawnFrom !== identity) {
      this.begin();
      const perOverlay = drawn.map((o) => {
        const uniforms: Record<string, unknown> = { ...sources.get(o.key)!.uniforms(), ...styleUniforms(o), u_baseToOverlay: o.baseToOverlay };
        uniforms.u_lut ??= this.emptyTexture2d;
        return uniforms;
      });
      this.draw(texture, layout, perOverlay);
      this.end();
      composite.drawnFrom = identity;
    }
    return { uniforms: this.colourUniforms(texture, layout) };
  }

  /** The composite's texture for `layout`. */
  protected abstract ensure(composite: OverlayComposite, layout: Layout): WebGLTexture;
  /** Draws every layer of the grid, each overlay over the ones before (the program and blending are set). */
  protected abstract draw(texture: WebGLTexture, layout: Layout, perOverlay: Record<string, unknown>[]): void;
  /** What binds the composite in the ray caster and the slices. */
  protected abstract colourUniforms(texture: WebGLTexture, layout: Layout): Record<string, unknown>;

  /** Draws one full-screen triangle per overlay into the bound layer. */
  protected drawOverlays(perOverlay: Record<string, unknown>[], layer: Record<string, unknown>): void {
    for (const uniforms of perOverlay) {
      twgl.setUniforms(this.program, uniforms);
      twgl.setUniforms(this.program, layer);
      this.gl.drawArrays(this.gl.TRIANGLES, 0, 3);
    }
    this.layersDrawn++;
  }

  private begin(): void {
    const gl = this.gl;
    gl.bindFramebuffer(gl.FRAMEBUFFER, this.framebuffer);
    gl.disable(gl.DEPTH_TEST);
    gl.disable(gl.CULL_FACE);
    gl.enable(gl.BLEND);
    // Premultiplied "over": a later overlay covers its opacity's share of the ones before.
    gl.blendFunc(gl.ONE, gl.ONE_MINUS_SRC_ALPHA);
    gl.clearColor(0, 0, 0, 0);
    gl.useProgram(this.program.program);
    twgl.setBuffersAndAttributes(gl, this.program, this.triangle);
    twgl.setUniforms(this.program, { u_colormaps: this.colormaps, u_colormapCount: COLORMAP_NAMES.length });
  }

  private end(): void {
    const gl = this.gl;
    gl.disable(gl.BLEND);
    disableAttributes(gl, this.program);
    gl.bindFramebuffer(gl.FRAMEBUFFER, null);
  }
}

/**
 * WebGL2: resamples the overlays into the composite 3D texture: for each layer k of the grid, one
 * full-screen triangle per overlay into that layer.
 */
export class OverlayPass extends OverlayResamplePass<[number, number, number]> {
  constructor(gl: WebGL2RenderingContext, registry: GpuResourceRegistry, colormaps: WebGLTexture, emptyTexture2d: WebGLTexture) {
    super(gl, registry, { vertex: resampleVert, fragment: resampleFrag }, colormaps, emptyTexture2d);
  }

  protected ensure(composite: OverlayComposite, dims: [number, number, number]): WebGLTexture {
    return composite.ensure(this.gl as WebGL2RenderingContext, dims);
  }

  protected draw(texture: WebGLTexture, dims: [number, number, number], perOverlay: Record<string, unknown>[]): void {
    const gl = this.gl as WebGL2RenderingContext;
    const [width, height, depth] = dims;
    gl.viewport(0, 0, width, height);
    twgl.setUniforms(this.program, { u_baseTexels: dims });
    for (let k = 0; k < depth; k++) {
      gl.framebufferTextureLayer(gl.FRAMEBUFFER, gl.COLOR_ATTACHMENT0, texture, 0, k);
      gl.clear(gl.COLOR_BUFFER_BIT);
      this.drawOverlays(perOverlay, { u_layer: k });
    }
    gl.framebufferTextureLayer(gl.FRAMEBUFFER, gl.COLOR_ATTACHMENT0, null, 0, 0);
  }

  protected colourUniforms(texture: WebGLTexture): Record<string, unknown> {
    return { u_overlayColours: texture };
  }
}

/** The resample shader's uniforms for one overlay's style. */
function styleUniforms(overlay: OverlayFrameState): Record<string, unknown> {
  const { style } = overlay;
  return {
    u_threshold: style.threshold,
    u_rangeMagnitude: style.range,
    u_positiveRow: style.positiveRow,
    u_negativeRow: style.negativeRow,
    u_opacity: style.opacity,
  };
}
