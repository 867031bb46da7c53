/**
 * MRtrix track scalar file (.tsf) reader: one value per streamline point, in the order of the
 * .tck file the values were computed for (tcksample, tckresample -... , tsfsmooth, etc.).
 *
 * Layout (MRtrix3 src/dwi/tractography/scalar_file.h and file_base.h): the text header
 * "mrtrix track scalars" with "key: value" lines up to "END" (shared with TCK, see
 * mrtrix-header.ts), data at the offset of "file: . <offset>", then the values of each
 * streamline followed by one NaN. MRtrix's ScalarWriter writes a NaN after every streamline,
 * also after one with no values, and no end marker: the data end at the end of the file. Its
 * reader also stops at an infinite value, so an Inf (as TCK files end) is read as the end too.
 *
 * Rules:
 *  - datatype Float32LE, Float32BE, Float64LE or Float64BE (any letter case, as MRtrix parses
 *    it); none given: Float32LE, as for TCK. Float64 values are rounded to float32. Others:
 *    'unsupported'.
 *  - Each NaN closes one streamline, so two NaNs in a row are an empty streamline (unlike TCK,
 *    where they are skipped): streamline k of the file must stay streamline k of its .tck.
 *  - An infinite value (either sign) ends the data; values after the last NaN and before it: the
 *    last streamline was never closed, 'corrupt'. Bytes after it are ignored (header.trailingBytes).
 *  - No infinite value: the data end at the end of the file, which must come right after a NaN;
 *    values after the last NaN, or bytes that are not a whole value: 'truncated'.
 *  - A "count" field (MRtrix writes it last, when the file is complete) must equal the number of
 *    streamlines read: fewer streamlines is 'truncated', more is 'corrupt', a count that is not a
 *    number 'corrupt'. Without one, any number is accepted.
 *  - Header fields are kept as strings (the "timestamp" pairs a .tsf with its .tck).
 */
import { LoaderError, checkSize, type LoaderOptions } from './errors.js';
import { asBytes, gunzipIfNeeded } from './gzip.js';
import { hostOrderWords } from './byte-order.js';
import { setField } from './fields.js';
import { mrtrixDataOffset, readMrtrixHeader, type MrtrixFileKind } from './mrtrix-header.js';
import type { TrackScalars } from './types.js';

const TSF_KIND: MrtrixFileKind = { magic: 'mrtrix track scalars', label: 'TSF', description: 'an MRtrix track scalar file (.tsf)' };
/** What a header without "datatype" is read as (as TCK files; MRtrix itself refuses such files). */
const DEFAULT_DATATYPE = 'Float32LE';
/** The datatypes MRtrix writes track scalars in, lower case, with their value size and byte order. */
const DATATYPES: ReadonlyMap<string, { bytes: 4 | 8; little: boolean }> = new Map([
  ['float32le', { bytes: 4, little: true }],
  ['float32be', { bytes: 4, little: false }],
  ['float64le', { bytes: 8, little: true }],
  ['float64be', { bytes: 8, little: false }],
]);

function fail(code: 'truncated' | 'unsupported' | 'corrupt', message: string): never {
  throw new LoaderError(code, message);
}

/** Parses an MRtrix .tsf (gzip allowed): `values` one float32 per point, streamline s spans values offsets[s] .. offsets[s+1]-1. */
export function parseTsf(input: ArrayBuffer | ArrayBufferView, options?: LoaderOptions): TrackScalars {
  const raw = asBytes(input);
  checkSize(raw.length, options, 'The TSF file');
  const bytes = gunzipIfNeeded(raw, options, 'the TSF file');
  const length = bytes.length;
  const { fields, afterEnd } = readMrtrixHeader(bytes, TSF_KIND);

  const datatype = fields.get('datatype') ?? DEFAULT_DATATYPE;
  const format = DATATYPES.get(datatype.toLowerCase());
  if (format === undefined) {
    fail('unsupported', `TSF datatype "${datatype}" is not supported; MRtrix writes track scalars as Float32LE, Float32BE, Float64LE or Float64BE.`);
  }
  const countText = fields.get('count');
  let declared: number | null = null;
  if (countText !== undefined) {
    if (!/^\+?\d+$/.test(countText) || !Number.isSafeInteger(Number(countText))) {
      fail('corrupt', `The TSF "count" field is "${countText}", not a number of streamlines.`);
    }
    declared = Number(countText);
  }
  const dataOffset = mrtrixDataOffset(fields, afterEnd, length, TSF_KIND);

  const stored = Math.floor((length - dataOffset) / format.bytes);
  const partialBytes = length - dataOffset - stored * format.bytes;
  const words = hostOrderWords(bytes, dataOffset, stored * format.bytes, format.bytes, format.little);
  const data = format.bytes === 4 ? new Float32Array(words.buffer, words.byteOffset, stored) : new Float64Array(words.buffer, words.byteOffset, stored);

  // Pass 1: count streamlines and values, find the end.
  let streamlines = 0;
  let totalValues = 0;
  let run = 0;
  let end = -1;
  for (let i = 0; i < stored; i++) {
    const v = data[i]!;
    if (v !== v) {
      streamlines++;
      totalValues += run;
      run = 0;
    } else if (v === Infinity || v === -Infinity) {
      end = i;
      break;
    } else {
      run++;
    }
  }
  if (end >= 0 && run > 0) {
    fail('corrupt', `The last TSF streamline (${run} values) is not closed by a NaN before the infinite end marker: the file is corrupt.`);
  }
  if (end < 0 && (run > 0 || partialBytes > 0)) {
    const cut = partialBytes > 0 ? ` and ${partialBytes} byte(s) that are not a whole ${datatype} value` : '';
    fail(
      'truncated',
      `The TSF data end after ${streamlines} complete streamlines with ${run} value(s) of an unfinished one${cut}: the file is truncated.`,
    );
  }
  if (declared !== null && streamlines !== declared) {
    fail(
      streamlines < declared ? 'truncated' : 'corrupt',
      `The TSF header says "count: ${declared}" but the data hold ${streamlines} streamlines: ` +
        (streamlines < declared ? 'the file is truncated.' : 'the header or the data are corrupt.'),
    );
  }

  checkSize(totalValues * Float32Array.BYTES_PER_ELEMENT, options, `The ${totalValues} TSF values`);
  checkSize((streamlines + 1) * Uint32Array.BYTES_PER_ELEMENT, options, 'The TSF streamline offsets');
  const values = new Float32Array(totalValues);
  const offsets = new Uint32Array(streamlines + 1);
  const last = end >= 0 ? end : stored;
  let s = 0;
  let p = 0;
  let overflowed = 0;
  for (let i = 0; i < last; i++) {
    const v = data[i]!;
    if (v !== v) {
      offsets[++s] = p;
    } else {
      const single = Math.fround(v);
      if (single === Infinity || single === -Infinity) overflowed++;
      values[p++] = single;
    }
  }

  const header: Record<string, unknown> = {};
  for (const [k, v] of fields) setField(header, k, v);
  setField(header, 'format', 'tsf');
  setField(header, 'magic', TSF_KIND.magic);
  setField(header, 'datatype', datatype);
  setField(header, 'dataOffset', dataOffset);
  setField(header, 'endianness', format.little ? 'little' : 'big');
  setField(header, 'nb_streamlines', streamlines);
  setField(header, 'endMarker', end >= 0 ? 'inf' : 'end of file');
  setField(header, 'overflowedValues', overflowed);
  setField(header, 'trailingBytes', end >= 0 ? length - dataOffset - (end + 1) * format.bytes : 0);
  return { values, offsets, header };
}
