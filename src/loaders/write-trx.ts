/**
 * TRX writer, laid out as trx-python 0.6 saves a TrxFile (trx_file_memmap.save): a zip of
 * header.json (DIMENSIONS, VOXEL_TO_RASMM as 4 rows, NB_VERTICES, NB_STREAMLINES),
 * positions.3.<float32|float16> (RAS+ mm, exactly as given, or rounded to float16 on request),
 * offsets.uint32 with NB_STREAMLINES + 1 entries (trx-python appends NB_VERTICES, and its loader
 * requires that form), dps/<name>[.<ncols>].<dtype>, dpv/..., groups/<name>.uint32 and
 * dpg/<group>/<name>[.<ncols>].<dtype>; ".<ncols>" only when there is more than one column, and
 * bool arrays as ".bit", as trx-python names them. Members stored (trx-python's default) or
 * deflated, in the order header.json, offsets, positions (trx-python's order, so a stream reader can hand out
 * streamlines as their points arrive), dps/, dpv/, groups/, dpg/ (names sorted).
 *
 * Rules:
 *  - As trx-python, an empty tractogram (no streamlines or no vertices) has no positions or
 *    offsets member: header.json and the named arrays only.
 *  - The arrays written: options.dps / dpv / groups / dpg when given (each replaces the
 *    tractogram's own), else the tractogram's: dps / dpv / groups / dpg of a TRX tractogram,
 *    else its dataPerStreamline / dataPerPoint. Each array is written in its `dtype` when it has
 *    one (a parsed TRX's arrays keep theirs, so float16 or uint8 stay so), else in the type of
 *    its values array (Float32Array: float32, Uint8Array: uint8, ...). Integer dtypes need whole
 *    values in range, bool needs 0 or 1 ('corrupt' otherwise); float16 rounds to nearest even.
 *  - Names must be usable as member names: non-empty, no '/', no '.', not starting with '.'
 *    ('unsupported'). A group index must be a streamline ('mismatch'); dpg needs its group.
 *  - The reference grid: `affine` (16 numbers, voxel index -> RAS+ mm) and `dims` (3 non-negative
 *    integers); not given: the tractogram's header (TRX: VOXEL_TO_RASMM, DIMENSIONS; TRK:
 *    vox_to_ras and dim as parseTrk used them), else identity and 1 1 1. The grid only describes
 *    the space: positions are RAS+ mm either way.
 */
import { LoaderError } from './errors.js';
import { HOST_IS_LITTLE_ENDIAN, swapBytes } from './byte-order.js';
import { checkRows, checkTractogramInput, type RowArray } from './tractogram-input.js';
import type { Tractogram, TrxTractogram } from './types.js';
import { writeZip, type ZipCompression, type ZipMemberInput } from './zip-write.js';

/** The dtypes TRX defines. */
export type TrxDtype = 'float16' | 'float32' | 'float64' | 'int8' | 'int16' | 'int32' | 'int64' | 'uint8' | 'uint16' | 'uint32' | 'uint64' | 'bool';

/** A named array to write: `components` values per row, stored as `dtype` (default: from the values' array type). */
export interface TrxArrayInput {
  components: number;
  values: ArrayLike<number>;
  dtype?: TrxDtype | string;
}

/** Options of writeTrx. */
export interface TrxWriteOptions {
  /** Streamline indices per group name (replaces the tractogram's groups). */
  groups?: Record<string, ArrayLike<number>>;
  /** Data per streamline (replaces the tractogram's). */
  dps?: Record<string, TrxArrayInput>;
  /** Data per vertex (replaces the tractogram's). */
  dpv?: Record<string, TrxArrayInput>;
  /** Data per group: group name -> array name -> values (replaces the tractogram's). */
  dpg?: Record<string, Record<string, TrxArrayInput>>;
  /** Voxel index -> RAS+ mm of the reference grid, 16 numbers row-major. */
  affine?: ArrayLike<number>;
  /** Reference grid size in voxels (3 numbers). */
  dims?: ArrayLike<number>;
  /** Positions dtype: 'float32' (default, exact) or 'float16' (half the size, about 3 significant digits). */
  positions?: 'float32' | 'float16';
  /** Zip compression of every member: 'stored' (default, what trx-python writes) or 'deflate'. */
  compression?: ZipCompression;
}

const IDENTITY = [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1];
const DTYPE_BYTES: Record<TrxDtype, number> = {
  float16: 2, float32: 4, float64: 8, int8: 1, int16: 2, int32: 4, int64: 8, uint8: 1, uint16: 2, uint32: 4, uint64: 8, bool: 1,
};
const INTEGER_RANGES: Partial<Record<TrxDtype, [number, number]>> = {
  int8: [-128, 127], int16: [-32768, 32767], int32: [-(2 ** 31), 2 ** 31 - 1], int64: [-(2 ** 63), 2 ** 63],
  uint8: [0, 255], uint16: [0, 65535], uint32: [0, 2 ** 32 - 1], uint64: [0, 2 ** 64], bool: [0, 1],
};

function fail(code: 'corrupt' | 'unsupported' | 'mismatch', message: string): never {
  throw new LoaderError(code, message);
}

// ------------------------------------------------------------------ float16

const f32 = new Float32Array(1);
const f32Bits = new Uint32Array(f32.buffer);

/** IEEE 754 binary16 bits of `value` (first rounded to float32), rounded to nearest, ties to even. */
export function float32ToFloat16(value: number): number {
  f32[0] = value;
  const x = f32Bits[0]!;
  const sign = (x >>> 16) & 0x8000;
  const exponent = (x >>> 23) & 0xff;
  const mantissa = x & 0x7fffff;
  if (exponent === 0xff) return sign | 0x7c00 | (mantissa !== 0 ? 0x200 : 0);
  const e = exponent - 112; // rebias 127 -> 15
  if (e >= 31) return sign | 0x7c00;
  if (e <= 0) {
    if (e < -10) return sign;
    const m = mantissa | 0x800000;
    const shift = 14 - e;
    let h = m >>> shift;
    const rest = m & ((1 << shift) - 1);
    const half = 1 << (shift - 1);
    if (rest > half || (rest === half && (h & 1) === 1)) h++;
    return sign | h;
  }
  let h = (e << 10) | (mantissa >>> 13);
  const rest = mantissa & 0x1fff;
  if (rest > 0x1000 || (rest === 0x1000 && (h & 1) === 1)) h++;
  return sign | Math.min(h, 0x7c00);
}

// ------------------------------------------------------------------ arrays

/** The dtype of an array input: its own, else that of its values' typed array. */
function dtypeOf(array: TrxArrayInput, what: string): TrxDtype {
  if (array.dtype !== undefined) {
    const named = array.dtype === 'bit' ? 'bool' : array.dtype;
    if (!(named in DTYPE_BYTES)) fail('unsupported', `${what} has dtype "${array.dtype}", which TRX does not define (float16/32/64, int/uint 8 to 64, bool).`);
    return named as TrxDtype;
  }
  const v = array.values;
  if (v instanceof Float32Array) return 'float32';
  if (v instanceof Float64Array) return 'float64';
  if (v instanceof Int8Array) return 'int8';
  if (v instanceof Int16Array) return 'int16';
  if (v instanceof Int32Array) return 'int32';
  if (v instanceof Uint8Array || v instanceof Uint8ClampedArray) return 'uint8';
  if (v instanceof Uint16Array) return 'uint16';
  if (v instanceof Uint32Array) return 'uint32';
  return 'float32';
}

/** `values` as little-endian bytes of `dtype`, checked. */
function encodeValues(values: ArrayLike<number>, dtype: TrxDtype, what: string): Uint8Array {
  const n = values.length;
  const out = new Uint8Array(n * DTYPE_BYTES[dtype]);
  const buffer = out.buffer;
  const range = INTEGER_RANGES[dtype];
  if (range) {
    for (let i = 0; i < n; i++) {
      const v = values[i]!;
      if (!Number.isInteger(v) || v < range[0] || v > range[1] || (dtype.endsWith('64') && !Number.isSafeInteger(v))) {
        fail('corrupt', `${what}: value ${i} is ${v}, which ${dtype} cannot hold${dtype === 'bool' ? ' (bool values are 0 or 1)' : ''}.`);
      }
    }
  }
  switch (dtype) {
    case 'float16': {
      const bits = new Uint16Array(buffer);
      for (let i = 0; i < n; i++) bits[i] = float32ToFloat16(values[i]!);
      break;
    }
    case 'float32': new Float32Array(buffer).set(values); break;
    case 'float64': new Float64Array(buffer).set(values); break;
    case 'int8': new Int8Array(buffer).set(values); break;
    case 'int16': new Int16Array(buffer).set(values); break;
    case 'int32': new Int32Array(buffer).set(values); break;
    case 'uint8': case 'bool': out.set(values); break;
    case 'uint16': new Uint16Array(buffer).set(values); break;
    case 'uint32': new Uint32Array(buffer).set(values); break;
    case 'int64': { const a = new BigInt64Array(buffer); for (let i = 0; i < n; i++) a[i] = BigInt(values[i]!); break; }
    case 'uint64': { const a = new BigUint64Array(buffer); for (let i = 0; i < n; i++) a[i] = BigInt(values[i]!); break; }
  }
  if (!HOST_IS_LITTLE_ENDIAN) swapBytes(out, DTYPE_BYTES[dtype]);
  return out;
}

/** Checks a name used in a member path. */
function checkName(name: string, what: string): void {
  if (name === '' || name.includes('/') || name.includes('.') || name.includes('\\') || name === '__MACOSX') {
    fail('unsupported', `${what} "${name}" cannot be a TRX member name: names are non-empty, without '/', '\\' or '.'.`);
  }
}

/** The member of one named array: `<folder><name>[.<ncols>].<dtype>`. */
function arrayMember(folder: string, name: string, array: TrxArrayInput, rows: number, row: string, what: string): ZipMemberInput {
  checkName(name, what);
  checkRows(array as RowArray, rows, `${what} "${name}"`, row);
  const dtype = dtypeOf(array, `${what} "${name}"`);
  const suffix = dtype === 'bool' ? 'bit' : dtype;
  const columns = array.components > 1 ? `.${array.components}` : '';
  return { name: `${folder}${name}${columns}.${suffix}`, data: encodeValues(array.values, dtype, `${what} "${name}"`) };
}

const sortedEntries = <T>(record: Record<string, T>) => Object.entries(record).sort(([a], [b]) => (a < b ? -1 : a > b ? 1 : 0));

function isTrx(tractogram: Tractogram): tractogram is TrxTractogram {
  const t = tractogram as Partial<TrxTractogram>;
  return typeof t.dps === 'object' && typeof t.dpv === 'object' && typeof t.groups === 'object' && typeof t.dpg === 'object';
}

/** The reference grid from the options, else the tractogram's header, else identity / 1 1 1. */
function referenceGrid(options: TrxWriteOptions, header: Record<string, unknown>): { affine: number[]; dims: number[] } {
  const rows = (m: unknown) => (Array.isArray(m) && m.length === 4 && m.every((r) => Array.isArray(r) && r.length === 4) ? (m as number[][]).flat() : null);
  let headerAffine: number[] | null = null;
  let headerDims: number[] | null = null;
  if (header.format === 'trx') {
    headerAffine = rows(header.VOXEL_TO_RASMM) ?? (Array.isArray(header.VOXEL_TO_RASMM) ? (header.VOXEL_TO_RASMM as number[]) : null);
    headerDims = Array.isArray(header.DIMENSIONS) ? (header.DIMENSIONS as number[]) : null;
  } else if (header.format === 'trk') {
    headerAffine = rows(header.vox_to_ras_used);
    headerDims = Array.isArray(header.dim) ? (header.dim as number[]) : null;
  }
  const affine = Array.from(options.affine ?? headerAffine ?? IDENTITY);
  if (affine.length !== 16 || !affine.every(Number.isFinite)) {
    fail('corrupt', `writeTrx: the affine must be 16 finite numbers (voxel index -> RAS+ mm, row-major); got [${affine.join(', ')}].`);
  }
  const dims = Array.from(options.dims ?? headerDims ?? [1, 1, 1]).slice(0, 3);
  if (dims.length !== 3 || !dims.every((d) => Number.isSafeInteger(d) && d >= 0)) {
    fail('corrupt', `writeTrx: the grid size must be 3 non-negative whole numbers (what parseTrx accepts); got [${dims.join(', ')}].`);
  }
  return { affine, dims };
}

/** Writes `tractogram` (points in RAS+ mm) as a TRX zip that parseTrx and trx-python read. */
export function writeTrx(tractogram: Tractogram, options: TrxWriteOptions = {}): Uint8Array {
  const what = 'writeTrx';
  const { streamlines, points } = checkTractogramInput(tractogram, what);
  const grid = referenceGrid(options, tractogram.header);
  const trx = isTrx(tractogram) ? tractogram : null;
  const dps: Record<string, TrxArrayInput> = options.dps ?? trx?.dps ?? tractogram.dataPerStreamline ?? {};
  const dpv: Record<string, TrxArrayInput> = options.dpv ?? trx?.dpv ?? tractogram.dataPerPoint ?? {};
  const groups: Record<string, ArrayLike<number>> = options.groups ?? trx?.groups ?? {};
  const dpg: Record<string, Record<string, TrxArrayInput>> = options.dpg ?? trx?.dpg ?? {};
  const positionsDtype = options.positions ?? 'float32';
  if (positionsDtype !== 'float32' && positionsDtype !== 'float16') {
    fail('unsupported', `${what}: positions can be written as float32 or float16, not "${String(positionsDtype)}".`);
  }

  const header = {
    DIMENSIONS: grid.dims,
    VOXEL_TO_RASMM: [0, 1, 2, 3].map((r) => grid.affine.slice(4 * r, 4 * r + 4)),
    NB_VERTICES: points,
    NB_STREAMLINES: streamlines,
  };
  const members: ZipMemberInput[] = [{ name: 'header.json', data: new TextEncoder().encode(JSON.stringify(header)) }];
  if (streamlines > 0 && points > 0) {
    // Offsets before positions, as trx-python orders them: a reader of the stream knows where each
    // streamline ends by the time its points arrive (src/loaders/stream/trx-stream.ts).
    // NB_STREAMLINES + 1 entries, the last NB_VERTICES: the form trx-python writes and requires.
    members.push({ name: 'offsets.uint32', data: encodeValues(tractogram.offsets, 'uint32', `${what}: offsets`) });
    members.push({ name: `positions.3.${positionsDtype}`, data: encodeValues(tractogram.points, positionsDtype, `${what}: positions`) });
  }
  for (const [name, array] of sortedEntries(dps)) members.push(arrayMember('dps/', name, array, streamlines, 'streamline', `${what}: dps`));
  for (const [name, array] of sortedEntries(dpv)) members.push(arrayMember('dpv/', name, array, points, 'point', `${what}: dpv`));
  for (const [name, list] of sortedEntries(groups)) {
    checkName(name, `${what}: group`);
    for (let i = 0; i < list.length; i++) {
      const s = list[i]!;
      if (!Number.isInteger(s) || s < 0 || s >= streamlines) {
        fail('mismatch', `${what}: group "${name}" lists streamline ${s} (entry ${i}), but there are ${streamlines} streamlines (valid indices 0 to ${streamlines - 1}).`);
      }
    }
    members.push({ name: `groups/${name}.uint32`, data: encodeValues(list, 'uint32', `${what}: group "${name}"`) });
  }
  for (const [group, arrays] of sortedEntries(dpg)) {
    if (!Object.prototype.hasOwnProperty.call(groups, group)) {
      fail('mismatch', `${what}: there is data for the group "${group}" (dpg), but no such group is written.`);
    }
    for (const [name, array] of sortedEntries(arrays)) {
      members.push(arrayMember(`dpg/${group}/`, name, array, 1, 'group', `${what}: dpg "${group}"`));
    }
  }
  return writeZip(members, options.compression ?? 'stored', 'TRX');
}
