// MRtrix .tck read as a stream: the text header up to END (read by the same reader as parseTck),
// then x, y, z triplets: a NaN triplet closes a streamline, an Inf triplet ends the data.
import { LoaderError, checkSize, type LoaderOptions } from '../errors.js';
import { setField } from '../fields.js';
import { mrtrixDataOffset, readMrtrixHeader, type MrtrixFileKind } from '../mrtrix-header.js';
import { BatchBuilder, joinPending } from './batch-builder.js';
import type { StreamEnd, StreamlineBatch, TractogramStreamParser } from './types.js';

const TCK_KIND: MrtrixFileKind = { magic: 'mrtrix tracks', label: 'TCK', description: 'an MRtrix .tck file' };
const DEFAULT_DATATYPE = 'Float32LE';
const LINE_FEED = 0x0a;

type State = 'header' | 'skip' | 'data' | 'after-end';

/** Bytes per value and byte order of a TCK datatype (parseTck's rule), or null. */
function sampleFormat(datatype: string): { bytes: 4 | 8; little: boolean } | null {
  if (datatype.startsWith('Float32')) return { bytes: 4, little: !datatype.endsWith('BE') };
  if (datatype === 'Float64LE') return { bytes: 8, little: true };
  if (datatype === 'Float64BE') return { bytes: 8, little: false };
  return null;
}

/** An incremental TCK parser (no gzip: give it inflated bytes, see streamTractogram). */
export class TckStreamParser implements TractogramStreamParser {
  private state: State = 'header';
  private pending: Uint8Array = new Uint8Array(0);
  /** Stream offset of pending[0]. */
  private consumed = 0;
  private received = 0;
  private fields: Map<string, string> | null = null;
  private datatype = DEFAULT_DATATYPE;
  private format: { bytes: 4 | 8; little: boolean } = { bytes: 4, little: true };
  private dataOffset = 0;
  private builder = new BatchBuilder([], [], this.options, 'TCK');
  private nonFinitePoints = 0;
  private points = 0;
  private endTripletAt = -1;
  /** Newlines already looked at while the header is incomplete. */
  private headerScanned = 0;

  constructor(private readonly options?: LoaderOptions) {}

  get streamlines(): number {
    return this.builder.streamlines;
  }

  get retainedBytes(): number {
    return this.pending.byteLength + this.builder.retainedBytes;
  }

  push(chunk: Uint8Array): StreamlineBatch[] {
    this.received += chunk.length;
    checkSize(this.received, this.options, 'The TCK file');
    if (this.state === 'after-end') return [];
    let buf = joinPending(this.pending, chunk);
    let p = 0;
    if (this.state === 'header') {
      if (!this.tryHeader(buf)) {
        this.pending = buf === chunk ? chunk.slice() : buf;
        return [];
      }
    }
    if ((this.state as State) === 'skip') {
      const skip = Math.min(buf.length, this.dataOffset - this.consumed);
      p += skip;
      if (this.consumed + p === this.dataOffset) this.state = 'data';
    }
    if ((this.state as State) === 'data') p = this.triplets(buf, p);
    else if ((this.state as State) === 'after-end') p = buf.length;
    this.consumed += p;
    buf = buf.slice(p);
    this.pending = buf;
    const batch = this.builder.take();
    return batch ? [batch] : [];
  }

  end(): { batches: StreamlineBatch[]; end: StreamEnd } {
    const total = this.received;
    if (this.state === 'header') {
      // The file ends inside the header: parseTck's reader says how (truncated or corrupt).
      readMrtrixHeader(this.pending, TCK_KIND);
    }
    if (this.state === 'skip') {
      throw new LoaderError('truncated', `The TCK header puts the data at byte ${this.dataOffset}, but the file has only ${total} bytes: the file is truncated.`);
    }
    if (this.state !== 'after-end') {
      const tripletBytes = 3 * this.format.bytes;
      const partial = this.pending.length % tripletBytes;
      const cut = partial > 0 ? `end with ${partial} byte(s) that are not a whole x,y,z triplet and ` : '';
      const run = this.builder.openPoints;
      const open = run > 0 ? ` and ${run} points of an unfinished one` : '';
      throw new LoaderError(
        'truncated',
        `The TCK data ${cut}have no end marker (an Inf triplet): the file is truncated after ${this.builder.streamlines} complete streamlines${open}.`,
      );
    }
    checkSize((this.builder.streamlines + 1) * Uint32Array.BYTES_PER_ELEMENT, this.options, 'The TCK streamline offsets');
    const header: Record<string, unknown> = {};
    for (const [k, v] of this.fields!) setField(header, k, v);
    setField(header, 'format', 'tck');
    setField(header, 'magic', TCK_KIND.magic);
    setField(header, 'datatype', this.datatype);
    setField(header, 'dataOffset', this.dataOffset);
    setField(header, 'endianness', this.format.little ? 'little' : 'big');
    setField(header, 'nb_streamlines', this.builder.streamlines);
    setField(header, 'nonFinitePoints', this.nonFinitePoints);
    setField(header, 'trailingBytes', total - this.endTripletAt - 3 * this.format.bytes);
    return { batches: [], end: { header, streamlines: this.builder.streamlines, points: this.points } };
  }

  /** Reads the header once its END line is complete; false while it is not (nothing consumed then). */
  private tryHeader(buf: Uint8Array): boolean {
    const magic = TCK_KIND.magic;
    for (let i = 0; i < Math.min(buf.length, magic.length); i++) {
      if (buf[i] !== magic.charCodeAt(i)) throw new LoaderError('bad-magic', `This is not ${TCK_KIND.description}: it does not start with "${magic}".`);
    }
    const lastLine = buf.lastIndexOf(LINE_FEED);
    if (lastLine < 0 || lastLine < this.headerScanned) return false;
    this.headerScanned = lastLine + 1;
    let parsed: { fields: Map<string, string>; afterEnd: number };
    try {
      // Whole lines only: a line cut by the chunk boundary might not be "END" once complete.
      parsed = readMrtrixHeader(buf.subarray(0, lastLine + 1), TCK_KIND);
    } catch (error) {
      if (error instanceof LoaderError && error.code === 'truncated') return false;
      throw error;
    }
    this.fields = parsed.fields;
    this.datatype = parsed.fields.get('datatype') ?? DEFAULT_DATATYPE;
    const format = sampleFormat(this.datatype);
    if (format === null) {
      throw new LoaderError('unsupported', `TCK datatype "${this.datatype}" is not supported; expected Float32LE, Float32BE, Float64LE or Float64BE.`);
    }
    this.format = format;
    // The file's length is not known yet: an offset past the end is found at the end.
    this.dataOffset = mrtrixDataOffset(parsed.fields, parsed.afterEnd, Number.MAX_SAFE_INTEGER, TCK_KIND);
    this.state = this.dataOffset === 0 ? 'data' : 'skip';
    return true;
  }

  /** Parses whole triplets of buf from p on; returns where it stopped. */
  private triplets(buf: Uint8Array, p: number): number {
    const { bytes, little } = this.format;
    const tripletBytes = 3 * bytes;
    const view = new DataView(buf.buffer, buf.byteOffset, buf.byteLength);
    const builder = this.builder;
    const count = Math.floor((buf.length - p) / tripletBytes);
    builder.reserve(count);
    const read = bytes === 4 ? (at: number) => view.getFloat32(at, little) : (at: number) => view.getFloat64(at, little);
    for (let t = 0; t < count; t++, p += tripletBytes) {
      const x = read(p);
      const y = read(p + bytes);
      const z = read(p + 2 * bytes);
      if (x !== x && y !== y && z !== z) {
        if (builder.openPoints > 0) builder.close();
        continue;
      }
      if ((x === Infinity || x === -Infinity) && (y === Infinity || y === -Infinity) && (z === Infinity || z === -Infinity)) {
        const run = builder.openPoints;
        if (run > 0) {
          throw new LoaderError('corrupt', `The last TCK streamline (${run} points) is not closed by a NaN triplet before the Inf end marker: the file is corrupt.`);
        }
        this.endTripletAt = this.consumed + p;
        this.state = 'after-end';
        return buf.length;
      }
      const fx = Math.fround(x);
      const fy = Math.fround(y);
      const fz = Math.fround(z);
      const q = builder.pointCount++;
      builder.points[3 * q] = fx;
      builder.points[3 * q + 1] = fy;
      builder.points[3 * q + 2] = fz;
      if (fx - fx !== 0 || fy - fy !== 0 || fz - fz !== 0) this.nonFinitePoints++;
      this.points++;
    }
    return p;
  }
}
