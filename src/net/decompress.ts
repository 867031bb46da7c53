import { concatChunks } from '../loaders/concat.js';
import { LoaderError } from '../loaders/errors.js';
import { gunzipIfNeeded, isGzip } from '../loaders/gzip.js';
import { UNBOUNDED, type SizeGuard } from '../loaders/size-guard.js';
import { InflateBound, inflatedChunks } from '../loaders/stream/gzip-stream.js';

/**
 * Largest decoded file the element accepts: 1 GiB. A browser tab holding more than that for one
 * layer (plus its GPU copy) is unlikely to survive. Formats whose header declares their length are
 * stopped much earlier, just past that length (src/loaders/size-guard.ts).
 */
export const ELEMENT_MAX_BYTES = 2 ** 30;

export interface DecompressOptions {
  /** Refuse more decoded bytes than this (`too-large`); ELEMENT_MAX_BYTES by default. */
  maxBytes?: number;
  /** Names the file in messages ("the volume"). */
  what?: string;
  /** Makes the guard that bounds the stream by what the file's header declares (see size-guard.ts); none by default. */
  guard?: () => SizeGuard;
}

/**
 * Decompresses gzip bytes with the browser's DecompressionStream (native zlib, streamed, so the
 * thread keeps running while it works), stopping as soon as the output passes `maxBytes` or what the
 * file's header declares; the input goes in in steps too small to overshoot either by more than a
 * few hundred KB. Other bytes come back unchanged. Where there is no DecompressionStream, or it fails
 * (a truncated or damaged stream, concatenated members), the loaders' own inflater runs with the same
 * limits and reports the exact error. Works on the page and in the parse worker.
 */
export async function decompressIfGzip(bytes: Uint8Array, options: DecompressOptions = {}): Promise<Uint8Array> {
  if (!isGzip(bytes)) return bytes;
  const maxBytes = options.maxBytes ?? ELEMENT_MAX_BYTES;
  const what = options.what ?? 'the file';
  const newGuard = options.guard ?? (() => UNBOUNDED);
  // The loaders' inflater, with a guard of its own (guards keep state).
  const fallback = () => gunzipIfNeeded(bytes, { maxBytes }, what, newGuard());
  if (typeof DecompressionStream === 'undefined') return fallback();
  const bound = new InflateBound(maxBytes, what, newGuard());
  // The trailer's length (ISIZE). When it is over the cap the stream is a bomb of a format that
  // declares no length, or truncated so that these bytes are not a trailer at all: inflate without
  // keeping anything, so it is refused without holding (and then collecting) a gigabyte of output.
  const isize = new DataView(bytes.buffer, bytes.byteOffset + bytes.length - 4, 4).getUint32(0, true);
  const keep = isize <= maxBytes;
  const chunks: Uint8Array[] = [];
  try {
    for await (const chunk of inflatedChunks([bytes], () => bound.step())) {
      bound.add(chunk);
      if (keep) chunks.push(chunk);
    }
  } catch (error) {
    if (error instanceof LoaderError) throw error;
    // The loaders' inflater tells truncated from corrupt, and reads concatenated members.
    return fallback();
  }
  // NOTE: DecompressionStream reads one gzip member; a complete stream whose last four bytes are
  // not its length holds concatenated members (bgzip), which the loaders' inflater reads.
  if (!keep || isize !== bound.inflated % 2 ** 32) return fallback();
  return concatChunks(chunks, bound.inflated);
}
