import assert from 'node:assert/strict';
import { existsSync } from 'node:fs';
import { join } from 'node:path';
import { test } from 'node:test';
import { REPO_ROOT } from '../helpers/shared-data.js';

// The package's "node" export: lit's node build shims HTMLElement, so server-side rendering or a
// test in Node can import the element module without a DOM (npm run build writes it).
const built = existsSync(join(REPO_ROOT, 'dist', 'brain-volume-viewer.node.js'));

test('importing the package in Node touches no browser API and throws nothing', { skip: built ? false : 'run npm run build first' }, async () => {
  const module = await import('brain-volume-viewer');
  assert.equal(typeof module.BrainVolumeViewer, 'function');
  assert.equal(module.TAG_NAME, 'brain-volume-viewer');
  const loaders = await import('brain-volume-viewer/loaders');
  assert.equal(typeof loaders.parseNifti, 'function');
});
