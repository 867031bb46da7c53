import assert from 'node:assert/strict';
import { test } from 'node:test';
import { gzipSync } from 'fflate';
import { gunzipSync } from 'node:zlib';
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

test('MGH and MGZ volumes are sniffed by content (version 1 plus plausible dims and type) and parsed', () => {
  const mgh = readShared('volumes/small_64D.mgh');
  assert.equal(sniffVolumeFormat(mgh), 'mgh');
  assert.deepEqual(parseVolume(mgh).dims, [10, 10, 10, 65]);
  const mgz = readShared('volumes/nibabel_test.mgz');
  assert.equal(sniffVolumeFormat(mgz), null, 'sniffing looks at decoded bytes; gzip is undone by parseVolume');
  assert.equal(sniffVolumeFormat(gunzipSync(mgz)), 'mgh');
  assert.deepEqual(parseVolume(mgz).dims, [3, 4, 5, 2]);
  assert.deepEqual(parseVolume(readShared('volumes/mni152_t1_1mm.mgz')).dims, [197, 233, 189]);
  // Version 1 alone is not enough: zero dims or an undefined type code are not taken for MGH.
  const zeroDim = new Uint8Array(mgh.subarray(0, 300));
  new DataView(zeroDim.buffer).setInt32(8, 0, false);
  assert.equal(sniffVolumeFormat(zeroDim), null);
  const badType = new Uint8Array(mgh.subarray(0, 300));
  new DataView(badType.buffer).setInt32(20, 77, false);
  assert.equal(sniffVolumeFormat(badType), null);
  assert.throws(() => parseVolume(badType), (e: unknown) => e instanceof LoaderError && e.code === 'bad-magic' && /\.mgz/.test(e.message));
});

test('TRX tractograms are sniffed by the zip magic and parsed', () => {
  const trx = readShared('tracts/fornix.trx');
  assert.equal(sniffTractogramFormat(trx), 'trx');
  const t = parseTractogram(trx);
  assert.equal(t.offsets.length, 301);
  assert.equal(t.header.format, 'trx');
  assert.equal(sniffTractogramFormat(readShared('tracts/synthetic_10k.trx')), 'trx');
  assert.equal(sniffTractogramFormat(new TextEncoder().encode('PK\x05\x06')), null);
  assert.throws(() => parseTractogram(readShared('volumes/small_64D.mgh')), (e: unknown) => e instanceof LoaderError && e.code === 'bad-magic' && /\.trx/.test(e.message));
});
