// npm run bench:loaders (also the last step of npm run bench): how long the loaders take on the
// reference files, and how fast they refuse hostile ones, in Node. These were wall-clock bounds in
// the unit tests, which a busy machine fails for reasons that have nothing to do with the loaders;
// here they are measured (median of RUNS after a warm-up) and written to bench/LOADERS.md.
//
//   node --import tsx bench/loaders.mjs [--runs=N]
import { writeFileSync } from 'node:fs';
import os from 'node:os';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { readFileSync } from 'node:fs';
import { gzipSync } from 'fflate';

const ROOT = join(dirname(fileURLToPath(import.meta.url)), '..');
const loaders = await import(join(ROOT, 'src', 'loaders', 'index.ts'));
const { sharedDataDir } = await import(join(ROOT, 'scripts', 'shared-data-middleware.mjs'));
const data = sharedDataDir(ROOT);
const read = (path) => new Uint8Array(readFileSync(join(data, path)));
const runsArg = process.argv.find((a) => a.startsWith('--runs='));
const RUNS = runsArg ? Number(runsArg.slice(7)) : 5;

/** 100k streamlines: the 10k TRK's records ten times under its header (n_count 100000). */
function trk100k() {
  const one = read('tracts/synthetic_10k.trk');
  const body = one.subarray(1000);
  const big = new Uint8Array(1000 + body.length * 10);
  big.set(one.subarray(0, 1000));
  for (let k = 0; k < 10; k++) big.set(body, 1000 + k * body.length);
  new DataView(big.buffer).setInt32(988, 100000, true);
  return big;
}

/** A NIfTI header claiming 32767³ int16 voxels. */
function absurdNifti() {
  const header = read('volumes/mni152_t1_2mm_float32.nii').slice(0, 352);
  const view = new DataView(header.buffer);
  for (let k = 1; k <= 3; k++) view.setInt16(40 + 2 * k, 32767, true);
  return header;
}

const selection = await import(join(ROOT, 'src', 'tracts', 'selection.ts'));
const geometry = await import(join(ROOT, 'src', 'tracts', 'fibre-geometry.ts'));
const tracts100k = loaders.parseTrk(trk100k());
const labels = loaders.parseNifti(new Uint8Array(readFileSync(join(ROOT, 'test', 'fixtures', 'colour', 'labels_int16.nii.gz'))));
/** Regions of docs/api.md's example (the arcuate sphere, the midline box) and a label volume's two labels. */
const SPHERE = { shape: { kind: 'sphere', center: [-38, -20, 28], radius: 8 }, mode: 'include' };
const BOX = { shape: { kind: 'box', min: [-2, -50, -10], max: [2, 10, 30] }, mode: 'exclude' };
const LABELS = { shape: { kind: 'labels', volume: labels, labels: new Set([10, 49]), worldToVoxel: selection.invertRowMajor(Array.from(labels.affine)) }, mode: 'endpoint' };
const packed100k = geometry.buildFibreGeometry(tracts100k);
const selected100k = selection.regionSelection(tracts100k, [SPHERE]);

const meshes = await import(join(ROOT, 'src', 'render', 'mesh-geometry.ts'));
/** A 256³ int16 atlas: a 180 x 200 x 160 voxel ellipsoid split into 40 labels (2..41) by 16-voxel blocks. */
const atlas256 = (() => {
  const n = 256;
  const data = new Int16Array(n ** 3);
  for (let k = 0; k < n; k++) {
    for (let j = 0; j < n; j++) {
      for (let i = 0; i < n; i++) {
        if (((i - 128) / 90) ** 2 + ((j - 128) / 100) ** 2 + ((k - 128) / 80) ** 2 <= 1) data[i + n * (j + n * k)] = 2 + (((i >> 4) + 3 * (j >> 4) + 7 * (k >> 4)) % 40);
      }
    }
  }
  return { dims: [n, n, n], voxelSize: [1, 1, 1], datatype: 'int16', data, slope: 1, inter: 0, affine: [1, 0, 0, -128, 0, 1, 0, -128, 0, 0, 1, -128, 0, 0, 0, 1], header: {} };
})();

const cases = [
  // Virtual dissection (docs/api.md, "Regions"): the CPU selection a region change runs, and the byte per
  // vertex it becomes for the GPU, on 100k streamlines (7.15M points, 7.15M segments).
  ['regionSelection 100k: an include sphere (r 8 mm)', () => selection.regionSelection(tracts100k, [SPHERE])],
  ['regionSelection 100k: an include sphere and an exclude box', () => selection.regionSelection(tracts100k, [SPHERE, BOX])],
  ['regionSelection 100k: an endpoint label volume (2 labels of a 2 mm atlas)', () => selection.regionSelection(tracts100k, [LABELS])],
  ['vertexSelection 100k: the selection as a byte per vertex (7.15M + simplified)', () => {
    geometry.vertexSelection(packed100k, packed100k.vertexStarts, selected100k);
    geometry.vertexSelection(packed100k, packed100k.simplifiedVertexStarts, selected100k);
  }],

  // A label region's outline (drawn on the page when its label volume, labels, placement or mode change).
  ['buildLabelRegionMesh 256³ int16 atlas (an ellipsoid of 40 labels): one label', () => meshes.buildLabelRegionMesh({ volume: atlas256, labels: new Set([2]), voxelToWorld: atlas256.affine }, [0, 1, 0])],
  ['buildLabelRegionMesh 256³ int16 atlas: every nonzero voxel', () => meshes.buildLabelRegionMesh({ volume: atlas256, labels: null, voxelToWorld: atlas256.affine }, [0, 1, 0])],

  ['parseTrk synthetic_10k.trk (8.6 MB, 715k points)', () => loaders.parseTrk(read('tracts/synthetic_10k.trk'))],
  ['parseTck synthetic_10k.tck (8.7 MB)', () => loaders.parseTck(read('tracts/synthetic_10k.tck'))],
  ['parseTrx synthetic_10k.trx (10 MB, dps/dpv/groups)', () => loaders.parseTrx(read('tracts/synthetic_10k.trx'))],
  ['parseTrk 100k streamlines (86 MB, 7.15M points)', ((big) => () => loaders.parseTrk(big))(trk100k())],
  ['parseNifti MNI T1 1 mm (.nii.gz, 1.6 MB)', () => loaders.parseNifti(read('volumes/mni_icbm152_t1_tal_nlin_sym_09a_converted.nii.gz'))],
  ['parseFreeSurferCurv paper lh.curv (171k values)', () => loaders.parseFreeSurferCurv(read('paper/surf/lh.curv'))],
  ['refuse: NIfTI header claiming 32767³ int16', ((bytes) => () => loaders.parseNifti(bytes))(absurdNifti())],
  ['refuse: the corpus gzip bomb (2112 MiB of zeros after a 64³ header)', ((bytes) => () => loaders.parseNifti(bytes))(new Uint8Array(readFileSync(join(ROOT, 'test', 'fixtures', 'bad', 'nii_gzip_bomb.nii.gz'))))],
  ['refuse: 64 MiB of gzipped zeros given as a volume', ((bytes) => () => loaders.parseVolume(bytes))(gzipSync(new Uint8Array(64 * 2 ** 20), { level: 1 }))],
];

const rows = [];
for (const [name, run] of cases) {
  const time = () => {
    const start = performance.now();
    try {
      run();
    } catch {
      // refusals are what is timed
    }
    return performance.now() - start;
  };
  time();
  const times = Array.from({ length: RUNS }, time).sort((a, b) => a - b);
  rows.push([name, times[Math.floor(RUNS / 2)], times[0]]);
  console.log(`${name}: median ${times[Math.floor(RUNS / 2)].toFixed(1)} ms`);
}

const table = ['| case | median ms | best ms |', '|---|---:|---:|', ...rows.map(([n, m, b]) => `| ${n} | ${m.toFixed(1)} | ${b.toFixed(1)} |`)].join('\n');
const text = `# Loader and selection timings (Node)

\`node --import tsx bench/loaders.mjs\` (part of \`npm run bench\`), ${new Date().toISOString().slice(0, 10)}, Node ${process.version},
${os.cpus().length} × ${os.cpus()[0]?.model ?? 'CPU'}, load average ${os.loadavg()[0].toFixed(2)}; median of ${RUNS} runs after one warm-up.
The unit tests check what these calls return and allocate, never how long they take.

${table}
`;
writeFileSync(join(ROOT, 'bench', 'LOADERS.md'), text);
console.log(`\nwrote bench/LOADERS.md`);
