// The hostile-file corpus (test/fixtures/bad/, built by make-bad-files.mjs) through every loader its
// manifest names, and through the sniffing parseVolume / parseTractogram where they apply: each call
// ends in the expected LoaderError code, or in a valid result for the files marked "ok" (NaN/Inf
// voxels and points, non-UTF-8 names, script strings in network names), allocating at most
// PER_FILE_ALLOCATION_BYTES, and never in any other exception. (No wall-clock bound: machines are
// shared; what the loaders do is bounded by the bytes they may allocate.)
import assert from 'node:assert/strict';
import { readFileSync, readdirSync } from 'node:fs';
import { join } from 'node:path';
import { describe, test } from 'node:test';
import { gunzipSync, gzipSync } from 'fflate';
import {
  LoaderError,
  decodePngGrey,
  parseFreeSurferCurv,
  parseFreeSurferLut,
  parseFreeSurferSurface,
  parseMgh,
  parseNetworkJson,
  parseNifti,
  parsePaperNetwork,
  parseStreamlineWeights,
  parseTck,
  parseTractogram,
  parseTrk,
  parseTrx,
  parseTsf,
  parseVolume,
  type LabelColourTable,
  type Network,
  type Surface,
  type TrackScalars,
  type Tractogram,
  type Volume,
} from '../../../src/loaders/index.js';
import { TRAILING_SLACK_BYTES } from '../../../src/loaders/size-guard.js';
import { REPO_ROOT, readShared } from '../../helpers/shared-data.js';

/** Most ArrayBuffer memory one corpus file (each under 200 KB, the bomb aside) may leave allocated through one loader. */
const PER_FILE_ALLOCATION_BYTES = 64 * 2 ** 20;
const BAD = join(REPO_ROOT, 'test', 'fixtures', 'bad');
/** The gzip bomb: tested on its own below. */
const BOMB = 'nii_gzip_bomb.nii.gz';
/** What the bomb's header declares: a 352-byte NIfTI-1 header and 64³ uint8 voxels. */
const BOMB_DECLARED_BYTES = 352 + 64 ** 3;
/** The issue's bound: refused after inflating at most the header's claim plus 4 MiB. */
const BOMB_MAX_INFLATED_BYTES = BOMB_DECLARED_BYTES + 4 * 2 ** 20;

type Expected = 'ok' | LoaderError['code'];
interface ManifestEntry {
  file: string;
  bytes: number;
  made: string;
  expect: Record<string, Expected>;
  layer: 'volume' | 'tracts' | null;
}
const manifest: { files: ManifestEntry[] } = JSON.parse(readFileSync(join(BAD, 'manifest.json'), 'utf8'));
const read = (file: string) => new Uint8Array(readFileSync(join(BAD, file)));

const LOADERS: Record<string, (bytes: Uint8Array, file: string) => unknown> = {
  // Default options: what the element does.
  parseNifti: (b) => parseNifti(b),
  parseMgh: (b) => parseMgh(b),
  parseVolume: (b) => parseVolume(b),
  decodePngGrey: (b) => decodePngGrey(b),
  parseTrk: (b) => parseTrk(b),
  parseTck: (b) => parseTck(b),
  parseTrx: (b) => parseTrx(b),
  parseTractogram: (b) => parseTractogram(b),
  parseTsf: (b) => parseTsf(b),
  parseStreamlineWeights: (b) => parseStreamlineWeights(b),
  parseFreeSurferLut: (b) => parseFreeSurferLut(b),
  parseFreeSurferSurface: (b) => parseFreeSurferSurface(b),
  parseFreeSurferCurv: (b) => parseFreeSurferCurv(b),
  parseNetworkJson: (b) => parseNetworkJson(b),
  // The paper's layout is a pair: each half is read with its committed partner.
  parsePaperNetwork: (bytes, file) =>
    file === 'paper_nodes_script.json' ? parsePaperNetwork(bytes, read('paper_edges_script.json')) : parsePaperNetwork(read('paper_nodes_script.json'), bytes),
};

function sameBytes(a: Uint8Array, b: Uint8Array): boolean {
  return a.length === b.length && a.every((x, i) => x === b[i]);
}

/**
 * Runs `load`, returning the result or the LoaderError and how much ArrayBuffer memory it left
 * allocated (its result, or what it failed to free); any other exception fails the test.
 */
function outcome(load: () => unknown, what: string): { value?: unknown; error?: LoaderError; grownBytes: number } {
  const before = process.memoryUsage().arrayBuffers;
  const grown = () => process.memoryUsage().arrayBuffers - before;
  try {
    const value = load();
    return { value, grownBytes: grown() };
  } catch (error) {
    if (!(error instanceof LoaderError)) {
      assert.fail(`${what}: threw ${error instanceof Error ? `${error.name}: ${error.message}` : String(error)}, not a LoaderError`);
    }
    return { error, grownBytes: grown() };
  }
}

// ------------------------------------------------------------------ invariants of valid results

function checkVolume(v: Volume, what: string): void {
  assert.ok(v.dims.length >= 1 && v.dims.every((n) => Number.isSafeInteger(n) && n >= 1), `${what}: dims ${v.dims}`);
  assert.equal(v.data.length, v.dims.reduce((a, b) => a * b, 1) * (v.components ?? 1), `${what}: data length = product of dims × components`);
  assert.equal(v.affine.length, 16, `${what}: affine has 16 entries`);
}

function checkTractogram(t: Tractogram, what: string): void {
  const { offsets, points } = t;
  assert.ok(offsets.length >= 1 && offsets[0] === 0, `${what}: offsets start at 0`);
  for (let s = 1; s < offsets.length; s++) assert.ok(offsets[s]! >= offsets[s - 1]!, `${what}: offsets never decrease (at ${s})`);
  assert.equal(points.length, 3 * offsets[offsets.length - 1]!, `${what}: points length = 3 × last offset`);
}

function checkSurface(s: Surface, what: string): void {
  assert.equal(s.positions.length % 3, 0, `${what}: positions are triplets`);
  assert.equal(s.indices.length % 3, 0, `${what}: indices are triplets`);
  const vertices = s.positions.length / 3;
  assert.ok(s.indices.every((i) => i < vertices), `${what}: every index < vertex count`);
}

function checkTrackScalars(t: TrackScalars, what: string): void {
  assert.ok(t.offsets.length >= 1 && t.offsets[0] === 0, `${what}: offsets start at 0`);
  for (let s = 1; s < t.offsets.length; s++) assert.ok(t.offsets[s]! >= t.offsets[s - 1]!, `${what}: offsets never decrease (at ${s})`);
  assert.equal(t.values.length, t.offsets[t.offsets.length - 1], `${what}: values length = last offset`);
}

function checkLut(t: LabelColourTable, what: string): void {
  assert.equal(t.rgba.length, 4 * t.labels.length, `${what}: 4 bytes per label`);
  assert.equal(t.names.length, t.labels.length, `${what}: a name per label`);
  for (let i = 1; i < t.labels.length; i++) assert.ok(t.labels[i]! > t.labels[i - 1]!, `${what}: labels ascending`);
}

function checkNetwork(n: Network, what: string): void {
  for (const e of n.edges) assert.ok(e.source < n.nodes.length && e.target < n.nodes.length, `${what}: edge indices < node count`);
  for (const node of n.nodes) assert.equal(typeof node.name, 'string', `${what}: node names are strings`);
}

function checkValid(loader: string, value: unknown, what: string): void {
  if (loader === 'parseNifti' || loader === 'parseMgh' || loader === 'parseVolume') checkVolume(value as Volume, what);
  else if (loader === 'parseTrk' || loader === 'parseTck' || loader === 'parseTrx' || loader === 'parseTractogram') checkTractogram(value as Tractogram, what);
  else if (loader === 'parseFreeSurferSurface') checkSurface(value as Surface, what);
  else if (loader === 'parseNetworkJson' || loader === 'parsePaperNetwork') checkNetwork(value as Network, what);
  else if (loader === 'parseTsf') checkTrackScalars(value as TrackScalars, what);
  else if (loader === 'parseFreeSurferLut') checkLut(value as LabelColourTable, what);
  else if (loader === 'parseStreamlineWeights') assert.ok(value instanceof Float32Array, `${what}: a Float32Array`);
}

/** Bit-exact float comparison (NaN equals NaN, -0 is not 0). */
function sameFloats(actual: ArrayLike<number>, expected: number[], what: string): void {
  assert.equal(actual.length, expected.length, `${what}: length`);
  for (let i = 0; i < expected.length; i++) assert.ok(Object.is(actual[i], Math.fround(expected[i]!)), `${what}[${i}]: ${actual[i]} instead of ${expected[i]}`);
}

const countNonFinite = (points: Float32Array) => {
  let n = 0;
  for (let p = 0; p < points.length; p += 3) if (![points[p], points[p + 1], points[p + 2]].every((x) => Number.isFinite(x))) n++;
  return n;
};

/** The values the "ok" files must come back with (what make-bad-files.mjs wrote into them). */
const VALID_CHECKS: Record<string, (value: any, loader: string) => void> = {
  'nii_nan_inf_voxels.nii': checkNanInfNifti,
  'nii_nan_inf_voxels.nii.gz': checkNanInfNifti,
  'mgz_nan_inf_voxels.mgz': (v: Volume) => {
    const original = parseMgh(readShared('volumes/nibabel_test.mgz'));
    assert.deepEqual(v.dims, original.dims);
    const expected = Array.from(original.data);
    expected.splice(0, 3, NaN, Infinity, -Infinity);
    sameFloats(v.data, expected, 'voxels');
  },
  'trk_non_utf8_names.trk': (t: Tractogram) => {
    assert.deepEqual(Array.from(t.offsets), [0, 2, 5]);
    // voxel_order RAS, identity vox_to_ras, 1 mm voxels: RAS = voxmm − 0.5.
    sameFloats(t.points, [1, 2, 3, 4, 5, 6, 7, 8, 9, 1.5, 2.5, 3.5, 0.5, 0.25, 0.125].map((x) => x - 0.5), 'points');
    // The name bytes are read as latin-1, one character per byte.
    assert.deepEqual(Object.keys(t.dataPerPoint ?? {}), ['\u00e9t\u00e9\u00ff']);
    sameFloats(t.dataPerPoint!['\u00e9t\u00e9\u00ff']!.values, [0, 1, 10, 11, 12], 'scalars');
    assert.deepEqual(Object.keys(t.dataPerStreamline ?? {}), ['\u00c3(\u00a0\u00a1\u0080']);
    sameFloats(t.dataPerStreamline!['\u00c3(\u00a0\u00a1\u0080']!.values, [100, 200], 'properties');
  },
  'trk_nan_inf_points.trk': (t: Tractogram) => {
    assert.deepEqual(Array.from(t.offsets), [0, 3, 6]);
    assert.equal(t.header.nonFinitePoints, 4);
    assert.equal(countNonFinite(t.points), 4);
    // The finite points map exactly (RAS = voxmm − 0.5); a non-finite coordinate may spread to the
    // others of its point through the affine (0 × Inf = NaN, as in nibabel), never to other points.
    for (const [p, xyz] of [[0, [1, 2, 3]], [5, [2, 2, 2]]] as const) sameFloats(t.points.subarray(3 * p, 3 * p + 3), xyz.map((x) => x - 0.5), `point ${p}`);
  },
  'tck_nan_inf_points.tck': (t: Tractogram) => {
    assert.deepEqual(Array.from(t.offsets), [0, 3, 5]);
    sameFloats(t.points, [1, 2, 3, NaN, 5, 6, 7, Infinity, 9, -Infinity, 1, 1, 2, 2, 2], 'points');
    assert.equal(t.header.nonFinitePoints, 3);
  },
  'tck_non_utf8_header.tck': (t: Tractogram) => {
    assert.deepEqual(Array.from(t.offsets), [0, 2, 5]);
    const comment = t.header.comment;
    assert.equal(typeof comment, 'string');
    assert.match(comment as string, /^caf\ufffd \ufffd\ufffd \ufffd\( end$/, 'invalid UTF-8 becomes U+FFFD');
  },
  'trx_nan_inf_positions.trx': (t: Tractogram) => {
    assert.deepEqual(Array.from(t.offsets), [0, 3, 6]);
    sameFloats(t.points, [1, 2, 3, NaN, 5, 6, 7, Infinity, 9, -Infinity, 1, 1, NaN, NaN, NaN, 2, 2, 2], 'points');
    assert.equal(t.header.nonFinitePoints, 4);
  },
  'surf_nan_vertices.pial': (s: Surface) => {
    sameFloats(s.positions, [NaN, 0, 0, 1, Infinity, 0, 0, 1, -Infinity, 0, 0, 1], 'positions');
    assert.deepEqual(Array.from(s.indices), [0, 1, 2, 0, 1, 3, 0, 2, 3, 1, 2, 3]);
  },
  'curv_nan_inf_values.curv': (values: Float32Array) => sameFloats(values, [NaN, Infinity, -Infinity, 0.5], 'values'),
  'network_script_names.json': (n: Network) => {
    // Plain strings, exactly as stored: nothing escaped, stripped or interpreted.
    assert.deepEqual(
      n.nodes.map((node) => node.name),
      ['<script>alert(1)</script>', '<img src=x onerror=alert(1)>', '"><svg onload=alert(1)>', "'); DROP TABLE nodes;--", '\u202eevil\u0000nul'],
    );
    assert.ok(n.nodes.every((node) => node.group === '<b onmouseover=alert(1)>g</b>'));
    assert.deepEqual(n.nodes[2]!.position, [2, -2, 4]);
    assert.deepEqual(n.edges, [{ source: 0, target: 1, weight: 2 }, { source: 3, target: 4, weight: 0.5 }]);
    assert.equal(n.meta?.title, '<script>alert("meta")</script>');
  },
  'network_proto_keys.json': (n: Network) => {
    assert.equal(n.nodes[0]!.name, '__proto__');
    assert.ok(Object.prototype.hasOwnProperty.call(n.meta, '__proto__'), 'meta keeps "__proto__" as an own data key');
    assert.deepEqual((n.meta as Record<string, unknown>)['__proto__'], { polluted: true });
    assert.equal(Object.getPrototypeOf(n.meta), Object.prototype, 'meta keeps its prototype');
    assert.equal(({} as Record<string, unknown>).polluted, undefined, 'Object.prototype is not polluted');
  },
  'tsf_empty_streamlines.tsf': (t: TrackScalars) => {
    assert.deepEqual(Array.from(t.offsets), [0, 0, 2, 2, 3]);
    sameFloats(t.values, [3.4028234663852886e38, -0, 1e-45], 'values');
    assert.equal(t.header.endMarker, 'end of file');
  },
  'weights_comments_only.txt': (w: Float32Array) => assert.equal(w.length, 0),
  'lut_script_names.txt': (t: LabelColourTable) => {
    assert.deepEqual(t.names, ['Unknown', '<script>alert(1)</script>', '<img/src=x/onerror=alert(1)>', '__proto__']);
    assert.deepEqual(Array.from(t.rgba.subarray(4, 12)), [255, 0, 0, 255, 0, 255, 0, 255]);
    assert.equal(({} as Record<string, unknown>).polluted, undefined);
  },
  'paper_nodes_script.json': checkPaperPair,
  'paper_edges_script.json': checkPaperPair,
};

function checkNanInfNifti(v: Volume): void {
  assert.deepEqual(v.dims, [4, 4, 4]);
  assert.equal(v.datatype, 'float32');
  const expected = Array.from({ length: 64 }, (_, i) => [NaN, Infinity, -Infinity, 3.4028234663852886e38][i] ?? i / 2);
  sameFloats(v.data, expected, 'voxels');
  assert.deepEqual([v.slope, v.inter], [1, 0]);
}

function checkPaperPair(n: Network): void {
  assert.deepEqual(
    n.nodes.map((node) => [node.name, node.group]),
    [['<script>alert(1)</script>', '<img src=x onerror=alert(1)>'], ['"><svg onload=alert(1)>', undefined]],
  );
  assert.deepEqual(n.nodes[0]!.position, [1.5, 2, -3]);
  assert.deepEqual(n.edges, [{ source: 0, target: 1, weight: 7 }]);
}

// ------------------------------------------------------------------ the corpus

test('the manifest lists every corpus file and every listed file exists', () => {
  const listed = new Set(manifest.files.map((e) => e.file));
  const present = readdirSync(BAD).filter((f) => f !== 'manifest.json' && f !== 'make-bad-files.mjs');
  assert.deepEqual(present.filter((f) => !listed.has(f)), [], 'files in bad/ without a manifest entry (rerun make-bad-files.mjs)');
  for (const entry of manifest.files) {
    assert.equal(read(entry.file).length, entry.bytes, `${entry.file}: size as the manifest says`);
    for (const loader of Object.keys(entry.expect)) assert.ok(loader in LOADERS, `${entry.file}: unknown loader ${loader}`);
  }
  assert.ok(manifest.files.length >= 100, `a corpus of ${manifest.files.length} files`);
});

describe('hostile corpus: expected code or valid result, within the allocation bound', () => {
  for (const entry of manifest.files) {
    if (entry.file === BOMB) continue; // tested on its own below
    for (const [loader, expected] of Object.entries(entry.expect)) {
      test(`${entry.file} → ${loader}: ${expected}`, () => {
        const bytes = read(entry.file);
        const what = `${entry.file} through ${loader}`;
        const result = outcome(() => LOADERS[loader]!(bytes, entry.file), what);
        assert.ok(result.grownBytes < PER_FILE_ALLOCATION_BYTES, `${what} left ${result.grownBytes} bytes allocated (bound ${PER_FILE_ALLOCATION_BYTES})`);
        if (expected === 'ok') {
          assert.equal(result.error, undefined, `${what}: refused with ${result.error?.code}: ${result.error?.message}`);
          checkValid(loader, result.value, what);
          VALID_CHECKS[entry.file]?.(result.value, loader);
        } else {
          assert.ok(result.error, `${what}: loaded, but should be refused with '${expected}'`);
          assert.equal(result.error.code, expected, `${what}: '${result.error.code}' (${result.error.message}) instead of '${expected}'`);
          assert.ok(result.error.message.length > 20, `${what}: the message says what is wrong`);
        }
      });
    }
  }

  test('every valid ("ok") corpus file has a value check', () => {
    const ok = manifest.files.filter((e) => Object.values(e.expect).includes('ok')).map((e) => e.file);
    assert.deepEqual(ok.filter((f) => !(f in VALID_CHECKS)), []);
  });
});

describe('the gzip bomb', () => {
  test('is a small file that inflates past the default cap', () => {
    const bomb = read(BOMB);
    assert.ok(bomb.length < 2.5 * 2 ** 20, `${bomb.length} bytes`);
    // The trailer's ISIZE is the inflated length mod 2^32: 2112 MiB.
    const isize = new DataView(bomb.buffer, bomb.byteOffset + bomb.length - 4, 4).getUint32(0, true);
    assert.ok(isize > 2 ** 31, `ISIZE ${isize}`);
  });

  // Default options (the 2 GiB cap): the header declares 262 496 bytes, so the stream is stopped
  // just past that plus the 1 MiB trailing allowance, long before the cap.
  for (const loader of ['parseNifti', 'parseVolume'] as const) {
    test(`${loader}(bomb) is refused with too-large once the stream passes what its header declares`, () => {
      const bomb = read(BOMB);
      const result = outcome(() => (loader === 'parseNifti' ? parseNifti : parseVolume)(bomb), `${loader}(bomb)`);
      assert.equal(result.error?.code, 'too-large', result.error?.message);
      const inflated = result.error?.inflatedBytes ?? NaN;
      assert.ok(inflated > BOMB_DECLARED_BYTES + TRAILING_SLACK_BYTES, `stopped only past the allowance (${inflated} bytes)`);
      assert.ok(inflated <= BOMB_MAX_INFLATED_BYTES, `inflated ${inflated} bytes, more than the header's ${BOMB_DECLARED_BYTES} + 4 MiB`);
      assert.match(result.error!.message, /64×64×64 uint8 voxels/);
      // Inflated chunks and the inflater's buffers not collected yet count too: a few times the bound, not 2 GiB.
      assert.ok(result.grownBytes < 4 * BOMB_MAX_INFLATED_BYTES, `left ${result.grownBytes} bytes allocated`);
    });
  }

  test('a bomb whose first bytes are no volume header is refused as bad-magic after its first bytes', () => {
    const zeros = gzipSync(new Uint8Array(256 * 2 ** 20), { level: 1, mtime: 0 });
    for (const parse of [parseNifti, parseVolume]) {
      const result = outcome(() => parse(zeros), 'zeros');
      assert.equal(result.error?.code, 'bad-magic', result.error?.message);
    }
  });
});

test('the corpus generator rebuilt the three original bad files unchanged', () => {
  // They predate the generator; the element test relies on their exact content.
  const mask = new Uint8Array(readFileSync(join(REPO_ROOT, 'test', 'fixtures', 'mni152_brain_mask_2mm.nii.gz')));
  assert.ok(sameBytes(read('truncated_half.nii.gz'), mask.subarray(0, Math.floor(mask.length / 2))));
  assert.equal(gunzipSync(mask).length, 99 * 117 * 95 + 352);
  assert.match(new TextDecoder().decode(read('not_a_volume.nii')), /^<html><body>404 Not Found<\/body><\/html>\n {400}/);
});
