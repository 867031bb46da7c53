// The scenes every render path is checked on (the ray caster against the CPU reference, WebGL1
// against WebGL2, empty-space skipping on against off).
import type { Tractogram, Volume } from '../../../src/loaders/types.js';
import { straight, syntheticVolume, tractsFrom } from './synthetic.js';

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

/** Fibres crossing the synthetic volume: vertical, oblique, and one short tract. */
const crossingTracts = tractsFrom([
  straight([-10, -5, -30], [-10, -5, 30]),
  straight([-35, 10, -20], [30, -12, 25], 12),
  straight([15, 20, 5], [22, 20, 12], 3),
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
  { name: 'fibres-only', tracts: crossingTracts, azimuth: 20, elevation: 10, background: [0.1, 0.1, 0.2] },
  { name: 'fibres-in-translucent-volume', volume: syntheticVolume('uint8'), window: [0, 255], opacity: 2, steps: 64, tracts: crossingTracts },
  { name: 'fibres-in-opaque-volume', volume: syntheticVolume('uint8'), window: [0, 255], opacity: 40, steps: 64, tracts: crossingTracts },
];

