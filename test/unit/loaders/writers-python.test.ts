// Files written by writeTrk, writeTck and writeTrx, read back by the reference readers: nibabel 5.5.0
// (TRK, TCK: nibabel.streamlines.load, RAS+ mm) and trx-python 0.6 (TRX: trx_file_memmap.load), in
// a Python venv made from PyPI by scripts/python-venv.mjs (test/python/requirements.txt). The
// Python side (test/python/check_written.py) checks streamline and point counts, every coordinate
// in RAS+ mm (1e-4 mm for TRK, which stores voxmm; exact for TCK and float32 TRX; numpy's own
// float16 rounding for float16 TRX), header fields, per-point / per-streamline arrays and their
// dtypes, groups and data per group. Two negative controls (wrong expectations) must fail there.
//
// Without Python 3 (or without PyPI on the first run) these tests are skipped with the reason and
// the command to install it; with CI=true they fail instead.
import assert from 'node:assert/strict';
import { spawnSync } from 'node:child_process';
import { mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { after, before, describe, test } from 'node:test';
import { ensurePythonEnv, type PythonEnv } from '../../../scripts/python-venv.mjs';
import {
  parseNifti,
  parseTck,
  parseTrk,
  parseTrx,
  selectStreamlines,
  writeTck,
  writeTrk,
  writeTrx,
  type Tractogram,
} from '../../../src/loaders/index.js';
import { REPO_ROOT, readGolden, readShared } from '../../helpers/shared-data.js';

const REQUIREMENTS = 'test/python/requirements.txt';
const CHECKER = join(REPO_ROOT, 'test', 'python', 'check_written.py');
const CI = /^(1|true|yes)$/i.test(process.env.CI ?? '');
/** Creating the venv downloads wheels from PyPI on the first run. */
const VENV_TIMEOUT_MS = 25 * 60 * 1000;
/** TRK stores voxmm: RAS+ mm comes back within float32 rounding of two transforms. */
const TRK_TOLERANCE_MM = 1e-4;
/** float16 positions: half an ULP at 128 mm is 0.03125 mm. */
const FLOAT16_TOLERANCE_MM = 0.0625;

interface ArraySpec {
  file: string;
  components: number;
  dtype?: string;
}

interface CaseSpec {
  name: string;
  kind: 'trk' | 'tck' | 'trx';
  file: string;
  points: string;
  offsets: string;
  tolerance_mm: number;
  header: Record<string, unknown>;
  data_per_point?: Record<string, ArraySpec>;
  data_per_streamline?: Record<string, ArraySpec>;
  dps?: Record<string, ArraySpec>;
  dpv?: Record<string, ArraySpec>;
  groups?: Record<string, string>;
  dpg?: Record<string, Record<string, ArraySpec>>;
  positions_dtype?: string;
  expect_fail?: boolean;
  /** Checks the report must list for this case (so that a case that checked nothing fails). */
  minChecks: number;
}

let work = '';
let env: PythonEnv | null = null;
let report: { cases: { name: string; checks: string[]; failures: string[] }[]; versions: Record<string, string> } | null = null;
let runFailure = '';
const cases: CaseSpec[] = [];

// ------------------------------------------------------------------ writing the cases

function save(name: string, bytes: Uint8Array | Float32Array | Uint32Array): string {
  writeFileSync(join(work, name), new Uint8Array(bytes.buffer, bytes.byteOffset, bytes.byteLength));
  return name;
}

/** The files every case shares: the written file and what its points and offsets must be. */
function baseCase(name: string, kind: CaseSpec['kind'], bytes: Uint8Array, expected: Tractogram): Pick<CaseSpec, 'name' | 'kind' | 'file' | 'points' | 'offsets'> {
  return {
    name,
    kind,
    file: join(work, save(`${name}.${kind}`, bytes)),
    points: save(`${name}.points.f32`, expected.points),
    offsets: save(`${name}.offsets.u32`, expected.offsets),
  };
}

function arrays(prefix: string, named: Record<string, { components: number; values: ArrayLike<number>; dtype?: string }> | undefined): Record<string, ArraySpec> {
  const out: Record<string, ArraySpec> = {};
  for (const [name, a] of Object.entries(named ?? {})) {
    out[name] = { file: save(`${prefix}.${name}.f32`, Float32Array.from(a.values)), components: a.components };
    if (a.dtype !== undefined) out[name]!.dtype = a.dtype;
  }
  return out;
}

const flat = (rows: number[][]) => rows.flat();

function trkCases(): void {
  const scalars = parseTrk(readShared('tracts/fornix_scalars.trk'));
  // 1. The tractogram's own grid (50^3, identity, RAS), two scalars and two properties.
  cases.push({
    ...baseCase('trk_fornix_scalars_own_grid', 'trk', writeTrk(scalars), scalars),
    tolerance_mm: TRK_TOLERANCE_MM,
    header: { dimensions: [50, 50, 50], voxel_sizes: [1, 1, 1], vox_to_ras: flat((scalars.header.vox_to_ras_used as number[][])), voxel_order: 'RAS', nb_streamlines: 300 },
    data_per_point: arrays('trk_fornix_scalars_own_grid.dpp', scalars.dataPerPoint),
    data_per_streamline: arrays('trk_fornix_scalars_own_grid.dps', scalars.dataPerStreamline),
    minChecks: 20,
  });
  // 2. An oblique, axis-permuted reference volume passed as the options (a parsed Volume): its
  // axis codes P, L, S (from its golden file) become voxel_order.
  const reference = parseNifti(readShared('volumes/small_64D.nii'));
  const golden = readGolden('volumes/small_64D.nii');
  const fornix = parseTrk(readShared('tracts/tracks300.trk'));
  cases.push({
    ...baseCase('trk_oblique_reference', 'trk', writeTrk(fornix, reference), fornix),
    tolerance_mm: TRK_TOLERANCE_MM,
    header: {
      dimensions: golden.shape.slice(0, 3),
      voxel_sizes: golden.header.pixdim.slice(1, 4),
      vox_to_ras: flat(golden.affine),
      voxel_order: (golden.axcodes as string[]).join(''),
      nb_streamlines: 300,
    },
    minChecks: 12,
  });
  // 3. A voxel order that disagrees with the affine (identity, "LPS"): flips across the grid.
  cases.push({
    ...baseCase('trk_lps_order_on_identity', 'trk', writeTrk(fornix, { dims: [60, 70, 80], voxelSize: [1, 1, 1], voxelOrder: 'LPS' }), fornix),
    tolerance_mm: TRK_TOLERANCE_MM,
    header: { dimensions: [60, 70, 80], voxel_sizes: [1, 1, 1], vox_to_ras: flat([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]), voxel_order: 'LPS', nb_streamlines: 300 },
    minChecks: 12,
  });
  // 4. No reference at all (a TCK's tractogram): nibabel's defaults.
  const tck = parseTck(readShared('tracts/nibabel_standard.tck'));
  cases.push({
    ...baseCase('trk_no_reference', 'trk', writeTrk(tck), tck),
    tolerance_mm: TRK_TOLERANCE_MM,
    header: { dimensions: [1, 1, 1], voxel_sizes: [1, 1, 1], vox_to_ras: flat([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]), voxel_order: 'RAS', nb_streamlines: 120 },
    minChecks: 12,
  });
  // 5. A selection with anisotropic voxels taken from a real TRK header (nibabel_standard.trk).
  const standard = parseTrk(readShared('tracts/nibabel_standard.trk'));
  const picked = selectStreamlines(standard, Uint32Array.from({ length: 40 }, (_, k) => 119 - 3 * k));
  cases.push({
    ...baseCase('trk_selection_anisotropic', 'trk', writeTrk(picked), picked),
    tolerance_mm: TRK_TOLERANCE_MM,
    header: {
      dimensions: standard.header.dim,
      voxel_sizes: standard.header.voxel_size,
      vox_to_ras: flat(standard.header.vox_to_ras_used as number[][]),
      voxel_order: standard.header.voxel_order_used,
      nb_streamlines: 40,
    },
    minChecks: 12,
  });
  // 6. The paper's real Diffusion Toolkit tractography (LPS, 2 mm grid), its own grid kept.
  const paper = parseTrk(readShared('paper/streamline.trk'));
  const paperGolden = readGolden('paper/streamline.trk');
  cases.push({
    ...baseCase('trk_paper_lps', 'trk', writeTrk(paper), paper),
    tolerance_mm: TRK_TOLERANCE_MM,
    header: {
      dimensions: paperGolden.header.dim,
      voxel_sizes: paperGolden.header.voxel_size,
      vox_to_ras: flat(paper.header.vox_to_ras_used as number[][]),
      voxel_order: paperGolden.header.voxel_order || 'LPS',
      nb_streamlines: paperGolden.nb_streamlines,
    },
    minChecks: 12,
  });
  // 7. Empty.
  const empty: Tractogram = { points: new Float32Array(0), offsets: new Uint32Array([0]), header: {} };
  cases.push({
    ...baseCase('trk_empty', 'trk', writeTrk(empty), empty),
    tolerance_mm: TRK_TOLERANCE_MM,
    header: { dimensions: [1, 1, 1], voxel_sizes: [1, 1, 1], vox_to_ras: flat([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]), voxel_order: 'RAS', nb_streamlines: 0 },
    minChecks: 10,
  });
  // Negative control: the same file as case 1, but expected 0.001 mm off in x (10 x the tolerance).
  const shifted = Float32Array.from(scalars.points, (v, i) => (i % 3 === 0 ? v + 0.001 : v));
  cases.push({
    ...baseCase('trk_negative_control_shifted', 'trk', writeTrk(scalars), { ...scalars, points: shifted }),
    tolerance_mm: TRK_TOLERANCE_MM,
    header: { dimensions: [50, 50, 50], voxel_sizes: [1, 1, 1], vox_to_ras: flat((scalars.header.vox_to_ras_used as number[][])), voxel_order: 'RAS', nb_streamlines: 300 },
    expect_fail: true,
    minChecks: 10,
  });
}

function tckCases(): void {
  const fornix = parseTck(readShared('tracts/fornix.tck'));
  const fields = { step_size: '0.5', comment: 'written by brain-volume-viewer tests' };
  cases.push({
    ...baseCase('tck_fornix', 'tck', writeTck(fornix, { fields }), fornix),
    tolerance_mm: 0,
    header: { count: 300, fields },
    minChecks: 8,
  });
  const empty: Tractogram = { points: new Float32Array(0), offsets: new Uint32Array([0]), header: {} };
  cases.push({ ...baseCase('tck_empty', 'tck', writeTck(empty), empty), tolerance_mm: 0, header: { count: 0 }, minChecks: 5 });
}

function trxCases(): void {
  const scalars = parseTrk(readShared('tracts/fornix_scalars.trk'));
  const n = 300;
  const groups = { first_half: Uint32Array.from({ length: 150 }, (_, i) => i), every_seventh: Uint32Array.from({ length: 43 }, (_, i) => 7 * i) };
  const nPoints = Float32Array.from({ length: n }, (_, s) => scalars.offsets[s + 1]! - scalars.offsets[s]!);
  const mni = readGolden('volumes/mni_icbm152_t1_tal_nlin_sym_09a_converted.nii.gz');
  const options = {
    groups,
    dps: { length_mm: scalars.dataPerStreamline!.length_mm!, n_points: { components: 1, values: nPoints, dtype: 'uint16' } },
    dpv: { dist_mm: { ...scalars.dataPerPoint!.dist_mm!, dtype: 'float16' }, rgb: { ...scalars.dataPerPoint!.rgb!, dtype: 'float32' } },
    dpg: { first_half: { mean_length: { components: 1, values: new Float32Array([42.5]) } } },
    affine: flat(mni.affine),
    dims: mni.shape,
  };
  const spec = (prefix: string) => ({
    header: { NB_STREAMLINES: n, NB_VERTICES: scalars.points.length / 3, DIMENSIONS: mni.shape, VOXEL_TO_RASMM: flat(mni.affine) },
    dps: { length_mm: { ...arrays(`${prefix}.dps`, { length_mm: scalars.dataPerStreamline!.length_mm! }).length_mm!, dtype: 'float32' }, n_points: { file: save(`${prefix}.dps.n_points.f32`, nPoints), components: 1, dtype: 'uint16' } },
    dpv: {
      dist_mm: { ...arrays(`${prefix}.dpv`, { dist_mm: scalars.dataPerPoint!.dist_mm! }).dist_mm!, dtype: 'float16' },
      rgb: { ...arrays(`${prefix}.dpv`, { rgb: scalars.dataPerPoint!.rgb! }).rgb!, dtype: 'float32' },
    },
    groups: { first_half: save(`${prefix}.g1.u32`, groups.first_half), every_seventh: save(`${prefix}.g2.u32`, groups.every_seventh) },
    dpg: { first_half: { mean_length: { file: save(`${prefix}.dpg.f32`, new Float32Array([42.5])), components: 1 } } },
  });
  cases.push({
    ...baseCase('trx_fornix_stored_all_arrays', 'trx', writeTrx(scalars, options), scalars),
    ...spec('trx_fornix_stored_all_arrays'),
    tolerance_mm: 0,
    positions_dtype: 'float32',
    minChecks: 30,
  });
  cases.push({
    ...baseCase('trx_fornix_deflate_float16', 'trx', writeTrx(scalars, { ...options, compression: 'deflate', positions: 'float16' }), scalars),
    ...spec('trx_fornix_deflate_float16'),
    tolerance_mm: FLOAT16_TOLERANCE_MM,
    positions_dtype: 'float16',
    minChecks: 30,
  });

  // A selection of the real synthetic TRX (trx-python wrote it): dps, dpv (float16), groups renumbered, dpg kept.
  const synthetic = parseTrx(readShared('tracts/synthetic_10k.trx'));
  const chosen = Uint32Array.from({ length: 700 }, (_, k) => (k * 37 + 11) % 10000);
  const selection = selectStreamlines(synthetic, chosen);
  const written = writeTrx(selection);
  // The expected groups, computed here from the original membership (not by selectStreamlines).
  const expectedGroups: Record<string, string> = {};
  for (const [name, members] of Object.entries(synthetic.groups)) {
    const set = new Set(members);
    const kept: number[] = [];
    chosen.forEach((s, k) => {
      if (set.has(s)) kept.push(k);
    });
    expectedGroups[name] = save(`trx_synthetic_selection.group.${name}.u32`, Uint32Array.from(kept));
  }
  const selectedPoints: number[] = [];
  const selectedArc: number[] = [];
  const offsets = [0];
  for (const s of chosen) {
    const from = synthetic.offsets[s]!;
    const to = synthetic.offsets[s + 1]!;
    selectedPoints.push(...synthetic.points.subarray(3 * from, 3 * to));
    selectedArc.push(...synthetic.dpv.arc_mm!.values.subarray(from, to));
    offsets.push(offsets[offsets.length - 1]! + to - from);
  }
  const expected: Tractogram = { points: Float32Array.from(selectedPoints), offsets: Uint32Array.from(offsets), header: {} };
  const header = synthetic.header as Record<string, unknown>;
  cases.push({
    ...baseCase('trx_synthetic_selection', 'trx', written, expected),
    tolerance_mm: 0,
    positions_dtype: 'float32',
    header: { NB_STREAMLINES: 700, NB_VERTICES: offsets[offsets.length - 1], DIMENSIONS: header.DIMENSIONS, VOXEL_TO_RASMM: flat(header.VOXEL_TO_RASMM as number[][]) },
    dps: { length_mm: { file: save('trx_synthetic_selection.length.f32', Float32Array.from(chosen, (s) => synthetic.dps.length_mm!.values[s]!)), components: 1, dtype: 'float32' } },
    dpv: { arc_mm: { file: save('trx_synthetic_selection.arc.f32', Float32Array.from(selectedArc)), components: 1, dtype: 'float16' } },
    groups: expectedGroups,
    dpg: Object.fromEntries(
      Object.entries(synthetic.dpg).map(([g, named]) => [g, Object.fromEntries(Object.entries(named).map(([k, a]) => [k, { file: save(`trx_synthetic_selection.dpg.${g}.${k}.f32`, a.values), components: a.components }]))]),
    ),
    minChecks: 25,
  });

  const empty: Tractogram = { points: new Float32Array(0), offsets: new Uint32Array([0]), header: {} };
  cases.push({
    ...baseCase('trx_empty', 'trx', writeTrx(empty), empty),
    tolerance_mm: 0,
    header: { NB_STREAMLINES: 0, NB_VERTICES: 0, DIMENSIONS: [1, 1, 1], VOXEL_TO_RASMM: flat([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]) },
    minChecks: 7,
  });
  // Negative control: a group expected with one member more than was written.
  cases.push({
    ...baseCase('trx_negative_control_group', 'trx', writeTrx(scalars, options), scalars),
    ...spec('trx_negative_control_group'),
    groups: { first_half: save('trx_negative_control_group.g1wrong.u32', Uint32Array.from({ length: 151 }, (_, i) => i)), every_seventh: save('trx_negative_control_group.g2.u32', groups.every_seventh) },
    tolerance_mm: 0,
    positions_dtype: 'float32',
    expect_fail: true,
    minChecks: 20,
  });
}

// ------------------------------------------------------------------ the tests

function skipOrFail(t: { skip: (message: string) => void }): boolean {
  if (env?.python) return false;
  const why = env && env.python === null ? `${env.reason}. ${env.install}` : 'the Python venv was not set up';
  if (CI) assert.fail(`CI=true, but the nibabel / trx-python checks cannot run: ${why}`);
  t.skip(`no Python venv for nibabel / trx-python: ${why}`);
  return true;
}

describe('files written by writeTrk / writeTck / writeTrx, read by nibabel 5.5.0 and trx-python 0.6', () => {
  before(
    () => {
      env = ensurePythonEnv(REQUIREMENTS, { log: (message) => console.log(message) });
      if (env.python === null) return;
      work = mkdtempSync(join(tmpdir(), 'bvv-writers-'));
      trkCases();
      tckCases();
      trxCases();
      const manifest = join(work, 'cases.json');
      writeFileSync(manifest, JSON.stringify({ cases: cases.map(({ minChecks: _, ...spec }) => spec) }));
      const run = spawnSync(env.python, [CHECKER, manifest], { encoding: 'utf8', maxBuffer: 64 * 2 ** 20 });
      if (run.error || (run.status !== 0 && run.status !== 1)) {
        runFailure = `check_written.py did not run: ${run.error?.message ?? `exit ${run.status}`}\n${run.stderr}`;
        return;
      }
      report = JSON.parse(run.stdout);
    },
    { timeout: VENV_TIMEOUT_MS },
  );
  after(() => {
    if (work) rmSync(work, { recursive: true, force: true });
  });

  test('the checker ran with the pinned versions', (t) => {
    if (skipOrFail(t)) return;
    assert.equal(runFailure, '', runFailure);
    assert.ok(report, 'a report');
    assert.equal(report.versions.nibabel, '5.5.0');
    assert.equal(report.versions['trx-python'], '0.6');
    t.diagnostic(`Python ${report.versions.python}, numpy ${report.versions.numpy}`);
  });

  const names = [
    'trk_fornix_scalars_own_grid', 'trk_oblique_reference', 'trk_lps_order_on_identity', 'trk_no_reference', 'trk_selection_anisotropic', 'trk_paper_lps', 'trk_empty',
    'tck_fornix', 'tck_empty', 'trx_fornix_stored_all_arrays', 'trx_fornix_deflate_float16', 'trx_synthetic_selection', 'trx_empty',
  ];
  for (const name of names) {
    test(`${name}: read back as written`, (t) => {
      if (skipOrFail(t)) return;
      const entry = report?.cases.find((c) => c.name === name);
      const spec = cases.find((c) => c.name === name);
      assert.ok(entry && spec, `${name} is in the report`);
      assert.deepEqual(entry.failures, [], `${name}: ${entry.failures.join('; ')}`);
      assert.ok(entry.checks.length >= spec.minChecks, `${name}: only ${entry.checks.length} checks ran (${entry.checks.join(', ')})`);
    });
  }

  for (const name of ['trk_negative_control_shifted', 'trx_negative_control_group']) {
    test(`${name}: a wrong expectation is caught on the Python side`, (t) => {
      if (skipOrFail(t)) return;
      const entry = report?.cases.find((c) => c.name === name);
      assert.ok(entry, `${name} is in the report`);
      assert.ok(entry.failures.length > 0, `${name} passed although its expectation is wrong`);
      const expected = name.startsWith('trk') ? /coordinates_rasmm/ : /groups\[first_half\]/;
      assert.ok(entry.failures.some((f) => expected.test(f)), entry.failures.join('; '));
    });
  }
});
