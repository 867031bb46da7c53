/**
 * MRtrix .tck reader (optionally gzip-compressed), following nibabel.streamlines.tck.
 *
 * Layout: "mrtrix tracks\n", then "key: value" lines up to a line "END"; the binary data start
 * at the offset in "file: . <offset>". Data are x,y,z triplets in RAS+ mm; a NaN triplet closes
 * each streamline and an Inf triplet ends the data.
 *
 * Edge-case rules (nibabel 5.x behaviour unless stated):
 *  - No END line: nibabel raises HeaderError. Here: 'truncated' when the file ends while the
 *    header is still text, 'corrupt' when binary bytes (NUL) come before any END line.
 *  - No 'datatype': Float32LE. No 'file': data start right after the END line.
 *  - Consecutive NaN triplets do not make empty streamlines (nibabel skips empty runs).
 *  - No Inf end marker: nibabel does NOT return the streamlines read so far; it raises DataError
 *    ("Expecting end-of-file marker"), also when the data stop right after a NaN triplet. Here:
 *    'truncated', with the number of complete streamlines in the message.
 *  - Points after the last NaN and before the Inf (an unclosed streamline): nibabel raises
 *    DataError; here 'corrupt'.
 *  - Bytes after the Inf triplet: nibabel raises DataError; here they are ignored (counted in
 *    header.trailingBytes), as MRtrix itself stops reading at the Inf triplet.
 *  - Float64LE/BE: nibabel refuses them; here they are read and rounded to float32.
 */
import { LoaderError, checkSize, type LoaderOptions } from './errors.js';
import { asBytes, gunzipIfNeeded } from './gzip.js';
import { hostOrderWords } from './byte-order.js';
import { setField } from './fields.js';
import { mrtrixDataOffset, readMrtrixHeader, type MrtrixFileKind } from './mrtrix-header.js';
import type { Tractogram } from './types.js';

/** The TCK header, for the shared MRtrix header reader. */
const TCK_KIND: MrtrixFileKind = { magic: 'mrtrix tracks', label: 'TCK', description: 'an MRtrix .tck file' };
/** nibabel's assumption when the header has no datatype. */
const DEFAULT_DATATYPE = 'Float32LE';
/** Values per stored point. */
const COORDS_PER_POINT = 3;

type TckErrorCode = 'truncated' | 'unsupported' | 'corrupt';

/** Throws the LoaderError for `code`; typed `never` so control flow knows it does not return. */
function fail(code: TckErrorCode, message: string): never {
  throw new LoaderError(code, message);
}

/** Bytes per value and byte order for a TCK datatype string, or null when not readable. */
function sampleFormat(datatype: string): { bytes: 4 | 8; little: boolean } | null {
  // nibabel accepts any "Float32..." and treats all but "...BE" as little-endian.
  if (datatype.startsWith('Float32')) return { bytes: 4, little: !datatype.endsWith('BE') };
  if (datatype === 'Float64LE') return { bytes: 8, little: true };
  if (datatype === 'Float64BE') return { bytes: 8, little: false };
  return null;
}

/** Parses an MRtrix .tck file (gzip allowed) into streamlines in RAS+ mm (stored as-is, no transform). */
export function parseTck(input: ArrayBuffer | ArrayBufferView, options?: LoaderOptions): Tractogram {
  const raw = asBytes(input);
  checkSize(raw.length, options, 'The TCK file');
  const bytes = gunzipIfNeeded(raw, options, 'the TCK file');
  const length = bytes.length;
  const { fields, afterEnd } = readMrtrixHeader(bytes, TCK_KIND);

  const datatype = fields.get('datatype') ?? DEFAULT_DATATYPE;
  const format = sampleFormat(datatype);
  if (format === null) {
    fail('unsupported', `TCK datatype "${datatype}" is not supported; expected Float32LE, Float32BE, Float64LE or Float64BE.`);
  }
  const dataOffset = mrtrixDataOffset(fields, afterEnd, length, TCK_KIND);

  const tripletBytes = COORDS_PER_POINT * format.bytes;
  const triplets = Math.floor((length - dataOffset) / tripletBytes);
  const partialBytes = length - dataOffset - triplets * tripletBytes;
  const words = hostOrderWords(bytes, dataOffset, triplets * tripletBytes, format.bytes, format.little);
  const values =
    format.bytes === 4
      ? new Float32Array(words.buffer, words.byteOffset, triplets * COORDS_PER_POINT)
      : new Float64Array(words.buffer, words.byteOffset, triplets * COORDS_PER_POINT);

  // Pass 1: count streamlines and points, find the Inf end marker.
  let streamlines = 0;
  let totalPoints = 0;
  let run = 0;
  let endTriplet = -1;
  for (let t = 0; t < triplets; t++) {
    const x = values[3 * t]!;
    const y = values[3 * t + 1]!;
    const z = values[3 * t + 2]!;
    if (x !== x && y !== y && z !== z) {
      if (run > 0) {
        streamlines++;
        totalPoints += run;
        run = 0;
      }
    } else if ((x === Infinity || x === -Infinity) && (y === Infinity || y === -Infinity) && (z === Infinity || z === -Infinity)) {
      endTriplet = t;
      break;
    } else {
      run++;
    }
  }
  if (endTriplet < 0) {
    const cut = partialBytes > 0 ? `end with ${partialBytes} byte(s) that are not a whole x,y,z triplet and ` : '';
    const open = run > 0 ? ` and ${run} points of an unfinished one` : '';
    fail(
      'truncated',
      `The TCK data ${cut}have no end marker (an Inf triplet): the file is truncated after ${streamlines} complete streamlines${open}.`,
    );
  }
  if (run > 0) {
    fail('corrupt', `The last TCK streamline (${run} points) is not closed by a NaN triplet before the Inf end marker: the file is corrupt.`);
  }

  checkSize(totalPoints * COORDS_PER_POINT * Float32Array.BYTES_PER_ELEMENT, options, `The ${totalPoints} TCK points`);
  checkSize((streamlines + 1) * Uint32Array.BYTES_PER_ELEMENT, options, 'The TCK streamline offsets');
  const points = new Float32Array(totalPoints * COORDS_PER_POINT);
  const offsets = new Uint32Array(streamlines + 1);

  // Pass 2: copy the points and close a streamline at every NaN triplet that ends a non-empty run.
  let s = 0;
  let p = 0;
  let nonFinitePoints = 0;
  for (let t = 0; t < endTriplet; t++) {
    const x = values[3 * t]!;
    const y = values[3 * t + 1]!;
    const z = values[3 * t + 2]!;
    if (x !== x && y !== y && z !== z) {
      if (p > offsets[s]!) offsets[++s] = p;
      continue;
    }
    // fround is exact for Float32 data and rounds Float64 data the way the store would.
    const fx = Math.fround(x);
    const fy = Math.fround(y);
    const fz = Math.fround(z);
    points[3 * p] = fx;
    points[3 * p + 1] = fy;
    points[3 * p + 2] = fz;
    if (fx - fx !== 0 || fy - fy !== 0 || fz - fz !== 0) nonFinitePoints++;
    p++;
  }

  const header: Record<string, unknown> = {};
  for (const [k, v] of fields) setField(header, k, v);
  // Computed entries last: like nibabel's header dict, they win over same-named file keys.
  setField(header, 'format', 'tck');
  setField(header, 'magic', TCK_KIND.magic);
  setField(header, 'datatype', datatype);
  setField(header, 'dataOffset', dataOffset);
  setField(header, 'endianness', format.little ? 'little' : 'big');
  setField(header, 'nb_streamlines', streamlines);
  setField(header, 'nonFinitePoints', nonFinitePoints);
  setField(header, 'trailingBytes', length - dataOffset - (endTriplet + 1) * tripletBytes);
  return { points, offsets, header };
}
