// Generates the scale bench's inputs (issue 16) unless they are there, and times each step:
//  - synthetic_1m.trk / .tck: ../shared/data/make_synthetic_tracts.py --n 1000000 (numpy, nibabel);
//  - synthetic_1m_f16.trx: the TRK read with parseTrk and written with our writeTrx (float16
//    positions, stored zip), with ten groups decile_0 .. decile_9 of 100 000 consecutive streamlines
//    each (bundle-sorted, as TRX files made per bundle are), and a group random_10pct (seeded);
//  - synthetic_1024.ome.zarr: 1024^3 uint8, 4 levels (test/fixtures/ome-zarr/make_ome_zarr.py bench).
// Into $BVV_BENCH_DATA or node_modules/.cache/brain-volume-viewer/bench-data/ (never committed).
//
//   node --import tsx bench/prepare-scale.mjs
import { execFileSync } from 'node:child_process';
import { existsSync, mkdirSync, readFileSync, renameSync, symlinkSync, writeFileSync } from 'node:fs';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';

const ROOT = join(dirname(fileURLToPath(import.meta.url)), '..');
export const SCALE_DATA = process.env.BVV_BENCH_DATA || join(ROOT, 'node_modules', '.cache', 'brain-volume-viewer', 'bench-data');
const N = 1_000_000;

async function main() {
  const { ensurePythonEnv } = await import(join(ROOT, 'scripts', 'python-venv.mjs'));
  const { ensureOmeZarr } = await import(join(ROOT, 'scripts', 'ome-zarr-fixtures.mjs'));
  const { sharedDataDir } = await import(join(ROOT, 'scripts', 'shared-data-middleware.mjs'));
  mkdirSync(SCALE_DATA, { recursive: true });
  const timings = existsSync(join(SCALE_DATA, 'timings.json')) ? JSON.parse(readFileSync(join(SCALE_DATA, 'timings.json'), 'utf8')) : {};
  const timed = (name, run) => {
    const start = process.hrtime.bigint();
    run();
    timings[name] = Number(process.hrtime.bigint() - start) / 1e9;
    console.log(`${name}: ${timings[name].toFixed(1)} s`);
    writeFileSync(join(SCALE_DATA, 'timings.json'), JSON.stringify(timings, null, 1));
  };
  const trk = join(SCALE_DATA, 'synthetic_1m.trk');
  if (!existsSync(trk) || !existsSync(join(SCALE_DATA, 'synthetic_1m.tck'))) {
    const env = ensurePythonEnv('test/python/zarr-requirements.txt', { log: console.log });
    if (!env.python) throw new Error(`${env.reason}\n${env.install}`);
    timed('make_synthetic_tracts.py --n 1000000 (trk + tck)', () =>
      execFileSync(env.python, [join(sharedDataDir(ROOT), 'make_synthetic_tracts.py'), '--n', String(N), '--out', join(SCALE_DATA, 'synthetic_1m')], { stdio: 'inherit' }),
    );
  }
  const trx = join(SCALE_DATA, 'synthetic_1m_f16.trx');
  if (!existsSync(trx)) {
    const { parseTrk, writeTrx } = await import(join(ROOT, 'src', 'loaders', 'index.ts'));
    timed('parseTrk + writeTrx float16 stored (1M)', () => {
      const tractogram = parseTrk(new Uint8Array(readFileSync(trk)));
      const groups = {};
      const decile = N / 10;
      for (let g = 0; g < 10; g++) groups[`decile_${g}`] = Uint32Array.from({ length: decile }, (_, i) => g * decile + i);
      let seed = 20240611;
      const random = () => ((seed = (Math.imul(seed, 1664525) + 1013904223) >>> 0) / 2 ** 32);
      groups.random_10pct = Uint32Array.from({ length: N }, (_, i) => i).filter(() => random() < 0.1);
      const bytes = writeTrx(tractogram, { positions: 'float16', compression: 'stored', groups });
      writeFileSync(`${trx}.part`, bytes);
      renameSync(`${trx}.part`, trx);
    });
  }
  const zarr = join(SCALE_DATA, 'synthetic_1024.ome.zarr');
  if (!existsSync(zarr)) {
    let made;
    timed('make_ome_zarr.py bench (1024^3 uint8, 4 levels)', () => {
      made = ensureOmeZarr('bench', { log: console.log });
    });
    if (!made.dir) throw new Error(made.reason);
    symlinkSync(join(made.dir, 'synthetic_1024.ome.zarr'), zarr);
  }
  const fixtures = ensureOmeZarr('fixtures', { log: console.log });
  if (!fixtures.dir) throw new Error(fixtures.reason);
  console.log(`bench data in ${SCALE_DATA}`);
  return { dir: SCALE_DATA, omeZarrFixtures: fixtures.dir, timings };
}

export const prepareScaleData = main;
if (process.argv[1] && fileURLToPath(import.meta.url) === process.argv[1]) {
  main().catch((error) => {
    console.error(error);
    process.exitCode = 1;
  });
}
