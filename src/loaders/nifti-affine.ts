import { LoaderError } from './errors.js';
import type { NiftiHeader } from './nifti-header.js';

/**
 * |w²| below this counts as w = 0 when completing the qform quaternion (nibabel's
 * quaternion_threshold: 3 float32 epsilons for NIfTI-1, 3 float64 epsilons for NIfTI-2).
 */
const QUATERNION_W2_THRESHOLD_NIFTI1 = 3 * 2 ** -23;
const QUATERNION_W2_THRESHOLD_NIFTI2 = 3 * Number.EPSILON;
/** A quaternion whose squared norm is below this gives the identity rotation (nibabel's quat2mat). */
const QUATERNION_NORM_MIN = Number.EPSILON;
/** xform codes nibabel recognises (unknown, scanner, aligned, talairach, mni, template); others are read as 0. */
const MAX_XFORM_CODE = 5;

/** Which header transform the affine came from. */
export type AffineSource = 'sform' | 'qform' | 'fallback';

/** A 4×4 matrix, row-major, 16 numbers. */
export type Matrix4 = number[];

/** The voxel → RAS+ mm matrix nibabel's img.affine gives for this header, and where it came from. */
export interface ChosenAffine {
  affine: Matrix4;
  source: AffineSource;
  /** The qform matrix when qform_code is valid and > 0, else null. */
  qform: Matrix4 | null;
  /** The sform matrix when sform_code is valid and > 0, else null. */
  sform: Matrix4 | null;
}

/** The xform code as nibabel uses it after its header check: codes it does not know become 0. */
export function effectiveXformCode(code: number): number {
  return Number.isInteger(code) && code >= 0 && code <= MAX_XFORM_CODE ? code : 0;
}

/**
 * pixdim[1..3] as nibabel uses them after its header check (0 → 1, negative → absolute value);
 * pixdim[0] and the further entries are untouched.
 */
export function fixedPixdim(pixdim: readonly number[]): number[] {
  return pixdim.map((value, n) => {
    if (n < 1 || n > 3) return value;
    if (value === 0) return 1;
    return Math.abs(value);
  });
}

/** nibabel's zooms: the fixed pixdim[1..ndim]. */
export function niftiZooms(header: NiftiHeader, ndim: number): number[] {
  return fixedPixdim(header.pixdim).slice(1, 1 + ndim);
}

/** Picks the affine exactly as nibabel's get_best_affine: sform if its code > 0, else qform if > 0, else the centred fallback. */
export function chooseNiftiAffine(header: NiftiHeader, shape: readonly number[]): ChosenAffine {
  const sformCode = effectiveXformCode(header.sform_code);
  const qformCode = effectiveXformCode(header.qform_code);
  const sform = sformCode > 0 ? sformAffine(header) : null;
  if (sform) {
    // nibabel never evaluates the qform when the sform wins, so a broken quaternion must not fail the file.
    let qform: Matrix4 | null = null;
    if (qformCode > 0) {
      try {
        qform = qformAffine(header);
      } catch {
        qform = null;
      }
    }
    return { affine: sform, source: 'sform', qform, sform };
  }
  const qform = qformCode > 0 ? qformAffine(header) : null;
  if (qform) return { affine: qform, source: 'qform', qform, sform };
  return { affine: fallbackAffine(shape, niftiZooms(header, shape.length)), source: 'fallback', qform, sform };
}

/** The sform rows srow_x/y/z plus [0, 0, 0, 1]. */
export function sformAffine(header: NiftiHeader): Matrix4 {
  return [...header.srow_x, ...header.srow_y, ...header.srow_z, 0, 0, 0, 1];
}

/**
 * The qform matrix R·diag(pixdim[1], pixdim[2], qfac·pixdim[3]) + qoffset, with nibabel's rules:
 * w completed as the non-negative root (0 when |w²| is below the threshold), R normalised by the
 * quaternion's norm, qfac = pixdim[0] when it is exactly -1, otherwise 1.
 */
export function qformAffine(header: NiftiHeader): Matrix4 {
  const b = header.quatern_b;
  const c = header.quatern_c;
  const d = header.quatern_d;
  const threshold = header.format === 'nifti1' ? QUATERNION_W2_THRESHOLD_NIFTI1 : QUATERNION_W2_THRESHOLD_NIFTI2;
  const w2 = 1 - (b * b + c * c + d * d);
  let a: number;
  if (Math.abs(w2) < threshold) a = 0;
  else if (w2 < 0 || !Number.isFinite(w2)) {
    throw new LoaderError(
      'corrupt',
      `The qform quaternion (b, c, d) = (${b}, ${c}, ${d}) is longer than 1, so it is no rotation ` +
        '(nibabel refuses it too); fix quatern_b/c/d or set qform_code to 0.',
    );
  } else a = Math.sqrt(w2);
  const rotation = quaternionToMatrix(a, b, c, d);
  const pixdim = fixedPixdim(header.pixdim);
  const qfac = pixdim[0] === -1 ? -1 : 1;
  const scale = [pixdim[1]!, pixdim[2]!, pixdim[3]! * qfac];
  const offset = [header.qoffset_x, header.qoffset_y, header.qoffset_z];
  const out: Matrix4 = [];
  for (let row = 0; row < 3; row++) {
    for (let col = 0; col < 3; col++) out.push(rotation[row * 3 + col]! * scale[col]!);
    out.push(offset[row]!);
  }
  out.push(0, 0, 0, 1);
  return out;
}

/** Rotation matrix (row-major 3×3) of quaternion (w, x, y, z); allows non-unit quaternions. */
function quaternionToMatrix(w: number, x: number, y: number, z: number): number[] {
  const norm = w * w + x * x + y * y + z * z;
  if (norm < QUATERNION_NORM_MIN) return [1, 0, 0, 0, 1, 0, 0, 0, 1];
  const s = 2 / norm;
  const X = x * s;
  const Y = y * s;
  const Z = z * s;
  const wX = w * X, wY = w * Y, wZ = w * Z;
  const xX = x * X, xY = x * Y, xZ = x * Z;
  const yY = y * Y, yZ = y * Z, zZ = z * Z;
  return [
    1 - (yY + zZ), xY - wZ, xZ + wY,
    xY + wZ, 1 - (xX + zZ), yZ - wX,
    xZ - wY, yZ + wX, 1 - (xX + yY),
  ];
}

/**
 * nibabel's get_base_affine: diag(-zoom_x, zoom_y, zoom_z) with the volume centre at the origin
 * (shape and zooms padded with 1 to three axes). It differs from the standard's "method 1".
 */
export function fallbackAffine(shape: readonly number[], zooms: readonly number[]): Matrix4 {
  const size = [0, 1, 2].map((n) => shape[n] ?? 1);
  const step = [0, 1, 2].map((n) => zooms[n] ?? 1);
  step[0] = -step[0]!;
  const out: Matrix4 = [];
  for (let row = 0; row < 3; row++) {
    for (let col = 0; col < 3; col++) out.push(row === col ? step[row]! : 0);
    out.push(-((size[row]! - 1) / 2) * step[row]!);
  }
  out.push(0, 0, 0, 1);
  return out;
}
