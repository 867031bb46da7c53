// The volume as docs/api.md ("Volume") and docs/architecture.md state it: where its texture cube
// sits in the world, trilinear sampling of the stored values with clamp-to-edge, NaN and ±Inf as the
// lowest finite value, and the WebGL1 path's 8-bit, box-filtered mosaic storage.
import type { Volume } from '../../../../src/loaders/types.js';
import { fromRowMajor, multiply, scaling, transformPoint, translation, type M4, type V3 } from './matrix.js';
import type { Box } from './camera.js';

/** docs/api.md: the 8-bit mosaic covers the window widened by this fraction of its width on each side. */
const MOSAIC_RANGE_MARGIN = 0.5;

export interface VolumePlacement {
  /** Texture coordinate (0..1 per axis) -> world mm. */
  textureToWorld: M4;
  /** Length in mm of the texture cube's longest edge. */
  longestEdgeMm: number;
  /** The cube's box in world mm (what the camera frames). */
  box: Box;
}

/** Texture coordinate p is voxel index p · dims − ½; `transform` (row-major) is `volume-transform`. */
export function placeVolume(volume: Volume, transform?: ArrayLike<number>): VolumePlacement {
  const [nx, ny, nz] = [volume.dims[0] ?? 1, volume.dims[1] ?? 1, volume.dims[2] ?? 1];
  let voxelToWorld = fromRowMajor(volume.affine);
  if (transform) voxelToWorld = multiply(fromRowMajor(transform), voxelToWorld);
  const textureToWorld = multiply(voxelToWorld, multiply(translation(-0.5, -0.5, -0.5), scaling(nx, ny, nz)));
  const edge = (axis: number) => Math.hypot(textureToWorld[axis * 4]!, textureToWorld[axis * 4 + 1]!, textureToWorld[axis * 4 + 2]!);
  const min: V3 = [Infinity, Infinity, Infinity];
  const max: V3 = [-Infinity, -Infinity, -Infinity];
  for (let c = 0; c < 8; c++) {
    const p = transformPoint(textureToWorld, c & 1, (c >> 1) & 1, (c >> 2) & 1);
    for (let a = 0; a < 3; a++) {
      min[a] = Math.min(min[a]!, p[a]!);
      max[a] = Math.max(max[a]!, p[a]!);
    }
  }
  return { textureToWorld, longestEdgeMm: Math.max(edge(0), edge(1), edge(2)), box: { min, max } };
}

/** A grid of scaled values (value = raw · slope + inter) that the ray caster samples. */
export interface ValueGrid {
  dims: [number, number, number];
  values: Float32Array;
  /** Texture coordinate of the source cube -> texture coordinate of this grid (1 unless a partial block grew it). */
  scale: [number, number, number];
}

/** Frame 0 as scaled values, NaN and ±Inf replaced by the lowest finite scaled value (0 when there is none). */
export function scaledValues(volume: Volume): ValueGrid {
  const dims: [number, number, number] = [volume.dims[0] ?? 1, volume.dims[1] ?? 1, volume.dims[2] ?? 1];
  const n = dims[0] * dims[1] * dims[2];
  // float32, as the GPU's textures: 16 M voxels stay 64 MB.
  const values = new Float32Array(n);
  let lowest = Infinity;
  for (let i = 0; i < n; i++) {
    const v = volume.data[i]! * volume.slope + volume.inter;
    values[i] = v;
    if (Number.isFinite(v) && v < lowest) lowest = v;
  }
  if (!Number.isFinite(lowest)) lowest = 0;
  for (let i = 0; i < n; i++) if (!Number.isFinite(values[i]!)) values[i] = lowest;
  return { dims, values, scale: [1, 1, 1] };
}

/** Finite range of the scaled values. */
function finiteRange(volume: Volume): { min: number; max: number } {
  let min = Infinity;
  let max = -Infinity;
  const n = (volume.dims[0] ?? 1) * (volume.dims[1] ?? 1) * (volume.dims[2] ?? 1);
  for (let i = 0; i < n; i++) {
    const v = volume.data[i]! * volume.slope + volume.inter;
    if (!Number.isFinite(v)) continue;
    if (v < min) min = v;
    if (v > max) max = v;
  }
  return min <= max ? { min, max } : { min: 0, max: 0 };
}

/**
 * What the WebGL1 path stores for `window`: values clamped to the window widened by half its width
 * (within the data's finite range), box-filtered by `factors` (block means, partial blocks averaging
 * what they have), quantised to 256 levels of that range.
 */
export function mosaicStorage(volume: Volume, window: { min: number; max: number }, factors: [number, number, number] = [1, 1, 1]): ValueGrid {
  const source = scaledValues(volume);
  const data = finiteRange(volume);
  const margin = (window.max - window.min) * MOSAIC_RANGE_MARGIN;
  let lo = Math.max(data.min, window.min - margin);
  let hi = Math.min(data.max, window.max + margin);
  if (!(hi > lo)) [lo, hi] = [window.min, window.max];
  const [sx, sy, sz] = source.dims;
  const [fx, fy, fz] = factors;
  const dims: [number, number, number] = [Math.ceil(sx / fx), Math.ceil(sy / fy), Math.ceil(sz / fz)];
  const values = new Float32Array(dims[0] * dims[1] * dims[2]);
  for (let k = 0; k < dims[2]; k++) {
    for (let j = 0; j < dims[1]; j++) {
      for (let i = 0; i < dims[0]; i++) {
        let sum = 0;
        let count = 0;
        for (let z = k * fz; z < Math.min(sz, (k + 1) * fz); z++) {
          for (let y = j * fy; y < Math.min(sy, (j + 1) * fy); y++) {
            for (let x = i * fx; x < Math.min(sx, (i + 1) * fx); x++) {
              sum += Math.min(hi, Math.max(lo, source.values[x + sx * (y + sy * z)]!));
              count++;
            }
          }
        }
        const level = Math.round(((sum / count - lo) / (hi - lo)) * 255);
        values[i + dims[0] * (j + dims[1] * k)] = lo + (level / 255) * (hi - lo);
      }
    }
  }
  return { dims, values, scale: [sx / (fx * dims[0]), sy / (fy * dims[1]), sz / (fz * dims[2])] };
}

/** Deliberate sampling mistakes (see ReferenceDefects). */
export interface SamplingDefects {
  halfTexelShift?: boolean;
  reversedSlices?: boolean;
  sliceOffByOne?: boolean;
  tileBleed?: boolean;
}

/** Trilinear sampler of `grid` at a texture coordinate of the source cube, clamp-to-edge. */
export function trilinearSampler(grid: ValueGrid, defects: SamplingDefects = {}): (x: number, y: number, z: number) => number {
  const [nx, ny, nz] = grid.dims;
  const { values } = grid;
  const at = (i: number, j: number, k: number) => {
    i = Math.min(nx - 1, Math.max(0, i));
    j = Math.min(ny - 1, Math.max(0, j));
    k = Math.min(nz - 1, Math.max(0, k));
    if (defects.reversedSlices) k = nz - 1 - k;
    if (defects.sliceOffByOne) k = Math.min(nz - 1, k + 1);
    return values[i + nx * (j + ny * k)]!;
  };
  if (defects.tileBleed) return bleedingMosaicSampler(grid, at);
  const shift = defects.halfTexelShift ? 0.5 : 0;
  const [scx, scy, scz] = grid.scale;
  if (!defects.reversedSlices && !defects.sliceOffByOne) {
    // The same filter with the clamping done once per axis and nothing allocated per sample: most of
    // a reference render's time is spent here.
    const plane = nx * ny;
    const clamp = (v: number, n: number) => (v < 0 ? 0 : v > n - 1 ? n - 1 : v);
    return (x, y, z) => {
      const u = x * scx * nx - 0.5 + shift;
      const v = y * scy * ny - 0.5 + shift;
      const w = z * scz * nz - 0.5 + shift;
      const fi = Math.floor(u);
      const fj = Math.floor(v);
      const fk = Math.floor(w);
      const fu = u - fi;
      const fv = v - fj;
      const fw = w - fk;
      const i0 = clamp(fi, nx);
      const i1 = clamp(fi + 1, nx);
      const j0 = clamp(fj, ny) * nx;
      const j1 = clamp(fj + 1, ny) * nx;
      const k0 = clamp(fk, nz) * plane;
      const k1 = clamp(fk + 1, nz) * plane;
      const a = values[i0 + j0 + k0]!;
      const c00 = a + (values[i1 + j0 + k0]! - a) * fu;
      const b = values[i0 + j1 + k0]!;
      const c10 = b + (values[i1 + j1 + k0]! - b) * fu;
      const c = values[i0 + j0 + k1]!;
      const c01 = c + (values[i1 + j0 + k1]! - c) * fu;
      const d = values[i0 + j1 + k1]!;
      const c11 = d + (values[i1 + j1 + k1]! - d) * fu;
      const c0 = c00 + (c10 - c00) * fv;
      const c1 = c01 + (c11 - c01) * fv;
      return c0 + (c1 - c0) * fw;
    };
  }
  return (x, y, z) => {
    const u = x * scx * nx - 0.5 + shift;
    const v = y * scy * ny - 0.5 + shift;
    const w = z * scz * nz - 0.5 + shift;
    const i = Math.floor(u);
    const j = Math.floor(v);
    const k = Math.floor(w);
    const fu = u - i;
    const fv = v - j;
    const fw = w - k;
    const lerp = (a: number, b: number, t: number) => a + (b - a) * t;
    const c00 = lerp(at(i, j, k), at(i + 1, j, k), fu);
    const c10 = lerp(at(i, j + 1, k), at(i + 1, j + 1, k), fu);
    const c01 = lerp(at(i, j, k + 1), at(i + 1, j, k + 1), fu);
    const c11 = lerp(at(i, j + 1, k + 1), at(i + 1, j + 1, k + 1), fu);
    return lerp(lerp(c00, c10, fv), lerp(c01, c11, fv), fw);
  };
}

/**
 * The mosaic grid docs/architecture.md describes: slice k at row ⌊k / columns⌋, column k mod columns;
 * of the grids that fit maxSize², the one with the smallest longer side, then the least area.
 */
export function mosaicColumns(w: number, h: number, slices: number, maxSize: number): number {
  let best: { columns: number; side: number; area: number } | null = null;
  for (let columns = 1; columns <= slices; columns++) {
    const rows = Math.ceil(slices / columns);
    if (columns * w > maxSize || rows * h > maxSize) continue;
    const side = Math.max(columns * w, rows * h);
    const area = columns * w * rows * h;
    if (!best || side < best.side || (side === best.side && area < best.area)) best = { columns, side, area };
  }
  if (!best) throw new RangeError('the volume does not fit the mosaic');
  return best.columns;
}

/**
 * A deliberately wrong mosaic sampler: bilinear over the whole mosaic image, clamped only at the
 * texture's edge, so samples near a tile's border mix in the neighbouring tile.
 */
function bleedingMosaicSampler(grid: ValueGrid, voxel: (i: number, j: number, k: number) => number) {
  const [nx, ny, nz] = grid.dims;
  const columns = mosaicColumns(nx, ny, nz, 4096);
  const textureWidth = columns * nx;
  const textureHeight = Math.ceil(nz / columns) * ny;
  const texel = (x: number, y: number) => {
    x = Math.min(textureWidth - 1, Math.max(0, x));
    y = Math.min(textureHeight - 1, Math.max(0, y));
    const column = Math.floor(x / nx);
    const row = Math.floor(y / ny);
    const k = row * columns + column;
    return k < nz ? voxel(x - column * nx, y - row * ny, k) : 0;
  };
  const slice = (u: number, v: number, k: number) => {
    const x = (k % columns) * nx + u - 0.5;
    const y = Math.floor(k / columns) * ny + v - 0.5;
    const x0 = Math.floor(x);
    const y0 = Math.floor(y);
    const fx = x - x0;
    const fy = y - y0;
    const top = texel(x0, y0) * (1 - fx) + texel(x0 + 1, y0) * fx;
    const bottom = texel(x0, y0 + 1) * (1 - fx) + texel(x0 + 1, y0 + 1) * fx;
    return top * (1 - fy) + bottom * fy;
  };
  return (x: number, y: number, z: number) => {
    const w = Math.min(nz - 1, Math.max(0, z * nz - 0.5));
    const k0 = Math.floor(w);
    const k1 = Math.min(k0 + 1, nz - 1);
    const f = w - k0;
    return slice(x * nx, y * ny, k0) * (1 - f) + slice(x * nx, y * ny, k1) * f;
  };
}

/** docs/api.md's share of voxels below and above the default window. */
const DEFAULT_WINDOW_TAIL = 0.005;

/**
 * The default window of docs/api.md (`window`): cal_min..cal_max when the header sets a real range,
 * else the 0.5 %–99.5 % range of the first frame's finite scaled values (here exact quantiles).
 */
export function defaultWindow(volume: Volume): { min: number; max: number } {
  const calMin = Number(volume.header.cal_min);
  const calMax = Number(volume.header.cal_max);
  if (Number.isFinite(calMin) && Number.isFinite(calMax) && calMax > calMin) return { min: calMin, max: calMax };
  const n = (volume.dims[0] ?? 1) * (volume.dims[1] ?? 1) * (volume.dims[2] ?? 1);
  if (['uint8', 'int8', 'uint16', 'int16'].includes(volume.datatype) && volume.slope !== 0) return integerQuantiles(volume, n);
  const values = new Float64Array(n);
  let count = 0;
  for (let i = 0; i < n; i++) {
    const v = volume.data[i]! * volume.slope + volume.inter;
    if (Number.isFinite(v)) values[count++] = v;
  }
  if (count === 0) return { min: 0, max: 1 };
  const sorted = values.subarray(0, count).sort();
  const lo = sorted[Math.floor(DEFAULT_WINDOW_TAIL * (count - 1))]!;
  const hi = sorted[Math.ceil((1 - DEFAULT_WINDOW_TAIL) * (count - 1))]!;
  if (hi > lo) return { min: lo, max: hi };
  return sorted[count - 1]! > sorted[0]! ? { min: sorted[0]!, max: sorted[count - 1]! } : { min: sorted[0]!, max: sorted[0]! + 1 };
}

/** The same quantiles by counting, for 8- and 16-bit integers (sorting 16 M values takes seconds). */
function integerQuantiles(volume: Volume, n: number): { min: number; max: number } {
  const offset = 32768;
  const counts = new Uint32Array(offset + 65536); // int16 down to -32768, uint16 up to 65535
  for (let i = 0; i < n; i++) counts[volume.data[i]! + offset]!++;
  // Rank r (0-based) of the scaled values, which run in raw order when slope > 0 and reversed otherwise.
  const rawAtRank = (rank: number) => {
    let seen = 0;
    for (let b = 0; b < counts.length; b++) {
      const bin = volume.slope > 0 ? b : counts.length - 1 - b;
      seen += counts[bin]!;
      if (seen > rank) return bin - offset;
    }
    return 0;
  };
  const scaled = (raw: number) => raw * volume.slope + volume.inter;
  const lo = scaled(rawAtRank(Math.floor(DEFAULT_WINDOW_TAIL * (n - 1))));
  const hi = scaled(rawAtRank(Math.ceil((1 - DEFAULT_WINDOW_TAIL) * (n - 1))));
  if (hi > lo) return { min: lo, max: hi };
  const first = scaled(rawAtRank(0));
  const last = scaled(rawAtRank(n - 1));
  return last > first ? { min: first, max: last } : { min: first, max: first + 1 };
}
