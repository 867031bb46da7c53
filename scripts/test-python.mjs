// The Python widget's tests (npm test runs this as the suite "python (pytest + JupyterLab)"):
//  1. a virtual environment with the pinned requirements (python/requirements-test.txt with
//     python/constraints-test.txt), cached between runs under node_modules/.cache/ and keyed by a
//     hash of those files and the Python version;
//  2. pytest on python/tests (argument conversion, traits against custom-elements.json, the build hook);
//  3. `python -m build` of the wheel and `pip install` of it into a fresh virtual environment, in the
//     background while
//  4. a real JupyterLab on 127.0.0.1 with a token, driven by Playwright, runs a notebook that uses the
//     package from the source tree (scripts/python-notebook.mjs has the checks), then the same notebook
//     on the wheel's environment.
// Without Python 3 the suite is skipped with the command that installs it; with CI=true it fails.
// Writes {passed, failed, skipped, details} to $BVV_PYTHON_SUMMARY when set, and exits 1 on failure.
import { spawn, spawnSync } from 'node:child_process';
import { copyFileSync, existsSync, mkdirSync, mkdtempSync, readFileSync, readdirSync, rmSync, symlinkSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { basename, dirname, join, relative } from 'node:path';
import { fileURLToPath } from 'node:url';
import { TEST_WIDGET_SIZE, newToken, runNotebookChecks, writeNotebook } from './python-notebook.mjs';
import { PYTHON_INSTALL_HINT, ensurePythonEnv, findBasePython } from './python-venv.mjs';
import { RENDER_OUT } from './save-render-plugin.mjs';
import { freePort } from './test-services.mjs';

const root = join(dirname(fileURLToPath(import.meta.url)), '..');
const pythonDir = join(root, 'python');
const CI = /^(1|true|yes)$/i.test(process.env.CI ?? '');
const REQUIREMENTS = join(pythonDir, 'requirements-test.txt');
const CONSTRAINTS = join(pythonDir, 'constraints-test.txt');
const STATIC = join(pythonDir, 'src', 'brain_volume_viewer', 'static');
/** The notebook's data: the demo's MNI T1 and 10k synthetic tracts (both in the repository). */
const VOLUME = join(root, 'demo', 'data', 'mni_icbm152_t1_tal_nlin_sym_09a_converted.nii.gz');
const TRACTS = join(root, 'demo', 'data', 'synthetic_10k.trk');
/** Hang guards (never asserted on): pip from PyPI on a cold cache, JupyterLab's start. */
const INSTALL_TIMEOUT_MS = 15 * 60_000;
const SERVER_START_TIMEOUT_MS = 120_000;
/** Widget size of the screenshot for the docs (the tests keep 256x192). */
const DOCS_WIDGET_SIZE = [480, 360];
/** Notebook checks per run (for the skipped count when Python is missing). */
const NOTEBOOK_CHECKS = { source: 10, wheel: 5 };

const work = mkdtempSync(join(tmpdir(), 'bvv-python-'));
const outDir = join(RENDER_OUT, 'python');
const results = []; // {name, ok: true | false | null (skipped), message?, placeholder?}
const details = [];
const timings = [];
const log = (line) => console.log(line);

function summary() {
  const passed = results.filter((r) => r.ok === true).length;
  const failed = results.filter((r) => r.ok === false).length;
  const skipped = results.filter((r) => r.ok === null).length;
  return { passed, failed, skipped, details: [...timings.length ? [timings.join('; ')] : [], ...details] };
}

function finish() {
  const s = summary();
  for (const r of results.filter((x) => x.ok === false && !x.placeholder)) s.details.push(`FAIL ${r.name}: ${(r.message ?? '').split('\n')[0]}`);
  if (process.env.BVV_PYTHON_SUMMARY) writeFileSync(process.env.BVV_PYTHON_SUMMARY, JSON.stringify(s));
  console.log(`\npython (pytest + JupyterLab): ${s.passed} passed, ${s.failed} failed, ${s.skipped} skipped`);
  for (const line of s.details) console.log(`    ${line}`);
  rmSync(work, { recursive: true, force: true });
  process.exit(s.failed > 0 ? 1 : 0);
}

/** Runs a command to the end, its output prefixed; resolves {code, out}. */
function run(command, args, { env = {}, cwd = root, timeoutMs = INSTALL_TIMEOUT_MS, quiet = false } = {}) {
  return new Promise((resolve) => {
    const child = spawn(command, args, { cwd, env: { ...process.env, ...env }, stdio: ['ignore', 'pipe', 'pipe'] });
    let out = '';
    let lineStart = true;
    const take = (chunk) => {
      const text = chunk.toString();
      out += text;
      if (quiet) return;
      // Indented under this script's own lines, also when a line arrives in pieces.
      process.stdout.write(text.replace(/\n(?=.)/g, '\n    ').replace(/^/, lineStart ? '    ' : ''));
      lineStart = text.endsWith('\n');
    };
    child.stdout.on('data', take);
    child.stderr.on('data', take);
    const timer = setTimeout(() => {
      out += `\n(stopped after ${timeoutMs / 1000} s)`;
      child.kill('SIGKILL');
    }, timeoutMs);
    child.on('error', (error) => {
      out += String(error);
    });
    child.on('close', (code) => {
      clearTimeout(timer);
      resolve({ code: code ?? 1, out });
    });
  });
}

async function timed(label, body) {
  const started = Date.now();
  const value = await body();
  timings.push(`${label} ${((Date.now() - started) / 1000).toFixed(1)} s`);
  return value;
}

function record(name, ok, message) {
  results.push({ name, ok, message });
  log(`  ${ok ? 'ok  ' : 'FAIL'} ${name}${message && !ok ? `: ${message.split('\n').slice(-3).join(' | ')}` : ''}`);
}

// --- 0. Python 3 and the built static files ---------------------------------------------------------

function countPytestTests() {
  let n = 0;
  for (const name of readdirSync(join(pythonDir, 'tests'))) {
    if (name.startsWith('test_') && name.endsWith('.py')) n += (readFileSync(join(pythonDir, 'tests', name), 'utf8').match(/^def test_|^    def test_/gm) ?? []).length;
  }
  return n;
}

const base = findBasePython();
const found = base.command ? { python: base.command, version: base.version } : null;
if (!found) {
  const count = countPytestTests() + NOTEBOOK_CHECKS.source + NOTEBOOK_CHECKS.wheel + 2;
  const why = `${base.reason}. ${PYTHON_INSTALL_HINT}`;
  for (let i = 0; i < count; i++) results.push({ name: `python test ${i + 1}`, ok: CI ? false : null, message: why, placeholder: true });
  details.push(CI ? `FAILED: ${why} (CI=true requires it)` : `skipped (at least ${count} tests): ${why}`);
  finish();
}
const { python, version: pythonVersion } = found;
log(`test-python: ${python} ${pythonVersion}`);
for (const name of ['widget.js', 'attributes.json']) {
  if (!existsSync(join(STATIC, name))) {
    record(`python/src/brain_volume_viewer/static/${name} exists`, false, 'not built: run `npm run build` first (it writes the widget bundle and the attribute table)');
    finish();
  }
}
// An empty folder each run, so that no picture is left from an earlier one.
rmSync(outDir, { recursive: true, force: true });
mkdirSync(outDir, { recursive: true });

// --- 1. The cached test environment -----------------------------------------------------------------

function venvPython(dir) {
  return join(dir, 'bin', 'python');
}

/** The cached test environment (scripts/python-venv.mjs): made once per requirements + constraints + Python version. */
function testEnvironment() {
  const made = ensurePythonEnv(relative(root, REQUIREMENTS), { constraints: relative(root, CONSTRAINTS), log });
  if (made.python === null) throw new Error(`${made.reason}\n${made.install}`);
  return { dir: made.dir, fresh: made.created };
}

let env;
try {
  env = await timed('test venv', testEnvironment);
  timings[timings.length - 1] += env.fresh ? ' (made)' : ' (cached)';
  details.push(`venv: ${relative(root, env.dir)}`);
} catch (error) {
  record('the test virtual environment installs', false, error.message);
  finish();
}
const py = venvPython(env.dir);

// --- 2. pytest ----------------------------------------------------------------------------------------

await timed('pytest', async () => {
  const junit = join(work, 'pytest.xml');
  const result = await run(py, ['-m', 'pytest', '-q', '-p', 'no:cacheprovider', `--junitxml=${junit}`, 'tests'], {
    cwd: pythonDir,
    env: { PYTHONPATH: join(pythonDir, 'src'), BVV_REPO_ROOT: root, BVV_SHARED_DATA: process.env.BVV_SHARED_DATA ?? join(root, '..', 'shared', 'data') },
  });
  const xml = existsSync(junit) ? readFileSync(junit, 'utf8') : '';
  for (const match of xml.matchAll(/<testcase classname="([^"]*)" name="([^"]*)"[^>]*?(\/>|>([\s\S]*?)<\/testcase>)/g)) {
    const body = match[4] ?? '';
    const name = `pytest ${match[1]}.${match[2]}`;
    if (/<skipped/.test(body)) results.push({ name, ok: null });
    else if (/<(failure|error)/.test(body)) results.push({ name, ok: false, message: /message="([^"]*)"/.exec(body)?.[1] ?? 'failed' });
    else results.push({ name, ok: true });
  }
  if (result.code !== 0 && !results.some((r) => r.ok === false)) record('pytest runs', false, result.out.slice(-1500));
});

// --- JupyterLab ---------------------------------------------------------------------------------------

function writeKernel(dataDir, name, pythonPath, extraEnv) {
  const dir = join(dataDir, 'kernels', name);
  mkdirSync(dir, { recursive: true });
  writeFileSync(
    join(dir, 'kernel.json'),
    JSON.stringify({ argv: [pythonPath, '-m', 'ipykernel_launcher', '-f', '{connection_file}'], display_name: name, language: 'python', env: extraEnv }),
  );
}

/** JupyterLab on 127.0.0.1 with a random token, every Jupyter folder under the temporary work folder. */
async function startJupyterLab(notebookDir) {
  const port = await freePort();
  const token = newToken();
  const home = join(work, 'jupyter');
  const settings = join(home, 'lab-settings');
  // No news notification over the notebook (and no request for it).
  mkdirSync(join(settings, '@jupyterlab', 'apputils-extension'), { recursive: true });
  writeFileSync(join(settings, '@jupyterlab', 'apputils-extension', 'notification.jupyterlab-settings'), JSON.stringify({ fetchNews: 'false', checkForUpdates: false }));
  const jupyterEnv = {
    JUPYTER_CONFIG_DIR: join(home, 'config'),
    JUPYTER_DATA_DIR: join(home, 'data'),
    JUPYTER_RUNTIME_DIR: join(home, 'runtime'),
    JUPYTERLAB_SETTINGS_DIR: settings,
    JUPYTERLAB_WORKSPACES_DIR: join(home, 'workspaces'),
    IPYTHONDIR: join(home, 'ipython'),
    JUPYTER_PLATFORM_DIRS: '1',
    PYTHONPATH: '',
  };
  const args = [
    '-m', 'jupyterlab', '--no-browser',
    '--ServerApp.ip=127.0.0.1', `--ServerApp.port=${port}`, '--ServerApp.port_retries=0',
    `--IdentityProvider.token=${token}`, `--ServerApp.root_dir=${notebookDir}`,
    '--LabApp.expose_app_in_browser=True',
    // CI and this machine run as root; Jupyter refuses that without the flag.
    ...(process.getuid?.() === 0 ? ['--allow-root'] : []),
  ];
  const child = spawn(py, args, { cwd: notebookDir, env: { ...process.env, ...jupyterEnv }, stdio: ['ignore', 'pipe', 'pipe'], detached: true });
  let logText = '';
  child.stdout.on('data', (c) => (logText += c));
  child.stderr.on('data', (c) => (logText += c));
  const base = `http://127.0.0.1:${port}`;
  const deadline = Date.now() + SERVER_START_TIMEOUT_MS;
  while (Date.now() < deadline) {
    if (child.exitCode !== null) throw new Error(`JupyterLab exited:\n${logText.slice(-2000)}`);
    try {
      const response = await fetch(`${base}/api/status?token=${token}`);
      if (response.ok) break;
    } catch {
      // not listening yet
    }
    await new Promise((r) => setTimeout(r, 300));
  }
  if (Date.now() >= deadline) throw new Error(`JupyterLab did not answer within ${SERVER_START_TIMEOUT_MS / 1000} s:\n${logText.slice(-2000)}`);
  const stop = async () => {
    if (child.exitCode !== null) return;
    process.kill(-child.pid, 'SIGTERM');
    const exited = new Promise((r) => child.once('close', r));
    const timer = setTimeout(() => process.kill(-child.pid, 'SIGKILL'), 10_000);
    await exited;
    clearTimeout(timer);
  };
  const kill = () => {
    try {
      if (child.exitCode === null) process.kill(-child.pid, 'SIGKILL');
    } catch {
      // gone
    }
  };
  process.on('exit', kill);
  for (const signal of ['SIGINT', 'SIGTERM', 'SIGHUP']) {
    process.on(signal, () => {
      console.error(`test-python: ${signal}, stopping JupyterLab`);
      kill();
      rmSync(work, { recursive: true, force: true });
      process.exit(130);
    });
  }
  return { base, token, dataDir: jupyterEnv.JUPYTER_DATA_DIR, stop, log: () => logText };
}

// --- 3. The wheel, built and installed into a fresh virtual environment while the source notebook runs --

/** `python -m build`, then `pip install` of the wheel into a new venv; resolves the venv folder or null. */
async function prepareWheel() {
  const wheel = await timed('wheel build', async () => {
    const dist = join(work, 'dist');
    // --no-isolation: the pinned hatchling of the test venv (`python -m build` alone fetches hatchling into an isolated env).
    const built = await run(py, ['-m', 'build', '--wheel', '--no-isolation', '--outdir', dist, pythonDir], { quiet: true });
    const file = existsSync(dist) ? readdirSync(dist).find((f) => f.endsWith('.whl')) : undefined;
    if (built.code !== 0 || !file) {
      record('python -m build builds the wheel', false, built.out.slice(-1500));
      return null;
    }
    const listing = await run(py, ['-m', 'zipfile', '-l', join(dist, file)], { quiet: true });
    const has = (name) => listing.out.includes(`brain_volume_viewer/static/${name}`);
    const ok = has('widget.js') && has('attributes.json');
    record('python -m build builds the wheel, with static/widget.js and attributes.json', ok, listing.out.slice(0, 1500));
    return ok ? join(dist, file) : null;
  });
  if (!wheel) return null;
  return timed('wheel venv', async () => {
    const dir = WHEEL_VENV;
    const made = await run(python, ['-m', 'venv', dir], { quiet: true });
    // The wheel pulls its own dependencies (anywidget, nibabel, numpy, ...) from the index; ipykernel runs the notebook.
    const pip = made.code === 0
      ? await run(venvPython(dir), ['-m', 'pip', 'install', '--disable-pip-version-check', '--no-compile', '-q', wheel, 'ipykernel', '-c', CONSTRAINTS], { quiet: true })
      : made;
    record('pip install of the wheel into a fresh virtual environment', pip.code === 0, pip.out.slice(-1500));
    return pip.code === 0 ? dir : null;
  });
}

/** Where the wheel is installed (its kernel is registered before JupyterLab lists kernels, see below). */
const WHEEL_VENV = join(work, 'wheel-venv');
const wheelVenv = prepareWheel();

// --- 4. JupyterLab: the notebook on the source tree, then on the installed wheel ------------------------

const notebookDir = join(work, 'notebooks');
mkdirSync(notebookDir, { recursive: true });
// The notebooks name their data as a person would, relative to the notebook: data/ is the demo's data.
symlinkSync(dirname(VOLUME), join(notebookDir, 'data'));
const [volumeInNotebook, tractsInNotebook] = [VOLUME, TRACTS].map((p) => `data/${basename(p)}`);
let server = null;
try {
  server = await timed('JupyterLab start', () => startJupyterLab(notebookDir));
  log(`test-python: JupyterLab at ${server.base}`);
} catch (error) {
  record('JupyterLab starts', false, error.message);
}

if (server) {
  writeKernel(server.dataDir, 'bvv-source', py, { PYTHONPATH: join(pythonDir, 'src') });
  // Both kernels before the first page asks for the kernel list: a kernel registered later was not
  // always seen under load, and the wheel's notebook then ran in the server's default kernel.
  writeKernel(server.dataDir, 'bvv-wheel', venvPython(WHEEL_VENV), {});
  // BVV_PYTHON_SCREENSHOT=<png>: a larger widget, and the notebook's picture copied there (docs/images/).
  const size = process.env.BVV_PYTHON_SCREENSHOT ? DOCS_WIDGET_SIZE : TEST_WIDGET_SIZE;
  writeNotebook(join(notebookDir, 'source.ipynb'), { kernel: 'bvv-source', volume: volumeInNotebook, tracts: tractsInNotebook, size });
  const screenshot = join(outDir, 'jupyterlab.png');
  await timed('notebook (source)', async () => {
    try {
      const checks = await runNotebookChecks({ base: server.base, token: server.token, notebook: 'source.ipynb', prefix: 'source', outDir, full: true, screenshot, size, log });
      results.push(...checks);
      if (process.env.BVV_PYTHON_SCREENSHOT && existsSync(screenshot)) copyFileSync(screenshot, process.env.BVV_PYTHON_SCREENSHOT);
      details.push(`images: ${outDir}`);
    } catch (error) {
      record('source: the notebook runs in JupyterLab', false, `${error.message}\n${server.log().slice(-1500)}`);
    }
  });
}

const wheelDir = await wheelVenv;
if (server && wheelDir) {
  writeNotebook(join(notebookDir, 'wheel.ipynb'), { kernel: 'bvv-wheel', volume: volumeInNotebook, tracts: tractsInNotebook });
  await timed('notebook (wheel)', async () => {
    try {
      const checks = await runNotebookChecks({
        base: server.base, token: server.token, notebook: 'wheel.ipynb', prefix: 'wheel', outDir, full: false,
        expectModuleUnder: join(wheelDir, 'lib'), log,
      });
      results.push(...checks);
    } catch (error) {
      record('wheel: the notebook runs in JupyterLab', false, `${error.message}\n${server.log().slice(-1500)}`);
    }
  });
}

if (server) await server.stop();
finish();
