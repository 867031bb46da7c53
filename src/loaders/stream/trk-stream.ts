// TrackVis .trk read as a stream: the 1000-byte header, then records (int32 point count, the
// points with their scalars, the properties) parsed as their bytes arrive. Same header checks and
// points as parseTrk (src/loaders/trk.ts shares readTrkHeader and trkHeaderRecord with it).
import { LoaderError, checkSize, type LoaderOptions } from '../errors.js';
import { TRK_HEADER_BYTES, checkTrkMagic, readTrkHeader, trkHeaderRecord, type TrkHeader } from '../trk.js';
import { BatchBuilder, joinPending } from './batch-builder.js';
import type { StreamEnd, StreamlineBatch, TractogramStreamParser } from './types.js';

const WORD_BYTES = 4;
const COORDS_PER_POINT = 3;

type State = 'header' | 'count' | 'points' | 'properties' | 'after-records';

function truncated(message: string): never {
  throw new LoaderError('truncated', message);
}

/** An incremental TRK parser (no gzip: give it inflated bytes, see streamTractogram). */
export class TrkStreamParser implements TractogramStreamParser {
  private state: State = 'header';
  private pending: Uint8Array = new Uint8Array(0);
  /** Stream offset of pending[0]. */
  private consumed = 0;
  private received = 0;
  private h: TrkHeader | null = null;
  private builder: BatchBuilder | null = null;
  private pointBytes = 0;
  private remainingPoints = 0;
  private recordPoints = 0;
  private recordAt = 0;
  private count = 0;
  private nonFinitePoints = 0;
  private trailing = 0;

  constructor(private readonly options?: LoaderOptions) {}

  get streamlines(): number {
    return this.builder?.streamlines ?? 0;
  }

  get retainedBytes(): number {
    return this.pending.byteLength + (this.builder?.retainedBytes ?? 0);
  }

  push(chunk: Uint8Array): StreamlineBatch[] {
    this.received += chunk.length;
    checkSize(this.received, this.options, 'The TRK file');
    if (this.state === 'after-records') {
      this.trailing += chunk.length;
      return [];
    }
    const buf = joinPending(this.pending, chunk);
    let p = 0;
    if (this.state === 'header') {
      checkTrkMagic(buf);
      if (buf.length < TRK_HEADER_BYTES) {
        this.pending = buf === chunk ? chunk.slice() : buf;
        return [];
      }
      this.start(readTrkHeader(buf));
      p = TRK_HEADER_BYTES;
    }
    p = this.records(buf, p);
    this.consumed += p;
    // A copy: never keep a caller's chunk (or its whole buffer) alive for a few bytes.
    this.pending = buf.slice(p);
    const batch = this.builder!.take();
    return batch ? [batch] : [];
  }

  end(): { batches: StreamlineBatch[]; end: StreamEnd } {
    const at = this.consumed;
    const left = this.pending.length;
    switch (this.state) {
      case 'header':
        checkTrkMagic(this.pending);
        truncated(`The TRK file has ${left} bytes, fewer than its ${TRK_HEADER_BYTES}-byte header: the file is truncated.`);
      // falls through (truncated never returns)
      case 'count':
        if (left > 0) truncated(`The TRK file ends ${left} byte(s) into the point count of streamline ${this.count} (byte ${at}): the file is truncated.`);
        if (this.h!.nCount > 0 && this.count < this.h!.nCount) {
          truncated(`TRK header says ${this.h!.nCount} streamlines but the file ends after ${this.count} of them: the file is truncated.`);
        }
        break;
      case 'points':
      case 'properties':
        truncated(
          `TRK streamline ${this.count} (byte ${this.recordAt}) has ${this.recordPoints} points, but the file ends inside it: ` +
            'the file is truncated (or that point count is corrupt).',
        );
      // falls through
      case 'after-records':
        break;
    }
    const h = this.h!;
    const builder = this.builder!;
    checkSize((builder.streamlines + 1) * Uint32Array.BYTES_PER_ELEMENT, this.options, 'The TRK streamline offsets');
    const header = trkHeaderRecord(h, this.count, this.nonFinitePoints, this.trailing);
    return { batches: [], end: { header, streamlines: this.count, points: this.pointsSeen } };
  }

  private pointsSeen = 0;

  private start(h: TrkHeader): void {
    this.h = h;
    this.pointBytes = (COORDS_PER_POINT + h.nScalars) * WORD_BYTES;
    this.builder = new BatchBuilder(
      h.pointScalars.map((c) => ({ name: c.name, components: c.components })),
      h.streamlineProps.map((c) => ({ name: c.name, components: c.components })),
      this.options,
      'TRK',
    );
    this.state = 'count';
  }

  /** Parses the records in buf from p on; returns where it stopped (the start of an incomplete piece). */
  private records(buf: Uint8Array, p: number): number {
    const h = this.h!;
    const builder = this.builder!;
    const view = new DataView(buf.buffer, buf.byteOffset, buf.byteLength);
    const little = h.little;
    const [a00, a01, a02, a03, a10, a11, a12, a13, a20, a21, a22, a23] = h.affine as [
      number, number, number, number, number, number, number, number, number, number, number, number,
    ];
    const scalars = builder.perPoint.map((c, i) => ({ column: c, start: h.pointScalars[i]!.start }));
    const props = builder.perStreamline.map((c, i) => ({ column: c, start: h.streamlineProps[i]!.start }));
    const propertyBytes = h.nProperties * WORD_BYTES;
    const length = buf.length;
    for (;;) {
      if (this.state === 'count') {
        if (length - p < WORD_BYTES) return p;
        const n = view.getInt32(p, little);
        if (n < 0) {
          throw new LoaderError(
            'corrupt',
            `TRK streamline ${this.count} (byte ${this.consumed + p}) has a point count of ${n}; a count cannot be negative, so the file is corrupt.`,
          );
        }
        this.recordAt = this.consumed + p;
        this.recordPoints = n;
        this.remainingPoints = n;
        p += WORD_BYTES;
        this.state = 'points';
      }
      if (this.state === 'points') {
        const k = Math.min(this.remainingPoints, Math.floor((length - p) / this.pointBytes));
        if (k > 0) {
          builder.reserve(k);
          const points = builder.points;
          let q = builder.pointCount;
          for (let i = 0; i < k; i++, q++, p += this.pointBytes) {
            const x = view.getFloat32(p, little);
            const y = view.getFloat32(p + 4, little);
            const z = view.getFloat32(p + 8, little);
            const rx = a00 * x + a01 * y + a02 * z + a03;
            const ry = a10 * x + a11 * y + a12 * z + a13;
            const rz = a20 * x + a21 * y + a22 * z + a23;
            points[3 * q] = rx;
            points[3 * q + 1] = ry;
            points[3 * q + 2] = rz;
            // v - v is 0 for finite v and NaN for NaN/Inf (as parseTrk counts them).
            if (rx - rx !== 0 || ry - ry !== 0 || rz - rz !== 0) this.nonFinitePoints++;
            for (const { column, start } of scalars) {
              const from = p + (COORDS_PER_POINT + start) * WORD_BYTES;
              for (let c = 0; c < column.components; c++) column.values[q * column.components + c] = view.getFloat32(from + c * WORD_BYTES, little);
            }
          }
          builder.pointCount = q;
          this.remainingPoints -= k;
          this.pointsSeen += k;
        }
        if (this.remainingPoints > 0) return p;
        this.state = 'properties';
      }
      if (this.state === 'properties') {
        if (length - p < propertyBytes) return p;
        if (props.length > 0) {
          const row = builder.reserveStreamlineRow();
          for (const { column, start } of props) {
            for (let c = 0; c < column.components; c++) column.values[row * column.components + c] = view.getFloat32(p + (start + c) * WORD_BYTES, little);
          }
        }
        p += propertyBytes;
        builder.close();
        this.count++;
        if (h.nCount > 0 && this.count === h.nCount) {
          this.state = 'after-records';
          this.trailing += length - p;
          return length;
        }
        this.state = 'count';
      }
    }
  }
}
