// Collects the points of the streamlines a push completes and hands them out as one batch; the
// points of a streamline still unfinished at the end of a push stay for the next one.
import { checkSize, type LoaderOptions } from '../errors.js';
import type { BatchValues, StreamlineBatch } from './types.js';

/** Points a builder starts with room for. */
const INITIAL_POINTS = 4096;

/** Named per-point or per-streamline columns the builder fills next to the points. */
export interface ColumnSpec {
  name: string;
  components: number;
}

class Growable {
  values: Float32Array;
  constructor(
    readonly name: string,
    readonly components: number,
    rows: number,
  ) {
    this.values = new Float32Array(Math.max(1, rows) * components);
  }
  reserve(rows: number): void {
    const needed = rows * this.components;
    if (needed <= this.values.length) return;
    const grown = new Float32Array(Math.max(needed, 2 * this.values.length));
    grown.set(this.values);
    this.values = grown;
  }
}

export class BatchBuilder {
  /** x, y, z of the points collected (completed streamlines first, then the unfinished one). */
  points = new Float32Array(3 * INITIAL_POINTS);
  /** Points collected. */
  pointCount = 0;
  /** Start (in points) of each completed streamline not yet handed out. */
  private starts: number[] = [];
  /** Where the unfinished streamline starts. */
  private open = 0;
  /** Streamlines handed out before this batch. */
  private handedOut = 0;
  /** Points of every streamline completed so far (for the size cap). */
  private totalPoints = 0;
  readonly perPoint: Growable[];
  readonly perStreamline: Growable[];
  private completedRows = 0;

  constructor(
    perPoint: readonly ColumnSpec[],
    perStreamline: readonly ColumnSpec[],
    private readonly options: LoaderOptions | undefined,
    private readonly what: string,
  ) {
    this.perPoint = perPoint.map((c) => new Growable(c.name, c.components, INITIAL_POINTS));
    this.perStreamline = perStreamline.map((c) => new Growable(c.name, c.components, 64));
  }

  /** Streamlines handed out or completed so far. */
  get streamlines(): number {
    return this.handedOut + this.starts.length;
  }

  /** Makes room for `extra` more points (and their per-point values); the cap is checked here. */
  reserve(extra: number): void {
    const needed = this.pointCount + extra;
    checkSize((this.totalPoints + (needed - this.open)) * 12, this.options, `The ${this.what} points`);
    if (3 * needed > this.points.length) {
      const grown = new Float32Array(Math.max(3 * needed, 2 * this.points.length));
      grown.set(this.points.subarray(0, 3 * this.pointCount));
      this.points = grown;
    }
    for (const column of this.perPoint) column.reserve(needed);
  }

  /** The unfinished streamline is complete (its points were written up to pointCount). */
  close(): void {
    this.starts.push(this.open);
    this.totalPoints += this.pointCount - this.open;
    this.open = this.pointCount;
  }

  /** The unfinished streamline ends at point `end` of the file (TRX: its offsets say where, the points may run on). */
  closeAtFilePoint(end: number): void {
    const local = end - this.basePoint;
    this.starts.push(this.open);
    this.totalPoints += local - this.open;
    this.open = local;
  }

  /** Points handed out before points[0] (file index of the builder's first point). */
  basePoint = 0;

  /** Drops the unfinished streamline's points (TCK: a run of NaN triplets makes no streamline). */
  get openPoints(): number {
    return this.pointCount - this.open;
  }

  /** Row index for the per-streamline values of the streamline being read (call before close()). */
  reserveStreamlineRow(): number {
    for (const column of this.perStreamline) column.reserve(this.completedRows + 1);
    return this.completedRows++;
  }

  /** The completed streamlines as one batch (null if none); the unfinished one's points move to the front. */
  take(): StreamlineBatch | null {
    const n = this.starts.length;
    if (n === 0) return null;
    const end = this.open;
    const offsets = new Uint32Array(n + 1);
    for (let i = 0; i < n; i++) offsets[i] = this.starts[i]!;
    offsets[n] = end;
    const batch: StreamlineBatch = { firstStreamline: this.handedOut, points: this.points.slice(0, 3 * end), offsets };
    if (this.perPoint.length > 0) {
      batch.dataPerPoint = Object.fromEntries(this.perPoint.map((c) => [c.name, { components: c.components, values: c.values.slice(0, end * c.components) } satisfies BatchValues]));
    }
    if (this.perStreamline.length > 0) {
      batch.dataPerStreamline = Object.fromEntries(
        this.perStreamline.map((c) => [c.name, { components: c.components, values: c.values.slice(0, n * c.components) } satisfies BatchValues]),
      );
    }
    // Move the unfinished streamline to the front.
    const rest = this.pointCount - end;
    this.points.copyWithin(0, 3 * end, 3 * this.pointCount);
    for (const c of this.perPoint) c.values.copyWithin(0, end * c.components, this.pointCount * c.components);
    for (const c of this.perStreamline) c.values.copyWithin(0, n * c.components, this.completedRows * c.components);
    this.completedRows -= n;
    this.pointCount = rest;
    this.open = 0;
    this.starts = [];
    this.handedOut += n;
    this.basePoint += end;
    return batch;
  }

  /** Bytes held: the arrays' capacity. */
  get retainedBytes(): number {
    let bytes = this.points.byteLength;
    for (const c of this.perPoint) bytes += c.values.byteLength;
    for (const c of this.perStreamline) bytes += c.values.byteLength;
    return bytes + 8 * this.starts.length;
  }
}

/** The bytes left over from the last push followed by the new chunk, as one array. */
export function joinPending(pending: Uint8Array, chunk: Uint8Array): Uint8Array {
  if (pending.length === 0) return chunk;
  const out = new Uint8Array(pending.length + chunk.length);
  out.set(pending);
  out.set(chunk, pending.length);
  return out;
}
