import { LoaderError } from '../loaders/errors.js';
import { parseTractogram, parseVolume } from '../loaders/index.js';
import type { Volume } from '../loaders/types.js';
import { packTracts } from '../tracts/tract-style.js';
import type { PackedTracts, ParseReply, ParseRequest } from './protocol.js';

/** A worker that has not said it is ready by then is given up (the page parses itself). */
const WORKER_START_TIMEOUT_MS = 5000;

/**
 * dist/parse-worker.js next to this bundle (src/parse/parse-worker.ts in development). Bundlers that know
 * `new URL(..., import.meta.url)` (Vite, webpack 5, esbuild with a plugin) copy it along.
 */
function workerUrl(): URL {
  return new URL('./parse-worker.js', import.meta.url);
}

let workerEnabled = true;

/** Tests only: parse on the page's own thread, as when no worker can be started. */
export function setParseWorkerForTesting(enabled: boolean): void {
  workerEnabled = enabled;
  started = null;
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

/**
 * The page's one parse worker, or null when none can run: no Worker, a bundle served from another
 * origin than the page (a CDN: workers must be same-origin), a worker that fails to load (a CSP
 * without 'self' in worker-src, a missing file) or does not start in time.
 */
function parseWorker(): Promise<ParseWorker | null> {
  started ??= new Promise((resolve) => {
    if (!workerEnabled || typeof Worker === 'undefined' || typeof location === 'undefined') return resolve(null);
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
  return reply.code === 'internal' ? new Error(reply.message) : new LoaderError(reply.code, reply.message);
}

/** Parses a NIfTI/MGH volume (decompressed bytes) in the parse worker, or here when there is none. */
export async function parseVolumeOffPage(bytes: Uint8Array, owned = false): Promise<Volume> {
  const worker = await parseWorker();
  if (!worker) {
    lastParseThread = 'page';
    return parseVolume(bytes);
  }
  const reply = await worker.request({ kind: 'volume', bytes }, owned);
  lastParseThread = 'worker';
  if ('ready' in reply) throw new Error('unexpected reply');
  if (!reply.ok) throw errorFrom(reply);
  if (!('volume' in reply)) throw new Error('the parse worker answered a volume request with tracts');
  return reply.volume;
}

/** Parses a tractogram and packs it for the GPU in the parse worker, or here when there is none. */
export async function parseTractsOffPage(bytes: Uint8Array, tractColor: string, tractGroups: string, owned = false): Promise<PackedTracts> {
  const worker = await parseWorker();
  if (!worker) {
    lastParseThread = 'page';
    const tracts = parseTractogram(bytes);
    return { tracts, ...packTracts(tracts, tractColor, tractGroups) };
  }
  const reply = await worker.request({ kind: 'tracts', bytes, tractColor, tractGroups }, owned);
  lastParseThread = 'worker';
  if ('ready' in reply) throw new Error('unexpected reply');
  if (!reply.ok) throw errorFrom(reply);
  if (!('packed' in reply)) throw new Error('the parse worker answered a tracts request with a volume');
  return reply.packed;
}
