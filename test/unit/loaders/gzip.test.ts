import assert from 'node:assert/strict';
import { test } from 'node:test';
import { gzipSync } from 'fflate';
import { LoaderError } from '../../../src/loaders/errors.js';
import { gunzipIfNeeded, isGzip } from '../../../src/loaders/gzip.js';

const payload = new Uint8Array(200_000).map((_, i) => (i * 7919) % 251);

function code(fn: () => unknown): string {
  try {
    fn();
  } catch (error) {
    assert.ok(error instanceof LoaderError, `expected a LoaderError, got ${String(error)}`);
    return error.code;
  }
  return 'no error';
}

test('bytes without the gzip magic pass through untouched', () => {
  assert.equal(gunzipIfNeeded(payload), payload);
  assert.equal(isGzip(payload), false);
});

test('a gzip stream inflates to its payload', () => {
  const gz = gzipSync(payload);
  assert.equal(isGzip(gz), true);
  assert.deepEqual(gunzipIfNeeded(gz), payload);
});

test('concatenated gzip members inflate to the concatenation', () => {
  const a = gzipSync(payload.subarray(0, 70_000));
  const b = gzipSync(payload.subarray(70_000));
  const both = new Uint8Array(a.length + b.length);
  both.set(a);
  both.set(b, a.length);
  assert.deepEqual(gunzipIfNeeded(both), payload);
});

test('a stream cut anywhere, including inside its 8-byte trailer, is truncated', () => {
  const gz = gzipSync(payload);
  for (const cut of [2, 10, 19, 100, gz.length >> 1, gz.length - 9, gz.length - 8, gz.length - 4, gz.length - 1]) {
    assert.equal(code(() => gunzipIfNeeded(gz.subarray(0, cut))), 'truncated', `cut at ${cut} of ${gz.length}`);
  }
});

test('garbage after the gzip header is corrupt', () => {
  const gz = gzipSync(payload);
  const broken = gz.slice();
  broken.fill(0xff, 10, 200);
  assert.match(code(() => gunzipIfNeeded(broken)), /corrupt|truncated/);
});

test('a gzip bomb stops at the cap without inflating the rest', () => {
  const bomb = gzipSync(new Uint8Array(64 * 1024 * 1024));
  const start = performance.now();
  assert.equal(code(() => gunzipIfNeeded(bomb, { maxBytes: 4 * 1024 * 1024 })), 'too-large');
  assert.ok(performance.now() - start < 2000, 'the cap is checked while inflating, not after');
});
