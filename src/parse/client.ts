import { LoaderError } from '../loaders/errors.js';
import type { Tractogram, Volume } from '../loaders/types.js';
import { testHooks } from '../test-hooks.js';
import { placedPoints, regionSelection, type Placement, type Region } from '../tracts/selection.js';
import type { FibreGeometry } from '../tracts/fibre-geometry.js';
import type { TractPacking } from '../tracts/tract-layer-style.js';
import { parseTractsFile, parseVolumeFile } from './parse-files.js';
import { geometryBuffers, type MosaicCut, type PackedTracts, type ParseReply, type ParseRequest, type SelectRequest, type StreamRequest, type WireRegion } from './protocol.js';
import { streamPackedTracts, withinHoldTime, type StreamTractsCallbacks } from './stream-tracts.js';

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
/** What the last off-page selection ran on (tests). */
export let lastSelectionThread: 'worker' | 'page' | null = null;
/** How often streamlines and label volumes went to the worker for a selection (tests: a region moved sends neither). */
export const selectionSent = { tracts: 0, volumes: 0 };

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
  request(message: Unsent<Extract<ParseRequest, { kind: 'volume' | 'tracts' }>>, owned: boolean, before?: (reply: ParseReply) => void): Promise<FinalReply> {
    const buffer = message.bytes.buffer;
    return this.ask(message, owned && buffer instanceof ArrayBuffer ? [buffer] : [], before);
  }

  /** Sends a request; `before` sees the replies that come before the last one (packed tracts ahead of their tractogram). */
  private ask(message: Unsent<ParseRequest>, transfer: ArrayBuffer[] = [], before?: (reply: ParseReply) => void): Promise<FinalReply> {
    const id = this.nextId++;
    return new Promise((resolve, reject) => {
      this.handlers.set(id, { take: (reply) => ('ok' in reply ? (resolve(reply), true) : (before?.(reply), false)), fail: reject });
      this.worker.postMessage({ ...message, id }, transfer);
    });
  }

  /** The streamlines each selection set holds here (what they are, see `selectionKey`). */
  private readonly heldSets = new Map<number, string>();
  private readonly heldVolumes = new Set<number>();

  /**
   * The regions' selection of set `set`. The streamlines (copied: the page keeps its own) and label
   * volumes go only when the worker does not hold them as they are now.
   */
  async select(set: number, tracts: Tractogram, placement: Placement, regions: readonly Region[]): Promise<Uint8Array> {
    const key = selectionKey(tracts, placement);
    const fresh = this.heldSets.get(set) !== key;
    const volumes: { id: number; volume: Volume }[] = [];
    const wire = regions.map((region): WireRegion => {
      if (region.shape.kind !== 'labels') return { mode: region.mode, shape: region.shape };
      const { volume, labels, worldToVoxel } = region.shape;
      const id = volumeNumber(volume);
      if (!this.heldVolumes.has(id)) volumes.push({ id, volume: { ...volume, header: {} } });
      return { mode: region.mode, shape: { kind: 'labels', volume: id, labels: labels ? [...labels] : null, worldToVoxel } };
    });
    const message: Unsent<SelectRequest> = { kind: 'select', set, regions: wire, ...(volumes.length > 0 ? { volumes } : {}) };
    if (fresh) {
      message.tracts = { points: tracts.points, offsets: tracts.offsets, placement: { transform: placement.transform ? Array.from(placement.transform) : null, offsetMm: [...placement.offsetMm] } };
      selectionSent.tracts++;
    }
    selectionSent.volumes += volumes.length;
    // Held from now on (a later request is answered after this one, in order).
    this.heldSets.set(set, key);
    for (const { id } of volumes) this.heldVolumes.add(id);
    const reply = await this.ask(message).catch((error: unknown) => {
      this.heldSets.delete(set);
      throw error;
    });
    if (!reply.ok || !('selection' in reply)) {
      // Whatever went wrong, the worker's copy is not trusted again.
      this.heldSets.delete(set);
      throw reply.ok ? new Error('the parse worker answered a selection request with something else') : errorFrom(reply);
    }
    return reply.selection;
  }

  /** Lets the worker free a set and volumes the page no longer has. */
  drop(sets: number[], volumes: number[]): void {
    const held = { sets: sets.filter((s) => this.heldSets.delete(s)), volumes: volumes.filter((v) => this.heldVolumes.delete(v)) };
    if (held.sets.length + held.volumes.length > 0) this.worker.postMessage({ id: 0, kind: 'select-drop', ...held } satisfies SelectRequest);
  }

  /**
   * Opens a stream: `take` gets every reply to it until it returns true. Returns the stream's id and
   * `send` for its chunks (transferred: they must be the caller's own), `end` and `cancel`.
   */
  openStream(packing: TractPacking, take: ReplyHandler, fail: (error: Error) => void): { send(bytes: Uint8Array, expectedBytes: number): void; shown(): void; end(): void; cancel(): void } {
    const id = this.nextId++;
    this.handlers.set(id, { take, fail });
    this.worker.postMessage({ id, kind: 'tracts-stream', packing } satisfies StreamRequest);
    return {
      send: (bytes, expectedBytes) => this.worker.postMessage({ id, kind: 'chunk', bytes, expectedBytes } satisfies StreamRequest, ownBuffer(bytes)),
      shown: () => this.worker.postMessage({ id, kind: 'shown' } satisfies StreamRequest),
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

/** Numbers for objects sent to the worker by reference (streamline arrays, label volumes), with a registry that frees the worker's copy once the page's is gone. */
const objectNumbers = new WeakMap<object, number>();
let nextObjectNumber = 1;
const freed = typeof FinalizationRegistry === 'undefined' ? null : new FinalizationRegistry<{ sets: number[]; volumes: number[] }>(({ sets, volumes }) => {
  void started?.then((worker) => worker?.drop(sets, volumes));
});

function numberOf(object: object, volume: boolean): number {
  let n = objectNumbers.get(object);
  if (n === undefined) {
    n = nextObjectNumber++;
    objectNumbers.set(object, n);
    if (volume) freed?.register(object, { sets: [], volumes: [n] });
  }
  return n;
}

const volumeNumber = (volume: Volume) => numberOf(volume, true);

/** What a selection set holds: these streamlines, placed so. */
function selectionKey(tracts: Tractogram, placement: Placement): string {
  const transform = placement.transform ? Array.from(placement.transform).join(',') : '';
  return `${numberOf(tracts.points, false)}.${numberOf(tracts.offsets, false)}|${transform}|${placement.offsetMm.join(',')}`;
}

/** The selection set of an owner (a tract layer): one per owner, freed in the worker when the owner is gone. */
function selectionSet(owner: object): number {
  let n = objectNumbers.get(owner);
  if (n === undefined) {
    n = nextObjectNumber++;
    objectNumbers.set(owner, n);
    freed?.register(owner, { sets: [n], volumes: [] });
  }
  return n;
}

/**
 * The regions' selection (1 per selected streamline, src/tracts/selection.ts) of an owner's tracts
 * placed in the world, evaluated in the parse worker, which keeps the owner's streamlines between calls
 * (a region moved sends the regions alone); here, after a turn of the event loop, when there is no
 * worker or it fails.
 */
export async function selectOffPage(owner: object, tracts: Tractogram, placement: Placement, regions: readonly Region[]): Promise<Uint8Array> {
  const worker = await parseWorker();
  if (worker) {
    try {
      const selection = await worker.select(selectionSet(owner), tracts, placement, regions);
      lastSelectionThread = 'worker';
      return selection;
    } catch {
      // Evaluated here instead (the same rule).
    }
  }
  lastSelectionThread = 'page';
  return regionSelection({ points: placedPoints(tracts.points, placement), offsets: tracts.offsets }, regions);
}

/** The owner's tracts are gone (the layer left): the worker frees its copy now rather than at garbage collection. */
export function dropSelectionSet(owner: object): void {
  const n = objectNumbers.get(owner);
  if (n !== undefined) void started?.then((worker) => worker?.drop([n], []));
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

/**
 * Bytes of packed tract buffers (the FibreGeometry arrays, not the tractogram's points) the page has
 * received from the parse worker since it started: what tests read to check that the worker sends
 * only what the GPU keeps (a layer cut to its budget where it is packed).
 */
export const workerTraffic = { geometryBytes: 0 };

/** Counts a packed reply's buffer bytes in workerTraffic. */
function received(packed: PackedTracts): PackedTracts {
  receivedGeometry(packed.geometry);
  return packed;
}

/** Counts packed tracts' buffer bytes in workerTraffic. */
function receivedGeometry(geometry: FibreGeometry): FibreGeometry {
  for (const buffer of geometryBuffers(geometry)) workerTraffic.geometryBytes += buffer.byteLength;
  return geometry;
}

/**
 * Packed tracts the worker sends in two replies (parse-worker.ts, postPacked): `geometry` takes the
 * first (handed to `onGeometry` as it comes), `join` puts it together with the tractogram that follows.
 */
function packedInTwo(onGeometry?: (geometry: FibreGeometry) => void): { geometry(geometry: FibreGeometry): void; join(after: Omit<PackedTracts, 'geometry'>): PackedTracts | null } {
  let ahead: FibreGeometry | null = null;
  return {
    geometry: (geometry) => {
      ahead = receivedGeometry(geometry);
      onGeometry?.(ahead);
    },
    join: (after) => (ahead ? { ...after, geometry: ahead } : null),
  };
}

/** Inflates, parses and packs a tractogram (a file's bytes, gzip or not) for the GPU in the parse worker, or here when there is none. */
export async function parseTractsOffPage(bytes: Uint8Array, packing: TractPacking, owned = false, onGeometry?: (geometry: FibreGeometry) => void): Promise<PackedTracts> {
  const worker = await parseWorker();
  if (!worker) {
    lastParseThread = 'page';
    return parseTractsFile(bytes, packing);
  }
  const packed = packedInTwo(onGeometry);
  const reply = await worker.request({ kind: 'tracts', bytes, packing }, owned, (early) => {
    if ('geometry' in early) packed.geometry(early.geometry);
  });
  lastParseThread = 'worker';
  if (!reply.ok) throw errorFrom(reply);
  const whole = 'afterGeometry' in reply ? packed.join(reply.afterGeometry) : null;
  if (!whole) throw new Error('the parse worker answered a tracts request with something else');
  return whole;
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
  /** A partial picture being drawn: the download waits for it too (at most PICTURE_HOLD_MAX_MS). */
  let hold: Promise<unknown> | null = null;
  const packed = packedInTwo(callbacks.onGeometry);
  const stream = worker.openStream(
    packing,
    (reply) => {
      if ('partial' in reply) {
        const drawn = callbacks.onPartial?.(received(reply.partial));
        if (!drawn) stream.shown();
        else {
          hold = withinHoldTime(drawn);
          void hold.then(() => stream.shown());
        }
      }
      else if ('streamlines' in reply) callbacks.onProgress?.(reply.streamlines);
      else if ('geometry' in reply) packed.geometry(reply.geometry);
      else if (!reply.ok) settle.reject(errorFrom(reply));
      else {
        const whole = 'afterGeometry' in reply ? packed.join(reply.afterGeometry) : null;
        if (whole) settle.resolve(whole);
        else settle.reject(new Error('the parse worker answered a tracts stream with something else'));
      }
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
      if (hold) {
        const held = hold;
        hold = null;
        await held;
      }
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
