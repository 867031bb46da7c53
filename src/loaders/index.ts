// brain-volume-viewer/loaders: pure parsers on bytes, no DOM, usable in Node >= 20 and in browsers.
import { LoaderError, type LoaderOptions } from './errors.js';
import { asBytes, gunzipIfNeeded } from './gzip.js';
import { parseMgh } from './mgh.js';
import { parseNifti } from './nifti.js';
import { parseTck } from './tck.js';
import { parseTrk } from './trk.js';
import { parseTrx } from './trx.js';
import type { Tractogram, Volume } from './types.js';

export { LoaderError, DEFAULT_MAX_BYTES, type LoaderErrorCode, type LoaderOptions } from './errors.js';
export { isGzip, gunzipIfNeeded } from './gzip.js';
export { parseNifti } from './nifti.js';
export { parseMgh, type MghTag } from './mgh.js';
export { parseTck } from './tck.js';
export { parseTrk } from './trk.js';
export { parseTrx, float16ToFloat32 } from './trx.js';
export { parseTsf } from './tsf.js';
export { parseStreamlineWeights } from './weights.js';
export { checkPerPointCount, checkPerStreamlineCount } from './match.js';
export { parseFreeSurferLut, findLabel, labelColourTexture, MAX_LABEL } from './lut.js';
export { writeTck, type TckWriteOptions } from './write-tck.js';
export { writeTrk, type TrkWriteOptions } from './write-trk.js';
export { writeTrx, float32ToFloat16, type TrxArrayInput, type TrxDtype, type TrxWriteOptions } from './write-trx.js';
export { selectStreamlines } from './select.js';
export { parseFreeSurferSurface, parseFreeSurferCurv } from './freesurfer.js';
export { parseNetworkJson, parsePaperNetwork, MAX_NETWORK_NODES, MAX_NETWORK_EDGES } from './network.js';
export { parseMosaicPng, volumeFromMosaic, type MosaicImageOptions } from './mosaic-image.js';
export { decodePngGrey, isPng, type GreyImage } from './png.js';
export type {
  FreeSurferVolumeInfo,
  LabelColourTable,
  Network,
  NetworkEdge,
  NetworkNode,
  Surface,
  SurfaceHeader,
  TrackScalars,
  Tractogram,
  TrxArray,
  TrxTractogram,
  Volume,
  VoxelArray,
  VoxelType,
} from './types.js';

/** Volume formats the sniffer recognises. */
export type VolumeFormat = 'nifti' | 'mgh';
/** Tractography formats the sniffer recognises. */
export type TractogramFormat = 'trk' | 'tck' | 'trx';

const NIFTI1_HEADER_BYTES = 348;
const NIFTI2_HEADER_BYTES = 540;
/** An MGH file starts with the big-endian int32 version 1. */
const MGH_VERSION = 1;
/** Bytes up to the end of the MGH type field, needed for the plausibility check. */
const MGH_SNIFF_BYTES = 24;
/** Largest MGH type code FreeSurfer defines (MRI_USHRT = 10). */
const MGH_MAX_TYPE = 10;

/** True if `bytes` look like an MGH header: version 1, four dims >= 1 and a FreeSurfer type code. */
function looksLikeMgh(bytes: Uint8Array): boolean {
  if (bytes.length < 4) return false;
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  if (view.getInt32(0, false) !== MGH_VERSION) return false;
  // Too short to check further: let parseMgh say it is truncated.
  if (bytes.length < MGH_SNIFF_BYTES) return true;
  for (let k = 0; k < 4; k++) if (view.getInt32(4 + 4 * k, false) < 1) return false;
  const type = view.getInt32(20, false);
  return type >= 0 && type <= MGH_MAX_TYPE;
}

/** Which volume format decoded `bytes` hold, by content (never by file name); null if none. */
export function sniffVolumeFormat(bytes: Uint8Array): VolumeFormat | null {
  if (bytes.length < 4) return null;
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  const size = view.getInt32(0, true);
  const swapped = view.getInt32(0, false);
  const niftiSizes = [NIFTI1_HEADER_BYTES, NIFTI2_HEADER_BYTES];
  if (niftiSizes.includes(size) || niftiSizes.includes(swapped)) return 'nifti';
  if (looksLikeMgh(bytes)) return 'mgh';
  return null;
}

/** Which tractography format decoded `bytes` hold, by content; null if none. */
export function sniffTractogramFormat(bytes: Uint8Array): TractogramFormat | null {
  const text = String.fromCharCode(...bytes.subarray(0, 13));
  if (text.startsWith('TRACK')) return 'trk';
  if (text === 'mrtrix tracks') return 'tck';
  // A zip archive (local file header "PK\x03\x04"): TRX is the only zipped tractogram format.
  if (bytes.length >= 4 && bytes[0] === 0x50 && bytes[1] === 0x4b && bytes[2] === 0x03 && bytes[3] === 0x04) return 'trx';
  return null;
}

/** Parses any supported volume (NIfTI or MGH, gzip or not), chosen by content. */
export function parseVolume(input: ArrayBuffer | ArrayBufferView, options?: LoaderOptions): Volume {
  const bytes = gunzipIfNeeded(asBytes(input), options, 'the volume');
  switch (sniffVolumeFormat(bytes)) {
    case 'nifti':
      return parseNifti(bytes, options);
    case 'mgh':
      return parseMgh(bytes, options);
    default:
      throw new LoaderError(
        'bad-magic',
        'Not a volume this viewer reads: expected NIfTI-1 or NIfTI-2 (.nii, .nii.gz) or FreeSurfer MGH (.mgh, .mgz).',
      );
  }
}

/** Parses any supported tractogram (TRK, TCK or TRX; gzip or not), chosen by content. */
export function parseTractogram(input: ArrayBuffer | ArrayBufferView, options?: LoaderOptions): Tractogram {
  const bytes = gunzipIfNeeded(asBytes(input), options, 'the tractogram');
  switch (sniffTractogramFormat(bytes)) {
    case 'trk':
      return parseTrk(bytes, options);
    case 'tck':
      return parseTck(bytes, options);
    case 'trx':
      return parseTrx(bytes, options);
    default:
      throw new LoaderError(
        'bad-magic',
        'Not a tractogram this viewer reads: expected TrackVis .trk (starts with "TRACK"), MRtrix .tck (starts with "mrtrix tracks") ' +
          'or TRX .trx (a zip archive).',
      );
  }
}
