import { expect } from '@esm-bundle/chai';
import { executeServerCommand } from '@web/test-runner-commands';
import type { BrainVolumeViewer } from '../../../src/brain-volume-viewer.js';
import { MEAN_TOLERANCE, OUTLIER_FRACTION, PIXEL_TOLERANCE } from './tolerance.js';

/** Canvas side of the render tests, CSS px at devicePixelRatio 1. */
export const TEST_SIZE_PX = 128;

/** Adds a viewer of `size` CSS px to the page with the given attributes. */
export function mountViewer(attributes: Record<string, string> = {}, size = TEST_SIZE_PX): BrainVolumeViewer {
  const viewer = document.createElement('brain-volume-viewer');
  viewer.style.width = `${size}px`;
  viewer.style.height = `${size}px`;
  for (const [name, value] of Object.entries(attributes)) viewer.setAttribute(name, value);
  document.body.append(viewer);
  return viewer;
}

/** Resolves after `count` animation frames: waits measured in frames drawn (work), not in milliseconds. */
export async function animationFrames(count: number): Promise<void> {
  for (let i = 0; i < count; i++) await new Promise((resolve) => requestAnimationFrame(resolve));
}

/** Removes every viewer the tests added. */
export function unmountAll(): void {
  for (const viewer of document.querySelectorAll('brain-volume-viewer')) viewer.remove();
}

/** RGBA bytes (top row first) of a PNG blob, with no colour management. */
export async function decodePng(blob: Blob): Promise<{ pixels: Uint8ClampedArray; width: number; height: number }> {
  const bitmap = await createImageBitmap(blob, { colorSpaceConversion: 'none', premultiplyAlpha: 'none' });
  const canvas = new OffscreenCanvas(bitmap.width, bitmap.height);
  const context = canvas.getContext('2d')!;
  context.drawImage(bitmap, 0, 0);
  return { pixels: context.getImageData(0, 0, bitmap.width, bitmap.height).data, width: bitmap.width, height: bitmap.height };
}

/** The viewer's current picture once renderComplete resolved (through the public snapshot()). */
export async function viewerPixels(viewer: BrainVolumeViewer): Promise<Uint8ClampedArray> {
  await viewer.renderComplete;
  const { pixels } = await decodePng(await viewer.snapshot());
  return pixels;
}

export interface ImageDifference {
  meanAbs: number;
  maxAbs: number;
  /** Pixels with a channel off by more than PIXEL_TOLERANCE. */
  outliers: number;
  pixels: number;
}

/** Per-channel differences of two RGBA images of the same size. */
export function difference(a: ArrayLike<number>, b: ArrayLike<number>): ImageDifference {
  expect(a.length, 'image sizes').to.equal(b.length);
  let sum = 0;
  let max = 0;
  let outliers = 0;
  for (let p = 0; p < a.length; p += 4) {
    let worst = 0;
    for (let c = 0; c < 3; c++) {
      const d = Math.abs(a[p + c]! - b[p + c]!);
      sum += d;
      if (d > worst) worst = d;
    }
    if (worst > max) max = worst;
    if (worst > PIXEL_TOLERANCE) outliers++;
  }
  return { meanAbs: sum / ((a.length / 4) * 3), maxAbs: max, outliers, pixels: a.length / 4 };
}

/** True when two images agree within the render tolerance. */
export function withinTolerance(d: ImageDifference): boolean {
  return d.meanAbs <= MEAN_TOLERANCE && d.outliers <= d.pixels * OUTLIER_FRACTION;
}

/** Asserts that the GPU image matches the reference within the one tolerance. */
export function expectMatch(gpu: ArrayLike<number>, reference: ArrayLike<number>, label: string): ImageDifference {
  const d = difference(gpu, reference);
  expect(
    withinTolerance(d),
    `${label}: mean ${d.meanAbs.toFixed(3)} (≤ ${MEAN_TOLERANCE}), ${d.outliers} of ${d.pixels} pixels off by > ${PIXEL_TOLERANCE} ` +
      `(≤ ${Math.floor(d.pixels * OUTLIER_FRACTION)}), max ${d.maxAbs}`,
  ).to.equal(true);
  return d;
}

/** Asserts that a defect-injected reference is NOT within tolerance of the GPU image. */
export function expectMismatch(gpu: ArrayLike<number>, defective: ArrayLike<number>, label: string): ImageDifference {
  const d = difference(gpu, defective);
  expect(withinTolerance(d), `${label} should exceed the tolerance: mean ${d.meanAbs.toFixed(3)}, ${d.outliers} outliers`).to.equal(false);
  return d;
}

/** Fails an image that is one flat colour (all black, or all background): nothing was drawn. */
export function expectNotBlank(pixels: ArrayLike<number>, label: string): void {
  let distinct = 0;
  for (let p = 4; p < pixels.length && distinct === 0; p += 4) {
    if (pixels[p] !== pixels[0] || pixels[p + 1] !== pixels[1] || pixels[p + 2] !== pixels[2]) distinct++;
  }
  expect(distinct, `${label}: the image is one flat colour`).to.be.greaterThan(0);
}

/** RGB of pixel (x, y), y from the top. */
export function pixelAt(pixels: ArrayLike<number>, width: number, x: number, y: number): [number, number, number] {
  const o = (y * width + x) * 4;
  return [pixels[o]!, pixels[o + 1]!, pixels[o + 2]!];
}

/** An image (RGBA, top row first) as base64 PNG bytes. */
async function pngBase64(pixels: Uint8ClampedArray, width: number, height: number): Promise<string> {
  const canvas = new OffscreenCanvas(width, height);
  canvas.getContext('2d')!.putImageData(new ImageData(new Uint8ClampedArray(pixels), width, height), 0, 0);
  const blob = await canvas.convertToBlob({ type: 'image/png' });
  const bytes = new Uint8Array(await blob.arrayBuffer());
  let binary = '';
  for (let i = 0; i < bytes.length; i += 0x8000) binary += String.fromCharCode(...bytes.subarray(i, i + 0x8000));
  return btoa(binary);
}

/** Saves an image (RGBA, top row first) into the temp render folder, for a person to look at. */
export async function saveImage(name: string, pixels: Uint8ClampedArray, width = TEST_SIZE_PX, height = TEST_SIZE_PX): Promise<void> {
  await executeServerCommand('bvv-save-render', { name, base64: await pngBase64(pixels, width, height) });
}

interface GoldenReply {
  base64: string | null;
  file: string | null;
  update: boolean;
}

/**
 * Compares a picture with the scene's golden image in test/render/goldens/ (same tolerance as every
 * other comparison). With BVV_UPDATE_GOLDENS=1 a missing golden is written from this picture instead;
 * without it a missing golden fails.
 */
export async function expectGolden(name: string, pixels: Uint8ClampedArray): Promise<ImageDifference | null> {
  expectNotBlank(pixels, name);
  const golden = await executeServerCommand<GoldenReply, { name: string }>('bvv-golden-read', { name });
  if (!golden?.base64) {
    expect(golden?.update, `no golden image for ${name}: write it with BVV_UPDATE_GOLDENS=1 npm test`).to.equal(true);
    await executeServerCommand('bvv-golden-write', { name, base64: await pngBase64(pixels, TEST_SIZE_PX, TEST_SIZE_PX) });
    return null;
  }
  const bytes = Uint8Array.from(atob(golden.base64), (c) => c.charCodeAt(0));
  const { pixels: expected } = await decodePng(new Blob([bytes], { type: 'image/png' }));
  return expectMatch(pixels, expected, `${name} vs golden ${golden.file}`);
}
