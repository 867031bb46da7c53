import assert from 'node:assert/strict';
import { test } from 'node:test';
import { vec4, type mat4 } from 'gl-matrix';
import { cameraMatrices, fromRowMajor } from '../../../src/scene/camera.js';
import { volumeSpace } from '../../../src/scene/volume-space.js';

const bounds = { center: [10, -20, 5] as [number, number, number], radius: 120, fitRadius: 90 };

function toNdc(m: mat4, p: [number, number, number]): [number, number, number] {
  const c = vec4.transformMat4(vec4.create(), [p[0], p[1], p[2], 1], m);
  return [c[0]! / c[3]!, c[1]! / c[3]!, c[2]! / c[3]!];
}

test('the front view looks at the face: right hemisphere on the left, superior up, centre in the middle', () => {
  const { worldToClip } = cameraMatrices({ azimuthDeg: 0, elevationDeg: 0, zoom: 1 }, bounds, 1);
  const centre = toNdc(worldToClip, bounds.center);
  assert.ok(Math.abs(centre[0]) < 1e-5 && Math.abs(centre[1]) < 1e-5);
  const right = toNdc(worldToClip, [bounds.center[0] + 30, bounds.center[1], bounds.center[2]]);
  assert.ok(right[0] < -0.05, 'patient right (+x) appears on the viewer left');
  const up = toNdc(worldToClip, [bounds.center[0], bounds.center[1], bounds.center[2] + 30]);
  assert.ok(up[1] > 0.05, 'superior (+z) is up');
  const front = toNdc(worldToClip, [bounds.center[0], bounds.center[1] + 30, bounds.center[2]]);
  assert.ok(front[2] < centre[2], 'anterior (+y) is nearer the eye');
});

test('azimuth 90 looks at the right hemisphere; elevation 90 looks down from the top', () => {
  const side = cameraMatrices({ azimuthDeg: 90, elevationDeg: 0, zoom: 1 }, bounds, 1);
  const centre = toNdc(side.worldToClip, bounds.center);
  const right = toNdc(side.worldToClip, [bounds.center[0] + 30, bounds.center[1], bounds.center[2]]);
  assert.ok(right[2] < centre[2], 'patient right is nearest');
  const anterior = toNdc(side.worldToClip, [bounds.center[0], bounds.center[1] + 30, bounds.center[2]]);
  assert.ok(anterior[0] > 0.05, 'from the right, anterior is to the viewer right');
  const top = cameraMatrices({ azimuthDeg: 0, elevationDeg: 90, zoom: 1 }, bounds, 1);
  const superior = toNdc(top.worldToClip, [bounds.center[0], bounds.center[1], bounds.center[2] + 30]);
  assert.ok(superior[2] < toNdc(top.worldToClip, bounds.center)[2], 'superior is nearest from the top');
});

test('zoom 1 fits the fit sphere in the narrower direction; the scene sphere lies between near and far', () => {
  for (const aspect of [1, 2, 0.5]) {
    const { worldToClip, near, far, eye } = cameraMatrices({ azimuthDeg: 30, elevationDeg: 20, zoom: 1 }, bounds, aspect);
    const distance = Math.hypot(eye[0]! - 10, eye[1]! + 20, eye[2]! - 5);
    assert.ok(near < distance - bounds.radius && far > distance + bounds.radius);
    // A point at fitRadius from the centre, perpendicular to the view, projects inside the unit square.
    const { view } = cameraMatrices({ azimuthDeg: 30, elevationDeg: 20, zoom: 1 }, bounds, aspect);
    const rightAxis: [number, number, number] = [view[0]!, view[4]!, view[8]!];
    const edge = toNdc(worldToClip, [10 + rightAxis[0] * 90, -20 + rightAxis[1] * 90, 5 + rightAxis[2] * 90]);
    const upAxis: [number, number, number] = [view[1]!, view[5]!, view[9]!];
    const top = toNdc(worldToClip, [10 + upAxis[0] * 90, -20 + upAxis[1] * 90, 5 + upAxis[2] * 90]);
    assert.ok(Math.abs(edge[0]) <= 1 && Math.abs(top[1]) <= 1, `aspect ${aspect}`);
    assert.ok(Math.max(Math.abs(edge[0]), Math.abs(top[1])) > 0.9, `aspect ${aspect}: fits snugly`);
  }
});

test('zooming into the volume keeps a near plane in front of the eye and the far plane behind the scene', () => {
  const { near, far, eye } = cameraMatrices({ azimuthDeg: 0, elevationDeg: 0, zoom: 8 }, bounds, 1);
  const distance = Math.hypot(eye[0]! - 10, eye[1]! + 20, eye[2]! - 5);
  assert.ok(distance < bounds.radius, 'the eye is inside the scene sphere');
  assert.ok(near > 0 && near <= bounds.radius * 0.011);
  assert.ok(far > distance + bounds.radius);
});

test('fromRowMajor reads row-major affines', () => {
  const m = fromRowMajor([1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 0, 0, 0, 1]);
  assert.deepEqual([m[12], m[13], m[14]], [4, 8, 12]);
  assert.deepEqual([m[0], m[1], m[2]], [1, 5, 9]);
});

test('volumeSpace maps texture corners to voxel corners (half a voxel beyond the centres)', () => {
  // 10 x 20 x 5 voxels of 2 x 1 x 3 mm, voxel (0,0,0) centre at (-9, -9.5, -6).
  const affine = [2, 0, 0, -9, 0, 1, 0, -9.5, 0, 0, 3, -6, 0, 0, 0, 1];
  const space = volumeSpace([10, 20, 5], affine);
  const at = (t: [number, number, number]) => {
    const p = vec4.transformMat4(vec4.create(), [...t, 1], space.textureToWorld);
    return [p[0], p[1], p[2]].map((v) => Math.round(v! * 1e6) / 1e6);
  };
  assert.deepEqual(at([0, 0, 0]), [-10, -10, -7.5]);
  assert.deepEqual(at([1, 1, 1]), [10, 10, 7.5]);
  assert.deepEqual(at([0.05, 0.025, 0.1]), [-9, -9.5, -6]);
  assert.equal(space.longestEdgeMm, 20);
  assert.deepEqual(space.bounds.center, [0, 0, 0]);
  assert.ok(Math.abs(space.bounds.radius - Math.hypot(20, 20, 15) / 2) < 1e-9);
});
