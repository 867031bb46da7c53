// npm run test:mutations is not part of npm test, so a change to the sources could leave one of its
// mutations without the text it replaces and the script would only say so when run. This keeps the
// list applicable: every mutation finds its text exactly once in its file.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
// @ts-expect-error: a plain .mjs script without type declarations.
import { MUTATIONS } from '../../scripts/mutation-list.mjs';

const root = join(import.meta.dirname, '..', '..');

test('every mutation of npm run test:mutations still applies (its text occurs once in its file)', () => {
  const list = MUTATIONS as { name: string; file: string; find: string; replace: string }[];
  assert.ok(list.length >= 10, `${list.length} mutations`);
  for (const m of list) {
    const occurrences = readFileSync(join(root, m.file), 'utf8').split(m.find).length - 1;
    assert.equal(occurrences, 1, `${m.name}: "${m.find}" occurs ${occurrences} times in ${m.file}`);
    assert.notEqual(m.replace, m.find, `${m.name} changes nothing`);
  }
});
