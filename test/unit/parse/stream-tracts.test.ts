// A tractogram parsed and packed while it downloads (src/parse/stream-tracts.ts): the whole file
// comes out exactly as the whole-file path gives it (parseTractsFile: parseTractogram + packTracts),
// partial pictures hold the streamlines received so far and grow geometrically, a stalled download
// still shows what came, and errors are the parsers' codes. Also the assembler alone, on every
// tractogram of the reference data, against parseTractogram.
import assert from 'node:assert/strict';
import { readdirSync } from 'node:fs';
import { join } from 'node:path';
import { describe, test } from 'node:test';
import { gzipSync } from 'fflate';
import { LoaderError, parseTractogram } from '../../../src/loaders/index.js';
import { TractogramAssembler } from '../../../src/loaders/stream/assemble.js';
import { streamTractogram } from '../../../src/loaders/stream/stream-tractogram.js';
import { ChunkQueue } from '../../../src/parse/chunk-queue.js';
import { parseTractsFile } from '../../../src/parse/parse-files.js';
import type { PackedTracts } from '../../../src/parse/protocol.js';
import { PICTURE_HOLD_MAX_MS, streamPackedTracts } from '../../../src/parse/stream-tracts.js';
import { DEFAULT_TRACT_STYLE, packingOf } from '../../../src/tracts/tract-layer-style.js';
import { readShared, sharedDataDir } from '../../helpers/shared-data.js';
import { prng, randomChunks } from '../../helpers/stream-feed.js';

const PACKING = packingOf(DEFAULT_TRACT_STYLE);
/** Partial pictures as soon as the streamlines have doubled, with no wait. */
const EAGER = { firstMs: 0, everyMs: 0, growth: 2, firstMax: Infinity, lastMax: Infinity, lastShare: 1 };

async function* slowly(chunks: Uint8Array[]): AsyncGenerator<Uint8Array> {
  for (const chunk of chunks) {
    await new Promise((resolve) => setImmediate(resolve));
    yield chunk;
  }
}

function streamlineCount(packed: PackedTracts): number {
  return packed.tracts.offsets.length - 1;
}

describe('TractogramAssembler', () => {
  const files = readdirSync(join(sharedDataDir(), 'tracts')).filter((f) => /\.(trk|tck|trx)$/.test(f));
  for (const file of files) {
    test(`${file}: the batches put together are parseTractogram's result`, async () => {
      const bytes = readShared(`tracts/${file}`);
      const assembler = new TractogramAssembler();
      const seen: number[] = [];
      const streamed = await streamTractogram(randomChunks(bytes, prng(7)), {
        onBatch: (batch) => {
          assembler.add(batch);
          seen.push(assembler.soFar().offsets.length - 1);
        },
      });
      const expected = parseTractogram(bytes);
      assert.deepStrictEqual(assembler.finish(streamed.end), expected);
      // Every look on the way holds the streamlines so far, in order.
      assert.deepStrictEqual(seen, [...seen].sort((a, b) => a - b));
      assert.equal(seen.at(-1), expected.offsets.length - 1);
    });
  }

  test('soFar is a copy: later batches do not change it; its points are the file\'s first streamlines', async () => {
    const bytes = readShared('tracts/tracks300.trk');
    const assembler = new TractogramAssembler();
    let early: ReturnType<TractogramAssembler['soFar']> | null = null;
    const streamed = await streamTractogram(randomChunks(bytes, prng(3), 4096), {
      onBatch: (batch) => {
        assembler.add(batch);
        if (!early && assembler.streamlines >= 20) early = assembler.soFar();
      },
    });
    const whole = assembler.finish(streamed.end);
    const first = early!;
    const n = first.offsets.length - 1;
    assert.ok(n >= 20 && n < 300, `${n}`);
    assert.deepStrictEqual(first.offsets, whole.offsets.slice(0, n + 1));
    assert.deepStrictEqual(first.points, whole.points.slice(0, 3 * whole.offsets[n]!));
    assert.deepStrictEqual(first.header, {});
  });

  test('a batch out of order is refused', () => {
    const assembler = new TractogramAssembler();
    assert.throws(() => assembler.add({ firstStreamline: 5, points: new Float32Array(3), offsets: new Uint32Array([0, 1]) }), /starts at streamline 5/);
  });
});

describe('streamPackedTracts', () => {
  for (const file of ['synthetic_10k.trk', 'fornix_scalars.trk', 'synthetic_10k.tck', 'synthetic_10k.trx']) {
    test(`${file}, and gzip-compressed: the whole file packed as parseTractsFile packs it`, async () => {
      const bytes = readShared(`tracts/${file}`);
      const expected = await parseTractsFile(bytes, PACKING);
      for (const input of [bytes, gzipSync(bytes, { level: 1 })]) {
        const got = await streamPackedTracts(slowly(randomChunks(input, prng(11))), PACKING);
        assert.deepStrictEqual(got, expected);
      }
    });
  }

  test('partial pictures: the first streamlines, each at least twice the last, packed as the whole would pack them', async () => {
    const bytes = readShared('tracts/synthetic_10k.trk');
    const partials: PackedTracts[] = [];
    const counts: number[] = [];
    const whole = await streamPackedTracts(slowly(randomChunks(bytes, prng(5), 32 << 10)), PACKING, { onPartial: (p) => void partials.push(p), onProgress: (n) => counts.push(n) }, undefined, EAGER);
    assert.ok(partials.length >= 3, `${partials.length} partial pictures`);
    for (let i = 1; i < partials.length; i++) assert.ok(streamlineCount(partials[i]!) >= 2 * streamlineCount(partials[i - 1]!));
    for (const partial of partials) {
      const n = streamlineCount(partial);
      assert.ok(n < 10000);
      assert.deepStrictEqual(partial.tracts.points, whole.tracts.points.slice(0, 3 * whole.tracts.offsets[n]!));
      assert.equal(partial.geometry.tractCount, n);
    }
    // Progress counts rise to the file's count.
    assert.deepStrictEqual(counts, [...counts].sort((a, b) => a - b));
    assert.equal(counts.at(-1), 10000);
  });

  test('the first partial picture holds at most firstMax streamlines (the first of the file); later ones grow by the factor asked', async () => {
    const bytes = readShared('tracts/synthetic_10k.trk');
    const partials: number[] = [];
    const policy = { firstMs: 0, everyMs: 0, growth: 4, firstMax: 100, lastMax: Infinity, lastShare: 1 };
    // A first chunk of ~2300 streamlines: the first picture still holds only 100.
    const chunks = [bytes.subarray(0, 2_000_000), ...randomChunks(bytes.subarray(2_000_000), prng(9), 256 << 10)];
    await streamPackedTracts(slowly(chunks), PACKING, { onPartial: (p) => void partials.push(streamlineCount(p)) }, undefined, policy);
    assert.equal(partials[0], 100);
    assert.ok(partials.length >= 2, `${partials}`);
    for (let i = 1; i < partials.length; i++) assert.ok(partials[i]! >= 4 * partials[i - 1]!, `${partials}`);
    // None once lastMax have come.
    const capped: number[] = [];
    await streamPackedTracts(slowly(randomChunks(bytes, prng(9), 64 << 10)), PACKING, { onPartial: (p) => void capped.push(streamlineCount(p)) }, undefined, { ...policy, firstMax: Infinity, growth: 1.5, lastMax: 2000 });
    assert.ok(capped.length >= 2 && capped.every((n) => n <= 2000), `${capped}`);
    // None once half the file's bytes have come (its length known).
    const halves: number[] = [];
    await streamPackedTracts(slowly(randomChunks(bytes, prng(9), 64 << 10)), PACKING, { onPartial: (p) => void halves.push(streamlineCount(p)), expectedBytes: () => bytes.length }, undefined, { ...policy, firstMax: Infinity, growth: 1.5, lastShare: 0.5 });
    assert.ok(halves.length >= 2 && halves.every((n) => n < 5200), `${halves}`);
  });

  test('a download that stalls after its first streamlines still shows them (the timer), then ends whole', async () => {
    const bytes = readShared('tracts/tracks300.trk');
    const queue = new ChunkQueue();
    const partials: PackedTracts[] = [];
    let shown!: () => void;
    const firstShown = new Promise<void>((resolve) => (shown = resolve));
    const done = streamPackedTracts(
      queue,
      PACKING,
      {
        onPartial: (p) => {
          partials.push(p);
          shown();
        },
      },
      undefined,
      { firstMs: 10, everyMs: 10, growth: 2, firstMax: Infinity, lastMax: Infinity, lastShare: 1 },
    );
    const half = Math.floor(bytes.length / 2);
    queue.push(bytes.slice(0, half));
    await firstShown;
    assert.equal(partials.length, 1);
    const n = streamlineCount(partials[0]!);
    assert.ok(n > 0 && n < 300, `${n}`);
    queue.push(bytes.slice(half));
    queue.close();
    assert.equal(streamlineCount(await done), 300);
  });

  test('a partial picture\'s promise holds the reading of chunks (and so the parsing) until it settles', async () => {
    const bytes = readShared('tracts/synthetic_10k.trk');
    const chunks = randomChunks(bytes, prng(11), 16 << 10);
    let pulled = 0;
    async function* counted(): AsyncGenerator<Uint8Array> {
      for (const chunk of chunks) {
        await new Promise((resolve) => setImmediate(resolve));
        pulled++;
        yield chunk;
      }
    }
    let release!: () => void;
    const drawn = new Promise<void>((resolve) => (release = resolve));
    let atPartial = -1;
    const done = streamPackedTracts(counted(), PACKING, {
      onPartial: () => {
        atPartial = pulled;
        return drawn;
      },
    }, undefined, { ...EAGER, growth: 1e9 });
    while (atPartial < 0) await new Promise((resolve) => setImmediate(resolve));
    for (let i = 0; i < 50; i++) await new Promise((resolve) => setImmediate(resolve));
    // The chunk being parsed when the picture went out is finished; nothing more is read.
    assert.ok(pulled <= atPartial + 1, `${pulled} chunks read, ${atPartial} at the partial picture`);
    assert.ok(pulled < chunks.length);
    release();
    assert.equal(streamlineCount(await done), 10000);
    assert.equal(pulled, chunks.length);
  });

  test(`a partial picture's promise that never settles holds the stream at most PICTURE_HOLD_MAX_MS (${PICTURE_HOLD_MAX_MS} ms)`, async () => {
    const bytes = readShared('tracts/tracks300.trk');
    let partials = 0;
    const whole = await streamPackedTracts(slowly(randomChunks(bytes, prng(12), 4 << 10)), PACKING, {
      onPartial: () => {
        partials++;
        return new Promise(() => undefined);
      },
    }, undefined, { ...EAGER, growth: 1e9 });
    assert.equal(partials, 1);
    assert.equal(streamlineCount(whole), 300);
  });

  test('a file read in one go gets no partial picture under the default policy\'s wait', async () => {
    const partials: PackedTracts[] = [];
    await streamPackedTracts(slowly([readShared('tracts/fornix.tck')]), PACKING, { onPartial: (p) => void partials.push(p) });
    assert.equal(partials.length, 0);
  });

  test('errors are the parsers\' codes; an aborted stream rejects with the signal\'s reason', async () => {
    const bytes = readShared('tracts/synthetic_10k.trk');
    await assert.rejects(streamPackedTracts(slowly([bytes.slice(0, bytes.length - 100)]), PACKING), (e: unknown) => e instanceof LoaderError && e.code === 'truncated');
    await assert.rejects(streamPackedTracts(slowly([new Uint8Array(64).fill(7)]), PACKING), (e: unknown) => e instanceof LoaderError && e.code === 'bad-magic');
    const abort = new AbortController();
    const queue = new ChunkQueue();
    const running = streamPackedTracts(queue, PACKING, {}, abort.signal);
    queue.push(bytes.slice(0, 5000));
    abort.abort(new Error('replaced'));
    queue.push(bytes.slice(5000, 10000));
    await assert.rejects(running, /replaced/);
  });
});

describe('ChunkQueue', () => {
  test('chunks in order, waits while empty, ends at close; fail throws at the next read and drops what is queued', async () => {
    const queue = new ChunkQueue();
    const read = (async () => {
      const got: number[] = [];
      for await (const chunk of queue) got.push(chunk[0]!);
      return got;
    })();
    queue.push(new Uint8Array([1]));
    await new Promise((resolve) => setImmediate(resolve));
    queue.push(new Uint8Array([2]));
    queue.close();
    queue.push(new Uint8Array([3]));
    assert.deepStrictEqual(await read, [1, 2]);

    const failing = new ChunkQueue();
    failing.push(new Uint8Array([1]));
    failing.fail(new Error('cancelled'));
    await assert.rejects((async () => {
      for await (const _chunk of failing) assert.fail('no chunk after fail');
    })(), /cancelled/);
  });

  test('a long queue (a download ahead of the parser) comes out whole and in order, also while chunks keep arriving', async () => {
    const queue = new ChunkQueue();
    const chunk = (n: number) => Uint8Array.of(n & 255, n >> 8);
    for (let n = 0; n < 1000; n++) queue.push(chunk(n));
    const got: number[] = [];
    let pushed = 1000;
    for await (const c of queue) {
      got.push(c[0]! + 256 * c[1]!);
      // One more arrives for every other taken, until 1500; then the download ends and the rest is read.
      if (got.length % 2 === 0 && pushed < 1500) queue.push(chunk(pushed++));
      if (pushed === 1500) queue.close();
    }
    assert.deepStrictEqual(got, Array.from({ length: 1500 }, (_, n) => n));
  });
});
