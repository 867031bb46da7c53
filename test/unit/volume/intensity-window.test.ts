import assert from 'node:assert/strict';
import { test } from 'node:test';
import { intensityStats, parseWindow } from '../../../src/volume/intensity-window.js';
import { volumeTextureData } from '../../../src/volume/volume-texture.js';
import { parseNifti } from '../../../src/loaders/nifti.js';
import type { Volume } from '../../../src/loaders/types.js';
import { readGolden, readShared } from '../../helpers/shared-data.js';

function volume(data: Volume['data'], datatype: Volume['datatype'], extra: Partial<Volume> = {}): Volume {
  return { dims: [data.length, 1, 1], voxelSize: [1, 1, 1], datatype, data, slope: 1, inter: 0, affine: [], header: {}, ...extra };
}

test('the default window is the 0.5 %..99.5 % range of the scaled first frame', () => {
  const data = new Float32Array(10000).map((_, i) => i);
  const stats = intensityStats(volume(data, 'float32', { slope: 2, inter: 10 }));
  assert.equal(stats.min, 10);
  assert.equal(stats.max, 10 + 2 * 9999);
  assert.ok(Math.abs(stats.robust.min - (10 + 2 * 50)) < 2 * 3, `low ${stats.robust.min}`);
  assert.ok(Math.abs(stats.robust.max - (10 + 2 * 9950)) < 2 * 3, `high ${stats.robust.max}`);
});

test('cal_min..cal_max wins when the header sets a real window', () => {
  const stats = intensityStats(volume(new Uint8Array([0, 10, 200]), 'uint8', { header: { cal_min: 5, cal_max: 100 } }));
  assert.deepEqual(stats.robust, { min: 5, max: 100 });
});

test('NaN and Inf voxels are counted, not used; a constant volume gets a unit window', () => {
  const stats = intensityStats(volume(new Float32Array([NaN, 3, Infinity, 3, -Infinity]), 'float32'));
  assert.equal(stats.nonFinite, 3);
  assert.deepEqual(stats.robust, { min: 3, max: 4 });
});

test('the MNI T1 gets a window inside its stored range; only frame 0 of a 4D volume counts', () => {
  const path = 'volumes/mni_icbm152_t1_tal_nlin_sym_09a_converted.nii.gz';
  const stats = intensityStats(parseNifti(readShared(path)));
  const golden = readGolden(path);
  assert.equal(stats.min, golden.data.min);
  assert.equal(stats.max, golden.data.max);
  assert.ok(stats.robust.min >= golden.data.min && stats.robust.max <= golden.data.max && stats.robust.max > stats.robust.min);
  const dwi = parseNifti(readShared('volumes/small_64D.nii'));
  let frame0Max = 0;
  for (let i = 0; i < 1000; i++) frame0Max = Math.max(frame0Max, dwi.data[i]!);
  assert.equal(intensityStats(dwi).max, frame0Max);
});

test('parseWindow reads "min max" and refuses malformed text', () => {
  assert.deepEqual(parseWindow('10 200'), { min: 10, max: 200 });
  assert.deepEqual(parseWindow('200, 10'), { min: 10, max: 200 });
  assert.equal(parseWindow('10'), null);
  assert.equal(parseWindow('a b'), null);
  assert.equal(parseWindow('5 5'), null);
  assert.equal(parseWindow(''), null);
});

test('texture data: uint8 stays 8-bit unless it spans few levels; int16 beyond 2048 needs R32F, else R16F is exact; NaN becomes the lowest value', () => {
  const u8 = volumeTextureData(volume(new Uint8Array([1, 128, 255]), 'uint8'), true);
  assert.equal(u8.format, 'r8');
  assert.equal(u8.rawPerTexel, 255);
  // A 0/1 mask: 8-bit filtering (Mesa llvmpipe) would step between its two levels; floats ramp.
  const mask = volumeTextureData(volume(new Uint8Array([0, 1, 1, 0]), 'uint8'), true);
  assert.equal(mask.format, 'r16f');
  assert.equal(mask.rawPerTexel, 1);
  assert.deepEqual(Array.from(mask.texels), [0, 1, 1, 0]);
  assert.equal(mask.lossy, false);
  const small = volumeTextureData(volume(new Int16Array([-2048, 0, 2048]), 'int16'), true);
  assert.equal(small.format, 'r16f');
  assert.equal(small.lossy, false);
  const big = volumeTextureData(volume(new Int16Array([0, 3000]), 'int16'), true);
  assert.equal(big.format, 'r32f');
  assert.equal(big.lossy, false);
  const bigNoLinear = volumeTextureData(volume(new Int16Array([0, 3000]), 'int16'), false);
  assert.equal(bigNoLinear.format, 'r16f');
  assert.equal(bigNoLinear.lossy, true);
  const nan = volumeTextureData(volume(new Float32Array([NaN, 2, -1, Infinity]), 'float32'), true);
  assert.deepEqual(Array.from(nan.texels), [-1, 2, -1, -1]);
  const negativeSlope = volumeTextureData(volume(new Float32Array([NaN, 2, -1]), 'float32', { slope: -1 }), true);
  assert.deepEqual(Array.from(negativeSlope.texels), [2, 2, -1], 'lowest scaled value is the highest stored one');
});
