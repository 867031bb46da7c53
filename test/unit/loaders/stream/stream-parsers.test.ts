// The incremental TRK / TCK / TRX parsers against the batch parsers: every real tractogram of the
// reference data and every tractogram of the hostile corpus (test/fixtures/bad/), fed in random
// chunk sizes (1 byte to 64 KiB, several seeds, and one byte at a time for the small files), gives
// exactly parseTrk / parseTck / parseTrx's points, offsets, per-point and per-streamline values and
// header, or the same LoaderError code.
import assert from 'node:assert/strict';
import { readFileSync, readdirSync } from 'node:fs';
import { join } from 'node:path';
import { describe, test } from 'node:test';
import { LoaderError, parseTck, parseTrk, parseTrx, type Tractogram, type TrxTractogram } from '../../../../src/loaders/index.js';
import { TckStreamParser } from '../../../../src/loaders/stream/tck-stream.js';
import { TrkStreamParser } from '../../../../src/loaders/stream/trk-stream.js';
import { TrxStreamParser } from '../../../../src/loaders/stream/trx-stream.js';
import type { StreamEnd, TractogramStreamParser, TrxStreamEnd } from '../../../../src/loaders/stream/types.js';
import { writeTrx } from '../../../../src/loaders/write-trx.js';
import { REPO_ROOT, readShared, sharedDataDir } from '../../../helpers/shared-data.js';
import { feed, prng, randomChunks, type Reassembled } from '../../../helpers/stream-feed.js';

type Kind = 'trk' | 'tck' | 'trx';
const BATCH: Record<Kind, (b: Uint8Array) => Tractogram> = { trk: (b) => parseTrk(b), tck: (b) => parseTck(b), trx: (b) => parseTrx(b) };
const STREAM: Record<Kind, () => TractogramStreamParser<StreamEnd | TrxStreamEnd>> = {
  trk: () => new TrkStreamParser(),
  tck: () => new TckStreamParser(),
  trx: () => new TrxStreamParser(),
};
const SEEDS = [1, 2, 3];
/** Files up to this size are also fed one byte at a time. */
const BYTEWISE_MAX_BYTES = 200_000;

function outcome<T>(run: () => T): { value?: T; code?: string } {
  try {
    return { value: run() };
  } catch (error) {
    if (!(error instanceof LoaderError)) throw error;
    return { code: error.code };
  }
}

function expectSame(kind: Kind, streamed: Reassembled<StreamEnd | TrxStreamEnd>, batch: Tractogram, what: string): void {
  assert.deepStrictEqual(streamed.offsets, batch.offsets, `${what}: offsets`);
  assert.deepStrictEqual(streamed.points, batch.points, `${what}: points`);
  assert.deepStrictEqual(streamed.end.header, batch.header, `${what}: header`);
  assert.equal(streamed.end.streamlines, batch.offsets.length - 1, `${what}: streamline count`);
  assert.equal(streamed.end.points, batch.points.length / 3, `${what}: point count`);
  if (kind === 'trk') {
    assert.deepStrictEqual(streamed.dataPerPoint, batch.dataPerPoint ?? {}, `${what}: per-point scalars`);
    assert.deepStrictEqual(streamed.dataPerStreamline, batch.dataPerStreamline ?? {}, `${what}: per-streamline properties`);
  }
  if (kind === 'trx') {
    const end = streamed.end as TrxStreamEnd;
    const trx = batch as TrxTractogram;
    for (const key of ['dps', 'dpv', 'groups', 'dpg'] as const) assert.deepStrictEqual(end[key], trx[key], `${what}: ${key}`);
  }
}

/** Every chunking of `bytes` gives the batch parser's result or its error code. */
function checkFile(kind: Kind, bytes: Uint8Array, what: string): { code?: string; batches: number } {
  const expected = outcome(() => BATCH[kind](bytes));
  const chunkings: [string, Uint8Array[]][] = SEEDS.map((seed) => [`seed ${seed}`, randomChunks(bytes, prng(seed))]);
  chunkings.push(['one piece', [bytes]]);
  if (bytes.length <= BYTEWISE_MAX_BYTES) chunkings.push(['byte by byte', Array.from({ length: bytes.length }, (_, i) => bytes.subarray(i, i + 1))]);
  let batches = 0;
  for (const [how, chunks] of chunkings) {
    const got = outcome(() => feed(STREAM[kind](), chunks));
    if (expected.code) {
      assert.equal(got.code, expected.code, `${what} (${how}): expected LoaderError '${expected.code}', got ${got.code ?? 'a result'}`);
    } else {
      assert.equal(got.code, undefined, `${what} (${how}): the batch parser reads it, the stream parser says '${got.code}'`);
      expectSame(kind, got.value!, expected.value!, `${what} (${how})`);
      batches = Math.max(batches, got.value!.batches);
    }
  }
  return { ...(expected.code ? { code: expected.code } : {}), batches };
}

describe('stream parsers give the batch parsers\' results on the reference tractograms', () => {
  const files = readdirSync(join(sharedDataDir(), 'tracts')).filter((f) => /\.(trk|tck|trx)$/.test(f));
  for (const file of files) {
    test(file, () => {
      const kind = file.slice(-3) as Kind;
      const bytes = readShared(`tracts/${file}`);
      const result = checkFile(kind, bytes, file);
      assert.equal(result.code, undefined);
      // Streamed, not read at the end: a 64 KiB chunking hands out many batches.
      if (bytes.length > 1e6) assert.ok(result.batches > 100, `${file}: ${result.batches} batches`);
    });
  }
  test("the paper's LPS TRK (37 811 streamlines)", () => {
    checkFile('trk', readShared('paper/streamline.trk'), 'paper/streamline.trk');
  });
});

describe('stream parsers hold a bounded amount, not the file', () => {
  for (const [kind, file] of [['trk', 'tracts/synthetic_10k.trk'], ['tck', 'tracts/synthetic_10k.tck'], ['trx', 'tracts/synthetic_10k.trx']] as const) {
    test(`${file} in 64 KiB chunks`, () => {
      const bytes = readShared(file);
      const chunks = Array.from({ length: Math.ceil(bytes.length / 65536) }, (_, k) => bytes.subarray(k * 65536, (k + 1) * 65536));
      const result = feed(STREAM[kind](), chunks);
      // One chunk of input, one batch's worth of points in growable arrays, and (TRX) the small members.
      const bound = kind === 'trx' ? 2.5 * 2 ** 20 : 512 * 1024;
      assert.ok(result.peakRetainedBytes < bound, `${file}: held ${result.peakRetainedBytes} bytes of a ${bytes.length}-byte file`);
    });
  }
});

describe('stream parsers refuse the hostile corpus as the batch parsers do', () => {
  const BAD = join(REPO_ROOT, 'test', 'fixtures', 'bad');
  const manifest: { files: { file: string; expect: Record<string, string> }[] } = JSON.parse(readFileSync(join(BAD, 'manifest.json'), 'utf8'));
  const loaderKind: Record<string, Kind> = { parseTrk: 'trk', parseTck: 'tck', parseTrx: 'trx' };
  const cases = manifest.files.flatMap((entry) =>
    Object.entries(entry.expect)
      .filter(([loader]) => loader in loaderKind)
      .map(([loader, code]) => ({ file: entry.file, kind: loaderKind[loader]!, code })),
  );
  assert.ok(cases.length >= 40, `${cases.length} corpus cases`);
  for (const { file, kind, code } of cases) {
    if (file.endsWith('.gz')) continue; // gzip goes through streamTractogram (stream-driver.test.ts)
    test(`${file} (${kind}): ${code}`, () => {
      const result = checkFile(kind, new Uint8Array(readFileSync(join(BAD, file))), file);
      assert.equal(result.code ?? 'ok', code);
    });
  }
});

describe('TRX layouts', () => {
  const fornix = parseTrx(readShared('tracts/fornix.trx'));
  test('deflated members stream too (fflate streaming inflate), with the same result', () => {
    const bytes = writeTrx(fornix, { compression: 'deflate' });
    const result = checkFile('trx', bytes, 'deflated fornix');
    assert.ok(result.batches > 1, `${result.batches} batches`);
  });
  test('float16 positions and groups, written by writeTrx (offsets before positions) stream', () => {
    const bytes = writeTrx(fornix, { positions: 'float16', groups: { first: [0, 1, 2], last: [299] } });
    assert.ok(checkFile('trx', bytes, 'float16 fornix').batches > 1);
  });
  test('positions before offsets: kept and read at the end, same result, one batch', () => {
    // Rebuild the zip with positions first (the order some writers use).
    const bytes = readShared('tracts/fornix.trx');
    const reordered = reorderZip(bytes, ['header.json', 'positions.3.float32', 'offsets.uint32']);
    assert.equal(checkFile('trx', reordered, 'positions first').batches, 1);
  });
  test('a central directory that puts a member where none starts is corrupt', () => {
    const bytes = readShared('tracts/fornix.trx').slice();
    // The directory's local-header offset of offsets.uint32 (224) moved to 225.
    const view = new DataView(bytes.buffer);
    const cd = view.getUint32(bytes.length - 22 + 16, true);
    let p = cd;
    for (let k = 0; k < 3; k++) {
      const nameLength = view.getUint16(p + 28, true);
      const name = new TextDecoder().decode(bytes.subarray(p + 46, p + 46 + nameLength));
      if (name === 'offsets.uint32') view.setUint32(p + 42, 225, true);
      p += 46 + nameLength + view.getUint16(p + 30, true) + view.getUint16(p + 32, true);
    }
    assert.equal(outcome(() => parseTrx(bytes)).code, 'corrupt');
    assert.equal(outcome(() => feed(new TrxStreamParser(), randomChunks(bytes, prng(5)))).code, 'corrupt');
  });
});

/** The stored zip's members rewritten in `order` (names), with a new directory. */
function reorderZip(bytes: Uint8Array, order: string[]): Uint8Array {
  const trx = parseTrx(bytes);
  const members = new Map<string, Uint8Array>();
  for (const entry of trx.header.zip as { name: string; local_header_offset: number; file_size: number }[]) {
    const view = new DataView(bytes.buffer, bytes.byteOffset);
    const at = entry.local_header_offset;
    const start = at + 30 + view.getUint16(at + 26, true) + view.getUint16(at + 28, true);
    members.set(entry.name, bytes.subarray(start, start + entry.file_size));
  }
  return zipStored(order.map((name) => ({ name, data: members.get(name)! })));
}

import { writeZip } from '../../../../src/loaders/zip-write.js';
function zipStored(members: { name: string; data: Uint8Array }[]): Uint8Array {
  return writeZip(members, 'stored', 'TRX');
}
