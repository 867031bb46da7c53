// TRX read as a stream, member by member in the order of their local headers (trx-python writes
// header.json, offsets, positions, then dpg/, dps/, dpv/, groups/). Once header.json and the offsets
// are in, the positions are converted to float32 as their bytes arrive (stored, or deflated through
// fflate's streaming inflater) and handed out streamline by streamline; the small members are kept.
// At the end the central directory (the zip's index, at its tail) is read and the archive goes
// through parseTrx's own checks (trxFromDirectory), so the result, or the error, is parseTrx's.
//
// What cannot be read as a stream is kept and read at the end, as parseTrx would: positions before
// the offsets (or before header.json), or a layout the early check refuses. Members whose sizes
// are not in their local header (a data descriptor: zips written to a pipe) cannot be walked:
// 'unsupported'. A central directory that names a member where the stream found none, or other
// sizes or CRC than the stream found, is 'corrupt' (parseTrx would read what the directory says).
import { Inflate } from 'fflate';
import { LoaderError, checkSize, type LoaderOptions } from '../errors.js';
import {
  FORMAT,
  TRX_DTYPES,
  ZIP_EMPTY_MAGIC,
  ZIP_LOCAL_MAGIC,
  countNonFinitePoints,
  notATrx,
  numbersOf,
  toFloat32,
  trxFromDirectory,
  type TrxArchive,
  type TrxDtype,
} from '../trx.js';
import type { TrxTractogram } from '../types.js';
import {
  FLAG_DATA_DESCRIPTOR,
  LOCAL_HEADER_BYTES,
  METHOD_DEFLATE,
  METHOD_STORED,
  SIG_LOCAL,
  crc32Update,
  dataOffsetOf,
  extract,
  localHeaderLength,
  readCentralDirectory,
  readLocalHeader,
  type LocalHeader,
  type ZipEntry,
} from '../zip.js';
import { BatchBuilder, joinPending } from './batch-builder.js';
import type { StreamlineBatch, TractogramStreamParser, TrxStreamEnd } from './types.js';

const COORDS_PER_POINT = 3;
/** Members other than positions are kept whole: at most this much in all (beyond it: 'too-large'). */
const MAX_KEPT_BYTES = 2 ** 31;

/** A member met in the stream. */
interface Walked {
  at: number;
  local: LocalHeader;
  /** Its local header and data, when kept (every member but streamed positions and skipped ones). */
  kept: Uint8Array[] | null;
  keptBytes: number;
  /** Streamed positions: the CRC-32 of the stored bytes. */
  crc: number;
  streamed: boolean;
  complete: boolean;
}

type State = 'signature' | 'local-header' | 'data' | 'tail';

/** The entry a local header describes, for checks made before the directory is read. */
function entryOf(w: Walked): ZipEntry {
  const { local } = w;
  return { name: local.name, method: local.method, flags: local.flags, crc32: local.crc32, compressedSize: local.compressedSize, size: local.size, localHeaderOffset: w.at };
}

/** Positions member names: positions.3.<dtype> at the root or under one top folder. */
function positionsDtype(name: string): TrxDtype | null {
  const match = /^(?:[^/]+\/)?positions\.3\.([a-z0-9]+)$/.exec(name);
  return match ? (TRX_DTYPES.get(match[1]!) ?? null) : null;
}

/** An incremental TRX parser (no gzip around the zip: give it inflated bytes, see streamTractogram). */
export class TrxStreamParser implements TractogramStreamParser<TrxStreamEnd> {
  private state: State = 'signature';
  private pending: Uint8Array = new Uint8Array(0);
  /** Stream offset of pending[0]. */
  private consumed = 0;
  private received = 0;
  private readonly walked: Walked[] = [];
  private current: Walked | null = null;
  private dataLeft = 0;
  private keptBytes = 0;
  private readonly tail: Uint8Array[] = [];
  private tailAt = -1;
  private tailBytes = 0;
  private readonly builder: BatchBuilder;
  /** Set once positions can be streamed: the validated offsets (NB_STREAMLINES + 1). */
  private offsets: Uint32Array | null = null;
  private dtype: TrxDtype | null = null;
  private vertexBytes = 0;
  private vertexPending: Uint8Array = new Uint8Array(0);
  private vertices = 0;
  private closed = 0;
  private nonFinitePoints = 0;
  private inflater: Inflate | null = null;
  private inflated = 0;

  constructor(private readonly options?: LoaderOptions) {
    this.builder = new BatchBuilder([], [], options, 'TRX');
  }

  get streamlines(): number {
    return this.builder.streamlines;
  }

  get retainedBytes(): number {
    return this.pending.byteLength + this.keptBytes + this.tailBytes + this.vertexPending.byteLength + this.builder.retainedBytes;
  }

  push(chunk: Uint8Array): StreamlineBatch[] {
    this.received += chunk.length;
    checkSize(this.received, this.options, 'The TRX file');
    if (this.received - chunk.length < 4) {
      const head = joinPending(this.pending, chunk);
      for (let i = 0; i < Math.min(4, head.length); i++) if (head[i] !== ZIP_LOCAL_MAGIC[i] && head[i] !== ZIP_EMPTY_MAGIC[i]) throw notATrx();
    }
    if (this.state === 'tail') {
      this.keepTail(chunk);
      return [];
    }
    const buf = joinPending(this.pending, chunk);
    let p = 0;
    for (;;) {
      if (this.state === 'signature') {
        if (buf.length - p < 4) break;
        const signature = new DataView(buf.buffer, buf.byteOffset + p, 4).getUint32(0, true);
        if (signature !== SIG_LOCAL) {
          // The central directory (or anything else after the members): kept for the end.
          this.state = 'tail';
          this.tailAt = this.consumed + p;
          this.keepTail(buf.subarray(p));
          p = buf.length;
          break;
        }
        this.state = 'local-header';
      }
      if (this.state === 'local-header') {
        if (buf.length - p < LOCAL_HEADER_BYTES) break;
        const length = localHeaderLength(buf.subarray(p, p + LOCAL_HEADER_BYTES));
        if (buf.length - p < length) break;
        const headerBytes = buf.subarray(p, p + length);
        this.startMember(this.consumed + p, readLocalHeader(headerBytes, this.consumed + p, FORMAT), headerBytes);
        p += length;
        this.state = 'data';
      }
      if (this.state === 'data') {
        const take = Math.min(this.dataLeft, buf.length - p);
        this.memberData(buf.subarray(p, p + take));
        p += take;
        this.dataLeft -= take;
        if (this.dataLeft > 0) break;
        this.endMember();
        this.state = 'signature';
      }
      if ((this.state as State) === 'tail') break;
    }
    this.consumed += p;
    this.pending = buf.slice(p);
    const batch = this.builder.take();
    return batch ? [batch] : [];
  }

  end(): { batches: StreamlineBatch[]; end: TrxStreamEnd } {
    if (this.received === 0) throw new LoaderError('truncated', 'The file is empty: there is no TRX archive to read.');
    if (this.received < 22) throw new LoaderError('truncated', `The TRX file has only ${this.received} bytes, less than the smallest zip: the file is truncated.`);
    if (this.state !== 'tail') {
      const where = this.current ? `inside member "${this.current.local.name}"` : `at byte ${this.consumed + this.pending.length}`;
      throw new LoaderError('truncated', `The TRX file ends ${where}, before its central directory: the file is truncated.`);
    }
    const tail = joinPending(new Uint8Array(0), this.tail.length === 1 ? this.tail[0]! : concat(this.tail, this.tailBytes));
    const entries = readCentralDirectory(tail, FORMAT, this.tailAt);
    const byOffset = new Map(this.walked.map((w) => [w.at, w]));
    const found = (entry: ZipEntry): Walked => {
      const w = byOffset.get(entry.localHeaderOffset);
      if (!w) {
        throw new LoaderError(
          'corrupt',
          `The TRX zip's central directory puts member "${entry.name}" at byte ${entry.localHeaderOffset}, where no member starts: the central directory does not match the file.`,
        );
      }
      const l = w.local;
      if (l.name !== entry.name || l.method !== entry.method || l.compressedSize !== entry.compressedSize || (l.size !== entry.size && !(w.streamed && l.size === 0))) {
        throw new LoaderError(
          'corrupt',
          `The TRX zip's central directory describes member "${entry.name}" (byte ${entry.localHeaderOffset}) otherwise than its local header: the zip is damaged.`,
        );
      }
      return w;
    };
    const streamedPositions = this.offsets !== null;
    const archive: TrxArchive = {
      locate: (entry) => {
        const w = found(entry);
        if (w.kept) dataOffsetOf(concat(w.kept, w.keptBytes), { ...entry, localHeaderOffset: 0 }, FORMAT);
      },
      extract: (entry) => {
        const w = found(entry);
        if (!w.kept) throw new LoaderError('corrupt', `TRX member "${entry.name}" was not kept by the stream reader: the central directory does not match the file.`);
        return extract(concat(w.kept, w.keptBytes), { ...entry, localHeaderOffset: 0 }, FORMAT);
      },
    };
    if (streamedPositions) {
      const positions = this.walked.find((w) => w.streamed)!;
      const entry = entries.find((e) => e.localHeaderOffset === positions.at);
      if (!entry || positionsDtype(entry.name) === null) {
        throw new LoaderError('corrupt', `The TRX member the stream read as positions ("${positions.local.name}") is not in the central directory as such: the zip is damaged.`);
      }
      found(entry);
      if (positions.crc !== entry.crc32) {
        throw new LoaderError('corrupt', `TRX member "${entry.name}" fails its CRC-32 check (the zip says ${entry.crc32.toString(16).padStart(8, '0')}): the file is damaged.`);
      }
      const trx = trxFromDirectory(entries, archive, this.options, { nonFinitePoints: this.nonFinitePoints });
      this.closeStreamlines(trx.offsets.length - 1);
      const batch = this.builder.take();
      return { batches: batch ? [batch] : [], end: this.endOf(trx) };
    }
    // Positions not streamed (they came before the offsets, or the early check refused): parseTrx's way.
    const trx = trxFromDirectory(entries, archive, this.options);
    const batches: StreamlineBatch[] = [];
    if (trx.offsets.length > 1) batches.push({ firstStreamline: 0, points: trx.points, offsets: trx.offsets.slice() });
    return { batches, end: this.endOf(trx) };
  }

  private endOf(trx: TrxTractogram): TrxStreamEnd {
    const n = trx.offsets.length - 1;
    return { header: trx.header, streamlines: n, points: trx.offsets[n]!, dps: trx.dps, dpv: trx.dpv, groups: trx.groups, dpg: trx.dpg };
  }

  private keepTail(bytes: Uint8Array): void {
    if (bytes.length === 0) return;
    this.tail.push(bytes.slice());
    this.tailBytes += bytes.length;
  }

  private startMember(at: number, local: LocalHeader, headerBytes: Uint8Array): void {
    if (local.flags & FLAG_DATA_DESCRIPTOR) {
      throw new LoaderError(
        'unsupported',
        `TRX member "${local.name}" keeps its sizes after its data (a zip written as a stream), so the file cannot be read while it downloads; load it whole.`,
      );
    }
    const w: Walked = { at, local, kept: null, keptBytes: 0, crc: 0, streamed: false, complete: false };
    this.walked.push(w);
    this.current = w;
    this.dataLeft = local.compressedSize;
    const dtype = positionsDtype(local.name);
    if (dtype && this.offsets === null && !this.walked.some((m) => m.streamed) && this.canStream(w, dtype)) {
      w.streamed = true;
      this.dtype = dtype;
      this.vertexBytes = COORDS_PER_POINT * dtype.bytes;
      if (local.method === METHOD_DEFLATE) {
        this.inflated = 0;
        this.inflater = new Inflate((data) => {
          this.inflated += data.length;
          if (this.inflated > local.size) {
            throw new LoaderError('corrupt', `TRX member "${local.name}" inflates to more than the ${local.size} bytes its header declares: the zip is damaged.`);
          }
          w.crc = crc32Update(w.crc, data);
          this.vertexData(data);
        });
      }
      this.closeStreamlines(this.offsets!.length - 1, 0);
      return;
    }
    // Everything else the TRX layout may use is kept (small next to the positions); other members are skipped.
    checkSize(this.keptBytes + headerBytes.length + local.compressedSize, { maxBytes: Math.min(MAX_KEPT_BYTES, this.options?.maxBytes ?? MAX_KEPT_BYTES) }, 'The TRX members kept while streaming');
    w.kept = [headerBytes.slice()];
    w.keptBytes = headerBytes.length;
    this.keptBytes += headerBytes.length;
  }

  /**
   * Whether the positions can be handed out as they arrive: header.json and the offsets are in, and
   * parseTrx's checks pass on the members met so far. If not, the positions are kept and the end
   * decides (with the directory, as parseTrx would).
   */
  private canStream(positions: Walked, dtype: TrxDtype): boolean {
    if (positions.local.method !== METHOD_STORED && positions.local.method !== METHOD_DEFLATE) return false;
    const entries = this.walked.filter((w) => w !== positions && w.complete && w.kept).map(entryOf);
    const hasHeader = entries.some((e) => /^(?:[^/]+\/)?header\.json$/.test(e.name));
    const hasOffsets = entries.some((e) => /^(?:[^/]+\/)?offsets\.[a-z0-9]+$/.test(e.name));
    if (!hasHeader || !hasOffsets) return false;
    try {
      const byOffset = new Map(this.walked.map((w) => [w.at, w]));
      const early = trxFromDirectory(
        [...entries, entryOf(positions)],
        {
          locate: () => undefined,
          extract: (entry) => {
            const w = byOffset.get(entry.localHeaderOffset)!;
            return extract(concat(w.kept!, w.keptBytes), { ...entry, localHeaderOffset: 0 }, FORMAT);
          },
        },
        this.options,
        { nonFinitePoints: 0 },
      );
      if (early.header.positions_dtype !== dtype.name) return false;
      this.offsets = early.offsets;
      return true;
    } catch (error) {
      if (error instanceof LoaderError) return false;
      throw error;
    }
  }

  private memberData(bytes: Uint8Array): void {
    const w = this.current!;
    if (w.streamed) {
      if (this.inflater) {
        try {
          this.inflater.push(bytes, this.dataLeft === bytes.length);
        } catch (error) {
          if (error instanceof LoaderError) throw error;
          const message = error instanceof Error ? error.message : String(error);
          throw new LoaderError(/unexpected EOF/i.test(message) ? 'truncated' : 'corrupt', `TRX member "${w.local.name}" is deflate-compressed but could not be inflated (${message}).`);
        }
      } else {
        w.crc = crc32Update(w.crc, bytes);
        this.vertexData(bytes);
      }
      return;
    }
    if (w.kept) {
      w.kept.push(bytes.slice());
      w.keptBytes += bytes.length;
      this.keptBytes += bytes.length;
    }
  }

  private endMember(): void {
    const w = this.current!;
    w.complete = true;
    this.current = null;
    if (w.streamed) {
      const declared = w.local.size;
      if (this.inflater && this.inflated !== declared) {
        throw new LoaderError('corrupt', `TRX member "${w.local.name}" inflates to ${this.inflated} bytes, but the zip declares ${declared}: the zip is damaged.`);
      }
      this.inflater = null;
      if (this.vertexPending.length > 0) {
        throw new LoaderError('corrupt', `TRX member "${w.local.name}" has ${declared} bytes, not a whole number of vertices: the file is damaged.`);
      }
    }
  }

  /** Converts the whole vertices of the positions' bytes (any that are cut wait for the next part). */
  private vertexData(bytes: Uint8Array): void {
    const buf = joinPending(this.vertexPending, bytes);
    const whole = buf.length - (buf.length % this.vertexBytes);
    if (whole > 0) {
      // A fresh buffer at offset 0: numbersOf makes aligned views on it.
      const copy = new Uint8Array(whole);
      copy.set(buf.subarray(0, whole));
      const values = toFloat32(numbersOf(copy, this.dtype!));
      const n = values.length / COORDS_PER_POINT;
      this.builder.reserve(n);
      this.builder.points.set(values, 3 * this.builder.pointCount);
      this.builder.pointCount += n;
      this.nonFinitePoints += countNonFinitePoints(values);
      this.vertices += n;
      this.closeStreamlines(this.offsets!.length - 1);
    }
    this.vertexPending = buf.slice(whole);
  }

  /** Closes every streamline (up to `limit`) whose last vertex has arrived. */
  private closeStreamlines(limit: number, vertices = this.vertices): void {
    const offsets = this.offsets!;
    while (this.closed < limit && offsets[this.closed + 1]! <= vertices) {
      this.builder.closeAtFilePoint(offsets[this.closed + 1]!);
      this.closed++;
    }
  }
}

function concat(parts: Uint8Array[], total: number): Uint8Array {
  if (parts.length === 1) return parts[0]!;
  const out = new Uint8Array(total);
  let at = 0;
  for (const part of parts) {
    out.set(part, at);
    at += part.length;
  }
  return out;
}
