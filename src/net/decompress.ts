import { LoaderError, checkSize } from '../loaders/errors.js';
import { concatChunks } from '../loaders/concat.js';
import { gunzipIfNeeded, isGzip } from '../loaders/gzip.js';

/**
 * Largest decoded file the element accepts: 1 GiB. A browser tab holding more than that for one
 * layer (plus its GPU copy) is unlikely to survive, and a gzip bomb is refused in a couple of
 * seconds instead of after inflating 2 GiB.
 */
export const ELEMENT_MAX_BYTES = 2 ** 30;
/**
 * Compressed bytes handed to the stream at a time. NOTE: Chromium inflates each input chunk in one
 * task, so one 2 MB chunk of a bomb is 2 GB of work without a break; small chunks let the page run
 * between them and let the cap stop the stream early.
 */
const INPUT_CHUNK_BYTES = 16 << 10;
/**
 * Longest stretch of decompression without giving the page a turn. NOTE: a stream read that is
 * already satisfied resolves as a microtask, so a fast stream never lets timers or input run unless
 * the loop yields to the event loop itself.
 */
const YIELD_EVERY_MS = 30;

/**
 * Decompresses gzip bytes with the browser's DecompressionStream (native zlib, streamed, so the
 * page keeps running while it works), stopping as soon as the output passes `maxBytes`. Other bytes
 * come back unchanged. Where there is no DecompressionStream, or it fails (a truncated or damaged
 * stream, concatenated members), the loaders' own inflater runs and reports the exact error.
 */
export async function decompressIfGzip(bytes: Uint8Array, maxBytes = ELEMENT_MAX_BYTES, what = 'the file'): Promise<Uint8Array> {
  if (!isGzip(bytes)) return bytes;
  if (typeof DecompressionStream === 'undefined') return gunzipIfNeeded(bytes, { maxBytes }, what);
  // The trailer's length (ISIZE). When it is over the cap the stream is a bomb, or truncated so
  // that these bytes are not a trailer at all: inflate without keeping anything, so a bomb is
  // refused without holding (and then collecting) a gigabyte of output.
  const isize = bytes.length >= 4 ? new DataView(bytes.buffer, bytes.byteOffset + bytes.length - 4, 4).getUint32(0, true) : 0;
  const keep = isize <= maxBytes;
  const chunks: Uint8Array[] = [];
  let total = 0;
  try {
    for await (const chunk of inflated(bytes)) {
      total += chunk.length;
      checkSize(total, { maxBytes }, `Decompressing ${what}`);
      if (keep) chunks.push(chunk);
    }
  } catch (error) {
    if (error instanceof LoaderError) throw error;
    // The loaders' inflater tells truncated from corrupt, and reads concatenated members.
    return gunzipIfNeeded(bytes, { maxBytes }, what);
  }
  // A complete stream under the cap whose last four bytes are not its length (concatenated members).
  if (!keep) return gunzipIfNeeded(bytes, { maxBytes }, what);
  return concatChunks(chunks, total);
}

/** The decompressed chunks of a gzip stream, fed to DecompressionStream a little at a time. */
async function* inflated(bytes: Uint8Array): AsyncGenerator<Uint8Array> {
  let at = 0;
  const input = new ReadableStream<BufferSource>({
    pull(controller) {
      if (at >= bytes.length) {
        controller.close();
        return;
      }
      controller.enqueue(bytes.slice(at, at + INPUT_CHUNK_BYTES));
      at += INPUT_CHUNK_BYTES;
    },
  });
  const reader = input.pipeThrough<Uint8Array>(new DecompressionStream('gzip')).getReader();
  let lastYield = performance.now();
  try {
    for (;;) {
      const { done, value } = await reader.read();
      if (done) return;
      yield value;
      if (performance.now() - lastYield > YIELD_EVERY_MS) {
        await new Promise((resolve) => setTimeout(resolve, 0));
        lastYield = performance.now();
      }
    }
  } finally {
    await reader.cancel().catch(() => undefined);
  }
}
