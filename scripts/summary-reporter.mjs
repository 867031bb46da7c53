// A @web/test-runner reporter that writes pass/fail/skip counts per browser to a JSON file,
// so scripts/run-tests.mjs can add every suite and engine into one summary line.
import { writeFileSync } from 'node:fs';

function countTests(suite, counts) {
  for (const test of suite?.tests ?? []) {
    if (test.skipped) counts.skipped++;
    else if (test.passed) counts.passed++;
    else counts.failed++;
  }
  for (const child of suite?.suites ?? []) countTests(child, counts);
}

export function summaryReporter(file) {
  return {
    onTestRunFinished({ sessions }) {
      if (!file) return;
      const perBrowser = {};
      for (const session of sessions) {
        const name = session.browser?.name ?? 'unknown';
        const counts = (perBrowser[name] ??= { passed: 0, failed: 0, skipped: 0, files: 0 });
        counts.files++;
        countTests(session.testResults, counts);
        // A file that failed to load or threw outside a test has errors but maybe no failed test.
        if (!session.passed && (session.errors?.length ?? 0) > 0) counts.failed++;
      }
      writeFileSync(file, JSON.stringify(perBrowser, null, 2));
    },
  };
}
