import type { Volume } from '../loaders/types.js';

/** Bins of the histogram the robust range is read from. */
const HISTOGRAM_BINS = 4096;
/** Fraction of voxels cut from each end of the histogram for the default window. */
export const ROBUST_TAIL_FRACTION = 0.005;

/** An intensity window in the volume's scaled units (value = raw * slope + inter). */
export interface IntensityWindow {
  min: number;
  max: number;
}

/** Statistics of the first frame after scaling, gathered in one pass. */
export interface IntensityStats {
  min: number;
  max: number;
  /** Default window: cal_min..cal_max when the header sets them, else the 0.5 %..99.5 % range. */
  robust: IntensityWindow;
  /** Voxels that are NaN or infinite. */
  nonFinite: number;
}

/** Number of voxels in one 3D frame. */
export function frameVoxelCount(volume: Volume): number {
  return (volume.dims[0] ?? 1) * (volume.dims[1] ?? 1) * (volume.dims[2] ?? 1);
}

/** Frames of a volume: 1 for 3D, the product of the dimensions past the third for 4D and more. */
export function volumeFrames(volume: Volume): number {
  return Math.max(1, Math.floor(volume.data.length / (frameVoxelCount(volume) * (volume.components ?? 1))));
}

/** Frame `frame` of a volume as a 3D volume of its own (the same buffer; a 3D volume's frame 0 is itself). */
export function volumeFrame(volume: Volume, frame: number): Volume {
  if (frame === 0 && volume.dims.length <= 3) return volume;
  const n = frameVoxelCount(volume) * (volume.components ?? 1);
  return { ...volume, dims: volume.dims.slice(0, 3), data: volume.data.subarray(frame * n, (frame + 1) * n) };
}

/** Range and robust window of frame 0 in scaled units; NaN/Inf voxels are counted, not used. */
export function intensityStats(volume: Volume): IntensityStats {
  const n = frameVoxelCount(volume);
  const { data, slope, inter } = volume;
  let rawMin = Infinity;
  let rawMax = -Infinity;
  let nonFinite = 0;
  for (let i = 0; i < n; i++) {
    const v = data[i]!;
    if (!Number.isFinite(v)) {
      nonFinite++;
      continue;
    }
    if (v < rawMin) rawMin = v;
    if (v > rawMax) rawMax = v;
  }
  if (rawMin > rawMax) return { min: 0, max: 0, robust: { min: 0, max: 1 }, nonFinite };
  const lo = Math.min(rawMin * slope + inter, rawMax * slope + inter);
  const hi = Math.max(rawMin * slope + inter, rawMax * slope + inter);

  const cal = calibratedWindow(volume.header);
  if (cal) return { min: lo, max: hi, robust: cal, nonFinite };
  if (hi === lo) return { min: lo, max: hi, robust: { min: lo, max: lo + 1 }, nonFinite };

  const histogram = new Uint32Array(HISTOGRAM_BINS);
  const binScale = (HISTOGRAM_BINS - 1) / (rawMax - rawMin);
  for (let i = 0; i < n; i++) {
    const v = data[i]!;
    if (Number.isFinite(v)) histogram[Math.floor((v - rawMin) * binScale)]!++;
  }
  const finite = n - nonFinite;
  const cut = finite * ROBUST_TAIL_FRACTION;
  const rawAt = (bin: number) => rawMin + bin / binScale;
  let low = 0;
  for (let seen = 0; low < HISTOGRAM_BINS - 1 && seen + histogram[low]! <= cut; low++) seen += histogram[low]!;
  let high = HISTOGRAM_BINS - 1;
  for (let seen = 0; high > 0 && seen + histogram[high]! <= cut; high--) seen += histogram[high]!;
  let a = rawAt(low) * slope + inter;
  let b = rawAt(high + 1) * slope + inter;
  if (a > b) [a, b] = [b, a];
  if (!(b > a)) return { min: lo, max: hi, robust: { min: lo, max: hi }, nonFinite };
  return { min: lo, max: hi, robust: { min: Math.max(a, lo), max: Math.min(b, hi) }, nonFinite };
}

/** cal_min..cal_max of a NIfTI header when they form a real window. */
function calibratedWindow(header: Record<string, unknown>): IntensityWindow | null {
  const min = Number(header.cal_min);
  const max = Number(header.cal_max);
  return Number.isFinite(min) && Number.isFinite(max) && max > min ? { min, max } : null;
}

/** Parses the `window` attribute ("min max"); null when absent or malformed. */
export function parseWindow(text: string | null | undefined): IntensityWindow | null {
  if (!text) return null;
  const parts = text.trim().split(/[\s,]+/).map(Number);
  if (parts.length !== 2 || !parts.every(Number.isFinite) || parts[0] === parts[1]) return null;
  return { min: Math.min(parts[0]!, parts[1]!), max: Math.max(parts[0]!, parts[1]!) };
}
