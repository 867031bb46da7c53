import type { Volume } from '../loaders/types.js';
import type { MosaicLayout } from '../types.js';
import { colourTexels } from './colour-volume.js';
import type { IntensityWindow } from './intensity-window.js';

export type { MosaicLayout } from '../types.js';

/** Largest mosaic side used when the device allows more (the paper's 4096 for desktops). */
export const DEFAULT_MAX_MOSAIC_SIZE = 4096;
/** Largest box-filter factor tried per axis when a volume does not fit. */
const MAX_DOWNSAMPLE = 32;
/** Largest ratio between the box-filter factors of two axes that still counts as balanced. */
const MAX_FACTOR_RATIO = 2;

/** A mosaic: one 8-bit luminance texel per voxel (a colour volume's: four, RGBA), rows of `textureWidth`. */
export interface Mosaic {
  layout: MosaicLayout;
  texels: Uint8Array;
}

/** Best grid for tiles of w x h and `slices` slices inside maxSize², or null if none fits. */
export function mosaicGrid(w: number, h: number, slices: number, maxSize: number): { columns: number; rows: number } | null {
  const maxColumns = Math.floor(maxSize / w);
  const maxRows = Math.floor(maxSize / h);
  if (maxColumns < 1 || maxRows < 1 || maxColumns * maxRows < slices) return null;
  let best: { columns: number; rows: number; side: number; area: number } | null = null;
  for (let columns = 1; columns <= Math.min(maxColumns, slices); columns++) {
    const rows = Math.ceil(slices / columns);
    if (rows > maxRows) continue;
    const side = Math.max(columns * w, rows * h);
    const area = columns * w * rows * h;
    // The most compact texture: smallest longer side, then least area.
    if (!best || side < best.side || (side === best.side && area < best.area)) best = { columns, rows, side, area };
  }
  return best ? { columns: best.columns, rows: best.rows } : null;
}

/**
 * Chooses the layout for a volume of `dims` in a mosaic no larger than maxSize². When the volume
 * does not fit, it picks box-filter factors per axis: among those whose largest factor is at most
 * MAX_FACTOR_RATIO times the smallest (so slices do not turn into slabs), the ones that keep the
 * most voxels; ties go to the smaller in-plane factor (filter across slices first, as the paper's
 * 128 x 128 x 64), then to the smaller texture.
 */
export function planMosaic(dims: readonly number[], maxSize: number): MosaicLayout {
  const source: [number, number, number] = [dims[0] ?? 1, dims[1] ?? 1, dims[2] ?? 1];
  let best: { layout: MosaicLayout; key: number[] } | null = null;
  for (let fz = 1; fz <= MAX_DOWNSAMPLE; fz++) {
    for (let fy = 1; fy <= MAX_DOWNSAMPLE; fy++) {
      for (let fx = 1; fx <= MAX_DOWNSAMPLE; fx++) {
        const n = [Math.ceil(source[0] / fx), Math.ceil(source[1] / fy), Math.ceil(source[2] / fz)] as const;
        const grid = mosaicGrid(n[0], n[1], n[2], maxSize);
        if (!grid) continue;
        const ratio = Math.max(fx, fy, fz) / Math.min(fx, fy, fz);
        const balanced = ratio <= MAX_FACTOR_RATIO;
        // Lexicographic: balanced first (else least unbalanced), most voxels, in-plane detail, compact.
        const key = [balanced ? 0 : 1, balanced ? 0 : ratio, -(n[0] * n[1] * n[2]), Math.max(fx, fy), grid.columns * n[0] * grid.rows * n[1]];
        if (best && !lexicallyLess(key, best.key)) continue;
        best = {
          key,
          layout: {
            columns: grid.columns,
            rows: grid.rows,
            tileWidth: n[0],
            tileHeight: n[1],
            slices: n[2],
            textureWidth: grid.columns * n[0],
            textureHeight: grid.rows * n[1],
            padding: 0,
            downsample: [fx, fy, fz],
            sourceDims: source,
            scale: [source[0] / (fx * n[0]), source[1] / (fy * n[1]), source[2] / (fz * n[2])],
          },
        };
      }
    }
  }
  if (!best) throw new RangeError(`a ${source.join('×')} volume cannot be packed into a ${maxSize}² mosaic even at 1/${MAX_DOWNSAMPLE} resolution`);
  return best.layout;
}

function lexicallyLess(a: number[], b: number[]): boolean {
  for (let i = 0; i < a.length; i++) if (a[i] !== b[i]) return a[i]! < b[i]!;
  return false;
}

/**
 * Packs frame 0 of a volume into an 8-bit mosaic: each voxel scaled (raw·slope + inter), mapped from
 * `range` to 0..255 (clamped), box-filtered over its block when the layout downsamples. NaN and ±Inf
 * voxels count as the bottom of the range (the volume's lowest value once windowed, as on WebGL2).
 */
export function buildMosaic(volume: Volume, range: IntensityWindow, maxSize: number): Mosaic {
  const layout = planMosaic(volume.dims, maxSize);
  const { data, slope, inter } = volume;
  const a = slope / (range.max - range.min);
  const b = (inter - range.min) / (range.max - range.min);
  const windowed = (index: number) => {
    const v = data[index]! * a + b;
    // NaN and ±Inf land on 0, the bottom of the range, as the WebGL2 path draws them (docs/api.md).
    return v > 0 ? (v < 1 ? v : v === Infinity ? 0 : 1) : 0;
  };
  return { layout, texels: packMosaic(layout, 1, windowed) };
}

/**
 * Packs a colour volume (three components per voxel) into an RGBA mosaic of colourTexels' bytes
 * (R, G, B and their largest in A), box-filtered per channel when the layout downsamples; the window
 * does not change it (the shader applies it to A).
 */
export function buildColourMosaic(volume: Volume, maxSize: number): Mosaic & { rawPerTexel: number } {
  const layout = planMosaic(volume.dims, maxSize);
  const { texels, rawPerTexel } = colourTexels(volume);
  return { layout, texels: packMosaic(layout, 4, (index) => texels[index]! / 255), rawPerTexel };
}

/**
 * The mosaic's texels, `channels` a texel: texel (i, j) of tile k holds the mean over its source block
 * of read(voxel * channels + c) (each 0..1), as 0..255.
 */
function packMosaic(layout: MosaicLayout, channels: number, read: (index: number) => number): Uint8Array {
  const texels = new Uint8Array(layout.textureWidth * layout.textureHeight * channels);
  forEachMosaicTexel(layout, channels, read, (texel, c, mean) => (texels[texel * channels + c] = Math.round(mean * 255)));
  return texels;
}

/** Calls `write(texel, c, mean)` for each texel of the mosaic and channel: the mean over the texel's source block of read(voxel * channels + c). */
function forEachMosaicTexel(layout: MosaicLayout, channels: number, read: (index: number) => number, write: (texel: number, c: number, mean: number) => void): void {
  const [sx, sy, sz] = layout.sourceDims;
  const [fx, fy, fz] = layout.downsample;
  const { tileWidth: nx, tileHeight: ny, slices: nz, columns, textureWidth } = layout;
  const sums = new Float64Array(channels);
  const plane = sx * sy;
  for (let k = 0; k < nz; k++) {
    const tileX = (k % columns) * nx;
    const tileY = Math.floor(k / columns) * ny;
    const z0 = k * fz;
    const z1 = Math.min(sz, z0 + fz);
    for (let j = 0; j < ny; j++) {
      const y0 = j * fy;
      const y1 = Math.min(sy, y0 + fy);
      const rowStart = (tileY + j) * textureWidth + tileX;
      for (let i = 0; i < nx; i++) {
        const x0 = i * fx;
        const x1 = Math.min(sx, x0 + fx);
        sums.fill(0);
        for (let z = z0; z < z1; z++) {
          for (let y = y0; y < y1; y++) {
            const base = z * plane + y * sx;
            for (let x = x0; x < x1; x++) for (let c = 0; c < channels; c++) sums[c] += read((base + x) * channels + c);
          }
        }
        const count = (x1 - x0) * (y1 - y0) * (z1 - z0);
        for (let c = 0; c < channels; c++) write(rowStart + i, c, sums[c]! / count);
      }
    }
  }
}

/** Largest 16-bit code of a value mosaic (one code of 65535 left free so the range's rounding never clips). */
const VALUE_CODES = 65534;

/**
 * One frame of a one-value volume as 16 bits a voxel in a LUMINANCE_ALPHA mosaic (high byte in L, low
 * in A; the WebGL1 resample shader decodes and interpolates them), box-filtered when the
 * layout downsamples. value = code * step + lo; the range holds 0 exactly as a code (an overlay's
 * zero is "no value"), and NaN and ±Inf are stored as 0.
 */
export function buildValueMosaic(volume: Volume, maxSize: number): Mosaic & { step: number; lo: number } {
  const layout = planMosaic(volume.dims, maxSize);
  const { data, slope, inter } = volume;
  let [lo, hi] = [0, 0];
  const n = (volume.dims[0] ?? 1) * (volume.dims[1] ?? 1) * (volume.dims[2] ?? 1);
  const scaled = (index: number) => {
    const v = data[index]! * slope + inter;
    return Number.isFinite(v) ? v : 0;
  };
  for (let i = 0; i < n; i++) {
    const v = scaled(i);
    if (v < lo) lo = v;
    else if (v > hi) hi = v;
  }
  const step = hi > lo ? (hi - lo) / VALUE_CODES : 1;
  lo = -Math.round(-lo / step) * step;
  const texels = new Uint8Array(layout.textureWidth * layout.textureHeight * 2);
  forEachMosaicTexel(layout, 1, scaled, (texel, _c, mean) => {
    const code = Math.max(0, Math.min(65535, Math.round((mean - lo) / step)));
    texels[2 * texel] = code >> 8;
    texels[2 * texel + 1] = code & 255;
  });
  return { layout, texels, step, lo };
}

/**
 * One frame of a label volume as RGBA8 texels for nearest sampling: label l (the scaled value rounded;
 * NaN, ±Inf and negative labels are 0) in R + 256 G + 65536 B, exact below 2^24. Labels are never
 * averaged, so a volume that does not fit without downsampling is refused (RangeError).
 */
export function buildLabelMosaic(volume: Volume, maxSize: number): Mosaic {
  const layout = planMosaic(volume.dims, maxSize);
  if (layout.downsample.some((f) => f !== 1)) {
    throw new RangeError(`a label volume of ${layout.sourceDims.join('×')} voxels does not fit a ${maxSize}² mosaic without averaging its labels`);
  }
  const { data, slope, inter } = volume;
  const texels = new Uint8Array(layout.textureWidth * layout.textureHeight * 4);
  forEachMosaicTexel(layout, 1, (index) => data[index]! * slope + inter, (texel, _c, value) => {
    const label = Number.isFinite(value) ? Math.max(0, Math.min(2 ** 24 - 1, Math.round(value))) : 0;
    texels.set([label & 255, (label >> 8) & 255, label >> 16, 255], 4 * texel);
  });
  return { layout, texels };
}
