/**
 * TrackVis .trk writer (version 2, little-endian), following nibabel's TrkFile.save:
 *  - The reference grid: `affine` (voxel index -> RAS+ mm, 16 numbers row-major) goes into
 *    vox_to_ras, `dims` into dim, `voxelSize` into voxel_size, `voxelOrder` into voxel_order.
 *    Not given: taken from the tractogram's own header when it was read from a TRK (its
 *    vox_to_ras, dim, voxel_size, voxel_order as parseTrk used them) or a TRX (VOXEL_TO_RASMM,
 *    DIMENSIONS); otherwise nibabel's defaults: identity, dims 1 1 1, voxel size 1 1 1. The voxel
 *    size defaults to the lengths of the affine's columns, the voxel order to the affine's axis
 *    codes (nibabel's aff2axcodes), so a parsed Volume can be passed as the options directly.
 *  - Points are RAS+ mm and stored as TrackVis "voxmm": through the inverse of nibabel's
 *    get_affine_trackvis_to_rasmm (computed from the float32 header values, as nibabel does):
 *    RAS+ mm -> voxel index (inverse vox_to_ras), the voxel_order flips across the grid, half a
 *    voxel added (TrackVis puts 0 at the corner of voxel 0), times the voxel size. parseTrk and
 *    nibabel map them back to the given points within float32 rounding.
 *  - dataPerPoint become the scalars and dataPerStreamline the properties, sorted by name as
 *    nibabel sorts them, each name stored as "name" or "name\0<components>" in 20 latin-1 bytes:
 *    at most 10 of each, names 1..20 bytes (fewer with a count), latin-1 only ('unsupported').
 *  - An empty tractogram has n_count 0 and no scalars or properties (as nibabel writes it).
 *  - Non-finite coordinates are written as given (transformed: NaN stays NaN, and an infinite
 *    coordinate can make the others of its point NaN through the matrix, as in nibabel).
 */
import { LoaderError } from './errors.js';
import { HOST_IS_LITTLE_ENDIAN, swapBytes } from './byte-order.js';
import { aff2axcodes } from './orientation.js';
import { checkTractogramInput } from './tractogram-input.js';
import { MAX_NAMED_FIELDS, NAME_FIELD_BYTES, OFFSET, TRK_HEADER_BYTES, VOXEL_ORDER_BYTES, trackvisToRasmm } from './trk.js';
import type { Tractogram } from './types.js';

/** The version written (nibabel writes 2). */
const TRK_VERSION = 2;
/** dim is int16. */
const MAX_DIM = 32767;
/** n_count is int32. */
const MAX_STREAMLINES = 2 ** 31 - 1;
const IDENTITY = [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1];

/** The reference grid of a TRK file (any of it may be left out; see the rules at the top). */
export interface TrkWriteOptions {
  /** Voxel index -> RAS+ mm of the reference volume, 16 numbers row-major (Volume.affine). */
  affine?: ArrayLike<number>;
  /** Grid size in voxels (the first 3 entries are used). */
  dims?: ArrayLike<number>;
  /** Voxel size in mm (the first 3 entries are used). */
  voxelSize?: ArrayLike<number>;
  /** Three axis codes such as "LPS" or "RAS". */
  voxelOrder?: string;
}

/** The grid written into the header, float32-rounded where the header stores float32. */
interface Grid {
  voxToRas: number[];
  dims: number[];
  voxelSize: number[];
  voxelOrder: string;
}

function fail(code: 'corrupt' | 'unsupported' | 'too-large', message: string): never {
  throw new LoaderError(code, message);
}

const rowMajor = (rows: unknown): number[] | null =>
  Array.isArray(rows) && rows.length === 4 && rows.every((r) => Array.isArray(r) && r.length === 4) ? (rows as number[][]).flat() : null;

/** The grid of the tractogram's own header (TRK or TRX), when it has one. */
function headerGrid(header: Record<string, unknown>): Partial<TrkWriteOptions> {
  if (header.format === 'trk') {
    const affine = rowMajor(header.vox_to_ras_used);
    const grid: Partial<TrkWriteOptions> = {};
    if (affine) grid.affine = affine;
    if (Array.isArray(header.dim)) grid.dims = header.dim as number[];
    if (Array.isArray(header.voxel_size)) grid.voxelSize = header.voxel_size as number[];
    if (typeof header.voxel_order_used === 'string') grid.voxelOrder = header.voxel_order_used;
    return grid;
  }
  if (header.format === 'trx') {
    const raw = header.VOXEL_TO_RASMM;
    const affine = rowMajor(raw) ?? (Array.isArray(raw) && raw.length === 16 ? (raw as number[]) : null);
    const grid: Partial<TrkWriteOptions> = {};
    if (affine) grid.affine = affine;
    if (Array.isArray(header.DIMENSIONS)) grid.dims = header.DIMENSIONS as number[];
    return grid;
  }
  return {};
}

/** The reference grid from the options, the tractogram's header and nibabel's defaults, checked. */
function resolveGrid(options: TrkWriteOptions, header: Record<string, unknown>): Grid {
  const fromHeader = options.affine === undefined && options.dims === undefined && options.voxelSize === undefined && options.voxelOrder === undefined ? headerGrid(header) : {};
  const affine = Array.from(options.affine ?? fromHeader.affine ?? IDENTITY);
  if (affine.length !== 16 || !affine.every(Number.isFinite)) {
    fail('corrupt', `writeTrk: the affine must be 16 finite numbers (voxel index -> RAS+ mm, row-major); got [${affine.join(', ')}].`);
  }
  const voxToRas = affine.map((v) => Math.fround(v));
  const codes = aff2axcodes(voxToRas);
  if (codes.includes(null)) {
    fail('corrupt', `writeTrk: the affine [${affine.join(', ')}] is degenerate: the direction of a voxel axis cannot be determined.`);
  }
  const dims = Array.from(options.dims ?? fromHeader.dims ?? [1, 1, 1]).slice(0, 3);
  // 0 is allowed: some TRK files have dim 0 0 0, and parseTrk reads them (the grid only matters for flips).
  if (dims.length !== 3 || !dims.every((d) => Number.isInteger(d) && d >= 0 && d <= MAX_DIM)) {
    fail('unsupported', `writeTrk: the grid size must be 3 whole numbers from 0 to ${MAX_DIM} (TRK stores int16); got [${dims.join(', ')}].`);
  }
  const columnLengths = [0, 1, 2].map((c) => Math.hypot(voxToRas[c]!, voxToRas[4 + c]!, voxToRas[8 + c]!));
  const voxelSize = Array.from(options.voxelSize ?? fromHeader.voxelSize ?? columnLengths).slice(0, 3).map((v) => Math.fround(v));
  if (voxelSize.length !== 3 || !voxelSize.every((v) => Number.isFinite(v) && v !== 0)) {
    fail('corrupt', `writeTrk: the voxel size must be 3 finite, non-zero numbers in mm; got [${voxelSize.join(', ')}].`);
  }
  const voxelOrder = (options.voxelOrder ?? fromHeader.voxelOrder ?? codes.join('')).toUpperCase();
  if (!/^[LRAPIS]{3}$/.test(voxelOrder)) {
    fail('corrupt', `writeTrk: the voxel order "${voxelOrder}" is not three of L/R, A/P, I/S such as "LPS".`);
  }
  return { voxToRas, dims, voxelSize, voxelOrder };
}

/** Inverse of a 4x4 row-major affine (last row 0 0 0 1 or not), in float64; null when singular. */
function invert4(m: readonly number[]): number[] | null {
  // Gauss-Jordan with partial pivoting on [m | I].
  const a = [0, 1, 2, 3].map((r) => [...m.slice(4 * r, 4 * r + 4), ...IDENTITY.slice(4 * r, 4 * r + 4)]);
  for (let c = 0; c < 4; c++) {
    let pivot = c;
    for (let r = c + 1; r < 4; r++) if (Math.abs(a[r]![c]!) > Math.abs(a[pivot]![c]!)) pivot = r;
    if (a[pivot]![c] === 0) return null;
    [a[c], a[pivot]] = [a[pivot]!, a[c]!];
    const row = a[c]!;
    const d = row[c]!;
    for (let k = 0; k < 8; k++) row[k] = row[k]! / d;
    for (let r = 0; r < 4; r++) {
      if (r === c) continue;
      const f = a[r]![c]!;
      if (f === 0) continue;
      for (let k = 0; k < 8; k++) a[r]![k] = a[r]![k]! - f * row[k]!;
    }
  }
  return a.flatMap((row) => row.slice(4));
}

/** The 20-byte name entry "name" or "name\0<count>" (nibabel's encode_value_in_name), checked. */
function encodeName(name: string, components: number, kind: string): Uint8Array {
  const encoded = components > 1 ? `${name}\0${components}` : name;
  if (name.length === 0 || name.includes('\0') || /[^\u0001-\u00ff]/.test(name)) {
    fail('unsupported', `writeTrk: the ${kind} name ${JSON.stringify(name)} cannot be stored; TRK names are 1 to ${NAME_FIELD_BYTES} latin-1 characters.`);
  }
  if (encoded.length > NAME_FIELD_BYTES) {
    const room = components > 1 ? `${NAME_FIELD_BYTES - String(components).length - 1} characters when it has ${components} components` : `${NAME_FIELD_BYTES} characters`;
    fail('unsupported', `writeTrk: the ${kind} name "${name}" is too long for TRK (at most ${room}); rename it.`);
  }
  return Uint8Array.from(encoded, (c) => c.charCodeAt(0));
}

/** Writes `tractogram` (points in RAS+ mm) as a TrackVis v2 .trk file on the reference grid of `options`. */
export function writeTrk(tractogram: Tractogram, options: TrkWriteOptions = {}): Uint8Array {
  const { streamlines, points } = checkTractogramInput(tractogram, 'writeTrk');
  if (streamlines > MAX_STREAMLINES) fail('too-large', `writeTrk: ${streamlines} streamlines are more than a TRK header can count (2^31 - 1).`);
  const grid = resolveGrid(options, tractogram.header);
  const toRas = trackvisToRasmm(grid.voxToRas, grid.voxelSize, grid.voxelOrder, grid.dims, 'writeTrk: the affine', 'writeTrk: the voxel order');
  const toVoxmm = invert4(toRas);
  if (toVoxmm === null) fail('corrupt', `writeTrk: the affine [${grid.voxToRas.join(', ')}] cannot be inverted.`);

  const byName = (arrays: Tractogram['dataPerPoint']) => Object.entries(arrays ?? {}).sort(([a], [b]) => (a < b ? -1 : a > b ? 1 : 0));
  const scalars = streamlines > 0 ? byName(tractogram.dataPerPoint) : [];
  const properties = streamlines > 0 ? byName(tractogram.dataPerStreamline) : [];
  for (const [list, kind] of [[scalars, 'per-point scalars'], [properties, 'per-streamline properties']] as const) {
    if (list.length > MAX_NAMED_FIELDS) {
      fail('unsupported', `writeTrk: TRK holds at most ${MAX_NAMED_FIELDS} named ${kind}, but there are ${list.length} (${list.map(([n]) => n).join(', ')}).`);
    }
  }
  const nScalars = scalars.reduce((n, [, a]) => n + a.components, 0);
  const nProperties = properties.reduce((n, [, a]) => n + a.components, 0);
  if (nScalars > MAX_DIM || nProperties > MAX_DIM) fail('unsupported', `writeTrk: ${nScalars} scalar and ${nProperties} property values are more than TRK's int16 counts hold.`);

  const floatsPerPoint = 3 + nScalars;
  const recordWords = streamlines + points * floatsPerPoint + streamlines * nProperties;
  const out = new Uint8Array(TRK_HEADER_BYTES + 4 * recordWords);

  // Header.
  const view = new DataView(out.buffer);
  out.set([0x54, 0x52, 0x41, 0x43, 0x4b], 0); // "TRACK"
  grid.dims.forEach((d, k) => view.setInt16(OFFSET.dim + 2 * k, d, true));
  grid.voxelSize.forEach((v, k) => view.setFloat32(OFFSET.voxelSize + 4 * k, v, true));
  view.setInt16(OFFSET.nScalars, nScalars, true);
  scalars.forEach(([name, a], k) => out.set(encodeName(name, a.components, 'scalar'), OFFSET.scalarName + NAME_FIELD_BYTES * k));
  view.setInt16(OFFSET.nProperties, nProperties, true);
  properties.forEach(([name, a], k) => out.set(encodeName(name, a.components, 'property'), OFFSET.propertyName + NAME_FIELD_BYTES * k));
  grid.voxToRas.forEach((v, k) => view.setFloat32(OFFSET.voxToRas + 4 * k, v, true));
  out.set(Uint8Array.from(grid.voxelOrder.slice(0, VOXEL_ORDER_BYTES), (c) => c.charCodeAt(0)), OFFSET.voxelOrder);
  view.setInt32(OFFSET.nCount, streamlines, true);
  view.setInt32(OFFSET.version, TRK_VERSION, true);
  view.setInt32(OFFSET.hdrSize, TRK_HEADER_BYTES, true);

  // Records: the header is 1000 bytes and every record whole 4-byte words, so typed views line up.
  const ints = new Int32Array(out.buffer, TRK_HEADER_BYTES, recordWords);
  const floats = new Float32Array(out.buffer, TRK_HEADER_BYTES, recordWords);
  const [m00, m01, m02, m03, m10, m11, m12, m13, m20, m21, m22, m23] = toVoxmm as [
    number, number, number, number, number, number, number, number, number, number, number, number,
  ];
  const { offsets, points: xyz } = tractogram;
  let w = 0;
  for (let s = 0; s < streamlines; s++) {
    const start = offsets[s]!;
    const end = offsets[s + 1]!;
    ints[w++] = end - start;
    for (let p = start; p < end; p++) {
      const x = xyz[3 * p]!;
      const y = xyz[3 * p + 1]!;
      const z = xyz[3 * p + 2]!;
      floats[w] = m00 * x + m01 * y + m02 * z + m03;
      floats[w + 1] = m10 * x + m11 * y + m12 * z + m13;
      floats[w + 2] = m20 * x + m21 * y + m22 * z + m23;
      let at = w + 3;
      for (const [, a] of scalars) {
        const c = a.components;
        for (let k = 0; k < c; k++) floats[at++] = a.values[p * c + k]!;
      }
      w += floatsPerPoint;
    }
    for (const [, a] of properties) {
      const c = a.components;
      for (let k = 0; k < c; k++) floats[w++] = a.values[s * c + k]!;
    }
  }
  if (!HOST_IS_LITTLE_ENDIAN) swapBytes(out.subarray(TRK_HEADER_BYTES), 4);
  return out;
}
