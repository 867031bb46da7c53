import assert from 'node:assert/strict';
import { test } from 'node:test';
import { mat4 } from 'gl-matrix';
import { detailLevelFor, levelVoxelBox, visibleTextureBox } from '../../../src/volume/view-region.js';
import type { OmeZarrImage, OmeZarrLevel } from '../../../src/volume/ome-zarr.js';

/** Texture space to clip space without perspective (w = 1 everywhere): clip = scale * t + offset per axis. */
function affineClip(scale: [number, number, number], offset: [number, number, number]): mat4 {
  const m = mat4.create();
  mat4.translate(m, m, offset);
  mat4.scale(m, m, scale);
  return m;
}

test('the whole cube in view: the whole cube', () => {
  assert.deepEqual(visibleTextureBox(affineClip([2, 2, 1], [-1, -1, 0]), 0.5), { min: [0, 0, 0], max: [1, 1, 1] });
});

test('a view of the cube\'s left half in x and its lower quarter in y: those blocks (and the ones touching the edge), every k', () => {
  // clip x = 4 t - 1 (t <= 0.5 on screen), clip y = 8 t - 1 (t <= 0.25); a block whose face lies on the viewport's edge counts.
  const box = visibleTextureBox(affineClip([4, 8, 1], [-1, -1, 0]), 0.5)!;
  assert.deepEqual(box, { min: [0, 0, 0], max: [0.5 + 1 / 16, 0.25 + 1 / 16, 1] });
});

test('nothing in view: null; blocks behind the near plane are not seen', () => {
  assert.equal(visibleTextureBox(affineClip([1, 1, 1], [5, 5, 0]), 0.5), null);
  // A perspective camera at texture (0.5, 0.5, 0.25) looking towards +k: w = k - 0.25, x and y as seen.
  const view = mat4.fromValues(1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 1, -0.5, -0.5, 0, -0.25);
  const box = visibleTextureBox(view, 0.01)!;
  // The blocks before k = 0.25 lie behind the near plane.
  assert.equal(box.min[2], 0.25);
  assert.equal(box.max[2], 1);
});

test('levelVoxelBox: the voxels covering a world box, padded by one, clamped', () => {
  // 2 mm voxels from -10 mm.
  const level = { dims: [20, 20, 20], affine: [2, 0, 0, -10, 0, 2, 0, -10, 0, 0, 2, -10, 0, 0, 0, 1] };
  // World 0..4 mm: voxels 5 (spans 9..11 → centre 0) .. 7 (centre 4); padded: 4..8, [4, 9).
  assert.deepEqual(levelVoxelBox(level, [0, 0, 0], [4, 4, 4]), { min: [4, 4, 4], max: [9, 9, 9] });
  assert.deepEqual(levelVoxelBox(level, [-100, 0, 0], [100, 4, 4], 0), { min: [0, 5, 5], max: [20, 8, 8] });
  assert.equal(levelVoxelBox(level, [100, 0, 0], [110, 4, 4]), null);
});

function level(n: number, mm: number): OmeZarrLevel {
  return {
    path: `s${mm}`,
    shape: [n, n, n],
    chunks: [32, 32, 32],
    dtype: 'uint8',
    dims: [n, n, n],
    voxelSize: [mm, mm, mm],
    affine: [mm, 0, 0, 0, 0, mm, 0, 0, 0, 0, mm, 0, 0, 0, 0, 1],
    bytes: n * n * n,
  } as OmeZarrLevel;
}

test('detailLevelFor: the finest level whose box fits, grown by the margin when it fits; null past the budget or for a whole level', () => {
  const image = { levels: [level(512, 1), level(256, 2), level(128, 4)] } as unknown as OmeZarrImage;
  const fits = () => true;
  // A 100 mm box: level 0 needs about 102³ voxels (1.06 MB) + 15 % margin each side (~132³, 2.3 MB).
  const world = { min: [100, 100, 100], max: [200, 200, 200] };
  const roomy = detailLevelFor(image, 2, world, 4e6, fits)!;
  assert.equal(roomy.levelIndex, 0);
  assert.ok(roomy.box.max[0] - roomy.box.min[0] > 125, JSON.stringify(roomy.box));
  // 1.5 MB: level 0 without the margin.
  const tight = detailLevelFor(image, 2, world, 1.5e6, fits)!;
  assert.equal(tight.levelIndex, 0);
  assert.deepEqual(tight.box, { min: [99, 99, 99], max: [202, 202, 202] });
  // 0.5 MB: level 1 (2 mm) instead.
  assert.equal(detailLevelFor(image, 2, world, 0.5e6, fits)!.levelIndex, 1);
  // Nothing finer than the base fits: null; the renderer's limit counts too.
  assert.equal(detailLevelFor(image, 2, world, 1e5, fits), null);
  assert.equal(detailLevelFor(image, 2, world, 4e6, (dims) => Math.max(...dims) <= 64)!.levelIndex, 1);
  assert.equal(detailLevelFor(image, 2, world, 4e6, (dims) => Math.max(...dims) <= 32), null);
  // The whole of level 1 is no region.
  assert.equal(detailLevelFor(image, 2, { min: [-10, -10, -10], max: [600, 600, 600] }, 64e6, fits)?.levelIndex ?? null, null);
});
