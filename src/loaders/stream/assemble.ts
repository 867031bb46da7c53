// The batches of a streamed tractogram put back together: what has come so far (a tractogram to
// draw while the rest downloads) and, once the stream has ended, exactly what parseTractogram
// returns for the same bytes (src/loaders/index.ts).
import type { Tractogram, TrxTractogram } from '../types.js';
import type { BatchValues, StreamEnd, StreamlineBatch, TrxStreamEnd } from './types.js';

/** Named values gathered batch by batch. */
class Column {
  readonly parts: Float32Array[] = [];
  constructor(readonly components: number) {}
  /** The first `rows` rows. */
  joined(rows: number): BatchValues {
    return { components: this.components, values: joinFloats(this.parts, rows * this.components) };
  }
}

export class TractogramAssembler {
  private readonly points: Float32Array[] = [];
  private readonly offsets: Uint32Array[] = [];
  private pointFloats = 0;
  private count = 0;
  private readonly perPoint = new Map<string, Column>();
  private readonly perStreamline = new Map<string, Column>();

  /** Streamlines taken so far. */
  get streamlines(): number {
    return this.count;
  }

  /** Points taken so far. */
  get pointCount(): number {
    return this.pointFloats / 3;
  }

  /** Takes the next batch (batches come in file order, as the stream parsers give them). */
  add(batch: StreamlineBatch): void {
    const n = batch.offsets.length - 1;
    if (batch.firstStreamline !== this.count) throw new Error(`a batch starts at streamline ${batch.firstStreamline}, after ${this.count}`);
    const base = this.pointCount;
    // Offsets of the batch's streamlines counted from the start of the file (the last one is the next batch's start).
    const offsets = new Uint32Array(n);
    for (let i = 0; i < n; i++) offsets[i] = base + batch.offsets[i]!;
    this.offsets.push(offsets);
    this.points.push(batch.points);
    this.pointFloats += batch.points.length;
    this.count += n;
    gather(this.perPoint, batch.dataPerPoint);
    gather(this.perStreamline, batch.dataPerStreamline);
  }

  /**
   * The streamlines so far (at most the first `limit`) as a tractogram of their own (copies: the
   * assembler goes on growing). Its header is empty: only the end of the file says what
   * parseTractogram's header holds.
   */
  soFar(limit = this.count): Tractogram {
    const n = Math.max(0, Math.min(limit, this.count));
    const offsets = this.joinedOffsets(n);
    const points = offsets[n]!;
    const tractogram: Tractogram = { points: joinFloats(this.points, 3 * points), offsets, header: {} };
    if (this.perPoint.size > 0) tractogram.dataPerPoint = joinColumns(this.perPoint, points);
    if (this.perStreamline.size > 0) tractogram.dataPerStreamline = joinColumns(this.perStreamline, n);
    return tractogram;
  }

  /** The whole tractogram once the stream has ended: exactly parseTractogram's result for the same bytes. */
  finish(end: StreamEnd | TrxStreamEnd): Tractogram {
    const points = joinFloats(this.points, this.pointFloats);
    const offsets = this.joinedOffsets();
    this.points.length = 0;
    this.offsets.length = 0;
    if (isTrxEnd(end)) {
      const trx: TrxTractogram = { points, offsets, header: end.header, dps: end.dps, dpv: end.dpv, groups: end.groups, dpg: end.dpg };
      if (Object.keys(end.dpv).length > 0) trx.dataPerPoint = end.dpv;
      if (Object.keys(end.dps).length > 0) trx.dataPerStreamline = end.dps;
      return trx;
    }
    const tractogram: Tractogram = { points, offsets, header: end.header };
    if (this.perPoint.size > 0) tractogram.dataPerPoint = joinColumns(this.perPoint, this.pointCount);
    if (this.perStreamline.size > 0) tractogram.dataPerStreamline = joinColumns(this.perStreamline, this.count);
    return tractogram;
  }

  /** The offsets of the first `n` streamlines and where the next starts (n + 1 entries). */
  private joinedOffsets(n = this.count): Uint32Array {
    const out = new Uint32Array(n + 1);
    let at = 0;
    for (const part of this.offsets) {
      if (at > n) break;
      const take = Math.min(part.length, n + 1 - at);
      out.set(take === part.length ? part : part.subarray(0, take), at);
      at += take;
    }
    // All streamlines taken (n = count): the next would start after the last point.
    if (at <= n) out[n] = this.pointCount;
    return out;
  }
}

/** Whether a stream's end is a TRX one (it carries the per-streamline arrays and groups). */
function isTrxEnd(end: StreamEnd | TrxStreamEnd): end is TrxStreamEnd {
  return 'groups' in end;
}

function gather(columns: Map<string, Column>, values: Record<string, BatchValues> | undefined): void {
  for (const [name, v] of Object.entries(values ?? {})) {
    let column = columns.get(name);
    if (!column) columns.set(name, (column = new Column(v.components)));
    column.parts.push(v.values);
  }
}

function joinColumns(columns: Map<string, Column>, rows: number): Record<string, BatchValues> {
  return Object.fromEntries([...columns].map(([name, column]) => [name, column.joined(rows)]));
}

/** The first `length` floats of the parts, one after another. */
function joinFloats(parts: Float32Array[], length: number): Float32Array {
  const out = new Float32Array(length);
  let at = 0;
  for (const part of parts) {
    if (at >= length) break;
    const take = Math.min(part.length, length - at);
    out.set(take === part.length ? part : part.subarray(0, take), at);
    at += take;
  }
  return out;
}
