import { LoaderError } from '../loaders/errors.js';
import type { Volume } from '../loaders/types.js';
import { testHooks } from '../test-hooks.js';
import type { TractPacking } from '../tracts/tract-layer-style.js';
import { parseTractsFile, parseVolumeFile } from './parse-files.js';
import type { MosaicCut, PackedTracts, ParseReply, ParseRequest, StreamRequest } from './protocol.js';
import { streamPackedTracts, type StreamTractsCallbacks } from './stream-tracts.js';

/** A worker that has not said it is ready by then is given up (the page parses itself). */
const WORKER_START_TIMEOUT_MS = 5000;

/**
 * dist/parse-worker.js next to this bundle (src/parse/parse-worker.ts in development). Bundlers that know
 * `new URL(..., import.meta.url)` (Vite, webpack 5, esbuild with a plugin) copy it along.
 */
function workerUrl(): URL {
  return new URL('./parse-worker.js', import.meta.url);
}

/** What the last parse ran on: tests read it to know both paths were taken. */
export let lastParseThread: 'worker' | 'page' | null = null;

/** A request before it gets its id (distributes over the union). */
type Unsent<T> = T extends unknown ? Omit<T, 'id'> : never;

/** The last reply to a request: its result or its error. */
type FinalReply = Extract<ParseReply, { ok: boolean }>;

/** Takes the replies to one request; true once the last one has come. */
type ReplyHandler = (reply: Exclude<ParseReply, { ready: true }>) => boolean;

class ParseWorker {
  private nextId = 1;
  private readonly handlers = new Map<number, { take: ReplyHandler; fail(error: Error): void }>();

  constructor(private readonly worker: Worker) {
    worker.addEventListener('message', (event: MessageEvent<ParseReply>) => {
      const reply = event.data;
      if ('ready' in reply) return;
      const handler = this.handlers.get(reply.id);
      if (handler?.take(reply)) this.handlers.delete(reply.id);
    });
    worker.addEventListener('error', () => this.fail(new Error('the parse worker stopped')));
  }

  /**
   * Sends a request. The bytes are transferred only when `owned` (the element fetched them); a buffer
   * the page handed to the element (`viewer.volume = arrayBuffer`) is copied, never detached under it.
   */
  request(message: Unsent<Exclude<ParseRequest, StreamRequest>>, owned: boolean): Promise<FinalReply> {
    const id = this.nextId++;
    const buffer = message.bytes.buffer;
    const transfer = owned && buffer instanceof ArrayBuffer ? [buffer] : [];
    return new Promise((resolve, reject) => {
      this.handlers.set(id, { take: (reply) => 'ok' in reply && (resolve(reply), true), fail: reject });
      this.worker.postMessage({ ...message, id }, transfer);
    });
  }

  /**
   * Opens a stream: `take` gets every reply to it until it returns true. Returns the stream's id and
   * `send` for its chunks (transferred: they must be the caller's own), `end` and `cancel`.
   */
  openStream(packing: TractPacking, take: ReplyHandler, fail: (error: Error) => void): { send(bytes: Uint8Array, expectedBytes: number): void; end(): void; cancel(): void } {
    const id = this.nextId++;
    this.handlers.set(id, { take, fail });
    this.worker.postMessage({ id, kind: 'tracts-stream', packing } satisfies StreamRequest);
    return {
      send: (bytes, expectedBytes) => this.worker.postMessage({ id, kind: 'chunk', bytes, expectedBytes } satisfies StreamRequest, ownBuffer(bytes)),
      end: () => this.worker.postMessage({ id, kind: 'end' } satisfies StreamRequest),
      cancel: () => {
        this.handlers.delete(id);
        this.worker.postMessage({ id, kind: 'cancel' } satisfies StreamRequest);
      },
    };
  }

  private fail(error: Error): void {
    for (const handler of this.handlers.values()) handler.fail(error);
    this.handlers.clear();
    started = null;
  }
}

/** The buffer of a chunk to transfer: only when the chunk is all of it (else it is copied). */
function ownBuffer(bytes: Uint8Array): ArrayBuffer[] {
  const buffer = bytes.buffer;
  return buffer instanceof ArrayBuffer && bytes.byteOffset === 0 && bytes.byteLength === buffer.byteLength ? [buffer] : [];
}

let started: Promise<ParseWorker | null> | null = null;
let startedWith = testHooks.parseWorker;

/**
 * The page's one parse worker, or null when none can run: no Worker, a bundle served from another
 * origin than the page (a CDN: workers must be same-origin), a worker that fails to load (a CSP
 * without 'self' in worker-src, a missing file) or does not start in time.
 */
function parseWorker(): Promise<ParseWorker | null> {
  // A test that switched the worker off (or on again) gets a fresh decision.
  if (startedWith !== testHooks.parseWorker) started = null;
  startedWith = testHooks.parseWorker;
  started ??= new Promise((resolve) => {
    if (!testHooks.parseWorker || typeof Worker === 'undefined' || typeof location === 'undefined') return resolve(null);
    let worker: Worker;
    try {
      const url = workerUrl();
      if (url.origin !== location.origin) return resolve(null);
      worker = new Worker(url, { type: 'module' });
    } catch {
      return resolve(null);
    }
    const give = (value: ParseWorker | null) => {
      clearTimeout(timer);
      worker.removeEventListener('message', onReady);
      worker.removeEventListener('error', onError);
      if (!value) worker.terminate();
      resolve(value);
    };
    const timer = setTimeout(() => give(null), WORKER_START_TIMEOUT_MS);
    const onReady = (event: MessageEvent<ParseReply>) => {
      if ('ready' in event.data) give(new ParseWorker(worker));
    };
    const onError = () => give(null);
    worker.addEventListener('message', onReady);
    worker.addEventListener('error', onError);
  });
  return started;
}

function errorFrom(reply: Extract<ParseReply, { ok: false }>): Error {
  if (reply.code === 'internal') return new Error(reply.message);
  return new LoaderError(reply.code, reply.message, reply.inflatedBytes === undefined ? {} : { inflatedBytes: reply.inflatedBytes });
}

/** Inflates and parses a NIfTI/MGH volume (a file's bytes, gzip or not) in the parse worker, or here when there is none. */
export async function parseVolumeOffPage(bytes: Uint8Array, owned: boolean, cut: MosaicCut): Promise<Volume> {
  const worker = await parseWorker();
  if (!worker) {
    lastParseThread = 'page';
    return parseVolumeFile(bytes, cut);
  }
  const reply = await worker.request({ kind: 'volume', bytes, cut }, owned);
  lastParseThread = 'worker';
  if (!reply.ok) throw errorFrom(reply);
  if (!('volume' in reply)) throw new Error('the parse worker answered a volume request with tracts');
  return reply.volume;
}

/** Inflates, parses and packs a tractogram (a file's bytes, gzip or not) for the GPU in the parse worker, or here when there is none. */
export async function parseTractsOffPage(bytes: Uint8Array, packing: TractPacking, owned = false): Promise<PackedTracts> {
  const worker = await parseWorker();
  if (!worker) {
    lastParseThread = 'page';
    return parseTractsFile(bytes, packing);
  }
  const reply = await worker.request({ kind: 'tracts', bytes, packing }, owned);
  lastParseThread = 'worker';
  if (!reply.ok) throw errorFrom(reply);
  if (!('packed' in reply)) throw new Error('the parse worker answered a tracts request with a volume');
  return reply.packed;
}

/**
 * Parses and packs a tractogram from chunks as they download (the element's own fetch: the chunks
 * are transferred) in the parse worker, or here when there is none. `callbacks` get partial pictures
 * and streamline counts; `signal` stops it (the promise then rejects).
 */
export async function streamTractsOffPage(chunks: AsyncIterable<Uint8Array>, packing: TractPacking, callbacks: StreamTractsCallbacks, signal: AbortSignal): Promise<PackedTracts> {
  const worker = await parseWorker();
  if (!worker) {
    lastParseThread = 'page';
    return streamPackedTracts(chunks, packing, callbacks, signal);
  }
  lastParseThread = 'worker';
  let settle!: { resolve(packed: PackedTracts): void; reject(error: Error): void };
  let settled = false;
  const done = new Promise<PackedTracts>((resolve, reject) => (settle = { resolve, reject })).finally(() => (settled = true));
  // NOTE: the worker may refuse the file while chunks are still being sent; that is seen below.
  done.catch(() => undefined);
  const stream = worker.openStream(
    packing,
    (reply) => {
      if ('partial' in reply) callbacks.onPartial?.(reply.partial);
      else if ('streamlines' in reply) callbacks.onProgress?.(reply.streamlines);
      else if (!reply.ok) settle.reject(errorFrom(reply));
      else if ('packed' in reply) settle.resolve(reply.packed);
      else settle.reject(new Error('the parse worker answered a tracts stream with a volume'));
      return 'ok' in reply;
    },
    (error) => settle.reject(error),
  );
  const onAbort = () => {
    stream.cancel();
    settle.reject(signal.reason instanceof Error ? signal.reason : new Error('aborted'));
  };
  signal.addEventListener('abort', onAbort, { once: true });
  try {
    for await (const chunk of chunks) {
      // A refused file is not downloaded to its end (leaving the loop cancels the download).
      if (settled || signal.aborted) break;
      stream.send(chunk, callbacks.expectedBytes?.() ?? 0);
    }
    if (!settled) stream.end();
    return await done;
  } catch (error) {
    stream.cancel();
    throw error;
  } finally {
    signal.removeEventListener('abort', onAbort);
  }
}
