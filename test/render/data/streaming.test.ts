// The data-side building blocks of streaming in the browser (no element): tractograms parsed from
// the fetch body while it arrives (plain, Content-Encoding gzip from the server, and .gz through
// DecompressionStream), TRX by Range requests and through a server that ignores Range, OME-Zarr
// levels through zarrita. Served by the test server's /range/ and /no-range/ routes
// (scripts/range-server.mjs). Asserts on results and work done, never on time.
import { expect } from '@esm-bundle/chai';
import { parseNifti, parseTractogram, parseTrx, selectStreamlines } from '../../../src/loaders/index.js';
import { streamTractogram } from '../../../src/loaders/stream/index.js';
import type { StreamlineBatch } from '../../../src/loaders/stream/types.js';
import { readTrxUrl } from '../../../src/net/trx-range.js';
import { openOmeZarr, readOmeZarrLevel, loadOmeZarrCoarseToFine } from '../../../src/volume/ome-zarr.js';

async function bytesOf(url: string): Promise<Uint8Array> {
  const response = await fetch(url);
  expect(response.ok, `${url}: HTTP ${response.status}`).to.equal(true);
  return new Uint8Array(await response.arrayBuffer());
}

function sameArray(a: ArrayLike<number>, b: ArrayLike<number>, what: string): void {
  expect(a.length, `${what}: length`).to.equal(b.length);
  for (let i = 0; i < a.length; i++) {
    if (!Object.is(a[i], b[i])) throw new Error(`${what}: element ${i} is ${a[i]}, expected ${b[i]}`);
  }
}

function joined(batches: StreamlineBatch[]) {
  const points: number[] = [];
  const offsets: number[] = [0];
  for (const batch of batches) {
    const base = points.length / 3;
    for (const v of batch.points) points.push(v);
    for (let i = 1; i < batch.offsets.length; i++) offsets.push(base + batch.offsets[i]!);
  }
  return { points: Float32Array.from(points), offsets: Uint32Array.from(offsets) };
}

async function streamedFrom(response: Response) {
  const batches: StreamlineBatch[] = [];
  const result = await streamTractogram(response.body!, { onBatch: (b) => batches.push(b) });
  return { result, ...joined(batches), batches };
}

describe('tractograms streamed from the response body', () => {
  for (const file of ['tracts/tracks300.trk', 'tracts/fornix.tck', 'tracts/fornix_f16.trx']) {
    it(`${file}: the batch parser's streamlines and header, in batches as the body arrives`, async () => {
      const reference = parseTractogram(await bytesOf(`/range/${file}`));
      const { result, points, offsets, batches } = await streamedFrom(await fetch(`/range/${file}`));
      sameArray(offsets, reference.offsets, 'offsets');
      sameArray(points, reference.points, 'points');
      expect(result.end.header.nb_streamlines).to.equal(reference.header.nb_streamlines);
      expect(batches.length).to.be.greaterThan(0);
    });
  }

  it('a TCK the server sends gzip-encoded (the browser decodes it) reads the same', async () => {
    const response = await fetch('/range/tracts/nibabel_standard.tck');
    const reference = parseTractogram(await bytesOf('/no-range/tracts/nibabel_standard.tck'));
    const { offsets, points } = await streamedFrom(response);
    sameArray(offsets, reference.offsets, 'offsets');
    sameArray(points, reference.points, 'points');
  });

  it('a gzip file is inflated through DecompressionStream while it arrives', async () => {
    const plain = await bytesOf('/range/tracts/synthetic_10k.trk');
    const gz = new Uint8Array(await new Response(new Blob([plain as Uint8Array<ArrayBuffer>]).stream().pipeThrough(new CompressionStream('gzip'))).arrayBuffer());
    const reference = parseTractogram(plain);
    const chunks = Array.from({ length: Math.ceil(gz.length / 65536) }, (_, k) => gz.subarray(k * 65536, (k + 1) * 65536));
    const batches: StreamlineBatch[] = [];
    const result = await streamTractogram(chunks, { onBatch: (b) => batches.push(b) });
    expect(result.gzip).to.equal(true);
    expect(batches.length).to.be.greaterThan(10);
    const j = joined(batches);
    sameArray(j.offsets, reference.offsets, 'offsets');
    expect(j.points.length).to.equal(reference.points.length);
  });

  it('a cut gzip TRK from the hostile corpus is truncated', async () => {
    const response = await fetch('/range/bad/trk_gz_cut.trk.gz');
    let code = 'none';
    try {
      await streamTractogram(response.body!);
    } catch (error) {
      code = (error as { code?: string }).code ?? String(error);
    }
    expect(code).to.equal('truncated');
  });
});

describe('TRX by ranges', () => {
  it('a group selection fetches only its part of the file; a server that ignores Range gives the same by one download', async () => {
    const whole = parseTrx(await bytesOf('/no-range/tracts/synthetic_10k.trx'));
    const want = selectStreamlines(whole, Uint32Array.from(whole.groups.long!).sort());
    const ranged = await readTrxUrl('/range/tracts/synthetic_10k.trx', { selection: { groups: ['long'] }, gapBytes: 0 });
    expect(ranged.via).to.equal('ranges');
    sameArray(ranged.tractogram.offsets, want.offsets, 'offsets');
    sameArray(ranged.tractogram.points, want.points, 'points');
    expect(ranged.bytesFetched).to.be.lessThan(0.75 * ranged.fileBytes);
    const downloaded = await readTrxUrl('/no-range/tracts/synthetic_10k.trx', { selection: { groups: ['long'] } });
    expect(downloaded.via).to.equal('download');
    sameArray(downloaded.tractogram.offsets, want.offsets, 'offsets (download)');
    sameArray(downloaded.tractogram.points, want.points, 'points (download)');
  });
});

describe('OME-Zarr', () => {
  it('the MNI T1 as NGFF 0.5 / Zarr v3: level 0 equals the NIfTI, coarse to fine', async () => {
    const nifti = parseNifti(await bytesOf('/shared-data/volumes/mni_icbm152_t1_tal_nlin_sym_09a_converted.nii.gz'));
    const levels: number[] = [];
    const volume = await loadOmeZarrCoarseToFine('/range/ome-zarr/mni_v05.ome.zarr', {
      budget: { maxVolumeBytes: 64 * 2 ** 20, max3dTextureSize: 2048 },
      onVolume: (_v, level) => levels.push(level),
    });
    expect(levels).to.deep.equal([2, 0]);
    expect(volume.dims).to.deep.equal(nifti.dims);
    expect(volume.affine).to.deep.equal(nifti.affine);
    sameArray(volume.data, nifti.data, 'voxels');
  });

  it('NGFF 0.4 5D: frame 2, channel 1', async () => {
    const image = await openOmeZarr(`${location.origin}/range/ome-zarr/tczyx_v04.ome.zarr`);
    const v = await readOmeZarrLevel(image, 0, { frame: 2, channel: 1 });
    expect(v.dims).to.deep.equal([16, 24, 20]);
    expect(v.data[(19 * 24 + 23) * 16 + 15]).to.equal(2000 + 100 + ((15 + 46 + 57) % 97));
  });
});

describe('from another origin (CORS)', () => {
  it('TRX by ranges and an OME-Zarr level, cross-origin: Range and If-Range pass the preflight, Content-Range is readable', async () => {
    const { url } = (await (await fetch('/range-origin')).json()) as { url: string };
    expect(new URL(url).origin).to.not.equal(location.origin);
    const whole = parseTrx(await bytesOf('/no-range/tracts/fornix.trx'));
    const ranged = await readTrxUrl(`${url}/tracts/fornix.trx`, { selection: { streamlines: [0, 1, 2, 299] } });
    expect(ranged.via).to.equal('ranges');
    const want = selectStreamlines(whole, [0, 1, 2, 299]);
    sameArray(ranged.tractogram.points, want.points, 'points');
    const image = await openOmeZarr(`${url}/tczyx_v04.ome.zarr`);
    const v = await readOmeZarrLevel(image, 1, { frame: 1 });
    expect(v.dims).to.deep.equal([8, 12, 10]);
  });
});
