// Gzip through the platform's DecompressionStream in bounded steps, for a whole file already in
// memory (src/net/decompress.ts) and for a download still arriving (streamTractogram): the
// compressed bytes go in `step()` bytes at a time, so the output cannot pass the cap or what the
// file's header declares (src/loaders/size-guard.ts) by more than a few hundred KB.
import { LoaderError, checkSize } from '../errors.js';
import { TRAILING_SLACK_BYTES, UNBOUNDED, beyondDeclaredSize, inflateStepBytes, type SizeGuard } from '../size-guard.js';

/**
 * Longest stretch of decompression without giving the thread a turn. NOTE: a stream read that is
 * already satisfied resolves as a microtask, so a fast stream never lets timers or input run unless
 * the loop yields to the event loop itself.
 */
const YIELD_EVERY_MS = 30;
/** What inflaters say of damaged (not merely cut) deflate data: zlib's messages, Chromium's and Firefox's wrappers. */
const DAMAGED_DATA = /invalid|incorrect|unknown compression|header check|not valid|corrupt|junk/i;
/** Most output read out of an inflater stopped early before it is cancelled. */
const DRAIN_MAX_BYTES = 4 << 20;
/** Bytes of the gzip trailer (CRC-32, ISIZE). */
const TRAILER_BYTES = 8;

/** Counts inflated bytes against the cap and the header's claim; throws `too-large` past either. */
export class InflateBound {
  inflated = 0;
  limit: number;
  constructor(
    private readonly maxBytes: number,
    private readonly what: string,
    private readonly guard: SizeGuard,
  ) {
    this.limit = maxBytes;
  }

  /** Takes the next inflated chunk (throws a LoaderError when it goes past a bound). */
  add(chunk: Uint8Array): void {
    this.inflated += chunk.length;
    checkSize(this.inflated, { maxBytes: this.maxBytes }, `Decompressing ${this.what}`, this.inflated);
    const declared = this.guard.push(chunk);
    if (this.inflated > declared) throw beyondDeclaredSize(this.what, this.guard, declared - TRAILING_SLACK_BYTES, this.inflated);
    this.limit = Math.min(this.maxBytes, declared);
  }

  /** Compressed bytes to hand the inflater next. */
  step(): number {
    return inflateStepBytes(this.guard, this.limit, this.inflated);
  }
}

/** Where a pull-based stream of compressed chunks is: the bytes given out, the last 8 of them, whether it ended. */
interface InputState {
  given: number;
  ended: boolean;
  last: Uint8Array;
}

/**
 * The decompressed chunks of gzip bytes from `source`, fed to DecompressionStream `step()` bytes at a
 * time (NOTE: Chromium inflates each input chunk in one task, so a large chunk of a bomb is a long
 * stretch of work without a break and a large overshoot; small steps let the thread run and the
 * limits stop the stream early). `input` tracks what went in.
 */
export async function* inflatedChunks(
  source: AsyncIterable<Uint8Array> | Iterable<Uint8Array>,
  step: () => number,
  input: InputState = { given: 0, ended: false, last: new Uint8Array(0) },
): AsyncGenerator<Uint8Array> {
  const iterator = (Symbol.asyncIterator in source ? source[Symbol.asyncIterator]() : source[Symbol.iterator]()) as AsyncIterator<Uint8Array> | Iterator<Uint8Array>;
  let current: Uint8Array = new Uint8Array(0);
  let at = 0;
  // Set when the consumer stops early: no more input goes in; `waiting` while input is awaited.
  let stopped = false;
  let waiting = false;
  const stream = new ReadableStream<BufferSource>(
    {
      async pull(controller) {
        if (stopped) {
          controller.close();
          return;
        }
        while (at >= current.length) {
          waiting = true;
          const next = await Promise.resolve(iterator.next()).finally(() => (waiting = false));
          if (next.done) {
            input.ended = true;
            controller.close();
            return;
          }
          current = next.value;
          at = 0;
        }
        const end = Math.min(current.length, at + step());
        const piece = current.slice(at, end);
        at = end;
        input.given += piece.length;
        input.last = keepLast(input.last, piece, TRAILER_BYTES);
        controller.enqueue(piece);
      },
    },
    // No read-ahead: each step is sized from what came out of the previous ones.
    { highWaterMark: 0 },
  );
  const reader = stream.pipeThrough<Uint8Array>(new DecompressionStream('gzip')).getReader();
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
    stopped = true;
    // NOTE: cancelling while the inflater still has output in flight makes Node's DecompressionStream
    // enqueue on a closed controller and throw outside any promise (ERR_INVALID_STATE). With the
    // input stopped, what is left is at most a step or two of output: read it out instead. Input
    // still awaited (a stalled download) is not waited for: the inflater is idle then.
    if (waiting) await reader.cancel().catch(() => undefined);
    else await drain(reader);
    try {
      await iterator.return?.();
    } catch {
      // the source's own clean-up failed: nothing more to release
    }
  }
}

/**
 * Reads out what the inflater still gives, at most DRAIN_MAX_BYTES (then cancels: WebKit's inflater
 * can have far more of a bomb's output ready, and reads that resolve at once would starve the page).
 */
async function drain(reader: ReadableStreamDefaultReader<Uint8Array>): Promise<void> {
  let drained = 0;
  try {
    for (;;) {
      const { done, value } = await reader.read();
      if (done) return;
      drained += value.length;
      if (drained > DRAIN_MAX_BYTES) break;
    }
  } catch {
    // the inflater refused the stopped input, or had already failed: nothing more comes out
    return;
  }
  await reader.cancel().catch(() => undefined);
}

function keepLast(previous: Uint8Array, piece: Uint8Array, n: number): Uint8Array {
  if (piece.length >= n) return piece.slice(piece.length - n);
  const out = new Uint8Array(Math.min(n, previous.length + piece.length));
  const fromPrevious = out.length - piece.length;
  out.set(previous.subarray(previous.length - fromPrevious));
  out.set(piece, fromPrevious);
  return out;
}

export interface GunzipStreamOptions {
  /** Refuse more decoded bytes than this (`too-large`). */
  maxBytes: number;
  /** Names the file in messages. */
  what?: string;
  /** Bounds the stream by what the file's header declares. */
  guard?: SizeGuard;
}

/**
 * Inflates a gzip stream as it arrives (one member: DecompressionStream reads one), bounded by the
 * cap and the header's claim. A stream that ends early is `truncated`; one the inflater refuses
 * while input is still coming (damaged data, a second member) is `corrupt`; a trailer whose length
 * (ISIZE) disagrees with the output is `truncated`, as gunzipIfNeeded says.
 */
export async function* gunzipStream(source: AsyncIterable<Uint8Array> | Iterable<Uint8Array>, options: GunzipStreamOptions): AsyncGenerator<Uint8Array> {
  const what = options.what ?? 'the file';
  if (typeof DecompressionStream === 'undefined') {
    throw new LoaderError('unsupported', `${what} is gzip-compressed and this platform has no DecompressionStream to inflate it while it downloads.`);
  }
  const bound = new InflateBound(options.maxBytes, what, options.guard ?? UNBOUNDED);
  const input: InputState = { given: 0, ended: false, last: new Uint8Array(0) };
  try {
    for await (const chunk of inflatedChunks(source, () => bound.step(), input)) {
      bound.add(chunk);
      yield chunk;
    }
  } catch (error) {
    if (error instanceof LoaderError) throw error;
    const message = error instanceof Error ? error.message : String(error);
    // NOTE: inflaters differ in when they report (Node's zlib at the end of the input, even for
    // damaged data): the message tells damaged data from a stream that merely stopped.
    if (input.ended && !DAMAGED_DATA.test(message)) throw new LoaderError('truncated', `${what} is gzip-compressed but the compressed stream ends early (${message}).`);
    throw new LoaderError('corrupt', `${what} is gzip-compressed but could not be inflated (${message}); concatenated gzip members are read only from a whole file.`);
  }
  if (input.last.length === TRAILER_BYTES) {
    const isize = new DataView(input.last.buffer, input.last.byteOffset, TRAILER_BYTES).getUint32(4, true);
    if (isize === bound.inflated % 2 ** 32) return;
  }
  throw new LoaderError('truncated', `${what} is gzip-compressed but its trailer does not match the data (${bound.inflated} bytes inflated): the file is truncated or damaged.`);
}
