// A tractogram read while it downloads: gzip (by its magic) inflated through DecompressionStream in
// steps, the format told by content (TRK, TCK, TRX), and the incremental parser of that format fed
// as the bytes come; each batch of complete streamlines goes to `onBatch` at once (the renderer can
// draw what came so far). Runs in a worker, on a page and in Node >= 20.
import { concatChunks } from '../concat.js';
import { DEFAULT_MAX_BYTES, type LoaderOptions } from '../errors.js';
import { isGzip } from '../gzip.js';
import { notATractogram, sniffTractogramFormat, tractogramSizeGuard, type TractogramFormat } from '../sniff.js';
import { gunzipStream } from './gzip-stream.js';
import { TckStreamParser } from './tck-stream.js';
import { TrkStreamParser } from './trk-stream.js';
import { TrxStreamParser } from './trx-stream.js';
import type { StreamEnd, StreamlineBatch, TractogramStreamParser, TrxStreamEnd } from './types.js';

/** Bytes the sniffer looks at ("mrtrix tracks"). */
const SNIFF_BYTES = 13;

export interface StreamTractogramOptions extends LoaderOptions {
  /** Called with each batch of complete streamlines, in file order, as soon as it is parsed. */
  onBatch?: (batch: StreamlineBatch, progress: StreamProgress) => void;
  /** Stops reading (the promise rejects with the signal's reason). */
  signal?: AbortSignal;
}

/** How far a stream is: streamlines parsed, (decoded) bytes parsed, most bytes the parser held at once. */
export interface StreamProgress {
  streamlines: number;
  bytes: number;
  peakRetainedBytes: number;
}

export interface StreamedTractogram {
  format: TractogramFormat;
  gzip: boolean;
  end: StreamEnd | TrxStreamEnd;
  progress: StreamProgress;
  batches: number;
}

/** The incremental parser of a format. */
export function createStreamParser(format: TractogramFormat, options?: LoaderOptions): TractogramStreamParser<StreamEnd | TrxStreamEnd> {
  if (format === 'trk') return new TrkStreamParser(options);
  if (format === 'tck') return new TckStreamParser(options);
  return new TrxStreamParser(options);
}

/** Chunks of a ReadableStream (a fetch body) or any async iterable, as an async iterable. */
export async function* chunksOf(source: ReadableStream<Uint8Array> | AsyncIterable<Uint8Array> | Iterable<Uint8Array>): AsyncGenerator<Uint8Array> {
  if (typeof ReadableStream !== 'undefined' && source instanceof ReadableStream) {
    const reader = source.getReader();
    try {
      for (;;) {
        const { done, value } = await reader.read();
        if (done) return;
        yield value;
      }
    } finally {
      reader.releaseLock();
    }
  }
  yield* source as AsyncIterable<Uint8Array>;
}

/**
 * Parses a TRK / TCK / TRX stream (gzip allowed) as it arrives; resolves with what the whole file
 * says (the header parseTractogram would return, TRX's arrays) once it has ended. Errors are the
 * batch parsers' LoaderErrors.
 */
export async function streamTractogram(
  source: ReadableStream<Uint8Array> | AsyncIterable<Uint8Array> | Iterable<Uint8Array>,
  options: StreamTractogramOptions = {},
): Promise<StreamedTractogram> {
  const maxBytes = options.maxBytes ?? DEFAULT_MAX_BYTES;
  const raw = chunksOf(source);
  // The first two bytes say whether it is gzip.
  const head: Uint8Array[] = [];
  let headBytes = 0;
  let rawDone = false;
  while (headBytes < 2) {
    const next = await raw.next();
    if (next.done) {
      rawDone = true;
      break;
    }
    head.push(next.value);
    headBytes += next.value.length;
  }
  const first = concatChunks(head);
  const replay = async function* () {
    if (first.length > 0) yield first;
    if (!rawDone) yield* raw;
  };
  const gzip = isGzip(first);
  const decoded = gzip ? gunzipStream(replay(), { maxBytes, what: 'the tractogram', guard: tractogramSizeGuard() }) : replay();

  let parser: TractogramStreamParser<StreamEnd | TrxStreamEnd> | null = null;
  let format: TractogramFormat | null = null;
  let sniffed: Uint8Array[] = [];
  let sniffedBytes = 0;
  const progress: StreamProgress = { streamlines: 0, bytes: 0, peakRetainedBytes: 0 };
  let batches = 0;
  const give = (list: StreamlineBatch[]) => {
    for (const batch of list) {
      batches++;
      progress.streamlines = batch.firstStreamline + batch.offsets.length - 1;
      options.onBatch?.(batch, progress);
    }
  };
  const start = (bytes: Uint8Array) => {
    format = sniffTractogramFormat(bytes);
    if (format === null) throw notATractogram();
    parser = createStreamParser(format, { maxBytes });
  };
  for await (const chunk of decoded) {
    options.signal?.throwIfAborted();
    progress.bytes += chunk.length;
    if (!parser) {
      sniffed.push(chunk);
      sniffedBytes += chunk.length;
      if (sniffedBytes < SNIFF_BYTES) continue;
      const bytes = concatChunks(sniffed);
      sniffed = [];
      start(bytes);
      give(parser!.push(bytes));
    } else {
      give((parser as TractogramStreamParser<StreamEnd | TrxStreamEnd>).push(chunk));
    }
    progress.peakRetainedBytes = Math.max(progress.peakRetainedBytes, parser!.retainedBytes);
  }
  options.signal?.throwIfAborted();
  if (!parser) {
    // Shorter than the sniffer's 13 bytes: parseTractogram's verdict on so few bytes.
    const bytes = concatChunks(sniffed);
    start(bytes);
    give(parser!.push(bytes));
  }
  const last = (parser as unknown as TractogramStreamParser<StreamEnd | TrxStreamEnd>).end();
  give(last.batches);
  return { format: format!, gzip, end: last.end, progress, batches };
}

