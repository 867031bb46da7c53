import * as twgl from 'twgl.js';
import type { Volume } from '../loaders/types.js';
import { BRICK_VOXELS, brickDistances, buildBrickGrid, occupiedBox, type BrickGrid, type TextureBox } from '../volume/brick-grid.js';
import { intensityStats, type IntensityWindow } from '../volume/intensity-window.js';
import { buildColourMosaic, buildMosaic, planMosaic, type MosaicLayout } from '../volume/mosaic.js';
import { volumeTextureData, type VolumeTextureFormat } from '../volume/volume-texture.js';
import { colourTexels } from '../volume/colour-volume.js';
import { testHooks } from '../test-hooks.js';
import type { GpuResourceRegistry } from './gpu-resources.js';

/** A volume on the GPU as the ray caster samples it. */
export interface VolumeSampler {
  /** A colour volume (RGBA8: its own colours, the largest channel as the intensity). */
  readonly colour: boolean;
  /** Uniforms that bind the volume and map its texels to windowed intensity for this window. */
  uniforms(window: IntensityWindow): Record<string, unknown>;
  dispose(): void;
}

let nextSamplerId = 0;

/** Relative margin that keeps a brick's range around its voxels once they are rounded to half floats (2^-11). */
const HALF_FLOAT_MARGIN = 2 ** -10;

/** Bytes per texel of each 3D texture format. */
const TEXEL_BYTES: Record<VolumeTextureFormat | 'rgba8', number> = { r8: 1, r16f: 2, r32f: 4, rgba8: 4 };

/** A colour volume's 3D texture: RGBA8 (colourTexels), and its A channel alone for the brick grid. */
function colourTextureData(volume: Volume): { format: 'rgba8'; width: number; height: number; depth: number; texels: Uint8Array; intensities: Uint8Array; rawPerTexel: number } {
  const [width, height, depth] = [volume.dims[0] ?? 1, volume.dims[1] ?? 1, volume.dims[2] ?? 1];
  const { texels, rawPerTexel } = colourTexels(volume);
  const intensities = new Uint8Array(texels.length / 4);
  for (let v = 0; v < intensities.length; v++) intensities[v] = texels[4 * v + 3]!;
  return { format: 'rgba8', width, height, depth, texels, intensities, rawPerTexel };
}

/**
 * WebGL2: frame 0 in a 3D texture with trilinear filtering and clamp-to-edge; the window and
 * scl_slope/inter are one multiply-add in the shader. Changing the window uploads only the bricks'
 * distances (brickDistances: one byte per 8³ voxels) for empty-space skipping.
 */
export class Texture3dSampler implements VolumeSampler {
  private readonly texture: WebGLTexture;
  private readonly rawPerTexel: number;
  /** Per-brick distance to the nearest brick the window does not map to zero (R8, nearest): the ray leaps over empty bricks. */
  private readonly bricks: WebGLTexture;
  private readonly brickCells: [number, number, number];
  private readonly brickCount: [number, number, number];
  private readonly grid: BrickGrid;
  /** occupiedBox of the window whose brick distances the texture holds. */
  private occupied: { scale: number; offset: number; box: TextureBox } | null = null;
  /** The texture's size in voxels (the grid overlays are resampled into). */
  readonly dims: [number, number, number];
  /** Tells this upload from any other (the overlay composite is redrawn for a new one). */
  readonly id = `volume-${nextSamplerId++}`;
  readonly colour: boolean;
  private readonly slope: number;
  private readonly inter: number;

  constructor(
    private readonly gl: WebGL2RenderingContext,
    private readonly registry: GpuResourceRegistry,
    volume: Volume,
    floatLinear: boolean,
    max3dTextureSize: number,
  ) {
    this.colour = (volume.components ?? 1) === 3;
    const data = this.colour ? colourTextureData(volume) : volumeTextureData(volume, floatLinear);
    // A colour volume's intensity is its largest channel, unscaled.
    this.slope = this.colour ? 1 : volume.slope;
    this.inter = this.colour ? 0 : volume.inter;
    if (Math.max(data.width, data.height, data.depth) > max3dTextureSize) {
      throw new RangeError(
        `a volume of ${data.width}×${data.height}×${data.depth} voxels exceeds this device's 3D texture limit of ${max3dTextureSize}`,
      );
    }
    const formats = {
      r8: { internalFormat: gl.R8, type: gl.UNSIGNED_BYTE, format: gl.RED },
      r16f: { internalFormat: gl.R16F, type: gl.FLOAT, format: gl.RED },
      r32f: { internalFormat: gl.R32F, type: gl.FLOAT, format: gl.RED },
      rgba8: { internalFormat: gl.RGBA8, type: gl.UNSIGNED_BYTE, format: gl.RGBA },
    } as const;
    const { internalFormat, type, format } = formats[data.format];
    gl.pixelStorei(gl.UNPACK_ALIGNMENT, 1);
    // auto: false with explicit filtering: twgl would otherwise build mipmaps (or pick NEAREST for floats).
    this.texture = twgl.createTexture(gl, {
      target: gl.TEXTURE_3D,
      width: data.width,
      height: data.height,
      depth: data.depth,
      internalFormat,
      format,
      type,
      src: data.texels,
      auto: false,
      minMag: gl.LINEAR,
      wrap: gl.CLAMP_TO_EDGE,
    });
    gl.pixelStorei(gl.UNPACK_ALIGNMENT, 4);
    registry.track('texture', this.texture, data.width * data.height * data.depth * TEXEL_BYTES[data.format]);
    this.rawPerTexel = data.rawPerTexel;
    const dims: [number, number, number] = [data.width, data.height, data.depth];
    this.dims = dims;
    const grid = brickRangesAsSampled(buildBrickGrid('intensities' in data ? data.intensities : data.texels, dims), data.format);
    if (testHooks.emptySpaceSkipping === 'skip-everything') grid.ranges.fill(-1e30);
    this.grid = grid;
    this.brickCount = grid.counts;
    this.brickCells = [dims[0] / BRICK_VOXELS, dims[1] / BRICK_VOXELS, dims[2] / BRICK_VOXELS];
    const [bx, by, bz] = grid.counts;
    this.bricks = twgl.createTexture(gl, {
      target: gl.TEXTURE_3D,
      width: bx,
      height: by,
      depth: bz,
      internalFormat: gl.R8,
      format: gl.RED,
      type: gl.UNSIGNED_BYTE,
      src: new Uint8Array(bx * by * bz),
      auto: false,
      minMag: gl.NEAREST,
      wrap: gl.CLAMP_TO_EDGE,
    });
    registry.track('texture', this.bricks, bx * by * bz);
  }

  uniforms(window: IntensityWindow): Record<string, unknown> {
    const width = window.max - window.min;
    const scale = (this.rawPerTexel * this.slope) / width;
    const offset = (this.inter - window.min) / width;
    const occupied = this.occupiedFor(scale, offset);
    return {
      u_volume: this.texture,
      u_texelToIntensity: [scale, offset],
      u_bricks: this.bricks,
      u_brickCells: this.brickCells,
      u_brickCount: this.brickCount,
      u_occupiedMin: occupied.min,
      u_occupiedMax: occupied.max,
      u_skipEmpty: testHooks.emptySpaceSkipping !== 'off',
    };
  }

  /**
   * The box of the bricks this window does not map to 0; a new window also uploads the bricks'
   * distances (one transform over the bricks, the box read from it, a texture of one byte per brick).
   */
  private occupiedFor(scale: number, offset: number): TextureBox {
    if (this.occupied?.scale !== scale || this.occupied.offset !== offset) {
      const gl = this.gl;
      const [bx, by, bz] = this.brickCount;
      gl.bindTexture(gl.TEXTURE_3D, this.bricks);
      gl.pixelStorei(gl.UNPACK_ALIGNMENT, 1);
      const distances = brickDistances(this.grid, scale, offset);
      const box = occupiedBox(distances, this.brickCount, this.dims);
      if (testHooks.emptySpaceSkipping === 'leap-too-far') distances.forEach((d, i) => (distances[i] = d > 0 ? d + 1 : 0));
      gl.texSubImage3D(gl.TEXTURE_3D, 0, 0, 0, 0, bx, by, bz, gl.RED, gl.UNSIGNED_BYTE, distances);
      gl.pixelStorei(gl.UNPACK_ALIGNMENT, 4);
      if (testHooks.emptySpaceSkipping === 'box-too-small') {
        for (let axis = 0; axis < 3; axis++) {
          box.min[axis] += BRICK_VOXELS / this.dims[axis]!;
          box.max[axis] -= BRICK_VOXELS / this.dims[axis]!;
        }
      }
      this.occupied = { scale, offset, box };
    }
    return this.occupied.box;
  }

  dispose(): void {
    this.registry.release(this.texture);
    this.registry.release(this.bricks);
  }
}

/**
 * The brick ranges in the units the shader reads the volume in: r8 texels read back as byte/255;
 * half floats round each voxel, so their ranges widen by the rounding's bound.
 */
function brickRangesAsSampled(grid: BrickGrid, format: VolumeTextureFormat | 'rgba8'): BrickGrid {
  const ranges = grid.ranges;
  for (let i = 0; i < ranges.length; i += 2) {
    if (format === 'r8' || format === 'rgba8') {
      ranges[i] = ranges[i]! / 255;
      ranges[i + 1] = ranges[i + 1]! / 255;
    } else if (format === 'r16f') {
      ranges[i] = ranges[i]! - Math.abs(ranges[i]!) * HALF_FLOAT_MARGIN;
      ranges[i + 1] = ranges[i + 1]! + Math.abs(ranges[i + 1]!) * HALF_FLOAT_MARGIN;
    }
  }
  return grid;
}

/** Margin around the window that the 8-bit mosaic also covers, as a fraction of the window's width. */
const MOSAIC_RANGE_MARGIN = 0.5;
/** A window narrower than this fraction of the stored range rebuilds the mosaic, to keep its precision. */
const MOSAIC_MIN_WINDOW_FRACTION = 0.25;

/**
 * WebGL1: frame 0 as 8 bits in a 2D mosaic (downsampled by a box filter when it does not fit
 * `maxSize`). The 8 bits cover the window widened by half its width on each side (within the
 * data's range), and the shader applies the window after interpolation as on WebGL2, so edges
 * where the data crosses the window look the same on both paths. A window outside that range, or
 * much narrower than it, rebuilds the mosaic; other window changes upload nothing. A colour volume
 * is an RGBA mosaic of the same bytes as WebGL2's RGBA8 texture (its largest channel in A), built once:
 * the window applies to A in the shader.
 */
export class MosaicSampler implements VolumeSampler {
  readonly colour: boolean;
  /** Tells this upload from any other (the overlay composite is redrawn for a new one). */
  readonly id = `volume-${nextSamplerId++}`;
  readonly layout: MosaicLayout;
  private readonly texture: WebGLTexture;
  private readonly dataRange: IntensityWindow;
  private stored: IntensityWindow | null = null;

  constructor(
    private readonly gl: WebGLRenderingContext,
    private readonly registry: GpuResourceRegistry,
    private readonly volume: Volume,
    private readonly maxSize: number,
  ) {
    this.colour = (volume.components ?? 1) === 3;
    this.layout = planMosaic(volume.dims, maxSize);
    const { textureWidth: width, textureHeight: height } = this.layout;
    if (this.colour) {
      const { texels, rawPerTexel } = buildColourMosaic(volume, maxSize);
      // A texel 0..1 holds the largest channel 0..rawPerTexel (255 for RGB24 bytes, 1 for vectors).
      this.dataRange = { min: 0, max: rawPerTexel };
      this.texture = this.createTexture(gl.RGBA, width, height, texels);
      registry.track('texture', this.texture, 4 * width * height);
      return;
    }
    const stats = intensityStats(volume);
    this.dataRange = { min: stats.min, max: stats.max };
    this.texture = this.createTexture(gl.LUMINANCE, width, height, null);
    registry.track('texture', this.texture, width * height);
  }

  private createTexture(format: number, width: number, height: number, texels: Uint8Array | null): WebGLTexture {
    const gl = this.gl;
    gl.pixelStorei(gl.UNPACK_ALIGNMENT, 1);
    const texture = twgl.createTexture(gl, { width, height, internalFormat: format, format, type: gl.UNSIGNED_BYTE, ...(texels ? { src: texels } : {}), auto: false, minMag: gl.LINEAR, wrap: gl.CLAMP_TO_EDGE });
    gl.pixelStorei(gl.UNPACK_ALIGNMENT, 4);
    return texture;
  }

  uniforms(window: IntensityWindow): Record<string, unknown> {
    if (this.colour) return this.layoutUniforms(this.dataRange, window);
    const wanted = this.rangeFor(window);
    const stored = this.stored;
    const widthWanted = window.max - window.min;
    if (!stored || wanted.min < stored.min || wanted.max > stored.max || widthWanted < (stored.max - stored.min) * MOSAIC_MIN_WINDOW_FRACTION) {
      this.upload(wanted);
    }
    return this.layoutUniforms(this.stored!, window);
  }

  /** The mosaic's uniforms, its texels 0..1 holding `range`, under `window`. */
  private layoutUniforms(range: IntensityWindow, window: IntensityWindow): Record<string, unknown> {
    const widthWanted = window.max - window.min;
    const { tileWidth, tileHeight, slices, columns, textureWidth, textureHeight, scale } = this.layout;
    return {
      u_mosaic: this.texture,
      u_volumeTexels: [tileWidth, tileHeight, slices],
      u_mosaicColumns: columns,
      u_mosaicTexels: [textureWidth, textureHeight],
      u_mosaicScale: scale,
      // texel t holds range.min + t * (range.max - range.min); the window maps that to 0..1.
      u_texelToIntensity: [(range.max - range.min) / widthWanted, (range.min - window.min) / widthWanted],
    };
  }

  dispose(): void {
    this.registry.release(this.texture);
  }

  /** The window widened by the margin, kept inside the data's range (which the window may exceed). */
  private rangeFor(window: IntensityWindow): IntensityWindow {
    const margin = (window.max - window.min) * MOSAIC_RANGE_MARGIN;
    const min = Math.max(this.dataRange.min, window.min - margin);
    const max = Math.min(this.dataRange.max, window.max + margin);
    return max > min ? { min, max } : { ...window };
  }

  private upload(range: IntensityWindow): void {
    const gl = this.gl;
    const { texels, layout } = buildMosaic(this.volume, range, this.maxSize);
    gl.pixelStorei(gl.UNPACK_ALIGNMENT, 1);
    twgl.setTextureFromArray(gl, this.texture, texels, {
      width: layout.textureWidth,
      height: layout.textureHeight,
      internalFormat: gl.LUMINANCE,
      format: gl.LUMINANCE,
      type: gl.UNSIGNED_BYTE,
      auto: false,
    });
    gl.pixelStorei(gl.UNPACK_ALIGNMENT, 4);
    this.stored = range;
  }
}
