import { LoaderError } from '../loaders/errors.js';
import type { Volume } from '../loaders/types.js';
import { testHooks } from '../test-hooks.js';
import type { TractPacking } from '../tracts/tract-layer-style.js';
import { parseTractsFile, parseVolumeFile } from './parse-files.js';
import type { MosaicCut, PackedTracts, ParseReply, ParseRequest } from './protocol.js';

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

interface Pending {
  resolve(reply: ParseReply): void;
  reject(error: Error): void;
}

class ParseWorker {
  private nextId = 1;
  private readonly pending = new Map<number, Pending>();

  constructor(private readonly worker: Worker) {
    worker.addEventListener('message', (event: MessageEvent<ParseReply>) => {
      const reply = event.data;
      if ('ready' in reply) return;
      this.pending.get(reply.id)?.resolve(reply);
      this.pending.delete(reply.id);
    });
    worker.addEventListener('error', () => this.fail(new Error('the parse worker stopped')));
  }

  /**
   * Sends a request. The bytes are transferred only when `owned` (the element fetched them); a buffer
   * the page handed to the element (`viewer.volume = arrayBuffer`) is copied, never detached under it.
   */
  request(message: Unsent<ParseRequest>, owned: boolean): Promise<ParseReply> {
    const id = this.nextId++;
    const buffer = message.bytes.buffer;
    const transfer = owned && buffer instanceof ArrayBuffer ? [buffer] : [];
    return new Promise((resolve, reject) => {
      this.pending.set(id, { resolve, reject });
      this.worker.postMessage({ ...message, id }, transfer);
    });
  }

  private fail(error: Error): void {
    for (const pending of this.pending.values()) pending.reject(error);
    this.pending.clear();
    started = null;
  }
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
  if ('ready' in reply) throw new Error('unexpected reply');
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
  if ('ready' in reply) throw new Error('unexpected reply');
  if (!reply.ok) throw errorFrom(reply);
  if (!('packed' in reply)) throw new Error('the parse worker answered a tracts request with a volume');
  return reply.packed;
}
