// Byte ranges of a file over HTTP: `Range` requests with `fetch`, the file's identity pinned by its
// first answer (ETag, else Last-Modified, sent back as If-Range) so that a file replaced between two
// requests is refused rather than read as a mix of two files, and servers that ignore Range (200 with
// the whole file) detected on the first request, whose body then serves as the one streamed
// download of the fallback. Works in a worker, on a page and in Node >= 20 (global fetch).
import { FetchError } from './fetch-bytes.js';

/** Bytes asked for from the end of the file by the first request: a zip's end record, its comment (at most 64 KiB) and usually its whole directory. */
export const DEFAULT_TAIL_BYTES = 64 * 1024 + 22;

/** A file that can be read by byte ranges. */
export interface RangeSource {
  /** The file's length in bytes. */
  readonly size: number;
  /** Bytes [start, end) of the file. */
  read(start: number, end: number, signal?: AbortSignal): Promise<Uint8Array>;
  /** Body bytes received so far over every request, and the number of requests. */
  readonly bytesFetched: number;
  readonly requests: number;
}

export interface HttpRangeOptions {
  /** Headers, credentials, ... for every request (a portal's token). */
  requestInit?: RequestInit;
  /** Bytes of the first (tail) request. */
  tailBytes?: number;
  signal?: AbortSignal;
  /** The fetch to use (default: the global one). */
  fetch?: typeof fetch;
}

/** What opening a URL gave: a range source (with the file's tail already read), or the server's whole-file answer to stream. */
export type OpenedRange =
  | { kind: 'ranges'; source: HttpRangeSource; tail: Uint8Array; tailStart: number }
  | { kind: 'whole-file'; response: Response; reason: string };

function headerOf(response: Response, name: string): string | null {
  return response.headers.get(name);
}

/** "bytes a-b/total" -> [a, b, total] (total NaN for "*"), or null. */
export function parseContentRange(value: string | null): [number, number, number] | null {
  const match = value === null ? null : /^\s*bytes\s+(\d+)-(\d+)\/(\d+|\*)\s*$/i.exec(value);
  if (!match) return null;
  return [Number(match[1]), Number(match[2]), match[3] === '*' ? NaN : Number(match[3])];
}

async function bodyBytes(response: Response, onBytes: (n: number) => void): Promise<Uint8Array> {
  const buffer = new Uint8Array(await response.arrayBuffer());
  onBytes(buffer.length);
  return buffer;
}

/** A file on an HTTP server that honours Range. Make one with HttpRangeSource.open. */
export class HttpRangeSource implements RangeSource {
  bytesFetched = 0;
  requests = 0;

  private constructor(
    readonly url: string,
    readonly size: number,
    /** ETag (strong) or Last-Modified of the first answer, sent as If-Range; null when the server gave neither. */
    readonly validator: string | null,
    private readonly init: RequestInit,
    private readonly fetchFn: typeof fetch,
  ) {}

  /**
   * Asks for the last `tailBytes` of `url`. A 206 with a readable Content-Range and no content coding
   * gives a range source; anything else that is a success (200: the server ignores Range; a
   * Content-Encoding on the range; a Content-Range the page may not read because CORS does not
   * expose it) gives the response to read whole. HTTP errors throw FetchError `http-<status>`.
   */
  static async open(url: string, options: HttpRangeOptions = {}): Promise<OpenedRange> {
    // NOTE: the global fetch called as a method of another object throws 'Illegal invocation' in Chromium.
    const fetchFn: typeof fetch = options.fetch ?? ((input, init) => fetch(input, init));
    const init = options.requestInit ?? {};
    const tailBytes = options.tailBytes ?? DEFAULT_TAIL_BYTES;
    const headers = new Headers(init.headers);
    headers.set('Range', `bytes=-${tailBytes}`);
    let response: Response;
    try {
      response = await fetchFn(url, { ...init, headers, ...(options.signal ? { signal: options.signal } : {}) });
    } catch (error) {
      if (options.signal?.aborted) throw new FetchError('aborted', `Loading ${url} was replaced by a newer load.`);
      throw new FetchError('network', `Loading ${url} failed: ${error instanceof Error ? error.message : String(error)}.`);
    }
    if (response.status === 416) {
      // An empty file (no byte to give): read it whole.
      await response.body?.cancel();
      const whole = await fetchFn(url, { ...init, ...(options.signal ? { signal: options.signal } : {}) });
      if (!whole.ok) throw new FetchError(`http-${whole.status}`, `Loading ${url} failed: HTTP ${whole.status} ${whole.statusText}.`);
      return { kind: 'whole-file', response: whole, reason: 'the server answered the range request with 416' };
    }
    if (!response.ok) throw new FetchError(`http-${response.status}`, `Loading ${url} failed: HTTP ${response.status} ${response.statusText}.`);
    if (response.status !== 206) return { kind: 'whole-file', response, reason: `the server ignores Range (HTTP ${response.status})` };
    const range = parseContentRange(headerOf(response, 'content-range'));
    const coding = headerOf(response, 'content-encoding');
    if (range === null || !Number.isFinite(range[2]) || (coding !== null && coding !== 'identity')) {
      await response.body?.cancel();
      const whole = await fetchFn(url, { ...init, ...(options.signal ? { signal: options.signal } : {}) });
      if (!whole.ok) throw new FetchError(`http-${whole.status}`, `Loading ${url} failed: HTTP ${whole.status} ${whole.statusText}.`);
      const reason =
        range === null
          ? 'the range answer has no Content-Range the page may read (expose it with Access-Control-Expose-Headers)'
          : coding !== null && coding !== 'identity'
            ? `the range answer is ${coding}-encoded`
            : 'the server does not say the file length';
      return { kind: 'whole-file', response: whole, reason };
    }
    const etag = headerOf(response, 'etag');
    const validator = etag !== null && !etag.startsWith('W/') ? etag : headerOf(response, 'last-modified');
    const source = new HttpRangeSource(url, range[2], validator, init, fetchFn);
    source.requests = 1;
    const tail = await bodyBytes(response, (n) => (source.bytesFetched += n));
    if (tail.length !== range[1] - range[0] + 1) {
      throw new FetchError('network', `Loading ${url}: the server sent ${tail.length} bytes for the range ${range[0]}-${range[1]}.`);
    }
    return { kind: 'ranges', source, tail, tailStart: range[0] };
  }

  async read(start: number, end: number, signal?: AbortSignal): Promise<Uint8Array> {
    if (!(start >= 0 && end <= this.size && start <= end)) throw new RangeError(`bytes ${start}-${end} are not in the ${this.size}-byte file`);
    if (start === end) return new Uint8Array(0);
    const headers = new Headers(this.init.headers);
    headers.set('Range', `bytes=${start}-${end - 1}`);
    if (this.validator !== null) headers.set('If-Range', this.validator);
    this.requests++;
    let response: Response;
    try {
      response = await this.fetchFn(this.url, { ...this.init, headers, ...(signal ? { signal } : {}) });
    } catch (error) {
      if (signal?.aborted) throw new FetchError('aborted', `Loading ${this.url} was replaced by a newer load.`);
      throw new FetchError('network', `Loading ${this.url} failed: ${error instanceof Error ? error.message : String(error)}.`);
    }
    if (!response.ok) throw new FetchError(`http-${response.status}`, `Loading ${this.url} failed: HTTP ${response.status} ${response.statusText}.`);
    const range = parseContentRange(headerOf(response, 'content-range'));
    if (response.status !== 206 || range === null || range[0] !== start || range[1] !== end - 1 || range[2] !== this.size) {
      await response.body?.cancel();
      throw new FetchError(
        'changed',
        `${this.url} changed on the server while it was being read (the range ${start}-${end - 1} came back as ` +
          `${response.status === 206 ? `bytes ${headerOf(response, 'content-range')}` : `HTTP ${response.status}, the whole file`}); load it again.`,
      );
    }
    const bytes = await bodyBytes(response, (n) => (this.bytesFetched += n));
    if (bytes.length !== end - start) throw new FetchError('network', `Loading ${this.url}: the server sent ${bytes.length} bytes for a ${end - start}-byte range.`);
    return bytes;
  }
}

/** One byte range to fetch, and the pieces it serves. */
export interface CoalescedRange<T> {
  start: number;
  end: number;
  parts: { start: number; end: number; item: T }[];
}

/**
 * Sorted, non-overlapping ranges joined where the gap between neighbours is at most `gapBytes`
 * (one request instead of two costs less than the gap), and cut so that none is longer than
 * `maxBytes` (unless one part is).
 */
export function coalesceRanges<T>(parts: { start: number; end: number; item: T }[], gapBytes: number, maxBytes = Infinity): CoalescedRange<T>[] {
  const sorted = parts.filter((p) => p.end > p.start).sort((a, b) => a.start - b.start);
  const out: CoalescedRange<T>[] = [];
  for (const part of sorted) {
    const last = out[out.length - 1];
    if (last && part.start - last.end <= gapBytes && part.end - last.start <= maxBytes) {
      last.end = Math.max(last.end, part.end);
      last.parts.push(part);
    } else {
      out.push({ start: part.start, end: part.end, parts: [part] });
    }
  }
  return out;
}

/**
 * Runs `task` on every item with at most `concurrency` at once, and hands results to `deliver` in
 * item order (a result waits for those before it). Stops at the first error.
 */
export async function inOrder<I, R>(items: readonly I[], concurrency: number, task: (item: I, index: number) => Promise<R>, deliver: (result: R, index: number) => void): Promise<void> {
  const results = new Map<number, R>();
  let next = 0;
  let delivered = 0;
  let failure: unknown = null;
  const worker = async () => {
    while (failure === null && next < items.length) {
      const index = next++;
      try {
        results.set(index, await task(items[index]!, index));
      } catch (error) {
        failure ??= error;
        return;
      }
      while (results.has(delivered)) {
        const result = results.get(delivered)!;
        results.delete(delivered);
        deliver(result, delivered++);
      }
    }
  };
  await Promise.all(Array.from({ length: Math.max(1, Math.min(concurrency, items.length)) }, worker));
  if (failure !== null) throw failure;
}
