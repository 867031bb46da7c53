/**
 * What the writers and selectStreamlines check about a Tractogram they are handed (they never
 * trust it as a parser's output): offsets start at 0, never decrease and end at the point count;
 * every per-point and per-streamline array has `components` values per row.
 * Impossible structure is 'corrupt'; an array of the wrong length is 'mismatch'.
 */
import { LoaderError } from './errors.js';
import type { Tractogram } from './types.js';

/** A named array with `components` values per row (Tractogram.dataPerPoint / dataPerStreamline, TRX dps / dpv). */
export interface RowArray {
  components: number;
  values: ArrayLike<number>;
}

/** The counts of a checked tractogram. */
export interface TractogramCounts {
  streamlines: number;
  points: number;
}

/** Checks `tractogram`'s points and offsets (and its dataPerPoint / dataPerStreamline); `what` names the caller in messages. */
export function checkTractogramInput(tractogram: Tractogram, what: string): TractogramCounts {
  const { points, offsets } = tractogram;
  if (!(points instanceof Float32Array) || !(offsets instanceof Uint32Array)) {
    throw new LoaderError('corrupt', `${what}: the tractogram's points must be a Float32Array and its offsets a Uint32Array.`);
  }
  if (points.length % 3 !== 0) {
    throw new LoaderError('corrupt', `${what}: the tractogram has ${points.length} point coordinates, not a whole number of x, y, z triplets.`);
  }
  const nPoints = points.length / 3;
  if (offsets.length < 1 || offsets[0] !== 0) {
    throw new LoaderError('corrupt', `${what}: the tractogram's offsets must start with 0 (they have ${offsets.length} entries, the first ${offsets[0]}).`);
  }
  for (let s = 1; s < offsets.length; s++) {
    if (offsets[s]! < offsets[s - 1]!) {
      throw new LoaderError('corrupt', `${what}: offset ${s} (${offsets[s]}) is smaller than offset ${s - 1} (${offsets[s - 1]}); offsets must never decrease.`);
    }
  }
  const last = offsets[offsets.length - 1]!;
  if (last !== nPoints) {
    throw new LoaderError('mismatch', `${what}: the last offset is ${last}, but the tractogram has ${nPoints} points; they must be equal.`);
  }
  const counts = { streamlines: offsets.length - 1, points: nPoints };
  for (const [name, array] of Object.entries(tractogram.dataPerPoint ?? {})) checkRows(array, counts.points, `${what}: per-point array "${name}"`, 'point');
  for (const [name, array] of Object.entries(tractogram.dataPerStreamline ?? {})) checkRows(array, counts.streamlines, `${what}: per-streamline array "${name}"`, 'streamline');
  return counts;
}

/** Throws unless `array` has `components` >= 1 values for each of `rows` rows. */
export function checkRows(array: RowArray, rows: number, what: string, row: string): void {
  const { components, values } = array;
  if (!Number.isSafeInteger(components) || components < 1) {
    throw new LoaderError('corrupt', `${what} has ${components} components per ${row}; it needs a positive whole number.`);
  }
  if (values.length !== rows * components) {
    throw new LoaderError(
      'mismatch',
      `${what} holds ${values.length} values; with ${components} per ${row} and ${rows} ${row}s it needs ${rows * components}.`,
    );
  }
}
