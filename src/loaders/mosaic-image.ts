/**
 * Mosaic images as volumes: the paper's input format, slices packed into one 2D image. Slice k is
 * the tile at row floor(k / columns), column k mod columns from the top left; inside a tile, voxel
 * (i, j) is the pixel at column i, row j.
 *
 * A mosaic carries no orientation. These are read as the paper's viewer read its data: a stack of
 * coronal images with the top row superior and the left column the patient's right, slice 0 the
 * most posterior; voxels of `voxelSizeMm` (default 1 mm), centred at the origin. Any other layout
 * takes a layer transform.
 */
import { LoaderError, type LoaderOptions } from './errors.js';
import { decodePngGrey, type GreyImage } from './png.js';
import type { Volume } from './types.js';

/** How a mosaic image is cut into slices. */
export interface MosaicImageOptions extends LoaderOptions {
  /** Number of slices in the image. */
  slices: number;
  /** Tiles per row. */
  columns: number;
  /** Voxel edge in mm (isotropic). */
  voxelSizeMm?: number;
}

/** Cuts a decoded mosaic into a uint8 Volume. */
export function volumeFromMosaic(image: GreyImage, options: MosaicImageOptions): Volume {
  const { slices, columns } = options;
  if (!Number.isInteger(slices) || !Number.isInteger(columns) || slices < 1 || columns < 1) {
    throw new LoaderError('unsupported', 'A mosaic image needs mosaic-slices and mosaic-columns (positive integers) to be read as a volume.');
  }
  const rows = Math.ceil(slices / columns);
  const nx = image.width / columns;
  const ny = image.height / rows;
  if (!Number.isInteger(nx) || !Number.isInteger(ny)) {
    throw new LoaderError(
      'corrupt',
      `A ${image.width}×${image.height} image does not split into ${columns} columns × ${rows} rows of equal tiles; check mosaic-columns and mosaic-slices.`,
    );
  }
  const data = new Uint8Array(nx * ny * slices);
  for (let k = 0; k < slices; k++) {
    const x0 = (k % columns) * nx;
    const y0 = Math.floor(k / columns) * ny;
    for (let j = 0; j < ny; j++) {
      const from = (y0 + j) * image.width + x0;
      data.set(image.pixels.subarray(from, from + nx), (k * ny + j) * nx);
    }
  }
  const mm = options.voxelSizeMm ?? 1;
  const centre = [(nx - 1) / 2, (ny - 1) / 2, (slices - 1) / 2];
  // i -> -x (column 0 is the patient's right), j -> -z (row 0 is superior), k -> +y.
  const affine = [
    -mm, 0, 0, mm * centre[0]!,
    0, 0, mm, -mm * centre[2]!,
    0, -mm, 0, mm * centre[1]!,
    0, 0, 0, 1,
  ];
  return {
    dims: [nx, ny, slices],
    voxelSize: [mm, mm, mm],
    datatype: 'uint8',
    data,
    slope: 1,
    inter: 0,
    affine,
    header: { format: 'mosaic', columns, rows, slices, imageWidth: image.width, imageHeight: image.height },
  };
}

/** Reads a PNG mosaic into a Volume. */
export function parseMosaicPng(bytes: ArrayBuffer | ArrayBufferView, options: MosaicImageOptions): Volume {
  return volumeFromMosaic(decodePngGrey(bytes, options), options);
}

/** True if `bytes` start with a JPEG SOI marker and a marker byte. */
export function isJpeg(bytes: Uint8Array): boolean {
  return bytes.length > 3 && bytes[0] === 0xff && bytes[1] === 0xd8 && bytes[2] === 0xff;
}
