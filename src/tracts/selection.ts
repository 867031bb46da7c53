// Virtual dissection: which streamlines regions select (DSI Studio's semantics). A streamline is
// selected when it meets every `include` and every `endpoint` region and no `exclude` region; with no
// region every streamline is. "Meets" is tested on the polyline's segments, not only its points: a
// segment crossing a sphere between two points counts (closest point of the segment to the centre),
// a box by the slab test on the segment, a label volume by walking the voxels the segment crosses
// (Amanatides and Woo's traversal in the volume's voxel grid, voxel i spanning i - 1/2 .. i + 1/2).
// `endpoint`: the first or the last point lies inside. Points and regions are in world RAS+ mm.
// No DOM, no GPU: the parse worker and Node run it, and it is the tests' reference.
import type { Volume } from '../loaders/types.js';

/** A region's shape in world RAS+ mm. */
export type RegionShape =
  | { kind: 'sphere'; center: readonly [number, number, number]; radius: number }
  | { kind: 'box'; min: readonly [number, number, number]; max: readonly [number, number, number] }
  | {
      kind: 'labels';
      volume: Volume;
      /** The label values that form the region; null: every nonzero voxel. */
      labels: ReadonlySet<number> | null;
      /** World RAS+ mm -> voxel index (row-major 4x4): the inverse of the volume's affine (and any transform). */
      worldToVoxel: readonly number[];
    };

export type RegionMode = 'include' | 'exclude' | 'endpoint';

export interface Region {
  shape: RegionShape;
  mode: RegionMode;
}

/** Streamlines as the selection reads them: world RAS+ mm, streamline s = points offsets[s] .. offsets[s + 1] - 1. */
export interface SelectionTracts {
  points: Float32Array;
  offsets: Uint32Array;
}

/** Where a tract layer's points go in the world: its `transform` (column-major 4x4, or none), then `offsetMm`. */
export interface Placement {
  transform: ArrayLike<number> | null;
  offsetMm: readonly number[];
}

/** Points (x, y, z mm) placed in the world as `placement` says; the array itself when it moves nothing. */
export function placedPoints(source: Float32Array, { transform: t, offsetMm }: Placement): Float32Array {
  const [ox, oy, oz] = [offsetMm[0] ?? 0, offsetMm[1] ?? 0, offsetMm[2] ?? 0];
  if (!t && ox === 0 && oy === 0 && oz === 0) return source;
  const out = new Float32Array(source.length);
  for (let p = 0; p < source.length; p += 3) {
    const [x, y, z] = [source[p]!, source[p + 1]!, source[p + 2]!];
    if (t) {
      out[p] = t[0]! * x + t[4]! * y + t[8]! * z + t[12]! + ox;
      out[p + 1] = t[1]! * x + t[5]! * y + t[9]! * z + t[13]! + oy;
      out[p + 2] = t[2]! * x + t[6]! * y + t[10]! * z + t[14]! + oz;
    } else {
      out[p] = x + ox;
      out[p + 1] = y + oy;
      out[p + 2] = z + oz;
    }
  }
  return out;
}

/** How many streamlines a selection keeps. */
export function countSelected(selected: Uint8Array): number {
  let n = 0;
  for (let s = 0; s < selected.length; s++) if (selected[s]) n++;
  return n;
}

/** A 0/1 per streamline: 1 = selected. */
export function regionSelection(tracts: SelectionTracts, regions: readonly Region[]): Uint8Array {
  const count = Math.max(0, tracts.offsets.length - 1);
  const selected = new Uint8Array(count).fill(1);
  if (regions.length === 0) return selected;
  const tests = regions.map((region) => ({ mode: region.mode, test: regionTest(region.shape), bounds: regionBounds(region.shape) }));
  const { points, offsets } = tracts;
  for (let s = 0; s < count; s++) {
    const first = offsets[s]!;
    const last = offsets[s + 1]! - 1;
    if (last < first) {
      selected[s] = 0;
      continue;
    }
    const box = streamlineBox(points, first, last);
    let keep = true;
    for (const { mode, test, bounds } of tests) {
      const near = boxesMeet(box, bounds);
      let meets: boolean;
      if (mode === 'endpoint') meets = near && (test.contains(points, first) || test.contains(points, last));
      else meets = near && polylineMeets(test, points, first, last);
      if (mode === 'exclude' ? meets : !meets) {
        keep = false;
        break;
      }
    }
    selected[s] = keep ? 1 : 0;
  }
  return selected;
}

/** The indices of the selected streamlines, ascending. */
export function selectedIndices(mask: Uint8Array): Uint32Array {
  let n = 0;
  for (let i = 0; i < mask.length; i++) n += mask[i]!;
  const out = new Uint32Array(n);
  let k = 0;
  for (let i = 0; i < mask.length; i++) if (mask[i]) out[k++] = i;
  return out;
}

interface RegionTest {
  /** Point p (at points[3 p]) inside. */
  contains(points: Float32Array, p: number): boolean;
  /** The segment from point a to point b meets the region. */
  segment(points: Float32Array, a: number, b: number): boolean;
}

function polylineMeets(test: RegionTest, points: Float32Array, first: number, last: number): boolean {
  if (first === last) return test.contains(points, first);
  for (let p = first; p < last; p++) if (test.segment(points, p, p + 1)) return true;
  return false;
}

type Box = [number, number, number, number, number, number];

function streamlineBox(points: Float32Array, first: number, last: number): Box {
  const box: Box = [Infinity, Infinity, Infinity, -Infinity, -Infinity, -Infinity];
  for (let p = first; p <= last; p++) {
    for (let a = 0; a < 3; a++) {
      const v = points[3 * p + a]!;
      if (v < box[a]!) box[a] = v;
      if (v > box[3 + a]!) box[3 + a] = v;
    }
  }
  return box;
}

function boxesMeet(a: Box, b: Box): boolean {
  return a[0] <= b[3] && b[0] <= a[3] && a[1] <= b[4] && b[1] <= a[4] && a[2] <= b[5] && b[2] <= a[5];
}

/** The world box around a region (labelled voxels' cells for a label volume). */
function regionBounds(shape: RegionShape): Box {
  if (shape.kind === 'sphere') {
    const [x, y, z] = shape.center;
    const r = shape.radius;
    return [x - r, y - r, z - r, x + r, y + r, z + r];
  }
  if (shape.kind === 'box') return [...shape.min, ...shape.max] as Box;
  return labelBounds(shape);
}

function regionTest(shape: RegionShape): RegionTest {
  if (shape.kind === 'sphere') return sphereTest(shape.center, shape.radius);
  if (shape.kind === 'box') return boxTest(shape.min, shape.max);
  return labelTest(shape);
}

function sphereTest(center: readonly number[], radius: number): RegionTest {
  const [cx, cy, cz] = center as [number, number, number];
  const r2 = radius * radius;
  return {
    contains(points, p) {
      const dx = points[3 * p]! - cx;
      const dy = points[3 * p + 1]! - cy;
      const dz = points[3 * p + 2]! - cz;
      return dx * dx + dy * dy + dz * dz <= r2;
    },
    segment(points, a, b) {
      const ax = points[3 * a]!;
      const ay = points[3 * a + 1]!;
      const az = points[3 * a + 2]!;
      const dx = points[3 * b]! - ax;
      const dy = points[3 * b + 1]! - ay;
      const dz = points[3 * b + 2]! - az;
      const length2 = dx * dx + dy * dy + dz * dz;
      // The segment's point closest to the centre.
      let t = length2 > 0 ? ((cx - ax) * dx + (cy - ay) * dy + (cz - az) * dz) / length2 : 0;
      t = t < 0 ? 0 : t > 1 ? 1 : t;
      const ex = ax + t * dx - cx;
      const ey = ay + t * dy - cy;
      const ez = az + t * dz - cz;
      return ex * ex + ey * ey + ez * ez <= r2;
    },
  };
}

function boxTest(min: readonly number[], max: readonly number[]): RegionTest {
  return {
    contains(points, p) {
      for (let a = 0; a < 3; a++) {
        const v = points[3 * p + a]!;
        if (v < min[a]! || v > max[a]!) return false;
      }
      return true;
    },
    segment(points, a, b) {
      // The slab test, clipped to the segment (t in 0..1); boundaries count as inside.
      let enter = 0;
      let exit = 1;
      for (let axis = 0; axis < 3; axis++) {
        const origin = points[3 * a + axis]!;
        const d = points[3 * b + axis]! - origin;
        if (d === 0) {
          if (origin < min[axis]! || origin > max[axis]!) return false;
          continue;
        }
        let t0 = (min[axis]! - origin) / d;
        let t1 = (max[axis]! - origin) / d;
        if (t0 > t1) [t0, t1] = [t1, t0];
        if (t0 > enter) enter = t0;
        if (t1 < exit) exit = t1;
        if (enter > exit) return false;
      }
      return true;
    },
  };
}

/**
 * Whether voxel `v` (row-major index of frame 0) of a label volume holds one of `labels` (null: any
 * nonzero label): its scaled value, rounded to the nearest label; NaN and infinite values hold none.
 */
export function voxelHoldsLabel(volume: Volume, v: number, labels: ReadonlySet<number> | null): boolean {
  const value = volume.data[v]! * volume.slope + volume.inter;
  if (!Number.isFinite(value)) return false;
  const label = Math.round(value);
  return labels ? labels.has(label) : label !== 0;
}

/** A label volume's voxels holding the labels (1 in `inside`, in the grid's order) and their box of voxel indices, inclusive. */
export interface LabelMask {
  inside: Uint8Array;
  lo: number[];
  hi: number[];
}

/** The voxels of frame 0 holding `labels` (null: any nonzero value) as a 0/1 mask, with their index box (inclusive); null when none does. */
export function labelMask(volume: Volume, labels: ReadonlySet<number> | null): LabelMask | null {
  const dims = [volume.dims[0] ?? 1, volume.dims[1] ?? 1, volume.dims[2] ?? 1];
  const inside = new Uint8Array(dims[0]! * dims[1]! * dims[2]!);
  const lo = [Infinity, Infinity, Infinity];
  const hi = [-1, -1, -1];
  const table = labelTable(volume, labels);
  const { data } = volume;
  const holds = table?.holds;
  const offset = table?.offset ?? 0;
  for (let v = 0, k = 0; k < dims[2]!; k++) {
    for (let j = 0; j < dims[1]!; j++) {
      for (let i = 0; i < dims[0]!; i++, v++) {
        if (!(holds ? holds[data[v]! - offset] === 1 : voxelHoldsLabel(volume, v, labels))) continue;
        inside[v] = 1;
        if (i < lo[0]!) lo[0] = i;
        if (i > hi[0]!) hi[0] = i;
        if (j < lo[1]!) lo[1] = j;
        if (j > hi[1]!) hi[1] = j;
        if (k < lo[2]!) lo[2] = k;
        if (k > hi[2]!) hi[2] = k;
      }
    }
  }
  return hi[0]! < 0 ? null : { inside, lo, hi };
}

/** Raw values of 8- and 16-bit integer volumes, by type: the smallest, and how many there are. */
const SMALL_INTEGER_RANGES: Partial<Record<Volume['datatype'], { offset: number; size: number }>> = {
  uint8: { offset: 0, size: 256 },
  int8: { offset: -128, size: 256 },
  uint16: { offset: 0, size: 65536 },
  int16: { offset: -32768, size: 65536 },
};

/** For 8- and 16-bit integer data, voxelHoldsLabel for every raw value at once (raw - offset -> 0/1); else null. */
function labelTable(volume: Volume, labels: ReadonlySet<number> | null): { holds: Uint8Array; offset: number } | null {
  const range = (volume.components ?? 1) === 1 ? SMALL_INTEGER_RANGES[volume.datatype] : undefined;
  if (!range) return null;
  const probe: Volume = { ...volume, data: new Float64Array(1) };
  const holds = new Uint8Array(range.size);
  for (let r = 0; r < range.size; r++) {
    probe.data[0] = r + range.offset;
    holds[r] = voxelHoldsLabel(probe, 0, labels) ? 1 : 0;
  }
  return { holds, offset: range.offset };
}

/** Whether voxel (i, j, k) is part of a label region. */
function labelVoxelTest(shape: Extract<RegionShape, { kind: 'labels' }>): (i: number, j: number, k: number) => boolean {
  const { volume, labels } = shape;
  const [nx, ny, nz] = [volume.dims[0] ?? 1, volume.dims[1] ?? 1, volume.dims[2] ?? 1];
  return (i, j, k) => i >= 0 && j >= 0 && k >= 0 && i < nx && j < ny && k < nz && voxelHoldsLabel(volume, i + nx * (j + ny * k), labels);
}

function labelTest(shape: Extract<RegionShape, { kind: 'labels' }>): RegionTest {
  const m = shape.worldToVoxel;
  const inRegion = labelVoxelTest(shape);
  const toVoxel = (points: Float32Array, p: number, out: number[]) => {
    const x = points[3 * p]!;
    const y = points[3 * p + 1]!;
    const z = points[3 * p + 2]!;
    for (let r = 0; r < 3; r++) out[r] = m[4 * r]! * x + m[4 * r + 1]! * y + m[4 * r + 2]! * z + m[4 * r + 3]!;
  };
  const a = [0, 0, 0];
  const b = [0, 0, 0];
  return {
    contains(points, p) {
      toVoxel(points, p, a);
      return inRegion(Math.round(a[0]!), Math.round(a[1]!), Math.round(a[2]!));
    },
    segment(points, p, q) {
      toVoxel(points, p, a);
      toVoxel(points, q, b);
      return walkVoxels(a, b, inRegion);
    },
  };
}

/**
 * Walks the voxels the segment a -> b (continuous voxel coordinates, voxel i spanning i - 1/2 to
 * i + 1/2) passes through, in order, until `hit` says yes.
 */
export function walkVoxels(a: readonly number[], b: readonly number[], hit: (i: number, j: number, k: number) => boolean): boolean {
  const cell = [0, 1, 2].map((axis) => Math.round(a[axis]!));
  const end = [0, 1, 2].map((axis) => Math.round(b[axis]!));
  const d = [0, 1, 2].map((axis) => b[axis]! - a[axis]!);
  const stepOf = d.map((v) => (v > 0 ? 1 : v < 0 ? -1 : 0));
  // Parameter t (0..1 along the segment) of the next cell boundary per axis, and its spacing.
  const next = [0, 1, 2].map((axis) => (stepOf[axis] === 0 ? Infinity : (cell[axis]! + 0.5 * stepOf[axis]! - a[axis]!) / d[axis]!));
  const delta = [0, 1, 2].map((axis) => (stepOf[axis] === 0 ? Infinity : Math.abs(1 / d[axis]!)));
  // Bounded by the cells between the two ends (plus one per axis for rounding at boundaries).
  const budget = Math.abs(end[0]! - cell[0]!) + Math.abs(end[1]! - cell[1]!) + Math.abs(end[2]! - cell[2]!) + 3;
  for (let n = 0; n <= budget; n++) {
    if (hit(cell[0]!, cell[1]!, cell[2]!)) return true;
    if (cell[0] === end[0] && cell[1] === end[1] && cell[2] === end[2]) return false;
    const axis = next[0]! <= next[1]! ? (next[0]! <= next[2]! ? 0 : 2) : next[1]! <= next[2]! ? 1 : 2;
    if (next[axis]! > 1) return false;
    cell[axis]! += stepOf[axis]!;
    next[axis]! += delta[axis]!;
  }
  return false;
}

/** The world box of a label region's voxels (their cells), through the inverse of worldToVoxel. */
function labelBounds(shape: Extract<RegionShape, { kind: 'labels' }>): Box {
  const { volume } = shape;
  const [nx, ny, nz] = [volume.dims[0] ?? 1, volume.dims[1] ?? 1, volume.dims[2] ?? 1];
  const inRegion = labelVoxelTest(shape);
  const lo = [Infinity, Infinity, Infinity];
  const hi = [-Infinity, -Infinity, -Infinity];
  for (let k = 0; k < nz; k++) {
    for (let j = 0; j < ny; j++) {
      for (let i = 0; i < nx; i++) {
        if (!inRegion(i, j, k)) continue;
        if (i < lo[0]!) lo[0] = i;
        if (j < lo[1]!) lo[1] = j;
        if (k < lo[2]!) lo[2] = k;
        if (i > hi[0]!) hi[0] = i;
        if (j > hi[1]!) hi[1] = j;
        if (k > hi[2]!) hi[2] = k;
      }
    }
  }
  if (!Number.isFinite(lo[0]!)) return [Infinity, Infinity, Infinity, -Infinity, -Infinity, -Infinity];
  const voxelToWorld = invertRowMajor(shape.worldToVoxel);
  const box: Box = [Infinity, Infinity, Infinity, -Infinity, -Infinity, -Infinity];
  for (let c = 0; c < 8; c++) {
    const v = [c & 1 ? hi[0]! + 0.5 : lo[0]! - 0.5, c & 2 ? hi[1]! + 0.5 : lo[1]! - 0.5, c & 4 ? hi[2]! + 0.5 : lo[2]! - 0.5];
    for (let r = 0; r < 3; r++) {
      const w = voxelToWorld[4 * r]! * v[0]! + voxelToWorld[4 * r + 1]! * v[1]! + voxelToWorld[4 * r + 2]! * v[2]! + voxelToWorld[4 * r + 3]!;
      if (w < box[r]!) box[r] = w;
      if (w > box[3 + r]!) box[3 + r] = w;
    }
  }
  return box;
}

/** The inverse of an affine 4x4 (row-major, last row 0 0 0 1). */
export function invertRowMajor(m: readonly number[]): number[] {
  const [a, b, c, d, e, f, g, h, i] = [m[0]!, m[1]!, m[2]!, m[4]!, m[5]!, m[6]!, m[8]!, m[9]!, m[10]!];
  const det = a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g);
  const inv = [
    (e * i - f * h) / det,
    (c * h - b * i) / det,
    (b * f - c * e) / det,
    (f * g - d * i) / det,
    (a * i - c * g) / det,
    (c * d - a * f) / det,
    (d * h - e * g) / det,
    (b * g - a * h) / det,
    (a * e - b * d) / det,
  ];
  const t = [m[3]!, m[7]!, m[11]!];
  const out: number[] = [];
  for (let r = 0; r < 3; r++) {
    out.push(inv[3 * r]!, inv[3 * r + 1]!, inv[3 * r + 2]!, -(inv[3 * r]! * t[0]! + inv[3 * r + 1]! * t[1]! + inv[3 * r + 2]! * t[2]!));
  }
  out.push(0, 0, 0, 1);
  return out;
}
