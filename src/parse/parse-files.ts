// What the parse worker does with the bytes of a file, and what the page does itself when no worker
// can start: inflate (bounded by the file's header, see src/loaders/size-guard.ts), parse, and for
// tracts pack them for the GPU. No DOM: it runs in a worker.
import { LoaderError } from '../loaders/errors.js';
import { parseTractogram, parseVolume } from '../loaders/index.js';
import { isJpeg, volumeFromMosaic } from '../loaders/mosaic-image.js';
import { decodePngGrey, isPng } from '../loaders/png.js';
import { SIZE_GUARDS } from '../loaders/sniff.js';
import type { Volume } from '../loaders/types.js';
import { decompressIfGzip } from '../net/decompress.js';
import { packTracts } from '../tracts/tract-style.js';
import type { TractPacking } from '../tracts/tract-layer-style.js';
import type { MosaicCut, PackedTracts } from './protocol.js';

/** A volume from a file's bytes (gzip or not): NIfTI or MGH by content, or a gzipped PNG mosaic cut as `cut` says. */
export async function parseVolumeFile(bytes: Uint8Array, cut: MosaicCut): Promise<Volume> {
  const file = await decompressIfGzip(bytes, { guard: SIZE_GUARDS.volume, what: 'the volume' });
  if (isPng(file)) return volumeFromMosaic(decodePngGrey(file), cut);
  if (isJpeg(file)) {
    throw new LoaderError('unsupported', 'The volume is a gzip-compressed JPEG mosaic: give the JPEG itself (JPEG is compressed already).');
  }
  return parseVolume(file);
}

/** Tracts from a file's bytes (gzip or not), packed for the GPU as `packing` asks. */
export async function parseTractsFile(bytes: Uint8Array, packing: TractPacking): Promise<PackedTracts> {
  const file = await decompressIfGzip(bytes, { guard: SIZE_GUARDS.tracts, what: 'the tractogram' });
  const tracts = parseTractogram(file);
  return { tracts, ...packTracts(tracts, packing) };
}
