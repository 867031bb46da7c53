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
const LUT_WIDTH = 4096;
/** What one overlay puts on the GPU: one frame of its values, and for a label volume its colour table. */
export interface OverlayData {
  volume: Volume;
  frame: number;
  /** RGBA8 per label (label l at 4 l), labels not shown with alpha 0; null: a scalar overlay. */
  labelColours: Uint8Array | null;
}

/**
 * One overlay on the GPU: one frame of its values in a 3D texture (scalars: the base volume's
 * formats, trilinear; labels: float32, nearest, exact up to 2^24) and a label colour texture.
 * Switching frames or labels uploads only what changed.
 */
export class OverlaySource {
  private values: WebGLTexture | null = null;
  private lut: WebGLTexture | null = null;
  private uploaded: { volume: Volume; frame: number; labels: boolean; colour: boolean } | null = null;
  private lutSize = 0;
  texelToValue: [number, number] = [1, 0];
  /** Changes with every upload: the composite is redrawn when it does. */
  version = 0;

  constructor(
    private readonly gl: WebGL2RenderingContext,
    private readonly registry: GpuResourceRegistry,
    private readonly floatLinear: boolean,
    private readonly max3dTextureSize: number,
  ) {}

  /** Uploads what differs from what is on the GPU; throws RangeError if the device cannot hold it. */
  update(data: OverlayData): void {
    const labels = data.labelColours !== null;
    const up = this.uploaded;
    if (!up || up.volume !== data.volume || up.frame !== data.frame || up.labels !== labels) this.uploadValues(data.volume, data.frame, labels && data.volume.components !== 3);
    if (labels) this.uploadLut(data.labelColours!);
    this.version++;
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

  dispose(): void {
    this.registry.release(this.values);
    this.registry.release(this.lut);
    this.values = null;
    this.lut = null;
    this.uploaded = null;
  }

  private uploadValues(volume: Volume, frame: number, labels: boolean): void {
    const gl = this.gl;
    const [width, height, depth] = [volume.dims[0] ?? 1, volume.dims[1] ?? 1, volume.dims[2] ?? 1];
    if (Math.max(width, height, depth) > this.max3dTextureSize) {
      throw new RangeError(`an overlay of ${width}×${height}×${depth} voxels exceeds this device's 3D texture limit of ${this.max3dTextureSize}`);
    }
    let texture: WebGLTexture;
    let bytes: number;
    const colour = volume.components === 3;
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
    this.registry.release(this.values);
    this.values = this.registry.track('texture', texture, bytes);
    this.uploaded = { volume, frame, labels, colour };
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

/**
 * The overlays' colour in the base volume's grid: an RGBA8 3D texture of the base's size, the
 * overlays laid over each other, premultiplied. One per viewer; redrawn only when an overlay, its
 * style or the base changes, so the ray caster pays one texture read per sample for any number of overlays.
 */
export class OverlayComposite {
  texture: WebGLTexture | null = null;
  private dims: [number, number, number] = [0, 0, 0];
  /** What the texture was drawn from (compared before each frame). */
  drawnFrom = '';

  constructor(private readonly registry: GpuResourceRegistry) {}

  /** The texture at `dims` (a new one, undrawn, when the size changed). */
  ensure(gl: WebGL2RenderingContext, dims: [number, number, number]): WebGLTexture {
    if (this.texture && dims.every((d, i) => d === this.dims[i])) return this.texture;
    this.dispose();
    const [width, height, depth] = dims;
    const texture = twgl.createTexture(gl, { target: gl.TEXTURE_3D, width, height, depth, internalFormat: gl.RGBA8, format: gl.RGBA, type: gl.UNSIGNED_BYTE, auto: false, minMag: gl.LINEAR, wrap: gl.CLAMP_TO_EDGE });
    this.texture = this.registry.track('texture', texture, width * height * depth * 4);
    this.dims = [...dims];
    return texture;
  }

  dispose(): void {
    this.registry.release(this.texture);
    this.texture = null;
    this.drawnFrom = '';
  }
}

/**
 * Resamples the overlays into the base volume's grid on the GPU: for each layer k of the base grid,
 * one full-screen triangle per overlay into that layer of the composite texture, blended over the ones before.
 */
export class OverlayPass {
  private readonly program: twgl.ProgramInfo;
  private readonly triangle: twgl.BufferInfo;
  private readonly framebuffer: WebGLFramebuffer;
  /** Layers drawn so far (tests check that a frame with unchanged overlays draws none). */
  layersDrawn = 0;

  constructor(
    private readonly gl: WebGL2RenderingContext,
    registry: GpuResourceRegistry,
    private readonly colormaps: WebGLTexture,
    /** Bound to u_lut for scalar overlays (every sampler gets a texture). */
    private readonly emptyTexture2d: WebGLTexture,
  ) {
    this.program = trackedProgram(gl, registry, resampleVert, resampleFrag);
    this.triangle = trackedBufferInfo(gl, registry, { a_ndc: { numComponents: 2, data: new Float32Array([-1, -1, 3, -1, -1, 3]) } });
    this.framebuffer = registry.track('framebuffer', gl.createFramebuffer()!);
  }

  /**
   * The composite texture for this frame's overlays over a base grid of `dims`, drawn again only
   * when `identity` (the base, the overlays' uploads and styles) changed; null when none is drawn.
   */
  update(composite: OverlayComposite, sources: ReadonlyMap<string, OverlaySource>, overlays: readonly OverlayFrameState[], dims: [number, number, number], baseIdentity: string): WebGLTexture | null {
    const drawn = overlays.filter((o) => sources.has(o.key));
    if (drawn.length === 0) {
      composite.dispose();
      return null;
    }
    const identity = `${baseIdentity}|${dims.join('x')}|${drawn.map((o) => `${o.key}@${sources.get(o.key)!.version}:${JSON.stringify(o.style)}:${Array.from(o.baseToOverlay).join(',')}`).join('|')}`;
    const texture = composite.ensure(this.gl, dims);
    if (composite.drawnFrom === identity) return texture;
    this.draw(texture, sources, drawn, dims);
    composite.drawnFrom = identity;
    return texture;
  }

  private draw(texture: WebGLTexture, sources: ReadonlyMap<string, OverlaySource>, overlays: readonly OverlayFrameState[], dims: [number, number, number]): void {
    const gl = this.gl;
    const [width, height, depth] = dims;
    gl.bindFramebuffer(gl.FRAMEBUFFER, this.framebuffer);
    gl.viewport(0, 0, width, height);
    gl.disable(gl.DEPTH_TEST);
    gl.disable(gl.CULL_FACE);
    gl.enable(gl.BLEND);
    // Premultiplied "over": a later overlay covers its opacity's share of the ones before.
    gl.blendFunc(gl.ONE, gl.ONE_MINUS_SRC_ALPHA);
    gl.clearColor(0, 0, 0, 0);
    gl.useProgram(this.program.program);
    twgl.setBuffersAndAttributes(gl, this.program, this.triangle);
    twgl.setUniforms(this.program, { u_baseTexels: dims, u_colormaps: this.colormaps, u_colormapCount: COLORMAP_NAMES.length });
    const perOverlay = overlays.map((o) => {
      const uniforms: Record<string, unknown> = { ...sources.get(o.key)!.uniforms(), ...styleUniforms(o), u_baseToOverlay: o.baseToOverlay };
      uniforms.u_lut ??= this.emptyTexture2d;
      return uniforms;
    });
    for (let k = 0; k < depth; k++) {
      gl.framebufferTextureLayer(gl.FRAMEBUFFER, gl.COLOR_ATTACHMENT0, texture, 0, k);
      gl.clear(gl.COLOR_BUFFER_BIT);
      for (const uniforms of perOverlay) {
        twgl.setUniforms(this.program, uniforms);
        twgl.setUniforms(this.program, { u_layer: k });
        gl.drawArrays(gl.TRIANGLES, 0, 3);
      }
      this.layersDrawn++;
    }
    gl.framebufferTextureLayer(gl.FRAMEBUFFER, gl.COLOR_ATTACHMENT0, null, 0, 0);
    gl.disable(gl.BLEND);
    disableAttributes(gl, this.program);
    gl.bindFramebuffer(gl.FRAMEBUFFER, null);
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
