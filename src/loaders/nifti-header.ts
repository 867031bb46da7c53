import { LoaderError } from './errors.js';

/** Size of the NIfTI-1 header in bytes (also its `sizeof_hdr` value). */
export const NIFTI1_HEADER_BYTES = 348;
/** Size of the NIfTI-2 header in bytes (also its `sizeof_hdr` value). */
export const NIFTI2_HEADER_BYTES = 540;
/** Bytes of the extension flag that follows the header in a single-file image. */
const EXTENSION_FLAG_BYTES = 4;
/** Each extension starts with esize and ecode, two int32 (8 bytes). */
const EXTENSION_PREAMBLE_BYTES = 8;
/** Bytes needed to read `sizeof_hdr`, the field that tells the version and byte order. */
const SIZEOF_HDR_BYTES = 4;
/** Byte offset of the 4-byte magic in a NIfTI-1 header. */
const NIFTI1_MAGIC_OFFSET = 344;
/** Byte offset of the 4-byte magic in a NIfTI-2 header (followed by the 4 EOL-check bytes). */
const NIFTI2_MAGIC_OFFSET = 4;
/** NIfTI-2 EOL check bytes \r \n \x1a \n, which a text-mode transfer would alter. */
const NIFTI2_EOL_CHECK = [13, 10, 26, 10] as const;

/** One header extension as found between the header and the voxel data. */
export interface NiftiExtension {
  code: number;
  /** esize: bytes on disk including the 8-byte preamble. */
  size: number;
}

/** The NIfTI-1 / NIfTI-2 header fields as stored on disk (NaN stays NaN), in file-independent form. */
export interface NiftiHeader {
  format: 'nifti1' | 'nifti2';
  endianness: 'little' | 'big';
  sizeof_hdr: number;
  /** 'n+1', 'ni1', 'n+2' or 'ni2' (trailing NULs removed). */
  magic: string;
  /** True for the header half of a .hdr/.img pair ('ni1' / 'ni2'). */
  isPair: boolean;
  /** NIfTI-2 only: the 4 EOL-check bytes after the magic. */
  eol_check?: number[];
  dim_info: number;
  /** dim[0..7]; NIfTI-2 int64 values are converted with Number() and range-checked where used. */
  dim: number[];
  intent_p1: number;
  intent_p2: number;
  intent_p3: number;
  intent_code: number;
  intent_name: string;
  datatype: number;
  bitpix: number;
  slice_start: number;
  slice_end: number;
  slice_code: number;
  slice_duration: number;
  toffset: number;
  pixdim: number[];
  /** Float in NIfTI-1, int64 (as Number) in NIfTI-2. */
  vox_offset: number;
  scl_slope: number;
  scl_inter: number;
  xyzt_units: number;
  cal_max: number;
  cal_min: number;
  /** NIfTI-1 only (the FreeSurfer long-vector hack keeps the true length here). */
  glmax?: number;
  glmin?: number;
  descrip: string;
  aux_file: string;
  qform_code: number;
  sform_code: number;
  quatern_b: number;
  quatern_c: number;
  quatern_d: number;
  qoffset_x: number;
  qoffset_y: number;
  qoffset_z: number;
  srow_x: number[];
  srow_y: number[];
  srow_z: number[];
  extensions: NiftiExtension[];
}

/**
 * Reads the NIfTI-1 or NIfTI-2 header at the start of `bytes` (version and byte order from
 * `sizeof_hdr`). Throws `truncated` or `bad-magic`; does no semantic validation of the values.
 */
export function readNiftiHeader(bytes: Uint8Array): NiftiHeader {
  if (bytes.length < SIZEOF_HDR_BYTES) {
    throw new LoaderError(
      'truncated',
      bytes.length === 0
        ? 'The file is empty: there is no NIfTI header to read.'
        : `The file is only ${bytes.length} byte${bytes.length === 1 ? '' : 's'} long, too short for a NIfTI header (at least ${NIFTI1_HEADER_BYTES} bytes): the file is truncated.`,
    );
  }
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  const little = view.getInt32(0, true);
  const big = view.getInt32(0, false);
  let size: number;
  let littleEndian: boolean;
  if (little === NIFTI1_HEADER_BYTES || little === NIFTI2_HEADER_BYTES) {
    size = little;
    littleEndian = true;
  } else if (big === NIFTI1_HEADER_BYTES || big === NIFTI2_HEADER_BYTES) {
    size = big;
    littleEndian = false;
  } else {
    throw new LoaderError(
      'bad-magic',
      `This is not a NIfTI file: its first 4 bytes (sizeof_hdr) read ${little} little-endian and ${big} big-endian, ` +
        `but a NIfTI-1 header has ${NIFTI1_HEADER_BYTES} and a NIfTI-2 header ${NIFTI2_HEADER_BYTES}.`,
    );
  }
  const version = size === NIFTI1_HEADER_BYTES ? 'NIfTI-1' : 'NIfTI-2';
  if (bytes.length < size) {
    throw new LoaderError(
      'truncated',
      `The file is ${bytes.length} bytes long, shorter than the ${size}-byte ${version} header it starts with: the file is truncated.`,
    );
  }
  const fields = new FieldReader(view, littleEndian);
  const header = size === NIFTI1_HEADER_BYTES ? readNifti1(fields, bytes) : readNifti2(fields, bytes);
  header.extensions = readExtensions(view, littleEndian, size, header);
  return header;
}

/** Typed reads at fixed offsets in the header's byte order. */
class FieldReader {
  constructor(
    private readonly view: DataView,
    private readonly littleEndian: boolean,
  ) {}

  u8(at: number): number {
    return this.view.getUint8(at);
  }
  i16(at: number): number {
    return this.view.getInt16(at, this.littleEndian);
  }
  i32(at: number): number {
    return this.view.getInt32(at, this.littleEndian);
  }
  /** int64 as Number: exact up to 2^53, beyond that the caller's Number.isSafeInteger check fails. */
  i64(at: number): number {
    return Number(this.view.getBigInt64(at, this.littleEndian));
  }
  f32(at: number): number {
    return this.view.getFloat32(at, this.littleEndian);
  }
  f64(at: number): number {
    return this.view.getFloat64(at, this.littleEndian);
  }
  list(at: number, count: number, stride: number, read: (offset: number) => number): number[] {
    const out: number[] = [];
    for (let n = 0; n < count; n++) out.push(read(at + n * stride));
    return out;
  }
  get endianness(): 'little' | 'big' {
    return this.littleEndian ? 'little' : 'big';
  }
}

/** Latin-1 text of a fixed-width char field, cut at the first NUL (C string semantics). */
function text(bytes: Uint8Array, at: number, length: number): string {
  let out = '';
  for (let n = at; n < at + length; n++) {
    const c = bytes[n]!;
    if (c === 0) break;
    out += String.fromCharCode(c);
  }
  return out;
}

function checkMagic(bytes: Uint8Array, at: number, version: 1 | 2): { magic: string; isPair: boolean } {
  const single = `n+${version}`;
  const pair = `ni${version}`;
  const raw = text(bytes, at, 4);
  const terminated = bytes[at + 3] === 0;
  if (terminated && (raw === single || raw === pair)) return { magic: raw, isPair: raw === pair };
  const shown = Array.from(bytes.subarray(at, at + 4), (c) => (c >= 32 && c < 127 ? String.fromCharCode(c) : `\\x${c.toString(16).padStart(2, '0')}`)).join('');
  const hint = version === 1 ? ' (an ANALYZE 7.5 .hdr has the same size but no magic; convert it to NIfTI)' : '';
  throw new LoaderError(
    'bad-magic',
    `This is not a NIfTI-${version} file: its header size fits NIfTI-${version} but the magic at byte ${at} is "${shown}" instead of "${single}" or "${pair}"${hint}.`,
  );
}

function readNifti1(f: FieldReader, bytes: Uint8Array): NiftiHeader {
  const { magic, isPair } = checkMagic(bytes, NIFTI1_MAGIC_OFFSET, 1);
  return {
    format: 'nifti1',
    endianness: f.endianness,
    sizeof_hdr: NIFTI1_HEADER_BYTES,
    magic,
    isPair,
    dim_info: f.u8(39),
    dim: f.list(40, 8, 2, (at) => f.i16(at)),
    intent_p1: f.f32(56),
    intent_p2: f.f32(60),
    intent_p3: f.f32(64),
    intent_code: f.i16(68),
    datatype: f.i16(70),
    bitpix: f.i16(72),
    slice_start: f.i16(74),
    pixdim: f.list(76, 8, 4, (at) => f.f32(at)),
    vox_offset: f.f32(108),
    scl_slope: f.f32(112),
    scl_inter: f.f32(116),
    slice_end: f.i16(120),
    slice_code: f.u8(122),
    xyzt_units: f.u8(123),
    cal_max: f.f32(124),
    cal_min: f.f32(128),
    slice_duration: f.f32(132),
    toffset: f.f32(136),
    glmax: f.i32(140),
    glmin: f.i32(144),
    descrip: text(bytes, 148, 80),
    aux_file: text(bytes, 228, 24),
    qform_code: f.i16(252),
    sform_code: f.i16(254),
    quatern_b: f.f32(256),
    quatern_c: f.f32(260),
    quatern_d: f.f32(264),
    qoffset_x: f.f32(268),
    qoffset_y: f.f32(272),
    qoffset_z: f.f32(276),
    srow_x: f.list(280, 4, 4, (at) => f.f32(at)),
    srow_y: f.list(296, 4, 4, (at) => f.f32(at)),
    srow_z: f.list(312, 4, 4, (at) => f.f32(at)),
    intent_name: text(bytes, 328, 16),
    extensions: [],
  };
}

function readNifti2(f: FieldReader, bytes: Uint8Array): NiftiHeader {
  const { magic, isPair } = checkMagic(bytes, NIFTI2_MAGIC_OFFSET, 2);
  const eolAt = NIFTI2_MAGIC_OFFSET + 4;
  const eol = Array.from(bytes.subarray(eolAt, eolAt + NIFTI2_EOL_CHECK.length));
  // nibabel accepts the EOL bytes intact or all zero; anything else means a text-mode copy mangled the file.
  const eolIntact = eol.every((b, n) => b === NIFTI2_EOL_CHECK[n]) || eol.every((b) => b === 0);
  if (!eolIntact) {
    throw new LoaderError(
      'corrupt',
      `The NIfTI-2 EOL check bytes are [${eol.join(', ')}] instead of [13, 10, 26, 10]: ` +
        'the file was probably copied in text mode (line-ending conversion), which corrupts binary data. Copy it again in binary mode.',
    );
  }
  return {
    format: 'nifti2',
    endianness: f.endianness,
    sizeof_hdr: NIFTI2_HEADER_BYTES,
    magic,
    isPair,
    eol_check: eol,
    datatype: f.i16(12),
    bitpix: f.i16(14),
    dim: f.list(16, 8, 8, (at) => f.i64(at)),
    intent_p1: f.f64(80),
    intent_p2: f.f64(88),
    intent_p3: f.f64(96),
    pixdim: f.list(104, 8, 8, (at) => f.f64(at)),
    vox_offset: f.i64(168),
    scl_slope: f.f64(176),
    scl_inter: f.f64(184),
    cal_max: f.f64(192),
    cal_min: f.f64(200),
    slice_duration: f.f64(208),
    toffset: f.f64(216),
    slice_start: f.i64(224),
    slice_end: f.i64(232),
    descrip: text(bytes, 240, 80),
    aux_file: text(bytes, 320, 24),
    qform_code: f.i32(344),
    sform_code: f.i32(348),
    quatern_b: f.f64(352),
    quatern_c: f.f64(360),
    quatern_d: f.f64(368),
    qoffset_x: f.f64(376),
    qoffset_y: f.f64(384),
    qoffset_z: f.f64(392),
    srow_x: f.list(400, 4, 8, (at) => f.f64(at)),
    srow_y: f.list(432, 4, 8, (at) => f.f64(at)),
    srow_z: f.list(464, 4, 8, (at) => f.f64(at)),
    slice_code: f.i32(496),
    xyzt_units: f.i32(500),
    intent_code: f.i32(504),
    intent_name: text(bytes, 508, 16),
    dim_info: f.u8(524),
    extensions: [],
  };
}

/**
 * Lists the extensions between the header and vox_offset. Informational only, so a malformed
 * chain just ends the list: the voxel data is located by vox_offset, never by the extensions.
 */
function readExtensions(view: DataView, littleEndian: boolean, headerBytes: number, header: NiftiHeader): NiftiExtension[] {
  const flagAt = headerBytes;
  if (header.isPair || view.byteLength < flagAt + EXTENSION_FLAG_BYTES || view.getUint8(flagAt) === 0) return [];
  const end = Math.min(view.byteLength, Number.isFinite(header.vox_offset) ? Math.trunc(header.vox_offset) : 0);
  const out: NiftiExtension[] = [];
  let at = flagAt + EXTENSION_FLAG_BYTES;
  while (at + EXTENSION_PREAMBLE_BYTES <= end) {
    const size = view.getInt32(at, littleEndian);
    if (size < EXTENSION_PREAMBLE_BYTES || at + size > end) break;
    out.push({ code: view.getInt32(at + 4, littleEndian), size });
    at += size;
  }
  return out;
}
