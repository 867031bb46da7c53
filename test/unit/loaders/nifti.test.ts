import { describe, test } from 'node:test';
import assert from 'node:assert/strict';
import { createHash } from 'node:crypto';
import { readdirSync } from 'node:fs';
import { join } from 'node:path';
import { gunzipSync, gzipSync } from 'node:zlib';
import { LoaderError } from '../../../src/loaders/errors.js';
import { REFUSAL_ALLOCATION_BYTES, arrayBufferGrowth, expectLoaderError } from '../../helpers/loader-errors.js';
import { parseNifti } from '../../../src/loaders/nifti.js';
import type { Volume } from '../../../src/loaders/types.js';
import { readGolden, readShared, sharedDataDir } from '../../helpers/shared-data.js';

/** Relative tolerance for affines (float32 header values through float64 arithmetic). */
const AFFINE_REL_TOL = 1e-5;
/** Absolute floor for affine entries that are (near) zero, in mm. */
const AFFINE_ABS_TOL = 1e-6;
/** Sums and means of integer voxels are exact in float64; allow for accumulation order only. */
const INTEGER_STATS_REL_TOL = 1e-9;
/** Float voxels: the golden sums come from numpy's pairwise summation. */
const FLOAT_STATS_REL_TOL = 1e-6;
/** Header floats in the golden files are exact float64 widenings of the stored float32. */
const HEADER_REL_TOL = 1e-7;

const PLAIN_NII = 'volumes/small_64D.nii';
const GZIP_NII = 'volumes/mni152_brain_mask_2mm.nii.gz';
const FLOAT_NII = 'volumes/mni152_t1_2mm_float32.nii';
const PAPER_NII = 'paper/orig_T1_256.nii.gz';

// ------------------------------------------------------------------ byte-level helpers (independent of the loader)

type FieldType = 'i16' | 'i32' | 'i64' | 'f32' | 'f64';
interface Field {
  at: number;
  type: FieldType;
  count: number;
}
const FIELD_BYTES: Record<FieldType, number> = { i16: 2, i32: 4, i64: 8, f32: 4, f64: 8 };

/** Every multi-byte numeric field of the NIfTI-1 header (the rest are chars or single bytes). */
const N1: Record<string, Field> = {
  sizeof_hdr: { at: 0, type: 'i32', count: 1 },
  extents: { at: 32, type: 'i32', count: 1 },
  session_error: { at: 36, type: 'i16', count: 1 },
  dim: { at: 40, type: 'i16', count: 8 },
  intent_p: { at: 56, type: 'f32', count: 3 },
  intent_code: { at: 68, type: 'i16', count: 1 },
  datatype: { at: 70, type: 'i16', count: 1 },
  bitpix: { at: 72, type: 'i16', count: 1 },
  slice_start: { at: 74, type: 'i16', count: 1 },
  pixdim: { at: 76, type: 'f32', count: 8 },
  vox_offset: { at: 108, type: 'f32', count: 1 },
  scl_slope: { at: 112, type: 'f32', count: 1 },
  scl_inter: { at: 116, type: 'f32', count: 1 },
  slice_end: { at: 120, type: 'i16', count: 1 },
  cal_max: { at: 124, type: 'f32', count: 1 },
  cal_min: { at: 128, type: 'f32', count: 1 },
  slice_duration: { at: 132, type: 'f32', count: 1 },
  toffset: { at: 136, type: 'f32', count: 1 },
  glmax: { at: 140, type: 'i32', count: 1 },
  glmin: { at: 144, type: 'i32', count: 1 },
  qform_code: { at: 252, type: 'i16', count: 1 },
  sform_code: { at: 254, type: 'i16', count: 1 },
  quatern: { at: 256, type: 'f32', count: 6 },
  srow: { at: 280, type: 'f32', count: 12 },
};

/** The NIfTI-2 counterparts (same names). */
const N2: Record<string, Field> = {
  sizeof_hdr: { at: 0, type: 'i32', count: 1 },
  datatype: { at: 12, type: 'i16', count: 1 },
  bitpix: { at: 14, type: 'i16', count: 1 },
  dim: { at: 16, type: 'i64', count: 8 },
  intent_p: { at: 80, type: 'f64', count: 3 },
  pixdim: { at: 104, type: 'f64', count: 8 },
  vox_offset: { at: 168, type: 'i64', count: 1 },
  scl_slope: { at: 176, type: 'f64', count: 1 },
  scl_inter: { at: 184, type: 'f64', count: 1 },
  cal_max: { at: 192, type: 'f64', count: 1 },
  cal_min: { at: 200, type: 'f64', count: 1 },
  slice_duration: { at: 208, type: 'f64', count: 1 },
  toffset: { at: 216, type: 'f64', count: 1 },
  slice_start: { at: 224, type: 'i64', count: 1 },
  slice_end: { at: 232, type: 'i64', count: 1 },
  qform_code: { at: 344, type: 'i32', count: 1 },
  sform_code: { at: 348, type: 'i32', count: 1 },
  quatern: { at: 352, type: 'f64', count: 6 },
  srow: { at: 400, type: 'f64', count: 12 },
  slice_code: { at: 496, type: 'i32', count: 1 },
  xyzt_units: { at: 500, type: 'i32', count: 1 },
  intent_code: { at: 504, type: 'i32', count: 1 },
};

const DATATYPE_BYTES: Record<number, number> = { 2: 1, 256: 1, 4: 2, 512: 2, 8: 4, 768: 4, 16: 4, 64: 8 };

function getField(view: DataView, field: Field, index = 0, le = true): number {
  const at = field.at + index * FIELD_BYTES[field.type];
  switch (field.type) {
    case 'i16': return view.getInt16(at, le);
    case 'i32': return view.getInt32(at, le);
    case 'i64': return Number(view.getBigInt64(at, le));
    case 'f32': return view.getFloat32(at, le);
    case 'f64': return view.getFloat64(at, le);
  }
}

function setField(view: DataView, field: Field, value: number | bigint, index = 0, le = true): void {
  const at = field.at + index * FIELD_BYTES[field.type];
  switch (field.type) {
    case 'i16': view.setInt16(at, Number(value), le); break;
    case 'i32': view.setInt32(at, Number(value), le); break;
    case 'i64': view.setBigInt64(at, BigInt(value), le); break;
    case 'f32': view.setFloat32(at, Number(value), le); break;
    case 'f64': view.setFloat64(at, Number(value), le); break;
  }
}

function swapRange(bytes: Uint8Array, at: number, itemSize: number, count: number): void {
  for (let n = 0; n < count; n++) bytes.subarray(at + n * itemSize, at + (n + 1) * itemSize).reverse();
}

/** Uncompressed bytes of a reference file (a fresh, writable copy). */
function rawFile(path: string): Uint8Array {
  const bytes = readShared(path);
  return bytes[0] === 0x1f && bytes[1] === 0x8b ? new Uint8Array(gunzipSync(bytes)) : new Uint8Array(bytes);
}

/** A copy of a little-endian NIfTI-1 file with header fields edited. */
function editN1(source: Uint8Array, edit: (view: DataView, bytes: Uint8Array) => void): Uint8Array {
  const bytes = new Uint8Array(source);
  edit(new DataView(bytes.buffer), bytes);
  return bytes;
}

/** The same image as a big-endian NIfTI-1 file: every numeric header field and every voxel byte-swapped. */
function toBigEndianN1(source: Uint8Array): Uint8Array {
  const bytes = new Uint8Array(source);
  const view = new DataView(source.buffer, source.byteOffset, source.byteLength);
  const offset = Math.trunc(getField(view, N1.vox_offset!));
  const itemSize = DATATYPE_BYTES[getField(view, N1.datatype!)]!;
  const dims = Array.from({ length: 8 }, (_, n) => getField(view, N1.dim!, n));
  const voxels = dims.slice(1, 1 + dims[0]!).reduce((a, b) => a * b, 1);
  for (const field of Object.values(N1)) swapRange(bytes, field.at, FIELD_BYTES[field.type], field.count);
  swapRange(bytes, offset, itemSize, voxels);
  return bytes;
}

/** The same image rewritten as a NIfTI-2 file (header fields widened, voxels copied, optionally big-endian). */
function toNifti2(source: Uint8Array, littleEndian: boolean): Uint8Array {
  const src = new DataView(source.buffer, source.byteOffset, source.byteLength);
  const offset = Math.trunc(getField(src, N1.vox_offset!));
  const itemSize = DATATYPE_BYTES[getField(src, N1.datatype!)]!;
  const dims = Array.from({ length: 8 }, (_, n) => getField(src, N1.dim!, n));
  const voxels = dims.slice(1, 1 + dims[0]!).reduce((a, b) => a * b, 1);
  const headerBytes = 544;
  const out = new Uint8Array(headerBytes + voxels * itemSize);
  const dst = new DataView(out.buffer);
  out.set([0x6e, 0x2b, 0x32, 0, 13, 10, 26, 10], 4); // "n+2\0" + EOL check
  for (const [name, field] of Object.entries(N2)) {
    const from = N1[name];
    if (!from) continue;
    for (let n = 0; n < field.count; n++) setField(dst, field, getField(src, from, n), n, littleEndian);
  }
  setField(dst, N2.sizeof_hdr!, 540, 0, littleEndian);
  setField(dst, N2.vox_offset!, headerBytes, 0, littleEndian);
  setField(dst, N2.slice_code!, source[122]!, 0, littleEndian);
  setField(dst, N2.xyzt_units!, source[123]!, 0, littleEndian);
  out.set(source.subarray(148, 148 + 80), 240); // descrip
  out.set(source.subarray(228, 228 + 24), 320); // aux_file
  out.set(source.subarray(328, 328 + 16), 508); // intent_name
  out[524] = source[39]!; // dim_info
  out.set(source.subarray(offset, offset + voxels * itemSize), headerBytes);
  if (!littleEndian) swapRange(out, headerBytes, itemSize, voxels);
  return out;
}

/** A small hand-made NIfTI-2 image: header fields given by name, int16 voxels 0..n-1. */
function makeNifti2(littleEndian: boolean, fields: Record<string, number | bigint | (number | bigint)[]>, voxels: number): Uint8Array {
  const out = new Uint8Array(544 + voxels * 2);
  const view = new DataView(out.buffer);
  out.set([0x6e, 0x2b, 0x32, 0, 13, 10, 26, 10], 4);
  const base: Record<string, number | bigint | (number | bigint)[]> = {
    sizeof_hdr: 540, datatype: 4, bitpix: 16, vox_offset: 544, scl_slope: 1,
    pixdim: [1, 1, 1, 1, 1, 1, 1, 1],
  };
  for (const [name, value] of Object.entries({ ...base, ...fields })) {
    const field = N2[name]!;
    const values = Array.isArray(value) ? value : [value];
    values.forEach((v, n) => setField(view, field, v, n, littleEndian));
  }
  for (let n = 0; n < voxels; n++) view.setInt16(544 + 2 * n, n, littleEndian);
  return out;
}

// ------------------------------------------------------------------ assertion helpers


function close(actual: number, expected: number | null, rel: number, abs: number, what: string): void {
  if (expected === null) {
    assert.ok(Number.isNaN(actual), `${what}: expected NaN (null in golden), got ${actual}`);
    return;
  }
  const tol = Math.max(abs, rel * Math.abs(expected));
  assert.ok(Math.abs(actual - expected) <= tol, `${what}: ${actual} vs golden ${expected} (tolerance ${tol})`);
}

function closeList(actual: readonly number[], expected: readonly (number | null)[], rel: number, abs: number, what: string): void {
  assert.equal(actual.length, expected.length, `${what}: length`);
  expected.forEach((e, n) => close(actual[n]!, e, rel, abs, `${what}[${n}]`));
}

function sameVoxels(a: ArrayLike<number>, b: ArrayLike<number>, what: string): void {
  assert.equal(a.length, b.length, `${what}: length`);
  for (let n = 0; n < a.length; n++) {
    if (!Object.is(a[n], b[n])) assert.fail(`${what}: voxel ${n} is ${a[n]} vs ${b[n]}`);
  }
}

interface Stats {
  count: number;
  nan: number;
  inf: number;
  nonzero: number;
  min: number;
  max: number;
  sum: number;
  mean: number;
  firstMax: number;
}

/** min/max/sum/mean over finite values (float64, Neumaier-compensated), NaN/inf counted as the golden files do. */
function statistics(data: ArrayLike<number>, slope: number, inter: number): Stats {
  let nan = 0, inf = 0, nonzero = 0, min = Infinity, max = -Infinity, sum = 0, compensation = 0, firstMax = -1;
  const scaled = slope !== 1 || inter !== 0;
  for (let n = 0; n < data.length; n++) {
    const value = scaled ? data[n]! * slope + inter : data[n]!;
    if (Number.isNaN(value)) { nan++; continue; }
    if (!Number.isFinite(value)) { inf++; continue; }
    if (value !== 0) nonzero++;
    if (value < min) min = value;
    if (value > max) { max = value; firstMax = n; }
    const t = sum + value;
    compensation += Math.abs(sum) >= Math.abs(value) ? sum - t + value : value - t + sum;
    sum = t;
  }
  sum += compensation;
  const finite = data.length - nan - inf;
  return { count: data.length, nan, inf, nonzero, min, max, sum, mean: sum / finite, firstMax };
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

// ------------------------------------------------------------------ golden comparisons

function niftiFiles(): string[] {
  const dir = sharedDataDir();
  const out: string[] = [];
  for (const sub of ['volumes', 'paper']) {
    for (const name of readdirSync(join(dir, sub)).sort()) {
      if (/\.nii(\.gz)?$/.test(name)) out.push(`${sub}/${name}`);
    }
  }
  return out;
}

const parsedCache = new Map<string, Volume>();
function parsed(path: string): Volume {
  let volume = parsedCache.get(path);
  if (!volume) {
    volume = parseNifti(readShared(path));
    parsedCache.set(path, volume);
  }
  return volume;
}

test('the reference folder holds the NIfTI files this suite expects', () => {
  const files = niftiFiles();
  for (const expected of [PLAIN_NII, GZIP_NII, FLOAT_NII, PAPER_NII]) assert.ok(files.includes(expected), `${expected} missing`);
  assert.ok(files.length >= 7, `only ${files.length} NIfTI files found`);
});

for (const path of niftiFiles()) {
  describe(`golden: ${path}`, () => {
    const golden = readGolden(path);

    test('file matches the sha256 and size recorded in its golden file', () => {
      const bytes = readShared(path);
      assert.equal(bytes.length, golden.size_bytes);
      assert.equal(createHash('sha256').update(bytes).digest('hex'), golden.sha256);
    });

    test('header fields as stored on disk', () => {
      const h = parsed(path).header as Record<string, any>;
      const g = golden.header;
      assert.equal(h.format, golden.format);
      assert.equal(h.endianness, g.endianness);
      assert.equal(h.sizeof_hdr, g.sizeof_hdr);
      assert.equal(h.magic, g.magic);
      assert.deepEqual(h.dim, g.dim);
      closeList(h.pixdim, g.pixdim, HEADER_REL_TOL, 0, 'pixdim');
      for (const key of ['datatype', 'bitpix', 'qform_code', 'sform_code', 'xyzt_units', 'intent_code', 'descrip']) {
        assert.equal(h[key], g[key], key);
      }
      for (const key of ['scl_slope', 'scl_inter', 'vox_offset', 'cal_min', 'cal_max', 'quatern_b', 'quatern_c', 'quatern_d', 'qoffset_x', 'qoffset_y', 'qoffset_z']) {
        close(h[key], g[key], HEADER_REL_TOL, 0, key);
      }
      for (const key of ['srow_x', 'srow_y', 'srow_z']) closeList(h[key], g[key], HEADER_REL_TOL, 0, key);
      assert.deepEqual(h.extensions.map((e: any) => ({ code: e.code, size_on_disk: e.size })), golden.extensions);
      assert.equal(h.dataOffset, golden.data_offset_used_by_nibabel);
    });

    test('shape, voxel size, datatype and scaling as nibabel applies them', () => {
      const v = parsed(path);
      assert.deepEqual(v.dims, golden.shape);
      const ndim = golden.header.dim[0];
      closeList(v.voxelSize, golden.header.pixdim.slice(1, 1 + ndim).map(Math.abs), HEADER_REL_TOL, 0, 'voxelSize');
      assert.equal(v.datatype, golden.raw_data.dtype);
      assert.equal(v.data.length, golden.data.count);
      assert.equal(v.slope, golden.scaling.slope);
      assert.equal(v.inter, golden.scaling.inter);
    });

    test('affine and its source (sform > qform > fallback)', () => {
      const v = parsed(path);
      const h = v.header as Record<string, any>;
      closeList(v.affine, golden.affine.flat(), AFFINE_REL_TOL, AFFINE_ABS_TOL, 'affine');
      assert.equal(h.affineSource, String(golden.affine_source).split(':')[0]);
      if (golden.qform_affine) closeList(h.qformAffine, golden.qform_affine.flat(), AFFINE_REL_TOL, AFFINE_ABS_TOL, 'qform');
      else assert.equal(h.qformAffine, null);
      if (golden.sform_affine) closeList(h.sformAffine, golden.sform_affine.flat(), AFFINE_REL_TOL, AFFINE_ABS_TOL, 'sform');
      else assert.equal(h.sformAffine, null);
    });

    test('data statistics (scaled and raw), NaN and nonzero counts, first maximum', () => {
      const v = parsed(path);
      const rel = v.datatype.startsWith('float') ? FLOAT_STATS_REL_TOL : INTEGER_STATS_REL_TOL;
      for (const [stats, g] of [
        [statistics(v.data, v.slope, v.inter), golden.data],
        [statistics(v.data, 1, 0), golden.raw_data],
      ] as const) {
        assert.equal(stats.count, g.count);
        assert.equal(stats.nan, g.nan_count);
        assert.equal(stats.inf, g.inf_count);
        assert.equal(stats.nonzero, g.nonzero_count);
        close(stats.min, g.min, rel, 0, 'min');
        close(stats.max, g.max, rel, 0, 'max');
        close(stats.sum, g.sum, rel, 0, 'sum');
        close(stats.mean, g.mean, rel, 0, 'mean');
      }
      const firstMax = statistics(v.data, v.slope, v.inter).firstMax;
      assert.deepEqual(unflatIndex(firstMax, v.dims), golden.first_max_voxel_index_file_order);
    });

    test('voxel samples at [i,j,k(,t)] (i fastest) and their world coordinates', () => {
      const v = parsed(path);
      golden.voxel_samples.forEach((sample: any, n: number) => {
        const raw = v.data[flatIndex(sample.index, v.dims)]!;
        close(raw, sample.raw, FLOAT_STATS_REL_TOL, 0, `raw at ${sample.index}`);
        close(raw * v.slope + v.inter, sample.value, FLOAT_STATS_REL_TOL, 0, `value at ${sample.index}`);
        const [i, j, k] = [0, 1, 2].map((axis) => sample.index[axis] ?? 0) as [number, number, number];
        const a = v.affine;
        const world = [0, 1, 2].map((row) => a[row * 4]! * i + a[row * 4 + 1]! * j + a[row * 4 + 2]! * k + a[row * 4 + 3]!);
        closeList(world, golden.voxel_samples_world_mm[n], AFFINE_REL_TOL, 1e-4, `world mm of ${sample.index}`);
      });
    });
  });
}

// ------------------------------------------------------------------ inputs and byte order

describe('input forms', () => {
  test('ArrayBuffer, offset Uint8Array view and DataView give the same volume; data is a fresh aligned copy', () => {
    const file = rawFile(PLAIN_NII);
    const padded = new Uint8Array(file.length + 3);
    padded.set(file, 3);
    const reference = parseNifti(file);
    const inputs: (ArrayBuffer | ArrayBufferView)[] = [file.slice().buffer, padded.subarray(3), new DataView(padded.buffer, 3, file.length)];
    for (const input of inputs) {
      const v = parseNifti(input);
      assert.deepEqual(v.dims, reference.dims);
      sameVoxels(v.data, reference.data, 'data');
      assert.equal(v.data.byteOffset, 0);
      assert.notEqual(v.data.buffer, padded.buffer);
    }
  });

  test('a .nii gzipped in the test parses like the plain file', () => {
    const file = rawFile(FLOAT_NII);
    const v = parseNifti(gzipSync(file));
    sameVoxels(v.data, parsed(FLOAT_NII).data, 'data');
  });
});

describe('big-endian files', () => {
  for (const path of [PLAIN_NII, FLOAT_NII]) {
    test(`${path} byte-swapped to big-endian parses to the same values`, () => {
      const little = parsed(path);
      const bigBytes = toBigEndianN1(rawFile(path));
      for (const input of [bigBytes, gzipSync(bigBytes)]) {
        const big = parseNifti(input);
        assert.equal(big.header.endianness, 'big');
        assert.deepEqual(big.dims, little.dims);
        assert.deepEqual(big.voxelSize, little.voxelSize);
        assert.equal(big.datatype, little.datatype);
        assert.deepEqual(big.affine, little.affine);
        assert.equal(big.slope, little.slope);
        assert.equal(big.inter, little.inter);
        sameVoxels(big.data, little.data, 'data');
        const { endianness: _e1, ...restBig } = big.header as Record<string, unknown>;
        const { endianness: _e2, ...restLittle } = little.header as Record<string, unknown>;
        assert.deepEqual(restBig, restLittle);
      }
    });
  }
});

describe('NIfTI-2', () => {
  for (const path of [PLAIN_NII, FLOAT_NII]) {
    for (const littleEndian of [true, false]) {
      test(`${path} rewritten as ${littleEndian ? 'little' : 'big'}-endian NIfTI-2 parses to the same volume`, () => {
        const one = parsed(path);
        const two = parseNifti(toNifti2(rawFile(path), littleEndian));
        const h = two.header as Record<string, any>;
        assert.equal(h.format, 'nifti2');
        assert.equal(h.magic, 'n+2');
        assert.equal(h.endianness, littleEndian ? 'little' : 'big');
        assert.equal(h.vox_offset, 544);
        assert.deepEqual(h.dim, (one.header as any).dim);
        assert.deepEqual(two.dims, one.dims);
        assert.deepEqual(two.voxelSize, one.voxelSize);
        assert.equal(two.datatype, one.datatype);
        assert.equal(h.affineSource, (one.header as any).affineSource);
        closeList(two.affine, one.affine, 1e-12, 1e-12, 'affine');
        closeList(h.qformAffine ?? [], (one.header as any).qformAffine ?? [], 1e-9, 1e-9, 'qform');
        sameVoxels(two.data, one.data, 'data');
      });
    }
  }

  test('hand-made NIfTI-2 with only a qform (int64 dims, float64 quaternion)', () => {
    for (const littleEndian of [true, false]) {
      const v = parseNifti(makeNifti2(littleEndian, {
        dim: [3, 4, 3, 2, 1, 1, 1, 1], pixdim: [1, 2, 3, 4, 1, 1, 1, 1],
        qform_code: 1, quatern: [0, 0, 1, 10, 20, 30], // 180° about z
      }, 24));
      assert.deepEqual(v.dims, [4, 3, 2]);
      assert.deepEqual(v.voxelSize, [2, 3, 4]);
      assert.equal(v.header.affineSource, 'qform');
      closeList(v.affine, [-2, 0, 0, 10, 0, -3, 0, 20, 0, 0, 4, 30, 0, 0, 0, 1], 0, 1e-12, 'affine');
      sameVoxels(v.data, Int16Array.from({ length: 24 }, (_, n) => n), 'data');
    }
  });

  test('int64 dims beyond 2^53 or beyond the cap are too-large, negative ones corrupt', () => {
    const huge = makeNifti2(true, { dim: [3, 2n ** 60n, 1, 1, 1, 1, 1, 1] }, 1);
    expectLoaderError(() => parseNifti(huge), 'too-large');
    const big = makeNifti2(false, { dim: [3, 3_000_000_000, 1, 1, 1, 1, 1, 1] }, 1);
    expectLoaderError(() => parseNifti(big), 'too-large', /3000000000/);
    const negative = makeNifti2(true, { dim: [3, -(2n ** 40n), 1, 1, 1, 1, 1, 1] }, 1);
    expectLoaderError(() => parseNifti(negative), 'corrupt', /dim\[1\]/);
  });

  test('NIfTI-2 EOL bytes altered by a text-mode copy are corrupt; vox_offset below 544 is corrupt', () => {
    const mangled = makeNifti2(true, { dim: [3, 2, 2, 2, 1, 1, 1, 1] }, 8);
    mangled[8] = 10;
    expectLoaderError(() => parseNifti(mangled), 'corrupt', /text mode/);
    expectLoaderError(() => parseNifti(makeNifti2(true, { dim: [3, 2, 2, 2, 1, 1, 1, 1], vox_offset: 540 }, 8)), 'corrupt', /vox_offset/);
  });
});

// ------------------------------------------------------------------ affine rules

describe('affine choice as nibabel makes it', () => {
  test('sform_code 0: the qform (qfac -1 from pixdim[0]) matches golden qform_affine', () => {
    for (const path of [PLAIN_NII, PAPER_NII]) {
      const golden = readGolden(path);
      const v = parseNifti(editN1(rawFile(path), (view) => setField(view, N1.sform_code!, 0)));
      assert.equal(v.header.affineSource, 'qform');
      closeList(v.affine, golden.qform_affine.flat(), AFFINE_REL_TOL, AFFINE_ABS_TOL, `${path} qform`);
    }
  });

  test('qfac: pixdim[0] of 0 or any value other than -1 counts as +1', () => {
    const golden = readGolden(PLAIN_NII).qform_affine.flat() as number[];
    const flipped = golden.map((x, n) => (n % 4 === 2 && n < 12 ? -x : x));
    for (const qfac of [0, 1, 0.5, -0.5]) {
      const v = parseNifti(editN1(rawFile(PLAIN_NII), (view) => {
        setField(view, N1.sform_code!, 0);
        setField(view, N1.pixdim!, qfac, 0);
      }));
      closeList(v.affine, flipped, AFFINE_REL_TOL, AFFINE_ABS_TOL, `qfac ${qfac}`);
    }
  });

  test('sform wins over a qform with a higher code (nibabel, unlike the qform-first readers)', () => {
    const golden = readGolden(PLAIN_NII);
    const v = parseNifti(editN1(rawFile(PLAIN_NII), (view) => {
      setField(view, N1.sform_code!, 1);
      setField(view, N1.qform_code!, 4);
    }));
    assert.equal(v.header.affineSource, 'sform');
    closeList(v.affine, golden.sform_affine.flat(), AFFINE_REL_TOL, AFFINE_ABS_TOL, 'sform');
  });

  test('an sform_code nibabel does not know (7, -1) counts as 0', () => {
    const golden = readGolden(PLAIN_NII);
    for (const code of [7, -1]) {
      const v = parseNifti(editN1(rawFile(PLAIN_NII), (view) => setField(view, N1.sform_code!, code)));
      assert.equal(v.header.affineSource, 'qform');
      closeList(v.affine, golden.qform_affine.flat(), AFFINE_REL_TOL, AFFINE_ABS_TOL, `code ${code}`);
    }
  });

  test('no codes: nibabel fallback (x flipped, centred), not the standard\'s method 1', () => {
    const noCodes = (view: DataView) => {
      setField(view, N1.sform_code!, 0);
      setField(view, N1.qform_code!, 0);
    };
    const small = parseNifti(editN1(rawFile(PLAIN_NII), noCodes));
    assert.equal(small.header.affineSource, 'fallback');
    // 10×10×10 voxels of 2 mm: centre (4.5, 4.5, 4.5) voxels → origin.
    assert.deepEqual(small.affine, [-2, 0, 0, 9, 0, 2, 0, -9, 0, 0, 2, -9, 0, 0, 0, 1]);
    const mni = parseNifti(editN1(rawFile(FLOAT_NII), noCodes));
    assert.deepEqual(mni.affine, [-2, 0, 0, 98, 0, 2, 0, -116, 0, 0, 2, -94, 0, 0, 0, 1]);
  });

  test('negative or zero spatial pixdim: nibabel uses |pixdim| and 1', () => {
    const v = parseNifti(editN1(rawFile(PLAIN_NII), (view) => {
      setField(view, N1.sform_code!, 0);
      setField(view, N1.qform_code!, 0);
      setField(view, N1.pixdim!, -3, 1);
      setField(view, N1.pixdim!, 0, 2);
    }));
    assert.deepEqual(v.voxelSize, [3, 1, 2, 1]);
    assert.deepEqual(v.affine, [-3, 0, 0, 13.5, 0, 1, 0, -4.5, 0, 0, 2, -9, 0, 0, 0, 1]);
  });

  test('quaternion with b²+c²+d² just above 1 (float32 rounding) gives a = 0, not NaN', () => {
    const v = parseNifti(editN1(rawFile(PLAIN_NII), (view) => {
      setField(view, N1.sform_code!, 0);
      setField(view, N1.pixdim!, 1, 0);
      setField(view, N1.quatern!, Math.fround(1.0000001), 0);
      setField(view, N1.quatern!, 0, 1);
      setField(view, N1.quatern!, 0, 2);
    }));
    // 180° about x: diag(1, -1, -1) times the 2 mm voxels.
    closeList(v.affine.slice(0, 3).concat(v.affine.slice(4, 7), v.affine.slice(8, 11)), [2, 0, 0, 0, -2, 0, 0, 0, -2], 1e-6, 1e-6, 'rotation');
  });

  test('a quaternion clearly longer than 1 is corrupt when the qform is used, ignored when the sform wins', () => {
    const broken = (sform: number) => editN1(rawFile(PLAIN_NII), (view) => {
      setField(view, N1.sform_code!, sform);
      setField(view, N1.quatern!, 0.9, 0);
      setField(view, N1.quatern!, 0.9, 1);
    });
    expectLoaderError(() => parseNifti(broken(0)), 'corrupt', /quaternion/);
    const v = parseNifti(broken(1));
    assert.equal(v.header.affineSource, 'sform');
    assert.equal((v.header as any).qformAffine, null);
  });
});

// ------------------------------------------------------------------ scaling and NaN

describe('scaling and NaN voxels', () => {
  const withScaling = (slope: number, inter: number) =>
    parseNifti(editN1(rawFile(PLAIN_NII), (view) => {
      setField(view, N1.scl_slope!, slope);
      setField(view, N1.scl_inter!, inter);
    }));

  test('scl_slope 0, NaN or infinite means no scaling (slope 1, inter 0), whatever scl_inter says', () => {
    for (const slope of [0, NaN, Infinity, -Infinity]) {
      const v = withScaling(slope, 5);
      assert.equal(v.slope, 1, `slope ${slope}`);
      assert.equal(v.inter, 0, `slope ${slope}`);
      assert.ok(Object.is((v.header as any).scl_slope, Math.fround(slope)), 'header keeps the stored value');
    }
  });

  test('a valid slope and intercept are returned for value = raw * slope + inter', () => {
    const v = withScaling(0.5, -3);
    assert.equal(v.slope, 0.5);
    assert.equal(v.inter, -3);
    const golden = readGolden(PLAIN_NII);
    const stats = statistics(v.data, v.slope, v.inter);
    close(stats.sum, golden.raw_data.sum * 0.5 - 3 * golden.raw_data.count, INTEGER_STATS_REL_TOL, 0, 'scaled sum');
  });

  test('a valid slope with a non-finite intercept is corrupt (nibabel refuses it)', () => {
    expectLoaderError(() => withScaling(2, NaN), 'corrupt', /scl_inter/);
  });

  test('NaN voxels in float data are kept as NaN and counted apart, as the golden statistics do', () => {
    const original = parsed(FLOAT_NII);
    const golden = readGolden(FLOAT_NII);
    const file = rawFile(FLOAT_NII);
    const view = new DataView(file.buffer);
    const targets = [0, 1234, 500000, original.data.length - 1];
    let removed = 0;
    for (const n of targets) {
      removed += original.data[n]!;
      view.setFloat32(352 + 4 * n, NaN, true);
    }
    const v = parseNifti(file);
    const stats = statistics(v.data, v.slope, v.inter);
    assert.equal(stats.nan, targets.length);
    for (const n of targets) assert.ok(Number.isNaN(v.data[n]!));
    close(stats.sum, golden.data.sum - removed, FLOAT_STATS_REL_TOL, 0, 'sum without the NaN voxels');
    close(stats.max, golden.data.max, FLOAT_STATS_REL_TOL, 0, 'max');
  });
});

// ------------------------------------------------------------------ bad input

describe('bad input is refused with a coded LoaderError', () => {
  test('truncated plain .nii at many offsets', () => {
    const file = rawFile(PLAIN_NII);
    const mid = 352 + ((file.length - 352) >> 1);
    for (const cut of [0, 1, 3, 100, 347, 348, 351, 352, 353, mid, file.length - 1]) {
      const error = expectLoaderError(() => parseNifti(file.subarray(0, cut)), 'truncated');
      assert.match(error.message, /truncated|empty/, `cut ${cut}: ${error.message}`);
    }
    const dataError = expectLoaderError(() => parseNifti(file.subarray(0, mid)), 'truncated');
    assert.match(dataError.message, /10×10×10×65 int16 voxels/);
    assert.match(dataError.message, new RegExp(`${file.length - 352} bytes expected from byte 352, ${mid - 352} found`));
  });

  test('truncated .nii.gz: the compressed stream cut anywhere, and a short file gzipped whole', () => {
    const gz = readShared(GZIP_NII);
    const mid = gz.length >> 1;
    for (const cut of [0, 1, 2, 10, 19, 100, 347, 348, 352, mid, gz.length - 8, gz.length - 4, gz.length - 1]) {
      expectLoaderError(() => parseNifti(gz.subarray(0, cut)), 'truncated');
    }
    const file = rawFile(GZIP_NII);
    for (const cut of [100, 348, 352, file.length - 1]) {
      expectLoaderError(() => parseNifti(gzipSync(file.subarray(0, cut))), 'truncated');
    }
  });

  test('wrong magic, random bytes and text are bad-magic ("not a NIfTI file")', () => {
    const wrongMagic = editN1(rawFile(PLAIN_NII), (_, bytes) => bytes.set([0x41, 0x42, 0x43, 0], 344));
    expectLoaderError(() => parseNifti(wrongMagic), 'bad-magic', /not a NIfTI-1 file.*magic/);
    let seed = 12345;
    const random = () => ((seed = (seed * 1103515245 + 12345) >>> 0) >>> 24);
    for (let trial = 0; trial < 20; trial++) {
      const bytes = Uint8Array.from({ length: 400 + trial * 97 }, random);
      expectLoaderError(() => parseNifti(bytes), 'bad-magic', /not a NIfTI file/);
    }
    expectLoaderError(() => parseNifti(new TextEncoder().encode('<html>not found</html>'.repeat(30))), 'bad-magic', /not a NIfTI file/);
  });

  test('dims claiming terabytes are too-large, refused at once without allocating', () => {
    const headerOnly = editN1(rawFile(PLAIN_NII).subarray(0, 352), (view) => {
      setField(view, N1.dim!, 7, 0);
      for (let n = 1; n <= 7; n++) setField(view, N1.dim!, 32767, n);
    });
    expectLoaderError(() => parseNifti(headerOnly), 'too-large', /32767×32767/);
    assert.ok(arrayBufferGrowth(() => parseNifti(headerOnly)) < REFUSAL_ALLOCATION_BYTES, 'refused from the header, before allocating');
    // Even with a huge maxBytes, one volume never exceeds 2^31 bytes.
    const fourGiB = editN1(rawFile(PLAIN_NII).subarray(0, 352), (view) => {
      setField(view, N1.dim!, 3, 0);
      setField(view, N1.dim!, 32768 - 1, 1);
      setField(view, N1.dim!, 32767, 2);
      setField(view, N1.dim!, 4, 3);
    });
    expectLoaderError(() => parseNifti(fourGiB, { maxBytes: 2 ** 40 }), 'too-large');
    // And a caller's smaller cap applies to real files too.
    expectLoaderError(() => parseNifti(readShared(PLAIN_NII), { maxBytes: 100_000 }), 'too-large', /maxBytes/);
  });

  test('zero or negative used dims and dim[0] outside 1..7 are corrupt; unused dims are ignored', () => {
    const withDim = (index: number, value: number) =>
      editN1(rawFile(PLAIN_NII), (view) => setField(view, N1.dim!, value, index));
    for (const [index, value] of [[1, 0], [2, -5], [4, 0], [0, 0], [0, 9], [0, -1], [0, 8]] as const) {
      expectLoaderError(() => parseNifti(withDim(index, value)), 'corrupt', /dim\[/);
    }
    const v = parseNifti(withDim(6, 0));
    assert.deepEqual(v.dims, [10, 10, 10, 65]);
  });

  test('RGBA32, complex, int64, float128 are unsupported and named; unknown codes corrupt (RGB24: colour-volumes.test.ts)', () => {
    const withType = (datatype: number, bitpix: number) =>
      editN1(rawFile(PLAIN_NII), (view) => {
        setField(view, N1.datatype!, datatype);
        setField(view, N1.bitpix!, bitpix);
      });
    for (const [code, bits, name] of [[2304, 32, /RGBA32/], [32, 64, /complex64/], [1792, 128, /complex128/], [1024, 64, /int64/], [1280, 64, /uint64/], [1536, 128, /float128/]] as const) {
      expectLoaderError(() => parseNifti(withType(code, bits)), 'unsupported', name);
    }
    expectLoaderError(() => parseNifti(withType(17, 16)), 'corrupt', /17/);
  });

  test('bitpix inconsistent with datatype is corrupt', () => {
    const bad = editN1(rawFile(PLAIN_NII), (view) => setField(view, N1.bitpix!, 8));
    expectLoaderError(() => parseNifti(bad), 'corrupt', /bitpix/);
  });

  test('vox_offset: beyond the file is truncated, below 352 in a single file corrupt', () => {
    const file = rawFile(PLAIN_NII);
    const beyond = editN1(file, (view) => setField(view, N1.vox_offset!, file.length + 1000));
    expectLoaderError(() => parseNifti(beyond), 'truncated', /start at byte/);
    for (const offset of [0, 100, 348]) {
      expectLoaderError(() => parseNifti(editN1(file, (view) => setField(view, N1.vox_offset!, offset))), 'corrupt', /vox_offset/);
    }
  });

  test('a .hdr of a pair (magic ni1) without its data is unsupported; header+data in one buffer is read', () => {
    const asPair = (source: Uint8Array, voxOffset: number) =>
      editN1(source, (view, bytes) => {
        bytes.set([0x6e, 0x69, 0x31, 0], 344);
        setField(view, N1.vox_offset!, voxOffset);
      });
    const file = rawFile(PLAIN_NII);
    expectLoaderError(() => parseNifti(asPair(file.subarray(0, 348), 0)), 'unsupported', /\.hdr\/\.img pair/);
    expectLoaderError(() => parseNifti(asPair(file.subarray(0, 352), 0)), 'unsupported', /\.img/);
    const joined = parseNifti(asPair(file, 352));
    assert.equal(joined.header.magic, 'ni1');
    sameVoxels(joined.data, parsed(PLAIN_NII).data, 'data');
  });

  test('every refusal is a LoaderError, never a raw TypeError or RangeError', () => {
    const file = rawFile(PLAIN_NII);
    let seed = 7;
    const random = () => ((seed = (seed * 1664525 + 1013904223) >>> 0) / 2 ** 32);
    for (let trial = 0; trial < 300; trial++) {
      const bytes = new Uint8Array(file.subarray(0, 352 + Math.floor(random() * 2000)));
      for (let flips = 0; flips < 4; flips++) bytes[Math.floor(random() * 352)] = Math.floor(random() * 256);
      try {
        parseNifti(bytes);
      } catch (error) {
        assert.ok(error instanceof LoaderError, `trial ${trial}: ${error instanceof Error ? `${error.name}: ${error.message}` : String(error)}`);
      }
    }
  });
});

// ------------------------------------------------------------------ odds and ends

describe('header extras', () => {
  test('extensions between header and data are listed, and vox_offset still locates the voxels', () => {
    const file = rawFile(PLAIN_NII);
    const voxels = file.subarray(352);
    const extended = new Uint8Array(368 + voxels.length);
    extended.set(file.subarray(0, 348));
    const view = new DataView(extended.buffer);
    extended[348] = 1; // extension flag
    view.setInt32(352, 16, true); // esize
    view.setInt32(356, 6, true); // ecode 6: comment
    extended.set(new TextEncoder().encode('hello!!!'), 360);
    extended.set(voxels, 368);
    setField(view, N1.vox_offset!, 368);
    const v = parseNifti(extended);
    assert.deepEqual((v.header as any).extensions, [{ code: 6, size: 16 }]);
    sameVoxels(v.data, parsed(PLAIN_NII).data, 'data');
  });

  test('FreeSurfer long-vector hack: dim (-1, 1, 1) takes its length from glmin, as nibabel does', () => {
    const n = 40000;
    const out = new Uint8Array(352 + n);
    out.set(rawFile(PLAIN_NII).subarray(0, 352));
    const view = new DataView(out.buffer);
    for (const [index, value] of [[0, 3], [1, -1], [2, 1], [3, 1]]) setField(view, N1.dim!, value!, index);
    setField(view, N1.datatype!, 2);
    setField(view, N1.bitpix!, 8);
    setField(view, N1.glmin!, n);
    const v = parseNifti(out);
    assert.deepEqual(v.dims, [n, 1, 1]);
    assert.equal(v.data.length, n);
  });
});
