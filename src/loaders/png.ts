/**
 * A small PNG decoder for mosaic volumes (the paper's input format), pure so it runs in Node too.
 * Reads 8- and 16-bit greyscale, grey + alpha, RGB, RGBA and 8-bit palette images, non-interlaced,
 * and returns one 8-bit channel: grey, or red for colour images (mosaics are grey saved in colour).
 */
import { Unzlib } from 'fflate';
import { LoaderError, checkSize, type LoaderOptions } from './errors.js';
import { asBytes } from './gzip.js';

const PNG_SIGNATURE = [0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a];
/** Length, type, CRC around each chunk's data. */
const CHUNK_OVERHEAD_BYTES = 12;
const IHDR_BYTES = 13;
/** Channels per colour type (PNG spec table 11.1). */
const CHANNELS: Record<number, number> = { 0: 1, 2: 3, 3: 1, 4: 2, 6: 4 };

/** A decoded image: one byte per pixel, rows top to bottom. */
export interface GreyImage {
  width: number;
  height: number;
  pixels: Uint8Array;
}

/** True if `bytes` start with the PNG signature. */
export function isPng(bytes: Uint8Array): boolean {
  return PNG_SIGNATURE.every((b, i) => bytes[i] === b);
}

/** Decodes a PNG into one 8-bit channel per pixel. */
export function decodePngGrey(input: ArrayBuffer | ArrayBufferView, options?: LoaderOptions): GreyImage {
  const bytes = asBytes(input);
  if (!isPng(bytes)) throw new LoaderError('bad-magic', 'Not a PNG image: the file does not start with the PNG signature.');
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  let at = PNG_SIGNATURE.length;
  let header: { width: number; height: number; depth: number; type: number } | null = null;
  let palette: Uint8Array | null = null;
  const idat: Uint8Array[] = [];
  let ended = false;
  while (at + CHUNK_OVERHEAD_BYTES <= bytes.length) {
    const length = view.getUint32(at);
    const type = String.fromCharCode(...bytes.subarray(at + 4, at + 8));
    const dataStart = at + 8;
    if (dataStart + length + 4 > bytes.length) {
      throw new LoaderError('truncated', `PNG chunk ${type} needs ${length} bytes but the file ends first: the image is truncated.`);
    }
    const data = bytes.subarray(dataStart, dataStart + length);
    if (type === 'IHDR') {
      if (length !== IHDR_BYTES) throw new LoaderError('corrupt', 'PNG header chunk has the wrong size.');
      header = { width: view.getUint32(dataStart), height: view.getUint32(dataStart + 4), depth: data[8]!, type: data[9]! };
      if (data[12] !== 0) throw new LoaderError('unsupported', 'Interlaced PNG mosaics are not supported: save the image without interlacing.');
    } else if (type === 'PLTE') {
      palette = data;
    } else if (type === 'IDAT') {
      idat.push(data);
    } else if (type === 'IEND') {
      ended = true;
      break;
    }
    at = dataStart + length + 4;
  }
  if (!header) throw new LoaderError('truncated', 'PNG has no header chunk: the image is truncated.');
  if (!ended) throw new LoaderError('truncated', 'PNG ends before its IEND chunk: the image is truncated.');
  const { width, height, depth, type } = header;
  const channels = CHANNELS[type];
  if (!channels || !(depth === 8 || (depth === 16 && type !== 3))) {
    throw new LoaderError('unsupported', `PNG colour type ${type} with ${depth}-bit samples is not supported; use 8-bit grey, RGB or RGBA.`);
  }
  if (width === 0 || height === 0) throw new LoaderError('corrupt', 'PNG has zero width or height.');
  const bytesPerPixel = (channels * depth) / 8;
  const stride = width * bytesPerPixel;
  const rawBytes = (stride + 1) * height;
  checkSize(rawBytes, options, `A ${width}×${height} PNG`);
  const raw = inflate(idat, rawBytes);
  const pixels = new Uint8Array(width * height);
  let previous = new Uint8Array(stride);
  let current = new Uint8Array(stride);
  for (let y = 0; y < height; y++) {
    const filter = raw[y * (stride + 1)]!;
    current.set(raw.subarray(y * (stride + 1) + 1, (y + 1) * (stride + 1)));
    unfilter(filter, current, previous, bytesPerPixel, y);
    for (let x = 0; x < width; x++) {
      const first = current[x * bytesPerPixel]!; // the high byte for 16-bit samples
      pixels[y * width + x] = type === 3 ? (palette?.[first * 3] ?? 0) : first;
    }
    [previous, current] = [current, previous];
  }
  return { width, height, pixels };
}

/** Inflates the concatenated IDAT data, refusing more or fewer bytes than the image needs. */
function inflate(chunks: Uint8Array[], expected: number): Uint8Array {
  const out = new Uint8Array(expected);
  let written = 0;
  let overflow = false;
  let done = false;
  const stream = new Unzlib((chunk, final) => {
    if (written + chunk.length > expected) overflow = true;
    else out.set(chunk, written);
    written += chunk.length;
    if (final) done = true;
  });
  try {
    chunks.forEach((chunk, i) => stream.push(chunk, i === chunks.length - 1));
  } catch (error) {
    throw new LoaderError('corrupt', `PNG image data could not be inflated: ${error instanceof Error ? error.message : String(error)}.`);
  }
  if (overflow) throw new LoaderError('corrupt', 'PNG image data is longer than its width and height allow.');
  if (!done || written < expected) throw new LoaderError('truncated', `PNG image data ends after ${written} of ${expected} bytes: the image is truncated.`);
  return out;
}

/** Undoes one scanline's filter in place (PNG spec section 9). */
function unfilter(filter: number, line: Uint8Array, above: Uint8Array, bpp: number, y: number): void {
  const n = line.length;
  switch (filter) {
    case 0:
      return;
    case 1:
      for (let i = bpp; i < n; i++) line[i] = (line[i]! + line[i - bpp]!) & 0xff;
      return;
    case 2:
      for (let i = 0; i < n; i++) line[i] = (line[i]! + above[i]!) & 0xff;
      return;
    case 3:
      for (let i = 0; i < n; i++) line[i] = (line[i]! + (((i >= bpp ? line[i - bpp]! : 0) + above[i]!) >> 1)) & 0xff;
      return;
    case 4:
      for (let i = 0; i < n; i++) {
        const a = i >= bpp ? line[i - bpp]! : 0;
        const b = above[i]!;
        const c = i >= bpp ? above[i - bpp]! : 0;
        const p = a + b - c;
        const pa = Math.abs(p - a);
        const pb = Math.abs(p - b);
        const pc = Math.abs(p - c);
        line[i] = (line[i]! + (pa <= pb && pa <= pc ? a : pb <= pc ? b : c)) & 0xff;
      }
      return;
    default:
      throw new LoaderError('corrupt', `PNG row ${y} has an unknown filter type ${filter}.`);
  }
}
