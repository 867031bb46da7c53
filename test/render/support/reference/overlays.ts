// Overlay volumes as docs/api.md ("Overlay volumes") states the rule, in float64 and written here
// again (nothing from src/): each overlay's colour at every voxel centre of the base volume's grid
// (through both affines; scalars trilinear, clamp-to-edge; labels at the nearest voxel), laid over
// each other in order, premultiplied, in 8 bits per channel as the GPU stores them; the ray caster
// and the slices then read that grid trilinearly and replace its alpha's share of Vrgb.
import type { Volume } from '../../../../src/loaders/types.js';
import { colormap, type Colormap } from './meshes.js';
import { invert, multiply, transformPoint, type V3 } from './matrix.js';
import { placeVolume, trilinearSampler, type ValueGrid } from './volume.js';

export interface ReferenceOverlay {
  data: Volume;
  frame?: number;
  colormap?: Colormap;
  /** Absent: negative values draw nothing. */
  negativeColormap?: Colormap;
  threshold?: number;
  /** Magnitudes; absent: threshold to the largest magnitude of the frame. */
  range?: [number, number];
  opacity?: number;
  /** A label volume: colour (0..255) per label; label 0 and labels not listed draw nothing. */
  labels?: Map<number, [number, number, number]>;
}

/** The value of voxel (i, j, k) of frame `frame`. */
function valueAt(volume: Volume, frame: number, i: number, j: number, k: number): number {
  const [nx, ny, nz] = [volume.dims[0]!, volume.dims[1]!, volume.dims[2]!];
  return volume.data[frame * nx * ny * nz + i + nx * (j + ny * k)]! * volume.slope + volume.inter;
}

/** One frame as a value grid (for trilinear sampling). */
function frameGrid(volume: Volume, frame: number): ValueGrid {
  const dims: [number, number, number] = [volume.dims[0]!, volume.dims[1]!, volume.dims[2]!];
  const n = dims[0] * dims[1] * dims[2];
  const values = new Float32Array(n);
  for (let i = 0; i < n; i++) values[i] = volume.data[frame * n + i]! * volume.slope + volume.inter;
  return { dims, values, scale: [1, 1, 1] };
}

const quantise = (v: number) => Math.round(Math.min(1, Math.max(0, v)) * 255) / 255;

/**
 * A colour volume (three components per voxel) as docs/api.md stores it: R, G, B in 8 bits (RGB24
 * bytes as they are; vectors |v| per axis clamped to 1, times 255) and their largest as A; grids in
 * the units the window reads (bytes for RGB24, 0..1 for vectors).
 */
export function colourChannels(volume: Volume): ValueGrid[] {
  const dims: [number, number, number] = [volume.dims[0]!, volume.dims[1]!, volume.dims[2]!];
  const n = dims[0] * dims[1] * dims[2];
  const rgb24 = volume.datatype === 'rgb24';
  const channels = [0, 1, 2, 3].map(() => new Float32Array(n));
  for (let v = 0; v < n; v++) {
    let largest = 0;
    for (let c = 0; c < 3; c++) {
      const byte = Math.min(255, Math.round(Math.abs(volume.data[3 * v + c]!) * (rgb24 ? 1 : 255)));
      channels[c]![v] = rgb24 ? byte : byte / 255;
      largest = Math.max(largest, byte);
    }
    channels[3]![v] = rgb24 ? largest : largest / 255;
  }
  return channels.map((values) => ({ dims, values, scale: [1, 1, 1] }));
}

/** Smallest voxel edge (mm) of a volume's affine. */
function smallestVoxelMm(volume: Volume): number {
  const a = volume.affine;
  return Math.min(...[0, 1, 2].map((c) => Math.hypot(a[c]!, a[4 + c]!, a[8 + c]!)));
}

/**
 * The overlays' colour in the grid they are resampled into (the base's cube, with the base's voxels
 * or as many as the finest overlay's voxels need along each edge): a sampler of premultiplied RGBA at a base texture point.
 */
export function overlaySampler(base: Volume, overlays: readonly ReferenceOverlay[]): (x: number, y: number, z: number) => [number, number, number, number] {
  const baseToWorld = placeVolume(base).textureToWorld;
  const finest = Math.min(...overlays.map((o) => smallestVoxelMm(o.data)));
  const [nx, ny, nz] = [0, 1, 2].map((a) => Math.max(base.dims[a]!, Math.ceil(Math.hypot(baseToWorld[4 * a]!, baseToWorld[4 * a + 1]!, baseToWorld[4 * a + 2]!) / finest - 1e-6))) as V3;
  const n = nx * ny * nz;
  const channels = [0, 1, 2, 3].map(() => new Float32Array(n));
  for (const overlay of overlays) {
    const volume = overlay.data;
    const frame = overlay.frame ?? 0;
    const dims = [volume.dims[0]!, volume.dims[1]!, volume.dims[2]!];
    const baseToOverlay = multiply(invert(placeVolume(volume).textureToWorld), baseToWorld);
    const colour = volume.components === 3 ? colourChannels(volume).map((g) => trilinearSampler({ ...g, values: g.values.map((v) => (volume.datatype === 'rgb24' ? v / 255 : v)) })) : null;
    const sample = colour ? () => 0 : trilinearSampler(frameGrid(volume, frame));
    let largest = 0;
    for (let i = 0; i < dims[0]! * dims[1]! * dims[2]!; i++) {
      const m = Math.abs(volume.data[frame * dims[0]! * dims[1]! * dims[2]! + i]! * volume.slope + volume.inter);
      if (Number.isFinite(m)) largest = Math.max(largest, m);
    }
    const threshold = overlay.threshold ?? 0;
    const [lo, hi] = overlay.range ?? [threshold, Math.max(largest, threshold)];
    const opacity = overlay.opacity ?? 1;
    for (let k = 0; k < nz; k++) {
      for (let j = 0; j < ny; j++) {
        for (let i = 0; i < nx; i++) {
          const q = transformPoint(baseToOverlay, (i + 0.5) / nx, (j + 0.5) / ny, (k + 0.5) / nz);
          if (q.some((c) => c < 0 || c > 1)) continue;
          let rgb: V3 | null = null;
          let alpha = opacity;
          if (colour) {
            // Its own colour, premultiplied by its largest channel (the coverage).
            const [r, g, b, a] = colour.map((s) => s(q[0], q[1], q[2]));
            const at = i + nx * (j + ny * k);
            const cover = quantise(a! * opacity);
            for (const [c, value] of [r!, g!, b!].entries()) channels[c]![at] = quantise(quantise(value * opacity) + channels[c]![at]! * (1 - cover));
            channels[3]![at] = quantise(cover + channels[3]![at]! * (1 - cover));
            continue;
          } else if (overlay.labels) {
            const [vi, vj, vk] = q.map((c, a) => Math.min(dims[a]! - 1, Math.floor(c * dims[a]!)));
            const label = Math.round(valueAt(volume, frame, vi!, vj!, vk!));
            const colour = label > 0 ? overlay.labels.get(label) : undefined;
            if (colour) rgb = colour.map((c) => c / 255) as V3;
          } else {
            const value = sample(q[0], q[1], q[2]);
            const map = value > 0 ? (overlay.colormap ?? 'hot') : overlay.negativeColormap;
            if (value !== 0 && Math.abs(value) >= threshold && map) rgb = colormap(map, hi > lo ? (Math.abs(value) - lo) / (hi - lo) : 1);
          }
          if (!rgb) continue;
          alpha = quantise(alpha);
          const at = i + nx * (j + ny * k);
          for (let c = 0; c < 3; c++) channels[c]![at] = quantise(quantise(rgb[c]! * alpha) + channels[c]![at]! * (1 - alpha));
          channels[3]![at] = quantise(alpha + channels[3]![at]! * (1 - alpha));
        }
      }
    }
  }
  const samplers = channels.map((values) => trilinearSampler({ dims: [nx, ny, nz], values, scale: [1, 1, 1] }));
  return (x, y, z) => samplers.map((s) => s(x, y, z)) as [number, number, number, number];
}
