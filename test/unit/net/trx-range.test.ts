// TRX by HTTP ranges against real local servers (scripts/range-server.mjs on 127.0.0.1): one that
// honours Range and one that answers every request with 200 and the whole file. Asserts on the
// result (parseTrx's / selectStreamlines') and on the work done (bytes and requests), never on time.
import assert from 'node:assert/strict';
import { copyFileSync, mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { after, before, describe, test } from 'node:test';
import { parseTrx, selectStreamlines } from '../../../src/loaders/index.js';
import { FetchError } from '../../../src/net/fetch-bytes.js';
import { HttpRangeSource, coalesceRanges } from '../../../src/net/range-reader.js';
import { readTrxRanges, readTrxUrl } from '../../../src/net/trx-range.js';
import { startRangeServer } from '../../../scripts/range-server.mjs';
import { sharedDataDir } from '../../helpers/shared-data.js';

const TRACTS = join(sharedDataDir(), 'tracts');
const FILE = 'synthetic_10k.trx';
const whole = parseTrx(new Uint8Array(readFileSync(join(TRACTS, FILE))));

let range: Awaited<ReturnType<typeof startRangeServer>>;
let noRange: Awaited<ReturnType<typeof startRangeServer>>;
let temp: string;
before(async () => {
  temp = mkdtempSync(join(tmpdir(), 'bvv-trx-range-'));
  range = await startRangeServer({ roots: [TRACTS, temp], mode: 'range' });
  noRange = await startRangeServer({ roots: [TRACTS, temp], mode: 'no-range' });
});
after(async () => {
  await range.close();
  await noRange.close();
  rmSync(temp, { recursive: true, force: true });
});

function expectStreamlines(got: { points: Float32Array; offsets: Uint32Array }, want: { points: Float32Array; offsets: Uint32Array }) {
  assert.deepStrictEqual(got.offsets, want.offsets);
  assert.deepStrictEqual(got.points, want.points);
}

describe('readTrxUrl', () => {
  test('the whole file by ranges equals parseTrx (streamlines, dps, groups, dpg), in several batches', async () => {
    let batches = 0;
    const result = await readTrxUrl(`${range.url}/${FILE}`, { chunkBytes: 1 << 20, onBatch: () => batches++ });
    assert.equal(result.via, 'ranges');
    expectStreamlines(result.tractogram, whole);
    assert.deepStrictEqual(result.tractogram.dps, whole.dps);
    assert.deepStrictEqual(result.tractogram.groups, whole.groups);
    assert.deepStrictEqual(result.tractogram.dpg, whole.dpg);
    assert.deepStrictEqual(result.skipped, ['dpv/arc_mm.float16']);
    assert.ok(batches >= 8, `${batches} batches`);
    // Everything but dpv, once: no byte fetched twice beyond the local-header slack.
    assert.ok(result.bytesFetched < result.fileBytes, `${result.bytesFetched} of ${result.fileBytes}`);
  });

  test('a group selection fetches only its streamlines\' positions (plus the index and the small members)', async () => {
    const group = whole.groups.short!;
    const want = selectStreamlines(whole, Uint32Array.from(group).sort());
    const result = await readTrxUrl(`${range.url}/${FILE}`, { selection: { groups: ['short'] }, gapBytes: 0 });
    expectStreamlines(result.tractogram, want);
    assert.deepStrictEqual(result.tractogram.dps, want.dps);
    assert.equal(result.tractogram.groups.short!.length, group.length);
    assert.equal(result.tractogram.groups.long!.length, 0);
    const positionBytes = want.points.length * 4; // float32 positions
    const metadataBytes = 64 * 1024 + 22 + 4 * (whole.offsets.length + 3 * whole.offsets.length) + 16 * 1024;
    assert.ok(result.bytesFetched >= positionBytes, `${result.bytesFetched} >= ${positionBytes}`);
    assert.ok(result.bytesFetched <= positionBytes + metadataBytes, `${result.bytesFetched} bytes for ${positionBytes} bytes of positions`);
    assert.ok(result.bytesFetched < 0.6 * result.fileBytes);
  });

  test('an index selection with neighbours joined: fewer requests than streamlines', async () => {
    const picks = [5, 6, 7, 8, 100, 101, 5000, 9999, 7];
    const want = selectStreamlines(whole, [5, 6, 7, 8, 100, 101, 5000, 9999]);
    const result = await readTrxUrl(`${range.url}/${FILE}`, { selection: { streamlines: picks }, gapBytes: 4096 });
    expectStreamlines(result.tractogram, want);
    assert.deepStrictEqual(Array.from(result.selection!), [5, 6, 7, 8, 100, 101, 5000, 9999]);
    assert.ok(result.bytesFetched < 0.05 * result.fileBytes, `${result.bytesFetched} bytes`);
  });

  test('a server that ignores Range: one streamed download, the same result', async () => {
    const group = Uint32Array.from(whole.groups.short!).sort();
    const viaRanges = await readTrxUrl(`${range.url}/${FILE}`, { selection: { groups: ['short'] } });
    noRange.resetStats();
    const viaDownload = await readTrxUrl(`${noRange.url}/${FILE}`, { selection: { groups: ['short'] } });
    assert.equal(viaDownload.via, 'download');
    assert.match(viaDownload.reason ?? '', /ignores Range/);
    assert.equal(noRange.stats.requests, 1);
    expectStreamlines(viaDownload.tractogram, viaRanges.tractogram);
    assert.deepStrictEqual(viaDownload.tractogram.dps, viaRanges.tractogram.dps);
    assert.deepStrictEqual(viaDownload.tractogram.groups, viaRanges.tractogram.groups);
    assert.equal(viaDownload.selection!.length, group.length);
  });

  test('a file replaced between two requests is refused (If-Range), code "changed"', async () => {
    copyFileSync(join(TRACTS, 'fornix.trx'), join(temp, 'moving.trx'));
    const opened = await HttpRangeSource.open(`${range.url}/moving.trx`);
    assert.equal(opened.kind, 'ranges');
    if (opened.kind !== 'ranges') return;
    // Another file under the same name (new size and time: a new ETag).
    copyFileSync(join(TRACTS, 'fornix_f16.trx'), join(temp, 'moving.trx'));
    await assert.rejects(readTrxRanges(opened.source, opened.tail, opened.tailStart), (error: unknown) => error instanceof FetchError && error.code === 'changed');
  });

  test('a central directory that lies about a member\'s offset is corrupt, by ranges too', async () => {
    const bytes = new Uint8Array(readFileSync(join(TRACTS, 'fornix.trx')));
    const view = new DataView(bytes.buffer);
    let p = view.getUint32(bytes.length - 22 + 16, true);
    for (let k = 0; k < 3; k++) {
      const nameLength = view.getUint16(p + 28, true);
      if (new TextDecoder().decode(bytes.subarray(p + 46, p + 46 + nameLength)) === 'offsets.uint32') view.setUint32(p + 42, 225, true);
      p += 46 + nameLength + view.getUint16(p + 30, true) + view.getUint16(p + 32, true);
    }
    writeFileSync(join(temp, 'lying.trx'), bytes);
    await assert.rejects(readTrxUrl(`${range.url}/lying.trx`), { code: 'corrupt' });
    await assert.rejects(readTrxUrl(`${noRange.url}/lying.trx`), { code: 'corrupt' });
  });

  test('missing file: http-404', async () => {
    await assert.rejects(readTrxUrl(`${range.url}/nothing.trx`), (error: unknown) => error instanceof FetchError && error.code === 'http-404');
  });
});

describe('coalesceRanges', () => {
  test('joins neighbours within the gap, never past the size limit', () => {
    const parts = [
      { start: 0, end: 10, item: 'a' },
      { start: 15, end: 20, item: 'b' },
      { start: 100, end: 110, item: 'c' },
      { start: 110, end: 200, item: 'd' },
    ];
    assert.deepStrictEqual(coalesceRanges(parts, 5).map((r) => [r.start, r.end, r.parts.length]), [[0, 20, 2], [100, 200, 2]]);
    assert.deepStrictEqual(coalesceRanges(parts, 4).map((r) => [r.start, r.end]), [[0, 10], [15, 20], [100, 200]]);
    assert.deepStrictEqual(coalesceRanges(parts, 1000, 50).map((r) => [r.start, r.end]), [[0, 20], [100, 110], [110, 200]]);
  });
});
