// A @web/test-runner reporter that writes pass/fail/skip counts per browser to a JSON file,
// so scripts/run-tests.mjs can add every suite and engine into one summary line.
//
// File layout: { "<browser name>": { passed, failed, skipped, files, failures: [{ file, test, message }],
//                                    gl: { unmaskedRenderer, ... } | null } }
// The browser name is the launcher's name (web-test-runner.config.mjs names them Chromium, Firefox, WebKit).
import { writeFileSync } from 'node:fs';
import { relative } from 'node:path';
import { GL_PROBE_FILE, glInfoByBrowser } from './gl-info.mjs';

function countTests(suite, counts, file, path = []) {
  const here = suite?.name ? [...path, suite.name] : path;
  for (const test of suite?.tests ?? []) {
    if (test.skipped) counts.skipped++;
    else if (test.passed) counts.passed++;
    else {
      counts.failed++;
      counts.failures.push({ file, test: [...here, test.name].join(' > '), message: test.error?.message ?? 'failed' });
    }
  }
  for (const child of suite?.suites ?? []) countTests(child, counts, file, here);
}

export function summaryReporter(file) {
  let rootDir = process.cwd();
  return {
    start({ config }) {
      rootDir = config.rootDir ?? rootDir;
    },
    onTestRunFinished({ sessions }) {
      if (!file) return;
      const perBrowser = {};
      for (const session of sessions) {
        const name = session.browser?.name || 'unknown';
        const counts = (perBrowser[name] ??= { passed: 0, failed: 0, skipped: 0, files: 0, failures: [], gl: null });
        const testFile = relative(rootDir, session.testFile);
        const probe = testFile === GL_PROBE_FILE;
        if (!probe) counts.files++;
        const failedBefore = counts.failed;
        countTests(session.testResults, counts, testFile);
        // A file that failed to load or threw outside a test has errors but maybe no failed test.
        // (The GL probe has no tests; if it breaks, that is a failure of the engine set-up.)
        if (!session.passed && (session.errors?.length ?? 0) > 0 && counts.failed === failedBefore) {
          counts.failed++;
          counts.failures.push({ file: testFile, test: probe ? '(GL probe)' : '(file)', message: session.errors.map((e) => e.message).join('; ') });
        }
      }
      for (const [name, counts] of Object.entries(perBrowser)) counts.gl = glInfoByBrowser.get(name) ?? null;
      writeFileSync(file, JSON.stringify(perBrowser, null, 2));
    },
  };
}
