// npm test: the Node unit suites, then the browser render suite in each engine (Chromium, Firefox,
// WebKit), then the Python widget's suite (pytest and a real JupyterLab, scripts/test-python.mjs),
// then one summary line "N passed, N failed, N skipped" over every suite and engine.
//
// Engines: $ENGINES (comma list of chromium, firefox, webkit; default all). Each engine runs in its
// own web-test-runner process, one after another, with what it needs started just for it (an Xvfb
// display, WebKitWebDriver) and stopped afterwards, also on failure and Ctrl-C. An engine that is
// not installed is reported as skipped with the command that installs it; with CI=true it is a
// failure instead. See docs/testing-engines.md.
import { spawn } from 'node:child_process';
import { createHash } from 'node:crypto';
import { existsSync, mkdirSync, mkdtempSync, readdirSync, readFileSync, rmSync, statSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { dirname, join, relative } from 'node:path';
import { fileURLToPath } from 'node:url';
import { ENGINE_IDS, parseEngines, resolveEngine, xauthPath, xvfbPath } from './browsers.mjs';
import { RENDER_OUT } from './save-render-plugin.mjs';
import { killAllServicesNow, startWebKitDriver, startXvfb, stopAllServices } from './test-services.mjs';

const root = join(dirname(fileURLToPath(import.meta.url)), '..');
const work = mkdtempSync(join(tmpdir(), 'bvv-test-'));
const CI = /^(1|true|yes)$/i.test(process.env.CI ?? '');

let selected;
try {
  selected = parseEngines(process.env.ENGINES || ENGINE_IDS.join(','));
} catch (error) {
  console.error(error.message);
  process.exit(2);
}

// A render file named on BVV_RENDER_FILES that does not exist is a mistake, not zero tests.
for (const file of (process.env.BVV_RENDER_FILES ?? '').split(',').filter(Boolean)) {
  if (!/[*?]/.test(file) && !existsSync(join(root, file))) {
    console.error(`BVV_RENDER_FILES: no such file ${file} (the list is comma-separated)`);
    process.exit(2);
  }
}

/** Every *.test.ts under a folder, sorted. */
function testFiles(dir) {
  const out = [];
  for (const name of readdirSync(dir)) {
    const path = join(dir, name);
    if (statSync(path).isDirectory()) out.push(...testFiles(path));
    else if (name.endsWith('.test.ts')) out.push(relative(root, path));
  }
  return out.sort();
}

// --- child processes and clean-up ----------------------------------------------------------------

let current = null; // the test process running now
let interrupted = false;

function run(command, args, env = {}, timeoutMs = 0) {
  return new Promise((resolve) => {
    const child = spawn(command, args, { cwd: root, stdio: 'inherit', env: { ...process.env, ...env } });
    current = child;
    let timedOut = false;
    const timer =
      timeoutMs > 0
        ? setTimeout(() => {
            timedOut = true;
            console.error(`\nrun-tests: ${relative(root, command)} still running after ${timeoutMs / 1000} s, stopping it`);
            child.kill('SIGINT');
            setTimeout(() => child.kill('SIGKILL'), 15000).unref();
          }, timeoutMs)
        : null;
    child.on('error', (error) => {
      console.error(`run-tests: cannot start ${command}: ${error.message}`);
    });
    child.on('close', (code, signal) => {
      if (timer) clearTimeout(timer);
      current = null;
      resolve({ code: code ?? (signal ? 1 : 0), timedOut });
    });
  });
}

async function cleanUp() {
  await stopAllServices();
  rmSync(work, { recursive: true, force: true });
}

for (const signal of ['SIGINT', 'SIGTERM', 'SIGHUP']) {
  process.on(signal, async () => {
    if (interrupted) return;
    interrupted = true;
    console.error(`\nrun-tests: ${signal}, stopping the tests, browsers, WebKitWebDriver and Xvfb`);
    if (current) {
      // A Ctrl-C in the terminal reached the test process too; a kill of this one did not.
      current.kill(signal === 'SIGHUP' ? 'SIGTERM' : signal);
      const child = current;
      const hard = setTimeout(() => child.kill('SIGKILL'), 15000);
      await new Promise((resolve) => (current ? child.once('close', resolve) : resolve()));
      clearTimeout(hard);
    }
    await cleanUp();
    console.error('run-tests: interrupted');
    process.exit(130);
  });
}

/** After a signal, the handler above cleans up and exits: the main flow stops where it is. */
async function haltIfInterrupted() {
  if (interrupted) await new Promise(() => {});
}
process.on('exit', () => {
  killAllServicesNow();
  rmSync(work, { recursive: true, force: true });
});

const suites = [];

// --- 1. Unit tests in Node (loaders, mosaic, camera, geometry) -----------------------------------
// BVV_UNIT=0 leaves them out (to rerun a few render files quickly); the summary then says so.
if (process.env.BVV_UNIT === '0') {
  suites.push({ name: 'unit (node)', passed: 0, failed: 0, skipped: 0, details: ['not run: BVV_UNIT=0'] });
} else {
  const tap = join(work, 'unit.tap');
  const files = testFiles(join(root, 'test', 'unit'));
  const { code } = await run(process.execPath, [
    // A test that hangs fails after 5 minutes instead of holding the run (no test asserts on time).
    '--import', 'tsx', '--test', '--test-timeout=300000',
    '--test-reporter=spec', '--test-reporter-destination=stdout',
    '--test-reporter=tap', `--test-reporter-destination=${tap}`,
    ...files,
  ]);
  await haltIfInterrupted();
  const text = existsSync(tap) ? readFileSync(tap, 'utf8') : '';
  const count = (key) => Number(new RegExp(`^# ${key} (\\d+)$`, 'm').exec(text)?.[1] ?? 0);
  const result = { name: 'unit (node)', passed: count('pass'), failed: count('fail') + count('cancelled'), skipped: count('skipped') + count('todo') };
  if (code !== 0 && result.failed === 0) result.failed = 1;
  suites.push(result);
}

// --- 2. Render and element tests, engine by engine -----------------------------------------------

/*
 * How many tests a skipped engine would have run ("N skipped" in the summary):
 *  1. the most any engine ran in this run (every engine runs the same files), else
 *  2. the count a run on this machine recorded for exactly these test files (same content hash,
 *     kept in node_modules/.cache/brain-volume-viewer/render-test-count.json), else
 *  3. the `it(` calls in the render test files, each counted once: tests made in loops (one `it(`
 *     per scene) make the true number larger, so this is a lower bound and says so.
 */
const COUNT_CACHE = join(root, 'node_modules', '.cache', 'brain-volume-viewer', 'render-test-count.json');

function renderFilesHash() {
  const hash = createHash('sha256').update(process.env.BVV_RENDER_FILES ?? '');
  const walk = (dir) => {
    for (const name of readdirSync(dir).sort()) {
      const path = join(dir, name);
      if (statSync(path).isDirectory()) walk(path);
      else hash.update(relative(root, path)).update(readFileSync(path));
    }
  };
  walk(join(root, 'test', 'render'));
  return hash.digest('hex');
}

function cachedTestCount() {
  try {
    const cache = JSON.parse(readFileSync(COUNT_CACHE, 'utf8'));
    return cache.hash === renderFilesHash() ? cache.count : undefined;
  } catch {
    return undefined;
  }
}

function rememberTestCount(count) {
  try {
    mkdirSync(dirname(COUNT_CACHE), { recursive: true });
    writeFileSync(COUNT_CACHE, JSON.stringify({ hash: renderFilesHash(), count }));
  } catch {
    // a read-only node_modules: no cache
  }
}

function staticTestCount() {
  const files = process.env.BVV_RENDER_FILES
    ? process.env.BVV_RENDER_FILES.split(',').filter((f) => existsSync(join(root, f)))
    : testFiles(join(root, 'test', 'render'));
  let n = 0;
  for (const file of files) n += (readFileSync(join(root, file), 'utf8').match(/(^|[^.\w])it(\.skip|\.only)?\s*\(/g) ?? []).length;
  return n;
}

let display = null; // { env } once Xvfb runs (or the user's $DISPLAY with BVV_USE_DISPLAY=1)

async function ensureDisplay() {
  if (display) return display;
  if (process.env.DISPLAY && (process.env.BVV_USE_DISPLAY === '1' || !xvfbPath())) {
    display = { env: {}, what: `the existing display ${process.env.DISPLAY}` };
    return display;
  }
  const xvfb = await startXvfb({ xvfb: xvfbPath(), xauth: xauthPath(), workDir: work });
  display = { env: xvfb.env, what: `Xvfb ${xvfb.display} (pid ${xvfb.pid})`, stop: xvfb.stop };
  console.log(`run-tests: started Xvfb on ${xvfb.display} (pid ${xvfb.pid})`);
  return display;
}

/**
 * Wall-clock limit of one engine's run, so that a hung browser cannot hold `npm test` for long:
 * $BVV_ENGINE_TIMEOUT_S, else 60 s + 30 s per render test file (150 s for three files, where one
 * engine's run takes 20-30 s on 2 cores without a GPU). A stopped engine counts as a failure.
 */
const ENGINE_TIMEOUT_MS = 1000 * (Number(process.env.BVV_ENGINE_TIMEOUT_S) || 60 + 30 * testFiles(join(root, 'test', 'render')).length);

const engineResults = [];
const renderBin = join(root, 'node_modules', '.bin', 'web-test-runner');

for (const id of selected) {
  const engine = resolveEngine(id);
  const name = `render (${engine.label})`;
  if (engine.via === 'missing') {
    engineResults.push({ id, name, engine, missing: true });
    continue;
  }
  // The render tests save their images in <RENDER_OUT>/<engine>/ (engine = the launcher's name in
  // lower case): start each engine with an empty folder so that no picture is left from an earlier run.
  rmSync(join(RENDER_OUT, id), { recursive: true, force: true });
  const started = Date.now();
  const notes = [];
  const env = { ENGINES: id, BVV_SUMMARY_FILE: join(work, `render-${id}.json`) };
  let setupError = null;
  let result;
  // A run whose browser or driver died before web-test-runner reported anything (no summary at all,
  // not a test failure, not the time limit) is run once more, and the summary says so.
  for (let attempt = 1; attempt <= 2; attempt++) {
    let driver = null;
    try {
      // Headful engines get a display; Playwright's Firefox/WebKit use it too when Xvfb is there.
      if (engine.needsDisplay || (engine.via === 'playwright' && id !== 'chromium' && (xvfbPath() || process.env.DISPLAY))) {
        Object.assign(env, (await ensureDisplay()).env);
        notes.push(`display: ${display.what}`);
      }
      if (id === 'webkit' && engine.via === 'system') {
        driver = await startWebKitDriver({ driver: engine.driverPath, env, workDir: work });
        env.WEBKIT_DRIVER_PORT = String(driver.port);
        console.log(`run-tests: started WebKitWebDriver on 127.0.0.1:${driver.port} (pid ${driver.pid})`);
        notes.push(`WebKitWebDriver 127.0.0.1:${driver.port}`);
      }
    } catch (error) {
      setupError = error.message;
    }
    await haltIfInterrupted();
    if (setupError) {
      result = { code: 1, timedOut: false };
    } else {
      console.log(`\nrun-tests: ${engine.label} (${engine.via}${engine.executablePath ? ` ${engine.executablePath}` : ''})`);
      result = await run(renderBin, ['--config', 'web-test-runner.config.mjs'], env, ENGINE_TIMEOUT_MS);
    }
    await haltIfInterrupted();
    if (driver) {
      await driver.stop();
      console.log(`run-tests: stopped WebKitWebDriver (pid ${driver.pid})`);
    }
    const crashed = !setupError && !result.timedOut && result.code !== 0 && !existsSync(env.BVV_SUMMARY_FILE);
    if (!crashed || attempt === 2) break;
    notes.push(`the first run exited with code ${result.code} before reporting any result; ran again`);
    console.log(`run-tests: ${engine.label} exited with code ${result.code} before reporting any result; running it again`);
  }
  const summaryFile = env.BVV_SUMMARY_FILE;
  const perBrowser = existsSync(summaryFile) ? JSON.parse(readFileSync(summaryFile, 'utf8')) : {};
  const counts = perBrowser[engine.label] ?? Object.values(perBrowser)[0];
  // Other launchers of the same engine (the emulated phone group of Chromium) report on their own line.
  const extras = Object.entries(perBrowser).filter(([label, c]) => label !== engine.label && c !== counts);
  engineResults.push({ id, name, engine, counts, extras, code: result.code, timedOut: result.timedOut, setupError, notes, seconds: (Date.now() - started) / 1000 });
}

if (display?.stop) {
  await display.stop();
  console.log(`run-tests: stopped ${display.what}`);
}

// Tests a skipped (or, in CI, missing) engine would have run: the most any engine ran, else the static count.
const ranCounts = engineResults.filter((r) => r.counts && !r.timedOut && !r.setupError).map((r) => r.counts.passed + r.counts.failed + r.counts.skipped);
let wouldRun;
let wouldRunNote;
if (ranCounts.length) {
  wouldRun = Math.max(...ranCounts);
  wouldRunNote = 'as many as ran in the other engines';
  rememberTestCount(wouldRun);
} else if (engineResults.some((r) => r.missing)) {
  wouldRun = cachedTestCount();
  wouldRunNote = 'as many as an earlier run of these files counted';
  if (wouldRun === undefined) {
    wouldRun = staticTestCount();
    wouldRunNote = 'at least: the it( calls in the test files, loops counted once';
  }
}

for (const r of engineResults) {
  const details = [];
  let suite;
  if (r.missing) {
    const what = `${r.engine.missing}. Install: ${r.engine.install} (or Playwright's browsers: npx playwright-core install ${r.id})`;
    if (CI) {
      suite = { name: r.name, passed: 0, failed: wouldRun, skipped: 0 };
      details.push(`FAILED: not installed, and CI=true requires every engine: ${what}`);
    } else {
      suite = { name: r.name, passed: 0, failed: 0, skipped: wouldRun };
      details.push(`skipped (${wouldRun} tests, ${wouldRunNote}): ${what}`);
    }
  } else {
    const c = r.counts ?? { passed: 0, failed: 0, skipped: 0, failures: [] };
    suite = { name: r.name, passed: c.passed, failed: c.failed, skipped: c.skipped };
    const gl = c.gl;
    const how = r.engine.via === 'playwright' ? `Playwright's ${r.id} ${r.engine.executablePath}` : r.engine.executablePath;
    details.push(`${how}; ${r.seconds.toFixed(1)} s${r.notes.length ? `; ${r.notes.join('; ')}` : ''}`);
    if (gl) {
      const page = gl.viewport ? `; page ${gl.viewport[0]}x${gl.viewport[1]} at devicePixelRatio ${gl.viewport[2]}` : '';
      const platform = gl.platformRenderer ? `; underneath: ${gl.platformRenderer}, ${gl.platformVersion}` : '';
      details.push(
        gl.webgl2 ? `WebGL2: ${gl.unmaskedRenderer ?? gl.renderer} (${gl.unmaskedVendor ?? gl.vendor}; ${gl.version})${platform}${page}` : `no WebGL2 context${page}`,
      );
    }
    if (!r.setupError && r.counts) details.push(`images: ${join(RENDER_OUT, r.id)}`);
    for (const f of c.failures ?? []) details.push(`FAIL ${f.file} > ${f.test}: ${f.message.split('\n')[0]}`);
    if (r.setupError) {
      suite.failed += 1;
      details.push(`FAILED to set up: ${r.setupError}`);
    } else if (r.timedOut) {
      suite.failed += 1;
      details.push(`FAILED: stopped after ${ENGINE_TIMEOUT_MS / 1000} s (BVV_ENGINE_TIMEOUT_S)`);
    } else if (r.code !== 0 && suite.failed === 0) {
      suite.failed = 1;
      details.push(`FAILED: web-test-runner exited with code ${r.code}${r.counts ? '' : ' before reporting any result'}`);
    }
  }
  suite.details = details;
  suites.push(suite);
  for (const [label, c] of r.extras ?? []) {
    suites.push({
      name: `render (${label})`,
      passed: c.passed,
      failed: c.failed,
      skipped: c.skipped,
      details: (c.failures ?? []).map((f) => `FAIL ${f.file} > ${f.test}: ${f.message.split('\n')[0]}`),
    });
  }
}

// --- 3. The Python widget: pytest, a real JupyterLab, the wheel (scripts/test-python.mjs) ------------
// BVV_PYTHON=0 leaves it out. It reports skipped without Python 3, failed with CI=true.
if (process.env.BVV_PYTHON === '0') {
  suites.push({ name: 'python (pytest + JupyterLab)', passed: 0, failed: 0, skipped: 0, details: ['not run: BVV_PYTHON=0'] });
} else {
  const summaryFile = join(work, 'python.json');
  const started = Date.now();
  console.log('\nrun-tests: Python widget (scripts/test-python.mjs)');
  // A hang guard only: a first run on a new machine installs JupyterLab from PyPI (about 2 minutes here).
  const timeoutMs = 1000 * (Number(process.env.BVV_PYTHON_TIMEOUT_S) || 1200);
  const { code, timedOut } = await run(process.execPath, [join(root, 'scripts', 'test-python.mjs')], { BVV_PYTHON_SUMMARY: summaryFile }, timeoutMs);
  await haltIfInterrupted();
  const python = existsSync(summaryFile) ? JSON.parse(readFileSync(summaryFile, 'utf8')) : null;
  const suite = python ?? { passed: 0, failed: 1, skipped: 0, details: [`FAILED: scripts/test-python.mjs exited with code ${code} before reporting`] };
  if (code !== 0 && suite.failed === 0) suite.failed = 1;
  const notes = [`${((Date.now() - started) / 1000).toFixed(1)} s`, ...(suite.details ?? [])];
  if (timedOut) notes.push(`FAILED: stopped after ${timeoutMs / 1000} s (BVV_PYTHON_TIMEOUT_S)`);
  suites.push({ name: 'python (pytest + JupyterLab)', ...suite, details: notes });
}

await cleanUp();

const total = { passed: 0, failed: 0, skipped: 0 };
console.log('\nSummary by suite:');
for (const s of suites) {
  console.log(`  ${s.name}: ${s.passed} passed, ${s.failed} failed, ${s.skipped} skipped`);
  for (const line of s.details ?? []) console.log(`      ${line}`);
  total.passed += s.passed;
  total.failed += s.failed;
  total.skipped += s.skipped;
}
console.log(`${total.passed} passed, ${total.failed} failed, ${total.skipped} skipped`);
process.exit(total.failed > 0 ? 1 : 0);
