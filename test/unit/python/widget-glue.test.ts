// The Python widget's front-end helpers that run without a page: JSON-safe event details, the
// attribute table build step. (Several tract sources become one root layer each: the JupyterLab checks.)
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { test } from 'node:test';
import { jsonSafe, MAX_DETAIL_ARRAY } from '../../../python/js/events.js';
// @ts-expect-error: a plain .mjs build script without types
import { reduceManifest } from '../../../scripts/build-python-static.mjs';
import { REPO_ROOT } from '../../helpers/shared-data.js';

test('event details become JSON values', () => {
  const detail = {
    layer: 'tracts',
    point: new Float32Array([1.5, 2, 3]),
    big: new Uint8Array(MAX_DETAIL_ARRAY + 5),
    nested: { n: Number.NaN, f: () => 1, b: 10n },
  };
  const safe = jsonSafe(detail) as Record<string, unknown>;
  assert.deepEqual(safe.point, [1.5, 2, 3]);
  assert.equal((safe.big as unknown[]).length, MAX_DETAIL_ARRAY);
  assert.deepEqual(safe.nested, { n: null, b: 10 });
  assert.equal(JSON.stringify(JSON.parse(JSON.stringify(safe))), JSON.stringify(safe));
});

test('the attribute table resolves types and constant defaults from the manifest', () => {
  const manifest = {
    modules: [
      {
        declarations: [
          {
            kind: 'class',
            customElement: true,
            tagName: 'brain-volume-viewer',
            attributes: [
              { name: 'opacity', fieldName: 'opacity', default: 'DEFAULT_OPACITY' },
              { name: 'min-tract-length', fieldName: 'minTractLength', type: { text: 'number' }, default: '0' },
              { name: 'renderer', fieldName: 'renderer', type: { text: 'RendererRequest' }, default: "'auto'" },
              { name: 'tract-detail', fieldName: 'tractDetail', type: { text: "'auto' | 'full'" }, default: "'auto'" },
              { name: 'crossorigin', fieldName: 'crossorigin', type: { text: "'anonymous' | 'use-credentials' | null" }, default: 'null' },
              { name: 'controls', fieldName: 'controls', type: { text: 'boolean' }, default: 'false' },
            ],
          },
        ],
      },
    ],
  };
  const table = reduceManifest(manifest, { DEFAULT_OPACITY: 6 }, '1.2.3');
  assert.deepEqual(
    table.attributes.map((a: { attribute: string; type: string; nullable: boolean; default: unknown }) => [a.attribute, a.type, a.nullable, a.default]),
    [
      ['opacity', 'number', false, 6],
      ['min-tract-length', 'number', false, 0],
      ['renderer', 'string', false, 'auto'],
      ['tract-detail', 'string', false, 'auto'],
      ['crossorigin', 'string', true, null],
      ['controls', 'boolean', false, false],
    ],
  );
  assert.throws(() => reduceManifest({ modules: [{ declarations: [{ kind: 'class', customElement: true, tagName: 'brain-volume-viewer', attributes: [{ name: 'x', default: 'UNKNOWN' }] }] }] }, {}, '0'), /cannot resolve the default/);
});

test('the built attribute table lists every attribute of custom-elements.json', () => {
  const manifest = JSON.parse(readFileSync(join(REPO_ROOT, 'custom-elements.json'), 'utf8'));
  const built = JSON.parse(readFileSync(join(REPO_ROOT, 'python/src/brain_volume_viewer/static/attributes.json'), 'utf8'));
  const element = manifest.modules.flatMap((m: { declarations?: unknown[] }) => m.declarations ?? []).find((d: { tagName?: string }) => d.tagName === 'brain-volume-viewer');
  assert.deepEqual(
    built.attributes.map((a: { attribute: string }) => a.attribute),
    element.attributes.map((a: { name: string }) => a.name),
  );
});
