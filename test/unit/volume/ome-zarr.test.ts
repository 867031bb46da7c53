// The OME-Zarr reader (zarrita underneath) on images written by ome-zarr-py / zarr-python
// (scripts/ome-zarr-fixtures.mjs), served by a local range server: levels, affines in RAS+ mm,
// the voxels equal to the NIfTI's, 5D frame/channel selection, budgets, boxes, missing chunks,
// retries on a fake clock, de-duplication, abort, and bad metadata. No wall-clock assertion.
import assert from 'node:assert/strict';
import { cpSync, mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { after, before, describe, test } from 'node:test';
import { LoaderError, parseNifti } from '../../../src/loaders/index.js';
import { ChunkCache, chooseLevel, coarsestLevel, loadOmeZarrCoarseToFine, openOmeZarr, readOmeZarrLevel } from '../../../src/volume/ome-zarr.js';
import { ensureOmeZarr } from '../../../scripts/ome-zarr-fixtures.mjs';
import { startRangeServer } from '../../../scripts/range-server.mjs';
import { readShared } from '../../helpers/shared-data.js';

const made = ensureOmeZarr('fixtures');
const CI = /^(1|true|yes)$/i.test(process.env.CI ?? '');
const skip = made.dir === null ? `no OME-Zarr fixtures: ${made.reason}` : false;
if (skip && CI) throw new Error(String(skip));

const mni = parseNifti(readShared('volumes/mni_icbm152_t1_tal_nlin_sym_09a_converted.nii.gz'));
let server: Awaited<ReturnType<typeof startRangeServer>>;
let temp: string;
before(async () => {
  if (made.dir === null) return;
  temp = mkdtempSync(join(tmpdir(), 'bvv-omezarr-'));
  server = await startRangeServer({ roots: [made.dir, temp] });
});
after(async () => {
  await server?.close();
  if (temp) rmSync(temp, { recursive: true, force: true });
});

const code = async (run: () => Promise<unknown>) => {
  try {
    await run();
    return 'ok';
  } catch (error) {
    return error instanceof LoaderError ? error.code : `other: ${error}`;
  }
};

describe('OME-Zarr', { skip }, () => {
  for (const name of ['mni_v04.ome.zarr', 'mni_v05.ome.zarr']) {
    test(`${name}: 3 levels, level 0 equals the NIfTI (voxels and affine), coarser levels' affines`, async () => {
      const image = await openOmeZarr(`${server.url}/${name}`);
      assert.equal(image.zarrFormat, name.includes('v05') ? 3 : 2);
      assert.equal(image.version, name.includes('v05') ? '0.5' : '0.4');
      assert.deepEqual(image.levels.map((l) => l.dims), [[197, 233, 189], [99, 117, 95], [50, 59, 48]]);
      const volume = await readOmeZarrLevel(image, 0);
      assert.deepEqual(volume.dims, mni.dims);
      assert.deepEqual(volume.affine, mni.affine);
      assert.equal(volume.datatype, 'uint8');
      assert.deepStrictEqual(volume.data, mni.data);
      // Level 2: 4 mm voxels centred on 4x4x4 blocks of the 1 mm grid.
      const l2 = image.levels[2]!;
      assert.deepEqual(l2.voxelSize, [4, 4, 4]);
      assert.deepEqual([l2.affine[3], l2.affine[7], l2.affine[11]], [mni.affine[3]! + 1.5, mni.affine[7]! + 1.5, mni.affine[11]! + 1.5]);
      assert.equal(coarsestLevel(image), 2);
    });
  }

  test('level choice: the finest level within the voxel budget and the texture limit', async () => {
    const image = await openOmeZarr(`${server.url}/mni_v04.ome.zarr`);
    assert.equal(chooseLevel(image, { maxVolumeBytes: 16 * 2 ** 20, max3dTextureSize: 2048 }), 0);
    assert.equal(chooseLevel(image, { maxVolumeBytes: 2 * 2 ** 20, max3dTextureSize: 2048 }), 1);
    assert.equal(chooseLevel(image, { maxVolumeBytes: 16 * 2 ** 20, max3dTextureSize: 128 }), 1);
    assert.equal(chooseLevel(image, { maxVolumeBytes: 16 * 2 ** 20, max3dTextureSize: 64 }), 2);
    assert.throws(() => chooseLevel(image, { maxVolumeBytes: 1000, max3dTextureSize: 2048 }), { code: 'too-large' });
  });

  test('coarse to fine: the coarsest level first, then the finest that fits; progress per chunk', async () => {
    const seen: [number, boolean, number[]][] = [];
    const progress: number[] = [];
    const last = await loadOmeZarrCoarseToFine(`${server.url}/mni_v05.ome.zarr`, {
      budget: { maxVolumeBytes: 4 * 2 ** 20, max3dTextureSize: 2048 },
      onVolume: (v, level, final) => seen.push([level, final, v.dims]),
      onProgress: (done) => progress.push(done),
    });
    assert.deepEqual(seen, [[2, false, [50, 59, 48]], [1, true, [99, 117, 95]]]);
    assert.deepEqual(last.dims, [99, 117, 95]);
    // 1 chunk for level 2 (64^3 covers it), 2x2x2 for level 1.
    assert.deepEqual(progress, [1, 1, 2, 3, 4, 5, 6, 7, 8]);
  });

  test('5D (t, c, z, y, x): frame and channel select the 3D volume', async () => {
    const image = await openOmeZarr(`${server.url}/tczyx_v04.ome.zarr`);
    assert.deepEqual(image.axisIndex, { x: 4, y: 3, z: 2, t: 0, c: 1 });
    for (const [frame, channel] of [[0, 0], [2, 1], [1, 0]] as const) {
      const v = await readOmeZarrLevel(image, 0, { frame, channel });
      assert.deepEqual(v.dims, [16, 24, 20]);
      assert.deepEqual(v.voxelSize, [2, 2, 2]);
      assert.deepEqual(v.affine, [2, 0, 0, -16, 0, 2, 0, -24, 0, 0, 2, -20, 0, 0, 0, 1]);
      for (const [i, j, k] of [[0, 0, 0], [15, 23, 19], [3, 7, 11]] as const) {
        assert.equal(v.data[(k * 24 + j) * 16 + i], 1000 * frame + 100 * channel + ((i + 2 * j + 3 * k) % 97));
      }
    }
    await assert.rejects(readOmeZarrLevel(image, 0, { frame: 3 }), RangeError);
  });

  test('a box of the finest level: its voxels and its origin; chunks outside it are not fetched', async () => {
    const image = await openOmeZarr(`${server.url}/mni_v04.ome.zarr`);
    const before = image.counters.requests;
    const box = { min: [70, 80, 60] as [number, number, number], max: [130, 120, 100] as [number, number, number] };
    const v = await readOmeZarrLevel(image, 0, { box });
    assert.equal(v.stats.chunks, 4); // x chunks 1..2, y 1, z 0..1
    assert.equal(image.counters.requests - before, v.stats.chunks);
    assert.deepEqual(v.dims, [60, 40, 40]);
    assert.deepEqual([v.affine[3], v.affine[7], v.affine[11]], [mni.affine[3]! + 70, mni.affine[7]! + 80, mni.affine[11]! + 60]);
    for (const [i, j, k] of [[0, 0, 0], [59, 39, 39], [10, 20, 30]] as const) {
      assert.equal(v.data[(k * 40 + j) * 60 + i], mni.data[((k + 60) * 233 + j + 80) * 197 + i + 70]);
    }
  });

  test('de-duplication and a bounded chunk cache: the second read of a region fetches nothing', async () => {
    const image = await openOmeZarr(`${server.url}/mni_v04.ome.zarr`);
    const cache = new ChunkCache(8 * 2 ** 20);
    const box = { min: [0, 0, 0] as [number, number, number], max: [100, 100, 100] as [number, number, number] };
    const [a, b] = await Promise.all([readOmeZarrLevel(image, 0, { box, cache }), readOmeZarrLevel(image, 0, { box, cache })]);
    assert.deepStrictEqual(a.data, b.data);
    assert.equal(cache.joined + cache.hits, 8, 'the second read joined or reused every chunk');
    const requests = image.counters.requests;
    const c = await readOmeZarrLevel(image, 0, { box, cache });
    assert.equal(image.counters.requests, requests);
    assert.equal(c.stats.cacheHits, 8);
    assert.ok(cache.bytes <= 8 * 2 ** 20);
  });

  test('a missing chunk (404) is the fill value (Zarr spec), counted', async () => {
    // zarr-python writes no chunk that is all fill value (the MNI's empty corners): those are missing too.
    const intact = await readOmeZarrLevel(await openOmeZarr(`${server.url}/mni_v04.ome.zarr`), 0);
    assert.ok(intact.stats.missingChunks > 0);
    const image = await openOmeZarr(`${server.url}/missing_chunk_v04.ome.zarr`);
    const v = await readOmeZarrLevel(image, 0);
    assert.equal(v.stats.missingChunks, intact.stats.missingChunks + 1);
    // Chunk (1,1,1): z, y, x 64..127.
    assert.equal(v.data[(100 * 233 + 100) * 197 + 100], 0);
    assert.notEqual(mni.data[(100 * 233 + 100) * 197 + 100], 0);
    assert.equal(v.data[(10 * 233 + 100) * 197 + 100], mni.data[(10 * 233 + 100) * 197 + 100]);
  });

  test('server errors are retried with back-off (fake clock), then reported; abort stops', async () => {
    const image = await openOmeZarr(`${server.url}/mni_v04.ome.zarr`);
    const waits: number[] = [];
    // A broken network: every chunk request fails.
    const array = image.levels[2]!.array as unknown as { getChunk: (...a: unknown[]) => Promise<unknown> };
    const real = array.getChunk.bind(array);
    let failures = 2;
    array.getChunk = async (...args) => {
      if (failures-- > 0) throw new Error('Unexpected response status 503 Service Unavailable');
      return real(...args);
    };
    const v = await readOmeZarrLevel(image, 2, { sleep: async (ms) => void waits.push(ms), backoffMs: 100 });
    assert.deepEqual(waits, [100, 200]);
    assert.equal(v.stats.retries, 2);
    failures = 100;
    assert.equal(await code(() => readOmeZarrLevel(image, 2, { sleep: async () => undefined, retries: 3 })), 'corrupt');
    array.getChunk = real;
    const controller = new AbortController();
    controller.abort(new Error('a newer src'));
    await assert.rejects(readOmeZarrLevel(image, 0, { signal: controller.signal }), /a newer src/);
  });

  test('bad metadata: absurd shapes are too-large before any chunk, negative ones corrupt; not OME-Zarr is bad-magic', async () => {
    const copy = (name: string) => {
      const dir = join(temp, name);
      cpSync(join(made.dir!, 'mni_v04.ome.zarr'), dir, { recursive: true });
      return dir;
    };
    const huge = copy('huge.ome.zarr');
    for (const level of ['s0', 's1', 's2']) {
      const zarray = JSON.parse(readFileSync(join(huge, level, '.zarray'), 'utf8'));
      zarray.shape = [100000, 100000, 100000];
      writeFileSync(join(huge, level, '.zarray'), JSON.stringify(zarray));
    }
    const image = await openOmeZarr(`${server.url}/huge.ome.zarr`);
    assert.throws(() => chooseLevel(image, { maxVolumeBytes: 256 * 2 ** 20, max3dTextureSize: 2048 }), { code: 'too-large' });
    const requests = image.counters.requests;
    assert.equal(await code(() => readOmeZarrLevel(image, 0, { maxVolumeBytes: 256 * 2 ** 20 })), 'too-large');
    assert.equal(image.counters.requests, requests);

    const negative = copy('negative.ome.zarr');
    const zarray = JSON.parse(readFileSync(join(negative, 's0', '.zarray'), 'utf8'));
    zarray.shape = [189, -233, 197];
    writeFileSync(join(negative, 's0', '.zarray'), JSON.stringify(zarray));
    assert.equal(await code(() => openOmeZarr(`${server.url}/negative.ome.zarr`)), 'corrupt');

    const cut = copy('cut-chunk.ome.zarr');
    writeFileSync(join(cut, 's2', '0', '0', '0'), readFileSync(join(cut, 's2', '0', '0', '0')).subarray(0, 100));
    const cutImage = await openOmeZarr(`${server.url}/cut-chunk.ome.zarr`);
    assert.equal(await code(() => readOmeZarrLevel(cutImage, 2, { sleep: async () => undefined })), 'corrupt');

    assert.equal(await code(() => openOmeZarr(`${server.url}/nothing-here.ome.zarr`)), 'bad-magic');
    const plain = copy('plain.ome.zarr');
    writeFileSync(join(plain, '.zattrs'), '{}');
    assert.equal(await code(() => openOmeZarr(`${server.url}/plain.ome.zarr`)), 'bad-magic');
  });
});
