// An OME-Zarr `src` (src/element/ome-zarr-volume.ts) without a browser: which URLs are one, which
// level the budget and the renderer's texture limit pick, how many chunks progress counts; and the
// LayerLoader contract a layer's own load task runs under (run / loadsItself): what it shows on the
// way is applied without `load`, progress stops once it is replaced, a failure after a shown step
// keeps that step and fires `error`.
import assert from 'node:assert/strict';
import { describe, test } from 'node:test';
import { chooseVolumeLevel, isOmeZarrUrl, levelChunkCount, omeZarrFrames } from '../../../src/element/ome-zarr-volume.js';
import { LayerLoader, type LoadStep } from '../../../src/element/layer-loader.js';
import { LoaderError } from '../../../src/loaders/errors.js';
import type { OmeZarrImage, OmeZarrLevel } from '../../../src/volume/ome-zarr.js';

/** An image with the MNI T1's three levels (uint8, 64^3 chunks), with or without t and c axes. */
function image(lead: ('t' | 'c')[] = [], leadSizes: number[] = []): OmeZarrImage {
  const dims: [number, number, number][] = [
    [197, 233, 189],
    [99, 117, 95],
    [50, 59, 48],
  ];
  const levels = dims.map((d, i) => ({
    path: `s${i}`,
    shape: [...leadSizes, d[2], d[1], d[0]],
    chunks: [...leadSizes.map(() => 1), 64, 64, 64],
    dtype: 'uint8',
    dims: d,
    voxelSize: [2 ** i, 2 ** i, 2 ** i],
    affine: [],
    bytes: d[0] * d[1] * d[2],
    array: null,
  })) as unknown as OmeZarrLevel[];
  const n = lead.length;
  const axisIndex: OmeZarrImage['axisIndex'] = { z: n, y: n + 1, x: n + 2 };
  lead.forEach((name, i) => (axisIndex[name] = i));
  return { url: 'mem://mni.ome.zarr', version: '0.4', zarrFormat: 2, axes: [], levels, axisIndex, attributes: {}, counters: { requests: 0, bytes: 0, missing: 0 } };
}

const MiB = 2 ** 20;

describe('an OME-Zarr src', () => {
  test('detected by a path ending in .zarr or .zarr/ (any case, query and fragment aside); nothing else', () => {
    for (const url of ['a.zarr', 'https://s3.example.org/idr/6001240.zarr', '/data/mni.ome.zarr/', 'x.OME.ZARR', 'b.zarr?token=abc', 'b.zarr/#v', '  c.zarr  ']) {
      assert.equal(isOmeZarrUrl(url), true, url);
    }
    for (const url of ['t1.nii.gz', 'a.zarr/s0', 'a.zarr.nii', 'zarr', 'x.zarr2', 'https://h/?f=a.zarr', 'a.zip']) {
      assert.equal(isOmeZarrUrl(url), false, url);
    }
  });

  test('WebGL2: the finest level within the bytes and MAX_3D_TEXTURE_SIZE; too-large when not even the coarsest fits', () => {
    const mni = image();
    assert.equal(chooseVolumeLevel(mni, 256 * MiB, { kind: '3d', maxSide: 2048 }), 0);
    assert.equal(chooseVolumeLevel(mni, 2 * MiB, { kind: '3d', maxSide: 2048 }), 1);
    assert.equal(chooseVolumeLevel(mni, 256 * MiB, { kind: '3d', maxSide: 128 }), 1);
    // Without a context: the side WebGL2 guarantees (256).
    assert.equal(chooseVolumeLevel(mni, 256 * MiB, null), 0);
    assert.throws(() => chooseVolumeLevel(mni, 0.1 * MiB, { kind: '3d', maxSide: 2048 }), (e: unknown) => e instanceof LoaderError && e.code === 'too-large');
  });

  test('WebGL1: the finest level whose slices fit the mosaic unfiltered, else the coarsest within the bytes', () => {
    const mni = image();
    // 4096²: 20 x 17 tiles of 197 x 233 hold 189 slices.
    assert.equal(chooseVolumeLevel(mni, 256 * MiB, { kind: 'mosaic', maxSize: 4096 }), 0);
    // 1024²: level 0 gets 20 tiles (189 needed), level 1 80 (95 needed), level 2 340 (48).
    assert.equal(chooseVolumeLevel(mni, 256 * MiB, { kind: 'mosaic', maxSize: 1024 }), 2);
    // 256²: nothing fits unfiltered: the coarsest (the mosaic box-filters it).
    assert.equal(chooseVolumeLevel(mni, 256 * MiB, { kind: 'mosaic', maxSize: 256 }), 2);
    // The bytes come first.
    assert.equal(chooseVolumeLevel(mni, 2 * MiB, { kind: 'mosaic', maxSize: 4096 }), 1);
    assert.throws(() => chooseVolumeLevel(mni, 0.1 * MiB, { kind: 'mosaic', maxSize: 4096 }), (e: unknown) => e instanceof LoaderError && e.code === 'too-large');
  });

  test('progress counts the chunks of one frame and channel; frames are the t axis', () => {
    const mni = image();
    assert.deepEqual([0, 1, 2].map((i) => levelChunkCount(mni, i)), [4 * 4 * 3, 2 * 2 * 2, 1]);
    assert.equal(omeZarrFrames(mni), 1);
    const series = image(['t', 'c'], [5, 2]);
    assert.equal(levelChunkCount(series, 0), 48);
    assert.equal(omeZarrFrames(series), 5);
  });
});

describe('LayerLoader: a layer that loads a URL itself', () => {
  function harness() {
    const events: { type: string; detail: Record<string, unknown> }[] = [];
    const applied: string[] = [];
    let pending = 0;
    let task: (step: LoadStep<string>) => Promise<string> = async () => 'final';
    const loader = new LayerLoader<string>(
      { dispatchEvent: (event: Event) => (events.push({ type: event.type, detail: (event as CustomEvent).detail }), true) },
      { beginLoad: () => pending++, endLoad: () => pending-- },
      {
        layer: 'volume',
        isParsed: (_v): _v is string => false,
        parse: () => 'parsed',
        apply: (value) => applied.push(value),
        loadsItself: (url) => (url.endsWith('.zarr') ? (step) => task(step) : null),
      },
    );
    return { loader, events, applied, pending: () => pending, setTask: (t: typeof task) => (task = t) };
  }

  test('what it shows on the way is applied without load; progress carries its unit; load once at the end', async () => {
    const h = harness();
    h.setTask(async (step) => {
      step.progress(1, 3, 'chunks');
      step.show('coarse');
      step.progress(3, 3, 'chunks');
      return 'fine';
    });
    assert.equal(await h.loader.load('a.zarr'), 'applied');
    assert.deepEqual(h.applied, ['coarse', 'fine']);
    assert.deepEqual(h.events.map((e) => e.type), ['progress', 'progress', 'load']);
    assert.deepEqual(h.events[0]!.detail, { layer: 'volume', loaded: 1, total: 3, unit: 'chunks' });
    assert.deepEqual(h.events[2]!.detail, { layer: 'volume', url: 'a.zarr' });
    assert.equal(h.pending(), 0);
  });

  test('a failure after a shown step keeps that step on show and fires error with the loader code', async () => {
    const h = harness();
    h.setTask(async (step) => {
      step.show('coarse');
      throw new LoaderError('corrupt', 'the fine level is cut');
    });
    assert.equal(await h.loader.load('b.zarr'), 'failed');
    assert.deepEqual(h.applied, ['coarse']);
    assert.deepEqual(h.events.map((e) => [e.type, e.detail.code]), [['error', 'corrupt']]);
  });

  test('replaced: abort fires, its signal is aborted, and nothing of it is shown or reported after', async () => {
    const h = harness();
    let release!: () => void;
    let seen: AbortSignal | null = null;
    h.setTask(async (step) => {
      seen = step.signal;
      step.progress(1, 2, 'chunks');
      await new Promise<void>((resolve) => (release = resolve));
      step.progress(2, 2, 'chunks');
      step.show('late');
      return 'stale';
    });
    const first = h.loader.load('c.zarr');
    await Promise.resolve();
    h.setTask(async () => 'next');
    const second = h.loader.load('d.zarr');
    release();
    assert.deepEqual(await Promise.all([first, second]), ['replaced', 'applied']);
    assert.equal(seen!.aborted, true);
    assert.deepEqual(h.applied, ['next']);
    assert.deepEqual(h.events.map((e) => [e.type, e.detail.url ?? e.detail.loaded]), [['progress', 1], ['abort', 'c.zarr'], ['load', 'd.zarr']]);
    assert.equal(h.pending(), 0);
  });

  test('other URLs take the fetch-and-parse path', async () => {
    const h = harness();
    // Not fetched here: a URL that cannot be fetched fails through the ordinary path (no task run).
    h.setTask(async () => assert.fail('the task ran for a NIfTI URL'));
    assert.equal(await h.loader.load('http://127.0.0.1:9/t1.nii.gz'), 'failed');
    assert.equal(h.events.at(-1)!.type, 'error');
  });
});
