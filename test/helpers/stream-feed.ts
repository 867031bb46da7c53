// Feeds bytes to an incremental tractogram parser in random chunk sizes and puts the batches back
// together, so a test can compare the result with the batch parser's.
import type { StreamEnd, StreamlineBatch, TractogramStreamParser } from '../../src/loaders/stream/types.js';

/** A small deterministic PRNG (mulberry32): the same seed gives the same chunking. */
export function prng(seed: number): () => number {
  let a = seed >>> 0;
  return () => {
    a = (a + 0x6d2b79f5) >>> 0;
    let t = a;
    t = Math.imul(t ^ (t >>> 15), t | 1);
    t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
}

/** Chunk sizes from 1 byte to `max` bytes, log-uniform, so both tiny and large pieces occur. */
export function randomChunks(bytes: Uint8Array, random: () => number, max = 1 << 16): Uint8Array[] {
  const out: Uint8Array[] = [];
  for (let at = 0; at < bytes.length; ) {
    const size = Math.max(1, Math.floor(Math.exp(random() * Math.log(max))));
    out.push(bytes.subarray(at, Math.min(bytes.length, at + size)));
    at += size;
  }
  return out;
}

export interface Reassembled<End extends StreamEnd> {
  points: Float32Array;
  offsets: Uint32Array;
  dataPerPoint: Record<string, { components: number; values: Float32Array }>;
  dataPerStreamline: Record<string, { components: number; values: Float32Array }>;
  end: End;
  batches: number;
  /** Most bytes the parser held after any push. */
  peakRetainedBytes: number;
}

/** Joins batches into one tractogram-like result (offsets renumbered, values concatenated). */
export function joinBatches(batches: StreamlineBatch[]): Omit<Reassembled<StreamEnd>, 'end' | 'batches' | 'peakRetainedBytes'> {
  const totalPoints = batches.reduce((n, b) => n + b.points.length, 0);
  const totalStreamlines = batches.reduce((n, b) => n + b.offsets.length - 1, 0);
  const points = new Float32Array(totalPoints);
  const offsets = new Uint32Array(totalStreamlines + 1);
  const dpp: Record<string, { components: number; parts: Float32Array[] }> = {};
  const dps: Record<string, { components: number; parts: Float32Array[] }> = {};
  let p = 0;
  let s = 0;
  for (const batch of batches) {
    if (batch.firstStreamline !== s) throw new Error(`batch starts at streamline ${batch.firstStreamline}, expected ${s}`);
    points.set(batch.points, 3 * p);
    for (let i = 0; i < batch.offsets.length - 1; i++) offsets[s + i] = p + batch.offsets[i]!;
    s += batch.offsets.length - 1;
    p += batch.points.length / 3;
    for (const [target, source] of [
      [dpp, batch.dataPerPoint],
      [dps, batch.dataPerStreamline],
    ] as const) {
      for (const [name, v] of Object.entries(source ?? {})) (target[name] ??= { components: v.components, parts: [] }).parts.push(v.values);
    }
  }
  offsets[s] = p;
  const join = (m: typeof dpp) =>
    Object.fromEntries(
      Object.entries(m).map(([name, { components, parts }]) => {
        const values = new Float32Array(parts.reduce((n, a) => n + a.length, 0));
        let at = 0;
        for (const part of parts) values.set(part, (at += part.length) - part.length);
        return [name, { components, values }];
      }),
    );
  return { points, offsets, dataPerPoint: join(dpp), dataPerStreamline: join(dps) };
}

/** Feeds `chunks` to `parser` and joins what it gave. Errors propagate (LoaderError from push or end). */
export function feed<End extends StreamEnd>(parser: TractogramStreamParser<End>, chunks: Iterable<Uint8Array>): Reassembled<End> {
  const batches: StreamlineBatch[] = [];
  let peak = 0;
  for (const chunk of chunks) {
    batches.push(...parser.push(chunk));
    peak = Math.max(peak, parser.retainedBytes);
  }
  const last = parser.end();
  batches.push(...last.batches);
  return { ...joinBatches(batches), end: last.end, batches: batches.length, peakRetainedBytes: peak };
}
