// The parse worker's selection store (src/parse/selection-store.ts): what it answers is exactly
// regionSelection of the placed streamlines, it keeps a layer's streamlines and label volumes between
// requests (a moved region sends the regions alone), and a request for something it does not hold is
// an error, not a wrong answer. Requests go through structuredClone, as postMessage sends them.
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { describe, test } from 'node:test';
import { parseTractogram } from '../../../src/loaders/index.js';
import type { Volume } from '../../../src/loaders/types.js';
import type { SelectRequest, WireRegion } from '../../../src/parse/protocol.js';
import { SelectionStore } from '../../../src/parse/selection-store.js';
import { invertRowMajor, placedPoints, regionSelection, selectedIndices, type Placement, type Region } from '../../../src/tracts/selection.js';
import { REPO_ROOT } from '../../helpers/shared-data.js';

const trk = parseTractogram(new Uint8Array(readFileSync(join(REPO_ROOT, 'test', 'fixtures', 'tracks300.trk'))));
const mean = [0, 1, 2].map((a) => trk.points.filter((_, i) => i % 3 === a).reduce((s, v) => s + v, 0) / (trk.points.length / 3)) as [number, number, number];

/** Rotation of 90 degrees about z, then 5 mm along x (column-major). */
const turned: Placement = { transform: [0, 1, 0, 0, -1, 0, 0, 0, 0, 0, 1, 0, 5, 0, 0, 1], offsetMm: [0, 2, -3] };

/** A label volume of 4 mm voxels over the tracts' mean point: label 2 in a 3-voxel cube there, else 0. */
function labelVolume(): Volume {
  const data = new Int16Array(20 * 20 * 20);
  for (let k = 9; k <= 11; k++) for (let j = 9; j <= 11; j++) for (let i = 9; i <= 11; i++) data[i + 20 * (j + 20 * k)] = 2;
  const affine = [4, 0, 0, mean[0] - 40, 0, 4, 0, mean[1] - 40, 0, 0, 4, mean[2] - 40, 0, 0, 0, 1];
  return { dims: [20, 20, 20], voxelSize: [4, 4, 4], datatype: 'int16', data, slope: 1, inter: 0, affine, header: {} };
}

const send = (store: SelectionStore, request: Omit<Extract<SelectRequest, { kind: 'select' }>, 'id' | 'kind'>) =>
  store.handle(structuredClone({ id: 1, kind: 'select', ...request } satisfies SelectRequest));

const sphereAt = (center: [number, number, number], radius: number): WireRegion => ({ mode: 'include', shape: { kind: 'sphere', center, radius } });

describe('parse worker selection store', () => {
  test('placedPoints: the transform (column-major) then the offset; the same array when nothing moves', () => {
    const points = Float32Array.from([1, 2, 3, -4, 0, 10]);
    assert.equal(placedPoints(points, { transform: null, offsetMm: [0, 0, 0] }), points);
    assert.deepEqual(Array.from(placedPoints(points, turned)), [5 - 2, 1 + 2, 3 - 3, 5 - 0, -4 + 2, 10 - 3]);
    assert.deepEqual(Array.from(placedPoints(points, { transform: null, offsetMm: [1, -1, 0.5] })), [2, 1, 3.5, -3, -1, 10.5]);
  });

  test('answers regionSelection of the placed streamlines, and keeps them for the next request', () => {
    const store = new SelectionStore();
    const placed = { points: placedPoints(trk.points, turned), offsets: trk.offsets };
    const center = Array.from(placedPoints(Float32Array.from(mean), turned)) as [number, number, number];
    const first = send(store, { set: 4, tracts: { points: trk.points, offsets: trk.offsets, placement: turned }, regions: [sphereAt(center, 6)] });
    const expected = regionSelection(placed, [{ mode: 'include', shape: { kind: 'sphere', center, radius: 6 } }]);
    assert.deepEqual(first, expected);
    const count = selectedIndices(first!).length;
    assert.ok(count > 0 && count < 300, `${count} of 300 selected`);
    // The region moved and grown: the regions alone go, the answer is still the placed streamlines'.
    const moved = send(store, { set: 4, regions: [sphereAt([center[0] + 3, center[1], center[2]], 9), { mode: 'exclude', shape: { kind: 'box', min: center, max: [center[0] + 20, center[1] + 20, center[2] + 20] } }] });
    const regions: Region[] = [
      { mode: 'include', shape: { kind: 'sphere', center: [center[0] + 3, center[1], center[2]], radius: 9 } },
      { mode: 'exclude', shape: { kind: 'box', min: center, max: [center[0] + 20, center[1] + 20, center[2] + 20] } },
    ];
    assert.deepEqual(moved, regionSelection(placed, regions));
    assert.notDeepEqual(moved, first);
    assert.deepEqual(store.held, { sets: 1, volumes: 0 });
  });

  test('label volumes are sent once and found by number; labels as a list', () => {
    const store = new SelectionStore();
    const volume = labelVolume();
    const worldToVoxel = invertRowMajor(volume.affine);
    const wire: WireRegion = { mode: 'include', shape: { kind: 'labels', volume: 9, labels: [2], worldToVoxel } };
    const first = send(store, { set: 1, tracts: { points: trk.points, offsets: trk.offsets, placement: { transform: null, offsetMm: [0, 0, 0] } }, volumes: [{ id: 9, volume }], regions: [wire] });
    const tracts = { points: trk.points, offsets: trk.offsets };
    assert.deepEqual(first, regionSelection(tracts, [{ mode: 'include', shape: { kind: 'labels', volume, labels: new Set([2]), worldToVoxel } }]));
    assert.ok(selectedIndices(first!).length > 0);
    // Any non-zero label, the volume not sent again.
    const any = send(store, { set: 1, regions: [{ mode: 'endpoint', shape: { ...wire.shape, labels: null } as WireRegion['shape'] }] });
    assert.deepEqual(any, regionSelection(tracts, [{ mode: 'endpoint', shape: { kind: 'labels', volume, labels: null, worldToVoxel } }]));
    assert.deepEqual(store.held, { sets: 1, volumes: 1 });
  });

  test('a set or volume it does not hold is an error naming it; select-drop lets them go', () => {
    const store = new SelectionStore();
    assert.throws(() => send(store, { set: 7, regions: [sphereAt(mean, 5)] }), /holds no streamlines for selection set 7/);
    send(store, { set: 7, tracts: { points: trk.points, offsets: trk.offsets, placement: { transform: null, offsetMm: [0, 0, 0] } }, volumes: [{ id: 3, volume: labelVolume() }], regions: [sphereAt(mean, 5)] });
    assert.throws(() => send(store, { set: 7, regions: [{ mode: 'include', shape: { kind: 'labels', volume: 4, labels: null, worldToVoxel: invertRowMajor(labelVolume().affine) } }] }), /holds no label volume 4/);
    assert.deepEqual(store.held, { sets: 1, volumes: 1 });
    assert.equal(store.handle({ id: 0, kind: 'select-drop', sets: [7], volumes: [3] }), null);
    assert.deepEqual(store.held, { sets: 0, volumes: 0 });
    assert.throws(() => send(store, { set: 7, regions: [sphereAt(mean, 5)] }), /holds no streamlines/);
  });

  test('no regions: every streamline selected', () => {
    const store = new SelectionStore();
    const all = send(store, { set: 2, tracts: { points: trk.points, offsets: trk.offsets, placement: { transform: null, offsetMm: [0, 0, 0] } }, regions: [] });
    assert.equal(selectedIndices(all!).length, trk.offsets.length - 1);
  });
});
