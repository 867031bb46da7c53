import { Gunzip } from 'fflate';
import { concatChunks } from './concat.js';
import { DEFAULT_MAX_BYTES, LoaderError, checkSize, type LoaderOptions } from './errors.js';
import { TRAILING_SLACK_BYTES, UNBOUNDED, beyondDeclaredSize, inflateStepBytes, type SizeGuard } from './size-guard.js';

/** Smallest complete gzip member: 10-byte header, an empty deflate block, 8-byte trailer (CRC32, ISIZE). */
const MIN_GZIP_BYTES = 20;
const TRAILER_BYTES = 8;

/** True if `bytes` starts with the gzip magic 1f 8b. */
export function isGzip(bytes: Uint8Array): boolean {
  return bytes.length >= 2 && bytes[0] === 0x1f && bytes[1] === 0x8b;
}

/** Normalises any byte container to a Uint8Array view (no copy). */
export function asBytes(input: ArrayBuffer | ArrayBufferView): Uint8Array {
  if (input instanceof Uint8Array) return input;
  if (ArrayBuffer.isView(input)) return new Uint8Array(input.buffer, input.byteOffset, input.byteLength);
  return new Uint8Array(input);
}

/**
 * Returns the decompressed bytes when `bytes` is gzip (detected by magic, never by name), else `bytes`.
 * Stops with `too-large` as soon as the output passes the cap, or what the file's header declares
 * (`guard`, see size-guard.ts), so a bomb never allocates far past either: the input is inflated in
 * steps too small to overshoot by more than about one MiB.
 */
export function gunzipIfNeeded(bytes: Uint8Array, options?: LoaderOptions, what = 'the file', guard: SizeGuard = UNBOUNDED): Uint8Array {
  if (!isGzip(bytes)) return bytes;
  if (bytes.length < MIN_GZIP_BYTES) {
    throw new LoaderError('truncated', `${what} starts like gzip but has only ${bytes.length} bytes: the file is truncated.`);
  }
  // NOTE: fflate inflates a whole push before reporting it, so the push size bounds how far past a
  // limit a bomb gets (inflateStepBytes).
  const cap = options?.maxBytes ?? DEFAULT_MAX_BYTES;
  const chunks: Uint8Array[] = [];
  let total = 0;
  let limit = cap;
  let lastMemberStart = 0;
  let ended = false;
  const inflater = new Gunzip((chunk, final) => {
    total += chunk.length;
    checkSize(total, options, `Decompressing ${what}`, total);
    const declared = guard.push(chunk);
    if (total > declared) throw beyondDeclaredSize(what, guard, declared - TRAILING_SLACK_BYTES, total);
    limit = Math.min(cap, declared);
    chunks.push(chunk);
    if (final) ended = true;
  });
  // Concatenated members (bgzip, `cat a.gz b.gz`) each end in their own trailer.
  inflater.onmember = () => {
    lastMemberStart = total;
  };
  try {
    for (let at = 0; at < bytes.length; ) {
      const end = Math.min(bytes.length, at + inflateStepBytes(guard, limit, total));
      inflater.push(bytes.subarray(at, end), end === bytes.length);
      at = end;
    }
  } catch (error) {
    if (error instanceof LoaderError) throw error;
    const message = error instanceof Error ? error.message : String(error);
    if (/unexpected EOF/i.test(message)) {
      throw new LoaderError('truncated', `${what} is gzip-compressed but the compressed stream ends early (${message}).`);
    }
    throw new LoaderError('corrupt', `${what} is gzip-compressed but could not be inflated: ${message}.`);
  }
  if (!ended) {
    throw new LoaderError('truncated', `${what} is gzip-compressed but the compressed stream ends early.`);
  }
  // NOTE: fflate stops at the end of the deflate data and never reads the trailer, so a file cut
  // inside its last 8 bytes would pass; the trailer's ISIZE (length mod 2^32) catches that.
  const trailer = new DataView(bytes.buffer, bytes.byteOffset + bytes.length - TRAILER_BYTES, TRAILER_BYTES);
  const expected = trailer.getUint32(4, true);
  const actual = (total - lastMemberStart) % 2 ** 32;
  if (expected !== actual) {
    throw new LoaderError(
      'truncated',
      `${what} is gzip-compressed but its trailer does not match the data (${actual} bytes inflated, the trailer says ${expected}): the file is truncated or damaged.`,
    );
  }
  return concatChunks(chunks, total);
}

