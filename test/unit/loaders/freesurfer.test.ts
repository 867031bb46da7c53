import { describe, test } from 'node:test';
import assert from 'node:assert/strict';
import { createHash } from 'node:crypto';
import { readdirSync } from 'node:fs';
import { join } from 'node:path';
import { gzipSync } from 'node:zlib';
import { REFUSAL_ALLOCATION_BYTES, arrayBufferGrowth, expectLoaderError } from '../../helpers/loader-errors.js';
import { parseFreeSurferCurv, parseFreeSurferSurface } from '../../../src/loaders/freesurfer.js';
import { readGolden, readShared, sharedDataDir } from '../../helpers/shared-data.js';
import { concatBytes } from '../../helpers/bytes.js';

/** Float64 sums of float32 values over ~10^4..10^5 vertices (numpy pairwise vs sequential). */
const SUM_REL_TOL = 1e-9;
const LH_WHITE = 'surfaces/lh.white';
const LH_CURV = 'surfaces/lh.curv';
const SURFACE_RE = /^(lh|rh)\.(pial|white|inflated|sphere|orig|smoothwm)$/;
const MORPH_RE = /^(lh|rh)\.(curv|sulc|thickness|area|volume)$/;

// ------------------------------------------------------------------ helpers


function relClose(actual: number, expected: number, rel: number, what: string): void {
  const tol = rel * Math.abs(expected) + 1e-12;
  assert.ok(Math.abs(actual - expected) <= tol, `${what}: ${actual} vs golden ${expected} (tolerance ${tol})`);
}

function filesIn(dir: string, re: RegExp): string[] {
  return readdirSync(join(sharedDataDir(), dir)).filter((f) => re.test(f)).sort().map((f) => `${dir}/${f}`);
}

/** Where the counts start in a surface file: after the magic and two "\n"-terminated lines. */
function countsOffset(bytes: Uint8Array): number {
  const first = bytes.indexOf(0x0a, 3);
  return bytes.indexOf(0x0a, first + 1) + 1;
}

function withInt32(bytes: Uint8Array, at: number, value: number): Uint8Array {
  const out = new Uint8Array(bytes);
  new DataView(out.buffer).setInt32(at, value, false);
  return out;
}


/** The volume-info footer exactly as nibabel's _serialize_volume_info writes it. */
function volumeInfoFooter(head: number[], lines: string[]): Uint8Array {
  const code = new Uint8Array(4 * head.length);
  head.forEach((v, k) => new DataView(code.buffer).setInt32(4 * k, v, false));
  return concatBytes(code, new TextEncoder().encode(lines.join('')));
}

const NIBABEL_FOOTER_LINES = [
  'valid = 1  # volume info valid\n',
  'filename = /subjects/bert/mri/filled-pretess255.mgz\n',
  'volume = 256 256 256\n',
  'voxelsize = 1 1 1\n',
  'xras   = -1 0 0\n',
  'yras   = 0 0 -1\n',
  'zras   = 0 1 0\n',
  'cras   = 5.3953399658 18.02869415 0.8188171387\n',
];

// ------------------------------------------------------------------ golden: surfaces

const surfaces = filesIn('surfaces', SURFACE_RE);

test('the reference folder holds the surfaces and curv files this suite expects', () => {
  assert.deepEqual(surfaces, ['surfaces/lh.pial', 'surfaces/lh.white', 'surfaces/rh.pial', 'surfaces/rh.white']);
  const morph = [...filesIn('surfaces', MORPH_RE), ...filesIn('paper/surf', MORPH_RE)];
  assert.equal(morph.length, 10);
});

for (const path of surfaces) {
  test(`golden surface: ${path}`, () => {
    const g = readGolden(path);
    const bytes = readShared(path);
    assert.equal(bytes.length, g.size_bytes);
    assert.equal(createHash('sha256').update(bytes).digest('hex'), g.sha256);
    const s = parseFreeSurferSurface(bytes);
    const nv = s.positions.length / 3;
    const nf = s.indices.length / 3;
    assert.equal(nv, g.n_vertices);
    assert.equal(nf, g.n_faces);
    const vertex = (i: number) => Array.from(s.positions.subarray(3 * i, 3 * i + 3));
    const face = (i: number) => Array.from(s.indices.subarray(3 * i, 3 * i + 3));
    assert.deepEqual([0, 1, 2].map(vertex), g.first_vertices);
    assert.deepEqual(vertex(nv - 1), g.last_vertex);
    assert.deepEqual([0, 1, 2].map(face), g.first_faces);
    assert.deepEqual(face(nf - 1), g.last_face);
    const min = [Infinity, Infinity, Infinity];
    const max = [-Infinity, -Infinity, -Infinity];
    const sum = [0, 0, 0];
    for (let i = 0; i < s.positions.length; i++) {
      const v = s.positions[i]!;
      const k = i % 3;
      sum[k] += v;
      if (v < min[k]!) min[k] = v;
      if (v > max[k]!) max[k] = v;
    }
    assert.deepEqual(min, g.bbox.min);
    assert.deepEqual(max, g.bbox.max);
    relClose(sum[0]!, g.vertex_coord_sum.x, SUM_REL_TOL, 'vertex sum x');
    relClose(sum[1]!, g.vertex_coord_sum.y, SUM_REL_TOL, 'vertex sum y');
    relClose(sum[2]!, g.vertex_coord_sum.z, SUM_REL_TOL, 'vertex sum z');
    assert.equal(s.indices.reduce((a, b) => a + b, 0), g.face_index_sum);
    assert.equal(s.header.createStamp, g.create_stamp);
    assert.equal(s.header.volumeInfo, g.volume_info);
    assert.equal(s.header.volumeInfoWarning, undefined);
  });
}

// ------------------------------------------------------------------ golden: curv / sulc / thickness

for (const path of [...filesIn('surfaces', MORPH_RE), ...filesIn('paper/surf', MORPH_RE)]) {
  test(`golden per-vertex data: ${path}`, () => {
    const g = readGolden(path);
    const bytes = readShared(path);
    assert.equal(bytes.length, g.size_bytes);
    assert.equal(createHash('sha256').update(bytes).digest('hex'), g.sha256);
    assert.equal(g.format, 'freesurfer_morph_new_curv');
    const values = parseFreeSurferCurv(bytes);
    assert.ok(values instanceof Float32Array);
    assert.equal(values.length, g.count);
    assert.equal(values.length, g.header.n_vertices);
    let min = Infinity;
    let max = -Infinity;
    let sum = 0;
    for (const v of values) {
      if (v < min) min = v;
      if (v > max) max = v;
      sum += v;
    }
    assert.equal(min, g.min);
    assert.equal(max, g.max);
    relClose(sum, g.sum, SUM_REL_TOL, 'sum');
    relClose(sum / values.length, g.mean, SUM_REL_TOL, 'mean');
    assert.deepEqual(Array.from(values.subarray(0, 5)), g.first_values);
    assert.equal(values[values.length - 1], g.last_value);
  });
}

// ------------------------------------------------------------------ variants that must parse

describe('variants', () => {
  test('gzip-compressed surfaces and curv files parse like the plain ones', () => {
    const plain = parseFreeSurferSurface(readShared(LH_WHITE));
    const gz = parseFreeSurferSurface(gzipSync(readShared(LH_WHITE)));
    assert.deepEqual(gz.positions, plain.positions);
    assert.deepEqual(gz.indices, plain.indices);
    assert.deepEqual(parseFreeSurferCurv(gzipSync(readShared(LH_CURV))), parseFreeSurferCurv(readShared(LH_CURV)));
  });

  test('unaligned views and ArrayBuffers give the same surface', () => {
    const file = readShared(LH_WHITE);
    const padded = new Uint8Array(file.length + 1);
    padded.set(file, 1);
    const reference = parseFreeSurferSurface(file);
    for (const input of [padded.subarray(1), file.slice().buffer, new DataView(padded.buffer, 1, file.length)]) {
      assert.deepEqual(parseFreeSurferSurface(input).positions, reference.positions);
    }
  });

  test('the volume-info footer is parsed as nibabel does ([20] and [2, 0, 20] heads)', () => {
    for (const head of [[20], [2, 0, 20]]) {
      const s = parseFreeSurferSurface(concatBytes(readShared(LH_WHITE), volumeInfoFooter(head, NIBABEL_FOOTER_LINES)));
      assert.deepEqual(s.header.volumeInfo, {
        head,
        valid: '1  # volume info valid',
        filename: '/subjects/bert/mri/filled-pretess255.mgz',
        volume: [256, 256, 256],
        voxelsize: [1, 1, 1],
        xras: [-1, 0, 0],
        yras: [0, 0, -1],
        zras: [0, 1, 0],
        cras: [5.3953399658, 18.02869415, 0.8188171387],
      });
      assert.equal(s.header.volumeInfoWarning, undefined);
    }
    // FreeSurfer writes more tags after the footer; nibabel ignores them, so do we.
    const extra = concatBytes(volumeInfoFooter([20], NIBABEL_FOOTER_LINES), new Uint8Array([0, 0, 0, 3, 0, 0, 0, 0, 0, 0, 0, 4, 0x61, 0x62, 0x63, 0]));
    assert.equal(parseFreeSurferSurface(concatBytes(readShared(LH_WHITE), extra)).header.volumeInfo?.volume[0], 256);
  });

  test('an unknown footer code, or a footer nibabel cannot parse, gives volumeInfo null and a warning (geometry kept)', () => {
    const reference = parseFreeSurferSurface(readShared(LH_WHITE));
    const cases: [Uint8Array, RegExp][] = [
      [volumeInfoFooter([21], NIBABEL_FOOTER_LINES), /code 20/],
      [new Uint8Array([1, 2]), /code 20/],
      [volumeInfoFooter([20], ['valid = 1\n', 'volume = 256 256 256\n']), /"filename = \.\.\." line/],
      [volumeInfoFooter([20], NIBABEL_FOOTER_LINES.map((l) => l.replace('256 256 256', '256.5 256 256'))), /integers/],
      [volumeInfoFooter([20], NIBABEL_FOOTER_LINES.map((l) => l.replace('= 5.39', '= x5.39'))), /numbers/],
    ];
    for (const [footer, warning] of cases) {
      const s = parseFreeSurferSurface(concatBytes(readShared(LH_WHITE), footer));
      assert.equal(s.header.volumeInfo, null);
      assert.match(s.header.volumeInfoWarning ?? '', warning);
      assert.deepEqual(s.positions, reference.positions);
    }
  });

  test('the second stamp line is skipped whatever it holds (nibabel reads two lines)', () => {
    const file = readShared(LH_WHITE);
    const counts = countsOffset(file);
    const stamp = new TextEncoder().encode('created by tester on Mon\nsecond line <b>text</b>\n');
    const s = parseFreeSurferSurface(concatBytes(file.subarray(0, 3), stamp, file.subarray(counts)));
    assert.equal(s.header.createStamp, 'created by tester on Mon');
    assert.deepEqual(s.indices, parseFreeSurferSurface(file).indices);
  });

  test('old-format curv (3-byte counts, int16 hundredths) is read and rounded to float32', () => {
    const values = parseFreeSurferCurv(readShared(LH_CURV));
    const n = values.length;
    const old = new Uint8Array(6 + 2 * n);
    const dv = new DataView(old.buffer);
    old.set([(n >> 16) & 0xff, (n >> 8) & 0xff, n & 0xff, 0, 0x50, 0x00]);
    for (let i = 0; i < n; i++) dv.setInt16(6 + 2 * i, Math.round(values[i]! * 100), false);
    const read = parseFreeSurferCurv(old);
    assert.equal(read.length, n);
    for (let i = 0; i < n; i++) assert.equal(read[i], Math.fround(dv.getInt16(6 + 2 * i, false) / 100));
    // Trailing bytes after the values are ignored.
    assert.deepEqual(parseFreeSurferCurv(concatBytes(old, new Uint8Array(7))), read);
  });

});

// ------------------------------------------------------------------ bad input

describe('bad input is refused with a coded LoaderError', () => {
  const surface = readShared(LH_WHITE);
  const counts = countsOffset(surface);
  const nv = 10242;

  test('a surface truncated at many offsets (stamp, counts, vertices, faces)', () => {
    const faces = counts + 8 + nv * 12;
    for (const cut of [0, 1, 2, 3, 10, counts - 2, counts - 1, counts, counts + 5, counts + 8, counts + 1000, faces - 1, faces, faces + 5000, surface.length - 1]) {
      const error = expectLoaderError(() => parseFreeSurferSurface(surface.subarray(0, cut)), 'truncated');
      assert.match(error.message, /truncated|empty/, `cut ${cut}`);
    }
  });

  test('a gzip-compressed surface cut short is truncated', () => {
    const gz = gzipSync(surface);
    for (const cut of [2, 20, gz.length >> 1, gz.length - 4]) expectLoaderError(() => parseFreeSurferSurface(gz.subarray(0, cut)), 'truncated');
    expectLoaderError(() => parseFreeSurferSurface(gzipSync(surface.subarray(0, surface.length - 12))), 'truncated');
  });

  test('wrong magic is bad-magic; quad surfaces (and curv files given as surfaces) are unsupported', () => {
    expectLoaderError(() => parseFreeSurferSurface(readShared('volumes/small_64D.nii')), 'bad-magic', /ff ff fe/);
    expectLoaderError(() => parseFreeSurferSurface(new TextEncoder().encode('hello world\n\n')), 'bad-magic');
    expectLoaderError(() => parseFreeSurferSurface(new Uint8Array([0xff, 0x00])), 'bad-magic');
    expectLoaderError(() => parseFreeSurferSurface(readShared(LH_CURV)), 'unsupported', /quad.*parseFreeSurferCurv/);
    const newQuad = new Uint8Array(surface);
    newQuad[2] = 0xfd;
    expectLoaderError(() => parseFreeSurferSurface(newQuad), 'unsupported', /new quad/);
  });

  test('counts claiming tens of GiB are too-large at once; negative counts corrupt', () => {
    for (const [at, value] of [[counts, 2 ** 31 - 1], [counts + 4, 2 ** 31 - 1]] as const) {
      const absurd = withInt32(surface, at, value);
      expectLoaderError(() => parseFreeSurferSurface(absurd), 'too-large');
      assert.ok(arrayBufferGrowth(() => parseFreeSurferSurface(absurd)) < REFUSAL_ALLOCATION_BYTES, 'refused from the counts, before allocating');
    }
    expectLoaderError(() => parseFreeSurferSurface(surface, { maxBytes: 100_000 }), 'too-large', /maxBytes/);
    expectLoaderError(() => parseFreeSurferSurface(withInt32(surface, counts, -1)), 'corrupt', /negative/);
    // A count larger than the file but under the cap is a truncated file.
    expectLoaderError(() => parseFreeSurferSurface(withInt32(surface, counts, nv + 10000)), 'truncated');
  });

  test('a face index >= the vertex count, or negative, is corrupt', () => {
    const faceStart = counts + 8 + nv * 12;
    expectLoaderError(() => parseFreeSurferSurface(withInt32(surface, faceStart + 4, nv)), 'corrupt', new RegExp(`face 0 uses vertex ${nv}, but the surface has ${nv} vertices`));
    expectLoaderError(() => parseFreeSurferSurface(withInt32(surface, faceStart + 12 * 20479 + 8, 99999)), 'corrupt', /face 20479/);
    expectLoaderError(() => parseFreeSurferSurface(withInt32(surface, faceStart, -3)), 'corrupt', /vertex -3/);
    // Fewer vertices than the faces use (count lowered, the rest read as faces): corrupt, not a crash.
    expectLoaderError(() => parseFreeSurferSurface(withInt32(surface, counts, 10)), 'corrupt');
  });

  test('curv files: truncated, wrong magic, absurd or negative counts, more than one value per vertex', () => {
    const curv = readShared(LH_CURV);
    for (const cut of [0, 1, 2, 3, 8, 14, 15, 16, 1000, curv.length - 1]) {
      expectLoaderError(() => parseFreeSurferCurv(curv.subarray(0, cut)), 'truncated');
    }
    const gz = gzipSync(curv);
    for (const cut of [5, gz.length >> 1, gz.length - 1]) expectLoaderError(() => parseFreeSurferCurv(gz.subarray(0, cut)), 'truncated');
    expectLoaderError(() => parseFreeSurferCurv(surface), 'bad-magic', /parseFreeSurferSurface/);
    const absurd = withInt32(curv, 3, 2 ** 31 - 1);
    expectLoaderError(() => parseFreeSurferCurv(absurd), 'too-large');
    assert.ok(arrayBufferGrowth(() => parseFreeSurferCurv(absurd)) < REFUSAL_ALLOCATION_BYTES, 'refused from the count, before allocating');
    expectLoaderError(() => parseFreeSurferCurv(curv, { maxBytes: 1000 }), 'too-large');
    expectLoaderError(() => parseFreeSurferCurv(withInt32(curv, 3, -2)), 'corrupt', /negative/);
    expectLoaderError(() => parseFreeSurferCurv(withInt32(curv, 11, 3)), 'unsupported', /3 values per vertex/);
    // Read as an old-format file, text claims far more values than it holds.
    expectLoaderError(() => parseFreeSurferCurv(new TextEncoder().encode('hello world')), 'truncated', /old-format/);
  });
});
