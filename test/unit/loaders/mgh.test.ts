import { describe, test } from 'node:test';
import assert from 'node:assert/strict';
import { createHash } from 'node:crypto';
import { readdirSync } from 'node:fs';
import { join } from 'node:path';
import { gunzipSync, gzipSync } from 'node:zlib';
import { REFUSAL_ALLOCATION_BYTES, arrayBufferGrowth, expectLoaderError } from '../../helpers/loader-errors.js';
import { parseMgh } from '../../../src/loaders/mgh.js';
import { aff2axcodes } from '../../../src/loaders/orientation.js';
import type { Volume } from '../../../src/loaders/types.js';
import { readGolden, readShared, sharedDataDir } from '../../helpers/shared-data.js';

/** Relative tolerance for affines, plus an absolute floor for entries that are 0. */
const AFFINE_REL_TOL = 1e-5;
const AFFINE_ABS_TOL = 1e-6;
/** World coordinates of the voxel samples (nibabel applies a float32 affine). */
const WORLD_ABS_TOL = 1e-4;
/** Float64 sums and means (numpy's pairwise order vs ours). */
const STATS_REL_TOL = 1e-9;
/** MGH layout (big-endian), independent of the loader. */
const DATA_OFFSET = 284;
const OFF_DIMS = 4;
const OFF_TYPE = 20;
const OFF_GOOD_RAS = 28;
const SMALL_MGH = 'volumes/small_64D.mgh';
const TEST_MGZ = 'volumes/nibabel_test.mgz';
const MNI_MGZ = 'volumes/mni152_t1_1mm.mgz';

// ------------------------------------------------------------------ helpers


function close(actual: number, expected: number, rel: number, abs: number, what: string): void {
  const tol = Math.max(abs, rel * Math.abs(expected));
  assert.ok(Math.abs(actual - expected) <= tol, `${what}: ${actual} vs golden ${expected} (tolerance ${tol})`);
}

function closeList(actual: readonly number[], expected: readonly number[], rel: number, abs: number, what: string): void {
  assert.equal(actual.length, expected.length, `${what}: length`);
  expected.forEach((e, n) => close(actual[n]!, e, rel, abs, `${what}[${n}]`));
}

/** Uncompressed bytes of a reference file (a fresh, writable copy). */
function rawFile(path: string): Uint8Array {
  const bytes = readShared(path);
  return bytes[0] === 0x1f && bytes[1] === 0x8b ? new Uint8Array(gunzipSync(bytes)) : new Uint8Array(bytes);
}

function edit(source: Uint8Array, change: (view: DataView, bytes: Uint8Array) => void): Uint8Array {
  const bytes = new Uint8Array(source);
  change(new DataView(bytes.buffer), bytes);
  return bytes;
}

function flatIndex(index: readonly number[], dims: readonly number[]): number {
  let flat = 0;
  for (let axis = index.length - 1; axis >= 0; axis--) flat = flat * dims[axis]! + index[axis]!;
  return flat;
}

function unflatIndex(flat: number, dims: readonly number[]): number[] {
  return dims.map((size) => {
    const i = flat % size;
    flat = (flat - i) / size;
    return i;
  });
}

function statistics(data: ArrayLike<number>) {
  let nan = 0, nonzero = 0, min = Infinity, max = -Infinity, sum = 0, firstMax = -1;
  for (let n = 0; n < data.length; n++) {
    const v = data[n]!;
    if (Number.isNaN(v)) { nan++; continue; }
    if (v !== 0) nonzero++;
    if (v < min) min = v;
    if (v > max) { max = v; firstMax = n; }
    sum += v;
  }
  return { count: data.length, nan, nonzero, min, max, sum, mean: sum / (data.length - nan), firstMax };
}

function mghFiles(): string[] {
  return readdirSync(join(sharedDataDir(), 'volumes'))
    .filter((f) => /\.mg[hz]$/.test(f))
    .sort()
    .map((f) => `volumes/${f}`);
}

const cache = new Map<string, Volume>();
function parsed(path: string): Volume {
  let v = cache.get(path);
  if (!v) {
    v = parseMgh(readShared(path));
    cache.set(path, v);
  }
  return v;
}

// ------------------------------------------------------------------ golden comparisons

test('the reference folder holds the MGH/MGZ files this suite expects', () => {
  const files = mghFiles();
  for (const expected of [SMALL_MGH, TEST_MGZ, MNI_MGZ]) assert.ok(files.includes(expected), `${expected} missing`);
});

for (const path of mghFiles()) {
  describe(`golden: ${path}`, () => {
    const golden = readGolden(path);

    test('file matches the sha256 and size recorded in its golden file', () => {
      const bytes = readShared(path);
      assert.equal(bytes.length, golden.size_bytes);
      assert.equal(createHash('sha256').update(bytes).digest('hex'), golden.sha256);
    });

    test('header fields as stored, footer and tags', () => {
      const h = parsed(path).header as Record<string, any>;
      const g = golden.header;
      assert.equal(h.format, 'mgh');
      assert.equal(h.gzipped, golden.gzipped);
      for (const key of ['endianness', 'version', 'type', 'type_name', 'dof', 'goodRASFlag', 'data_offset', 'data_size_bytes', 'footer_offset']) {
        assert.equal(h[key], g[key], key);
      }
      assert.deepEqual(h.dims, g.dims);
      assert.deepEqual(h.delta, g.delta);
      assert.deepEqual(h.Mdc, g.Mdc);
      assert.deepEqual(h.Pxyz_c, g.Pxyz_c);
      assert.equal(h.rasDefaultsApplied, g.goodRASFlag === 0);
      assert.equal(h.hasFooter, g.footer !== null);
      if (g.footer) {
        for (const key of ['tr', 'flip_angle', 'te', 'ti', 'fov']) assert.equal(h[key], g.footer[key], key);
        assert.equal(h.bytes_after_footer, g.bytes_after_footer);
      }
      const expectedTags = (g.tags as any[]).map(({ nonzero_bytes: _n, ...rest }) => rest);
      assert.deepEqual(h.tags, expectedTags);
    });

    test('shape, voxel size (delta, + TR for 4-D), datatype, no scaling', () => {
      const v = parsed(path);
      assert.deepEqual(v.dims, golden.shape);
      const delta = golden.header_as_interpreted_by_nibabel.delta;
      assert.deepEqual(v.voxelSize, golden.shape.length === 4 ? [...delta, golden.header.footer?.tr ?? 0] : delta);
      assert.equal(v.datatype, golden.data.dtype);
      assert.equal(v.data.length, golden.data.count);
      assert.equal(v.slope, 1);
      assert.equal(v.inter, 0);
    });

    test('affine (M = Mdcᵀ·diag(delta), t = Pxyz_c − M·dims/2), axcodes and vox2ras_tkr', () => {
      const v = parsed(path);
      closeList(v.affine, golden.affine.flat(), AFFINE_REL_TOL, AFFINE_ABS_TOL, 'affine');
      assert.deepEqual(aff2axcodes(v.affine), golden.axcodes);
      closeList((v.header as any).vox2ras_tkr, golden.vox2ras_tkr.flat(), AFFINE_REL_TOL, AFFINE_ABS_TOL, 'vox2ras_tkr');
    });

    test('data statistics, first maximum, voxel samples and their world coordinates', () => {
      const v = parsed(path);
      const s = statistics(v.data);
      const g = golden.data;
      assert.equal(s.count, g.count);
      assert.equal(s.nan, g.nan_count);
      assert.equal(s.nonzero, g.nonzero_count);
      assert.equal(s.min, g.min);
      assert.equal(s.max, g.max);
      close(s.sum, g.sum, STATS_REL_TOL, 0, 'sum');
      close(s.mean, g.mean, STATS_REL_TOL, 0, 'mean');
      assert.deepEqual(unflatIndex(s.firstMax, v.dims), golden.first_max_voxel_index_file_order);
      golden.voxel_samples.forEach((sample: any, n: number) => {
        assert.equal(v.data[flatIndex(sample.index, v.dims)], sample.value, `value at ${sample.index}`);
        const [i, j, k] = sample.index as number[];
        const a = v.affine;
        const world = [0, 1, 2].map((r) => a[r * 4]! * i! + a[r * 4 + 1]! * j! + a[r * 4 + 2]! * k! + a[r * 4 + 3]!);
        closeList(world, golden.voxel_samples_world_mm[n], AFFINE_REL_TOL, WORLD_ABS_TOL, `world mm of ${sample.index}`);
      });
    });
  });
}

// ------------------------------------------------------------------ variants that must parse

describe('input forms and compression', () => {
  test('small_64D.mgh gzipped in the test parses like the plain file; the MGZ decompressed parses like the MGZ', () => {
    const plain = parsed(SMALL_MGH);
    const gz = parseMgh(gzipSync(readShared(SMALL_MGH)));
    assert.deepEqual(gz.data, plain.data);
    assert.deepEqual(gz.affine, plain.affine);
    assert.equal(gz.header.gzipped, true);
    const unzipped = parseMgh(rawFile(TEST_MGZ));
    assert.deepEqual(unzipped.data, parsed(TEST_MGZ).data);
    assert.equal(unzipped.header.gzipped, false);
  });

  test('ArrayBuffer, unaligned view and DataView give the same volume; data is a fresh aligned copy', () => {
    const file = rawFile(SMALL_MGH);
    const padded = new Uint8Array(file.length + 3);
    padded.set(file, 3);
    for (const input of [file.slice().buffer, padded.subarray(3), new DataView(padded.buffer, 3, file.length), Buffer.from(file)]) {
      const v = parseMgh(input);
      assert.deepEqual(v.data, parsed(SMALL_MGH).data);
      assert.equal(v.data.byteOffset, 0);
      assert.notEqual(v.data.buffer, padded.buffer);
    }
  });

  test('the int16 voxels are byte-swapped from big-endian (first voxel read by hand)', () => {
    const file = rawFile(SMALL_MGH);
    const view = new DataView(file.buffer);
    const v = parsed(SMALL_MGH);
    for (const n of [0, 1, 999, 64999]) assert.equal(v.data[n], view.getInt16(DATA_OFFSET + 2 * n, false));
  });

  test('type 1 (int32) and type 10 (uint16, nibabel >= 5.4) are read', () => {
    const file = rawFile(SMALL_MGH);
    const source = new DataView(file.buffer);
    const voxels = 65000;
    const int32 = new Uint8Array(DATA_OFFSET + voxels * 4);
    int32.set(file.subarray(0, DATA_OFFSET));
    const view = new DataView(int32.buffer);
    view.setInt32(OFF_TYPE, 1, false);
    for (let n = 0; n < voxels; n++) view.setInt32(DATA_OFFSET + 4 * n, source.getInt16(DATA_OFFSET + 2 * n, false) * 1000, false);
    const v32 = parseMgh(int32);
    assert.equal(v32.datatype, 'int32');
    assert.ok(v32.data instanceof Int32Array);
    assert.equal(statistics(v32.data).sum, readGolden(SMALL_MGH).data.sum * 1000);
    assert.equal(v32.header.hasFooter, false);

    const u16 = parseMgh(edit(file, (dv) => dv.setInt32(OFF_TYPE, 10, false)));
    assert.equal(u16.datatype, 'uint16');
    assert.ok(u16.data instanceof Uint16Array);
    assert.equal(statistics(u16.data).sum, readGolden(SMALL_MGH).data.sum); // all values are >= 0
  });

  test('goodRASFlag 0: nibabel\'s defaults (delta 1, Mdc [[-1,0,0],[0,0,1],[0,-1,0]], Pxyz_c 0); stored values kept in the header', () => {
    const v = parseMgh(edit(rawFile(SMALL_MGH), (dv) => dv.setInt16(OFF_GOOD_RAS, 0, false)));
    // Columns of M are the Mdc rows: (-1,0,0), (0,0,1), (0,-1,0); t = -M·(10,10,10)/2.
    assert.deepEqual(v.affine, [-1, 0, 0, 5, 0, 0, -1, 5, 0, 1, 0, -5, 0, 0, 0, 1]);
    assert.deepEqual(v.voxelSize, [1, 1, 1, 0]);
    assert.equal(v.header.rasDefaultsApplied, true);
    assert.deepEqual(v.header.delta, [2, 2, 2]);
    assert.deepEqual((v.header as any).vox2ras_tkr, [-1, 0, 0, 5, 0, 0, 1, -5, 0, -1, 0, 5, 0, 0, 0, 1]);
    // Any non-zero flag counts as good (nibabel tests `not flag`).
    const negative = parseMgh(edit(rawFile(SMALL_MGH), (dv) => dv.setInt16(OFF_GOOD_RAS, -1, false)));
    assert.deepEqual(negative.affine, parsed(SMALL_MGH).affine);
  });

  test('no footer, or a partial one: data still read, TR 0, no footer fields', () => {
    const file = rawFile(SMALL_MGH);
    for (const cut of [DATA_OFFSET + 130000, DATA_OFFSET + 130000 + 7, file.length - 1]) {
      const v = parseMgh(file.subarray(0, cut));
      assert.equal(v.header.hasFooter, false);
      assert.equal(v.header.tr, undefined);
      assert.deepEqual(v.voxelSize, [2, 2, 2, 0]);
      assert.deepEqual(v.data, parsed(SMALL_MGH).data);
    }
  });

  test('a 4-D MGZ keeps TR from the footer as the 4th voxel size; tags cut short end the tag list with a note', () => {
    assert.deepEqual(parsed(TEST_MGZ).voxelSize, [1, 1, 1, 2]);
    const file = rawFile(TEST_MGZ);
    const v = parseMgh(file.subarray(0, file.length - 100));
    const tags = v.header.tags as any[];
    assert.equal(tags.length, 2);
    assert.equal(tags[0].text, 'UNKNOWN');
    assert.match(tags[1].note, /does not fit/);
    assert.deepEqual(v.data, parsed(TEST_MGZ).data);
  });
});

// ------------------------------------------------------------------ bad input

describe('bad input is refused with a coded LoaderError', () => {
  test('truncated .mgh at many offsets (header and voxels)', () => {
    const file = rawFile(SMALL_MGH);
    for (const cut of [0, 1, 3, 4, 50, 89, 90, 200, 283, 284, 285, 65000, DATA_OFFSET + 129999]) {
      const error = expectLoaderError(() => parseMgh(file.subarray(0, cut)), 'truncated');
      assert.match(error.message, /truncated|empty/, `cut ${cut}: ${error.message}`);
    }
    expectLoaderError(() => parseMgh(file.subarray(0, 65000)), 'truncated', /10×10×10×65 int16 voxels .*\(130000 bytes expected from byte 284, 64716 found/);
  });

  test('truncated .mgz: the compressed stream cut anywhere, and a short file gzipped whole', () => {
    const gz = readShared(MNI_MGZ);
    for (const cut of [1, 2, 10, 19, 100, gz.length >> 2, gz.length >> 1, gz.length - 8, gz.length - 1]) {
      expectLoaderError(() => parseMgh(gz.subarray(0, cut)), 'truncated');
    }
    const file = rawFile(SMALL_MGH);
    for (const cut of [10, 100, 284, 100000]) expectLoaderError(() => parseMgh(gzipSync(file.subarray(0, cut))), 'truncated');
  });

  test('a version other than 1, NIfTI bytes, text and random bytes are bad-magic', () => {
    for (const version of [0, 2, 0x01000000, -1]) {
      expectLoaderError(() => parseMgh(edit(rawFile(SMALL_MGH), (dv) => dv.setInt32(0, version, false))), 'bad-magic', /version 1/);
    }
    expectLoaderError(() => parseMgh(readShared('volumes/small_64D.nii')), 'bad-magic', /not a FreeSurfer MGH file/);
    expectLoaderError(() => parseMgh(new TextEncoder().encode('<html>not found</html>')), 'bad-magic');
    let seed = 7;
    const random = () => ((seed = (seed * 1103515245 + 12345) >>> 0) >>> 24);
    for (let trial = 0; trial < 10; trial++) {
      expectLoaderError(() => parseMgh(Uint8Array.from({ length: 400 + trial * 31 }, random)), 'bad-magic');
    }
    // A first byte that already differs from 00 00 00 01 is bad-magic even in a 2-byte file.
    expectLoaderError(() => parseMgh(new Uint8Array([0x42, 0])), 'bad-magic');
  });

  test('dims claiming terabytes are too-large, refused at once without allocating', () => {
    const headerOnly = edit(rawFile(SMALL_MGH).subarray(0, DATA_OFFSET), (dv) => {
      for (let k = 0; k < 4; k++) dv.setInt32(OFF_DIMS + 4 * k, 2 ** 31 - 1, false);
    });
    expectLoaderError(() => parseMgh(headerOnly), 'too-large', /2147483647×2147483647/);
    assert.ok(arrayBufferGrowth(() => parseMgh(headerOnly)) < REFUSAL_ALLOCATION_BYTES, 'refused from the header, before allocating');
    const fourGiB = edit(rawFile(SMALL_MGH).subarray(0, DATA_OFFSET), (dv) => {
      [1024, 1024, 1024, 1].forEach((n, k) => dv.setInt32(OFF_DIMS + 4 * k, n, false));
      dv.setInt32(OFF_TYPE, 3, false);
    });
    expectLoaderError(() => parseMgh(fourGiB, { maxBytes: 2 ** 40 }), 'too-large', /4\.0 GiB/);
    expectLoaderError(() => parseMgh(readShared(MNI_MGZ), { maxBytes: 1_000_000 }), 'too-large', /maxBytes/);
  });

  test('a zero or negative dim is corrupt', () => {
    for (const [axis, value] of [[0, 0], [2, -5], [3, 0]] as const) {
      expectLoaderError(() => parseMgh(edit(rawFile(SMALL_MGH), (dv) => dv.setInt32(OFF_DIMS + 4 * axis, value, false))), 'corrupt', /at least 1/);
    }
  });

  test('FreeSurfer types this viewer does not read are unsupported; undefined codes corrupt', () => {
    for (const [type, name] of [[2, 'MRI_LONG'], [6, 'MRI_TENSOR'], [9, 'MRI_RGB']] as const) {
      expectLoaderError(() => parseMgh(edit(rawFile(SMALL_MGH), (dv) => dv.setInt32(OFF_TYPE, type, false))), 'unsupported', new RegExp(name));
    }
    for (const type of [11, 99, -1]) {
      expectLoaderError(() => parseMgh(edit(rawFile(SMALL_MGH), (dv) => dv.setInt32(OFF_TYPE, type, false))), 'corrupt', /not defined/);
    }
  });
});
