import { LoaderError, checkSize, formatBytes, type LoaderOptions } from './errors.js';
import { asBytes, gunzipIfNeeded } from './gzip.js';
import { chooseNiftiAffine, niftiZooms } from './nifti-affine.js';
import { NIFTI1_HEADER_BYTES, NIFTI2_HEADER_BYTES, readNiftiHeader, type NiftiHeader } from './nifti-header.js';
import { headerGuard, type DeclaredSize, type SizeGuard } from './size-guard.js';
import { hostOrderCopy } from './byte-order.js';
import type { VoxelArray, VoxelType, Volume } from './types.js';

/** Largest voxel payload ever accepted, whatever maxBytes says (2^31 bytes: one ArrayBuffer everywhere). */
const HARD_MAX_VOXEL_BYTES = 2 ** 31;
/** NIfTI allows 1..7 data axes (dim[0]). */
const MAX_NIFTI_AXES = 7;
/** First byte a single-file image may put voxels at: header plus the 4-byte extension flag. */
const MIN_SINGLE_VOX_OFFSET = { nifti1: 352, nifti2: 544 } as const;
/** The FreeSurfer ico7 surface hack: dims (27307, 1, 6) mean 163842 vertices. */
const FREESURFER_ICO7_DIMS = [27307, 1, 6] as const;
const FREESURFER_ICO7_VERTICES = 163842;

interface VoxelFormat {
  type: VoxelType;
  /** Bytes per voxel. */
  bytes: number;
  /** Bytes of each word whose order the file's endianness decides (1 for RGB bytes, which are never swapped). */
  wordBytes: number;
  /** Values per voxel (3 for RGB24). */
  components: number;
  make: (buffer: ArrayBuffer) => VoxelArray;
}

/** NIfTI datatype codes this loader reads. */
const SUPPORTED_DATATYPES: ReadonlyMap<number, VoxelFormat> = new Map<number, VoxelFormat>([
  [2, { type: 'uint8', bytes: 1, wordBytes: 1, components: 1, make: (b) => new Uint8Array(b) }],
  [256, { type: 'int8', bytes: 1, wordBytes: 1, components: 1, make: (b) => new Int8Array(b) }],
  [4, { type: 'int16', bytes: 2, wordBytes: 2, components: 1, make: (b) => new Int16Array(b) }],
  [512, { type: 'uint16', bytes: 2, wordBytes: 2, components: 1, make: (b) => new Uint16Array(b) }],
  [8, { type: 'int32', bytes: 4, wordBytes: 4, components: 1, make: (b) => new Int32Array(b) }],
  [768, { type: 'uint32', bytes: 4, wordBytes: 4, components: 1, make: (b) => new Uint32Array(b) }],
  [16, { type: 'float32', bytes: 4, wordBytes: 4, components: 1, make: (b) => new Float32Array(b) }],
  [64, { type: 'float64', bytes: 8, wordBytes: 8, components: 1, make: (b) => new Float64Array(b) }],
  // NIfTI-1: "RGB24 ... 3 bytes per voxel", R, G, B interleaved: bytes, so never byte-swapped.
  [128, { type: 'rgb24', bytes: 3, wordBytes: 1, components: 3, make: (b) => new Uint8Array(b) }],
]);

/** NIfTI datatype codes that exist but that a scalar volume renderer cannot show as is. */
const UNSUPPORTED_DATATYPES: ReadonlyMap<number, string> = new Map([
  [0, 'unknown (datatype 0)'],
  [1, 'binary (1 bit per voxel)'],
  [32, 'complex64'],
  [255, 'DT_ALL'],
  [1024, 'int64'],
  [1280, 'uint64'],
  [1536, 'float128'],
  [1792, 'complex128'],
  [2048, 'complex256'],
  [2304, 'RGBA32 (colour)'],
]);

/** Typed arrays use the platform's byte order; every current platform is little-endian, but checking costs nothing. */

/** Parses a NIfTI-1 or NIfTI-2 single-file image (raw or gzip) into a Volume, with the affine and scaling nibabel would use. */
export function parseNifti(bytes: ArrayBuffer | ArrayBufferView, options?: LoaderOptions): Volume {
  const input = asBytes(bytes);
  const file = gunzipIfNeeded(input, options, 'the NIfTI file', niftiSizeGuard());
  const header = readNiftiHeader(file);
  const format = voxelFormat(header);
  const shape = dataShape(header);
  const voxelCount = shape.reduce((product, n) => product * n, 1);
  const dataBytes = voxelCount * format.bytes;
  const what = `NIfTI volume of ${shape.join('×')} ${format.type} voxels`;
  if (!(dataBytes <= HARD_MAX_VOXEL_BYTES)) {
    throw new LoaderError(
      'too-large',
      `The ${what} needs ${formatBytes(dataBytes)}, more than the ${formatBytes(HARD_MAX_VOXEL_BYTES)} one volume can hold in this viewer; ` +
        'check dim[] in the header, or crop or downsample the image.',
    );
  }
  checkSize(dataBytes, options, `The ${what}`);
  const offset = dataOffset(header, file.length, dataBytes);
  const available = file.length - offset;
  if (available < dataBytes) {
    throw new LoaderError(
      'truncated',
      `The NIfTI header says ${shape.join('×')} ${format.type} voxels (${formatBytes(dataBytes)}) but the file holds only ` +
        `${formatBytes(available)} after the header: the file is truncated ` +
        `(${dataBytes} bytes expected from byte ${offset}, ${available} found, ${dataBytes - available} missing).`,
    );
  }
  // Header-only checks that can still fail go before the one large allocation.
  // Colours are not scaled (nibabel cannot apply scl_slope to RGB either): slope 1, inter 0.
  const { slope, inter } = format.components === 1 ? scaling(header) : { slope: 1, inter: 0 };
  const chosen = chooseNiftiAffine(header, shape);
  const data = copyVoxels(file, offset, dataBytes, format, header.endianness);
  const volume: Volume = {
    dims: shape,
    voxelSize: niftiZooms(header, shape.length),
    datatype: format.type,
    data,
    slope,
    inter,
    affine: chosen.affine,
    header: {
      ...header,
      affineSource: chosen.source,
      qformAffine: chosen.qform,
      sformAffine: chosen.sform,
      dataOffset: offset,
    },
  };
  if (format.components !== 1) volume.components = format.components;
  return volume;
}

/**
 * What a NIfTI header declares of its file's length (vox_offset + the voxels), from the first bytes
 * of the file, for the gzip guard; throws what parseNifti would throw for a header that cannot be valid.
 */
export function niftiDeclaredSize(head: Uint8Array): DeclaredSize {
  const view = new DataView(head.buffer, head.byteOffset, head.byteLength);
  const sizes: number[] = [NIFTI1_HEADER_BYTES, NIFTI2_HEADER_BYTES];
  const size = [view.getInt32(0, true), view.getInt32(0, false)].find((n) => sizes.includes(n));
  if (size !== undefined && head.length < size) return { need: size };
  const header = readNiftiHeader(head);
  const format = voxelFormat(header);
  const shape = dataShape(header);
  const dataBytes = shape.reduce((product, n) => product * n, 1) * format.bytes;
  const offset = Number.isFinite(header.vox_offset) ? Math.max(Math.trunc(header.vox_offset), header.sizeof_hdr) : header.sizeof_hdr;
  return { bytes: offset + dataBytes, what: `the NIfTI header: ${shape.join('×')} ${format.type} voxels from byte ${offset}` };
}

/** Bounds a gzip-compressed NIfTI file by its header (see size-guard.ts). */
export function niftiSizeGuard(): SizeGuard {
  return headerGuard(niftiDeclaredSize);
}

function voxelFormat(header: NiftiHeader): VoxelFormat {
  const code = header.datatype;
  const format = SUPPORTED_DATATYPES.get(code);
  if (!format) {
    const name = UNSUPPORTED_DATATYPES.get(code);
    if (name !== undefined) {
      throw new LoaderError(
        'unsupported',
        `NIfTI datatype ${code} = ${name} is not supported; this viewer reads scalar uint8, int8, int16, uint16, int32, uint32, float32 ` +
          'and float64 volumes, and RGB24 colour volumes. Convert the image to one of these (e.g. float32) first.',
      );
    }
    throw new LoaderError('corrupt', `NIfTI datatype code ${code} is not defined by the NIfTI standard: the header is damaged.`);
  }
  if (header.bitpix !== format.bytes * 8) {
    throw new LoaderError(
      'corrupt',
      `The NIfTI header is inconsistent: datatype ${code} (${format.type}) has ${format.bytes * 8} bits per voxel but bitpix says ${header.bitpix}.`,
    );
  }
  return format;
}

/** nibabel's data shape: dim[1..dim[0]], with the FreeSurfer NIfTI-1 surface hacks, validated. */
function dataShape(header: NiftiHeader): number[] {
  const ndim = header.dim[0]!;
  if (!Number.isInteger(ndim) || ndim < 1 || ndim > MAX_NIFTI_AXES) {
    throw new LoaderError(
      'corrupt',
      `The NIfTI header's dim[0] (number of axes) is ${ndim}; it must be 1 to ${MAX_NIFTI_AXES}. The header is damaged` +
        (header.endianness === 'big' ? ' (or was written with the wrong byte order).' : '.'),
    );
  }
  const shape = header.dim.slice(1, 1 + ndim);
  if (header.format === 'nifti1' && ndim >= 3) {
    if (shape[0] === -1 && shape[1] === 1 && shape[2] === 1) {
      // FreeSurfer stores vectors longer than int16 allows as dim (-1, 1, 1) with the length in glmin.
      shape[0] = header.glmin ?? 0;
    } else if (FREESURFER_ICO7_DIMS.every((n, axis) => shape[axis] === n)) {
      shape.splice(0, 3, FREESURFER_ICO7_VERTICES, 1, 1);
    }
  }
  shape.forEach((n, axis) => {
    if (Number.isSafeInteger(n) && n >= 1) return;
    if (Number.isInteger(n) && n > Number.MAX_SAFE_INTEGER) {
      throw new LoaderError('too-large', `The NIfTI header's dim[${axis + 1}] is about ${n}, far more voxels than any volume this viewer can hold.`);
    }
    throw new LoaderError(
      'corrupt',
      `The NIfTI header's dim[${axis + 1}] is ${n}; every used axis (dim[1..${ndim}] = ${header.dim.slice(1, 1 + ndim).join(', ')}) must be at least 1. The header is damaged.`,
    );
  });
  return shape;
}

/** Byte where the voxels start, checked against the format's minimum and the file's length. */
function dataOffset(header: NiftiHeader, fileBytes: number, dataBytes: number): number {
  const raw = header.vox_offset;
  const minimum = MIN_SINGLE_VOX_OFFSET[header.format];
  if (header.isPair) {
    // A pair header keeps its voxels in a separate .img file; only a header+data concatenation is readable here.
    const start = Math.trunc(raw);
    if (Number.isFinite(raw) && start >= header.sizeof_hdr && start + dataBytes <= fileBytes) return start;
    throw new LoaderError(
      'unsupported',
      `This is the header of a NIfTI .hdr/.img pair (magic "${header.magic}"): the voxels are in the separate .img file, ` +
        `which this viewer does not read (this buffer has ${fileBytes} bytes, no room for the ${dataBytes} bytes of voxels after the header). Convert the pair to a single .nii or .nii.gz file (e.g. with nibabel or fslchfiletype).`,
    );
  }
  if (!Number.isFinite(raw) || raw < minimum) {
    throw new LoaderError(
      'corrupt',
      `The NIfTI header's vox_offset is ${raw}, but in a single-file image the voxels start at byte ${minimum} or later. The header is damaged.`,
    );
  }
  // nibabel truncates a fractional NIfTI-1 vox_offset.
  const offset = Math.trunc(raw);
  if (offset > fileBytes) {
    throw new LoaderError(
      'truncated',
      `The NIfTI header says the voxels start at byte ${offset}, but the file has only ${fileBytes} bytes: the file is truncated.`,
    );
  }
  return offset;
}

/** Copies the voxels into a fresh, aligned buffer in host byte order. */
function copyVoxels(file: Uint8Array, offset: number, byteLength: number, format: VoxelFormat, endianness: 'little' | 'big'): VoxelArray {
  return format.make(hostOrderCopy(file, offset, byteLength, format.wordBytes, endianness === 'little'));
}

/** nibabel's effective scaling: scl_slope 0 or non-finite means none (1, 0); a valid slope needs a finite intercept. */
function scaling(header: NiftiHeader): { slope: number; inter: number } {
  const slope = header.scl_slope;
  const inter = header.scl_inter;
  if (slope === 0 || !Number.isFinite(slope)) return { slope: 1, inter: 0 };
  if (!Number.isFinite(inter)) {
    throw new LoaderError(
      'corrupt',
      `The NIfTI header scales voxels by scl_slope ${slope} but its scl_inter is ${inter}, so no value can be computed. Fix scl_inter (usually 0).`,
    );
  }
  return { slope, inter };
}
