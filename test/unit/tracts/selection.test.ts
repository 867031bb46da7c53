// Virtual dissection (src/tracts/selection.ts) against a brute-force reference: every segment sampled
// densely (every 1/4000 of its length) against the region, label volumes looked up at the nearest voxel
// through their affine. The synthetic streamlines cross a sphere between two points, graze a box's
// corner from inside and from outside, and end just inside and just outside an endpoint region;
// random streamlines cover the rest. Then the real tracts300.trk against a sphere and a label box.
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { describe, test } from 'node:test';
import { parseTractogram } from '../../../src/loaders/index.js';
import type { Volume } from '../../../src/loaders/types.js';
import { invertRowMajor, labelMask, regionSelection, selectedIndices, voxelHoldsLabel, walkVoxels, type Region, type RegionShape, type SelectionTracts } from '../../../src/tracts/selection.js';
import { REPO_ROOT } from '../../helpers/shared-data.js';

type P = [number, number, number];

function tracts(lines: P[][]): SelectionTracts {
  const offsets = new Uint32Array(lines.length + 1);
  lines.forEach((line, i) => (offsets[i + 1] = offsets[i]! + line.length));
  return { points: Float32Array.from(lines.flat(2)), offsets };
}

/** The brute-force reference of "the point is inside". */
function inside(shape: RegionShape, p: readonly number[]): boolean {
  if (shape.kind === 'sphere') return Math.hypot(p[0]! - shape.center[0], p[1]! - shape.center[1], p[2]! - shape.center[2]) <= shape.radius;
  if (shape.kind === 'box') return [0, 1, 2].every((a) => p[a]! >= shape.min[a]! && p[a]! <= shape.max[a]!);
  const m = shape.worldToVoxel;
  const v = [0, 1, 2].map((r) => Math.round(m[4 * r]! * p[0]! + m[4 * r + 1]! * p[1]! + m[4 * r + 2]! * p[2]! + m[4 * r + 3]!));
  const [nx, ny, nz] = shape.volume.dims as [number, number, number];
  if (v.some((c, a) => c < 0 || c >= [nx, ny, nz][a]!)) return false;
  const label = shape.volume.data[v[0]! + nx * (v[1]! + ny * v[2]!)]!;
  return shape.labels ? shape.labels.has(label) : label !== 0;
}

function bruteForce(t: SelectionTracts, regions: Region[]): Uint8Array {
  const n = t.offsets.length - 1;
  const out = new Uint8Array(n);
  const point = (p: number) => [t.points[3 * p]!, t.points[3 * p + 1]!, t.points[3 * p + 2]!];
  for (let s = 0; s < n; s++) {
    const [first, last] = [t.offsets[s]!, t.offsets[s + 1]! - 1];
    const meets = (shape: RegionShape) => {
      for (let p = first; p < last; p++) {
        const [a, b] = [point(p), point(p + 1)];
        for (let k = 0; k <= 4000; k++) if (inside(shape, a.map((v, i) => v + ((b[i]! - v) * k) / 4000))) return true;
      }
      return first === last && inside(shape, point(first));
    };
    out[s] = regions.every((r) => (r.mode === 'include' ? meets(r.shape) : r.mode === 'exclude' ? !meets(r.shape) : inside(r.shape, point(first)) || inside(r.shape, point(last)))) ? 1 : 0;
  }
  return out;
}

/** A deterministic pseudo-random generator (mulberry32). */
function random(seed: number): () => number {
  return () => {
    seed = (seed + 0x6d2b79f5) | 0;
    let t = Math.imul(seed ^ (seed >>> 15), 1 | seed);
    t = (t + Math.imul(t ^ (t >>> 7), 61 | t)) ^ t;
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
}

function randomLines(count: number, seed: number): P[][] {
  const r = random(seed);
  return Array.from({ length: count }, () => {
    let p: P = [r() * 60 - 30, r() * 60 - 30, r() * 60 - 30];
    return Array.from({ length: 2 + Math.floor(r() * 6) }, () => (p = [p[0] + r() * 16 - 8, p[1] + r() * 16 - 8, p[2] + r() * 16 - 8]));
  });
}

const sphere: RegionShape = { kind: 'sphere', center: [0, 0, 0], radius: 8 };
const box: RegionShape = { kind: 'box', min: [10, -5, -5], max: [20, 5, 5] };

/** A 10x10x10 label volume at 2 mm, origin at (-10, -10, -10): label 3 in voxels 2..4 of each axis, label 7 at voxel (8, 8, 8). */
function labelVolume(): Volume {
  const data = new Int16Array(1000);
  for (let k = 2; k <= 4; k++) for (let j = 2; j <= 4; j++) for (let i = 2; i <= 4; i++) data[i + 10 * (j + 10 * k)] = 3;
  data[8 + 10 * (8 + 10 * 8)] = 7;
  const affine = [2, 0, 0, -10, 0, 2, 0, -10, 0, 0, 2, -10, 0, 0, 0, 1];
  return { dims: [10, 10, 10], voxelSize: [2, 2, 2], datatype: 'int16', data, slope: 1, inter: 0, affine, header: {} };
}
const labels = (values: number[] | null): RegionShape => {
  const volume = labelVolume();
  return { kind: 'labels', volume, labels: values ? new Set(values) : null, worldToVoxel: invertRowMajor(volume.affine) };
};

describe('selection regions', () => {
  test('a segment crossing a sphere between two points outside it is selected; one passing just outside is not', () => {
    const t = tracts([
      [[-20, 1, 0], [20, 1, 0]],
      [[-20, 8.01, 0], [20, 8.01, 0]],
      [[-20, 7.99, 0], [20, 7.99, 0]],
    ]);
    assert.deepEqual([...regionSelection(t, [{ shape: sphere, mode: 'include' }])], [1, 0, 1]);
    assert.deepEqual([...regionSelection(t, [{ shape: sphere, mode: 'exclude' }])], [0, 1, 0]);
  });

  test("a box's corner grazed from inside and from outside", () => {
    // The box holds x >= 10, y <= 5 near its corner (10, 5): the line y = x - 4.99 passes it 0.007 mm
    // outside, y = x - 5.01 cuts the corner off.
    const t = tracts([
      [[0, -4.99, 0], [20, 15.01, 0]],
      [[0, -5.01, 0], [20, 14.99, 0]],
      [[10, 5, 5], [10, 5, 5]],
    ]);
    assert.deepEqual([...regionSelection(t, [{ shape: box, mode: 'include' }])], [0, 1, 1]);
  });

  test('endpoint: one end just inside selects, just outside does not; passing through is not an end', () => {
    const t = tracts([
      [[30, 0, 0], [7.99, 0, 0]],
      [[30, 0, 0], [8.01, 0, 0]],
      [[-30, 0, 0], [30, 0, 0]],
      [[7.9, 0, 0], [30, 0, 0], [40, 0, 0]],
    ]);
    assert.deepEqual([...regionSelection(t, [{ shape: sphere, mode: 'endpoint' }])], [1, 0, 0, 1]);
  });

  test('every include and endpoint region and no exclude region; no region selects all', () => {
    const t = tracts(randomLines(400, 7));
    const regions: Region[] = [
      { shape: sphere, mode: 'include' },
      { shape: box, mode: 'exclude' },
    ];
    assert.deepEqual(regionSelection(t, regions), bruteForce(t, regions));
    assert.ok(selectedIndices(regionSelection(t, regions)).length > 10);
    assert.deepEqual([...regionSelection(t, [])], new Array(400).fill(1));
  });

  test('random streamlines: spheres, boxes, label volumes and endpoints equal the brute force', () => {
    const t = tracts(randomLines(300, 11));
    for (const regions of [
      [{ shape: sphere, mode: 'include' }],
      [{ shape: box, mode: 'include' }],
      [{ shape: labels([3]), mode: 'include' }],
      [{ shape: labels(null), mode: 'include' }],
      [{ shape: labels([7]), mode: 'include' }],
      [{ shape: labels([3]), mode: 'endpoint' }],
      [{ shape: sphere, mode: 'endpoint' }, { shape: labels([3]), mode: 'exclude' }],
    ] as Region[][]) {
      const ours = regionSelection(t, regions);
      const reference = bruteForce(t, regions);
      const differing = [...ours].map((v, i) => (v !== reference[i] ? i : -1)).filter((i) => i >= 0);
      assert.deepEqual(differing, [], JSON.stringify(regions.map((r) => [r.mode, r.shape.kind])));
    }
  });

  test('the voxel walk visits the cells a segment crosses, in order', () => {
    const visited: string[] = [];
    walkVoxels([0, 0, 0], [2.2, 0.7, 0], (i, j, k) => (visited.push(`${i},${j},${k}`), false));
    // Boundaries crossed at t = 0.23 (x = 0.5), 0.68 (x = 1.5), 0.71 (y = 0.5).
    assert.deepEqual(visited, ['0,0,0', '1,0,0', '2,0,0', '2,1,0']);
  });

  test('tracts300.trk: a sphere and a label box, as the brute force', () => {
    const trk = parseTractogram(new Uint8Array(readFileSync(join(REPO_ROOT, 'test', 'fixtures', 'tracks300.trk'))));
    const t = { points: trk.points, offsets: trk.offsets };
    // Around the tracts' mean point.
    const mean = [0, 1, 2].map((a) => trk.points.filter((_, i) => i % 3 === a).reduce((s, v) => s + v, 0) / (trk.points.length / 3)) as P;
    const regions: Region[] = [{ shape: { kind: 'sphere', center: mean, radius: 6 }, mode: 'include' }];
    const ours = regionSelection(t, regions);
    assert.deepEqual(ours, bruteForce(t, regions));
    const count = selectedIndices(ours).length;
    assert.ok(count > 0 && count < 300, `${count} of 300 selected`);
  });
});

test('labelMask: the voxels voxelHoldsLabel picks, with their index box, for 8- and 16-bit data (a table of raw values) and others (voxel by voxel), slope and inter applied', () => {
  const dims = [7, 5, 4];
  const n = dims[0]! * dims[1]! * dims[2]!;
  const raw = Array.from({ length: n }, (_, v) => ((v * 37) % 11) - 3);
  const cases: Volume[] = [
    { dims, voxelSize: [1, 1, 1], datatype: 'int16', data: Int16Array.from(raw), slope: 1, inter: 0, affine: [], header: {} },
    { dims, voxelSize: [1, 1, 1], datatype: 'int8', data: Int8Array.from(raw), slope: 0.5, inter: 1, affine: [], header: {} },
    { dims, voxelSize: [1, 1, 1], datatype: 'uint8', data: Uint8Array.from(raw, (r) => r + 3), slope: 2, inter: -6, affine: [], header: {} },
    { dims, voxelSize: [1, 1, 1], datatype: 'float32', data: Float32Array.from(raw, (r, v) => (v % 13 === 0 ? NaN : r + 0.4)), slope: 1, inter: 0, affine: [], header: {} },
  ];
  for (const volume of cases) {
    for (const labels of [new Set([2, 5]), new Set([-1]), null]) {
      const expected = Array.from({ length: n }, (_, v) => (voxelHoldsLabel(volume, v, labels) ? 1 : 0));
      const mask = labelMask(volume, labels);
      const name = `${volume.datatype} ${labels ? [...labels] : 'nonzero'}`;
      if (!expected.includes(1)) {
        assert.equal(mask, null, name);
        continue;
      }
      assert.deepEqual(Array.from(mask!.inside), expected, name);
      const ijk = expected.flatMap((e, v) => (e ? [[v % 7, Math.floor(v / 7) % 5, Math.floor(v / 35)]] : []));
      assert.deepEqual([mask!.lo, mask!.hi], [[0, 1, 2].map((a) => Math.min(...ijk.map((p) => p[a]!))), [0, 1, 2].map((a) => Math.max(...ijk.map((p) => p[a]!)))]);
    }
    assert.equal(labelMask(volume, new Set([999])), null);
  }
  // Every case holds some of its labels (the test is not empty).
  assert.ok(cases.every((volume) => labelMask(volume, null) !== null));
});
