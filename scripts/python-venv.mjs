#!/usr/bin/env node
// A Python virtual environment with pinned packages from PyPI, made once and reused: the tests that
// read our written files with nibabel and trx-python, and the fixture scripts, run in it.
//
//   import { ensurePythonEnv } from './python-venv.mjs';
//   const env = ensurePythonEnv('test/python/requirements.txt');
//   if (env.python === null) console.log(`skipped: ${env.reason}\n${env.install}`);
//
//   node scripts/python-venv.mjs test/python/requirements.txt   # prints the venv's python path
//
// The venv lives in node_modules/.cache/brain-volume-viewer/venv-<hash> ($BVV_VENV_ROOT overrides
// the folder), where <hash> covers the requirements file and the base interpreter's version, so a
// changed pin or a new Python makes a new venv and an unchanged one is reused. It is built in a
// temporary folder next to it and renamed into place when pip has finished, so two test processes
// starting at once never use a half-installed venv (the loser of the rename uses the winner's).
// The base interpreter: $BVV_PYTHON, else python3, else python (3.9 or newer, with venv).
import { spawnSync } from 'node:child_process';
import { createHash } from 'node:crypto';
import { existsSync, mkdirSync, readFileSync, renameSync, rmSync, writeFileSync } from 'node:fs';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';

const ROOT = resolve(dirname(fileURLToPath(import.meta.url)), '..');
/** Oldest base Python accepted. */
const MIN_PYTHON = [3, 9];
/** How long creating the venv and installing the packages may take (pip downloads wheels). */
const INSTALL_TIMEOUT_MS = 20 * 60 * 1000;
/** Written into the venv folder once pip has succeeded. */
const COMPLETE_MARKER = '.bvv-complete';
/** Characters of stderr quoted in a reason. */
const MAX_QUOTED_OUTPUT = 1500;
/** What to tell a person who has no usable Python. */
export const PYTHON_INSTALL_HINT =
  'Install Python 3.9 or newer with its venv module (Debian/Ubuntu: sudo apt-get install python3 python3-venv; ' +
  'Fedora: sudo dnf install python3; macOS: brew install python; Windows: winget install Python.Python.3.12), ' +
  'or point BVV_PYTHON at an interpreter; PyPI must be reachable for the first run.';

const isWindows = process.platform === 'win32';
const venvPython = (dir) => (isWindows ? join(dir, 'Scripts', 'python.exe') : join(dir, 'bin', 'python'));
const tail = (text) => (text.length > MAX_QUOTED_OUTPUT ? `…${text.slice(-MAX_QUOTED_OUTPUT)}` : text).trim();

/** The base interpreter and its version (`{ command, version, executable }`), or `{ reason }` when there is none. */
export function findBasePython() {
  const candidates = [process.env.BVV_PYTHON, 'python3', 'python'].filter(Boolean);
  const tried = [];
  for (const command of candidates) {
    const probe = spawnSync(command, ['-c', 'import sys, venv; print("%d.%d.%d" % sys.version_info[:3]); print(sys.executable)'], { encoding: 'utf8' });
    if (probe.error || probe.status !== 0) {
      tried.push(`${command}: ${probe.error ? probe.error.code ?? probe.error.message : tail(probe.stderr) || `exit ${probe.status}`}`);
      continue;
    }
    const [version, executable] = probe.stdout.trim().split('\n');
    const [major, minor] = version.split('.').map(Number);
    if (major < MIN_PYTHON[0] || (major === MIN_PYTHON[0] && minor < MIN_PYTHON[1])) {
      tried.push(`${command}: Python ${version} is older than ${MIN_PYTHON.join('.')}`);
      continue;
    }
    return { command, version, executable };
  }
  return { reason: `no usable Python 3 found (${tried.join('; ')})` };
}

/** Where venvs are kept ($BVV_VENV_ROOT, else node_modules/.cache/brain-volume-viewer). */
export function venvRoot() {
  return process.env.BVV_VENV_ROOT ? resolve(process.env.BVV_VENV_ROOT) : join(ROOT, 'node_modules', '.cache', 'brain-volume-viewer');
}

/**
 * A venv with the packages of `requirementsFile` installed: `{ python, dir, created }`, or
 * `{ python: null, reason, install }` when there is no usable Python or pip failed (e.g. no
 * network). Synchronous; the first call may take minutes (downloads), later ones milliseconds.
 */
export function ensurePythonEnv(requirementsFile, { log = () => {}, constraints: constraintsFile } = {}) {
  const requirements = resolve(ROOT, requirementsFile);
  if (!existsSync(requirements)) return { python: null, reason: `requirements file ${requirements} not found`, install: '' };
  const constraints = constraintsFile ? resolve(ROOT, constraintsFile) : null;
  if (constraints && !existsSync(constraints)) return { python: null, reason: `constraints file ${constraints} not found`, install: '' };
  const base = findBasePython();
  if (!base.command) return { python: null, reason: base.reason, install: PYTHON_INSTALL_HINT };
  const hash = createHash('sha256')
    .update(readFileSync(requirements))
    .update(constraints ? readFileSync(constraints) : '')
    .update(`\0python ${base.version}\0${process.platform}-${process.arch}`)
    .digest('hex')
    .slice(0, 16);
  const dir = join(venvRoot(), `venv-${hash}`);
  const python = venvPython(dir);
  if (existsSync(join(dir, COMPLETE_MARKER)) && existsSync(python)) return { python, dir, created: false };

  mkdirSync(venvRoot(), { recursive: true });
  const building = `${dir}.building-${process.pid}-${Date.now()}`;
  const run = (command, args) => spawnSync(command, args, { encoding: 'utf8', timeout: INSTALL_TIMEOUT_MS, env: { ...process.env, PIP_DISABLE_PIP_VERSION_CHECK: '1' } });
  try {
    log(`python-venv: creating a venv with ${base.command} (Python ${base.version}) for ${requirementsFile}`);
    const made = run(base.command, ['-m', 'venv', building]);
    if (made.error || made.status !== 0) {
      return { python: null, reason: `"${base.command} -m venv" failed: ${made.error?.message ?? tail(made.stderr)}`, install: PYTHON_INSTALL_HINT };
    }
    log(`python-venv: pip install -r ${requirementsFile}`);
    const pip = run(venvPython(building), ['-m', 'pip', 'install', '--no-input', '--quiet', '--no-compile', '-r', requirements, ...(constraints ? ['-c', constraints] : [])]);
    if (pip.error || pip.status !== 0) {
      return {
        python: null,
        reason: `pip could not install ${requirementsFile} (is PyPI reachable?): ${pip.error?.message ?? tail(pip.stderr || pip.stdout)}`,
        install: `Check the network, then run: node scripts/python-venv.mjs ${requirementsFile}`,
      };
    }
    const frozen = run(venvPython(building), ['-m', 'pip', 'freeze']);
    writeFileSync(join(building, COMPLETE_MARKER), `${frozen.stdout ?? ''}`);
    try {
      renameSync(building, dir);
    } catch (error) {
      // Another process finished first: use its venv if it is complete.
      if (!(existsSync(join(dir, COMPLETE_MARKER)) && existsSync(python))) throw error;
    }
    return { python, dir, created: true };
  } finally {
    rmSync(building, { recursive: true, force: true });
  }
}

if (process.argv[1] && resolve(process.argv[1]) === fileURLToPath(import.meta.url)) {
  const file = process.argv[2] ?? 'test/python/requirements.txt';
  const env = ensurePythonEnv(file, { log: (m) => console.error(m) });
  if (env.python === null) {
    console.error(`${env.reason}\n${env.install}`);
    process.exit(1);
  }
  console.log(env.python);
}
