// npm run test:mutations: is every small mistake in the rendering code caught by a render test?
//
// Applies each mutation below, one at a time, to a temporary copy of the repository (the files git
// tracks or would track, plus the built bundles; node_modules linked), runs the render suite there in Chromium
// (SwiftShader: one engine is enough to see whether a test notices, and the mutations are the
// same code in every engine), and reports which test files fail. The working tree is never
// modified, so Ctrl-C (or a crash) cannot leave it mutated; the copy is removed on exit.
//
//   npm run test:mutations                      # every mutation, after an unmutated baseline run
//   npm run test:mutations -- --only=camera-distance,opacity-factor
//   npm run test:mutations -- --files=test/render/raycast.test.ts --no-baseline
//   npm run test:mutations -- --check            # only check that every mutation still applies
//
// Tests that already fail without a mutation are listed and not counted. Exits 1 when a mutation is
// caught by no test. Not part of `npm test`: each mutation runs the whole render suite (about four
// minutes in Chromium on a 2-core machine without a GPU).
import { spawn, execFileSync } from 'node:child_process';
import { cpSync, existsSync, mkdirSync, mkdtempSync, readFileSync, rmSync, symlinkSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { MUTATIONS } from './mutation-list.mjs';

const root = join(dirname(fileURLToPath(import.meta.url)), '..');


function option(name) {
  const arg = process.argv.find((a) => a.startsWith(`--${name}=`));
  return arg ? arg.slice(name.length + 3) : null;
}
const only = option('only')?.split(',') ?? null;
const checkOnly = process.argv.includes('--check');
const files = option('files');
const baseline = !process.argv.includes('--no-baseline');
const selected = MUTATIONS.filter((m) => !only || only.includes(m.name));
if (only && selected.length !== only.length) {
  console.error(`unknown mutation in --only; known: ${MUTATIONS.map((m) => m.name).join(', ')}`);
  process.exit(2);
}

const work = mkdtempSync(join(tmpdir(), 'bvv-mutations-'));
let child = null;
let interrupted = false;
function cleanUp() {
  rmSync(work, { recursive: true, force: true });
}
for (const signal of ['SIGINT', 'SIGTERM', 'SIGHUP']) {
  process.on(signal, () => {
    if (interrupted) return;
    interrupted = true;
    console.error(`\nmutations: ${signal}, stopping the test run and removing ${work}`);
    if (!child) process.exit(130);
    child.kill('SIGINT');
    // The exit handler removes the copy; web-test-runner gets a moment to close its browser.
    setTimeout(() => process.exit(130), 10000).unref();
  });
}
process.on('exit', cleanUp);

/**
 * The repository as it is now, copied once (the files git tracks or would track, and dist/): every
 * mutation starts from this snapshot, so editing the working tree during a run changes nothing.
 */
const pristine = join(work, 'pristine');
function snapshotRepository() {
  const listed = execFileSync('git', ['ls-files', '-co', '--exclude-standard', '-z'], { cwd: root, encoding: 'utf8' }).split('\0').filter(Boolean);
  for (const file of listed) {
    if (file === 'node_modules' || file.startsWith('node_modules/') || !existsSync(join(root, file))) continue;
    mkdirSync(dirname(join(pristine, file)), { recursive: true });
    cpSync(join(root, file), join(pristine, file));
  }
  // The built bundles, as they are (git ignores them): the embedding tests load them. They are not
  // rebuilt with a mutation; the tests that import the sources see it.
  for (const built of ['dist', ...['react', 'vue', 'svelte'].map((name) => `docs/examples/${name}/dist`)]) {
    if (existsSync(join(root, built))) cpSync(join(root, built), join(pristine, built), { recursive: true });
  }
}

/** A copy of the snapshot at `dir`, with the mutation (if any) applied. */
function copyRepository(dir, mutation) {
  cpSync(pristine, dir, { recursive: true });
  symlinkSync(join(root, 'node_modules'), join(dir, 'node_modules'));
  if (!mutation) return;
  const path = join(dir, mutation.file);
  const text = readFileSync(path, 'utf8');
  const count = text.split(mutation.find).length - 1;
  if (count !== 1) throw new Error(`${mutation.name}: "${mutation.find}" occurs ${count} times in ${mutation.file}; update the mutation`);
  writeFileSync(path, text.replace(mutation.find, mutation.replace));
}

/**
 * Runs the render suite in `dir` in Chromium (web-test-runner directly: Chromium needs no display or
 * driver); resolves to the failing tests ("file > suite > test") from the summary reporter's file.
 */
function runRenderSuite(dir, label) {
  const summaryFile = join(work, `summary-${label}.json`);
  return new Promise((resolve) => {
    const env = {
      ...process.env,
      ENGINES: 'chromium',
      BVV_GL_PROBE: '0',
      BVV_SUMMARY_FILE: summaryFile,
      BVV_RENDER_OUT: join(work, `renders-${label}`),
      ...(files ? { BVV_RENDER_FILES: files } : {}),
    };
    delete env.CI;
    child = spawn(process.execPath, [join(dir, 'node_modules/@web/test-runner/dist/bin.js'), '--config', 'web-test-runner.config.mjs'], {
      cwd: dir,
      env,
      stdio: ['ignore', 'pipe', 'pipe'],
    });
    let out = '';
    child.stdout.on('data', (d) => (out += d));
    child.stderr.on('data', (d) => (out += d));
    child.on('close', (code) => {
      child = null;
      if (interrupted) process.exit(130);
      const perBrowser = existsSync(summaryFile) ? JSON.parse(readFileSync(summaryFile, 'utf8')) : {};
      const tests = new Set();
      let passed = 0;
      let failed = 0;
      for (const counts of Object.values(perBrowser)) {
        passed += counts.passed;
        failed += counts.failed;
        for (const f of counts.failures) tests.add(`${String(f.file).replace(/^.*?(?=test\/)/, '')} > ${f.test}`);
      }
      const summary = existsSync(summaryFile) ? `${passed} passed, ${failed} failed` : `no results (exit ${code}): ${out.trim().split('\n').slice(-3).join(' / ')}`;
      resolve({ code, tests, summary });
    });
  });
}

const started = Date.now();
snapshotRepository();
if (checkOnly) {
  // Each mutation's text must still be in its file exactly once.
  const stale = selected.filter((m) => readFileSync(join(pristine, m.file), 'utf8').split(m.find).length - 1 !== 1);
  for (const m of selected) console.log(`${stale.includes(m) ? 'STALE' : 'ok   '} ${m.name} (${m.file})`);
  process.exit(stale.length ? 1 : 0);
}
const results = [];
/** Tests that fail without any mutation: not counted for any mutation (reported). */
let baselineFailures = new Set();
if (baseline) {
  const dir = join(work, 'baseline');
  copyRepository(dir, null);
  process.stdout.write('baseline (no mutation) ... ');
  const r = await runRenderSuite(dir, 'baseline');
  rmSync(dir, { recursive: true, force: true });
  console.log(r.summary);
  if (r.tests.size === 0 && r.code !== 0) {
    console.log(`the unmutated render suite did not run (exit ${r.code}): fix that first`);
    process.exit(1);
  }
  baselineFailures = r.tests;
  for (const t of baselineFailures) console.log(`  fails without a mutation too, not counted below: ${t}`);
}
/** Failing tests by file, without the baseline's. */
function byFile(tests) {
  const files = new Map();
  for (const t of tests) {
    if (baselineFailures.has(t)) continue;
    const file = t.split(' > ')[0];
    files.set(file, (files.get(file) ?? 0) + 1);
  }
  return files;
}
for (const mutation of selected) {
  const dir = join(work, mutation.name);
  copyRepository(dir, mutation);
  process.stdout.write(`${mutation.name} ... `);
  const r = await runRenderSuite(dir, mutation.name);
  rmSync(dir, { recursive: true, force: true });
  const failing = byFile(r.tests);
  // A run that failed without naming a failing test (a mutation that breaks the build) says nothing.
  const broken = r.tests.size === 0 && r.code !== 0;
  results.push({ mutation, broken, failing, ...r });
  console.log(failing.size ? `caught by ${[...failing].map(([f, n]) => `${f.replace('test/render/', '')} (${n})`).join(', ')}` : broken ? `RUN FAILED (${r.summary})` : `NOT CAUGHT (${r.summary})`);
}

const minutes = ((Date.now() - started) / 60000).toFixed(0);
console.log(`\nMutations of the rendering code, render suite in Chromium (${files ?? 'every render test file'}), ${minutes} min:\n`);
console.log('| mutation | what | failing test files (failing tests) |');
console.log('|---|---|---|');
for (const r of results) {
  const caught = r.failing.size ? [...r.failing].map(([f, n]) => `${f.replace('test/render/', '')} (${n})`).join(', ') : r.broken ? `**run failed**: ${r.summary}` : '**not caught**';
  // A | inside a cell would end it in Markdown.
  console.log(`| \`${r.mutation.name}\` | ${r.mutation.what.replaceAll('|', '\\|')} (\`${r.mutation.file}\`) | ${caught} |`);
}
const survivors = results.filter((r) => r.failing.size === 0);
console.log(survivors.length ? `\n${survivors.length} of ${results.length} mutations caught by no test: ${survivors.map((r) => r.mutation.name).join(', ')}` : `\nall ${results.length} mutations caught`);
process.exit(survivors.length ? 1 : 0);
