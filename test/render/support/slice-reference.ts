// The CPU reference of one slice plane (docs/api.md, "Slices"): each pixel's ray meets the plane at
// a RAS+ point, which samples the volume trilinearly in its own grid under the window (and, with
// overlays, takes their colour as the ray caster does); pixels on the plane's outline are left out.
import type { Volume } from '../../../src/loaders/types.js';
import { TEST_SIZE_PX } from './images.js';
import { pixelNdc, referenceCamera, type Pose, type ReferenceCamera } from './reference/camera.js';
import { invert, transform, type M4 } from './reference/matrix.js';
import { overlaySampler, type ReferenceOverlay } from './reference/overlays.js';
import { mosaicStorage, placeVolume, scaledValues, trilinearSampler, type SamplingDefects } from './reference/volume.js';

type P = [number, number, number];
type Renderer = 'webgl2' | 'webgl1';

/** World point where the ray of pixel (x, y) crosses the plane `axis` = `at`, or null. */
export function rayOnPlane(camera: ReferenceCamera, x: number, y: number, axis: number, at: number): P | null {
  const [nx, ny] = pixelNdc(x, y, TEST_SIZE_PX, TEST_SIZE_PX);
  const unproject = (z: number) => {
    const [a, b, c, w] = transform(camera.clipToWorld, nx, ny, z);
    return [a / w, b / w, c / w] as P;
  };
  const near = unproject(-1);
  const far = unproject(1);
  const rate = far[axis]! - near[axis]!;
  if (Math.abs(rate) < 1e-12) return null;
  const t = (at - near[axis]!) / rate;
  if (t < 0 || t > 1) return null;
  return [0, 1, 2].map((a) => near[a]! + t * (far[a]! - near[a]!)) as P;
}

/**
 * The reference picture of one slice plane over the background: at each pixel the trilinear sample
 * of the stored values (WebGL1: the 8-bit mosaic of the widened window) at the plane's point, under
 * the window. Pixels whose neighbours fall on the other side of the cube's edge are left out (alpha
 * 0): which of them the rasteriser covers is the implementation's choice.
 */
export function sliceReference(
  volume: Volume,
  window: [number, number],
  pose: Pose,
  axis: number,
  at: number,
  renderer: Renderer,
  factors: [number, number, number] = [1, 1, 1],
  defects: SamplingDefects = {},
  overlays: readonly ReferenceOverlay[] = [],
): Uint8ClampedArray {
  const overlay = overlays.length > 0 ? overlaySampler(volume, overlays) : null;
  const placement = placeVolume(volume);
  const camera = referenceCamera(pose, placement.box, TEST_SIZE_PX, TEST_SIZE_PX);
  const worldToTexture: M4 = invert(placement.textureToWorld);
  const grid = renderer === 'webgl1' ? mosaicStorage(volume, { min: window[0], max: window[1] }, factors) : scaledValues(volume);
  const sample = trilinearSampler(grid, defects);
  const inside = (x: number, y: number): P | null => {
    const p = rayOnPlane(camera, x, y, axis, at);
    if (!p) return null;
    const [u, v, w] = transform(worldToTexture, ...p);
    return [u, v, w].every((c) => c >= 0 && c <= 1) ? [u, v, w] : null;
  };
  const out = new Uint8ClampedArray(TEST_SIZE_PX * TEST_SIZE_PX * 4);
  for (let y = 0; y < TEST_SIZE_PX; y++) {
    for (let x = 0; x < TEST_SIZE_PX; x++) {
      const o = 4 * (y * TEST_SIZE_PX + x);
      const here = inside(x, y);
      const edge = [[1, 0], [-1, 0], [0, 1], [0, -1]].some(([dx, dy]) => (inside(x + dx!, y + dy!) === null) !== (here === null));
      if (edge) continue;
      const value = here ? Math.min(1, Math.max(0, (sample(...here) - window[0]) / (window[1] - window[0]))) : 0;
      let rgb = [value, value, value];
      if (here && overlay) {
        const c = overlay(...here);
        rgb = rgb.map((v, i) => v * (1 - c[3]) + c[i]!);
      }
      out.set([...rgb.map((v) => Math.round(v * 255)), 255], o);
    }
  }
  return out;
}

