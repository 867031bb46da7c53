import assert from 'node:assert/strict';
import { test } from 'node:test';
import { finiteOr, parseHexColour, parseVector3 } from '../../../src/element/attributes.js';

test('parseVector3 reads "x y z" and falls back on anything else', () => {
  assert.deepEqual(parseVector3('1 -2.5 3', [0, 0, 0]), [1, -2.5, 3]);
  assert.deepEqual(parseVector3('1,2,3', [0, 0, 0]), [1, 2, 3]);
  assert.deepEqual(parseVector3('1 2', [9, 9, 9]), [9, 9, 9]);
  assert.deepEqual(parseVector3('1 2 x', [9, 9, 9]), [9, 9, 9]);
  assert.deepEqual(parseVector3(null, [9, 9, 9]), [9, 9, 9]);
});

test('parseHexColour reads #rgb and #rrggbb', () => {
  assert.deepEqual(parseHexColour('#fff', [0, 0, 0]), [1, 1, 1]);
  assert.deepEqual(parseHexColour('#ff0080', [0, 0, 0]), [1, 0, 128 / 255]);
  assert.deepEqual(parseHexColour('red', [0.5, 0.5, 0.5]), [0.5, 0.5, 0.5]);
});

test('finiteOr replaces NaN and infinities', () => {
  assert.equal(finiteOr(Number('x'), 3), 3);
  assert.equal(finiteOr(Infinity, 3), 3);
  assert.equal(finiteOr(2, 3), 2);
});
