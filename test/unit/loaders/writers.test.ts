// writeTck, writeTrk, writeTrx, the zip writer, float32ToFloat16 and selectStreamlines, in Node:
// round trips through our parsers, byte comparisons with files the reference tools wrote
// (nibabel's TRK and TCK, trx-python's TRX members), an independent zip reader (fflate's unzip),
// and the refusals of impossible input. The files are also read by nibabel and trx-python
// themselves in writers-python.test.ts.
import assert from 'node:assert/strict';
import { describe, test } from 'node:test';
import fc from 'fast-check';
import { unzipSync } from 'fflate';
import {
  float16ToFloat32,
  float32ToFloat16,
  parseTck,
  parseTrk,
  parseTrx,
  selectStreamlines,
  writeTck,
  writeTrk,
  writeTrx,
  type Tractogram,
  type TrxTractogram,
} from '../../../src/loaders/index.js';
import { writeZip } from '../../../src/loaders/zip-write.js';
import { readShared } from '../../helpers/shared-data.js';
import { expectLoaderError } from '../../helpers/loader-errors.js';

/** TRK stores voxmm: RAS+ mm comes back within float32 rounding of two transforms. */
const TRK_TOLERANCE_MM = 1e-4;
const IDENTITY = [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1];


function sameBytes(a: Uint8Array, b: Uint8Array, what: string): void {
  assert.equal(a.length, b.length, `${what}: length`);
  const first = a.findIndex((x, i) => x !== b[i]);
  assert.equal(first, -1, `${what}: first differing byte at ${first}`);
}

/** Bit-exact float equality (NaN equals NaN). */
function sameFloats(actual: ArrayLike<number>, expected: ArrayLike<number>, what: string): void {
  assert.equal(actual.length, expected.length, `${what}: length`);
  for (let i = 0; i < expected.length; i++) if (!Object.is(actual[i], expected[i])) assert.fail(`${what}[${i}]: ${actual[i]} instead of ${expected[i]}`);
}

function maxDifference(a: Float32Array, b: Float32Array): number {
  assert.equal(a.length, b.length);
  let d = 0;
  for (let i = 0; i < a.length; i++) d = Math.max(d, Math.abs(a[i]! - b[i]!));
  return d;
}

const tract = (streamlines: number[][][], header: Record<string, unknown> = {}): Tractogram => {
  const offsets = [0];
  for (const s of streamlines) offsets.push(offsets[offsets.length - 1]! + s.length);
  return { points: Float32Array.from(streamlines.flat(2)), offsets: Uint32Array.from(offsets), header };
};

// ------------------------------------------------------------------ TCK

describe('writeTck', () => {
  for (const file of ['tracts/nibabel_simple.tck', 'tracts/nibabel_standard.tck', 'tracts/fornix.tck']) {
    test(`${file}: the data section is byte-identical to the file nibabel wrote, and reads back exactly`, () => {
      const original = readShared(file);
      const parsed = parseTck(original);
      const written = writeTck(parsed);
      const back = parseTck(written);
      sameFloats(back.points, parsed.points, 'points');
      assert.deepEqual(Array.from(back.offsets), Array.from(parsed.offsets));
      sameBytes(written.subarray(back.header.dataOffset as number), original.subarray(parsed.header.dataOffset as number), 'data');
      assert.equal(back.header.count, String(parsed.offsets.length - 1));
      assert.equal(back.header.datatype, 'Float32LE');
    });
  }

  test('the header is MRtrix-shaped: fields, datatype, count, file offset aligned to 4, END, zero padding', () => {
    const bytes = writeTck(tract([[[1, 2, 3], [4, 5, 6]]]), { fields: { step_size: '0.5', command_history: 'tckgen a.mif b.tck\ntckedit b.tck c.tck' } });
    const text = String.fromCharCode(...bytes.subarray(0, 200));
    const offset = Number(/file: \. (\d+)/.exec(text)![1]);
    assert.equal(offset % 4, 0);
    assert.match(text, /^mrtrix tracks\nstep_size: 0\.5\ncommand_history: tckgen a\.mif b\.tck\ncommand_history: tckedit b\.tck c\.tck\ndatatype: Float32LE\ncount: 1\nfile: \. \d+\nEND\n/);
    const end = text.indexOf('\nEND\n') + 5;
    assert.ok(bytes.subarray(end, offset).every((b) => b === 0), 'zero padding up to the data');
    const data = new Float32Array(bytes.slice(offset).buffer);
    sameFloats(data, [1, 2, 3, 4, 5, 6, NaN, NaN, NaN, Infinity, Infinity, Infinity], 'data');
    const back = parseTck(bytes);
    assert.equal(back.header.command_history, 'tckgen a.mif b.tck\ntckedit b.tck c.tck', 'multi-line fields read back joined');
    assert.equal(back.header.step_size, '0.5');
  });

  test('reserved fields are computed, not copied; dataPerPoint is not written; nothing comes from the source header', () => {
    const t = tract([[[1, 1, 1]]], { timestamp: '12345.6', count: '99' });
    t.dataPerPoint = { fa: { components: 1, values: new Float32Array([0.5]) } };
    const back = parseTck(writeTck(t, { fields: { count: '7', datatype: 'Float64BE', file: 'x 0' } }));
    assert.equal(back.header.count, '1');
    assert.equal(back.header.datatype, 'Float32LE');
    assert.equal(back.header.timestamp, undefined);
    assert.deepEqual(Array.from(back.points), [1, 1, 1]);
  });

  test('an empty tractogram is a header and the Inf triplet', () => {
    const back = parseTck(writeTck(tract([])));
    assert.deepEqual(Array.from(back.offsets), [0]);
    assert.equal(back.header.count, '0');
  });

  test('single non-finite coordinates are written as given', () => {
    const t = tract([[[NaN, 1, 2], [3, Infinity, 4]], [[-Infinity, 0, 0]]]);
    const back = parseTck(writeTck(t));
    sameFloats(back.points, t.points, 'points');
    assert.equal(back.header.nonFinitePoints, 3);
  });

  test('refuses what a TCK cannot hold, and bad header fields', () => {
    expectLoaderError(() => writeTck(tract([[[1, 2, 3]], []])), 'unsupported', /streamline 1 has no points/);
    expectLoaderError(() => writeTck(tract([[[NaN, NaN, NaN]]])), 'unsupported', /all-NaN/);
    expectLoaderError(() => writeTck(tract([[[Infinity, -Infinity, Infinity]]])), 'unsupported', /all-infinite/);
    expectLoaderError(() => writeTck(tract([[[1, 2, 3]]]), { fields: { 'a:b': 'x' } }), 'unsupported', /key/);
    expectLoaderError(() => writeTck(tract([[[1, 2, 3]]]), { fields: { 'a\nb': 'x' } }), 'unsupported', /key/);
    expectLoaderError(() => writeTck(tract([[[1, 2, 3]]]), { fields: { a: 'x\ry' } }), 'unsupported', /carriage/);
  });
});

// ------------------------------------------------------------------ TRK

describe('writeTrk', () => {
  // Files nibabel wrote (its test data, and make_synthetic_tracts.py's output): header and records.
  for (const file of ['tracts/nibabel_standard.trk', 'tracts/nibabel_simple.trk', 'tracts/synthetic_10k.trk']) {
    test(`${file}: writeTrk(parseTrk(file)) is byte-identical to the file nibabel wrote`, () => {
      const original = readShared(file);
      sameBytes(writeTrk(parseTrk(original)), original, file);
    });
  }

  test('tracks300.trk (written by TrackVis-era tools): the records are identical, the header differs only in the padding nibabel zeroes', () => {
    const original = readShared('tracts/tracks300.trk');
    const written = writeTrk(parseTrk(original));
    sameBytes(written.subarray(1000), original.subarray(1000), 'records');
    const differing = Array.from({ length: 1000 }, (_, i) => i).filter((i) => written[i] !== original[i]);
    // pad2 (952..955) and image_orientation_patient (956..979): not part of nibabel's header defaults.
    assert.ok(differing.every((i) => i >= 952 && i < 980), `header bytes ${differing.join(', ')}`);
  });

  test('the paper\'s Diffusion Toolkit TRK (LPS, 2 mm, 37 811 streamlines): the grid is kept and the points come back', () => {
    const parsed = parseTrk(readShared('paper/streamline.trk'));
    const back = parseTrk(writeTrk(parsed));
    assert.equal(back.header.voxel_order, parsed.header.voxel_order_used);
    assert.deepEqual(back.header.dim, parsed.header.dim);
    assert.deepEqual(back.header.voxel_size, parsed.header.voxel_size);
    assert.deepEqual(back.header.vox_to_ras_used, parsed.header.vox_to_ras_used);
    assert.deepEqual(Array.from(back.offsets), Array.from(parsed.offsets));
    assert.ok(maxDifference(back.points, parsed.points) <= TRK_TOLERANCE_MM, `${maxDifference(back.points, parsed.points)} mm`);
  });

  test('fornix_scalars.trk: points within 1e-4 mm, scalars and properties exact, names and counts as nibabel encodes them', () => {
    const parsed = parseTrk(readShared('tracts/fornix_scalars.trk'));
    const written = writeTrk(parsed);
    const back = parseTrk(written);
    assert.ok(maxDifference(back.points, parsed.points) <= TRK_TOLERANCE_MM);
    assert.deepEqual(Array.from(back.offsets), Array.from(parsed.offsets));
    assert.deepEqual(back.header.scalar_name, ['dist_mm', 'rgb\u00003']);
    assert.deepEqual(back.header.property_name, ['length_mm', 'n_points']);
    assert.equal(back.header.n_scalars, 4);
    assert.equal(back.header.n_properties, 2);
    for (const name of ['dist_mm', 'rgb']) sameFloats(back.dataPerPoint![name]!.values, parsed.dataPerPoint![name]!.values, name);
    for (const name of ['length_mm', 'n_points']) sameFloats(back.dataPerStreamline![name]!.values, parsed.dataPerStreamline![name]!.values, name);
  });

  test('a reference volume: vox_to_ras, dim, voxel_size and voxel_order come from it, and the points come back', () => {
    const fornix = parseTrk(readShared('tracts/tracks300.trk'));
    // small_64D.nii's grid: oblique, axis-permuted (P, L, S), 2 mm.
    const affine = [0, -2, 0, 20, -1.939743995666504, 0, -0.487230509519577, 25.170543670654297, -0.48723000288009644, 0, 1.9397438764572144, 12.320494651794434, 0, 0, 0, 1];
    const back = parseTrk(writeTrk(fornix, { affine, dims: [10, 10, 10, 65] }));
    assert.equal(back.header.voxel_order, 'PLS');
    assert.deepEqual(back.header.dim, [10, 10, 10]);
    assert.deepEqual((back.header.voxel_size as number[]).map((v) => +v.toFixed(5)), [2, 2, 2]);
    assert.deepEqual((back.header.vox_to_ras as number[][]).flat(), affine.map(Math.fround));
    assert.ok(maxDifference(back.points, fornix.points) <= TRK_TOLERANCE_MM, `${maxDifference(back.points, fornix.points)} mm`);
  });

  test('a voxel order that disagrees with the affine flips the stored voxmm across the grid (and parseTrk undoes it)', () => {
    const t = tract([[[0, 0, 0], [10, 20, 30]]]);
    const ras = writeTrk(t, { dims: [50, 60, 70], voxelOrder: 'RAS' });
    const lps = writeTrk(t, { dims: [50, 60, 70], voxelOrder: 'LPS' });
    const stored = (bytes: Uint8Array) => Array.from(new Float32Array(bytes.slice(1004, 1004 + 24).buffer));
    // RAS on identity: voxmm = ras + 0.5. LPS: x and y mirrored across the grid (50, 60 voxels of 1 mm).
    assert.deepEqual(stored(ras), [0.5, 0.5, 0.5, 10.5, 20.5, 30.5]);
    assert.deepEqual(stored(lps), [49.5, 59.5, 0.5, 39.5, 39.5, 30.5]);
    sameFloats(parseTrk(lps).points, t.points, 'LPS points back');
  });

  test('no reference: nibabel defaults (identity, dims 1, voxel size 1, RAS)', () => {
    const back = parseTrk(writeTrk(tract([[[1.5, -2, 3]]])));
    assert.deepEqual(back.header.dim, [1, 1, 1]);
    assert.deepEqual(back.header.voxel_size, [1, 1, 1]);
    assert.equal(back.header.voxel_order, 'RAS');
    assert.deepEqual((back.header.vox_to_ras as number[][]).flat(), IDENTITY);
    assert.equal(back.header.version, 2);
    sameFloats(back.points, [1.5, -2, 3], 'points');
  });

  test('an empty tractogram: n_count 0, no names', () => {
    const t = tract([]);
    t.dataPerPoint = { fa: { components: 1, values: new Float32Array(0) } };
    const back = parseTrk(writeTrk(t));
    assert.equal(back.header.n_count, 0);
    assert.equal(back.header.n_scalars, 0);
    assert.deepEqual(Array.from(back.offsets), [0]);
  });

  test('refuses what TRK cannot hold', () => {
    const t = tract([[[1, 2, 3]]]);
    const many = Object.fromEntries(Array.from({ length: 11 }, (_, k) => [`s${k}`, { components: 1, values: new Float32Array(1) }]));
    expectLoaderError(() => writeTrk({ ...t, dataPerPoint: many }), 'unsupported', /at most 10 named per-point scalars/);
    expectLoaderError(() => writeTrk({ ...t, dataPerStreamline: many }), 'unsupported', /at most 10 named per-streamline properties/);
    expectLoaderError(() => writeTrk({ ...t, dataPerPoint: { a_name_of_21_letters_: { components: 1, values: new Float32Array(1) } } }), 'unsupported', /too long/);
    expectLoaderError(() => writeTrk({ ...t, dataPerPoint: { nineteen_letters_xy: { components: 3, values: new Float32Array(3) } } }), 'unsupported', /at most 18 characters/);
    expectLoaderError(() => writeTrk({ ...t, dataPerPoint: { 'größe→': { components: 1, values: new Float32Array(1) } } }), 'unsupported', /latin-1/);
    expectLoaderError(() => writeTrk(t, { dims: [40000, 1, 1] }), 'unsupported', /int16/);
    expectLoaderError(() => writeTrk(t, { affine: [1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1] }), 'corrupt', /degenerate/);
    expectLoaderError(() => writeTrk(t, { affine: [NaN, ...IDENTITY.slice(1)] }), 'corrupt', /finite/);
    expectLoaderError(() => writeTrk(t, { voxelOrder: 'XYZ' }), 'corrupt', /voxel order/);
    expectLoaderError(() => writeTrk(t, { voxelOrder: 'LLS' }), 'corrupt', /orientation/);
    expectLoaderError(() => writeTrk(t, { voxelSize: [1, 0, 1] }), 'corrupt', /voxel size/);
  });
});

// ------------------------------------------------------------------ TRX

describe('writeTrx', () => {
  for (const file of ['tracts/fornix.trx', 'tracts/fornix_f16.trx', 'tracts/synthetic_10k.trx']) {
    test(`${file}: every array member is byte-identical to the one trx-python wrote, header.json equal as JSON`, () => {
      const original = readShared(file);
      const parsed = parseTrx(original);
      const written = writeTrx(parsed, { positions: parsed.header.positions_dtype as 'float32' | 'float16' });
      const theirs = unzipSync(original);
      const ours = unzipSync(written);
      assert.deepEqual(Object.keys(ours).sort(), Object.keys(theirs).sort());
      for (const [name, data] of Object.entries(theirs)) {
        // Equal as JSON values (trx-python writes -0.0 where the affine has a negative zero; JSON.stringify writes 0).
        const json = (bytes: Uint8Array) => JSON.stringify(JSON.parse(new TextDecoder().decode(bytes)));
        if (name === 'header.json') assert.equal(json(ours[name]!), json(data));
        else sameBytes(ours[name]!, data, name);
      }
    });
  }

  test('round trip through parseTrx: points, offsets, dps, dpv (float16, uint8), groups, dpg, compression, grid', () => {
    const t = tract([[[1, 2, 3], [4, 5, 6]], [[7, 8, 9]], [[10, 11, 12], [13, 14, 15], [16, 17, 18]]]);
    const options = {
      dps: { length: { components: 1, values: new Float32Array([1.5, 0, 2.25]) }, flags: { components: 2, values: new Uint8Array([0, 1, 2, 3, 250, 255]) } },
      dpv: { arc: { components: 1, values: new Float32Array([0, 0.1, 0, 0, 1.1, 2.2]), dtype: 'float16' }, mask: { components: 1, values: [1, 0, 1, 1, 0, 0], dtype: 'bool' } },
      groups: { a: new Uint32Array([0, 2]), b: [1] },
      dpg: { a: { colour: { components: 3, values: new Float32Array([1, 0.5, 0]) } } },
      affine: [2, 0, 0, -90, 0, 2, 0, -126, 0, 0, 2, -72, 0, 0, 0, 1],
      dims: [91, 109, 91],
    };
    for (const compression of ['stored', 'deflate'] as const) {
      const bytes = writeTrx(t, { ...options, compression });
      const back = parseTrx(bytes);
      sameFloats(back.points, t.points, 'points');
      assert.deepEqual(Array.from(back.offsets), [0, 2, 3, 6]);
      assert.equal(back.header.offsets_stored, 4, 'NB_STREAMLINES + 1 offsets');
      assert.deepEqual(back.header.DIMENSIONS, [91, 109, 91]);
      assert.deepEqual((back.header.VOXEL_TO_RASMM as number[][]).flat(), options.affine);
      sameFloats(back.dps.length!.values, [1.5, 0, 2.25], 'dps length');
      assert.equal(back.dps.flags!.dtype, 'uint8');
      assert.equal(back.dps.flags!.components, 2);
      sameFloats(back.dps.flags!.values, [0, 1, 2, 3, 250, 255], 'dps flags');
      assert.equal(back.dpv.arc!.dtype, 'float16');
      sameFloats(back.dpv.arc!.values, [0, 0.1, 0, 0, 1.1, 2.2].map((v) => float16ToFloat32(float32ToFloat16(v))), 'dpv arc');
      assert.equal(back.dpv.mask!.dtype, 'bool');
      sameFloats(back.dpv.mask!.values, [1, 0, 1, 1, 0, 0], 'dpv mask');
      assert.deepEqual(Array.from(back.groups.a!), [0, 2]);
      assert.deepEqual(Array.from(back.groups.b!), [1]);
      sameFloats(back.dpg.a!.colour!.values, [1, 0.5, 0], 'dpg');
      const methods = (back.header.zip as { name: string; compress_type: number }[]).map((e) => e.compress_type);
      assert.ok(methods.every((m) => m === (compression === 'deflate' ? 8 : 0)), `methods ${methods}`);
      assert.deepEqual(
        (back.header.zip as { name: string }[]).map((e) => e.name),
        ['header.json', 'offsets.uint32', 'positions.3.float32', 'dps/flags.2.uint8', 'dps/length.float32', 'dpv/arc.float16', 'dpv/mask.bit', 'groups/a.uint32', 'groups/b.uint32', 'dpg/a/colour.3.float32'],
      );
    }
  });

  test('float16 positions are numpy-style rounding of the float32 points', () => {
    const fornix = parseTrk(readShared('tracts/tracks300.trk'));
    const back = parseTrx(writeTrx(fornix, { positions: 'float16' }));
    assert.equal(back.header.positions_dtype, 'float16');
    sameFloats(back.points, Array.from(fornix.points, (v) => float16ToFloat32(float32ToFloat16(v))), 'points');
    // The shared fornix_f16.trx was written by trx-python from the same points: the same halves.
    sameFloats(back.points, parseTrx(readShared('tracts/fornix_f16.trx')).points, 'against trx-python');
  });

  test('a parsed TRK keeps its grid (vox_to_ras, dim); a plain tractogram gets identity and 1 1 1', () => {
    const synthetic = parseTrk(readShared('tracts/nibabel_standard.trk'));
    const back = parseTrx(writeTrx(synthetic));
    assert.deepEqual(back.header.DIMENSIONS, synthetic.header.dim);
    assert.deepEqual(back.header.VOXEL_TO_RASMM, synthetic.header.vox_to_ras_used);
    const plain = parseTrx(writeTrx(tract([[[1, 2, 3]]])));
    assert.deepEqual(plain.header.DIMENSIONS, [1, 1, 1]);
    assert.deepEqual((plain.header.VOXEL_TO_RASMM as number[][]).flat(), IDENTITY);
  });

  test('an empty tractogram has only header.json (as trx-python writes it)', () => {
    const bytes = writeTrx(tract([]));
    assert.deepEqual(Object.keys(unzipSync(bytes)), ['header.json']);
    const back = parseTrx(bytes);
    assert.deepEqual(Array.from(back.offsets), [0]);
  });

  test('refuses impossible arrays and names', () => {
    const t = tract([[[1, 2, 3], [4, 5, 6]], [[7, 8, 9]]]);
    expectLoaderError(() => writeTrx(t, { dps: { x: { components: 1, values: new Float32Array(3) } } }), 'mismatch', /needs 2/);
    expectLoaderError(() => writeTrx(t, { dpv: { x: { components: 2, values: new Float32Array(3) } } }), 'mismatch', /needs 6/);
    expectLoaderError(() => writeTrx(t, { dps: { 'a.b': { components: 1, values: new Float32Array(2) } } }), 'unsupported', /member name/);
    expectLoaderError(() => writeTrx(t, { dps: { 'a/b': { components: 1, values: new Float32Array(2) } } }), 'unsupported', /member name/);
    expectLoaderError(() => writeTrx(t, { dps: { x: { components: 1, values: [1, 300], dtype: 'uint8' } } }), 'corrupt', /uint8 cannot hold/);
    expectLoaderError(() => writeTrx(t, { dps: { x: { components: 1, values: [1, 0.5], dtype: 'int16' } } }), 'corrupt', /int16 cannot hold/);
    expectLoaderError(() => writeTrx(t, { dpv: { x: { components: 1, values: [1, 2, 0], dtype: 'bool' } } }), 'corrupt', /bool/);
    expectLoaderError(() => writeTrx(t, { dps: { x: { components: 1, values: [1, 2], dtype: 'complex64' } } }), 'unsupported', /dtype/);
    expectLoaderError(() => writeTrx(t, { groups: { g: [0, 2] } }), 'mismatch', /streamline 2/);
    expectLoaderError(() => writeTrx(t, { groups: { g: [0] }, dpg: { h: { x: { components: 1, values: [1] } } } }), 'mismatch', /no such group/);
    expectLoaderError(() => writeTrx(t, { affine: [1, 2, 3] }), 'corrupt', /affine/);
    expectLoaderError(() => writeTrx(t, { dims: [-1, 1, 1] }), 'corrupt', /grid size/);
    expectLoaderError(() => writeTrx(t, { dims: [1.5, 1, 1] }), 'corrupt', /grid size/);
  });
});

// ------------------------------------------------------------------ input checks shared by every writer

describe('writers check the tractogram they are given', () => {
  const writers = { writeTck, writeTrk, writeTrx } as const;
  for (const [name, write] of Object.entries(writers)) {
    test(`${name}: bad offsets and array lengths`, () => {
      const points = new Float32Array([1, 2, 3, 4, 5, 6]);
      expectLoaderError(() => write({ points, offsets: new Uint32Array([1, 2]), header: {} }), 'corrupt', /start with 0/);
      expectLoaderError(() => write({ points, offsets: new Uint32Array([0, 2, 1, 2]), header: {} }), 'corrupt', /never decrease/);
      expectLoaderError(() => write({ points, offsets: new Uint32Array([0, 3]), header: {} }), 'mismatch', /last offset is 3/);
      expectLoaderError(() => write({ points: new Float32Array(4), offsets: new Uint32Array([0, 1]), header: {} }), 'corrupt', /triplets/);
      expectLoaderError(() => write({ points, offsets: new Uint32Array([0, 2]), header: {}, dataPerPoint: { a: { components: 1, values: new Float32Array(3) } } }), 'mismatch');
      expectLoaderError(() => write({ points, offsets: [0, 2] as unknown as Uint32Array, header: {} }), 'corrupt', /Uint32Array/);
    });
  }
});

// ------------------------------------------------------------------ the zip writer

describe('writeZip', () => {
  test('stored and deflate archives read by fflate (an independent zip reader) and by our reader', () => {
    const members = [
      { name: 'header.json', data: new TextEncoder().encode('{"a": 1}') },
      { name: 'dps/ünïcode.float32', data: new Uint8Array(new Float32Array([1, 2, 3]).buffer) },
      { name: 'empty.bin', data: new Uint8Array(0) },
      { name: 'zeros.bin', data: new Uint8Array(100_000) },
    ];
    for (const compression of ['stored', 'deflate'] as const) {
      const zip = writeZip(members, compression, 'TEST');
      const back = unzipSync(zip);
      assert.deepEqual(Object.keys(back), members.map((m) => m.name));
      for (const m of members) sameBytes(back[m.name]!, m.data, m.name);
      if (compression === 'deflate') assert.ok(zip.length < 10_000, `deflated size ${zip.length}`);
      else assert.ok(zip.length > 100_000);
      // UTF-8 flag on the non-ASCII name, the fixed 1980-01-01 date on every member.
      const view = new DataView(zip.buffer);
      assert.equal(view.getUint16(6, true), 0);
      assert.equal(view.getUint16(12, true), 0x21);
    }
    assert.deepEqual(writeZip(members, 'deflate', 'TEST'), writeZip(members, 'deflate', 'TEST'), 'deterministic');
  });
});

// ------------------------------------------------------------------ float16

describe('float32ToFloat16', () => {
  test('every float16 value converts back to its own bits (NaNs to a NaN)', () => {
    for (let h = 0; h < 0x10000; h++) {
      const value = float16ToFloat32(h);
      const bits = float32ToFloat16(value);
      if (Number.isNaN(value)) assert.ok(Number.isNaN(float16ToFloat32(bits)), `NaN ${h.toString(16)}`);
      else if (bits !== h) assert.fail(`${h.toString(16)} (${value}) -> ${bits.toString(16)}`);
    }
  });

  test('rounds to nearest, ties to even, overflows to infinity and underflows through the subnormals', () => {
    const f = (v: number) => float16ToFloat32(float32ToFloat16(v));
    assert.equal(f(1 + 2 ** -11), 1, 'tie to even (down)');
    assert.equal(f(1 + 3 * 2 ** -11), 1 + 2 ** -9, 'tie to even (up)');
    assert.equal(f(1 + 2 ** -11 + 2 ** -20), 1 + 2 ** -10, 'above the tie');
    assert.equal(f(65504), 65504);
    assert.equal(f(65519), 65504);
    assert.equal(f(65520), Infinity, 'the first value that rounds past the largest half');
    assert.equal(f(-1e6), -Infinity);
    assert.equal(f(2 ** -24), 2 ** -24, 'smallest subnormal');
    assert.equal(f(2 ** -25), 0, 'half the smallest subnormal: tie to even, zero');
    assert.equal(f(1.5 * 2 ** -25), 2 ** -24);
    assert.equal(f(2 ** -14 - 2 ** -25), 2 ** -14, 'rounds up into the normals');
    assert.ok(Object.is(f(-0), -0));
  });
});

// ------------------------------------------------------------------ selectStreamlines

describe('selectStreamlines', () => {
  test('keeps the chosen streamlines in the given order with their per-point and per-streamline rows', () => {
    const t = parseTrk(readShared('tracts/fornix_scalars.trk'));
    const indices = new Uint32Array([299, 0, 150, 0]);
    const s = selectStreamlines(t, indices);
    assert.equal(s.offsets.length, 5);
    for (let k = 0; k < indices.length; k++) {
      const from = t.offsets[indices[k]!]!;
      const to = t.offsets[indices[k]! + 1]!;
      assert.equal(s.offsets[k + 1]! - s.offsets[k]!, to - from);
      sameFloats(s.points.subarray(3 * s.offsets[k]!, 3 * s.offsets[k + 1]!), t.points.subarray(3 * from, 3 * to), `points of ${k}`);
      sameFloats(s.dataPerPoint!.rgb!.values.subarray(3 * s.offsets[k]!, 3 * s.offsets[k + 1]!), t.dataPerPoint!.rgb!.values.subarray(3 * from, 3 * to), `rgb of ${k}`);
      assert.equal(s.dataPerStreamline!.length_mm!.values[k], t.dataPerStreamline!.length_mm!.values[indices[k]!]);
    }
    assert.equal(s.header.nb_streamlines, 4);
    assert.deepEqual(s.header.selectedFrom, { streamlines: 300, points: t.points.length / 3 });
    assert.equal(t.offsets.length, 301, 'the source is untouched');
  });

  test('a TRX tractogram keeps dps / dpv rows, groups renumbered, dpg as is', () => {
    const t = parseTrx(readShared('tracts/synthetic_10k.trx'));
    const indices = Uint32Array.from([3, 1, 2, 9999, 1]);
    const s = selectStreamlines(t, indices) as TrxTractogram;
    const inGroup = (name: string, i: number) => t.groups[name]!.includes(i);
    for (const name of Object.keys(t.groups)) {
      assert.deepEqual(Array.from(s.groups[name]!), [...indices.keys()].filter((k) => inGroup(name, indices[k]!)), name);
    }
    assert.equal(s.dps.length_mm!.dtype, 'float32');
    assert.equal(s.dpv.arc_mm!.dtype, 'float16');
    assert.equal(s.dataPerPoint, s.dpv);
    assert.equal(s.dpv.arc_mm!.values.length, s.points.length / 3);
    assert.deepEqual(s.dpg, t.dpg);
    assert.equal(s.header.NB_STREAMLINES, 5);
    assert.equal(s.header.NB_VERTICES, s.points.length / 3);
    // The selection writes and reads back.
    const back = parseTrx(writeTrx(s));
    sameFloats(back.points, s.points, 'points');
    assert.deepEqual(Object.keys(back.groups).sort(), Object.keys(t.groups).sort());
  });

  test('an empty selection, and indices that are not streamlines', () => {
    const t = tract([[[1, 2, 3]], [[4, 5, 6]]]);
    const none = selectStreamlines(t, []);
    assert.deepEqual(Array.from(none.offsets), [0]);
    assert.equal(none.points.length, 0);
    expectLoaderError(() => selectStreamlines(t, [2]), 'mismatch', /index 0 is 2/);
    expectLoaderError(() => selectStreamlines(t, [0.5]), 'mismatch');
    expectLoaderError(() => selectStreamlines(t, [-1]), 'mismatch');
  });
});

// ------------------------------------------------------------------ properties over random tractograms

describe('random tractograms round trip through every writer (fast-check)', () => {
  const SEED = 20240611;
  const RUNS = 150;
  const coordinate = fc.float({ min: -250, max: 250, noNaN: true, noDefaultInfinity: true });
  const tractogramArb = fc
    .record({
      streamlines: fc.array(fc.array(fc.tuple(coordinate, coordinate, coordinate), { minLength: 1, maxLength: 6 }), { maxLength: 8 }),
      pointComponents: fc.integer({ min: 0, max: 3 }),
      streamlineComponents: fc.integer({ min: 0, max: 2 }),
      seed: fc.integer(),
    })
    .map(({ streamlines, pointComponents, streamlineComponents, seed }) => {
      const t = tract(streamlines.map((s) => s.map((p) => [...p])));
      const n = streamlines.length;
      const points = t.points.length / 3;
      const values = (count: number, salt: number) => Float32Array.from({ length: count }, (_, i) => Math.fround(Math.sin(seed + salt + i) * 100));
      if (pointComponents > 0) t.dataPerPoint = { fa: { components: pointComponents, values: values(points * pointComponents, 1) } };
      if (streamlineComponents > 0) t.dataPerStreamline = { w: { components: streamlineComponents, values: values(n * streamlineComponents, 2) } };
      return t;
    });
  const GRIDS: { affine: number[]; dims: number[]; voxelOrder?: string }[] = [
    { affine: IDENTITY, dims: [1, 1, 1] },
    { affine: [1.5, 0, 0, -90, 0, 2, 0, -126, 0, 0, 3, -72, 0, 0, 0, 1], dims: [121, 145, 121] },
    { affine: [-2, 0, 0, 90, 0, 2, 0, -126, 0, 0, 2, -72, 0, 0, 0, 1], dims: [91, 109, 91] },
    { affine: [0, -2, 0, 20, -1.939743995666504, 0, -0.487230509519577, 25.170543670654297, -0.48723000288009644, 0, 1.9397438764572144, 12.320494651794434, 0, 0, 0, 1], dims: [10, 10, 10] },
    { affine: IDENTITY, dims: [50, 60, 70], voxelOrder: 'LPS' },
    { affine: [0, 0, 1, -5, 1, 0, 0, -6, 0, 1, 0, -7, 0, 0, 0, 1], dims: [30, 20, 10], voxelOrder: 'PIL' },
  ];

  test('writeTck and writeTrx: exact; writeTrk: within 1e-4 mm on any grid, arrays exact', () => {
    fc.assert(
      fc.property(tractogramArb, fc.nat({ max: GRIDS.length - 1 }), (t, g) => {
        const tck = parseTck(writeTck(t));
        sameFloats(tck.points, t.points, 'tck points');
        assert.deepEqual(Array.from(tck.offsets), Array.from(t.offsets));
        for (const compression of ['stored', 'deflate'] as const) {
          const trx = parseTrx(writeTrx(t, { compression, affine: GRIDS[g]!.affine, dims: GRIDS[g]!.dims }));
          sameFloats(trx.points, t.points, 'trx points');
          assert.deepEqual(Array.from(trx.offsets), Array.from(t.offsets));
          if (t.dataPerPoint) sameFloats(trx.dpv.fa!.values, t.dataPerPoint.fa!.values, 'trx dpv');
          if (t.dataPerStreamline) sameFloats(trx.dps.w!.values, t.dataPerStreamline.w!.values, 'trx dps');
        }
        const trk = parseTrk(writeTrk(t, GRIDS[g]!));
        assert.deepEqual(Array.from(trk.offsets), Array.from(t.offsets));
        assert.ok(maxDifference(trk.points, t.points) <= TRK_TOLERANCE_MM, `grid ${g}: ${maxDifference(trk.points, t.points)} mm`);
        // An empty TRK has no scalar or property names (as nibabel writes it), so nothing to compare.
        const some = t.offsets.length > 1;
        if (t.dataPerPoint && some) sameFloats(trk.dataPerPoint!.fa!.values, t.dataPerPoint.fa!.values, 'trk scalars');
        if (t.dataPerStreamline && some) sameFloats(trk.dataPerStreamline!.w!.values, t.dataPerStreamline.w!.values, 'trk properties');
      }),
      { seed: SEED, numRuns: RUNS },
    );
  });

  test('selectStreamlines then write equals writing the streamlines picked by hand', () => {
    fc.assert(
      fc.property(tractogramArb, fc.array(fc.nat(), { maxLength: 10 }), (t, picks) => {
        const n = t.offsets.length - 1;
        if (n === 0) return;
        const indices = Uint32Array.from(picks, (p) => p % n);
        const byHand = tract(Array.from(indices, (s) => Array.from({ length: t.offsets[s + 1]! - t.offsets[s]! }, (_, k) => Array.from(t.points.subarray(3 * (t.offsets[s]! + k), 3 * (t.offsets[s]! + k) + 3)))));
        const selected = selectStreamlines({ ...t, dataPerPoint: undefined, dataPerStreamline: undefined }, indices);
        assert.deepEqual(writeTck(selected), writeTck(byHand));
      }),
      { seed: SEED, numRuns: RUNS },
    );
  });
});
