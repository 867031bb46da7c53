// The OME-Zarr test images, written by the reference writers (test/fixtures/ome-zarr/make_ome_zarr.py
// with ome-zarr-py and zarr-python in the venv of test/python/zarr-requirements.txt), made once
// into node_modules/.cache/brain-volume-viewer/ome-zarr-<hash of the script and the pins> and reused.
//   node scripts/ome-zarr-fixtures.mjs [fixtures|bench]    # prints the folder
import { spawnSync } from 'node:child_process';
import { createHash } from 'node:crypto';
import { existsSync, readFileSync, renameSync, rmSync } from 'node:fs';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { ensurePythonEnv } from './python-venv.mjs';

const ROOT = resolve(dirname(fileURLToPath(import.meta.url)), '..');
const SCRIPT = join(ROOT, 'test', 'fixtures', 'ome-zarr', 'make_ome_zarr.py');
const REQUIREMENTS = 'test/python/zarr-requirements.txt';

/** `{ dir }` holding the images of `what` ('fixtures' or 'bench'), or `{ dir: null, reason }`. */
export function ensureOmeZarr(what = 'fixtures', { log = () => {} } = {}) {
  const hash = createHash('sha256').update(readFileSync(SCRIPT)).update(readFileSync(join(ROOT, REQUIREMENTS))).update(what).digest('hex').slice(0, 12);
  const dir = join(process.env.BVV_VENV_ROOT ?? join(ROOT, 'node_modules', '.cache', 'brain-volume-viewer'), `ome-zarr-${what}-${hash}`);
  if (existsSync(join(dir, '.complete'))) return { dir, created: false };
  const env = ensurePythonEnv(REQUIREMENTS, { log });
  if (env.python === null) return { dir: null, reason: env.reason, install: env.install };
  const building = `${dir}.building-${process.pid}`;
  log(`ome-zarr: writing the ${what} images with ${env.python}`);
  const started = process.hrtime.bigint();
  const run = spawnSync(env.python, [SCRIPT, what, building], { encoding: 'utf8', timeout: 60 * 60 * 1000 });
  if (run.status !== 0) {
    rmSync(building, { recursive: true, force: true });
    return { dir: null, reason: `make_ome_zarr.py ${what} failed: ${(run.stderr || run.stdout || String(run.error)).slice(-1500)}` };
  }
  spawnSync('touch', [join(building, '.complete')]);
  try {
    renameSync(building, dir);
  } catch {
    rmSync(building, { recursive: true, force: true });
  }
  return { dir, created: true, seconds: Number(process.hrtime.bigint() - started) / 1e9 };
}

if (process.argv[1] && resolve(process.argv[1]) === fileURLToPath(import.meta.url)) {
  const result = ensureOmeZarr(process.argv[2] ?? 'fixtures', { log: (m) => console.error(m) });
  if (!result.dir) {
    console.error(result.reason);
    process.exit(1);
  }
  if (result.seconds) console.error(`written in ${result.seconds.toFixed(1)} s`);
  console.log(result.dir);
}
