// The slice and clip attributes as the element parses them (src/scene/scene-cuts.ts,
// src/element/cut-settings.ts), the planes carried into a volume's texture space, and the CPU
// picker's pieces that need no GPU (src/scene/picking.ts).
import assert from 'node:assert/strict';
import { test } from 'node:test';
import { mat4, vec3, vec4 } from 'gl-matrix';
import { CutSettings } from '../../../src/element/cut-settings.js';
import {
  CutAttributeError,
  clippedAway,
  cutUniforms,
  outsideSlab,
  parseClipBox,
  parseClipLayers,
  parseClipPlanes,
  parseShownSlices,
  parseSlicePoint,
  textureSpacePlanes,
  type SceneCuts,
} from '../../../src/scene/scene-cuts.js';
import { sampleTrilinear } from '../../../src/scene/picking.js';
import type { Volume } from '../../../src/loaders/types.js';

test('slices: three numbers, or empty for the centre; anything else is refused', () => {
  assert.deepEqual(parseSlicePoint('1 -2.5 3e1'), [1, -2.5, 30]);
  assert.deepEqual(parseSlicePoint('1,2,3'), [1, 2, 3]);
  assert.equal(parseSlicePoint('  '), null);
  for (const bad of ['1 2', '1 2 3 4', '1 NaN 3', '1 x 3', '1 Infinity 2']) assert.throws(() => parseSlicePoint(bad), CutAttributeError, bad);
});

test('show-slices: any subset of the three names, in any order and case', () => {
  assert.deepEqual(parseShownSlices('axial'), [false, false, true]);
  assert.deepEqual(parseShownSlices('Sagittal axial coronal'), [true, true, true]);
  assert.deepEqual(parseShownSlices(''), [false, false, false]);
  assert.throws(() => parseShownSlices('axial oblique'), CutAttributeError);
});

test('clip-planes: groups of four, normals made unit; wrong counts, NaN, zero normals and more than six are refused', () => {
  assert.deepEqual(parseClipPlanes('2 0 0 10'), [[1, 0, 0, 5]]);
  assert.deepEqual(parseClipPlanes('1 0 0 0, 0 0 -3 6'), [
    [1, 0, 0, 0],
    [0, 0, -1, 2],
  ]);
  assert.deepEqual(parseClipPlanes('1,0,0,0,0,1,0,0'), [
    [1, 0, 0, 0],
    [0, 1, 0, 0],
  ]);
  assert.deepEqual(parseClipPlanes(''), []);
  for (const bad of ['1 0 0', '1 0 0 0, 1 0', '1 0 NaN 0', '0 0 0 4', Array(7).fill('1 0 0 0').join(', ')]) {
    assert.throws(() => parseClipPlanes(bad), CutAttributeError, bad);
  }
});

test('clip-box: six planes that keep exactly the box, corners in either order', () => {
  const planes = parseClipBox('10 -5 0 -10 5 20');
  assert.equal(planes.length, 6);
  assert.equal(clippedAway(planes, [0, 0, 10]), false);
  assert.equal(clippedAway(planes, [10, 5, 20]), false, 'the box is closed');
  for (const outside of [[10.01, 0, 10], [-10.01, 0, 10], [0, 5.01, 10], [0, -5.01, 10], [0, 0, -0.01], [0, 0, 20.01]]) {
    assert.equal(clippedAway(planes, outside), true, String(outside));
  }
  assert.deepEqual(parseClipBox(''), []);
  assert.throws(() => parseClipBox('1 2 3 4 5'), CutAttributeError);
});

test('clip-layers: the five names; empty means the volume', () => {
  assert.deepEqual([...parseClipLayers('tracts slices')], ['tracts', 'slices']);
  assert.deepEqual([...parseClipLayers('')], ['volume']);
  assert.throws(() => parseClipLayers('volume skull'), CutAttributeError);
});

test('CutSettings keeps the last good value and refuses more than six planes with the box', () => {
  const settings = new CutSettings();
  settings.apply('clipPlanes', '1 0 0 0');
  assert.throws(() => settings.apply('clipPlanes', '1 0 0'), CutAttributeError);
  assert.throws(() => settings.apply('clipBox', '0 0 0 1 1 1'), CutAttributeError, '1 + 6 planes');
  const cuts = settings.cuts({ sliceOpacity: 2, crosshair: false, tractSlab: -3 }, [4, 5, 6]);
  assert.deepEqual(cuts.clipPlanes, [[1, 0, 0, 0]]);
  assert.deepEqual(cuts.slices.point, [4, 5, 6], 'the centre when slices is empty');
  assert.equal(cuts.slices.opacity, 1, 'clamped to 0..1');
  assert.equal(cuts.tractSlabMm, 0, 'a negative slab is off');
  settings.apply('clipPlanes', '');
  settings.apply('clipBox', '0 0 0 1 1 1');
  assert.equal(settings.cuts({ sliceOpacity: 1, crosshair: false, tractSlab: 0 }, [0, 0, 0]).clipPlanes.length, 6);
});

const cuts = (extra: Partial<SceneCuts>): SceneCuts => ({
  slices: { point: [0, 10, -5], shown: [false, true, true], opacity: 1, crosshair: false },
  tractSlabMm: 2,
  clipPlanes: [[0, 0, 1, 30]],
  clipLayers: new Set(['volume', 'tracts']),
  ...extra,
});

test('the slab keeps points near any shown plane, and only for tracts', () => {
  const c = cuts({});
  assert.equal(outsideSlab(c, [50, 11.5, 40]), false, 'near the coronal plane');
  assert.equal(outsideSlab(c, [50, 40, -6]), false, 'near the axial plane');
  assert.equal(outsideSlab(c, [0.5, 40, 40]), true, 'near only the sagittal plane, which is not shown');
  assert.equal(outsideSlab(cuts({ tractSlabMm: 0 }), [0, 40, 40]), false, 'slab off');
  assert.equal(cutUniforms(c, 'tracts').u_slabMm, 2);
  assert.equal(cutUniforms(c, 'surfaces').u_slabMm, 0);
  assert.equal(cutUniforms(c, 'tracts').u_clipCount, 1);
  assert.equal(cutUniforms(c, 'slices').u_clipCount, 0, 'clip-layers does not name slices');
});

test('clip planes in texture space cut the same points as in the world', () => {
  const textureToWorld = mat4.create();
  mat4.translate(textureToWorld, textureToWorld, [-40, 12, -7]);
  mat4.rotateZ(textureToWorld, textureToWorld, 0.4);
  mat4.scale(textureToWorld, textureToWorld, [-80, 96, 60]);
  const planes = parseClipPlanes('1 2 -0.5 3, 0 0 1 10');
  const inTexture = textureSpacePlanes(planes, textureToWorld);
  for (let i = 0; i < 200; i++) {
    const t = vec3.fromValues(((i * 37) % 101) / 100, ((i * 53) % 97) / 96, ((i * 71) % 89) / 88);
    const world = vec3.transformMat4(vec3.create(), t, textureToWorld);
    assert.equal(clippedAway(inTexture, t), clippedAway(planes, world), `point ${i}`);
  }
});

test('the picker samples the stored values trilinearly at voxel centres (i + 0.5) / n, clamped at the edges', () => {
  const volume: Volume = {
    dims: [2, 2, 2],
    voxelSize: [1, 1, 1],
    datatype: 'uint8',
    data: new Uint8Array([0, 10, 20, 30, 40, 50, 60, 70]),
    slope: 2,
    inter: 1,
    affine: [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1],
    header: {},
  };
  assert.equal(sampleTrilinear(volume, [0.25, 0.25, 0.25]), 1, 'voxel (0, 0, 0)');
  assert.equal(sampleTrilinear(volume, [0.75, 0.75, 0.75]), 141, 'voxel (1, 1, 1)');
  assert.equal(sampleTrilinear(volume, [0.5, 0.5, 0.5]), 71, 'the mean of all eight');
  assert.equal(sampleTrilinear(volume, [0, 0, 0]), 1, 'clamped to the edge voxel');
});

test('pickScene: the nearer of two fibres crossing under the pixel, its streamline in the file; nothing beside them', async () => {
  const { buildFibreGeometry } = await import('../../../src/tracts/fibre-geometry.js');
  const { cameraMatrices } = await import('../../../src/scene/camera.js');
  const { DEFAULT_TRACT_STYLE } = await import('../../../src/tracts/tract-layer-style.js');
  const { pickScene } = await import('../../../src/scene/picking.js');
  const { NO_CUTS } = await import('../../../src/scene/scene-cuts.js');
  // Both cross the view axis (x = z = 0); the eye is on +y, so the one at y = 10 is in front.
  const points = [[-20, -10, 0], [20, -10, 0], [0, 10, -20], [0, 10, 20], [30, 0, 30], [35, 0, 30]];
  const tracts = { points: new Float32Array(points.flat()), offsets: new Uint32Array([0, 2, 4, 6]), header: {} };
  const geometry = buildFibreGeometry(tracts);
  const camera = cameraMatrices({ azimuthDeg: 0, elevationDeg: 0, zoom: 1 }, { center: [0, 0, 0], radius: 50, fitRadius: 40 }, 1);
  const frame = { widthPx: 128, heightPx: 128, pixelRatio: 1, camera, background: [0, 0, 0] as [number, number, number], volume: null, sliceSource: null, tracts: [], meshes: [], cuts: NO_CUTS, overlays: [] };
  const state = { key: 'k', style: DEFAULT_TRACT_STYLE, tractsShown: geometry.tractCount, saturated: false, scalarRange: null, fullDetail: false, draft: false, draftTracts: geometry.tractCount };
  const viewer = {} as Element;
  const scene = { frame, volume: null, volumeShown: false, tracts: [{ state, tracts, geometry, colouring: null, target: viewer, selected: null }], surfaces: [], network: null, viewer };
  const centre = pickScene(scene, 64, 64);
  assert.equal(centre.layer, 'tracts');
  assert.equal(centre.streamline, 1);
  assert.ok(Math.abs(centre.rasMm![1] - 10) < 1e-3, `y ${centre.rasMm![1]}`);
  const pixel = (p: number[]) => {
    const c = vec4.transformMat4(vec4.create(), [p[0]!, p[1]!, p[2]!, 1], camera.worldToClip);
    return [((c[0] / c[3] + 1) / 2) * 128, ((1 - c[1] / c[3]) / 2) * 128] as const;
  };
  assert.equal(pickScene(scene, ...pixel([0, 10, 15])).streamline, 1, 'on the vertical fibre only');
  assert.equal(pickScene(scene, 20, 100).layer, null, 'beside both');
  // The short one (5 mm) is picked, unless the minimum length hides it.
  assert.equal(pickScene(scene, ...pixel([32, 0, 30])).streamline, 2);
  const short = { ...state, style: { ...DEFAULT_TRACT_STYLE, minLengthMm: 10 } };
  assert.equal(pickScene({ ...scene, tracts: [{ ...scene.tracts[0]!, state: short }] }, ...pixel([32, 0, 30])).layer, null);
});
