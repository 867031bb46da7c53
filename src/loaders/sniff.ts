// Which format a file holds, by content (never by name), and the gzip size guard of each kind of file.
import { LoaderError } from './errors.js';
import { curvDeclaredSize, surfaceDeclaredSize } from './freesurfer.js';
import { mghSizeGuard } from './mgh.js';
import { niftiSizeGuard } from './nifti.js';
import { isJpeg } from './mosaic-image.js';
import { isPng } from './png.js';
import { UNBOUNDED, chosenGuard, headerGuard, type SizeGuard } from './size-guard.js';
import { trkSizeGuard } from './trk.js';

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


export function notAVolume(): LoaderError {
  return new LoaderError('bad-magic', 'Not a volume this viewer reads: expected NIfTI-1 or NIfTI-2 (.nii, .nii.gz) or FreeSurfer MGH (.mgh, .mgz).');
}

export function notATractogram(): LoaderError {
  return new LoaderError(
    'bad-magic',
    'Not a tractogram this viewer reads: expected TrackVis .trk (starts with "TRACK"), MRtrix .tck (starts with "mrtrix tracks") ' +
      'or TRX .trx (a zip archive).',
  );
}

/** Bytes the sniffers need to tell the formats apart. */
const SNIFF_BYTES = { volume: 4, tractogram: 13 } as const;

/**
 * Bounds a gzip stream that should hold a volume by its header (NIfTI, MGH); a stream that starts
 * like neither is refused (bad-magic) after its first bytes. Mosaic images (PNG, JPEG) pass unbounded.
 */
export function volumeSizeGuard(): SizeGuard {
  return chosenGuard(SNIFF_BYTES.volume, (head) => {
    const format = sniffVolumeFormat(head);
    if (format === 'nifti') return niftiSizeGuard();
    if (format === 'mgh') return mghSizeGuard();
    if (isPng(head) || isJpeg(head)) return UNBOUNDED;
    throw notAVolume();
  });
}

/**
 * Bounds a gzip stream that should hold a tractogram: TRK by its records; TCK (its count gives no
 * length) and TRX (a zip, indexed at its end) are bounded only by the cap. Anything else is refused
 * (bad-magic) after its first bytes.
 */
export function tractogramSizeGuard(): SizeGuard {
  return chosenGuard(SNIFF_BYTES.tractogram, (head) => {
    const format = sniffTractogramFormat(head);
    if (format === 'trk') return trkSizeGuard();
    if (format) return UNBOUNDED;
    throw notATractogram();
  });
}

/** The size guards of the element's layers, by the kind of file the layer reads. */
export const SIZE_GUARDS = {
  volume: volumeSizeGuard,
  tracts: tractogramSizeGuard,
  surfaces: () => headerGuard(surfaceDeclaredSize),
  overlays: () => headerGuard(curvDeclaredSize),
  network: () => UNBOUNDED,
  // Regions' label volumes.
  regions: volumeSizeGuard,
} as const;
