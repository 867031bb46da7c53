import assert from 'node:assert/strict';
import { test } from 'node:test';
import { gzipSync } from 'fflate';
import { LoaderError, parseTractogram, parseVolume, sniffTractogramFormat, sniffVolumeFormat } from '../../../src/loaders/index.js';
import { readShared } from '../../helpers/shared-data.js';

test('formats are sniffed by content, with or without gzip', () => {
  const nii = readShared('volumes/small_64D.nii');
  assert.equal(sniffVolumeFormat(nii), 'nifti');
  assert.deepEqual(parseVolume(gzipSync(nii)).dims, [10, 10, 10, 65]);
  assert.equal(sniffTractogramFormat(readShared('tracts/nibabel_simple.trk')), 'trk');
  assert.equal(sniffTractogramFormat(readShared('tracts/nibabel_simple.tck')), 'tck');
  assert.equal(parseTractogram(gzipSync(readShared('tracts/nibabel_simple.tck'))).offsets.length, 4);
  assert.equal(parseTractogram(readShared('tracts/nibabel_simple.trk')).offsets.length, 4);
});

test('anything else is bad-magic with a message that names the formats', () => {
  for (const [fn, bytes] of [
    [parseVolume, new TextEncoder().encode('<html>not found</html>')],
    [parseTractogram, readShared('volumes/small_64D.nii')],
    [parseVolume, new Uint8Array(0)],
  ] as const) {
    assert.throws(() => fn(bytes), (e: unknown) => e instanceof LoaderError && e.code === 'bad-magic' && /\.(nii|trk)/.test(e.message));
  }
});
