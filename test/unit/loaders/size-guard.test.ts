// Gzip bombs refused from the header (src/loaders/size-guard.ts): for every format whose header
// declares its length, what it declares is what the real files hold, real gzip files inflate as
// before, and a bomb (a valid header followed by 256 MiB of zeros) is stopped within the header's
// claim + 4 MiB, by the loaders' inflater and by the streaming one the element and the parse worker
// use (DecompressionStream, which Node has too).
import assert from 'node:assert/strict';
import { describe, test } from 'node:test';
import { Gzip, gunzipSync, gzipSync } from 'fflate';
import { concatBytes } from '../../helpers/bytes.js';
import { curvDeclaredSize, surfaceDeclaredSize } from '../../../src/loaders/freesurfer.js';
import { LoaderError } from '../../../src/loaders/errors.js';
import { gunzipIfNeeded } from '../../../src/loaders/gzip.js';
import { mghDeclaredSize } from '../../../src/loaders/mgh.js';
import { niftiDeclaredSize } from '../../../src/loaders/nifti.js';
import { SIZE_GUARDS } from '../../../src/loaders/sniff.js';
import { TRAILING_SLACK_BYTES, headerGuard, type DeclaredSizeReader } from '../../../src/loaders/size-guard.js';
import { trkSizeGuard } from '../../../src/loaders/trk.js';
import { decompressIfGzip } from '../../../src/net/decompress.js';
import { readShared } from '../../helpers/shared-data.js';

const MIB = 2 ** 20;
/** The bound: refused after inflating at most the header's claim plus 4 MiB. */
const BOUND_SLACK = 4 * MIB;
const inflate = (bytes: Uint8Array) => (bytes[0] === 0x1f && bytes[1] === 0x8b ? gunzipSync(bytes) : bytes);

/** The file's bytes followed by `zerosMiB` MiB of zeros, gzip-compressed (level 1, streamed: no huge buffer). */
function bombOf(file: Uint8Array, zerosMiB = 256): Uint8Array {
  const parts: Uint8Array[] = [];
  const stream = new Gzip({ level: 1, mtime: 0 }, (chunk) => parts.push(chunk));
  stream.push(file, false);
  const zeros = new Uint8Array(16 * MIB);
  for (let k = 0; k < zerosMiB / 16; k++) stream.push(zeros, k === zerosMiB / 16 - 1);
  return concatBytes(...parts);
}

const CASES: { name: string; file: string; reader?: DeclaredSizeReader; guard: keyof typeof SIZE_GUARDS }[] = [
  { name: 'NIfTI-1 (uint8)', file: 'volumes/mni152_brain_mask_2mm.nii.gz', reader: niftiDeclaredSize, guard: 'volume' },
  { name: 'NIfTI-1 (int16, 4D)', file: 'volumes/small_64D.nii', reader: niftiDeclaredSize, guard: 'volume' },
  { name: 'MGH (2 frames and tags)', file: 'volumes/nibabel_test.mgz', reader: mghDeclaredSize, guard: 'volume' },
  { name: 'MGH (65 frames)', file: 'volumes/small_64D.mgh', reader: mghDeclaredSize, guard: 'volume' },
  { name: 'FreeSurfer surface', file: 'surfaces/lh.pial', reader: surfaceDeclaredSize, guard: 'surfaces' },
  { name: 'FreeSurfer curv', file: 'surfaces/lh.curv', reader: curvDeclaredSize, guard: 'overlays' },
  { name: 'TRK (n_count records)', file: 'tracts/tracks300.trk', guard: 'tracts' },
];

describe('what headers declare', () => {
  for (const { name, file, reader } of CASES) {
    if (!reader) continue;
    test(`${name}: ${file} declares at least its length, and no more than TRAILING_SLACK_BYTES less`, () => {
      const bytes = inflate(readShared(file));
      const declared = reader(bytes.subarray(0, Math.min(bytes.length, 64 * 1024)));
      assert.ok(declared && 'bytes' in declared, `a bound for ${file}: ${JSON.stringify(declared)}`);
      assert.ok(declared.bytes <= bytes.length, `declares ${declared.bytes}, the file holds ${bytes.length}`);
      assert.ok(bytes.length - declared.bytes <= TRAILING_SLACK_BYTES, `${bytes.length - declared.bytes} bytes after what the header declares`);
      assert.ok(declared.what.length > 10);
    });
  }

  test('TRK: the record walk ends exactly where the 300 fornix records end', () => {
    const bytes = readShared('tracts/tracks300.trk');
    const guard = trkSizeGuard();
    let bound = Infinity;
    for (let at = 0; at < bytes.length; at += 4096) bound = guard.push(bytes.subarray(at, Math.min(bytes.length, at + 4096)));
    assert.equal(bound, bytes.length + TRAILING_SLACK_BYTES);
    assert.match(guard.basis, /300 streamline records/);
  });

  test('a header that needs more bytes asks for them; a wrong magic throws what the parser would', () => {
    assert.deepEqual(niftiDeclaredSize(new Uint8Array([0x5c, 1, 0, 0])), { need: 348 });
    assert.throws(() => niftiDeclaredSize(new Uint8Array(400)), (e: unknown) => e instanceof LoaderError && e.code === 'bad-magic');
    assert.deepEqual(mghDeclaredSize(new Uint8Array(10)), { need: 90 });
    assert.throws(() => surfaceDeclaredSize(new Uint8Array([1, 2, 3])), (e: unknown) => e instanceof LoaderError && e.code === 'bad-magic');
  });
});

describe('real gzip files inflate as before through the guards', () => {
  for (const { name, file, guard } of CASES) {
    test(`${name}: ${file}`, async () => {
      const gz = readShared(file)[0] === 0x1f ? readShared(file) : gzipSync(readShared(file), { mtime: 0 });
      const expected = gunzipSync(gz);
      assert.deepEqual(gunzipIfNeeded(gz, {}, file, SIZE_GUARDS[guard]()), expected);
      assert.deepEqual(await decompressIfGzip(gz, { guard: SIZE_GUARDS[guard], what: file }), expected);
    });
  }
});

describe('bombs: a valid header, then 256 MiB of zeros', () => {
  for (const { name, file, guard } of CASES) {
    const head = inflate(readShared(file));
    const bomb = bombOf(head);
    const check = (error: unknown, how: string) => {
      assert.ok(error instanceof LoaderError, `${how}: ${String(error)}`);
      assert.equal(error.code, 'too-large', error.message);
      const inflated = error.inflatedBytes ?? NaN;
      assert.ok(inflated > head.length, `${how}: stopped at ${inflated}, before the real file ended`);
      assert.ok(inflated <= head.length + TRAILING_SLACK_BYTES + BOUND_SLACK, `${how}: inflated ${inflated} bytes, the header declares ${head.length}`);
    };
    test(`${name}: the loaders' inflater stops within the claim + 4 MiB`, () => {
      let caught: unknown = null;
      try {
        gunzipIfNeeded(bomb, {}, file, SIZE_GUARDS[guard]());
      } catch (error) {
        caught = error;
      }
      check(caught, 'gunzipIfNeeded');
    });
    test(`${name}: the streaming inflater (DecompressionStream) stops within the claim + 4 MiB`, async () => {
      const caught = await decompressIfGzip(bomb, { guard: SIZE_GUARDS[guard], what: file }).then(
        () => null,
        (error: unknown) => error,
      );
      check(caught, 'decompressIfGzip');
    });
  }

  test('formats that declare nothing (TCK, network JSON) are bounded by the cap alone', async () => {
    const tck = bombOf(readShared('tracts/fornix.tck'), 64);
    const error = await decompressIfGzip(tck, { guard: SIZE_GUARDS.tracts, maxBytes: 8 * MIB }).then(
      () => null,
      (caught: unknown) => caught as LoaderError,
    );
    assert.equal(error?.code, 'too-large');
    assert.ok((error?.inflatedBytes ?? 0) > 8 * MIB && error!.inflatedBytes! <= 9 * MIB, `${error?.inflatedBytes}`);
  });

  test('a stream whose first bytes are no volume is refused as bad-magic at once', async () => {
    const zeros = bombOf(new Uint8Array(0), 64);
    const error = await decompressIfGzip(zeros, { guard: SIZE_GUARDS.volume }).then(
      () => null,
      (caught: unknown) => caught as LoaderError,
    );
    assert.equal(error?.code, 'bad-magic');
  });

  test('the guard of a header is its own: headerGuard bounds a stream by what the reader declares', () => {
    const guard = headerGuard((head) => (head.length < 8 ? { need: 8 } : { bytes: 100, what: 'a test header' }));
    assert.equal(guard.push(new Uint8Array(4)), Infinity);
    assert.equal(guard.decided, false);
    assert.equal(guard.push(new Uint8Array(4)), 100 + TRAILING_SLACK_BYTES);
    assert.equal(guard.decided, true);
    assert.equal(guard.basis, 'a test header');
  });
});
