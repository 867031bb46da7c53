// Assertions the loader tests share.
import assert from 'node:assert/strict';
import { LoaderError, type LoaderErrorCode } from '../../src/loaders/errors.js';

/** Runs `run`, which must throw a LoaderError with `code` (and a message matching `message`); returns it. */
export function expectLoaderError(run: () => unknown, code: LoaderErrorCode, message?: RegExp): LoaderError {
  let caught: unknown;
  try {
    run();
  } catch (error) {
    caught = error;
  }
  assert.ok(caught instanceof LoaderError, `expected LoaderError '${code}', got ${caught instanceof Error ? `${caught.name}: ${caught.message}` : String(caught)}`);
  assert.equal(caught.code, code, `wrong code; message: ${caught.message}`);
  if (message) assert.match(caught.message, message);
  return caught;
}

/**
 * ArrayBuffer memory (process.memoryUsage().arrayBuffers) that `run` left allocated: its result,
 * or what it failed to free. Garbage not yet collected counts too, so this bounds work from above.
 * The loader tests bound refusals with it ("refused before anything large was allocated") instead of
 * timing them: machines are shared, so a time bound fails on a busy one.
 */
export function arrayBufferGrowth(run: () => unknown): number {
  const before = process.memoryUsage().arrayBuffers;
  try {
    run();
  } catch {
    // The caller asserts on the error separately.
  }
  return process.memoryUsage().arrayBuffers - before;
}

/** Refusals from the header allocate nothing of the size the header claims: far less than this. */
export const REFUSAL_ALLOCATION_BYTES = 1 << 20;
