import { LoaderError } from '../loaders/errors.js';
import { FetchError, fetchBytes, toBytes, type FetchBytesHook } from '../net/fetch-bytes.js';
import type { ErrorEventDetail, LayerName, ViewerErrorCode } from '../events.js';

/** Where a layer's data comes from: a URL, or bytes/parsed data handed over directly. */
export type LayerSource<T> = string | ArrayBuffer | ArrayBufferView | Blob | T;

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
  /** True for data that is already parsed (set through a property). */
  isParsed: (value: unknown) => value is T;
  parse: (bytes: Uint8Array) => T | Promise<T>;
  /** Puts the data on screen; throwing keeps the previous data and reports the error. */
  apply: (value: T) => void;
}

/** Turns any thrown thing into the element's error codes. */
export function errorCode(error: unknown): ViewerErrorCode {
  if (error instanceof LoaderError || error instanceof FetchError) return error.code as ViewerErrorCode;
  if (error instanceof RangeError) return 'too-large';
  return 'internal';
}

/**
 * Loads one layer: fetches (with progress and abort), parses, then hands the result to `apply`.
 * A newer load aborts the one running; a failure fires `error` and leaves the previous data in place.
 */
export class LayerLoader<T> {
  private controller: AbortController | null = null;

  constructor(
    private readonly host: LayerLoaderHost,
    private readonly loads: LoadTracker,
    private readonly spec: LayerSpec<T>,
  ) {}

  /** Starts loading `source`; resolves when it is applied, failed or replaced (never rejects). */
  async load(source: LayerSource<T>): Promise<void> {
    this.controller?.abort();
    const controller = new AbortController();
    this.controller = controller;
    const url = typeof source === 'string' ? source : '';
    this.loads.beginLoad();
    try {
      let value: T;
      if (this.spec.isParsed(source)) {
        value = source;
      } else {
        const bytes =
          typeof source === 'string'
            ? await fetchBytes(source, {
                signal: controller.signal,
                requestInit: this.host.requestInit,
                crossOrigin: this.host.crossorigin,
                fetchBytes: this.host.fetchBytes,
                onProgress: (loaded, total) => this.emit('progress', { layer: this.spec.layer, loaded, total }),
              })
            : await toBytes(source as ArrayBuffer | ArrayBufferView | Blob);
        if (controller.signal.aborted) return;
        value = await this.spec.parse(bytes);
      }
      if (controller.signal.aborted) return;
      this.spec.apply(value);
      this.emit('load', { layer: this.spec.layer, url });
    } catch (error) {
      if (controller.signal.aborted || (error instanceof FetchError && error.code === 'aborted')) return;
      const detail: ErrorEventDetail = {
        layer: this.spec.layer,
        url,
        code: errorCode(error),
        message: error instanceof Error ? error.message : String(error),
      };
      this.emit('error', detail);
    } finally {
      if (this.controller === controller) this.controller = null;
      this.loads.endLoad();
    }
  }

  /** Stops a running load without applying anything. */
  abort(): void {
    this.controller?.abort();
    this.controller = null;
  }

  // NOTE: like <img> and <video>, these events do not bubble: a bubbling 'error' would reach window
  // and look like an uncaught script error to page-level error trackers.
  private emit(type: string, detail: object): void {
    this.host.dispatchEvent(new CustomEvent(type, { detail }));
  }
}
