// The scenes every render path is checked on (the ray caster against the CPU reference, WebGL1
// against WebGL2, empty-space skipping on against off, the goldens), and how one becomes the
// element's attributes and the reference's scene.
import type { Tractogram, Volume } from '../../../src/loaders/types.js';
import type { ReferenceDefects, ReferenceScene } from './reference-raycaster.js';
import { nanVolume, straight, syntheticVolume, tractsFrom } from './synthetic.js';

export interface Scene {
  name: string;
  volume?: Volume;
  window?: [number, number];
  opacity?: number;
  light?: number;
  steps?: number;
  tracts?: Tractogram;
  minTractLength?: number;
  tractOffset?: [number, number, number];
  azimuth?: number;
  elevation?: number;
  zoom?: number;
  background?: [number, number, number];
}

/** The element's defaults (docs/api.md) for what a scene leaves out. */
export const DEFAULTS = { opacity: 6, light: 1, steps: 50 };

/** Canvas side of the render tests, CSS px at devicePixelRatio 1. */
const SIZE_PX = 128;

/** Fibres crossing the synthetic volume: vertical, oblique, one short tract, and one just under the front surface. */
const crossingTracts = tractsFrom([
  straight([-10, -5, -30], [-10, -5, 30]),
  straight([-35, 10, -20], [30, -12, 25], 12),
  straight([15, 20, 5], [22, 20, 12], 3),
  straight([-24.6, 31.3, -14.2], [24.9, 29.6, 17.3], 10),
]);

export const SCENES: Scene[] = [
  { name: 'uint8-front', volume: syntheticVolume('uint8'), window: [0, 255], opacity: 3, steps: 64 },
  { name: 'int16-oblique-camera', volume: syntheticVolume('int16'), window: [0, 3000], opacity: 8, steps: 80, azimuth: 35, elevation: 20 },
  {
    name: 'float32-rotated-mirrored-affine',
    volume: syntheticVolume('float32', [36, 28, 20], [2.5, 2, 3], 25, true),
    window: [0.1, 0.9],
    opacity: 5,
    light: 1.5,
    azimuth: -60,
    elevation: -15,
  },
  { name: 'camera-inside-volume', volume: syntheticVolume('uint8'), window: [0, 255], opacity: 4, steps: 64, zoom: 3.5, azimuth: 10 },
  { name: 'nan-inf-voxels', volume: nanVolume(), window: [0, 1], opacity: 4, steps: 64, azimuth: 20, elevation: 10 },
  { name: 'fibres-only', tracts: crossingTracts, azimuth: 20, elevation: 10, background: [0.1, 0.1, 0.2] },
  { name: 'fibres-in-translucent-volume', volume: syntheticVolume('uint8'), window: [0, 255], opacity: 2, steps: 64, tracts: crossingTracts },
  { name: 'fibres-in-opaque-volume', volume: syntheticVolume('uint8'), window: [0, 255], opacity: 40, steps: 64, tracts: crossingTracts },
];

function hex(rgb: [number, number, number]): string {
  return `#${rgb.map((c) => Math.round(c * 255).toString(16).padStart(2, '0')).join('')}`;
}

/** The element's attributes for a scene (data go through the volume / tractogram properties). */
export function sceneAttributes(scene: Scene, renderer: 'webgl2' | 'webgl1'): Record<string, string> {
  const attributes: Record<string, string> = { renderer };
  if (scene.window) attributes.window = scene.window.join(' ');
  for (const key of ['opacity', 'light', 'steps', 'azimuth', 'elevation', 'zoom'] as const) {
    if (scene[key] !== undefined) attributes[key] = String(scene[key]);
  }
  if (scene.minTractLength !== undefined) attributes['min-tract-length'] = String(scene.minTractLength);
  if (scene.tractOffset) attributes['tract-offset'] = scene.tractOffset.join(' ');
  if (scene.background) attributes.background = hex(scene.background);
  return attributes;
}

/**
 * The reference's scene: on WebGL1 the volume is sampled from the 8-bit mosaic the documented rules
 * give (box-filtered by `factors` when the mosaic had to shrink it).
 */
export function referenceSceneOf(
  scene: Scene,
  renderer: 'webgl2' | 'webgl1',
  defects?: ReferenceDefects,
  factors: [number, number, number] = [1, 1, 1],
): ReferenceScene {
  return {
    widthPx: SIZE_PX,
    heightPx: SIZE_PX,
    pose: { azimuthDeg: scene.azimuth ?? 0, elevationDeg: scene.elevation ?? 0, zoom: scene.zoom ?? 1 },
    background: scene.background ?? [0, 0, 0],
    ...(scene.volume
      ? {
          volume: {
            data: scene.volume,
            window: { min: scene.window![0], max: scene.window![1] },
            opacity: scene.opacity ?? DEFAULTS.opacity,
            light: scene.light ?? DEFAULTS.light,
            steps: scene.steps ?? DEFAULTS.steps,
            ...(renderer === 'webgl1' ? { mosaic: { factors } } : {}),
          },
        }
      : {}),
    ...(scene.tracts ? { tracts: { data: scene.tracts, minLengthMm: scene.minTractLength ?? 0, offsetMm: scene.tractOffset ?? [0, 0, 0] } } : {}),
    ...(defects ? { defects } : {}),
  };
}
