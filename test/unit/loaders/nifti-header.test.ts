// readNiftiHeader and the affine helpers on their own (parseNifti's tests check them only through
// the volume): every NIfTI reference file's header fields and its qform / sform matrices against
// nibabel's values in its golden JSON, and nibabel's rules for the fallback affine and bad codes.
import assert from 'node:assert/strict';
import { describe, test } from 'node:test';
import { gunzipSync } from 'fflate';
import { chooseNiftiAffine, effectiveXformCode, fallbackAffine, fixedPixdim, qformAffine, sformAffine } from '../../../src/loaders/nifti-affine.js';
import { readNiftiHeader } from '../../../src/loaders/nifti-header.js';
import { niftiDeclaredSize } from '../../../src/loaders/nifti.js';
import { expectLoaderError } from '../../helpers/loader-errors.js';
import { readGolden, readShared } from '../../helpers/shared-data.js';

const FILES = [
  'volumes/mni_icbm152_t1_tal_nlin_sym_09a_converted.nii.gz',
  'volumes/mni152_t1_1mm_int16.nii.gz',
  'volumes/mni152_t1_2mm_float32.nii',
  'volumes/mni152_brain_mask_2mm.nii.gz',
  'volumes/image_10426.nii.gz',
  'volumes/small_64D.nii',
  'paper/orig_T1_256.nii.gz',
];

const raw = (file: string) => {
  const bytes = readShared(file);
  return bytes[0] === 0x1f && bytes[1] === 0x8b ? gunzipSync(bytes) : bytes;
};

/** Row-major 16 numbers from nibabel's 4x4 rows. */
const flat = (rows: number[][]) => rows.flat();

function closeMatrix(actual: number[], expected: number[], what: string): void {
  for (let i = 0; i < 16; i++) {
    const tolerance = 1e-5 * Math.max(1, Math.abs(expected[i]!));
    assert.ok(Math.abs(actual[i]! - expected[i]!) <= tolerance, `${what}[${i}]: ${actual[i]} vs nibabel ${expected[i]}`);
  }
}

describe('readNiftiHeader against nibabel', () => {
  for (const file of FILES) {
    test(file, () => {
      const golden = readGolden(file);
      const header = readNiftiHeader(raw(file));
      const g = golden.header;
      for (const key of ['sizeof_hdr', 'magic', 'endianness', 'datatype', 'bitpix', 'qform_code', 'sform_code', 'vox_offset', 'xyzt_units', 'intent_code'] as const) {
        assert.equal(header[key as keyof typeof header], g[key], key);
      }
      assert.deepEqual(header.dim, g.dim, 'dim');
      for (const [i, p] of (g.pixdim as number[]).entries()) assert.ok(Math.abs(header.pixdim[i]! - p) <= 1e-6 * Math.max(1, Math.abs(p)), `pixdim[${i}]`);
      for (const key of ['srow_x', 'srow_y', 'srow_z'] as const) assert.deepEqual(header[key].map(Math.fround), (g[key] as number[]).map(Math.fround), key);
      if (golden.qform_affine) closeMatrix(qformAffine(header), flat(golden.qform_affine), 'qform');
      if (golden.sform_affine) closeMatrix(sformAffine(header), flat(golden.sform_affine), 'sform');
      const chosen = chooseNiftiAffine(header, golden.shape);
      assert.equal(chosen.source, golden.affine_source);
      closeMatrix(chosen.affine, flat(golden.affine), 'the chosen affine');
      // The gzip guard reads the same header: what it declares is the file's length exactly.
      const declared = niftiDeclaredSize(raw(file).subarray(0, header.sizeof_hdr));
      assert.ok(declared && 'bytes' in declared, 'a bound');
      assert.equal(declared.bytes, raw(file).length, 'declared = vox_offset + voxels = the file');
    });
  }
});

describe('nibabel\'s affine rules', () => {
  test('the fallback puts the centre voxel at 0 mm, x flipped, scaled by the zooms', () => {
    const shape = [10, 20, 7];
    const zooms = [2, 3, 4];
    const m = fallbackAffine(shape, zooms);
    const apply = (i: number, j: number, k: number) => [0, 1, 2].map((r) => m[4 * r]! * i + m[4 * r + 1]! * j + m[4 * r + 2]! * k + m[4 * r + 3]!);
    assert.deepEqual(apply((shape[0]! - 1) / 2, (shape[1]! - 1) / 2, (shape[2]! - 1) / 2).map((v) => Math.abs(v) < 1e-12 ? 0 : v), [0, 0, 0]);
    assert.deepEqual([m[0], m[5], m[10]], [-2, 3, 4]);
    assert.deepEqual(m.slice(12), [0, 0, 0, 1]);
  });

  test('codes nibabel does not know count as 0; zero and negative pixdim are fixed as nibabel does', () => {
    assert.deepEqual([-1, 0, 1, 5, 6, 2.5].map(effectiveXformCode), [0, 0, 1, 5, 0, 0]);
    assert.deepEqual(fixedPixdim([-1, 0, -2, 3, 0, -7]), [-1, 1, 2, 3, 0, -7]);
  });

  test('with both codes 0 the fallback is chosen; with only the qform, the qform', () => {
    const file = raw('volumes/small_64D.nii');
    const header = readNiftiHeader(file);
    const shape = [10, 10, 10, 65];
    assert.equal(chooseNiftiAffine({ ...header, sform_code: 0, qform_code: 0 }, shape).source, 'fallback');
    const qOnly = chooseNiftiAffine({ ...header, sform_code: 0 }, shape);
    assert.equal(qOnly.source, 'qform');
    closeMatrix(qOnly.affine, flat(readGolden('volumes/small_64D.nii').qform_affine), 'qform');
  });

  test('a header too short, or with neither size in sizeof_hdr, is refused', () => {
    expectLoaderError(() => readNiftiHeader(new Uint8Array(0)), 'truncated', /empty/);
    expectLoaderError(() => readNiftiHeader(raw('volumes/small_64D.nii').subarray(0, 200)), 'truncated', /348-byte NIfTI-1 header/);
    expectLoaderError(() => readNiftiHeader(new Uint8Array(400)), 'bad-magic', /sizeof_hdr/);
  });
});
