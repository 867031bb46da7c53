import { isJpeg, volumeFromMosaic } from '../loaders/mosaic-image.js';
import { decodePngGrey, isPng } from '../loaders/png.js';
import type { Volume } from '../loaders/types.js';
import { parseVolumeOffPage } from '../parse/client.js';
import type { MosaicCut } from '../parse/protocol.js';
import { decodeImageGrey } from './decode-image.js';

/**
 * A volume from the bytes of a file: NIfTI or MGH by content, gzip or not (inflated and parsed in
 * the parse worker when there is one), or a mosaic image (PNG, JPEG: the paper's input format) cut
 * as `cut` says. `owned`: the bytes may be handed to the worker outright (the element fetched them).
 */
export async function parseVolumeBytes(bytes: Uint8Array, owned: boolean, cut: MosaicCut): Promise<Volume> {
  if (!isPng(bytes) && !isJpeg(bytes)) return parseVolumeOffPage(bytes, owned, cut);
  const image = isPng(bytes) ? decodePngGrey(bytes) : await decodeImageGrey(bytes, 'image/jpeg');
  return volumeFromMosaic(image, cut);
}
