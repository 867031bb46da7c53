import assert from 'node:assert/strict';
import { test } from 'node:test';
import { buildColourMosaic, buildLabelMosaic, buildMosaic, buildValueMosaic, mosaicGrid, planMosaic } from '../../../src/volume/mosaic.js';
import type { Volume } from '../../../src/loaders/types.js';

function ramp(dims: [number, number, number], value: (i: number, j: number, k: number) => number): Volume {
  const data = new Float32Array(dims[0] * dims[1] * dims[2]);
  for (let k = 0; k < dims[2]; k++) for (let j = 0; j < dims[1]; j++) for (let i = 0; i < dims[0]; i++) data[i + dims[0] * (j + dims[1] * k)] = value(i, j, k);
  return { dims, voxelSize: [1, 1, 1], datatype: 'float32', data, slope: 1, inter: 0, affine: [], header: {} };
}

test('256³ fits a 4096² mosaic whole, as 16 x 16 tiles (the paper)', () => {
  const layout = planMosaic([256, 256, 256], 4096);
  assert.deepEqual([layout.columns, layout.rows, layout.tileWidth, layout.tileHeight, layout.slices], [16, 16, 256, 256, 256]);
  assert.deepEqual(layout.downsample, [1, 1, 1]);
  assert.deepEqual([layout.textureWidth, layout.textureHeight], [4096, 4096]);
  assert.equal(layout.padding, 0);
});

test('256³ in a 1024² mosaic becomes 128 x 128 x 64 by a 2 x 2 x 4 box filter (the paper\'s mobile size)', () => {
  const layout = planMosaic([256, 256, 256], 1024);
  assert.deepEqual([layout.tileWidth, layout.tileHeight, layout.slices], [128, 128, 64]);
  assert.deepEqual(layout.downsample, [2, 2, 4]);
  assert.deepEqual([layout.columns, layout.rows], [8, 8]);
  assert.deepEqual(layout.scale, [1, 1, 1]);
});

test('the MNI grid (197 x 233 x 189) fits 4096² whole in a non-square grid', () => {
  const layout = planMosaic([197, 233, 189], 4096);
  assert.deepEqual(layout.downsample, [1, 1, 1]);
  assert.ok(layout.columns * layout.rows >= 189);
  assert.ok(layout.textureWidth <= 4096 && layout.textureHeight <= 4096);
  assert.notEqual(layout.columns, layout.rows);
  // Compact: no smaller longer side exists.
  const side = Math.max(layout.textureWidth, layout.textureHeight);
  for (let c = 1; c <= 20; c++) assert.ok(Math.max(c * 197, Math.ceil(189 / c) * 233) >= side || Math.ceil(189 / c) * 233 > 4096);
});

test('a slice count that is not a square leaves the last row partly empty', () => {
  const grid = mosaicGrid(10, 10, 7, 1000)!;
  assert.ok(grid.columns * grid.rows >= 7 && grid.columns * (grid.rows - 1) < 7);
  assert.deepEqual(mosaicGrid(10, 10, 7, 25), null, '7 slices of 10² do not fit in 25² (2 x 2 tiles)');
});

test('a volume that does not divide by the factors gets scale factors below 1 and box averages of partial blocks', () => {
  const layout = planMosaic([197, 233, 189], 1024);
  assert.ok(layout.textureWidth <= 1024 && layout.textureHeight <= 1024);
  for (let a = 0; a < 3; a++) {
    const n = [layout.tileWidth, layout.tileHeight, layout.slices][a]!;
    assert.equal(Math.ceil(layout.sourceDims[a]! / layout.downsample[a]!), n);
    assert.ok(Math.abs(layout.scale[a]! - layout.sourceDims[a]! / (layout.downsample[a]! * n)) < 1e-12);
    assert.ok(layout.scale[a]! <= 1);
  }
  // 3 x 2 x 2 is the balanced choice that keeps the most voxels (3 x 3 x 1 keeps more as 3:1 slabs).
  assert.deepEqual(layout.downsample, [3, 2, 2]);
  assert.deepEqual([layout.tileWidth, layout.tileHeight, layout.slices], [66, 117, 95]);
  for (let fz = 1; fz <= 4; fz++) {
    for (let fy = 1; fy <= 4; fy++) {
      for (let fx = 1; fx <= 4; fx++) {
        if (Math.max(fx, fy, fz) / Math.min(fx, fy, fz) > 2) continue;
        const n = [Math.ceil(197 / fx), Math.ceil(233 / fy), Math.ceil(189 / fz)];
        const fits = mosaicGrid(n[0]!, n[1]!, n[2]!, 1024) !== null;
        if (fits) assert.ok(n[0]! * n[1]! * n[2]! <= 66 * 117 * 95, `${fx},${fy},${fz} would keep more`);
      }
    }
  }
});

test('factors stay balanced: a thin-sliced small budget is not turned into slabs', () => {
  const layout = planMosaic([48, 40, 32], 128);
  assert.deepEqual(layout.downsample, [2, 2, 2], '1 x 1 x 6 would keep more voxels as 6:1 slabs');
});

test('texels: windowed to 8 bits, slice k at row floor(k / columns), column k mod columns; voxel (i, j) at texel (i, j)', () => {
  const volume = ramp([4, 3, 5], (i, j, k) => 10 * k + i + 100 * j);
  const { layout, texels } = buildMosaic(volume, { min: 0, max: 255 }, 12);
  // 2 x 3 tiles make an 8 x 9 texture, more compact than 3 x 2 (12 x 6).
  assert.deepEqual([layout.columns, layout.rows, layout.textureWidth, layout.textureHeight], [2, 3, 8, 9]);
  for (let k = 0; k < 5; k++) {
    for (let j = 0; j < 3; j++) {
      for (let i = 0; i < 4; i++) {
        const x = (k % 2) * 4 + i;
        const y = Math.floor(k / 2) * 3 + j;
        assert.equal(texels[y * layout.textureWidth + x], Math.min(255, 10 * k + i + 100 * j), `voxel ${i},${j},${k}`);
      }
    }
  }
  // The unused sixth tile (row 2, column 1) stays empty.
  assert.equal(texels[7 * layout.textureWidth + 4 + 1], 0);
});

test('the window clamps and scales: values below min are 0, above max 255; slope and inter apply first', () => {
  const volume = { ...ramp([3, 1, 1], (i) => i), slope: 100, inter: -50 }; // -50, 50, 150
  const { texels } = buildMosaic(volume, { min: 0, max: 100 }, 3);
  assert.deepEqual(Array.from(texels), [0, 128, 255]);
});

test('downsampling is a box filter (the mean of each block), never dropping slices', () => {
  // 4 x 2 x 4 voxels do not fit 4²; halving z (keeping in-plane detail) does: 2 slices of 4 x 2.
  const volume = ramp([4, 2, 4], (_i, _j, k) => (k % 2 === 0 ? 0 : 200) + _i);
  const { layout, texels } = buildMosaic(volume, { min: 0, max: 255 }, 4);
  assert.deepEqual(layout.downsample, [1, 1, 2]);
  // Each texel is the mean of an even (0 + i) and an odd (200 + i) slice: no slice was dropped.
  assert.deepEqual(Array.from(texels), [100, 101, 102, 103, 100, 101, 102, 103, 100, 101, 102, 103, 100, 101, 102, 103]);
  const volume2 = ramp([4, 4, 1], (i, j) => 40 * i + j);
  const small = buildMosaic(volume2, { min: 0, max: 255 }, 2);
  assert.deepEqual(small.layout.downsample, [2, 2, 1]);
  const means = [20.5, 100.5, 22.5, 102.5];
  Array.from(small.texels).forEach((t, n) => assert.ok(Math.abs(t - means[n]!) <= 0.5, `texel ${n}: ${t} vs mean ${means[n]}`));
});

test('NaN and ±Inf voxels count as the bottom of the range (as on WebGL2); a volume too large for any factor is refused', () => {
  const special = [NaN, Infinity, -Infinity, 255];
  const { texels } = buildMosaic(ramp([4, 1, 1], (i) => special[i]!), { min: 0, max: 255 }, 4);
  assert.deepEqual(Array.from(texels), [0, 0, 0, 255]);
  // A negative slope turns -Inf into +Inf after scaling: still the bottom.
  const flipped = { ...ramp([2, 1, 1], (i) => (i === 0 ? -Infinity : -255)), slope: -1 };
  assert.deepEqual(Array.from(buildMosaic(flipped, { min: 0, max: 255 }, 2).texels), [0, 255]);
  assert.throws(() => planMosaic([100000, 100000, 100000], 64), RangeError);
});

test('a colour volume packs into an RGBA mosaic of its bytes (largest channel in A), each channel box-filtered; the layout is the one-value one', () => {
  // 4 x 2 x 4 RGB24 voxels in a 4² mosaic: z halved, as for one value. Voxel (i, j, k): R = 10 i, G = 100 (k odd) or 0, B = 7.
  const n = 4 * 2 * 4;
  const data = new Uint8Array(3 * n);
  for (let k = 0; k < 4; k++) for (let j = 0; j < 2; j++) for (let i = 0; i < 4; i++) data.set([10 * i, k % 2 ? 100 : 0, 7], 3 * (i + 4 * (j + 2 * k)));
  const volume: Volume = { dims: [4, 2, 4], voxelSize: [1, 1, 1], datatype: 'rgb24', data, components: 3, slope: 1, inter: 0, affine: [], header: {} };
  const { layout, texels, rawPerTexel } = buildColourMosaic(volume, 4);
  assert.deepEqual(layout, planMosaic(volume.dims, 4));
  assert.equal(rawPerTexel, 255);
  assert.equal(texels.length, 4 * layout.textureWidth * layout.textureHeight);
  // Texel (i, j) of either tile: R 10 i, G the mean of 0 and 100, B 7; A the mean of each voxel's largest (max(10 i, 0, 7) and max(10 i, 100, 7)).
  for (let t = 0; t < texels.length / 4; t++) {
    const i = t % 4;
    const largest = (Math.max(10 * i, 7) + 100) / 2;
    assert.deepEqual(Array.from(texels.subarray(4 * t, 4 * t + 4)), [10 * i, 50, 7, Math.round(largest)], `texel ${t}`);
  }
});

/** The 16-bit code of texel t of a value mosaic (high byte first). */
const codeAt = (texels: Uint8Array, t: number) => texels[2 * t]! * 256 + texels[2 * t + 1]!;

test('a value mosaic holds 16 bits a voxel over the range, 0 exactly, NaN and Inf as 0', () => {
  // A z-map's values from -3 to 8, with a zero, a NaN and an Inf.
  const values = [-3, 0, 2.5, 8, NaN, Infinity, -1.25, 4];
  const volume = ramp([4, 2, 1], (i, j) => values[i + 4 * j]!);
  const { layout, texels, step, lo } = buildValueMosaic(volume, 64);
  assert.deepEqual(layout.downsample, [1, 1, 1]);
  assert.equal(texels.length, 2 * layout.textureWidth * layout.textureHeight);
  assert.ok(step <= 11 / 65534 + 1e-12 && step > 11 / 65536, `step ${step}`);
  for (let t = 0; t < values.length; t++) {
    const expected = Number.isFinite(values[t]!) ? values[t]! : 0;
    const decoded = codeAt(texels, t) * step + lo;
    assert.ok(Math.abs(decoded - expected) <= step / 2 + 1e-12, `voxel ${t}: ${decoded} vs ${expected}`);
  }
  // 0 is a code of its own, exactly.
  assert.equal(codeAt(texels, 1) * step + lo, 0);
  // Scaled values (slope 2, inter 1) and an all-positive range from 0.
  const scaled = buildValueMosaic({ ...ramp([2, 1, 1], (i) => i * 10), slope: 2, inter: 1 }, 64);
  assert.equal(scaled.lo, 0);
  for (const [t, v] of [[0, 1], [1, 21]] as const) assert.ok(Math.abs(codeAt(scaled.texels, t) * scaled.step - v) <= scaled.step / 2 + 1e-12, `scaled voxel ${t}`);
});

test('a value mosaic box-filters the values before coding them (the mean of the 16-bit values, not of the bytes)', () => {
  // 4 x 1 x 1 into a 2-texel-wide mosaic: each texel the mean of two voxels.
  const volume = ramp([4, 1, 1], (i) => [0, 1000, 3, 5][i]!);
  const { layout, texels, step, lo } = buildValueMosaic(volume, 2);
  assert.deepEqual(layout.downsample, [2, 1, 1]);
  assert.ok(Math.abs(codeAt(texels, 0) * step + lo - 500) <= step);
  assert.ok(Math.abs(codeAt(texels, 1) * step + lo - 4) <= step);
});

test('a label mosaic holds each label in R + 256 G + 65536 B, and refuses a volume it would have to average', () => {
  const labels = [0, 17, 53, 2035, 70000, -4, NaN, 2.6];
  const volume = ramp([4, 2, 1], (i, j) => labels[i + 4 * j]!);
  const { texels } = buildLabelMosaic(volume, 64);
  const decoded = Array.from({ length: 8 }, (_, t) => texels[4 * t]! + 256 * texels[4 * t + 1]! + 65536 * texels[4 * t + 2]!);
  assert.deepEqual(decoded, [0, 17, 53, 2035, 70000, 0, 0, 3]);
  assert.throws(() => buildLabelMosaic(ramp([8, 1, 1], () => 1), 4), (error: unknown) => error instanceof RangeError && /without averaging its labels/.test(error.message));
});
