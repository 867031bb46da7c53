// Small synthetic volumes and tracts for the render tests: asymmetric along every axis, so that a
// flipped axis, a shifted sample or a slice read out of order changes the picture.
import type { Tractogram, Volume, VoxelType } from '../../../src/loaders/types.js';
import { buildMosaic } from '../../../src/volume/mosaic.js';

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
 * The volume the WebGL1 path draws with a mosaic of at most maxSize²: the builder's box-filtered
 * 8-bit texels (window 0..255) turned back into a uint8 volume covering the same world box.
 * Only for dims divisible by the factors (then the filtered grid covers exactly the source box).
 */
export function boxFiltered(volume: Volume, maxSize: number): Volume {
  const { layout, texels } = buildMosaic(volume, { min: 0, max: 255 }, maxSize);
  const { tileWidth: nx, tileHeight: ny, slices: nz, columns, textureWidth } = layout;
  const data = new Uint8Array(nx * ny * nz);
  for (let k = 0; k < nz; k++) {
    for (let j = 0; j < ny; j++) {
      const from = (Math.floor(k / columns) * ny + j) * textureWidth + (k % columns) * nx;
      data.set(texels.subarray(from, from + nx), (k * ny + j) * nx);
    }
  }
  const f = layout.downsample;
  const a = volume.affine;
  // New voxel i' is the block of source voxels i'f .. i'f + f - 1: centre at i'f + (f - 1) / 2.
  const affine = [...a];
  for (let row = 0; row < 3; row++) {
    let shift = 0;
    for (let c = 0; c < 3; c++) {
      affine[row * 4 + c] = a[row * 4 + c]! * f[c]!;
      shift += a[row * 4 + c]! * ((f[c]! - 1) / 2);
    }
    affine[row * 4 + 3] = a[row * 4 + 3]! + shift;
  }
  return { ...volume, dims: [nx, ny, nz], data, datatype: 'uint8', slope: 1, inter: 0, affine };
}
