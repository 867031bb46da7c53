import { expect } from '@esm-bundle/chai';
import { executeServerCommand } from '@web/test-runner-commands';
import type { BrainVolumeViewer } from '../../../src/brain-volume-viewer.js';
import { MEASURING, PIXEL_TOLERANCE, referenceTolerance, type Tolerance } from './tolerance.js';
import { setEngineRasterisation, type LineRule } from './reference-raycaster.js';

/**
 * How the engine rasterises where OpenGL ES lets implementations choose, measured by drawing probes
 * into a 12 × 1 canvas (the reference then models that choice):
 * - sub-pixel precision: the reported GL_SUBPIXEL_BITS is not it everywhere (WebKit reports ANGLE's 4
 *   over Mesa llvmpipe, which snaps to 8 bits). Pixel i gets a triangle whose right edge lies
 *   0.75 · 2^-i px right of the pixel's centre: rounded to a grid of 2^-bits px the edge lands on the
 *   centre (which a right edge does not cover) exactly when 0.75 · 2^-i < 2^-(bits+1), so pixels
 *   0..bits are covered.
 * - the line rule: a line from x = 0.2 to x = 2.7 along the row's centre ends inside pixel 2's
 *   diamond, past its centre; the diamond-exit rule leaves pixel 2 out, the rectangle rule draws it.
 */
export const ENGINE_RASTERISATION: { subpixelBits?: number; lineRule: LineRule } = (() => {
  const PROBES = 12;
  const canvas = document.createElement('canvas');
  canvas.width = PROBES;
  canvas.height = 1;
  const gl = canvas.getContext('webgl', { antialias: false, preserveDrawingBuffer: true });
  if (!gl) return { lineRule: 'diamond' };
  const shader = (type: number, text: string) => {
    const s = gl.createShader(type)!;
    gl.shaderSource(s, text);
    gl.compileShader(s);
    return s;
  };
  const program = gl.createProgram()!;
  gl.attachShader(program, shader(gl.VERTEX_SHADER, 'attribute vec2 p; void main() { gl_Position = vec4(p, 0.0, 1.0); }'));
  gl.attachShader(program, shader(gl.FRAGMENT_SHADER, 'void main() { gl_FragColor = vec4(1.0); }'));
  gl.linkProgram(program);
  gl.useProgram(program);
  gl.bindBuffer(gl.ARRAY_BUFFER, gl.createBuffer());
  const location = gl.getAttribLocation(program, 'p');
  gl.enableVertexAttribArray(location);
  gl.viewport(0, 0, PROBES, 1);
  const ndc = (x: number, y: number) => [(x / PROBES) * 2 - 1, y * 2 - 1];
  const draw = (mode: number, vertices: number[]) => {
    gl.bufferData(gl.ARRAY_BUFFER, new Float32Array(vertices), gl.STATIC_DRAW);
    gl.vertexAttribPointer(location, 2, gl.FLOAT, false, 0, 0);
    gl.clearColor(0, 0, 0, 1);
    gl.clear(gl.COLOR_BUFFER_BIT);
    gl.drawArrays(mode, 0, vertices.length / 2);
    const pixels = new Uint8Array(4 * PROBES);
    gl.readPixels(0, 0, PROBES, 1, gl.RGBA, gl.UNSIGNED_BYTE, pixels);
    return Array.from({ length: PROBES }, (_, i) => pixels[4 * i]! > 127);
  };
  const triangles: number[] = [];
  for (let i = 0; i < PROBES; i++) {
    const edge = i + 0.5 + 0.75 * 2 ** -i;
    triangles.push(...ndc(i - 0.4, -10), ...ndc(edge, -10), ...ndc(edge, 10));
  }
  const covered = draw(gl.TRIANGLES, triangles).indexOf(false);
  const line = draw(gl.LINES, [...ndc(0.2, 0.5), ...ndc(2.7, 0.5)]);
  gl.getExtension('WEBGL_lose_context')?.loseContext();
  return {
    // All covered: finer than the probe can tell (treated as unsnapped).
    ...(covered >= 0 ? { subpixelBits: covered - 1 } : {}),
    lineRule: line[2] ? 'rectangle' : 'diamond',
  };
})();
setEngineRasterisation(ENGINE_RASTERISATION);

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
  /** Pixels compared. */
  pixels: number;
}

/**
 * Per-channel differences of two RGBA images of the same size. Pixels that `b` leaves out (alpha 0:
 * a reference rendered on a sparse grid, see ReferenceScene.pixelStep) are not compared.
 */
export function difference(a: ArrayLike<number>, b: ArrayLike<number>): ImageDifference {
  expect(a.length, 'image sizes').to.equal(b.length);
  let sum = 0;
  let max = 0;
  let outliers = 0;
  let pixels = 0;
  for (let p = 0; p < a.length; p += 4) {
    if (b[p + 3] === 0) continue;
    pixels++;
    let worst = 0;
    for (let c = 0; c < 3; c++) {
      const d = Math.abs(a[p + c]! - b[p + c]!);
      sum += d;
      if (d > worst) worst = d;
    }
    if (worst > max) max = worst;
    if (worst > PIXEL_TOLERANCE) outliers++;
  }
  return { meanAbs: pixels ? sum / (pixels * 3) : 0, maxAbs: max, outliers, pixels };
}

/** Whether a difference is within a tolerance. */
export function withinTolerance(d: ImageDifference, t: Tolerance): boolean {
  return d.meanAbs <= t.mean && d.outliers <= t.outliers;
}

function summary(d: ImageDifference, t: Tolerance): string {
  return `mean ${d.meanAbs.toFixed(3)} (≤ ${t.mean}), ${d.outliers} of ${d.pixels} pixels off by > ${PIXEL_TOLERANCE} (≤ ${t.outliers}), max ${d.maxAbs}`;
}

const pendingRecords: Promise<unknown>[] = [];

/** Notes a measured agreement in the engine's agreement.jsonl (the basis of tolerance.ts). */
function record(entry: Record<string, unknown>): void {
  pendingRecords.push(executeServerCommand('bvv-record-agreement', entry));
}

// A root hook: the records a test made are written before the next test starts.
afterEach(async () => {
  await Promise.all(pendingRecords.splice(0));
});

/**
 * Asserts that a GPU picture matches its CPU reference within the measured tolerance of `key`
 * (tolerance.ts), and records the agreement.
 */
export function expectMatch(gpu: ArrayLike<number>, reference: ArrayLike<number>, key: string, label = key): ImageDifference {
  const d = difference(gpu, reference);
  // Recorded before the bound is looked up: a new key gets measured before it has a bound.
  record({ key, label, kind: 'clean', mean: d.meanAbs, outliers: d.outliers, max: d.maxAbs, pixels: d.pixels });
  const t = referenceTolerance(key);
  expect(withinTolerance(d, t), `${label}: ${summary(d, t)}`).to.equal(true);
  return d;
}

/** Notes how far a defect-injected reference is from the GPU picture (agreement.jsonl). */
export function recordDefect(key: string, label: string, d: ImageDifference, change?: ImageDifference): void {
  record({ key, label, kind: 'defect', mean: d.meanAbs, outliers: d.outliers, max: d.maxAbs, pixels: d.pixels, ...(change ? { changeMean: change.meanAbs, changeOutliers: change.outliers, changeMax: change.maxAbs } : {}) });
}

/** Asserts that a defect-injected reference is NOT within the tolerance of `key` of the GPU picture. */
export function expectMismatch(gpu: ArrayLike<number>, defective: ArrayLike<number>, key: string, label: string): ImageDifference {
  const d = difference(gpu, defective);
  const t = referenceTolerance(key);
  record({ key, label, kind: 'defect', mean: d.meanAbs, outliers: d.outliers, max: d.maxAbs, pixels: d.pixels });
  if (!MEASURING) expect(withinTolerance(d, t), `${label} should exceed the tolerance of ${key}: ${summary(d, t)}`).to.equal(false);
  return d;
}

/**
 * Asserts that two GPU pictures (a golden, the other WebGL path, the same volume from another file)
 * agree within the measured tolerance of `key`, and records the agreement.
 */
export function expectSameAsGpu(a: ArrayLike<number>, b: ArrayLike<number>, key: string, label: string): ImageDifference {
  const d = difference(a, b);
  record({ key, label, kind: 'clean', mean: d.meanAbs, outliers: d.outliers, max: d.maxAbs, pixels: d.pixels });
  const t = referenceTolerance(key);
  expect(withinTolerance(d, t), `${label}: ${summary(d, t)}`).to.equal(true);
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

/**
 * Saves an image (RGBA, top row first) into the temp render folder, for a person to look at. Pixels a
 * reference leaves out of the comparison (alpha 0) are saved magenta.
 */
export async function saveImage(name: string, pixels: Uint8ClampedArray, width = TEST_SIZE_PX, height = TEST_SIZE_PX): Promise<void> {
  const shown = new Uint8ClampedArray(pixels);
  for (let p = 0; p < shown.length; p += 4) if (shown[p + 3] === 0) shown.set([255, 0, 255, 255], p);
  await executeServerCommand('bvv-save-render', { name, base64: await pngBase64(shown, width, height) });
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
  return expectSameAsGpu(pixels, expected, `golden-${name}`, `${name} vs golden ${golden.file}`);
}
