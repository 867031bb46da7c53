// brain-volume-viewer/loaders: pure parsers on bytes, no DOM, usable in Node >= 20 and in browsers.
import type { LoaderOptions } from './errors.js';
import { asBytes, gunzipIfNeeded } from './gzip.js';
import { notATractogram, notAVolume, sniffTractogramFormat, sniffVolumeFormat, tractogramSizeGuard, volumeSizeGuard } from './sniff.js';
import { parseMgh } from './mgh.js';
import { parseNifti } from './nifti.js';
import { parseTck } from './tck.js';
import { parseTrk } from './trk.js';
import { parseTrx } from './trx.js';
import type { Tractogram, Volume } from './types.js';

export { LoaderError, DEFAULT_MAX_BYTES, type LoaderErrorCode, type LoaderOptions } from './errors.js';
export { isGzip, gunzipIfNeeded } from './gzip.js';
export { sniffTractogramFormat, sniffVolumeFormat, type TractogramFormat, type VolumeFormat } from './sniff.js';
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

/** Parses any supported volume (NIfTI or MGH, gzip or not), chosen by content. */
export function parseVolume(input: ArrayBuffer | ArrayBufferView, options?: LoaderOptions): Volume {
  const bytes = gunzipIfNeeded(asBytes(input), options, 'the volume', volumeSizeGuard());
  switch (sniffVolumeFormat(bytes)) {
    case 'nifti':
      return parseNifti(bytes, options);
    case 'mgh':
      return parseMgh(bytes, options);
    default:
      throw notAVolume();
  }
}

/** Parses any supported tractogram (TRK, TCK or TRX; gzip or not), chosen by content. */
export function parseTractogram(input: ArrayBuffer | ArrayBufferView, options?: LoaderOptions): Tractogram {
  const bytes = gunzipIfNeeded(asBytes(input), options, 'the tractogram', tractogramSizeGuard());
  switch (sniffTractogramFormat(bytes)) {
    case 'trk':
      return parseTrk(bytes, options);
    case 'tck':
      return parseTck(bytes, options);
    case 'trx':
      return parseTrx(bytes, options);
    default:
      throw notATractogram();
  }
}

