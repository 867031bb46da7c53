import { mat3, mat4 } from 'gl-matrix';
import type { FreeSurferVolumeInfo } from '../loaders/types.js';
import { fromRowMajor } from './camera.js';

/** Smallest |determinant| of a layer transform's 3x3 part: below it the transform flattens the layer (mm³ per mm³). */
export const MIN_TRANSFORM_DETERMINANT = 1e-9;

/**
 * A layer transform attribute (`volume-transform`, `tracts-transform`, …): 16 numbers, row-major,
 * RAS+ mm -> RAS+ mm, spaces or commas between them. Null when empty; throws on anything else (a
 * typo, or a singular matrix that would flatten the layer) so it is reported instead of silently used.
 */
export function parseTransform(text: string | null | undefined): mat4 | null {
  if (!text || !text.trim()) return null;
  const values = text.trim().split(/[\s,]+/).map(Number);
  if (values.length !== 16 || !values.every(Number.isFinite)) {
    throw new RangeError(`a layer transform needs 16 finite numbers (row-major 4x4), got "${text.slice(0, 80)}"`);
  }
  const matrix = fromRowMajor(values);
  const linear = mat3.fromMat4(mat3.create(), matrix);
  const last = values.slice(12);
  if (!(Math.abs(mat3.determinant(linear)) >= MIN_TRANSFORM_DETERMINANT) || last.some((v, i) => v !== (i === 3 ? 1 : 0))) {
    throw new RangeError(
      `the layer transform "${text.slice(0, 80)}" is not an invertible affine (its 3x3 part is singular, or its last row is not 0 0 0 1)`,
    );
  }
  return matrix;
}

/** `transform` · `affine` as 16 row-major numbers (a volume's voxel -> world with its layer transform). */
export function composeAffine(transform: mat4 | null, affineRowMajor: number[]): number[] {
  if (!transform) return affineRowMajor;
  const m = mat4.multiply(mat4.create(), transform, fromRowMajor(affineRowMajor));
  const out: number[] = [];
  for (let row = 0; row < 4; row++) for (let col = 0; col < 4; col++) out.push(m[col * 4 + row]!);
  return out;
}

/**
 * A FreeSurfer surface's mm are tkr-RAS; the scanner RAS of the same point is tkr-RAS + c_ras
 * (for the conformed volumes FreeSurfer works in). With the footer's c_ras the surface lands in the
 * scanner space of its T1; `transform` follows that step.
 */
export function surfaceTransform(transform: mat4 | null, volumeInfo: FreeSurferVolumeInfo | null): mat4 | undefined {
  const cras = volumeInfo?.cras;
  if (!cras || !cras.every(Number.isFinite) || (cras[0] === 0 && cras[1] === 0 && cras[2] === 0)) return transform ?? undefined;
  const shift = mat4.fromTranslation(mat4.create(), [cras[0]!, cras[1]!, cras[2]!]);
  return transform ? mat4.multiply(mat4.create(), transform, shift) : shift;
}
