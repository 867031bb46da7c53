import assert from 'node:assert/strict';
import { createHash } from 'node:crypto';
import { existsSync, readdirSync, readFileSync } from 'node:fs';
import { join } from 'node:path';
import { test } from 'node:test';
import { gzipSync } from 'node:zlib';
import { LoaderError, type LoaderErrorCode } from '../../../src/loaders/errors.js';
import { aff2axcodes } from '../../../src/loaders/orientation.js';
import { parseTrk } from '../../../src/loaders/trk.js';
import type { Tractogram } from '../../../src/loaders/types.js';
import { arrayBufferGrowth } from '../../helpers/loader-errors.js';
import { readGolden, readShared, sharedDataDir } from '../../helpers/shared-data.js';

/** Tolerance for first/last points and bounding boxes, mm (nibabel transforms in float32). */
const POINT_TOL_MM = 1e-4;
/** Relative tolerance for float64 coordinate sums over all points. */
const SUM_REL_TOL = 1e-6;
/** Affine entries: relative tolerance plus an absolute floor for entries that should be 0. */
const AFFINE_REL_TOL = 1e-5;
const AFFINE_ABS_TOL = 1e-6;
/** Byte offsets in the TRK header used to build bad inputs. */
const OFF_DIM = 6;
const OFF_VOXEL_SIZE = 12;
const OFF_ORIGIN = 24;
const OFF_N_SCALARS = 36;
const OFF_SCALAR_NAME = 38;
const OFF_N_PROPERTIES = 238;
const OFF_VOX_TO_RAS = 440;
const OFF_VOXEL_ORDER = 948;
const OFF_IMAGE_ORIENTATION = 956;
const OFF_N_COUNT = 988;
const OFF_VERSION = 992;
const OFF_HDR_SIZE = 996;
const HEADER_BYTES = 1000;

// ------------------------------------------------------------------ helpers

function expectError(fn: () => unknown, code: LoaderErrorCode, pattern?: RegExp): LoaderError {
  try {
    fn();
  } catch (error) {
    if (!(error instanceof LoaderError)) throw error;
    assert.equal(error.code, code, `expected '${code}', got '${error.code}': ${error.message}`);
    if (pattern) assert.match(error.message, pattern);
    return error;
  }
  assert.fail(`expected a LoaderError '${code}', but parsing succeeded`);
}

function copyOf(bytes: Uint8Array): Uint8Array {
  return new Uint8Array(bytes);
}

function view(bytes: Uint8Array): DataView {
  return new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
}

function withInt32(bytes: Uint8Array, at: number, value: number, little = true): Uint8Array {
  const out = copyOf(bytes);
  view(out).setInt32(at, value, little);
  return out;
}

function swapInPlace(bytes: Uint8Array, at: number, size: number, count = 1): void {
  for (let k = 0; k < count; k++) {
    const start = at + k * size;
    bytes.subarray(start, start + size).reverse();
  }
}

/** The same TRK written big-endian: every header number and every 4-byte record word swapped. */
function toBigEndian(bytes: Uint8Array): Uint8Array {
  const out = copyOf(bytes);
  swapInPlace(out, OFF_DIM, 2, 3);
  swapInPlace(out, OFF_VOXEL_SIZE, 4, 3);
  swapInPlace(out, OFF_ORIGIN, 4, 3);
  swapInPlace(out, OFF_N_SCALARS, 2);
  swapInPlace(out, OFF_N_PROPERTIES, 2);
  swapInPlace(out, OFF_VOX_TO_RAS, 4, 16);
  swapInPlace(out, OFF_IMAGE_ORIENTATION, 4, 6);
  swapInPlace(out, OFF_N_COUNT, 4, 3);
  swapInPlace(out, HEADER_BYTES, 4, (out.length - HEADER_BYTES) / 4);
  return out;
}

function lengthsOf(t: Tractogram): number[] {
  const n = t.offsets.length - 1;
  return Array.from({ length: n }, (_, s) => t.offsets[s + 1]! - t.offsets[s]!);
}

function pointAt(t: Tractogram, index: number): number[] {
  return [t.points[3 * index]!, t.points[3 * index + 1]!, t.points[3 * index + 2]!];
}

function assertClosePoint(actual: number[], expected: number[], tol: number, what: string): void {
  for (let k = 0; k < 3; k++) {
    assert.ok(Math.abs(actual[k]! - expected[k]!) <= tol, `${what}[${k}]: ${actual[k]} vs ${expected[k]} (tol ${tol})`);
  }
}

function assertRelClose(actual: number, expected: number, rel: number, what: string, abs = 1e-9): void {
  const tol = rel * Math.abs(expected) + abs;
  assert.ok(Math.abs(actual - expected) <= tol, `${what}: ${actual} vs ${expected} (tol ${tol})`);
}

/** Streamline-level golden fields shared by TRK and TCK. */
function checkStreamlinesAgainstGolden(t: Tractogram, g: any): void {
  const n = t.offsets.length - 1;
  assert.equal(n, g.nb_streamlines, 'nb_streamlines');
  assert.equal(t.points.length / 3, g.total_points, 'total_points');
  assert.equal(t.offsets[0], 0);
  assert.equal(t.offsets[n], g.total_points);
  const lengths = lengthsOf(t);
  const pps = g.points_per_streamline;
  if (n > 0) {
    assert.equal(Math.min(...lengths), pps.min, 'points per streamline: min');
    assert.equal(Math.max(...lengths), pps.max, 'points per streamline: max');
    assertRelClose(lengths.reduce((a, b) => a + b, 0) / n, pps.mean, 1e-12, 'points per streamline: mean');
  }
  if (pps.all) assert.deepEqual(lengths, pps.all, 'points per streamline: all');
  if (pps.first_10) assert.deepEqual(lengths.slice(0, 10), pps.first_10, 'points per streamline: first 10');
  if (pps.last_10) assert.deepEqual(lengths.slice(-10), pps.last_10, 'points per streamline: last 10');
  for (const s of g.streamlines) {
    const first = t.offsets[s.index]!;
    const last = t.offsets[s.index + 1]! - 1;
    assert.equal(last - first + 1, s.n_points, `n_points of streamline ${s.index}`);
    assertClosePoint(pointAt(t, first), s.first_rasmm, POINT_TOL_MM, `first point of streamline ${s.index}`);
    assertClosePoint(pointAt(t, last), s.last_rasmm, POINT_TOL_MM, `last point of streamline ${s.index}`);
  }
  // float64 accumulation; NaN ignored like the golden's nansum.
  const sum = [0, 0, 0];
  const min = [Infinity, Infinity, Infinity];
  const max = [-Infinity, -Infinity, -Infinity];
  for (let i = 0; i < t.points.length; i++) {
    const v = t.points[i]!;
    if (Number.isNaN(v)) continue;
    const k = i % 3;
    sum[k] += v;
    if (v < min[k]!) min[k] = v;
    if (v > max[k]!) max[k] = v;
  }
  const c = g.coord_sum_rasmm;
  assertRelClose(sum[0]!, c.x, SUM_REL_TOL, 'coord sum x', 1e-6);
  assertRelClose(sum[1]!, c.y, SUM_REL_TOL, 'coord sum y', 1e-6);
  assertRelClose(sum[2]!, c.z, SUM_REL_TOL, 'coord sum z', 1e-6);
  assertRelClose(sum[0]! + sum[1]! + sum[2]!, c.total, SUM_REL_TOL, 'coord sum total', 1e-6);
  if (g.bbox_rasmm) {
    assertClosePoint(min, g.bbox_rasmm.min, POINT_TOL_MM, 'bbox min');
    assertClosePoint(max, g.bbox_rasmm.max, POINT_TOL_MM, 'bbox max');
  } else {
    assert.equal(t.points.length, 0);
  }
}

function checkTrkGolden(t: Tractogram, g: any): void {
  const h = t.header as any;
  for (const key of Object.keys(g.header)) {
    assert.deepEqual(h[key], g.header[key], `header.${key}`);
  }
  assert.deepEqual(h.vox_to_ras_used, g.header_as_interpreted_by_nibabel.vox_to_ras, 'vox_to_ras_used');
  assert.equal(h.voxel_order_used, g.header_as_interpreted_by_nibabel.voxel_order, 'voxel_order_used');
  const expected = (g.affine_voxmm_to_rasmm as number[][]).flat();
  assert.equal(h.affine_voxmm_to_rasmm.length, 16);
  expected.forEach((e, i) => {
    const a = h.affine_voxmm_to_rasmm[i];
    assert.ok(Math.abs(a - e) <= AFFINE_REL_TOL * Math.abs(e) + AFFINE_ABS_TOL, `affine[${i}]: ${a} vs ${e}`);
  });
  assert.equal(h.nonFinitePoints, 0);
  checkStreamlinesAgainstGolden(t, g);

  const dpp = t.dataPerPoint ?? {};
  assert.deepEqual(Object.keys(dpp).sort(), Object.keys(g.data_per_point).sort(), 'data_per_point names');
  for (const [name, e] of Object.entries<any>(g.data_per_point)) {
    const d = dpp[name]!;
    assert.equal(d.components, e.values_per_point, `${name}: components`);
    assert.equal(d.values.length, (t.points.length / 3) * d.components);
    let sum = 0;
    let min = Infinity;
    let max = -Infinity;
    for (const v of d.values) {
      sum += v;
      if (v < min) min = v;
      if (v > max) max = v;
    }
    assertRelClose(sum, e.sum, 1e-9, `${name}: sum`);
    assert.equal(min, e.min, `${name}: min`);
    assert.equal(max, e.max, `${name}: max`);
    const last = t.offsets[1]! - 1;
    assert.deepEqual(Array.from(d.values.subarray(0, d.components)), e.streamline0_first_point, `${name}: streamline 0 first point`);
    assert.deepEqual(
      Array.from(d.values.subarray(last * d.components, (last + 1) * d.components)),
      e.streamline0_last_point,
      `${name}: streamline 0 last point`,
    );
  }
  const dps = t.dataPerStreamline ?? {};
  assert.deepEqual(Object.keys(dps).sort(), Object.keys(g.data_per_streamline).sort(), 'data_per_streamline names');
  const n = t.offsets.length - 1;
  for (const [name, e] of Object.entries<any>(g.data_per_streamline)) {
    const d = dps[name]!;
    assert.equal(d.components, e.values_per_streamline, `${name}: components`);
    assert.equal(d.values.length, n * d.components);
    assertRelClose(d.values.reduce((a, b) => a + b, 0), e.sum, 1e-9, `${name}: sum`);
    assert.deepEqual(Array.from(d.values.subarray(0, d.components)), e.streamline0, `${name}: streamline 0`);
    assert.deepEqual(Array.from(d.values.subarray((n - 1) * d.components)), e.last_streamline, `${name}: last streamline`);
  }
}

// ------------------------------------------------------------------ golden files

const goldenTrks = [
  ...readdirSync(join(sharedDataDir(), 'tracts'))
    .filter((f) => f.endsWith('.trk.golden.json'))
    .map((f) => `tracts/${f.slice(0, -'.golden.json'.length)}`),
  'paper/streamline.trk',
].sort();

for (const rel of goldenTrks) {
  const g = readGolden(rel);
  const base = rel.split('/').pop()!;
  let path: string | null = join(sharedDataDir(), rel);
  let skip: string | false = false;
  if (!existsSync(path)) {
    const dir = process.env.BVV_SYNTHETIC_100K_DIR;
    path = dir && existsSync(join(dir, base)) ? join(dir, base) : null;
    if (path === null) {
      skip = `${rel} is not stored (~86 MB); regenerate it with make_synthetic_tracts.py --n 100000 and set BVV_SYNTHETIC_100K_DIR to its folder`;
    }
  }
  test(`TRK golden: ${rel}`, { skip }, () => {
    const bytes = new Uint8Array(readFileSync(path!));
    assert.equal(bytes.length, g.size_bytes, 'file size');
    assert.equal(createHash('sha256').update(bytes).digest('hex'), g.sha256, 'sha256');
    checkTrkGolden(parseTrk(bytes), g);
  });
}

test('orientation: aff2axcodes matches nibabel on every golden affine (oblique, permuted, sheared)', () => {
  const withAxcodes = ['volumes', 'paper']
    .flatMap((dir) => readdirSync(join(sharedDataDir(), dir)).map((f) => `${dir}/${f}`))
    .filter((f) => f.endsWith('.golden.json'))
    .map((f) => readGolden(f.slice(0, -'.golden.json'.length)))
    .filter((g) => Array.isArray(g.axcodes) && Array.isArray(g.affine));
  assert.ok(withAxcodes.length >= 5, 'expected several volume goldens with axcodes');
  for (const g of withAxcodes) {
    assert.deepEqual(aff2axcodes((g.affine as number[][]).flat()), g.axcodes, g.file);
  }
  // A voxel axis with no direction (zero column) has no code, as in nibabel.
  assert.deepEqual(aff2axcodes([1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]), ['R', null, 'S']);
  assert.deepEqual(aff2axcodes([0, 0, -2, 0, 0, 3, 0, 0, 1, 0, 0, 0, 0, 0, 0, 1]), ['S', 'A', 'L']);
});

// ------------------------------------------------------------------ variants that must parse

const fornix = readShared('tracts/tracks300.trk');
const fornixScalars = readShared('tracts/fornix_scalars.trk');
const paper = readShared('paper/streamline.trk');

test('TRK: gzip-compressed input parses like the plain file', () => {
  const plain = parseTrk(fornixScalars);
  const gz = parseTrk(gzipSync(fornixScalars));
  assert.deepEqual(gz.points, plain.points);
  assert.deepEqual(gz.offsets, plain.offsets);
  assert.deepEqual(gz.dataPerPoint, plain.dataPerPoint);
  assert.deepEqual(gz.dataPerStreamline, plain.dataPerStreamline);
});

test('TRK: ArrayBuffer, unaligned views and Node Buffers give the same result', () => {
  const plain = parseTrk(fornix);
  assert.deepEqual(parseTrk(fornix.slice().buffer).points, plain.points);
  const padded = new Uint8Array(fornix.length + 3);
  padded.set(fornix, 3);
  assert.deepEqual(parseTrk(padded.subarray(3)).points, plain.points);
  assert.deepEqual(parseTrk(new DataView(padded.buffer, 3, fornix.length)).points, plain.points);
  assert.deepEqual(parseTrk(Buffer.from(fornix)).points, plain.points);
});

test('TRK: a big-endian copy (header and all records byte-swapped) gives identical data', () => {
  for (const source of [fornixScalars, paper]) {
    const little = parseTrk(source);
    const big = parseTrk(toBigEndian(source));
    assert.equal(big.header.endianness, 'big');
    assert.deepEqual(big.points, little.points);
    assert.deepEqual(big.offsets, little.offsets);
    assert.deepEqual(big.dataPerPoint, little.dataPerPoint);
    assert.deepEqual(big.dataPerStreamline, little.dataPerStreamline);
    assert.deepEqual({ ...big.header, endianness: 'little' }, little.header);
  }
});

test('TRK: per-point scalars do not change the points; "name\\0N" gives N components', () => {
  const plain = parseTrk(fornix);
  const withScalars = parseTrk(fornixScalars);
  assert.deepEqual(withScalars.points, plain.points);
  assert.equal(withScalars.dataPerPoint!.rgb!.components, 3);
  assert.equal(withScalars.dataPerPoint!.dist_mm!.components, 1);
  // The n_points property is each streamline's point count.
  const counts = Array.from(withScalars.dataPerStreamline!.n_points!.values);
  assert.deepEqual(counts, lengthsOf(plain));
});

test('TRK: scalar columns without a name are grouped as "scalars" (nibabel rule)', () => {
  const bytes = copyOf(fornixScalars);
  bytes.fill(0, OFF_SCALAR_NAME + 20, OFF_SCALAR_NAME + 40); // drop the "rgb\03" entry
  const t = parseTrk(bytes);
  const reference = parseTrk(fornixScalars);
  assert.deepEqual(Object.keys(t.dataPerPoint!).sort(), ['dist_mm', 'scalars']);
  assert.equal(t.dataPerPoint!.scalars!.components, 3);
  assert.deepEqual(t.dataPerPoint!.scalars!.values, reference.dataPerPoint!.rgb!.values);
  assert.deepEqual(t.header.scalar_name, ['dist_mm']);
});

test('TRK: version 1 ignores vox_to_ras (identity) and flips axes from voxel_order with the grid', () => {
  const raw = view(paper);
  const x = raw.getFloat32(HEADER_BYTES + 4, true);
  const y = raw.getFloat32(HEADER_BYTES + 8, true);
  const z = raw.getFloat32(HEADER_BYTES + 12, true);
  // 110 x 110 x 79 grid of 2 mm, LPS: with an identity vox_to_ras (RAS) x and y are mirrored
  // about the grid, i.e. x' = (dim - 1) - (x / 2 - 0.5).
  const expected = [109 - (x / 2 - 0.5), 109 - (y / 2 - 0.5), z / 2 - 0.5];
  const stale = withInt32(paper, OFF_VERSION, 1);
  const zeroed = copyOf(stale);
  zeroed.fill(0, OFF_VOX_TO_RAS, OFF_VOX_TO_RAS + 64);
  const noMatrixV2 = withInt32(paper, OFF_VOX_TO_RAS + 60, 0); // [3][3] = 0: "not recorded"
  const identity = [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]];
  for (const bytes of [stale, zeroed, noMatrixV2]) {
    const t = parseTrk(bytes);
    assert.deepEqual(t.header.vox_to_ras_used, identity);
    const affine = t.header.affine_voxmm_to_rasmm as number[];
    [-0.5, 0, 0, 109.5, 0, -0.5, 0, 109.5, 0, 0, 0.5, -0.5, 0, 0, 0, 1].forEach((e, i) => {
      assert.ok(Math.abs(affine[i]! - e) <= AFFINE_ABS_TOL, `affine[${i}]: ${affine[i]} vs ${e}`);
    });
    assertClosePoint(pointAt(t, 0), expected, POINT_TOL_MM, 'first point');
    assert.equal(t.offsets.length - 1, 37811);
  }
  assert.equal(parseTrk(stale).header.version, 1);
  // The stored matrix is still reported as stored.
  assert.notDeepEqual(parseTrk(stale).header.vox_to_ras, identity);
});

test('TRK: an empty voxel_order is read as LPS', () => {
  const bytes = copyOf(fornix);
  bytes.fill(0, OFF_VOXEL_ORDER, OFF_VOXEL_ORDER + 4);
  const t = parseTrk(bytes);
  assert.equal(t.header.voxel_order, '');
  assert.equal(t.header.voxel_order_used, 'LPS');
  // identity vox_to_ras is RAS, so L and P flip x and y across the 50-voxel grid.
  const reference = parseTrk(fornix);
  const [rx, ry, rz] = pointAt(reference, 0);
  assertClosePoint(pointAt(t, 0), [49 - rx!, 49 - ry!, rz!], POINT_TOL_MM, 'first point');
});

test('TRK: n_count 0 means "read to the end of the file"', () => {
  const t = parseTrk(withInt32(fornix, OFF_N_COUNT, 0));
  const reference = parseTrk(fornix);
  assert.deepEqual(t.points, reference.points);
  assert.deepEqual(t.offsets, reference.offsets);
  assert.equal(t.header.n_count, 0);
  assert.equal(t.header.nb_streamlines, 300);
});

test('TRK: empty tractograms give 0 streamlines and offsets [0]', () => {
  const headerOnly = withInt32(fornix.subarray(0, HEADER_BYTES), OFF_N_COUNT, 0);
  for (const bytes of [headerOnly, gzipSync(headerOnly)]) {
    const t = parseTrk(bytes);
    assert.equal(t.points.length, 0);
    assert.deepEqual(Array.from(t.offsets), [0]);
  }
});

test('TRK: n_count smaller than the records reads n_count streamlines and ignores the rest', () => {
  const t = parseTrk(withInt32(fornix, OFF_N_COUNT, 10));
  assert.equal(t.offsets.length - 1, 10);
  assert.ok((t.header.trailingBytes as number) > 0);
  assert.deepEqual(t.points, parseTrk(fornix).points.subarray(0, t.points.length));
});

test('TRK: NaN/Inf coordinates are kept and counted in header.nonFinitePoints', () => {
  const bytes = copyOf(fornix);
  view(bytes).setFloat32(HEADER_BYTES + 4, NaN, true);
  view(bytes).setFloat32(HEADER_BYTES + 4 + 12 + 8, Infinity, true);
  const t = parseTrk(bytes);
  assert.equal(t.header.nonFinitePoints, 2);
  assert.ok(Number.isNaN(t.points[0]));
  assert.equal(t.points[5], Infinity);
  assert.equal(t.offsets.length - 1, 300);
});

test('TRK: zero-point streamlines are kept as empty streamlines', () => {
  // Replace the file with: header (n_count 2) + [0 points] + [1 point].
  const bytes = new Uint8Array(HEADER_BYTES + 4 + 4 + 12);
  bytes.set(fornix.subarray(0, HEADER_BYTES));
  const dv = view(bytes);
  dv.setInt32(OFF_N_COUNT, 2, true);
  dv.setInt32(HEADER_BYTES, 0, true);
  dv.setInt32(HEADER_BYTES + 4, 1, true);
  dv.setFloat32(HEADER_BYTES + 8, 1.5, true);
  const t = parseTrk(bytes);
  assert.deepEqual(Array.from(t.offsets), [0, 0, 1]);
  // tracks300's header: 1 mm voxels, identity vox_to_ras, RAS: only the half-voxel shift applies.
  assert.deepEqual(pointAt(t, 0), [1, -0.5, -0.5]);
});

// ------------------------------------------------------------------ bad input

test('TRK: truncated at many offsets gives "truncated"', () => {
  const firstRecordMiddle = HEADER_BYTES + 4 + 12 * 40;
  const cuts = [0, 3, 5, 6, 100, 500, 999, 1000, 1002, 1004, firstRecordMiddle, fornix.length >> 1, fornix.length - 12, fornix.length - 1];
  for (const cut of cuts) {
    expectError(() => parseTrk(fornix.subarray(0, cut)), 'truncated');
  }
  // Cut exactly between records: the message gives both counts.
  const afterFirst = HEADER_BYTES + 4 + 12 * 79;
  expectError(() => parseTrk(fornix.subarray(0, afterFirst)), 'truncated', /300 streamlines .* after 1 of them/);
  expectError(() => parseTrk(fornixScalars.subarray(0, fornixScalars.length - 4)), 'truncated');
});

test('TRK: truncated gzip streams give "truncated"', () => {
  const gz = gzipSync(fornix);
  for (const cut of [5, 20, gz.length >> 2, gz.length >> 1, gz.length - 20]) {
    expectError(() => parseTrk(gz.subarray(0, cut)), 'truncated');
  }
  expectError(() => parseTrk(gzipSync(fornix.subarray(0, fornix.length - 1))), 'truncated');
});

test('TRK: wrong id_string gives "bad-magic"', () => {
  const bytes = copyOf(fornix);
  bytes[4] = 'X'.charCodeAt(0);
  expectError(() => parseTrk(bytes), 'bad-magic', /TRACK/);
  expectError(() => parseTrk(readShared('tracts/fornix.tck')), 'bad-magic');
  expectError(() => parseTrk(new TextEncoder().encode('hello')), 'bad-magic');
});

test('TRK: hdr_size that is 1000 in neither byte order gives "bad-magic"', () => {
  expectError(() => parseTrk(withInt32(fornix, OFF_HDR_SIZE, 999, true)), 'bad-magic', /999/);
  expectError(() => parseTrk(withInt32(fornix, OFF_HDR_SIZE, 999, false)), 'bad-magic', /999/);
  expectError(() => parseTrk(withInt32(toBigEndian(fornix), OFF_HDR_SIZE, 1001, false)), 'bad-magic');
});

test('TRK: n_count larger than the file holds gives "truncated" with both counts', () => {
  expectError(() => parseTrk(withInt32(fornix, OFF_N_COUNT, 301)), 'truncated', /301 streamlines but the file ends after 300/);
  const huge = withInt32(fornix, OFF_N_COUNT, 2 ** 31 - 1);
  expectError(() => parseTrk(huge), 'truncated', /2147483647/);
  assert.ok(arrayBufferGrowth(() => parseTrk(huge)) < 4 * fornix.length, 'a huge n_count allocates nothing for the streamlines it claims');
  expectError(() => parseTrk(withInt32(fornix, OFF_N_COUNT, -1)), 'corrupt');
});

test('TRK: a negative point count gives "corrupt"; one running past the end gives "truncated"', () => {
  expectError(() => parseTrk(withInt32(fornix, HEADER_BYTES, -5)), 'corrupt', /-5/);
  expectError(() => parseTrk(withInt32(fornix, HEADER_BYTES, 2 ** 30)), 'truncated', /1073741824 points/);
  expectError(() => parseTrk(withInt32(fornix, HEADER_BYTES, 2 ** 31 - 1)), 'truncated');
});

test('TRK: unsupported version, bad voxel_order, degenerate vox_to_ras, zero voxel size', () => {
  expectError(() => parseTrk(withInt32(fornix, OFF_VERSION, 4)), 'unsupported', /version 4/);
  for (const order of ['XYZ', 'LLS', 'LP', 'LPSA']) {
    const bytes = copyOf(fornix);
    bytes.fill(0, OFF_VOXEL_ORDER, OFF_VOXEL_ORDER + 4);
    bytes.set(new TextEncoder().encode(order), OFF_VOXEL_ORDER);
    expectError(() => parseTrk(bytes), 'corrupt', /voxel_order/);
  }
  const degenerate = copyOf(fornix);
  degenerate.fill(0, OFF_VOX_TO_RAS, OFF_VOX_TO_RAS + 60); // keeps [3][3] = 1
  expectError(() => parseTrk(degenerate), 'corrupt', /vox_to_ras/);
  const zeroVoxel = copyOf(fornix);
  view(zeroVoxel).setFloat32(OFF_VOXEL_SIZE, 0, true);
  expectError(() => parseTrk(zeroVoxel), 'corrupt', /voxel size/);
  const badName = copyOf(fornixScalars);
  badName.set(new TextEncoder().encode('rgb\0x'), OFF_SCALAR_NAME + 20);
  expectError(() => parseTrk(badName), 'corrupt', /scalar_name/);
});

test('TRK: maxBytes is enforced on the file and on the decompressed stream', () => {
  expectError(() => parseTrk(fornix, { maxBytes: 1000 }), 'too-large');
  expectError(() => parseTrk(gzipSync(fornix), { maxBytes: 100_000 }), 'too-large');
});

