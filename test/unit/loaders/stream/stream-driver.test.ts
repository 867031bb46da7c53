// streamTractogram: gzip inflated through DecompressionStream while the bytes arrive, the format
// told by content, batches handed out as they complete; the same result or LoaderError code as
// parseTractogram on the whole file.
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { describe, test } from 'node:test';
import { gzipSync } from 'fflate';
import { LoaderError, parseTractogram } from '../../../../src/loaders/index.js';
import { streamTractogram } from '../../../../src/loaders/stream/index.js';
import type { StreamlineBatch } from '../../../../src/loaders/stream/types.js';
import { REPO_ROOT, readShared } from '../../../helpers/shared-data.js';
import { joinBatches, prng, randomChunks } from '../../../helpers/stream-feed.js';

async function streamed(bytes: Uint8Array, seed: number) {
  const batches: StreamlineBatch[] = [];
  const seen: number[] = [];
  const result = await streamTractogram(randomChunks(bytes, prng(seed)), {
    onBatch: (batch, progress) => {
      batches.push(batch);
      seen.push(progress.streamlines);
    },
  });
  return { result, joined: joinBatches(batches), seen };
}

async function code(run: () => Promise<unknown> | unknown): Promise<string | undefined> {
  try {
    await run();
    return undefined;
  } catch (error) {
    if (error instanceof LoaderError) return error.code;
    throw error;
  }
}

describe('streamTractogram', () => {
  for (const file of ['tracts/tracks300.trk', 'tracts/fornix.tck', 'tracts/fornix.trx', 'tracts/synthetic_10k.trk']) {
    for (const gz of [false, true]) {
      test(`${file}${gz ? ' gzipped' : ''}: the whole file's streamlines and header, in many batches`, async () => {
        const plain = readShared(file);
        const bytes = gz ? gzipSync(plain, { level: 6 }) : plain;
        const reference = parseTractogram(bytes);
        const { result, joined, seen } = await streamed(bytes, 7);
        assert.equal(result.gzip, gz);
        assert.deepStrictEqual(joined.points, reference.points);
        assert.deepStrictEqual(joined.offsets, reference.offsets);
        assert.deepStrictEqual(result.end.header, reference.header);
        assert.ok(result.batches > 1, `${result.batches} batches`);
        // progress.streamlines grows with every batch and ends at the count.
        for (let i = 1; i < seen.length; i++) assert.ok(seen[i]! > seen[i - 1]!);
        assert.equal(seen[seen.length - 1], reference.offsets.length - 1);
      });
    }
  }

  test('a cut gzip TRK (the corpus file) is truncated, as parseTractogram says', async () => {
    const bytes = new Uint8Array(readFileSync(join(REPO_ROOT, 'test/fixtures/bad/trk_gz_cut.trk.gz')));
    assert.equal(await code(() => parseTractogram(bytes)), 'truncated');
    assert.equal(await code(() => streamed(bytes, 1)), 'truncated');
  });

  test('gzip cut inside its trailer is truncated; damaged deflate data is corrupt', async () => {
    const gz = gzipSync(readShared('tracts/fornix.tck'));
    assert.equal(await code(() => streamed(gz.subarray(0, gz.length - 3), 2)), 'truncated');
    const damaged = gz.slice();
    for (let i = 2000; i < 2400; i++) damaged[i] = 0xff;
    assert.equal(await code(() => parseTractogram(damaged)), 'corrupt');
    assert.equal(await code(() => streamed(damaged, 3)), 'corrupt');
  });

  test('a gzip bomb behind a real TRK header is stopped just past what its records declare', async () => {
    const trk = readShared('tracts/tracks300.trk');
    const bomb = new Uint8Array(trk.length + 256 * 2 ** 20);
    bomb.set(trk);
    const gz = gzipSync(bomb, { level: 1 });
    let inflated = -1;
    try {
      await streamTractogram([gz]);
    } catch (error) {
      assert.ok(error instanceof LoaderError && error.code === 'too-large', String(error));
      inflated = error.inflatedBytes ?? -1;
    }
    assert.ok(inflated > trk.length && inflated < trk.length + 4 * 2 ** 20, `stopped after ${inflated} bytes`);
  });

  test('not a tractogram: bad-magic; nothing at all: bad-magic as parseTractogram', async () => {
    assert.equal(await code(() => streamTractogram([new TextEncoder().encode('<html>not found</html>')])), 'bad-magic');
    assert.equal(await code(() => parseTractogram(new Uint8Array(0))), await code(() => streamTractogram([])));
  });

  test('an aborted stream stops', async () => {
    const controller = new AbortController();
    const bytes = readShared('tracts/synthetic_10k.trk');
    let batches = 0;
    await assert.rejects(
      streamTractogram(randomChunks(bytes, prng(4)), {
        signal: controller.signal,
        onBatch: () => {
          if (++batches === 3) controller.abort(new Error('a newer load'));
        },
      }),
      /a newer load/,
    );
    assert.equal(batches, 3);
  });
});
