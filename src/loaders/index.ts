// brain-volume-viewer/loaders: pure parsers on bytes, no DOM, usable in Node >= 20 and in browsers.
import { LoaderError, type LoaderOptions } from './errors.js';
import { asBytes, gunzipIfNeeded } from './gzip.js';
import { parseNifti } from './nifti.js';
import { parseTck } from './tck.js';
import { parseTrk } from './trk.js';
import type { Tractogram, Volume } from './types.js';

export { LoaderError, DEFAULT_MAX_BYTES, type LoaderErrorCode, type LoaderOptions } from './errors.js';
export { isGzip, gunzipIfNeeded } from './gzip.js';
export { parseNifti } from './nifti.js';
export { parseTck } from './tck.js';
export { parseTrk } from './trk.js';
export type { Tractogram, Volume, VoxelArray, VoxelType } from './types.js';

/** Volume formats the sniffer recognises. */
export type VolumeFormat = 'nifti';
/** Tractography formats the sniffer recognises. */
export type TractogramFormat = 'trk' | 'tck';

const NIFTI1_HEADER_BYTES = 348;
const NIFTI2_HEADER_BYTES = 540;

/** Which volume format decoded `bytes` hold, by content (never by file name); null if none. */
export function sniffVolumeFormat(bytes: Uint8Array): VolumeFormat | null {
  if (bytes.length < 4) return null;
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  const size = view.getInt32(0, true);
  const swapped = view.getInt32(0, false);
  const niftiSizes = [NIFTI1_HEADER_BYTES, NIFTI2_HEADER_BYTES];
  if (niftiSizes.includes(size) || niftiSizes.includes(swapped)) return 'nifti';
  return null;
}

/** Which tractography format decoded `bytes` hold, by content; null if none. */
export function sniffTractogramFormat(bytes: Uint8Array): TractogramFormat | null {
  const text = String.fromCharCode(...bytes.subarray(0, 13));
  if (text.startsWith('TRACK')) return 'trk';
  if (text === 'mrtrix tracks') return 'tck';
  return null;
}

/** Parses any supported volume (gzip or not), chosen by content. */
export function parseVolume(input: ArrayBuffer | ArrayBufferView, options?: LoaderOptions): Volume {
  const bytes = gunzipIfNeeded(asBytes(input), options, 'the volume');
  switch (sniffVolumeFormat(bytes)) {
    case 'nifti':
      return parseNifti(bytes, options);
    default:
      throw new LoaderError('bad-magic', 'Not a volume this viewer reads: expected NIfTI-1 or NIfTI-2 (.nii, .nii.gz).');
  }
}

/** Parses any supported tractogram (gzip or not), chosen by content. */
export function parseTractogram(input: ArrayBuffer | ArrayBufferView, options?: LoaderOptions): Tractogram {
  const bytes = gunzipIfNeeded(asBytes(input), options, 'the tractogram');
  switch (sniffTractogramFormat(bytes)) {
    case 'trk':
      return parseTrk(bytes, options);
    case 'tck':
      return parseTck(bytes, options);
    default:
      throw new LoaderError(
        'bad-magic',
        'Not a tractogram this viewer reads: expected TrackVis .trk (starts with "TRACK") or MRtrix .tck (starts with "mrtrix tracks").',
      );
  }
}
