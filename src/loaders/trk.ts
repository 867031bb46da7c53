/**
 * TrackVis .trk reader (versions 1 and 2, either byte order, optionally gzip-compressed).
 * Follows nibabel.streamlines.trk: coordinates are "voxmm" (mm from the corner of voxel 0
 * along the voxel axes) and are mapped to RAS+ mm with nibabel's get_affine_trackvis_to_rasmm.
 *
 * Edge-case rules (nibabel 5.x behaviour unless stated):
 *  - Byte order: hdr_size must read 1000 little- or big-endian; otherwise 'bad-magic'.
 *  - Version 1 has no vox_to_ras: it is zeroed, and a matrix with [3][3] == 0 means "not
 *    recorded", so both use the identity. Version 3 is read as 2; other versions 'unsupported'.
 *  - An empty voxel_order means LPS (the TrackVis default). It is compared with the axis codes
 *    of vox_to_ras, and differing axes are flipped across the grid (dim) before vox_to_ras.
 *  - n_count 0: read records until the end of the file. n_count larger than the records
 *    present: 'truncated' (nibabel silently returns fewer). Records after n_count are ignored.
 *  - Negative point count: 'corrupt'. A record running past the end: 'truncated'.
 *  - NaN/Inf coordinates are kept (the renderer filters them); header.nonFinitePoints counts
 *    the points with at least one non-finite coordinate.
 *  - Zero or non-finite voxel size: 'corrupt' (nibabel would divide by it and return NaN/Inf).
 */
import { LoaderError, checkSize, type LoaderOptions } from './errors.js';
import { asBytes, gunzipIfNeeded } from './gzip.js';
import { aff2axcodes, axcodesToOrnt, invOrntAff, mul4, orntTransform } from './orientation.js';
import { hostOrderWords } from './byte-order.js';
import { TRAILING_SLACK_BYTES, type SizeGuard } from './size-guard.js';
import type { Tractogram } from './types.js';

/** Size of the fixed TRK header in bytes; also the value its hdr_size field must hold. */
export const TRK_HEADER_BYTES = 1000;
/** First bytes of every TRK file (id_string is "TRACK\0"; nibabel compares these 5). */
export const TRK_MAGIC = 'TRACK';
/** Bytes of each scalar_name / property_name entry. */
export const NAME_FIELD_BYTES = 20;
/** Number of scalar_name and of property_name entries in the header. */
export const MAX_NAMED_FIELDS = 10;
/** Bytes of the voxel_order field. */
export const VOXEL_ORDER_BYTES = 4;
/** Bytes per int32 point count and per float32 value in a record. */
const WORD_BYTES = 4;
/** Float32 values per point before the scalars: x, y, z in voxmm. */
const COORDS_PER_POINT = 3;
/** Voxel order TrackVis (and nibabel) assume when the field is empty. */
const DEFAULT_VOXEL_ORDER = 'LPS';
/** TRK versions nibabel reads; 3 is read as 2 (nibabel warns). */
const SUPPORTED_VERSIONS = [1, 2, 3];

/** Byte offsets of the header fields (TrackVis format page / nibabel header_2_dtype). */
export const OFFSET = {
  dim: 6, // 3 x int16
  voxelSize: 12, // 3 x float32, mm
  origin: 24, // 3 x float32
  nScalars: 36, // int16
  scalarName: 38, // 10 x char[20]
  nProperties: 238, // int16
  propertyName: 240, // 10 x char[20]
  voxToRas: 440, // 4x4 float32, row-major
  voxelOrder: 948, // char[4]
  imageOrientationPatient: 956, // 6 x float32
  nCount: 988, // int32
  version: 992, // int32
  hdrSize: 996, // int32
} as const;

/** A named run of columns in the per-point scalars or per-streamline properties. */
export interface NamedColumns {
  name: string;
  start: number;
  components: number;
}

/** Throws the LoaderError for `code`; typed `never` so control flow knows it does not return. */
function fail(code: 'bad-magic' | 'truncated' | 'unsupported' | 'corrupt', message: string): never {
  throw new LoaderError(code, message);
}

/** latin-1 text of a fixed-size char field without its trailing NULs (how numpy's 'S' dtype reads it). */
function fixedString(bytes: Uint8Array, start: number, length: number): string {
  let end = start + length;
  while (end > start && bytes[end - 1] === 0) end--;
  let out = '';
  for (let i = start; i < end; i++) out += String.fromCharCode(bytes[i]!);
  return out;
}

/**
 * Splits the nibabel "name\0N" encoding of a scalar/property name into name and component
 * count; an empty entry gives null. Mirrors decode_value_from_name.
 */
function decodeNamedCount(stored: string, field: string): { name: string; count: number } | null {
  if (stored.length === 0) return null;
  const parts = stored.split('\0');
  if (parts.length > 2) {
    fail('corrupt', `TRK ${field} "${stored.replace(/\0/g, '\\0')}" has bytes after its count; unused bytes must be NUL.`);
  }
  if (parts.length === 1) return { name: parts[0]!, count: 1 };
  const text = parts[1]!.trim();
  if (!/^[+-]?\d+$/.test(text) || Number(text) < 0) {
    fail('corrupt', `TRK ${field} "${parts[0]}" encodes "${parts[1]}" as its number of values; expected a non-negative integer.`);
  }
  return { name: parts[0]!, count: Number(text) };
}

/** Column runs for the named scalars or properties, plus nibabel's catch-all for unnamed columns. */
function namedColumns(storedNames: string[], total: number, field: string, rest: string): NamedColumns[] {
  const byName = new Map<string, NamedColumns>();
  let next = 0;
  for (const stored of storedNames) {
    const decoded = decodeNamedCount(stored, field);
    if (decoded === null || decoded.count === 0) continue;
    // nibabel slices the columns, so a count running past the total is clipped, not refused.
    const start = Math.min(next, total);
    const components = Math.min(next + decoded.count, total) - start;
    byName.set(decoded.name, { name: decoded.name, start, components });
    next += decoded.count;
  }
  if (next < total) byName.set(rest, { name: rest, start: next, components: total - next });
  return [...byName.values()].filter((c) => c.components > 0);
}

/**
 * Bounds a gzip-compressed TRK file by its header: with n_count > 0 the file holds n_count records
 * (int32 point count, the points with their scalars, the properties), so the guard walks the record
 * lengths as the bytes come out and, past the last one, knows the file's length. With n_count 0
 * ("read to the end") nothing is declared. A header that is no TRK header throws as parseTrk would.
 */
export function trkSizeGuard(): SizeGuard {
  return new TrkRecordGuard();
}

class TrkRecordGuard implements SizeGuard {
  private readonly chunks: Uint8Array[] = [];
  /** Stream offset of chunks[0]. */
  private firstAt = 0;
  private total = 0;
  private limit = Infinity;
  private little = true;
  private records = 0;
  private pointBytes = 0;
  private propertyBytes = 0;
  /** Stream offset of the next record's point count, and how many records were walked. */
  private next = TRK_HEADER_BYTES;
  private walked = 0;
  private state: 'header' | 'records' | 'done' = 'header';
  basis = '';

  get decided(): boolean {
    return this.state !== 'header';
  }

  get final(): boolean {
    return this.state === 'done';
  }

  push(chunk: Uint8Array): number {
    if (this.state === 'done') return this.limit;
    this.chunks.push(chunk);
    this.total += chunk.length;
    if (this.state === 'header' && this.total >= TRK_HEADER_BYTES) this.readHeader(this.bytesAt(0, TRK_HEADER_BYTES));
    while (this.state === 'records' && this.next + WORD_BYTES <= this.total) {
      const word = this.bytesAt(this.next, WORD_BYTES);
      const points = new DataView(word.buffer, word.byteOffset, WORD_BYTES).getInt32(0, this.little);
      if (points < 0) {
        // parseTrk says what is wrong with the record; no bound from here on.
        this.finish(Infinity);
        break;
      }
      this.next += WORD_BYTES + points * this.pointBytes + this.propertyBytes;
      if (++this.walked === this.records) {
        this.basis = `the TRK header: ${this.records} streamline records`;
        this.finish(this.next + TRAILING_SLACK_BYTES);
      }
    }
    this.dropBefore(Math.min(this.next, this.total));
    return this.limit;
  }

  private readHeader(header: Uint8Array): void {
    for (let i = 0; i < TRK_MAGIC.length; i++) {
      if (header[i] !== TRK_MAGIC.charCodeAt(i)) fail('bad-magic', `This is not a TrackVis .trk file: it does not start with "${TRK_MAGIC}".`);
    }
    const view = new DataView(header.buffer, header.byteOffset, TRK_HEADER_BYTES);
    this.little = view.getInt32(OFFSET.hdrSize, true) === TRK_HEADER_BYTES;
    const scalars = view.getInt16(OFFSET.nScalars, this.little);
    const properties = view.getInt16(OFFSET.nProperties, this.little);
    this.records = view.getInt32(OFFSET.nCount, this.little);
    if (this.records <= 0 || scalars < 0 || properties < 0) {
      this.finish(Infinity);
      return;
    }
    this.pointBytes = (COORDS_PER_POINT + scalars) * WORD_BYTES;
    this.propertyBytes = properties * WORD_BYTES;
    this.state = 'records';
  }

  private finish(limit: number): void {
    this.limit = limit;
    this.state = 'done';
    this.chunks.length = 0;
  }

  /** `n` bytes from stream offset `at` (all of them already pushed and kept). */
  private bytesAt(at: number, n: number): Uint8Array {
    let offset = this.firstAt;
    const out = new Uint8Array(n);
    let filled = 0;
    for (const chunk of this.chunks) {
      const from = Math.max(0, at + filled - offset);
      if (from < chunk.length) {
        const take = chunk.subarray(from, Math.min(chunk.length, from + n - filled));
        out.set(take, filled);
        filled += take.length;
        if (filled === n) break;
      }
      offset += chunk.length;
    }
    return out;
  }

  /** Forgets the chunks that end before stream offset `at`: records are walked forwards only. */
  private dropBefore(at: number): void {
    while (this.chunks.length > 0 && this.firstAt + this.chunks[0]!.length <= at) this.firstAt += this.chunks.shift()!.length;
  }
}

/**
 * nibabel's get_affine_trackvis_to_rasmm: the voxmm -> RAS+ mm matrix (16 numbers, row-major,
 * rounded to float32 as nibabel returns it) of a TrackVis grid. Throws 'corrupt' (naming the
 * matrix and the voxel order as `matrixName` / `orderName`) when vox_to_ras has an axis without a
 * direction or `voxelOrder` is not an orientation.
 */
export function trackvisToRasmm(
  voxToRas: readonly number[],
  voxelSize: readonly number[],
  voxelOrder: string,
  dim: readonly number[],
  matrixName: string,
  orderName: string,
): number[] {
  const affineCodes = aff2axcodes(voxToRas);
  if (affineCodes.includes(null)) {
    fail('corrupt', `${matrixName} [${voxToRas.join(', ')}] is degenerate: the direction of a voxel axis cannot be determined.`);
  }
  let reorient: Float64Array;
  try {
    const headerOrnt = axcodesToOrnt(voxelOrder.toUpperCase());
    const affineOrnt = axcodesToOrnt(affineCodes.join(''));
    reorient = invOrntAff(orntTransform(headerOrnt, affineOrnt), dim);
  } catch (error) {
    const why = error instanceof Error ? error.message : String(error);
    return fail('corrupt', `${orderName} "${voxelOrder}" is not a valid orientation (${why}); expected three of L/R, P/A, I/S such as "LPS".`);
  }
  // voxmm -> voxel (divide by voxel size), minus half a voxel (TrackVis puts 0 at the voxel
  // corner), voxel_order -> vox_to_ras axis flips, then vox_to_ras.
  const scale = [1 / voxelSize[0]!, 0, 0, 0, 0, 1 / voxelSize[1]!, 0, 0, 0, 0, 1 / voxelSize[2]!, 0, 0, 0, 0, 1];
  const halfVoxel = [1, 0, 0, -0.5, 0, 1, 0, -0.5, 0, 0, 1, -0.5, 0, 0, 0, 1];
  const affine64 = mul4(voxToRas, mul4(reorient, mul4(halfVoxel, scale)));
  // nibabel returns this matrix as float32 and transforms with it; rounding it the same way
  // keeps our points within float32 rounding of nibabel's.
  return Array.from(affine64, (v) => Math.fround(v));
}

/** What the 1000-byte TRK header says, checked as parseTrk checks it (shared with the stream reader). */
export interface TrkHeader {
  little: boolean;
  version: number;
  dim: number[];
  voxelSize: number[];
  voxToRas: number[];
  voxToRasUsed: number[];
  voxelOrder: string;
  voxelOrderUsed: string;
  nScalars: number;
  nProperties: number;
  nCount: number;
  scalarNames: string[];
  propertyNames: string[];
  /** voxmm -> RAS+ mm, 16 numbers row-major (float32-rounded, as nibabel). */
  affine: number[];
  pointScalars: NamedColumns[];
  streamlineProps: NamedColumns[];
  origin: number[];
  imageOrientationPatient: number[];
  idString: string;
}

/**
 * Checks the first bytes of a TRK file as they arrive: 'bad-magic' as soon as one of the first five
 * differs from "TRACK" (what parseTrk says of any file starting so).
 */
export function checkTrkMagic(bytes: Uint8Array): void {
  const magicSeen = Math.min(bytes.length, TRK_MAGIC.length);
  for (let i = 0; i < magicSeen; i++) {
    if (bytes[i] !== TRK_MAGIC.charCodeAt(i)) {
      fail('bad-magic', `This is not a TrackVis .trk file: it does not start with "${TRK_MAGIC}".`);
    }
  }
}

/** Reads and checks the TRK header (`bytes`: at least its 1000 bytes), throwing what parseTrk would. */
export function readTrkHeader(bytes: Uint8Array): TrkHeader {
  checkTrkMagic(bytes);
  const view = new DataView(bytes.buffer, bytes.byteOffset, TRK_HEADER_BYTES);
  // nibabel: hdr_size reads 1000 in the file's byte order; that is the only endianness marker.
  const sizeLE = view.getInt32(OFFSET.hdrSize, true);
  const sizeBE = view.getInt32(OFFSET.hdrSize, false);
  let little: boolean;
  if (sizeLE === TRK_HEADER_BYTES) little = true;
  else if (sizeBE === TRK_HEADER_BYTES) little = false;
  else {
    return fail(
      'bad-magic',
      `The TRK header size field holds ${sizeLE} (${sizeBE} byte-swapped), not ${TRK_HEADER_BYTES}: ` +
        'the header is damaged or this is not a TrackVis file.',
    );
  }
  const i16 = (at: number) => view.getInt16(at, little);
  const i32 = (at: number) => view.getInt32(at, little);
  const f32s = (at: number, n: number) => Array.from({ length: n }, (_, k) => view.getFloat32(at + k * WORD_BYTES, little));

  const version = i32(OFFSET.version);
  if (!SUPPORTED_VERSIONS.includes(version)) {
    fail('unsupported', `TRK version ${version} is not supported; only versions 1 and 2 (and 3, read as 2) are.`);
  }
  const dim = [i16(OFFSET.dim), i16(OFFSET.dim + 2), i16(OFFSET.dim + 4)];
  const voxelSize = f32s(OFFSET.voxelSize, 3);
  const voxToRas = f32s(OFFSET.voxToRas, 16);
  const nScalars = i16(OFFSET.nScalars);
  const nProperties = i16(OFFSET.nProperties);
  const nCount = i32(OFFSET.nCount);
  const voxelOrder = fixedString(bytes, OFFSET.voxelOrder, VOXEL_ORDER_BYTES);
  const names = (at: number) =>
    Array.from({ length: MAX_NAMED_FIELDS }, (_, k) => fixedString(bytes, at + k * NAME_FIELD_BYTES, NAME_FIELD_BYTES));
  const scalarNames = names(OFFSET.scalarName);
  const propertyNames = names(OFFSET.propertyName);

  if (nScalars < 0 || nProperties < 0) {
    fail('corrupt', `The TRK header gives ${nScalars} scalars per point and ${nProperties} properties per streamline; neither may be negative.`);
  }
  if (nCount < 0) {
    fail('corrupt', `The TRK header gives ${nCount} streamlines; the count may not be negative (0 means "read to the end").`);
  }
  if (!voxelSize.every((v) => Number.isFinite(v) && v !== 0)) {
    fail('corrupt', `The TRK voxel size (${voxelSize.join(', ')} mm) has a zero or non-finite entry, so voxmm coordinates cannot be converted.`);
  }

  // nibabel's header fixes: version 1 has no matrix (zeroed), and [3][3] == 0 means "not recorded".
  let voxToRasUsed = version === 1 ? new Array<number>(16).fill(0) : voxToRas.slice();
  if (voxToRasUsed[15] === 0) voxToRasUsed = [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1];
  const voxelOrderUsed = voxelOrder === '' ? DEFAULT_VOXEL_ORDER : voxelOrder;

  const affine = trackvisToRasmm(voxToRasUsed, voxelSize, voxelOrderUsed, dim, 'The TRK vox_to_ras matrix', 'The TRK voxel_order');

  const pointScalars = nScalars > 0 ? namedColumns(scalarNames, nScalars, 'scalar_name', 'scalars') : [];
  const streamlineProps = nProperties > 0 ? namedColumns(propertyNames, nProperties, 'property_name', 'properties') : [];
  return {
    little, version, dim, voxelSize, voxToRas, voxToRasUsed, voxelOrder, voxelOrderUsed, nScalars, nProperties, nCount,
    scalarNames, propertyNames, affine, pointScalars, streamlineProps,
    origin: f32s(OFFSET.origin, 3),
    imageOrientationPatient: f32s(OFFSET.imageOrientationPatient, 6),
    idString: fixedString(bytes, 0, 6),
  };
}

/** The header record parseTrk returns, for `count` streamlines read, with the counts found while reading. */
export function trkHeaderRecord(h: TrkHeader, count: number, nonFinitePoints: number, trailingBytes: number): Record<string, unknown> {
  const rows = (m: number[]) => [m.slice(0, 4), m.slice(4, 8), m.slice(8, 12), m.slice(12, 16)];
  return {
    format: 'trk',
    id_string: h.idString,
    version: h.version,
    hdr_size: TRK_HEADER_BYTES,
    endianness: h.little ? 'little' : 'big',
    dim: h.dim,
    voxel_size: h.voxelSize,
    origin: h.origin,
    n_scalars: h.nScalars,
    scalar_name: h.scalarNames.filter((s) => s !== ''),
    n_properties: h.nProperties,
    property_name: h.propertyNames.filter((s) => s !== ''),
    vox_to_ras: rows(h.voxToRas),
    voxel_order: h.voxelOrder,
    image_orientation_patient: h.imageOrientationPatient,
    n_count: h.nCount,
    vox_to_ras_used: rows(h.voxToRasUsed),
    voxel_order_used: h.voxelOrderUsed,
    affine_voxmm_to_rasmm: h.affine,
    nb_streamlines: count,
    nonFinitePoints,
    // Bytes after the n_count-th record: nibabel ignores them, so do we.
    trailingBytes,
  };
}

/** Parses a TrackVis .trk file (gzip allowed) into streamlines in RAS+ mm, with nibabel's scalars/properties. */
export function parseTrk(input: ArrayBuffer | ArrayBufferView, options?: LoaderOptions): Tractogram {
  const raw = asBytes(input);
  checkSize(raw.length, options, 'The TRK file');
  const bytes = gunzipIfNeeded(raw, options, 'the TRK file', trkSizeGuard());
  const length = bytes.length;

  checkTrkMagic(bytes);
  if (length < TRK_HEADER_BYTES) {
    fail('truncated', `The TRK file has ${length} bytes, fewer than its ${TRK_HEADER_BYTES}-byte header: the file is truncated.`);
  }
  const h = readTrkHeader(bytes);
  const { little, nScalars, nProperties, nCount, affine, pointScalars, streamlineProps } = h;
  const view = new DataView(bytes.buffer, bytes.byteOffset, length);

  // Pass 1: walk the records. Each step reads one int32 and advances at least 4 bytes, so a
  // huge n_count or point count ends at EOF (truncated) and nothing is allocated from it.
  const floatsPerPoint = COORDS_PER_POINT + nScalars;
  const pointBytes = floatsPerPoint * WORD_BYTES;
  const propertyBytes = nProperties * WORD_BYTES;
  const wanted = nCount === 0 ? Infinity : nCount;
  let pos = TRK_HEADER_BYTES;
  let count = 0;
  let totalPoints = 0;
  while (count < wanted && pos < length) {
    if (length - pos < WORD_BYTES) {
      fail('truncated', `The TRK file ends ${length - pos} byte(s) into the point count of streamline ${count} (byte ${pos}): the file is truncated.`);
    }
    const n = view.getInt32(pos, little);
    if (n < 0) {
      fail('corrupt', `TRK streamline ${count} (byte ${pos}) has a point count of ${n}; a count cannot be negative, so the file is corrupt.`);
    }
    const recordBytes = n * pointBytes + propertyBytes;
    const left = length - pos - WORD_BYTES;
    if (recordBytes > left) {
      fail(
        'truncated',
        `TRK streamline ${count} (byte ${pos}) has ${n} points and needs ${recordBytes} bytes, but only ${left} remain: ` +
          'the file is truncated (or that point count is corrupt).',
      );
    }
    totalPoints += n;
    pos += WORD_BYTES + recordBytes;
    count++;
  }
  if (nCount > 0 && count < nCount) {
    fail('truncated', `TRK header says ${nCount} streamlines but the file ends after ${count} of them: the file is truncated.`);
  }

  checkSize(totalPoints * COORDS_PER_POINT * Float32Array.BYTES_PER_ELEMENT, options, `The ${totalPoints} TRK points`);
  checkSize(totalPoints * nScalars * Float32Array.BYTES_PER_ELEMENT, options, 'The TRK per-point scalars');
  checkSize((count + 1) * Uint32Array.BYTES_PER_ELEMENT, options, 'The TRK streamline offsets');
  const points = new Float32Array(totalPoints * COORDS_PER_POINT);
  const offsets = new Uint32Array(count + 1);
  const dppTargets = pointScalars.map((c) => ({ ...c, values: new Float32Array(totalPoints * c.components) }));
  const dpsTargets = streamlineProps.map((c) => ({ ...c, values: new Float32Array(count * c.components) }));

  // Pass 2: every record is whole int32/float32 words, so one aligned host-order copy (or the
  // input itself) lets typed arrays read them without per-value DataView calls.
  const usedBytes = pos - TRK_HEADER_BYTES;
  const words = hostOrderWords(bytes, TRK_HEADER_BYTES, usedBytes, WORD_BYTES, little);
  const ints = new Int32Array(words.buffer, words.byteOffset, usedBytes / WORD_BYTES);
  const floats = new Float32Array(words.buffer, words.byteOffset, usedBytes / WORD_BYTES);
  const [a00, a01, a02, a03, a10, a11, a12, a13, a20, a21, a22, a23] = affine as [
    number, number, number, number, number, number, number, number, number, number, number, number,
  ];
  let w = 0;
  let p = 0;
  let nonFinitePoints = 0;
  for (let s = 0; s < count; s++) {
    offsets[s] = p;
    const n = ints[w++]!;
    for (let k = 0; k < n; k++, p++, w += floatsPerPoint) {
      const x = floats[w]!;
      const y = floats[w + 1]!;
      const z = floats[w + 2]!;
      const rx = a00 * x + a01 * y + a02 * z + a03;
      const ry = a10 * x + a11 * y + a12 * z + a13;
      const rz = a20 * x + a21 * y + a22 * z + a23;
      points[3 * p] = rx;
      points[3 * p + 1] = ry;
      points[3 * p + 2] = rz;
      // v - v is 0 for finite v and NaN for NaN/Inf: kept like nibabel, counted for the renderer.
      if (rx - rx !== 0 || ry - ry !== 0 || rz - rz !== 0) nonFinitePoints++;
      for (let i = 0; i < dppTargets.length; i++) {
        const t = dppTargets[i]!;
        const from = w + COORDS_PER_POINT + t.start;
        for (let c = 0; c < t.components; c++) t.values[p * t.components + c] = floats[from + c]!;
      }
    }
    for (const t of dpsTargets) {
      for (let c = 0; c < t.components; c++) t.values[s * t.components + c] = floats[w + t.start + c]!;
    }
    w += nProperties;
  }
  offsets[count] = p;

  const header = trkHeaderRecord(h, count, nonFinitePoints, length - pos);
  const tractogram: Tractogram = { points, offsets, header };
  if (dppTargets.length > 0) {
    tractogram.dataPerPoint = Object.fromEntries(dppTargets.map((t) => [t.name, { components: t.components, values: t.values }]));
  }
  if (dpsTargets.length > 0) {
    tractogram.dataPerStreamline = Object.fromEntries(dpsTargets.map((t) => [t.name, { components: t.components, values: t.values }]));
  }
  return tractogram;
}
