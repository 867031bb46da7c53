import { LoaderError } from '../loaders/errors.js';
import { SIZE_GUARDS } from '../loaders/sniff.js';
import type { SizeGuard } from '../loaders/size-guard.js';
import { decompressIfGzip } from '../net/decompress.js';
import { FetchError, credentialsFor, fetchBytes, fetchChunks, toBytes } from '../net/fetch-bytes.js';
import type { FetchBytesHook, LayerSource } from '../types.js';
import type { ErrorEventDetail, LayerName, LoadEventDetail, ProgressEventDetail, ProgressUnit, ViewerErrorCode } from '../events.js';
import type { Volume } from '../loaders/types.js';

export type { LayerSource } from '../types.js';

/** What a loader reads from the element at the start of each load, and where it fires events. */
export interface LayerLoaderHost {
  requestInit?: RequestInit | undefined;
  crossorigin?: string | null | undefined;
  fetchBytes?: FetchBytesHook | undefined;
  dispatchEvent(event: Event): boolean;
}

/** Counts loads in flight (renderComplete waits for them). */
export interface LoadTracker {
  beginLoad(): void;
  endLoad(): void;
}

/** How one layer turns a source into data on screen. */
export interface LayerSpec<T> {
  layer: LayerName;
  /** The layer child whose load this is (its events carry it as `detail.target`); none for the root's layers. */
  target?: Element | undefined;
  /** True for data that is already parsed (set through a property). */
  isParsed: (value: unknown) => value is T;
  /**
   * Parses the bytes of every file of the layer (one for most layers), in the order given: inflated
   * already, or with `inflatesItself` still gzip-compressed (the parse worker inflates them).
   */
  parse: (files: Uint8Array[], urls: string[]) => T | Promise<T>;
  /** The parse step inflates gzip itself (off the page); otherwise the loader inflates first. */
  inflatesItself?: boolean;
  /** What bounds a gzip stream of this layer's files; by default the guard of the layer's kind of file (SIZE_GUARDS). */
  sizeGuard?: () => SizeGuard;
  /** Puts the data on screen (`final` false: a task's intermediate `show`, more follows); throwing keeps the previous data and reports the error. */
  apply: (value: T, final: boolean) => void;
  /**
   * Parses a file while it downloads (one URL the element fetches itself; a portal's fetchBytes hook
   * and several URLs go through `parse`). The chunks are the download's, gzip or not.
   */
  streamParse?: (chunks: AsyncIterable<Uint8Array>, context: StreamContext) => Promise<T>;
  /**
   * A URL this layer reads itself, in many requests (an OME-Zarr image: metadata, then chunks),
   * instead of fetching one file and parsing it: the task to run, or null for an ordinary file.
   */
  loadsItself?: (url: string) => LoadTask<T> | null;
}

/** What a streamed parse gets besides the chunks. */
export interface StreamContext {
  url: string;
  signal: AbortSignal;
  /** Streamlines parsed so far: `progress` events carry the count from now on. */
  streamlines(count: number): void;
  /** The download's length as the server declares it (Content-Length), 0 when it does not (or not yet). */
  expectedBytes(): number;
}

/** What a layer's own load task is given: the abort signal, progress, and a way to show data before the end. */
export interface LoadStep<T> {
  readonly signal: AbortSignal;
  /** Fires `progress` (nothing once the load was replaced); `unit` says what is counted, `streamlines` how many a tract layer has read. */
  progress(loaded: number, total: number, unit?: ProgressUnit, streamlines?: number): void;
  /** Puts an intermediate result on screen (a coarse level) without `load`; nothing once replaced. */
  show(value: T): void;
}

/** Reads a source and gives the final data, or a promise of it (shown by the loader, which then fires `load`). */
export type LoadTask<T> = (step: LoadStep<T>) => T | Promise<T>;

/** The request options of a layer's own requests: the host's `requestInit`, with the credentials its `crossorigin` asks for. */
export function requestInitOf(host: Pick<LayerLoaderHost, 'requestInit' | 'crossorigin'>): RequestInit | undefined {
  const credentials = credentialsFor(host.crossorigin);
  return credentials ? { ...host.requestInit, credentials } : host.requestInit;
}

/** Turns any thrown thing into the element's error codes. */
export function errorCode(error: unknown): ViewerErrorCode {
  if (error instanceof LoaderError || error instanceof FetchError) return error.code as ViewerErrorCode;
  if (error instanceof RangeError) return 'too-large';
  return 'internal';
}

/** A parsed volume (not bytes or a URL): what a volume layer's loader takes as it is. */
export function isVolume(value: unknown): value is Volume {
  return typeof value === 'object' && value !== null && 'dims' in value && 'data' in value && 'affine' in value;
}

/** The `error` event's detail for a problem of a layer (a thrown error becomes its code and message). */
export function layerError(
  layer: LayerName,
  problem: { code: ViewerErrorCode; message: string } | unknown,
  extra: { url?: string; target?: Element; attribute?: string } = {},
): CustomEvent<ErrorEventDetail> {
  const named = typeof problem === 'object' && problem !== null && 'code' in problem && 'message' in problem && !(problem instanceof Error);
  const code = named ? (problem as { code: ViewerErrorCode }).code : errorCode(problem);
  const message = named ? (problem as { message: string }).message : problem instanceof Error ? problem.message : String(problem);
  const detail: ErrorEventDetail = { layer, url: extra.url ?? '', code, message };
  if (extra.target) detail.target = extra.target;
  if (extra.attribute) detail.attribute = extra.attribute;
  return new CustomEvent('error', { detail });
}

/** The URLs of an attribute value: space-separated, empty entries dropped. */
export function splitUrls(value: string): string[] {
  return value.split(/\s+/).filter((u) => u.length > 0);
}

/**
 * Loads one layer: fetches (with progress and abort), parses, then hands the result to `apply`.
 * A newer load aborts the one running; a failure fires `error` and leaves the previous data in place.
 */
export class LayerLoader<T> {
  private controller: AbortController | null = null;
  /** The URL of the load running (empty for data handed over directly). */
  private url = '';
  /** What the running task was started as (`run`'s `kind`), or null with none running. */
  private kind: string | null = null;

  constructor(
    private readonly host: LayerLoaderHost,
    private readonly loads: LoadTracker,
    private readonly spec: LayerSpec<T>,
  ) {}

  /** Starts loading `source`; resolves when it is applied, failed or replaced (never rejects), saying which. */
  load(source: LayerSource<T>): Promise<'applied' | 'failed' | 'replaced'> {
    if (typeof source === 'string') {
      const own = this.spec.loadsItself?.(source.trim());
      if (own) return this.run(source, own);
    }
    return this.run(typeof source === 'string' ? source : '', ({ signal }) => {
      // Parsed data is applied at once, within this call, as it always was.
      if (this.spec.isParsed(source)) return source;
      if (typeof source === 'string') {
        const urls = splitUrls(source);
        if (this.spec.streamParse && urls.length === 1 && !this.host.fetchBytes) return this.stream(this.spec.streamParse, urls[0]!, signal);
        return this.fetchAll(urls, signal).then(async (files) => this.spec.parse(await Promise.all(files.map((f) => this.inflate(f))), urls));
      }
      return toBytes(source as ArrayBuffer | ArrayBufferView | Blob).then(async (bytes) => this.spec.parse([await this.inflate(bytes)], ['']));
    });
  }

  /** True while a load runs. */
  get running(): boolean {
    return this.controller !== null;
  }

  /** The `kind` the running task was started with (`load` for a source), or null when none runs. */
  get runningKind(): string | null {
    return this.controller ? this.kind : null;
  }

  /**
   * Runs a load task under this loader's contract (`url` names it in the events): a newer load
   * aborts it, its result is applied and `load` fires, a failure fires `error` and leaves what is on
   * screen (including what the task showed on the way). `kind` names the task for `runningKind`. Never rejects.
   */
  async run(url: string, task: LoadTask<T>, kind = 'load'): Promise<'applied' | 'failed' | 'replaced'> {
    this.abort();
    const controller = new AbortController();
    this.controller = controller;
    this.url = url;
    this.kind = kind;
    this.loads.beginLoad();
    const signal = controller.signal;
    const step: LoadStep<T> = {
      signal,
      progress: (loaded, total, unit, streamlines) => {
        if (signal.aborted) return;
        const detail: ProgressEventDetail = { layer: this.spec.layer, loaded, total };
        if (unit) detail.unit = unit;
        if (streamlines !== undefined) detail.streamlines = streamlines;
        this.emit('progress', detail);
      },
      show: (value) => {
        if (!signal.aborted) this.spec.apply(value, false);
      },
    };
    try {
      const result = task(step);
      // A task that returns its value (parsed data) applies it before run() returns its promise.
      const value = result instanceof Promise ? await result : result;
      if (signal.aborted) return 'replaced';
      this.spec.apply(value, true);
      this.emit('load', kind === 'load' ? { layer: this.spec.layer, url } : { layer: this.spec.layer, url, part: kind as LoadEventDetail['part'] });
      return 'applied';
    } catch (error) {
      if (signal.aborted || (error instanceof FetchError && error.code === 'aborted')) return 'replaced';
      const cause = error instanceof UrlError ? error.cause : error;
      const detail: ErrorEventDetail = {
        layer: this.spec.layer,
        url: error instanceof UrlError ? error.url : url,
        code: errorCode(cause),
        message: error instanceof Error ? error.message : String(error),
      };
      if (cause instanceof LoaderError && cause.inflatedBytes !== undefined) detail.inflatedBytes = cause.inflatedBytes;
      this.emit('error', detail);
      return 'failed';
    } finally {
      if (this.controller === controller) this.controller = null;
      this.loads.endLoad();
    }
  }

  /** Stops a running load without applying anything; `abort` fires when one was running. */
  abort(): void {
    if (!this.controller) return;
    this.controller.abort();
    this.controller = null;
    this.emit('abort', { layer: this.spec.layer, url: this.url });
  }

  /** The bytes of a file inflated here, bounded by its header, unless the parse step inflates them itself. */
  private inflate(bytes: Uint8Array): Promise<Uint8Array> | Uint8Array {
    if (this.spec.inflatesItself) return bytes;
    const layer = this.spec.layer;
    return decompressIfGzip(bytes, { guard: this.spec.sizeGuard ?? SIZE_GUARDS[layer], what: this.spec.sizeGuard ? 'the file' : `the ${layer} file` });
  }

  /** Downloads one URL into a streamed parse; progress carries the bytes and the parse's streamline count. */
  private stream(streamParse: NonNullable<LayerSpec<T>['streamParse']>, url: string, signal: AbortSignal): Promise<T> {
    const progress: ProgressEventDetail = { layer: this.spec.layer, loaded: 0, total: 0 };
    let declared = 0;
    const chunks = fetchChunks(url, {
      onLength: (bytes) => (declared = bytes),
      signal,
      requestInit: this.host.requestInit,
      crossOrigin: this.host.crossorigin,
      onProgress: (loaded, total) => {
        progress.loaded = loaded;
        progress.total = total;
        this.emit('progress', { ...progress });
      },
    });
    return streamParse(chunks, {
      url,
      signal,
      streamlines: (count) => {
        if (signal.aborted) return;
        progress.streamlines = count;
        this.emit('progress', { ...progress });
      },
      expectedBytes: () => declared,
    });
  }

  /** Downloads every URL in parallel; progress adds the bytes of all of them. */
  private async fetchAll(urls: string[], signal: AbortSignal): Promise<Uint8Array[]> {
    const loaded = urls.map(() => 0);
    const totals = urls.map(() => 0);
    return Promise.all(
      urls.map(async (u, i) => {
        try {
          return await fetchBytes(u, {
            signal,
            requestInit: this.host.requestInit,
            crossOrigin: this.host.crossorigin,
            fetchBytes: this.host.fetchBytes,
            onProgress: (bytes, total) => {
              loaded[i] = bytes;
              totals[i] = total;
              const sum = (a: number[]) => a.reduce((s, x) => s + x, 0);
              this.emit('progress', { layer: this.spec.layer, loaded: sum(loaded), total: sum(totals) });
            },
          });
        } catch (error) {
          // Say which file of a several-file layer failed.
          throw urls.length > 1 ? new UrlError(u, error) : error;
        }
      }),
    );
  }

  // NOTE: like <img> and <video>, these events do not bubble: a bubbling 'error' would reach window
  // and look like an uncaught script error to page-level error trackers.
  private emit(type: string, detail: object): void {
    const target = this.spec.target;
    this.host.dispatchEvent(new CustomEvent(type, { detail: target ? { ...detail, target } : detail }));
  }
}

/** Parses each file of a several-file layer; a failure names the file (its URL in the error event). */
export function parseEach<R>(files: Uint8Array[], urls: string[], parse: (bytes: Uint8Array) => R): R[] {
  return files.map((bytes, i) => {
    try {
      return parse(bytes);
    } catch (error) {
      throw files.length > 1 ? new UrlError(urls[i] ?? '', error) : error;
    }
  });
}

/** A failure of one file of a several-file layer, carrying its URL. */
class UrlError extends Error {
  constructor(
    readonly url: string,
    override readonly cause: unknown,
  ) {
    super(cause instanceof Error ? cause.message : String(cause));
    this.name = 'UrlError';
  }
}
