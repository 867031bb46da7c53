// buildFrameState: the attributes of a frame as the pipeline gets them (clamped, defaulted, hidden
// layers left out), from real ViewerLayers in Node (no GPU slot).
import assert from 'node:assert/strict';
import { test } from 'node:test';
import { buildFrameState, type ViewSettings } from '../../../src/element/frame-builder.js';
import { ViewerLayers } from '../../../src/element/viewer-layers.js';
import { DEFAULT_OPACITY, MAX_STEPS } from '../../../src/limits.js';
import { parseVolume } from '../../../src/loaders/index.js';
import { cameraMatrices } from '../../../src/scene/camera.js';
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
  const host = { viewer: {} as Element, slot: null, requestFrame: () => undefined, parseVolumeBytes: async () => { throw new Error('unused'); }, tractColor: 'direction', tractGroups: '', dispatchEvent: () => true };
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
