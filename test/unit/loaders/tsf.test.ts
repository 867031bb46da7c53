// Per-streamline values: parseTsf (MRtrix track scalar files), parseStreamlineWeights (tcksift2
// weights) and the checks that pair them with a tractogram (checkPerPointCount,
// checkPerStreamlineCount: 'mismatch'). The fixtures and their golden JSON come from
// test/fixtures/tsf/make_tsf_fixtures.py (streamlines read by nibabel, values from numpy).
import assert from 'node:assert/strict';
import { createHash } from 'node:crypto';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { describe, test } from 'node:test';
import { gzipSync } from 'fflate';
import {
  checkPerPointCount,
  checkPerStreamlineCount,
  parseStreamlineWeights,
  parseTck,
  parseTsf,
  selectStreamlines,
  type TrackScalars,
} from '../../../src/loaders/index.js';
import { REPO_ROOT, readShared } from '../../helpers/shared-data.js';
import { concatBytes } from '../../helpers/bytes.js';
import { expectLoaderError } from '../../helpers/loader-errors.js';

const TSF = join(REPO_ROOT, 'test', 'fixtures', 'tsf');
const fixture = (name: string) => new Uint8Array(readFileSync(join(TSF, name)));
const golden = (name: string) => JSON.parse(readFileSync(join(TSF, `${name}.golden.json`), 'utf8'));
const encoder = new TextEncoder();



/** A TSF from header lines (without file/END) and values (NaN/Inf included as given), Float32LE unless `bytesPer` 8 / big-endian. */
function buildTsf(lines: string[], values: number[], { bytesPer = 4, little = true } = {}): Uint8Array {
  const head = (offset: number) => `mrtrix track scalars\n${lines.map((l) => `${l}\n`).join('')}file: . ${offset}\nEND\n`;
  let offset = 0;
  while (encoder.encode(head(offset)).length !== offset) offset = encoder.encode(head(offset)).length;
  const data = new Uint8Array(values.length * bytesPer);
  const view = new DataView(data.buffer);
  values.forEach((v, i) => (bytesPer === 4 ? view.setFloat32(4 * i, v, little) : view.setFloat64(8 * i, v, little)));
  return concatBytes(encoder.encode(head(offset)), data);
}

const perStreamline = (t: TrackScalars) => Array.from({ length: t.offsets.length - 1 }, (_, s) => Array.from(t.values.subarray(t.offsets[s]!, t.offsets[s + 1]!)));

describe('parseTsf: the fixtures', () => {
  for (const [name, pairedWith] of [['fornix_arc_mm.tsf', 'tracts/fornix.tck'], ['standard_index_f64be.tsf', 'tracts/nibabel_standard.tck']] as const) {
    test(`${name}: values per streamline as written, paired with ${pairedWith}`, () => {
      const bytes = fixture(name);
      const g = golden(name);
      assert.equal(createHash('sha256').update(bytes).digest('hex'), g.sha256);
      const tsf = parseTsf(bytes);
      assert.equal(tsf.offsets.length - 1, g.nb_streamlines);
      assert.equal(tsf.values.length, g.total_values);
      assert.deepEqual(Array.from({ length: g.nb_streamlines }, (_, s) => tsf.offsets[s + 1]! - tsf.offsets[s]!), g.values_per_streamline);
      const rows = perStreamline(tsf);
      assert.deepEqual(rows[0], g.first_streamline);
      assert.deepEqual(rows[rows.length - 1], g.last_streamline);
      for (const [i, value] of Object.entries(g.value_samples)) assert.equal(tsf.values[Number(i)], value, `value ${i}`);
      let sum = 0;
      let min = Infinity;
      let max = -Infinity;
      for (const v of tsf.values) {
        sum += v;
        min = Math.min(min, v);
        max = Math.max(max, v);
      }
      assert.ok(Math.abs(sum - g.sum_float64) <= 1e-9 * Math.abs(g.sum_float64), `sum ${sum} vs ${g.sum_float64}`);
      assert.deepEqual([min, max], [g.min, g.max]);
      assert.equal(tsf.header.datatype, g.datatype);
      assert.equal(tsf.header.endMarker, g.end_marker);
      assert.equal(tsf.header.count, g.count_field === null ? undefined : String(g.count_field));
      checkPerPointCount(tsf, parseTck(readShared(pairedWith)));
    });
  }

  test('fornix arc lengths start at 0 and grow along each streamline', () => {
    const tsf = parseTsf(fixture('fornix_arc_mm.tsf'));
    for (const row of perStreamline(tsf)) {
      assert.equal(row[0], 0);
      for (let k = 1; k < row.length; k++) assert.ok(row[k]! > row[k - 1]!);
    }
    // MRtrix pads the magic line with spaces: the header still reads.
    assert.equal(tsf.header.magic, 'mrtrix track scalars');
    assert.equal(tsf.header.comment, 'arc length from the first point, mm (make_tsf_fixtures.py)');
  });

  test('gzip, ArrayBuffer and unaligned views give the same values', () => {
    const bytes = fixture('fornix_arc_mm.tsf');
    const plain = parseTsf(bytes);
    assert.deepEqual(parseTsf(gzipSync(bytes)).values, plain.values);
    const shifted = new Uint8Array(bytes.length + 1);
    shifted.set(bytes, 1);
    assert.deepEqual(parseTsf(shifted.subarray(1)).values, plain.values);
    assert.deepEqual(parseTsf(bytes.slice().buffer).values, plain.values);
  });
});

describe('parseTsf: rules', () => {
  test('every NaN closes one streamline, so two in a row are an empty streamline', () => {
    const t = parseTsf(buildTsf(['datatype: Float32LE', 'count: 3'], [1, 2, NaN, NaN, 3, NaN]));
    assert.deepEqual(Array.from(t.offsets), [0, 2, 2, 3]);
    assert.deepEqual(Array.from(t.values), [1, 2, 3]);
    assert.equal(t.header.nb_streamlines, 3);
  });

  test('all four datatypes (any letter case), Float64 rounded to float32; no datatype is Float32LE', () => {
    const values = [0.1, 2.5, NaN, -7, NaN];
    for (const [datatype, bytesPer, little] of [['Float32LE', 4, true], ['float32be', 4, false], ['Float64LE', 8, true], ['FLOAT64BE', 8, false]] as const) {
      const t = parseTsf(buildTsf([`datatype: ${datatype}`], values, { bytesPer, little }));
      assert.deepEqual(Array.from(t.values), [Math.fround(0.1), 2.5, -7], datatype);
      assert.equal(t.header.endianness, little ? 'little' : 'big');
    }
    assert.deepEqual(Array.from(parseTsf(buildTsf([], [4, NaN])).values), [4]);
    const overflow = parseTsf(buildTsf(['datatype: Float64LE'], [1e300, -1e300, 2, NaN], { bytesPer: 8 }));
    assert.deepEqual(Array.from(overflow.values), [Infinity, -Infinity, 2], 'beyond float32: ±Infinity');
    assert.equal(overflow.header.overflowedValues, 2);
    assert.equal(parseTsf(fixture('fornix_arc_mm.tsf')).header.overflowedValues, 0);
  });

  test('an Inf (either sign) ends the data; bytes after it are ignored and counted', () => {
    const t = parseTsf(concatBytes(buildTsf([], [1, NaN, 2, NaN, -Infinity]), new Uint8Array(6)));
    assert.deepEqual(Array.from(t.offsets), [0, 1, 2]);
    assert.equal(t.header.endMarker, 'inf');
    assert.equal(t.header.trailingBytes, 6);
  });

  test('truncated: values after the last NaN at the end of the file, a partial value, a count larger than the data', () => {
    expectLoaderError(() => parseTsf(buildTsf([], [1, NaN, 2, 3])), 'truncated', /1 complete streamlines with 2 value/);
    expectLoaderError(() => parseTsf(buildTsf([], [1, NaN]).subarray(0, -1)), 'truncated', /3 byte\(s\)/);
    expectLoaderError(() => parseTsf(buildTsf(['count: 5'], [1, NaN, 2, NaN])), 'truncated', /count: 5.*2 streamlines/);
    expectLoaderError(() => parseTsf(encoder.encode('mrtrix track scalars\ndatatype: Float32LE\n')), 'truncated', /END/);
    expectLoaderError(() => parseTsf(buildTsf([], [1, NaN]).subarray(0, 10)), 'truncated');
    expectLoaderError(() => parseTsf(buildTsf(['file: . 99999'], [])), 'truncated', /99999/);
  });

  test('corrupt: an unclosed streamline before the Inf, a count below the data, a count that is not a number, no END before binary data', () => {
    expectLoaderError(() => parseTsf(buildTsf([], [1, NaN, 2, Infinity])), 'corrupt', /not closed/);
    expectLoaderError(() => parseTsf(buildTsf(['count: 1'], [1, NaN, 2, NaN])), 'corrupt', /count: 1/);
    expectLoaderError(() => parseTsf(buildTsf(['count: lots'], [1, NaN])), 'corrupt', /count/);
    expectLoaderError(() => parseTsf(concatBytes(encoder.encode('mrtrix track scalars\ndatatype: Float32LE\n'), new Uint8Array([0, 0, 0x80, 0x7f]))), 'corrupt', /END/);
    expectLoaderError(() => parseTsf(buildTsf(['file: . -3'], [])), 'corrupt', /offset/);
  });

  test('bad-magic, unsupported datatypes and files', () => {
    expectLoaderError(() => parseTsf(readShared('tracts/nibabel_simple.tck')), 'bad-magic', /mrtrix track scalars/);
    expectLoaderError(() => parseTsf(encoder.encode('<html>404</html>')), 'bad-magic');
    expectLoaderError(() => parseTsf(buildTsf(['datatype: Int16LE'], [])), 'unsupported', /Int16LE/);
    expectLoaderError(() => parseTsf(buildTsf(['file: values.dat 0'], [])), 'unsupported', /another file/);
    expectLoaderError(() => parseTck(fixture('fornix_arc_mm.tsf')), 'bad-magic');
  });

  test('maxBytes is checked before the values are allocated', () => {
    const bytes = fixture('fornix_arc_mm.tsf');
    expectLoaderError(() => parseTsf(bytes, { maxBytes: 1000 }), 'too-large');
    expectLoaderError(() => parseTsf(gzipSync(bytes), { maxBytes: 20_000 }), 'too-large');
  });
});

describe('parseStreamlineWeights', () => {
  test('fornix_sift2_weights.txt: 300 weights as tcksift2 writes them, paired with fornix.tck', () => {
    const g = golden('fornix_sift2_weights.txt');
    const bytes = fixture('fornix_sift2_weights.txt');
    assert.equal(createHash('sha256').update(bytes).digest('hex'), g.sha256);
    const weights = parseStreamlineWeights(bytes);
    assert.ok(weights instanceof Float32Array);
    assert.deepEqual(Array.from(weights), g.values_float32);
    assert.deepEqual(parseStreamlineWeights(new TextDecoder().decode(bytes)), weights, 'text input');
    checkPerStreamlineCount(weights, parseTck(readShared('tracts/fornix.tck')));
  });

  test('comments, separators (space, tab, comma, semicolon), one value per line, CRLF, gzip, exponents', () => {
    assert.deepEqual(Array.from(parseStreamlineWeights('# command_history: tcksift2 in.tck fod.mif w.txt\n1 2.5\t3,4;5e-1 # trailing\n')), [1, 2.5, 3, 4, 0.5]);
    assert.deepEqual(Array.from(parseStreamlineWeights('\ufeff0.25\r\n\r\n+1E2\r\n-.5\r\n')), [0.25, 100, -0.5]);
    assert.deepEqual(Array.from(parseStreamlineWeights(gzipSync(encoder.encode('7 8\n')))), [7, 8]);
    assert.equal(parseStreamlineWeights('# only comments\n\n').length, 0);
  });

  test('non-numbers, non-finite numbers and tables are corrupt with their line number', () => {
    expectLoaderError(() => parseStreamlineWeights('# c\n1 2 x3 4\n'), 'corrupt', /line 2: "x3" is not a number/);
    expectLoaderError(() => parseStreamlineWeights('1\n2\nnan\n'), 'corrupt', /line 3: "nan"/);
    expectLoaderError(() => parseStreamlineWeights('1 inf\n'), 'corrupt', /line 1: "inf"/);
    expectLoaderError(() => parseStreamlineWeights('1e999\n'), 'corrupt', /not finite/);
    expectLoaderError(() => parseStreamlineWeights('1e39\n'), 'corrupt', /float32 range/);
    expectLoaderError(() => parseStreamlineWeights('0x10\n'), 'corrupt', /line 1/);
    expectLoaderError(() => parseStreamlineWeights('1 2\n3 4\n'), 'corrupt', /line 2 holds 2 value\(s\) after line 1 held 2.*not a table/);
    expectLoaderError(() => parseStreamlineWeights('1\n2 3\n'), 'corrupt', /line 2/);
    expectLoaderError(() => parseStreamlineWeights('1 2 3\n4\n'), 'corrupt', /line 2/);
    expectLoaderError(() => parseStreamlineWeights('1 2', { maxBytes: 2 }), 'too-large');
  });
});

describe('checkPerPointCount / checkPerStreamlineCount', () => {
  const tck = parseTck(readShared('tracts/fornix.tck'));
  const tsf = parseTsf(fixture('fornix_arc_mm.tsf'));

  test('a different streamline count, a different point count in one streamline, different timestamps: mismatch', () => {
    expectLoaderError(() => checkPerPointCount(tsf, selectStreamlines(tck, Uint32Array.from({ length: 299 }, (_, i) => i))), 'mismatch', /300 streamlines but the tractogram has 299/);
    const swapped = selectStreamlines(tck, Uint32Array.from({ length: 300 }, (_, i) => (i === 0 ? 1 : i === 1 ? 0 : i)));
    expectLoaderError(() => checkPerPointCount(tsf, swapped), 'mismatch', /Streamline 0 has \d+ points but the track scalar file gives it \d+ values/);
    const stamped = parseTsf(buildTsf(['timestamp: 1.5'], [1, NaN]));
    const tckStamped = { points: new Float32Array(3), offsets: new Uint32Array([0, 1]), header: { timestamp: '2.5' } };
    expectLoaderError(() => checkPerPointCount(stamped, tckStamped), 'mismatch', /timestamp \(1\.5\) differs/);
    checkPerPointCount(stamped, { ...tckStamped, header: { timestamp: '1.5' } });
    checkPerPointCount(stamped, { ...tckStamped, header: {} });
  });

  test('weights: one per streamline', () => {
    const weights = parseStreamlineWeights(fixture('fornix_sift2_weights.txt'));
    expectLoaderError(() => checkPerStreamlineCount(weights.subarray(1), tck), 'mismatch', /299 values but the tractogram has 300/);
    expectLoaderError(() => checkPerStreamlineCount([], tck), 'mismatch');
    checkPerStreamlineCount([1, 2], { points: new Float32Array(6), offsets: new Uint32Array([0, 1, 2]), header: {} });
  });
});
