import assert from 'node:assert/strict';
import { test } from 'node:test';
import {
  BRICK_APRON_VOXELS,
  BRICK_VOXELS,
  MAX_BRICK_DISTANCE,
  brickDistances,
  buildBrickGrid,
  emptyBrickFraction,
  occupiedBox,
  type BrickGrid,
} from '../../../src/volume/brick-grid.js';
import { parseNifti } from '../../../src/loaders/nifti.js';
import { intensityStats } from '../../../src/volume/intensity-window.js';
import { readShared } from '../../helpers/shared-data.js';

/** A deterministic pseudo-random volume with an empty border, so that some bricks are empty. */
function blobVolume(dims: [number, number, number]): Float32Array {
  const [w, h, d] = dims;
  const data = new Float32Array(w * h * d);
  let seed = 12345;
  for (let z = 0; z < d; z++)
    for (let y = 0; y < h; y++)
      for (let x = 0; x < w; x++) {
        seed = (seed * 1103515245 + 12345) >>> 0;
        const inside = (x - w / 2) ** 2 + (y - h / 2) ** 2 + (z - d / 2) ** 2 < (Math.min(w, h, d) / 3) ** 2;
        data[x + w * (y + h * z)] = inside ? (seed % 1000) - 200 : 0;
      }
  return data;
}

/** Trilinear sample at texture coordinate p (0..1 per axis) with clamp-to-edge, as the GPU filters. */
function trilinear(data: Float32Array, dims: [number, number, number], p: [number, number, number]): number {
  const u = p.map((c, i) => c * dims[i]! - 0.5);
  const i0 = u.map((c) => Math.floor(c));
  const f = u.map((c, i) => c - i0[i]!);
  const at = (x: number, y: number, z: number) => {
    const [cx, cy, cz] = [x, y, z].map((c, i) => Math.min(dims[i]! - 1, Math.max(0, c)));
    return data[cx! + dims[0] * (cy! + dims[1] * cz!)]!;
  };
  let v = 0;
  for (let dz = 0; dz < 2; dz++)
    for (let dy = 0; dy < 2; dy++)
      for (let dx = 0; dx < 2; dx++) {
        const weight = (dx ? f[0]! : 1 - f[0]!) * (dy ? f[1]! : 1 - f[1]!) * (dz ? f[2]! : 1 - f[2]!);
        v += weight * at(i0[0]! + dx, i0[1]! + dy, i0[2]! + dz);
      }
  return v;
}

test('brick ranges equal the brute-force min/max over each brick and its apron, for dims that are not multiples of the brick', () => {
  const dims: [number, number, number] = [37, 20, 9];
  const data = blobVolume(dims);
  const grid = buildBrickGrid(data, dims);
  assert.deepEqual(grid.counts, [5, 3, 2]);
  for (let bz = 0; bz < 2; bz++)
    for (let by = 0; by < 3; by++)
      for (let bx = 0; bx < 5; bx++) {
        let lo = Infinity;
        let hi = -Infinity;
        const span = (b: number, n: number) => [Math.max(0, b * BRICK_VOXELS - BRICK_APRON_VOXELS), Math.min(n - 1, (b + 1) * BRICK_VOXELS + BRICK_APRON_VOXELS - 1)];
        const [x0, x1] = span(bx, dims[0]);
        const [y0, y1] = span(by, dims[1]);
        const [z0, z1] = span(bz, dims[2]);
        for (let z = z0!; z <= z1!; z++)
          for (let y = y0!; y <= y1!; y++)
            for (let x = x0!; x <= x1!; x++) {
              lo = Math.min(lo, data[x + dims[0] * (y + dims[1] * z)]!);
              hi = Math.max(hi, data[x + dims[0] * (y + dims[1] * z)]!);
            }
        const i = ((bz * 3 + by) * 5 + bx) * 2;
        assert.equal(grid.ranges[i], lo, `min of brick ${bx},${by},${bz}`);
        assert.equal(grid.ranges[i + 1], hi, `max of brick ${bx},${by},${bz}`);
      }
});

test('every trilinear sample inside a brick, and up to one voxel past it, lies within that brick\'s range', () => {
  const dims: [number, number, number] = [30, 26, 19];
  const data = blobVolume(dims);
  const grid = buildBrickGrid(data, dims);
  let seed = 7;
  const random = () => ((seed = (seed * 1664525 + 1013904223) >>> 0) / 2 ** 32);
  for (let n = 0; n < 20000; n++) {
    const p = [random(), random(), random()] as [number, number, number];
    const cell = p.map((c, i) => Math.min(grid.counts[i]! - 1, Math.floor((c * dims[i]!) / BRICK_VOXELS)));
    // Rounding in the shader may put a position up to a voxel outside the brick it was assigned.
    const jittered = p.map((c, i) => Math.min(1, Math.max(0, c + ((random() - 0.5) * 2) / dims[i]!))) as [number, number, number];
    const i = ((cell[2]! * grid.counts[1] + cell[1]!) * grid.counts[0] + cell[0]!) * 2;
    for (const q of [p, jittered]) {
      const v = trilinear(data, dims, q);
      assert.ok(v >= grid.ranges[i]! - 1e-3 && v <= grid.ranges[i + 1]! + 1e-3, `sample ${v} at ${q} outside [${grid.ranges[i]}, ${grid.ranges[i + 1]}]`);
    }
  }
});

test('most of the MNI T1 is empty space under its default window; a window below the background empties nothing', () => {
  const volume = parseNifti(readShared('volumes/mni_icbm152_t1_tal_nlin_sym_09a_converted.nii.gz'));
  const dims = volume.dims.slice(0, 3) as [number, number, number];
  const grid = buildBrickGrid(volume.data, dims);
  const { robust, min } = intensityStats(volume);
  const width = robust.max - robust.min;
  const fraction = emptyBrickFraction(grid, volume.slope / width, (volume.inter - robust.min) / width);
  assert.ok(fraction > 0.5 && fraction < 0.95, `empty fraction ${fraction}`);
  const below = { min: min - 10, max: robust.max };
  assert.equal(emptyBrickFraction(grid, volume.slope / (below.max - below.min), (volume.inter - below.min) / (below.max - below.min)), 0);
});

/** A grid of `counts` bricks whose non-empty ones (range 0..1) are `occupied` (x, y, z), the rest 0..0. */
function gridWith(counts: [number, number, number], occupied: [number, number, number][]): BrickGrid {
  const ranges = new Float32Array(counts[0] * counts[1] * counts[2] * 2);
  for (const [x, y, z] of occupied) ranges[((z * counts[1] + y) * counts[0] + x) * 2 + 1] = 1;
  return { counts, ranges };
}

test('brick distances are the brute-force Chebyshev distance to the nearest non-empty brick, capped', () => {
  const counts: [number, number, number] = [23, 7, 5];
  const occupied: [number, number, number][] = [[2, 1, 1], [20, 6, 4], [11, 3, 0]];
  const grid = gridWith(counts, occupied);
  const distances = brickDistances(grid, 1, 0);
  for (let z = 0; z < counts[2]; z++)
    for (let y = 0; y < counts[1]; y++)
      for (let x = 0; x < counts[0]; x++) {
        const nearest = Math.min(...occupied.map(([ox, oy, oz]) => Math.max(Math.abs(x - ox), Math.abs(y - oy), Math.abs(z - oz))));
        assert.equal(distances[(z * counts[1] + y) * counts[0] + x], Math.min(nearest, MAX_BRICK_DISTANCE), `brick ${x},${y},${z}`);
      }
  // The window decides what is empty: shifted below every range, nothing is; above, everything is.
  assert.ok(brickDistances(grid, 1, 0.5).every((d) => d === 0));
  assert.ok(brickDistances(grid, 1, -2).every((d) => d === MAX_BRICK_DISTANCE));
  // A long empty line reaches the cap.
  assert.equal(brickDistances(gridWith([40, 1, 1], [[0, 0, 0]]), 1, 0)[39], MAX_BRICK_DISTANCE);
});

test('the occupied box is the texture-space box of the non-empty bricks\' own voxels', () => {
  const dims: [number, number, number] = [37, 20, 9];
  const grid = gridWith([5, 3, 2], [[1, 0, 1], [3, 2, 1]]);
  const box = occupiedBox(brickDistances(grid, 1, 0), grid.counts, dims);
  assert.deepEqual(box.min, [8 / 37, 0, 8 / 9]);
  // The last brick along y and z is cut by the volume's edge.
  assert.deepEqual(box.max, [32 / 37, 1, 1]);
  const none = occupiedBox(brickDistances(grid, 1, -2), grid.counts, dims);
  assert.ok(none.min[0] > none.max[0], 'every brick empty: an empty box');
});

test('no sample of the blob volume outside its occupied box, nor in a brick of distance d > 0, is above the window', () => {
  const dims: [number, number, number] = [72, 56, 40];
  const data = blobVolume(dims);
  const grid = buildBrickGrid(data, dims);
  // Window: value -> (value - 700) / 100, so most of the blob is empty too.
  const scale = 1 / 100;
  const offset = -7;
  const distances = brickDistances(grid, scale, offset);
  const box = occupiedBox(distances, grid.counts, dims);
  assert.ok(distances.some((d) => d > 1), 'some bricks can be leapt over');
  let seed = 11;
  const random = () => ((seed = (seed * 1664525 + 1013904223) >>> 0) / 2 ** 32);
  let outside = 0;
  for (let n = 0; n < 20000; n++) {
    const p = [random(), random(), random()] as [number, number, number];
    const v = trilinear(data, dims, p) * scale + offset;
    const cell = p.map((c, i) => Math.min(grid.counts[i]! - 1, Math.floor((c * dims[i]!) / BRICK_VOXELS)));
    const d = distances[(cell[2]! * grid.counts[1] + cell[1]!) * grid.counts[0] + cell[0]!]!;
    const inBox = p.every((c, i) => c >= box.min[i]! && c <= box.max[i]!);
    if (!inBox) outside++;
    if (!inBox || d > 0) assert.ok(v <= 1e-9, `sample ${v} at ${p} (distance ${d}, in box ${inBox})`);
  }
  assert.ok(outside > 1000, `${outside} samples outside the box`);
});
