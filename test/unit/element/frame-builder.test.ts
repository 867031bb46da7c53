// buildFrameState: the attributes of a frame as the pipeline gets them (clamped, defaulted, hidden
// layers left out), from real ViewerLayers in Node (no GPU slot).
import assert from 'node:assert/strict';
import { test } from 'node:test';
import { buildFrameState, saturationBudgetMm, type ViewSettings } from '../../../src/element/frame-builder.js';
import { ViewerLayers } from '../../../src/element/viewer-layers.js';
import { DEFAULT_OPACITY, MAX_STEPS } from '../../../src/limits.js';
import { parseVolume } from '../../../src/loaders/index.js';
import { cameraMatrices } from '../../../src/scene/camera.js';
import { SATURATION_OVERDRAW } from '../../../src/tracts/fibre-geometry.js';
import { readShared } from '../../helpers/shared-data.js';

const VIEW: ViewSettings = {
  opacity: 4,
  light: 1,
  steps: 64,
  tractDetail: 'auto',
  azimuth: 0,
  elevation: 0,
  zoom: 1,
  window: '',
  background: '#000000',
  hideVolume: false,
  hideTracts: false,
  hideSurfaces: false,
  hideNetwork: false,
  surfaceOpacity: 1,
  overlayRange: '',
  overlayThreshold: 0,
  overlayColormap: 'grey',
  networkMinWeight: 0,
  renderMode: 'composite',
  colormap: 'grey',
  sliceOpacity: 1,
  crosshair: false,
  tractSlab: 0,
};

function layersWithVolume(): ViewerLayers {
  const host = { viewer: {} as Element, slot: null, requestFrame: () => undefined, requestPreview: async () => undefined, parseVolumeBytes: async () => { throw new Error('unused'); }, tractColor: 'direction', tractGroups: '', dispatchEvent: () => true };
  const layers = new ViewerLayers(host, { beginLoad: () => undefined, endLoad: () => undefined });
  layers.setVolume(parseVolume(readShared('volumes/mni152_brain_mask_2mm.nii.gz')));
  return layers;
}

test('no size, no frame', () => {
  assert.equal(buildFrameState(VIEW, layersWithVolume(), [0, 100]), null);
});

test('the volume frame: the default window is the robust range; steps and opacity clamped; bad numbers fall back', () => {
  const layers = layersWithVolume();
  const frame = buildFrameState({ ...VIEW, steps: 1e9, opacity: -3, light: Number.NaN }, layers, [128, 96])!;
  assert.deepEqual(frame.volume!.window, layers.volumeStats!.robust);
  assert.equal(frame.volume!.steps, MAX_STEPS);
  assert.equal(frame.volume!.opacity, 0);
  assert.equal(frame.volume!.light, 1);
  assert.equal(buildFrameState({ ...VIEW, opacity: Number.NaN }, layers, [128, 96])!.volume!.opacity, DEFAULT_OPACITY);
  assert.deepEqual(buildFrameState({ ...VIEW, window: '10 20' }, layers, [128, 96])!.volume!.window, { min: 10, max: 20 });
  assert.equal(buildFrameState({ ...VIEW, hideVolume: true }, layers, [128, 96])!.volume, null);
});

test('the camera frames the volume at the aspect of the size; zoom 0 draws as MIN_ZOOM; the background is parsed', () => {
  const layers = layersWithVolume();
  const frame = buildFrameState({ ...VIEW, zoom: 0, background: '#ff0000' }, layers, [200, 100])!;
  const expected = cameraMatrices({ azimuthDeg: 0, elevationDeg: 0, zoom: 0.2 }, layers.volumePlacement!.bounds, 2);
  assert.deepEqual(Array.from(frame.camera.worldToClip), Array.from(expected.worldToClip));
  assert.deepEqual(frame.background, [1, 0, 0]);
  assert.deepEqual(frame.tracts, [], 'no tracts loaded');
  assert.deepEqual(frame.meshes, []);
});

test('saturationBudgetMm: SATURATION_OVERDRAW times the box\'s pixels on screen, in mm at its centre; Infinity with the eye in the box', () => {
  const box = { min: [-50, -50, -50], max: [50, 50, 50] };
  const bounds = { center: [0, 0, 0] as [number, number, number], radius: 87, fitRadius: 87 };
  const camera = cameraMatrices({ azimuthDeg: 0, elevationDeg: 0, zoom: 1 }, bounds, 1);
  const budget = saturationBudgetMm(box, camera, [200, 200]);
  // The box's front face spans about s px a side at the near face, less at the centre's depth: the
  // budget lies between the centre face's pixels and the bounding rectangle's, over px per mm at the centre.
  const eyeDistance = Math.hypot(...camera.eye);
  const pxPerMm = (camera.projection[5]! * 100) / eyeDistance;
  const centreFacePx = (100 * pxPerMm) ** 2;
  assert.ok(budget >= (SATURATION_OVERDRAW * centreFacePx) / pxPerMm, `${budget}`);
  assert.ok(budget <= (SATURATION_OVERDRAW * 200 * 200) / pxPerMm, `${budget}`);
  // Twice the pixels (a canvas twice as wide and tall, the same view): four times the area, twice the px per mm.
  const larger = saturationBudgetMm(box, camera, [400, 400]);
  assert.ok(Math.abs(larger / budget - 2) < 1e-9, `${larger / budget}`);
  // A flat square facing the eye: its pixels are (side × px per mm)², so the budget is exactly
  // SATURATION_OVERDRAW × side² × px per mm.
  const axis = [0, 1, 2].reduce((best, a) => (Math.abs(camera.eye[a]!) > Math.abs(camera.eye[best]!) ? a : best), 0);
  const flat = { min: [-50, -50, -50].map((v, a) => (a === axis ? -1e-3 : v)), max: [50, 50, 50].map((v, a) => (a === axis ? 1e-3 : v)) };
  const exact = SATURATION_OVERDRAW * 100 * 100 * pxPerMm;
  assert.ok(Math.abs(saturationBudgetMm(flat, camera, [200, 200]) / exact - 1) < 1e-3, `${saturationBudgetMm(flat, camera, [200, 200])} vs ${exact}`);
  // Zoomed in until the eye is inside the box: no cap.
  const inside = cameraMatrices({ azimuthDeg: 0, elevationDeg: 0, zoom: 50 }, bounds, 1);
  assert.ok(Math.hypot(...inside.eye) < 50 * Math.sqrt(3));
  assert.equal(saturationBudgetMm(box, inside, [200, 200]), Infinity);
});
