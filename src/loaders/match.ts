/**
 * Checks that per-point values (a .tsf) and per-streamline values (a weights file) belong to a
 * tractogram: the same number of streamlines, and for per-point values the same number of points
 * in every streamline. A failure is a LoaderError 'mismatch' that names the first difference.
 */
import { LoaderError } from './errors.js';
import type { TrackScalars, Tractogram } from './types.js';

function fail(message: string): never {
  throw new LoaderError('mismatch', message);
}

/**
 * Throws 'mismatch' unless `tsf` has one value per point of every streamline of `tractogram`;
 * when both headers carry an MRtrix "timestamp", they must also be equal (as MRtrix requires).
 */
export function checkPerPointCount(tsf: TrackScalars, tractogram: Tractogram): void {
  const stamp = tsf.header.timestamp;
  const tckStamp = tractogram.header.timestamp;
  if (typeof stamp === 'string' && typeof tckStamp === 'string' && stamp !== tckStamp) {
    fail(
      `The track scalar file's timestamp (${stamp}) differs from the tractogram's (${tckStamp}): ` +
        'the values were computed for another .tck file.',
    );
  }
  const n = tsf.offsets.length - 1;
  const m = tractogram.offsets.length - 1;
  if (n !== m) {
    fail(`The track scalar file has values for ${n} streamlines but the tractogram has ${m}: they do not belong together.`);
  }
  for (let s = 0; s < n; s++) {
    const values = tsf.offsets[s + 1]! - tsf.offsets[s]!;
    const points = tractogram.offsets[s + 1]! - tractogram.offsets[s]!;
    if (values !== points) {
      fail(
        `Streamline ${s} has ${points} points but the track scalar file gives it ${values} values: ` +
          'they do not belong together (was the .tsf made from this .tck, before any resampling?).',
      );
    }
  }
  if (tsf.values.length !== tractogram.points.length / 3) {
    fail(`The track scalar file holds ${tsf.values.length} values for ${tractogram.points.length / 3} points.`);
  }
}

/** Throws 'mismatch' unless there is exactly one weight per streamline of `tractogram`. */
export function checkPerStreamlineCount(weights: ArrayLike<number>, tractogram: Tractogram): void {
  const m = tractogram.offsets.length - 1;
  if (weights.length !== m) {
    fail(
      `The weights file has ${weights.length} values but the tractogram has ${m} streamlines: ` +
        'one weight per streamline is needed (was it written for this tractogram, before any selection?).',
    );
  }
}
