// The element's volume layer with an RGB24 volume: the loaders read it, the raymarcher draws one value
// per voxel, so ViewerLayers refuses it with an 'unsupported' error event and keeps the previous volume
// (until the renderer draws colour). Runs the real layer loader and parser in Node, with no GPU slot.
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { test } from 'node:test';
import { ViewerLayers } from '../../../src/element/viewer-layers.js';
import type { ErrorEventDetail } from '../../../src/events.js';
import { parseVolume } from '../../../src/loaders/index.js';
import { REPO_ROOT } from '../../helpers/shared-data.js';

const fixture = (path: string) => new Uint8Array(readFileSync(join(REPO_ROOT, 'test', 'fixtures', path)));

test('an RGB24 volume fires error "unsupported" and the previous volume stays; a scalar one loads', async () => {
  const events: { type: string; detail: unknown }[] = [];
  const host = {
    slot: null,
    requestFrame: () => undefined,
    parseVolumeBytes: async (bytes: Uint8Array) => parseVolume(bytes),
    tractColor: 'direction',
    tractGroups: '',
    dispatchEvent: (event: Event) => {
      events.push({ type: event.type, detail: (event as CustomEvent).detail });
      return true;
    },
  };
  let loads = 0;
  const layers = new ViewerLayers(host, { beginLoad: () => loads++, endLoad: () => loads-- });
  // Read through a function: assertions on the property would narrow its type for the rest of the test.
  const current = () => layers.volume;

  await layers.loaders.volume.load(fixture('colour/colour_fa_rgb24.nii.gz'));
  assert.equal(current(), null);
  const first = events.pop();
  assert.equal(first?.type, 'error');
  assert.equal((first?.detail as ErrorEventDetail).code, 'unsupported');
  assert.match((first?.detail as ErrorEventDetail).message, /rgb24 volume has 3 values per voxel/);

  await layers.loaders.volume.load(fixture('colour/labels_int16.nii.gz'));
  assert.equal(events.pop()?.type, 'load');
  const labels = current();
  assert.equal(labels?.datatype, 'int16');

  await layers.loaders.volume.load(fixture('colour/colour_fa_rgb24_be.nii'));
  assert.equal(events.pop()?.type, 'error');
  assert.equal(current(), labels, 'the label volume stays');
  assert.equal(loads, 0);
});
