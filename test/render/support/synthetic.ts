// Small synthetic volumes and tracts for the render tests: asymmetric along every axis, so that a
// flipped axis, a shifted sample or a slice read out of order changes the picture.
import type { Tractogram, Volume, VoxelType } from '../../../src/loaders/types.js';

/** Row-major 4x4 affine: voxel size `mm` along i, j, k, rotated `rotateDeg` around z, centred at the origin. */
export function affineFor(dims: number[], mm: [number, number, number], rotateDeg = 0, mirrorX = false): number[] {
  const r = (rotateDeg * Math.PI) / 180;
  const sx = mirrorX ? -mm[0] : mm[0];
  const cols = [
    [Math.cos(r) * sx, Math.sin(r) * sx, 0],
    [-Math.sin(r) * mm[1], Math.cos(r) * mm[1], 0],
    [0, 0, mm[2]],
  ];
  // Centre voxel (n-1)/2 at the origin.
  const centre = [0, 1, 2].map((row) => -[0, 1, 2].reduce((sum, c) => sum + cols[c]![row]! * ((dims[c]! - 1) / 2), 0));
  return [
    cols[0]![0]!, cols[1]![0]!, cols[2]![0]!, centre[0]!,
    cols[0]![1]!, cols[1]![1]!, cols[2]![1]!, centre[1]!,
    cols[0]![2]!, cols[1]![2]!, cols[2]![2]!, centre[2]!,
    0, 0, 0, 1,
  ];
}

/** Intensity 0..1 of a test volume at normalised position (x, y, z in 0..1). */
function pattern(x: number, y: number, z: number): number {
  // A soft ellipsoid with stripes, a bright block in one octant and a ramp along z.
  const dx = (x - 0.5) / 0.45;
  const dy = (y - 0.5) / 0.4;
  const dz = (z - 0.5) / 0.42;
  const r = Math.sqrt(dx * dx + dy * dy + dz * dz);
  let v = r < 1 ? 0.35 + 0.25 * Math.sin(9 * x + 5 * y) * Math.cos(7 * z) : 0;
  if (x > 0.62 && x < 0.85 && y > 0.55 && y < 0.8 && z > 0.15 && z < 0.45) v = 0.95;
  return Math.max(0, Math.min(1, v + 0.15 * z * (r < 1 ? 1 : 0)));
}

/** A synthetic volume of `type` (uint8 0..255, int16 0..3000, float32 0..1). */
export function syntheticVolume(
  type: VoxelType = 'uint8',
  dims: [number, number, number] = [40, 32, 24],
  mm: [number, number, number] = [2, 2.5, 3],
  rotateDeg = 0,
  mirrorX = false,
): Volume {
  const [nx, ny, nz] = dims;
  const n = nx * ny * nz;
  const scale = type === 'uint8' ? 255 : type === 'int16' ? 3000 : 1;
  const data = type === 'uint8' ? new Uint8Array(n) : type === 'int16' ? new Int16Array(n) : new Float32Array(n);
  for (let k = 0; k < nz; k++) {
    for (let j = 0; j < ny; j++) {
      for (let i = 0; i < nx; i++) {
        const v = pattern((i + 0.5) / nx, (j + 0.5) / ny, (k + 0.5) / nz) * scale;
        data[i + nx * (j + ny * k)] = type === 'float32' ? v : Math.round(v);
      }
    }
  }
  return {
    dims: [...dims],
    voxelSize: [...mm],
    datatype: type,
    data,
    slope: 1,
    inter: 0,
    affine: affineFor(dims, mm, rotateDeg, mirrorX),
    header: { format: 'synthetic' },
  };
}

/** A solid block of one intensity (0..1 of uint8) filling the cube: opaque at a high opacity. */
export function uniformVolume(value: number, dims: [number, number, number] = [16, 16, 16], mm: [number, number, number] = [4, 4, 4]): Volume {
  const n = dims[0] * dims[1] * dims[2];
  return {
    dims: [...dims],
    voxelSize: [...mm],
    datatype: 'uint8',
    data: new Uint8Array(n).fill(Math.round(value * 255)),
    slope: 1,
    inter: 0,
    affine: affineFor(dims, mm),
    header: { format: 'synthetic' },
  };
}

/** Tracts from polylines (RAS+ mm). */
export function tractsFrom(lines: [number, number, number][][]): Tractogram {
  const total = lines.reduce((sum, line) => sum + line.length, 0);
  const points = new Float32Array(total * 3);
  const offsets = new Uint32Array(lines.length + 1);
  let p = 0;
  lines.forEach((line, s) => {
    offsets[s] = p;
    for (const point of line) points.set(point, 3 * p++);
  });
  offsets[lines.length] = p;
  return { points, offsets, header: { format: 'synthetic' } };
}

/** A straight polyline from a to b with `segments` segments. */
export function straight(a: [number, number, number], b: [number, number, number], segments = 8): [number, number, number][] {
  return Array.from({ length: segments + 1 }, (_, i) => {
    const t = i / segments;
    return [a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t, a[2] + (b[2] - a[2]) * t] as [number, number, number];
  });
}

/**
 * A volume whose values reach the edges of every slice and differ from slice to slice, so that a
 * sample reading across a mosaic tile's edge (a tile bleed) picks up a visibly different value.
 */
export function edgeVolume(dims: [number, number, number] = [24, 20, 16], mm: [number, number, number] = [3, 3, 3]): Volume {
  const [nx, ny, nz] = dims;
  const data = new Uint8Array(nx * ny * nz);
  for (let k = 0; k < nz; k++) {
    for (let j = 0; j < ny; j++) {
      for (let i = 0; i < nx; i++) {
        const edge = i === 0 || j === 0 || i === nx - 1 || j === ny - 1;
        data[i + nx * (j + ny * k)] = edge ? (k % 2 === 0 ? 250 : 20) : 60 + 4 * k;
      }
    }
  }
  return { dims: [...dims], voxelSize: [...mm], datatype: 'uint8', data, slope: 1, inter: 0, affine: affineFor(dims, mm), header: { format: 'synthetic' } };
}

/**
 * A float32 volume with holes: the synthetic pattern lifted to 0.25..1 (so that its lowest finite
 * value is not 0 and a hole drawn as 0 would differ from one drawn as the lowest value), a block of
 * NaN voxels, a slab of +Inf and a few -Inf voxels, each inside the bright part of the volume.
 */
export function nanVolume(dims: [number, number, number] = [40, 32, 24], mm: [number, number, number] = [2, 2.5, 3]): Volume {
  const volume = syntheticVolume('float32', dims, mm);
  const [nx, ny] = dims;
  const data = volume.data as Float32Array;
  for (let i = 0; i < data.length; i++) data[i] = 0.25 + 0.75 * data[i]!;
  const set = (i: number, j: number, k: number, v: number) => (data[i + nx * (j + ny * k)] = v);
  for (let k = 8; k < 14; k++) for (let j = 10; j < 18; j++) for (let i = 12; i < 22; i++) set(i, j, k, NaN);
  for (let k = 16; k < 18; k++) for (let j = 6; j < 26; j++) for (let i = 6; i < 34; i++) set(i, j, k, Infinity);
  for (const [i, j, k] of [[30, 20, 6], [31, 20, 6], [8, 24, 18], [20, 4, 12]] as const) set(i, j, k, -Infinity);
  return volume;
}
