// Colour and label volumes: RGB24 NIfTI (datatype 'rgb24', 3 components), an int16 label volume
// with NIFTI_INTENT_LABEL, FreeSurfer colour tables (parseFreeSurferLut, findLabel,
// labelColourTexture), and a real z-map with negative and positive values. The fixtures and their
// golden JSON come from test/fixtures/colour/make_colour_fixtures.py (nibabel 5.5.0).
import assert from 'node:assert/strict';
import { createHash } from 'node:crypto';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { describe, test } from 'node:test';
import { gzipSync } from 'fflate';
import {
  MAX_LABEL,
  findLabel,
  labelColourTexture,
  parseFreeSurferLut,
  parseNifti,
  parseVolume,
} from '../../../src/loaders/index.js';
import { REPO_ROOT, readGolden, readShared } from '../../helpers/shared-data.js';
import { expectLoaderError } from '../../helpers/loader-errors.js';

const COLOUR = join(REPO_ROOT, 'test', 'fixtures', 'colour');
const fixture = (name: string) => new Uint8Array(readFileSync(join(COLOUR, name)));
const golden = (name: string) => JSON.parse(readFileSync(join(COLOUR, `${name}.golden.json`), 'utf8'));


/** Index of voxel (i, j, k) in a volume's data, i fastest (what the goldens call file order). */
const voxel = (dims: number[], [i, j, k]: number[]) => i! + dims[0]! * (j! + dims[1]! * k!);

describe('RGB24 NIfTI (datatype 128)', () => {
  for (const name of ['colour_fa_rgb24.nii.gz', 'colour_fa_rgb24_be.nii']) {
    test(`${name}: as nibabel reads it`, () => {
      const bytes = fixture(name);
      const g = golden(name);
      assert.equal(createHash('sha256').update(bytes).digest('hex'), g.sha256);
      const v = parseNifti(bytes);
      assert.equal(v.datatype, 'rgb24');
      assert.equal(v.components, 3);
      assert.ok(v.data instanceof Uint8Array);
      assert.deepEqual(v.dims, g.shape);
      assert.equal(v.data.length, 3 * g.shape.reduce((a: number, b: number) => a * b, 1));
      assert.deepEqual(v.affine, (g.affine as number[][]).flat());
      assert.deepEqual(v.voxelSize, g.header.pixdim.slice(1, 4));
      assert.deepEqual([v.slope, v.inter], [1, 0], 'colours are not scaled');
      assert.equal(v.header.endianness, g.header.endianness);
      assert.equal(v.header.dataOffset, g.data_offset);
      assert.equal(v.header.datatype, 128);
      assert.equal(v.header.bitpix, 24);
      for (const [c, channel] of ['R', 'G', 'B'].entries()) {
        let sum = 0;
        let min = 255;
        let max = 0;
        for (let p = c; p < v.data.length; p += 3) {
          const value = v.data[p]!;
          sum += value;
          min = Math.min(min, value);
          max = Math.max(max, value);
        }
        assert.deepEqual({ sum, min, max }, g.channels[channel], channel);
      }
      for (const sample of g.voxel_samples) {
        const at = 3 * voxel(v.dims, sample.index);
        assert.deepEqual(Array.from(v.data.subarray(at, at + 3)), sample.rgb, `voxel ${sample.index}`);
      }
      assert.deepEqual(Array.from(v.data.subarray(0, 12)), g.first_voxels_file_order_rgb);
    });
  }

  test('the big-endian file gives the same bytes: RGB bytes are never swapped', () => {
    const little = parseNifti(fixture('colour_fa_rgb24.nii.gz'));
    const big = parseNifti(fixture('colour_fa_rgb24_be.nii'));
    assert.deepEqual(big.data, little.data);
    assert.equal(big.header.endianness, 'big');
  });

  test('parseVolume sniffs it; maxBytes counts 3 bytes per voxel; a cut file is truncated; bitpix must be 24', () => {
    const bytes = fixture('colour_fa_rgb24_be.nii');
    assert.equal(parseVolume(bytes).datatype, 'rgb24');
    const voxels = 16 * 16 * 8;
    assert.equal(parseNifti(bytes, { maxBytes: 3 * voxels }).data.length, 3 * voxels);
    expectLoaderError(() => parseNifti(bytes, { maxBytes: 3 * voxels - 1 }), 'too-large');
    expectLoaderError(() => parseNifti(bytes.subarray(0, bytes.length - 1)), 'truncated', /rgb24/);
    const wrongBits = bytes.slice();
    new DataView(wrongBits.buffer).setInt16(72, 8, false);
    expectLoaderError(() => parseNifti(wrongBits), 'corrupt', /bitpix/);
  });

  test('a scl_slope in an RGB24 header is not applied', () => {
    const bytes = fixture('colour_fa_rgb24_be.nii').slice();
    new DataView(bytes.buffer).setFloat32(112, 2, false);
    const v = parseNifti(bytes);
    assert.deepEqual([v.slope, v.inter], [1, 0]);
    assert.equal(v.header.scl_slope, 2, 'the header field itself is reported as stored');
  });
});

describe('label volume + FreeSurfer colour table', () => {
  test('labels_int16.nii.gz: labels, counts and positions as nibabel reads them; the NIfTI label intent and aux_file', () => {
    const g = golden('labels_int16.nii.gz');
    const v = parseNifti(fixture('labels_int16.nii.gz'));
    assert.equal(v.datatype, 'int16');
    assert.equal(v.components, undefined);
    assert.deepEqual(v.dims, g.shape);
    assert.deepEqual(v.affine, (g.affine as number[][]).flat());
    assert.equal(v.header.intent_code, 1002, 'NIFTI_INTENT_LABEL');
    assert.equal(v.header.aux_file, 'labels_lut.txt');
    const counts = new Map<number, number>();
    const first = new Map<number, number>();
    v.data.forEach((label, i) => {
      counts.set(label, (counts.get(label) ?? 0) + 1);
      if (!first.has(label)) first.set(label, i);
    });
    assert.deepEqual(Object.fromEntries([...counts].sort((a, b) => a[0] - b[0]).map(([k, n]) => [String(k), n])), g.label_counts);
    assert.deepEqual(Object.fromEntries([...first].map(([k, i]) => [String(k), i])), g.first_voxel_file_order);
    for (const sample of g.voxel_samples) assert.equal(v.data[voxel(v.dims, sample.index)], sample.label, `voxel ${sample.index}`);
  });

  test('labels_lut.txt: entries, names and colours (alpha = 255 - transparency), sorted by label', () => {
    const g = golden('labels_lut.txt');
    const table = parseFreeSurferLut(fixture('labels_lut.txt'));
    assert.deepEqual(Array.from(table.labels), g.entries.map((e: { label: number }) => e.label));
    assert.deepEqual(table.names, g.entries.map((e: { name: string }) => e.name));
    assert.deepEqual(Array.from(table.rgba), g.entries.flatMap((e: { rgb: number[]; alpha: number }) => [...e.rgb, e.alpha]));
    assert.equal(table.tissueTypes, undefined);
    // The same table given as text.
    assert.deepEqual(parseFreeSurferLut(readFileSync(join(COLOUR, 'labels_lut.txt'), 'utf8')), table);
  });

  test('every label of the volume but 77 has a colour; the dense texture and findLabel agree', () => {
    const v = parseNifti(fixture('labels_int16.nii.gz'));
    const table = parseFreeSurferLut(fixture('labels_lut.txt'));
    const { rgba, size } = labelColourTexture(table);
    assert.equal(size, golden('labels_lut.txt').max_label + 1);
    assert.equal(rgba.length, 4 * size);
    const missing = new Set<number>();
    for (const label of new Set(v.data)) {
      const i = findLabel(table, label);
      if (i < 0) {
        missing.add(label);
        assert.deepEqual(Array.from(rgba.subarray(4 * label, 4 * label + 4)), [0, 0, 0, 0], `unlisted label ${label} is transparent`);
      } else {
        assert.equal(table.labels[i], label);
        assert.deepEqual(Array.from(rgba.subarray(4 * label, 4 * label + 4)), Array.from(table.rgba.subarray(4 * i, 4 * i + 4)));
      }
    }
    assert.deepEqual([...missing], [77]);
    assert.equal(table.names[findLabel(table, 17)], 'Left-Hippocampus');
    assert.deepEqual(Array.from(rgba.subarray(4 * 17, 4 * 17 + 4)), [220, 216, 20, 255]);
    assert.equal(findLabel(table, 3), -1);
    assert.equal(findLabel(table, 1002), -1);
  });
});

describe('parseFreeSurferLut rules', () => {
  test('comments, blank lines, inline comments, tabs, CRLF, a BOM, the optional tissue-type column, gzip', () => {
    const text = '\ufeff# header\r\n\r\n  # indented comment\r\n17\tLeft-Hippocampus 220 216 20 0 3 # inline\r\n2 Left-Cerebral-White-Matter 245 245 245 10\r\n';
    const table = parseFreeSurferLut(text);
    assert.deepEqual(Array.from(table.labels), [2, 17]);
    assert.deepEqual(table.names, ['Left-Cerebral-White-Matter', 'Left-Hippocampus']);
    assert.deepEqual(Array.from(table.rgba), [245, 245, 245, 245, 220, 216, 20, 255]);
    assert.deepEqual(Array.from(table.tissueTypes!), [-1, 3]);
    assert.deepEqual(parseFreeSurferLut(gzipSync(new TextEncoder().encode(text))), table);
  });

  test('bad lines are corrupt with their line number; absurd labels are refused', () => {
    expectLoaderError(() => parseFreeSurferLut('# ok\n0 Unknown 0 0 0 0\n3 Short 1 2 3\n'), 'corrupt', /line 3 .*5 field/);
    expectLoaderError(() => parseFreeSurferLut('0 Unknown 0 0 0 0 1 extra\n'), 'corrupt', /line 1 .*8 field/);
    expectLoaderError(() => parseFreeSurferLut('x Unknown 0 0 0 0\n'), 'corrupt', /line 1.*not an integer/);
    expectLoaderError(() => parseFreeSurferLut('1.5 Half 0 0 0 0\n'), 'corrupt', /not an integer/);
    expectLoaderError(() => parseFreeSurferLut('0 A 0 0 0 0\n-4 Negative 1 1 1 0\n'), 'corrupt', /line 2.*negative/);
    expectLoaderError(() => parseFreeSurferLut('5 Red 256 0 0 0\n'), 'corrupt', /R is "256"/);
    expectLoaderError(() => parseFreeSurferLut('5 Red 255 0 0 -1\n'), 'corrupt', /A \(transparency\)/);
    expectLoaderError(() => parseFreeSurferLut('5 Red 255 0.5 0 0\n'), 'corrupt', /G is "0.5"/);
    expectLoaderError(() => parseFreeSurferLut('5 Red nan 0 0 0\n'), 'corrupt', /R is "nan"/);
    expectLoaderError(() => parseFreeSurferLut('5 Red 1 2 3 0 x\n'), 'corrupt', /tissue type/);
    expectLoaderError(() => parseFreeSurferLut('5 A 1 2 3 0\n6 B 1 2 3 0\n5 C 1 2 3 0\n'), 'corrupt', /line 3 defines label 5 again \(line 1/);
    expectLoaderError(() => parseFreeSurferLut('# nothing\n\n'), 'corrupt', /no entries/);
    expectLoaderError(() => parseFreeSurferLut(''), 'corrupt', /no entries/);
    expectLoaderError(() => parseFreeSurferLut(`${MAX_LABEL + 1} Huge 1 2 3 0\n`), 'unsupported', /16777215/);
    expectLoaderError(() => parseFreeSurferLut('99999999999999999999999 Huge 1 2 3 0\n'), 'unsupported');
    assert.equal(parseFreeSurferLut(`${MAX_LABEL} Largest 1 2 3 0\n`).labels[0], MAX_LABEL);
  });

  test('maxBytes: the file, and the dense texture of a table with a very large label', () => {
    expectLoaderError(() => parseFreeSurferLut('0 Unknown 0 0 0 0\n', { maxBytes: 5 }), 'too-large');
    const table = parseFreeSurferLut(`0 Unknown 0 0 0 0\n${MAX_LABEL} Far 1 2 3 0\n`);
    expectLoaderError(() => labelColourTexture(table, { maxBytes: 2 ** 20 }), 'too-large', /labels 0 to 16777215/);
  });
});

describe('a real z-map (NeuroVault 10426, nilearn): negative and positive values', () => {
  test('image_10426.nii.gz against its golden file: extremes of both signs, zeros, samples, affine', () => {
    const path = 'volumes/image_10426.nii.gz';
    const g = readGolden(path);
    const v = parseNifti(readShared(path));
    assert.equal(v.datatype, 'float32');
    assert.deepEqual(v.dims, g.shape);
    assert.deepEqual(v.affine, (g.affine as number[][]).flat());
    let min = Infinity;
    let max = -Infinity;
    let negative = 0;
    let positive = 0;
    let nonzero = 0;
    for (const raw of v.data) {
      const value = raw * v.slope + v.inter;
      if (value < min) min = value;
      if (value > max) max = value;
      if (value < 0) negative++;
      if (value > 0) positive++;
      if (value !== 0) nonzero++;
    }
    assert.ok(g.data.min < 0 && g.data.max > 0, 'the golden z-map has both signs');
    assert.equal(min, g.data.min);
    assert.equal(max, g.data.max);
    assert.equal(nonzero, g.data.nonzero_count);
    assert.ok(negative > 1000 && positive > 1000, `${negative} negative and ${positive} positive voxels`);
    for (const sample of g.voxel_samples) assert.equal(v.data[voxel(v.dims, sample.index)]! * v.slope + v.inter, sample.value, `voxel ${sample.index}`);
  });
});

describe('z-maps for overlays (zstat_float32, zstat_4d_int16)', () => {
  for (const name of ['zstat_float32.nii.gz', 'zstat_4d_int16.nii.gz']) {
    test(`${name}: every frame as nibabel reads it (scaled values, extremes, samples)`, () => {
      const bytes = fixture(name);
      const g = golden(name);
      assert.equal(createHash('sha256').update(bytes).digest('hex'), g.sha256);
      const v = parseVolume(bytes);
      assert.deepEqual(v.dims, g.shape);
      assert.deepEqual(v.affine, g.affine.flat());
      const n = g.shape[0] * g.shape[1] * g.shape[2];
      assert.equal(v.data.length, n * g.frames.length);
      g.frames.forEach((f: { min: number; max: number; sum: number; nonzero: number; argmax: number[]; argmin: number[] }, t: number) => {
        let min = Infinity;
        let max = -Infinity;
        let sum = 0;
        let nonzero = 0;
        for (let i = t * n; i < (t + 1) * n; i++) {
          const value = v.data[i]! * v.slope + v.inter;
          min = Math.min(min, value);
          max = Math.max(max, value);
          sum += value;
          if (value !== 0) nonzero++;
        }
        assert.ok(Math.abs(min - f.min) < 1e-6 && Math.abs(max - f.max) < 1e-6, `frame ${t}: ${min}..${max}, nibabel ${f.min}..${f.max}`);
        assert.ok(Math.abs(sum - f.sum) < 1e-3 * Math.max(1, Math.abs(f.sum)), `frame ${t}: sum ${sum}, nibabel ${f.sum}`);
        assert.equal(nonzero, f.nonzero);
        assert.ok(Math.abs(v.data[t * n + voxel(g.shape, f.argmax)]! * v.slope + v.inter - f.max) < 1e-6);
        assert.ok(Math.abs(v.data[t * n + voxel(g.shape, f.argmin)]! * v.slope + v.inter - f.min) < 1e-6);
      });
      for (const s of g.voxel_samples as { index: number[]; values: number[] }[]) {
        s.values.forEach((expected, t) => {
          const value = v.data[t * n + voxel(g.shape, s.index)]! * v.slope + v.inter;
          assert.ok(Math.abs(value - expected) < 1e-6, `${s.index} frame ${t}: ${value}, nibabel ${expected}`);
        });
      }
    });
  }
});
