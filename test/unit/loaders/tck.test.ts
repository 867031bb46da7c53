import assert from 'node:assert/strict';
import { createHash } from 'node:crypto';
import { existsSync, readdirSync, readFileSync } from 'node:fs';
import { join } from 'node:path';
import { test } from 'node:test';
import { gzipSync } from 'node:zlib';
import { LoaderError, type LoaderErrorCode } from '../../../src/loaders/errors.js';
import { parseTck } from '../../../src/loaders/tck.js';
import { parseTrk } from '../../../src/loaders/trk.js';
import type { Tractogram } from '../../../src/loaders/types.js';
import { readGolden, readShared, sharedDataDir } from '../../helpers/shared-data.js';
import { concatBytes } from '../../helpers/bytes.js';

/** Tolerance for first/last points and bounding boxes, mm. */
const POINT_TOL_MM = 1e-4;
/** Relative tolerance for float64 coordinate sums over all points. */
const SUM_REL_TOL = 1e-6;
/** Bytes of one float32 x,y,z triplet. */
const TRIPLET_BYTES = 12;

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

const encoder = new TextEncoder();


/** A TCK file from header lines (without "file:"/END) and raw data bytes; "file: . N" is computed. */
function buildTck(lines: string[], data: Uint8Array, withFileField = true): Uint8Array {
  const head = (offset: number) =>
    `mrtrix tracks\n${lines.map((l) => `${l}\n`).join('')}${withFileField ? `file: . ${offset}\n` : ''}END\n`;
  let offset = encoder.encode(head(0)).length;
  while (encoder.encode(head(offset)).length !== offset) offset = encoder.encode(head(offset)).length;
  return concatBytes(encoder.encode(head(offset)), data);
}

/** The data section of a Float32LE TCK as float64 numbers. */
function dataValues(bytes: Uint8Array, offset: number): number[] {
  const dv = new DataView(bytes.buffer, bytes.byteOffset + offset, bytes.length - offset);
  return Array.from({ length: dv.byteLength / 4 }, (_, k) => dv.getFloat32(4 * k, true));
}

function encodeValues(values: number[], bytesPer: 4 | 8, little: boolean): Uint8Array {
  const out = new Uint8Array(values.length * bytesPer);
  const dv = new DataView(out.buffer);
  values.forEach((v, k) => (bytesPer === 4 ? dv.setFloat32(4 * k, v, little) : dv.setFloat64(8 * k, v, little)));
  return out;
}

function f32(...values: number[]): Uint8Array {
  return encodeValues(values, 4, true);
}

const NAN3 = [NaN, NaN, NaN];
const INF3 = [Infinity, Infinity, Infinity];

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

function checkTckGolden(t: Tractogram, g: any): void {
  const h = t.header as any;
  for (const [key, value] of Object.entries(g.header.fields)) assert.equal(h[key], value, `header.${key}`);
  assert.equal(h.dataOffset, g.header.data_offset, 'data offset');
  assert.equal(h.endianness, g.header.endianness);
  assert.equal(h.magic, g.header.magic);
  assert.equal(h.count, g.header.count_field);
  assert.equal(h.nonFinitePoints, 0);

  const n = t.offsets.length - 1;
  assert.equal(n, g.nb_streamlines, 'nb_streamlines');
  assert.equal(t.points.length / 3, g.total_points, 'total_points');
  assert.equal(t.offsets[0], 0);
  const lengths = lengthsOf(t);
  const pps = g.points_per_streamline;
  if (n > 0) {
    assert.equal(Math.min(...lengths), pps.min);
    assert.equal(Math.max(...lengths), pps.max);
    assertRelClose(lengths.reduce((a, b) => a + b, 0) / n, pps.mean, 1e-12, 'mean points per streamline');
  }
  if (pps.all) assert.deepEqual(lengths, pps.all);
  if (pps.first_10) assert.deepEqual(lengths.slice(0, 10), pps.first_10);
  if (pps.last_10) assert.deepEqual(lengths.slice(-10), pps.last_10);
  for (const s of g.streamlines) {
    const first = t.offsets[s.index]!;
    const last = t.offsets[s.index + 1]! - 1;
    assert.equal(last - first + 1, s.n_points, `n_points of streamline ${s.index}`);
    assertClosePoint(pointAt(t, first), s.first_rasmm, POINT_TOL_MM, `first point of streamline ${s.index}`);
    assertClosePoint(pointAt(t, last), s.last_rasmm, POINT_TOL_MM, `last point of streamline ${s.index}`);
  }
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
  }
  assert.equal(t.dataPerPoint, undefined);
  assert.equal(t.dataPerStreamline, undefined);
}

// ------------------------------------------------------------------ golden files

const goldenTcks = readdirSync(join(sharedDataDir(), 'tracts'))
  .filter((f) => f.endsWith('.tck.golden.json'))
  .map((f) => `tracts/${f.slice(0, -'.golden.json'.length)}`)
  .sort();

for (const rel of goldenTcks) {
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
  test(`TCK golden: ${rel}`, { skip }, () => {
    const bytes = new Uint8Array(readFileSync(path!));
    assert.equal(bytes.length, g.size_bytes, 'file size');
    assert.equal(createHash('sha256').update(bytes).digest('hex'), g.sha256, 'sha256');
    checkTckGolden(parseTck(bytes), g);
  });
}

// ------------------------------------------------------------------ variants that must parse

const simple = readShared('tracts/nibabel_simple.tck'); // 3 streamlines (1, 2, 5 points), data at 67
const fornixTck = readShared('tracts/fornix.tck');
const SIMPLE_OFFSET = 67;
const simpleValues = dataValues(simple, SIMPLE_OFFSET);

test('TCK: fornix.tck equals tracks300.trk read in RAS+ mm', () => {
  const tck = parseTck(fornixTck);
  const trk = parseTrk(readShared('tracts/tracks300.trk'));
  assert.deepEqual(tck.offsets, trk.offsets);
  for (let i = 0; i < tck.points.length; i++) {
    assert.ok(Math.abs(tck.points[i]! - trk.points[i]!) <= POINT_TOL_MM, `coordinate ${i}`);
  }
});

test('TCK: gzip, ArrayBuffer and unaligned inputs parse like the plain file', () => {
  const plain = parseTck(fornixTck);
  assert.deepEqual(parseTck(gzipSync(fornixTck)).points, plain.points);
  assert.deepEqual(parseTck(fornixTck.slice().buffer).points, plain.points);
  const padded = new Uint8Array(fornixTck.length + 1);
  padded.set(fornixTck, 1);
  assert.deepEqual(parseTck(padded.subarray(1)).points, plain.points);
});

test('TCK: Float32BE (byte-swapped data) gives identical points', () => {
  const big = new Uint8Array(fornixTck);
  big.set(encoder.encode('Float32BE'), new TextDecoder().decode(big.subarray(0, 67)).indexOf('Float32LE'));
  for (let at = 67; at < big.length; at += 4) big.subarray(at, at + 4).reverse();
  const t = parseTck(big);
  assert.equal(t.header.datatype, 'Float32BE');
  assert.equal(t.header.endianness, 'big');
  const reference = parseTck(fornixTck);
  assert.deepEqual(t.points, reference.points);
  assert.deepEqual(t.offsets, reference.offsets);
});

test('TCK: Float64LE and Float64BE give the same points', () => {
  const reference = parseTck(simple);
  for (const little of [true, false]) {
    const datatype = little ? 'Float64LE' : 'Float64BE';
    const t = parseTck(buildTck(['count: 3', `datatype: ${datatype}`], encodeValues(simpleValues, 8, little)));
    assert.equal(t.header.datatype, datatype);
    assert.deepEqual(t.points, reference.points);
    assert.deepEqual(t.offsets, reference.offsets);
  }
});

test('TCK: only the Inf terminator gives 0 streamlines, offsets [0]', () => {
  for (const bytes of [buildTck(['count: 0', 'datatype: Float32LE'], f32(...INF3)), buildTck([], f32(...NAN3, ...INF3))]) {
    const t = parseTck(bytes);
    assert.equal(t.points.length, 0);
    assert.deepEqual(Array.from(t.offsets), [0]);
  }
});

test('TCK: repeated NaN triplets do not make empty streamlines (nibabel skips them)', () => {
  const values = [...NAN3, 1, 2, 3, ...NAN3, ...NAN3, 4, 5, 6, 7, 8, 9, ...NAN3, ...INF3];
  const t = parseTck(buildTck(['datatype: Float32LE'], f32(...values)));
  assert.deepEqual(Array.from(t.offsets), [0, 1, 3]);
  assert.deepEqual(Array.from(t.points), [1, 2, 3, 4, 5, 6, 7, 8, 9]);
});

test('TCK: a NaN in only some coordinates is a point, not a delimiter; non-finite points are counted', () => {
  const values = [NaN, 2, 3, 4, 5, 6, ...NAN3, ...INF3];
  const t = parseTck(buildTck([], f32(...values)));
  assert.deepEqual(Array.from(t.offsets), [0, 2]);
  assert.equal(t.header.nonFinitePoints, 1);
});

test('TCK: multi-line and repeated header keys are joined with "\\n" (nibabel)', () => {
  const lines = [
    'count: 3',
    'datatype: Float32LE',
    'command_history: tckgen a b',
    'tckedit c d',
    'step_size: 0.5',
    'command_history: fake entry',
    '  roi:  seed.mif  ',
  ];
  const t = parseTck(buildTck(lines, encodeValues(simpleValues, 4, true)));
  assert.equal(t.header.command_history, 'tckgen a b\ntckedit c d\nfake entry');
  assert.equal(t.header.step_size, '0.5');
  assert.equal(t.header.roi, 'seed.mif');
  assert.equal(t.offsets.length - 1, 3);
});

test('TCK: missing datatype means Float32LE; missing file means data right after END', () => {
  const noDatatype = parseTck(buildTck(['count: 3'], encodeValues(simpleValues, 4, true)));
  assert.equal(noDatatype.header.datatype, 'Float32LE');
  assert.equal(noDatatype.offsets.length - 1, 3);
  const noFile = buildTck(['count: 3', 'datatype: Float32LE'], encodeValues(simpleValues, 4, true), false);
  const t = parseTck(noFile);
  assert.equal(t.header.dataOffset, noFile.length - simpleValues.length * 4);
  assert.deepEqual(t.points, parseTck(simple).points);
});

test('TCK: bytes after the Inf terminator are ignored and counted', () => {
  const t = parseTck(concatBytes(simple, new Uint8Array([1, 2, 3, 4, 5, 6, 7])));
  assert.equal(t.header.trailingBytes, 7);
  assert.deepEqual(t.points, parseTck(simple).points);
});

test('TCK: header keys from the file cannot touch the object prototype', () => {
  const t = parseTck(buildTck(['__proto__: polluted', 'datatype: Float32LE'], f32(...INF3)));
  assert.equal(Object.getPrototypeOf(t.header), Object.prototype);
  assert.equal(Object.getOwnPropertyDescriptor(t.header, '__proto__')?.value, 'polluted');
  assert.equal(({} as any).polluted, undefined);
});

// ------------------------------------------------------------------ bad input

test('TCK: without "mrtrix tracks" gives "bad-magic"', () => {
  expectError(() => parseTck(simple.subarray(14)), 'bad-magic', /mrtrix tracks/);
  expectError(() => parseTck(readShared('tracts/tracks300.trk')), 'bad-magic');
  expectError(() => parseTck(encoder.encode('mrtrix trackz\nEND\n')), 'bad-magic');
});

test('TCK: no END line: "corrupt" when binary data follow, "truncated" when the file ends in the header', () => {
  const text = new TextDecoder().decode(simple.subarray(0, SIMPLE_OFFSET));
  const withoutEnd = concatBytes(encoder.encode(text.replace('END\n', '')), simple.subarray(SIMPLE_OFFSET));
  expectError(() => parseTck(withoutEnd), 'corrupt', /END/);
  expectError(() => parseTck(encoder.encode(text.replace('END\n', ''))), 'truncated', /END/);
  expectError(() => parseTck(encoder.encode('mrtrix tracks\ncount: 0\nfile: . 67')), 'truncated', /END/);
});

test('TCK: a header line that is not "key: value" and follows no key gives "corrupt"', () => {
  expectError(() => parseTck(encoder.encode('mrtrix tracks\njust words\nEND\n')), 'corrupt', /line 1/);
});

test('TCK: data offset past the end of the file gives "truncated"', () => {
  const text = new TextDecoder().decode(simple.subarray(0, SIMPLE_OFFSET));
  const moved = concatBytes(encoder.encode(text.replace('file: . 67', 'file: . 9999')), simple.subarray(SIMPLE_OFFSET));
  expectError(() => parseTck(moved), 'truncated', /9999/);
});

test('TCK: unsupported datatype or a separate data file gives "unsupported"; a bad offset "corrupt"', () => {
  const data = encodeValues(simpleValues, 4, true);
  expectError(() => parseTck(buildTck(['datatype: Int32LE'], data)), 'unsupported', /Int32LE/);
  expectError(() => parseTck(buildTck(['datatype: Float16LE'], data)), 'unsupported');
  expectError(() => parseTck(concatBytes(encoder.encode('mrtrix tracks\nfile: tracks.dat 0\nEND\n'), data)), 'unsupported', /tracks\.dat/);
  expectError(() => parseTck(concatBytes(encoder.encode('mrtrix tracks\nfile: . -4\nEND\n'), data)), 'corrupt');
  expectError(() => parseTck(concatBytes(encoder.encode('mrtrix tracks\nfile: .\nEND\n'), data)), 'corrupt');
});

test('TCK: no Inf terminator gives "truncated" (nibabel raises DataError too)', () => {
  expectError(() => parseTck(simple.subarray(0, simple.length - TRIPLET_BYTES)), 'truncated', /3 complete streamlines/);
  // The last streamline's NaN delimiter is missing as well.
  expectError(() => parseTck(simple.subarray(0, simple.length - 2 * TRIPLET_BYTES)), 'truncated', /2 complete streamlines and 5 points/);
});

test('TCK: a trailing partial triplet gives "truncated"', () => {
  expectError(() => parseTck(simple.subarray(0, simple.length - TRIPLET_BYTES - 4)), 'truncated', /8 byte\(s\)/);
  expectError(() => parseTck(simple.subarray(0, simple.length - 1)), 'truncated', /11 byte\(s\)/);
});

test('TCK: a streamline not closed by NaN before the Inf gives "corrupt"', () => {
  const bytes = concatBytes(simple.subarray(0, simple.length - 2 * TRIPLET_BYTES), simple.subarray(simple.length - TRIPLET_BYTES));
  expectError(() => parseTck(bytes), 'corrupt', /5 points/);
});

test('TCK: truncated at many offsets gives "truncated"', () => {
  for (const source of [simple, fornixTck]) {
    const cuts = [0, 5, 13, 14, 30, 60, 66, 67, 70, 67 + TRIPLET_BYTES, source.length >> 1, source.length - 4, source.length - 1];
    for (const cut of cuts) expectError(() => parseTck(source.subarray(0, cut)), 'truncated');
  }
});

test('TCK: truncated gzip streams give "truncated"', () => {
  const gz = gzipSync(fornixTck);
  for (const cut of [5, 20, gz.length >> 2, gz.length >> 1, gz.length - 20]) {
    expectError(() => parseTck(gz.subarray(0, cut)), 'truncated');
  }
});

test('TCK: maxBytes is enforced', () => {
  expectError(() => parseTck(fornixTck, { maxBytes: 1000 }), 'too-large');
  expectError(() => parseTck(gzipSync(fornixTck), { maxBytes: 100_000 }), 'too-large');
});

