// Colour volumes: NIfTI RGB24 (datatype 128: R, G, B bytes per voxel) and "vector" volumes (three
// float components per voxel in the 4th or 5th dimension, such as DTI's V1 or a colour-FA vector
// image), drawn in their own colours. A vector's colour is |v| per axis (clamped to 1). The window,
// the empty-space bricks and picking read the intensity: the largest channel (|component|) of a voxel.
import type { Volume } from '../loaders/types.js';
import { frameVoxelCount } from './intensity-window.js';

/** NIfTI's intent code for a vector per voxel. */
const NIFTI_INTENT_VECTOR = 1007;

/**
 * Whether a single-value volume holds a 3-vector per voxel: float data with NIfTI's vector intent
 * and three values past the spatial dimensions, or dims x y z 1 3 (NIfTI's place for vector
 * components: the 5th dimension).
 */
export function isVectorVolume(volume: Volume): boolean {
  if ((volume.components ?? 1) !== 1 || !volume.datatype.startsWith('float')) return false;
  const extra = volume.dims.slice(3);
  const three = extra.reduce((p, d) => p * d, 1) === 3;
  const intent = Number(volume.header.intent_code) === NIFTI_INTENT_VECTOR;
  return three && (intent || (volume.dims.length === 5 && volume.dims[3] === 1 && volume.dims[4] === 3));
}

/** A colour volume as three components per voxel (RGB24 as it is; a vector volume's planes interleaved, scaled), else null. */
export function asColourVolume(volume: Volume): Volume | null {
  if (volume.datatype === 'rgb24' && volume.components === 3) return { ...volume, dims: volume.dims.slice(0, 3) };
  if (!isVectorVolume(volume)) return null;
  const n = frameVoxelCount(volume);
  const data = new Float32Array(3 * n);
  const { slope, inter } = volume;
  for (let c = 0; c < 3; c++) {
    for (let v = 0; v < n; v++) {
      const value = volume.data[c * n + v]! * slope + inter;
      data[3 * v + c] = Number.isFinite(value) ? value : 0;
    }
  }
  return { ...volume, dims: volume.dims.slice(0, 3), datatype: 'float32', data, components: 3, slope: 1, inter: 0 };
}

/** The intensity of a colour volume's voxels: the largest channel (RGB24, 0..255) or |component| (vectors), as a single-value volume. */
export function colourIntensity(volume: Volume): Volume {
  const n = frameVoxelCount(volume);
  const rgb24 = volume.datatype === 'rgb24';
  const data = rgb24 ? new Uint8Array(n) : new Float32Array(n);
  const source = volume.data;
  for (let v = 0; v < n; v++) {
    const a = Math.abs(source[3 * v]!);
    const b = Math.abs(source[3 * v + 1]!);
    const c = Math.abs(source[3 * v + 2]!);
    data[v] = Math.max(a, b, c);
  }
  return { ...volume, datatype: rgb24 ? 'uint8' : 'float32', data, components: 1, slope: 1, inter: 0 };
}

/**
 * RGBA8 texels of a colour volume: R, G, B (vectors: |v| per axis, clamped to 1) and A = the largest
 * of the three; with how a texel's A maps back to the intensity (255 for RGB24 bytes, 1 for vectors).
 */
export function colourTexels(volume: Volume): { texels: Uint8Array; rawPerTexel: number } {
  const n = frameVoxelCount(volume);
  const texels = new Uint8Array(4 * n);
  const source = volume.data;
  const rgb24 = volume.datatype === 'rgb24';
  const scale = rgb24 ? 1 : 255;
  for (let v = 0; v < n; v++) {
    let largest = 0;
    for (let c = 0; c < 3; c++) {
      const value = Math.min(255, Math.round(Math.abs(source[3 * v + c]!) * scale));
      texels[4 * v + c] = value;
      if (value > largest) largest = value;
    }
    texels[4 * v + 3] = largest;
  }
  return { texels, rawPerTexel: rgb24 ? 255 : 1 };
}
