// A tractogram parsed while it downloads and packed for the GPU, in the parse worker (or on the page
// when no worker runs): the streamlines received so far are packed and handed out now and then as a
// partial picture, growing geometrically so that all the partial packing together costs a fraction
// of packing the whole file once; at the end, the whole tractogram, exactly as
// parseTractsFile gives it for the same bytes. No DOM: it runs in a worker.
import { TractogramAssembler } from '../loaders/stream/assemble.js';
import { streamTractogram } from '../loaders/stream/stream-tractogram.js';
import { packTracts } from '../tracts/tract-style.js';
import type { TractPacking } from '../tracts/tract-layer-style.js';
import type { PackedTracts } from './protocol.js';
import type { FibreGeometry } from '../tracts/fibre-geometry.js';

/** When a partial picture is handed out while a tractogram streams in. */
export interface PartialPolicy {
  /** The first one, this long after the first streamlines could have been shown (a file read faster gets none). */
  firstMs: number;
  /** The later ones, at least this long after the previous one. */
  everyMs: number;
  /** ... and only once the streamlines received are this many times those shown. */
  growth: number;
  /** The first one shows at most this many (the first streamlines of the file): packing them is quick. */
  firstMax: number;
  /** None once this many have come: packing (and drawing) more only delays the whole file. */
  lastMax: number;
  /** None once this share of the file's bytes (when its length is known) has come: the whole is near. */
  lastShare: number;
}

/**
 * A quick file (parsed within 400 ms) is packed once. A long one shows its first 5000 streamlines
 * (or what came) at 0.4 s, then all that came each time that is four times as many, at most every
 * 2 s, up to 200 000 streamlines or half the file's bytes; then the whole file. Measured (bench/STREAMING.md): on 1M
 * streamlines, partial pictures up to 1M doubled the time to `load` on two cores without a GPU.
 */
export const PARTIAL_POLICY: PartialPolicy = { firstMs: 400, everyMs: 2000, growth: 4, firstMax: 5000, lastMax: 200_000, lastShare: 0.5 };
/**
 * The longest a partial picture holds the reading of a stream (see StreamTractsCallbacks.onPartial):
 * a viewer that does not draw (off screen, hidden) does not stall its download for longer.
 */
export const PICTURE_HOLD_MAX_MS = 1000;
/** Settles when `promise` does (fulfilled either way) or after PICTURE_HOLD_MAX_MS, whichever comes first. */
export function withinHoldTime(promise: Promise<unknown>): Promise<void> {
  return new Promise<void>((resolve) => {
    const timer = setTimeout(resolve, PICTURE_HOLD_MAX_MS);
    const done = () => {
      clearTimeout(timer);
      resolve();
    };
    promise.then(done, done);
  });
}
/** Streamline counts go out at most this often. */
const PROGRESS_EVERY_MS = 100;

export interface StreamTractsCallbacks {
  /**
   * The streamlines so far, packed (their header is empty, their colours need only what came). A
   * promise returned holds the reading of further chunks (and so the parsing) until it settles: the
   * first picture is drawn without the rest of the file competing for the cores.
   */
  onPartial?(packed: PackedTracts): void | Promise<unknown>;
  /** Streamlines parsed so far. */
  onProgress?(streamlines: number): void;
  /**
   * In the parse worker only: the whole file's packed tracts, before the promise gives them with
   * their tractogram (uploaded now, their arrays can go before the tractogram arrives).
   */
  onGeometry?(geometry: FibreGeometry): void;
  /** The file's length in bytes as the download says (Content-Length), 0 when unknown. */
  expectedBytes?(): number;
}

/**
 * Parses and packs a tractogram (TRK, TCK, TRX; gzip by its magic) from chunks as they arrive.
 * Resolves with the whole file, parsed and packed; rejects with the parsers' LoaderErrors, or the
 * signal's reason once aborted.
 */
export async function streamPackedTracts(
  chunks: AsyncIterable<Uint8Array>,
  packing: TractPacking,
  callbacks: StreamTractsCallbacks = {},
  signal?: AbortSignal,
  policy: PartialPolicy = PARTIAL_POLICY,
): Promise<PackedTracts> {
  const assembler = new TractogramAssembler();
  let received = 0;
  /** What a partial picture holds the reading for (see onPartial). */
  const gate: { hold: Promise<unknown> | null } = { hold: null };
  const counted = (async function* () {
    for await (const chunk of chunks) {
      received += chunk.length;
      yield chunk;
      const held = gate.hold;
      gate.hold = null;
      if (held) await held;
    }
  })();
  const expected = () => callbacks.expectedBytes?.() ?? 0;
  const nearEnd = () => expected() > 0 && received >= policy.lastShare * expected();
  const start = performance.now();
  let shown = 0;
  let lastPartial = start;
  let lastProgress = -Infinity;
  const due = (now: number) =>
    callbacks.onPartial !== undefined &&
    assembler.streamlines > 0 &&
    assembler.streamlines <= policy.lastMax &&
    !nearEnd() &&
    assembler.streamlines >= shown * policy.growth &&
    now - lastPartial >= (shown === 0 ? policy.firstMs : policy.everyMs);
  const showPartial = () => {
    const now = performance.now();
    if (!due(now)) return;
    const tracts = assembler.soFar(shown === 0 ? policy.firstMax : Infinity);
    shown = tracts.offsets.length - 1;
    lastProgress = now;
    callbacks.onProgress?.(assembler.streamlines);
    const held = callbacks.onPartial!({ tracts, ...packTracts(tracts, packing) });
    if (held) gate.hold = withinHoldTime(held);
    // Packing takes a while: the next wait starts after it.
    lastPartial = performance.now();
  };
  // NOTE: also on a timer: a download that stalls after its first streamlines still shows them.
  const timer = callbacks.onPartial ? setInterval(showPartial, Math.max(20, Math.min(policy.firstMs, policy.everyMs) / 2)) : undefined;
  try {
    const streamed = await streamTractogram(counted, {
      ...(signal ? { signal } : {}),
      onBatch: (batch, progress) => {
        assembler.add(batch);
        const now = performance.now();
        if (now - lastProgress >= PROGRESS_EVERY_MS) {
          lastProgress = now;
          callbacks.onProgress?.(progress.streamlines);
        }
        showPartial();
      },
    });
    clearInterval(timer);
    callbacks.onProgress?.(streamed.end.streamlines);
    const tracts = assembler.finish(streamed.end);
    return { tracts, ...packTracts(tracts, packing) };
  } finally {
    clearInterval(timer);
  }
}
