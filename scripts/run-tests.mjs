// npm test: the Node unit suites, then the browser render suites, then one summary line
// "N passed, N failed, N skipped" over every suite and engine.
import { spawn } from 'node:child_process';
import { existsSync, mkdtempSync, readdirSync, readFileSync, rmSync, statSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { dirname, join, relative } from 'node:path';
import { fileURLToPath } from 'node:url';

const root = join(dirname(fileURLToPath(import.meta.url)), '..');
const work = mkdtempSync(join(tmpdir(), 'bvv-test-'));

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

function run(command, args, env = {}) {
  return new Promise((resolve) => {
    const child = spawn(command, args, { cwd: root, stdio: 'inherit', env: { ...process.env, ...env } });
    child.on('exit', (code, signal) => resolve(code ?? (signal ? 1 : 0)));
  });
}

const suites = [];

// 1. Unit tests in Node (loaders, mosaic, camera, geometry).
{
  const tap = join(work, 'unit.tap');
  const files = testFiles(join(root, 'test', 'unit'));
  const code = await run(process.execPath, [
    '--import', 'tsx', '--test',
    '--test-reporter=spec', '--test-reporter-destination=stdout',
    '--test-reporter=tap', `--test-reporter-destination=${tap}`,
    ...files,
  ]);
  const text = existsSync(tap) ? readFileSync(tap, 'utf8') : '';
  const count = (key) => Number(new RegExp(`^# ${key} (\\d+)$`, 'm').exec(text)?.[1] ?? 0);
  const result = { name: 'unit (node)', passed: count('pass'), failed: count('fail') + count('cancelled'), skipped: count('skipped') + count('todo') };
  if (code !== 0 && result.failed === 0) result.failed = 1;
  suites.push(result);
}

// 2. Render and element tests in the browsers.
{
  const summary = join(work, 'render.json');
  const code = await run(join(root, 'node_modules', '.bin', 'web-test-runner'), ['--config', 'web-test-runner.config.mjs'], {
    BVV_SUMMARY_FILE: summary,
  });
  const perBrowser = existsSync(summary) ? JSON.parse(readFileSync(summary, 'utf8')) : {};
  const names = Object.keys(perBrowser);
  for (const name of names) suites.push({ name: `render (${name})`, ...perBrowser[name] });
  if (code !== 0 && !names.some((n) => perBrowser[n].failed > 0)) suites.push({ name: 'render (runner)', passed: 0, failed: 1, skipped: 0 });
}

rmSync(work, { recursive: true, force: true });
const total = { passed: 0, failed: 0, skipped: 0 };
console.log('\nSummary by suite:');
for (const s of suites) {
  console.log(`  ${s.name}: ${s.passed} passed, ${s.failed} failed, ${s.skipped} skipped`);
  total.passed += s.passed;
  total.failed += s.failed;
  total.skipped += s.skipped;
}
console.log(`${total.passed} passed, ${total.failed} failed, ${total.skipped} skipped`);
process.exit(total.failed > 0 ? 1 : 0);
