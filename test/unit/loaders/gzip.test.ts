import assert from 'node:assert/strict';
import { test } from 'node:test';
import { gzipSync } from 'fflate';
import { LoaderError } from '../../../src/loaders/errors.js';
import { gunzipIfNeeded, isGzip } from '../../../src/loaders/gzip.js';
import { DEFLATE_MAX_RATIO, MIN_INFLATE_STEP_BYTES } from '../../../src/loaders/size-guard.js';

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

test('a gzip bomb stops at the cap without inflating the rest: the inflated bytes at refusal say so', () => {
  const bomb = gzipSync(new Uint8Array(64 * 1024 * 1024));
  const cap = 4 * 1024 * 1024;
  let inflated = NaN;
  try {
    gunzipIfNeeded(bomb, { maxBytes: cap });
  } catch (error) {
    assert.equal((error as LoaderError).code, 'too-large');
    inflated = (error as LoaderError).inflatedBytes ?? NaN;
  }
  // One inflate step (at most 256 bytes in, 264 KB out, once the cap is near) past the cap, not 64 MiB.
  assert.ok(inflated > cap && inflated <= cap + MIN_INFLATE_STEP_BYTES * DEFLATE_MAX_RATIO, `inflated ${inflated} bytes with a ${cap}-byte cap`);
});
