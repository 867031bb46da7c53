/**
 * FreeSurfer MGH / MGZ reader (.mgz is the .mgh bytes gzip-compressed; detected by magic).
 * Follows nibabel.freesurfer.mghformat (nibabel 5.5).
 *
 * Layout (all big-endian): a 284-byte header (version, dims[4], type, dof, goodRASFlag,
 * delta[3], Mdc[3][3], Pxyz_c[3], then unused bytes), the voxels (i fastest, then j, k, frame),
 * an optional footer (tr, flip_angle, te, ti, fov as float32) and optional tags after it.
 *
 * Edge-case rules (nibabel 5.5 behaviour unless stated):
 *  - version must be 1, else 'bad-magic'. A file shorter than its header: 'truncated'.
 *  - Any dim 0 (nibabel: "Dimensions of the data should be non-zero") or negative: 'corrupt'.
 *    A voxel payload past 2^31 bytes or maxBytes: 'too-large', before anything is allocated.
 *  - type 0 uchar, 1 int32, 3 float32, 4 int16 and 10 uint16 (nibabel >= 5.4 reads MRI_USHRT)
 *    are read; FreeSurfer's other types (long, bitmap, tensor, complex, RGB) are 'unsupported';
 *    codes FreeSurfer does not define are 'corrupt'.
 *  - dims[3] (frames) of 1 gives a 3-D shape; more frames give a 4-D one whose 4th voxelSize
 *    entry is the footer's TR (nibabel's get_zooms), 0 when there is no footer.
 *  - goodRASFlag 0 (only 0, as nibabel's `not flag`): the stored delta, Mdc and Pxyz_c are
 *    replaced by delta 1, Mdc [[-1,0,0],[0,0,1],[0,-1,0]] (coronal, LIA) and Pxyz_c 0.
 *    header keeps the stored values; header.rasDefaultsApplied says the defaults were used.
 *  - Affine: M = Mdcᵀ·diag(delta) (row k of the stored Mdc is the direction of voxel axis k),
 *    translation = Pxyz_c − M·(dims/2). nibabel computes M and stores the matrix as float32;
 *    the same rounding is applied here so the numbers match img.affine exactly.
 *  - Voxel data shorter than dims say: 'truncated'. A missing or partial footer is read as
 *    zeros, like nibabel's zero padding; header.tr etc. are only present for a whole footer.
 *  - Tags after the footer (int32 id, int64 length, body) are listed in header.tags for display;
 *    a tag that cannot be walked stops the list (the voxels never depend on tags).
 *  - No scaling: slope 1, inter 0.
 */
import { LoaderError, checkSize, formatBytes, type LoaderOptions } from './errors.js';
import { asBytes, gunzipIfNeeded, isGzip } from './gzip.js';
import { hostOrderCopy } from './byte-order.js';
import { headerGuard, type DeclaredSize, type SizeGuard } from './size-guard.js';
import type { VoxelArray, VoxelType, Volume } from './types.js';

/** Byte where the voxels start (fixed by the format). */
const MGH_DATA_OFFSET = 284;
/** Bytes nibabel reads as the header proper (the rest up to 284 is unused). */
const MGH_HEADER_FIELDS_BYTES = 90;
/** First byte of the gzip magic (a 1-byte .mgz is a truncated one). */
const GZIP_FIRST_BYTE = 0x1f;
/** The only MGH version. */
const MGH_VERSION = 1;
/** Bytes of the optional footer: tr, flip_angle, te, ti, fov (float32 each). */
const MGH_FOOTER_BYTES = 20;
/** Largest voxel payload ever accepted, whatever maxBytes says (2^31 bytes: one ArrayBuffer everywhere). */
const HARD_MAX_VOXEL_BYTES = 2 ** 31;
/** Bytes of a tag record's id (int32) and length (int64). */
const TAG_PREAMBLE_BYTES = 12;
/** Most tags listed in header.tags; a note marks where the list stops. */
const MAX_LISTED_TAGS = 64;
/** Longest text tag body quoted in header.tags, in characters. */
const MAX_TAG_TEXT_CHARS = 4096;

/** Byte offsets of the header fields. */
const OFFSET = {
  version: 0, // int32
  dims: 4, // 4 x int32: width, height, depth, frames
  type: 20, // int32
  dof: 24, // int32
  goodRASFlag: 28, // int16
  delta: 30, // 3 x float32, mm
  Mdc: 42, // 9 x float32: x_r x_a x_s y_r y_a y_s z_r z_a z_s
  Pxyz_c: 78, // 3 x float32, mm: RAS of voxel dims/2
} as const;

/** nibabel / FreeSurfer direction cosines used when goodRASFlag is 0 (rows: voxel axes). */
const DEFAULT_MDC = [
  [-1, 0, 0],
  [0, 0, 1],
  [0, -1, 0],
];

interface MghVoxelFormat {
  type: VoxelType;
  bytes: number;
  name: string;
  make: (buffer: ArrayBuffer) => VoxelArray;
}

/** MGH type codes this loader reads (nibabel's table). */
const SUPPORTED_TYPES: ReadonlyMap<number, MghVoxelFormat> = new Map<number, MghVoxelFormat>([
  [0, { type: 'uint8', bytes: 1, name: 'MRI_UCHAR', make: (b) => new Uint8Array(b) }],
  [1, { type: 'int32', bytes: 4, name: 'MRI_INT', make: (b) => new Int32Array(b) }],
  [3, { type: 'float32', bytes: 4, name: 'MRI_FLOAT', make: (b) => new Float32Array(b) }],
  [4, { type: 'int16', bytes: 2, name: 'MRI_SHORT', make: (b) => new Int16Array(b) }],
  [10, { type: 'uint16', bytes: 2, name: 'MRI_USHRT', make: (b) => new Uint16Array(b) }],
]);

/** FreeSurfer type codes (include/mri.h) that exist but that nibabel and this viewer do not read. */
const UNSUPPORTED_TYPES: ReadonlyMap<number, string> = new Map([
  [2, 'MRI_LONG'],
  [5, 'MRI_BITMAP'],
  [6, 'MRI_TENSOR'],
  [7, 'MRI_FLOAT_COMPLEX'],
  [8, 'MRI_DOUBLE_COMPLEX'],
  [9, 'MRI_RGB'],
]);

/** FreeSurfer tag ids (utils/tags.h) by name, for header.tags. */
const TAG_NAMES: ReadonlyMap<number, string> = new Map([
  [1, 'TAG_OLD_COLORTABLE'],
  [2, 'TAG_OLD_USEREALRAS'],
  [3, 'TAG_CMDLINE'],
  [4, 'TAG_USEREALRAS'],
  [5, 'TAG_COLORTABLE'],
  [10, 'TAG_GCAMORPH_GEOM'],
  [11, 'TAG_GCAMORPH_TYPE'],
  [12, 'TAG_GCAMORPH_LABELS'],
  [20, 'TAG_OLD_SURF_GEOM'],
  [21, 'TAG_SURF_GEOM'],
  [30, 'TAG_OLD_MGH_XFORM'],
  [31, 'TAG_MGH_XFORM'],
  [32, 'TAG_GROUP_AVG_SURFACE_AREA'],
  [33, 'TAG_AUTO_ALIGN'],
  [40, 'TAG_SCALAR_DOUBLE'],
  [41, 'TAG_PEDIR'],
  [42, 'TAG_MRI_FRAME'],
  [43, 'TAG_FIELDSTRENGTH'],
  [44, 'TAG_ORIG_RAS2VOX'],
]);
/** Old-style tags have no int64 length, so the list cannot be walked past them. */
const OLD_STYLE_TAGS = new Set([1, 2, 20, 30]);
/** Tags whose body is text. */
const TEXT_TAGS = new Set([3, 31, 41]);

/** One tag record after the MGH footer, as listed in header.tags. */
export interface MghTag {
  tag: number;
  name: string | null;
  /** Body length in bytes (absent when the record could not be read). */
  length?: number;
  /** Where the record starts, counted from the end of the footer. */
  offset_after_footer: number;
  /** Text tags (TAG_CMDLINE, TAG_MGH_XFORM, TAG_PEDIR): the body, latin-1, trailing NULs removed. */
  text?: string;
  /** Why the list stops here, when it does. */
  note?: string;
}

function fail(code: 'bad-magic' | 'truncated' | 'unsupported' | 'corrupt' | 'too-large', message: string): never {
  throw new LoaderError(code, message);
}

/** The MGH header fields, validated as parseMgh needs them (bad-magic, truncated, corrupt, unsupported). */
function readMghHeader(bytes: Uint8Array) {
  const length = bytes.length;
  // Version: check the bytes that are there before complaining about length.
  const versionBytes = [0, 0, 0, MGH_VERSION];
  for (let i = 0; i < Math.min(length, 4); i++) {
    if (bytes[i] !== versionBytes[i]) {
      const view = new DataView(bytes.buffer, bytes.byteOffset, length);
      const version = length >= 4 ? view.getInt32(0, false) : NaN;
      fail(
        'bad-magic',
        `This is not a FreeSurfer MGH file: it must start with the big-endian int32 version 1` +
          (length >= 4 ? `, but starts with ${version}.` : '.'),
      );
    }
  }
  if (length < MGH_HEADER_FIELDS_BYTES) {
    fail(
      'truncated',
      length === 0
        ? 'The file is empty: there is no MGH header to read.'
        : `The MGH file has ${length} bytes, fewer than the ${MGH_HEADER_FIELDS_BYTES} bytes of header fields: the file is truncated.`,
    );
  }
  const view = new DataView(bytes.buffer, bytes.byteOffset, length);
  const i32 = (at: number) => view.getInt32(at, false);
  const f32s = (at: number, n: number) => Array.from({ length: n }, (_, k) => view.getFloat32(at + 4 * k, false));

  const dims = [0, 1, 2, 3].map((k) => i32(OFFSET.dims + 4 * k));
  const typeCode = i32(OFFSET.type);
  const dof = i32(OFFSET.dof);
  const goodRASFlag = view.getInt16(OFFSET.goodRASFlag, false);
  const delta = f32s(OFFSET.delta, 3);
  const mdcFlat = f32s(OFFSET.Mdc, 9);
  const mdc = [mdcFlat.slice(0, 3), mdcFlat.slice(3, 6), mdcFlat.slice(6, 9)];
  const pxyzC = f32s(OFFSET.Pxyz_c, 3);

  dims.forEach((n, axis) => {
    if (n < 1) {
      fail(
        'corrupt',
        `The MGH header's dims are ${dims.join(' × ')}; dimension ${axis + 1} is ${n}, but every dimension (including the frame count) must be at least 1. The header is damaged.`,
      );
    }
  });
  const format = SUPPORTED_TYPES.get(typeCode);
  if (!format) {
    const name = UNSUPPORTED_TYPES.get(typeCode);
    if (name !== undefined) {
      fail(
        'unsupported',
        `MGH voxel type ${typeCode} (${name}) is not supported; this viewer reads uchar (0), int (1), float (3), short (4) and ushort (10) volumes. ` +
          'Convert the image first, e.g. with mri_convert -odt float.',
      );
    }
    fail('corrupt', `MGH voxel type code ${typeCode} is not defined by FreeSurfer: the header is damaged.`);
  }

  const dataBytes = dims[0]! * dims[1]! * dims[2]! * dims[3]! * format.bytes;
  return { view, dims, typeCode, dof, goodRASFlag, delta, mdc, pxyzC, format, dataBytes };
}

/** What an MGH header declares of its file's length (header + voxels + footer), for the gzip guard. */
export function mghDeclaredSize(head: Uint8Array): DeclaredSize {
  if (head.length < MGH_HEADER_FIELDS_BYTES) return { need: MGH_HEADER_FIELDS_BYTES };
  const { dims, format, dataBytes } = readMghHeader(head);
  return { bytes: MGH_DATA_OFFSET + dataBytes + MGH_FOOTER_BYTES, what: `the MGH header: ${dims.join('×')} ${format.type} voxels` };
}

/** Bounds a gzip-compressed MGH (.mgz) file by its header (see size-guard.ts). */
export function mghSizeGuard(): SizeGuard {
  return headerGuard(mghDeclaredSize);
}

/** Parses a FreeSurfer .mgh or .mgz (gzip detected by content) into a Volume with nibabel's shape and affine. */
export function parseMgh(input: ArrayBuffer | ArrayBufferView, options?: LoaderOptions): Volume {
  const raw = asBytes(input);
  const gzipped = isGzip(raw);
  const bytes = gunzipIfNeeded(raw, options, 'the MGZ file', mghSizeGuard());
  const length = bytes.length;

  if (length === 1 && raw[0] === GZIP_FIRST_BYTE) {
    fail('truncated', 'The file has 1 byte, the start of a gzip stream (an .mgz): the file is truncated.');
  }
  const { view, dims, typeCode, dof, goodRASFlag, delta, mdc, pxyzC, format, dataBytes } = readMghHeader(bytes);
  const what = `MGH volume of ${dims.join('×')} ${format.type} voxels`;
  if (!(dataBytes <= HARD_MAX_VOXEL_BYTES)) {
    fail(
      'too-large',
      `The ${what} needs ${formatBytes(dataBytes)}, more than the ${formatBytes(HARD_MAX_VOXEL_BYTES)} one volume can hold in this viewer; ` +
        'check dims in the header, or crop or downsample the image.',
    );
  }
  checkSize(dataBytes, options, `The ${what}`);
  const available = Math.max(0, length - MGH_DATA_OFFSET);
  if (available < dataBytes) {
    fail(
      'truncated',
      `The MGH header says ${dims.join('×')} ${format.type} voxels (${formatBytes(dataBytes)}) but the file holds only ` +
        `${formatBytes(available)} after the ${MGH_DATA_OFFSET}-byte header: the file is truncated ` +
        `(${dataBytes} bytes expected from byte ${MGH_DATA_OFFSET}, ${available} found, ${dataBytes - available} missing).`,
    );
  }

  // Footer and tags (small, read before the one large allocation).
  const footerOffset = MGH_DATA_OFFSET + dataBytes;
  const footerAt = (k: number) => (footerOffset + 4 * (k + 1) <= length ? view.getFloat32(footerOffset + 4 * k, false) : 0);
  const tr = footerAt(0);
  const hasFooter = length >= footerOffset + MGH_FOOTER_BYTES;

  const rasDefaultsApplied = goodRASFlag === 0;
  const deltaUsed = rasDefaultsApplied ? [1, 1, 1] : delta;
  const mdcUsed = rasDefaultsApplied ? DEFAULT_MDC : mdc;
  const pxyzUsed = rasDefaultsApplied ? [0, 0, 0] : pxyzC;
  const affine = mghAffine(mdcUsed, deltaUsed, pxyzUsed, dims);
  const shape = dims[3] === 1 ? dims.slice(0, 3) : dims.slice();
  const voxelSize = shape.length === 4 ? [...deltaUsed, tr] : deltaUsed.slice();

  const header: Record<string, unknown> = {
    format: 'mgh',
    gzipped,
    endianness: 'big',
    version: MGH_VERSION,
    dims,
    type: typeCode,
    type_name: format.bytes > 1 ? `${format.type} (big-endian)` : format.type,
    dof,
    goodRASFlag,
    delta,
    Mdc: mdc,
    Pxyz_c: pxyzC,
    rasDefaultsApplied,
    data_offset: MGH_DATA_OFFSET,
    data_size_bytes: dataBytes,
    footer_offset: footerOffset,
    hasFooter,
    vox2ras_tkr: vox2rasTkr(deltaUsed, dims),
    tags: [] as MghTag[],
  };
  if (hasFooter) {
    header.tr = tr;
    header.flip_angle = footerAt(1);
    header.te = footerAt(2);
    header.ti = footerAt(3);
    header.fov = footerAt(4);
    header.bytes_after_footer = length - footerOffset - MGH_FOOTER_BYTES;
    header.tags = readTags(bytes, footerOffset + MGH_FOOTER_BYTES);
  }

  const data = copyVoxels(bytes, dataBytes, format);
  return { dims: shape, voxelSize, datatype: format.type, data, slope: 1, inter: 0, affine, header };
}

/** img.affine as nibabel computes it: float32 M = Mdcᵀ·diag(delta), t = Pxyz_c − M·dims/2, stored as float32. */
function mghAffine(mdc: number[][], delta: number[], pxyzC: number[], dims: number[]): number[] {
  const out = new Array<number>(16).fill(0);
  for (let row = 0; row < 3; row++) {
    let centre = 0;
    for (let axis = 0; axis < 3; axis++) {
      const m = Math.fround(mdc[axis]![row]! * delta[axis]!);
      out[row * 4 + axis] = m;
      centre += m * dims[axis]!;
    }
    out[row * 4 + 3] = Math.fround(pxyzC[row]! - centre / 2);
  }
  out[15] = 1;
  return out;
}

/** FreeSurfer's tkregister vox2ras ("Torig"), row-major, as nibabel's get_vox2ras_tkr (float32). */
function vox2rasTkr(delta: number[], dims: number[]): number[] {
  const half = [0, 1, 2].map((k) => Math.fround((dims[k]! * delta[k]!) / 2));
  const [d0, d1, d2] = delta.map((d) => Math.fround(d)) as [number, number, number];
  // `+ 0` turns the -0 of a zero delta into 0, as numpy prints it.
  return [-d0, 0, 0, half[0]!, 0, 0, d2, -half[2]!, 0, -d1, 0, half[1]!, 0, 0, 0, 1].map((v) => v + 0);
}

/** The tag records from `start` to the end of the file (display only; never throws). */
function readTags(bytes: Uint8Array, start: number): MghTag[] {
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  const tags: MghTag[] = [];
  let p = start;
  while (p + TAG_PREAMBLE_BYTES <= bytes.length) {
    const offset = p - start;
    const tag = view.getInt32(p, false);
    const name = TAG_NAMES.get(tag) ?? null;
    if (tags.length >= MAX_LISTED_TAGS) {
      tags.push({ tag, name, offset_after_footer: offset, note: `more tags follow; only the first ${MAX_LISTED_TAGS} are listed` });
      break;
    }
    if (name === null || OLD_STYLE_TAGS.has(tag)) {
      tags.push({ tag, name, offset_after_footer: offset, note: 'not parsed further' });
      break;
    }
    const length = Number(view.getBigInt64(p + 4, false));
    const left = bytes.length - p - TAG_PREAMBLE_BYTES;
    if (length < 0 || length > left) {
      tags.push({ tag, name, offset_after_footer: offset, note: `tag length ${length} does not fit in the ${left} bytes left` });
      break;
    }
    const entry: MghTag = { tag, name, length, offset_after_footer: offset };
    if (TEXT_TAGS.has(tag)) {
      let end = p + TAG_PREAMBLE_BYTES + length;
      while (end > p + TAG_PREAMBLE_BYTES && bytes[end - 1] === 0) end--;
      const textEnd = Math.min(end, p + TAG_PREAMBLE_BYTES + MAX_TAG_TEXT_CHARS);
      let text = '';
      for (let i = p + TAG_PREAMBLE_BYTES; i < textEnd; i++) text += String.fromCharCode(bytes[i]!);
      entry.text = text;
    }
    tags.push(entry);
    p += TAG_PREAMBLE_BYTES + length;
  }
  return tags;
}

/** Copies the voxels into a fresh, aligned buffer in host byte order (the file is big-endian). */
function copyVoxels(bytes: Uint8Array, byteLength: number, format: MghVoxelFormat): VoxelArray {
  return format.make(hostOrderCopy(bytes, MGH_DATA_OFFSET, byteLength, format.bytes, false));
}
