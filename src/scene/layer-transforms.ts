import { mat4 } from 'gl-matrix';
import type { FreeSurferVolumeInfo } from '../loaders/types.js';
import { fromRowMajor } from './camera.js';

/**
 * A layer transform attribute (`volume-transform`, `tracts-transform`, …): 16 numbers, row-major,
 * RAS+ mm -> RAS+ mm, spaces or commas between them. Null when empty; throws on anything else so a
 * typo is reported instead of silently ignored.
 */
export function parseTransform(text: string | null | undefined): mat4 | null {
  if (!text || !text.trim()) return null;
  const values = text.trim().split(/[\s,]+/).map(Number);
  if (values.length !== 16 || !values.every(Number.isFinite)) {
    throw new RangeError(`a layer transform needs 16 finite numbers (row-major 4x4), got "${text.slice(0, 80)}"`);
  }
  return fromRowMajor(values);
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
