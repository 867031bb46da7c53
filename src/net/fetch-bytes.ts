import { concatChunks } from '../loaders/concat.js';
import type { FetchBytesHook } from '../types.js';

/** Codes of a failed download: `http-<status>`, `network`, `aborted` (a newer load replaced it), or `changed` (the file changed on the server between two range requests). */
export type FetchErrorCode = `http-${number}` | 'network' | 'aborted' | 'changed';

/** A download that did not deliver its bytes. */
export class FetchError extends Error {
  constructor(
    readonly code: FetchErrorCode,
    message: string,
  ) {
    super(message);
    this.name = 'FetchError';
  }
}

export type { FetchBytesHook } from '../types.js';

export interface FetchOptions {
  signal: AbortSignal;
  requestInit?: RequestInit | undefined;
  crossOrigin?: string | null | undefined;
  fetchBytes?: FetchBytesHook | undefined;
  onProgress?: ((loaded: number, total: number) => void) | undefined;
  /** The length the server declares (Content-Length), 0 when it declares none; once, before the first chunk. */
  onLength?: ((bytes: number) => void) | undefined;
}

/** Credentials mode the `crossorigin` attribute asks for, as <img crossorigin> defines it. */
export function credentialsFor(crossOrigin: string | null | undefined): RequestCredentials | undefined {
  if (crossOrigin === 'use-credentials') return 'include';
  if (crossOrigin === 'anonymous' || crossOrigin === '') return 'same-origin';
  return undefined;
}

/** Downloads `url` with progress, honouring abort, requestInit, crossorigin and a portal's fetchBytes hook. */
export async function fetchBytes(url: string, options: FetchOptions): Promise<Uint8Array> {
  const chunks: Uint8Array[] = [];
  for await (const chunk of fetchChunks(url, options)) chunks.push(chunk);
  return concatChunks(chunks);
}

/**
 * Downloads `url` as its chunks arrive (what fetchBytes joins): progress after each, the same
 * FetchErrors. A portal's fetchBytes hook gives its bytes as one chunk.
 */
export async function* fetchChunks(url: string, options: FetchOptions): AsyncGenerator<Uint8Array> {
  const { signal, onProgress } = options;
  try {
    if (options.fetchBytes) {
      const result = await options.fetchBytes(url, { signal });
      const bytes = await toBytes(result);
      onProgress?.(bytes.length, bytes.length);
      yield bytes;
      return;
    }
    const credentials = credentialsFor(options.crossOrigin);
    const response = await fetch(url, {
      ...options.requestInit,
      ...(credentials ? { credentials } : {}),
      signal,
    });
    if (!response.ok) {
      throw new FetchError(`http-${response.status}`, `Loading ${url} failed: HTTP ${response.status} ${response.statusText}.`);
    }
    const total = Number(response.headers.get('content-length')) || 0;
    options.onLength?.(total);
    if (!response.body) {
      const bytes = new Uint8Array(await response.arrayBuffer());
      onProgress?.(bytes.length, bytes.length);
      yield bytes;
      return;
    }
    const reader = response.body.getReader();
    let loaded = 0;
    try {
      for (;;) {
        const { done, value } = await reader.read();
        // NOTE: a read after the download was aborted is refused here, whatever the body still gives.
        if (signal.aborted) throw new FetchError('aborted', `Loading ${url} was replaced by a newer load.`);
        if (done) break;
        if (value.length === 0) continue;
        loaded += value.length;
        onProgress?.(loaded, Math.max(total, loaded));
        yield value;
      }
    } finally {
      // A consumer that stops early (a refused file) stops the download.
      reader.cancel().catch(() => undefined);
    }
    onProgress?.(loaded, loaded);
  } catch (error) {
    if (error instanceof FetchError) throw error;
    if (signal.aborted) throw new FetchError('aborted', `Loading ${url} was replaced by a newer load.`);
    const reason = error instanceof Error ? error.message : String(error);
    throw new FetchError('network', `Loading ${url} failed: ${reason}. Check the URL, the network and the server's CORS headers.`);
  }
}

/** Bytes of anything a caller may hand over directly. */
export async function toBytes(data: ArrayBuffer | ArrayBufferView | Blob): Promise<Uint8Array> {
  if (data instanceof Uint8Array) return data;
  if (ArrayBuffer.isView(data)) return new Uint8Array(data.buffer, data.byteOffset, data.byteLength);
  if (data instanceof ArrayBuffer) return new Uint8Array(data);
  return new Uint8Array(await data.arrayBuffer());
}
