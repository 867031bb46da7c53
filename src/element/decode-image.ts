import { LoaderError } from '../loaders/errors.js';
import type { GreyImage } from '../loaders/png.js';

/**
 * Decodes an image the browser can read (JPEG mosaics) into one 8-bit channel: red, which is the
 * grey value of a grey image saved in colour.
 */
export async function decodeImageGrey(bytes: Uint8Array, type: string): Promise<GreyImage> {
  let bitmap: ImageBitmap;
  try {
    bitmap = await createImageBitmap(new Blob([bytes as BlobPart], { type }), {
      colorSpaceConversion: 'none',
      premultiplyAlpha: 'none',
    });
  } catch (error) {
    throw new LoaderError('corrupt', `The browser could not decode the mosaic image: ${error instanceof Error ? error.message : String(error)}.`);
  }
  const canvas = document.createElement('canvas');
  canvas.width = bitmap.width;
  canvas.height = bitmap.height;
  const context = canvas.getContext('2d', { willReadFrequently: true })!;
  context.drawImage(bitmap, 0, 0);
  bitmap.close();
  const rgba = context.getImageData(0, 0, canvas.width, canvas.height).data;
  const pixels = new Uint8Array(canvas.width * canvas.height);
  for (let i = 0; i < pixels.length; i++) pixels[i] = rgba[i * 4]!;
  return { width: canvas.width, height: canvas.height, pixels };
}
