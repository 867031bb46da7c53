// <bvv-roi> attributes (src/tracts/region-attributes.ts): each parsed alone; radius <= 0, a zero box
// size, an unknown mode or shape and non-integer labels are refused, naming the attribute, and keep
// the previous value.
import assert from 'node:assert/strict';
import { test } from 'node:test';
import { DEFAULT_REGION, applyRegionAttributes } from '../../../src/tracts/region-attributes.js';

test('good values parse', () => {
  const { spec, problems } = applyRegionAttributes(DEFAULT_REGION, { shape: 'box', center: '-38 -20 28', radius: 8, size: '4 60 40', mode: 'exclude', labels: '1028 2028 1028', target: ' af ' });
  assert.deepEqual(problems, []);
  assert.deepEqual(spec, { shape: 'box', center: [-38, -20, 28], radiusMm: 8, sizeMm: [4, 60, 40], mode: 'exclude', labels: [1028, 2028], target: 'af' });
});

test('bad values are refused one by one and keep the previous value', () => {
  const start = applyRegionAttributes(DEFAULT_REGION, { radius: 3, size: '1 2 3', labels: '5' }).spec;
  const { spec, problems } = applyRegionAttributes(start, { shape: 'cone', center: '1 2', radius: 0, size: '4 0 4', mode: 'through', labels: '5 x' });
  assert.deepEqual(problems.map((p) => p.attribute), ['shape', 'center', 'radius', 'size', 'mode', 'labels']);
  assert.deepEqual(spec, start);
  assert.equal(applyRegionAttributes(start, { radius: -1 }).spec.radiusMm, 3);
  assert.equal(applyRegionAttributes(start, { labels: '' }).spec.labels, null);
});
