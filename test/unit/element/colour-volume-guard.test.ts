// The element's volume layer with colour volumes: RGB24 and vector volumes are drawn in their own
// colours (three components per voxel), their window taken over the largest channel; a volume with
// any other count of values per voxel fires 'unsupported' and the previous volume stays. Runs the
// real layer loader and parser in Node, with no GPU slot.
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { test } from 'node:test';
import { ViewerLayers } from '../../../src/element/viewer-layers.js';
import type { ErrorEventDetail } from '../../../src/events.js';
import { parseVolume } from '../../../src/loaders/index.js';
import type { Volume } from '../../../src/loaders/types.js';
import { REPO_ROOT } from '../../helpers/shared-data.js';

const fixture = (path: string) => new Uint8Array(readFileSync(join(REPO_ROOT, 'test', 'fixtures', path)));

test('an RGB24 volume loads as a colour volume (window over its largest channel); two values per voxel fire "unsupported" and the previous volume stays', async () => {
  const events: { type: string; detail: unknown }[] = [];
  const host = {
    viewer: {} as Element,
    slot: null,
    requestFrame: () => undefined,
    requestPreview: async () => undefined,
    parseVolumeBytes: async (bytes: Uint8Array) => parseVolume(bytes),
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
  assert.equal(events.pop()?.type, 'load');
  const rgb = current();
  assert.equal(rgb?.datatype, 'rgb24');
  assert.equal(layers.shownVolume?.components, 3);
  assert.equal(layers.frames, 1);
  // The largest of the golden's channel maxima.
  const golden = JSON.parse(readFileSync(join(REPO_ROOT, 'test', 'fixtures', 'colour', 'colour_fa_rgb24.nii.gz.golden.json'), 'utf8'));
  assert.equal(layers.volumeStats?.max, Math.max(golden.channels.R.max, golden.channels.G.max, golden.channels.B.max));

  const twoValues: Volume = { ...rgb!, data: new Uint8Array(rgb!.data.length / 3 * 2), components: 2 };
  layers.load('volume', twoValues);
  await new Promise((resolve) => setTimeout(resolve, 0));
  const refused = events.pop();
  assert.equal(refused?.type, 'error');
  assert.equal((refused?.detail as ErrorEventDetail).code, 'unsupported');
  assert.match((refused?.detail as ErrorEventDetail).message, /2 values per voxel/);
  assert.equal(current(), rgb, 'the colour volume stays');
  assert.equal(loads, 0);
});
