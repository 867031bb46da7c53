import type { Volume } from '../loaders/types.js';
import { frameVoxelCount } from './intensity-window.js';

/** Largest integer magnitude a half float stores exactly. */
const HALF_FLOAT_EXACT_INTEGER = 2048;
/**
 * uint8 volumes whose stored values span at most this many levels (masks, label maps) go to a float
 * texture: Mesa llvmpipe (and GPUs like it) return linearly filtered R8 texels in 8 bits, so between
 * two neighbouring levels the filter steps instead of ramping, and a window spread over those few
 * levels shows the steps as blocks (the 0/1 brain mask rendered flat, where SwiftShader showed its
 * interpolated surface: test/render/element.test.ts against the CPU reference).
 */
const NARROW_UINT8_LEVELS = 32;

/** GPU storage chosen for a volume's first frame. */
export type VolumeTextureFormat = 'r8' | 'r16f' | 'r32f';

/** What is uploaded as a 3D texture, and how a texel maps back to the stored value. */
export interface VolumeTextureData {
  format: VolumeTextureFormat;
  width: number;
  height: number;
  depth: number;
  /** Uint8Array for r8 (raw bytes), Float32Array for the float formats. */
  texels: Uint8Array | Float32Array;
  /** stored raw value = texel * rawPerTexel (255 for r8, whose texels read back as 0..1). */
  rawPerTexel: number;
  /** True when the chosen format could not keep every stored value exactly. */
  lossy: boolean;
}

/**
 * Chooses the 3D texture format for one frame of a volume (the first by default) and builds its texels. uint8 stays 8 bits
 * unless its values span at most NARROW_UINT8_LEVELS levels; everything else becomes float, R32F when the device filters 32-bit floats linearly, else R16F
 * (exact for integers up to 2048). NaN and infinite voxels are replaced by the smallest finite
 * value so they render as the lowest value instead of poisoning the trilinear filter.
 */
export function volumeTextureData(volume: Volume, floatLinear: boolean, frame = 0): VolumeTextureData {
  const [width, height, depth] = [volume.dims[0] ?? 1, volume.dims[1] ?? 1, volume.dims[2] ?? 1];
  const n = frameVoxelCount(volume);
  const source = volume.data.subarray(frame * n, (frame + 1) * n);
  if (source.length < n) throw new RangeError(`frame ${frame} is past the volume's ${Math.floor(volume.data.length / n)} frames`);
  if (volume.datatype === 'uint8' && !narrowRange(source as Uint8Array, n)) {
    return { format: 'r8', width, height, depth, texels: source as Uint8Array, rawPerTexel: 255, lossy: false };
  }
  const texels = new Float32Array(n);
  // The stored value whose scaled value is lowest (a negative slope flips which end that is).
  const sign = volume.slope < 0 ? -1 : 1;
  let replacement = Infinity;
  for (let i = 0; i < n; i++) {
    const v = sign * source[i]!;
    if (v < replacement && Number.isFinite(v)) replacement = v;
  }
  replacement = Number.isFinite(replacement) ? sign * replacement : 0;
  let largest = 0;
  let fractional = false;
  for (let i = 0; i < n; i++) {
    let v = source[i]!;
    if (!Number.isFinite(v)) v = replacement;
    texels[i] = v;
    const magnitude = Math.abs(v);
    if (magnitude > largest) largest = magnitude;
    if (!fractional && v !== Math.trunc(v)) fractional = true;
  }
  const isInteger = !volume.datatype.startsWith('float');
  const halfIsExact = isInteger && largest <= HALF_FLOAT_EXACT_INTEGER;
  const format: VolumeTextureFormat = floatLinear && !halfIsExact ? 'r32f' : 'r16f';
  const lossy =
    format === 'r16f' ? !halfIsExact : volume.datatype === 'float64' || (isInteger && largest > 2 ** 24);
  return { format, width, height, depth, texels, rawPerTexel: 1, lossy: lossy || (format === 'r16f' && fractional) };
}

/** Whether the first n stored bytes span at most NARROW_UINT8_LEVELS levels. */
function narrowRange(data: Uint8Array, n: number): boolean {
  let min = 255;
  let max = 0;
  for (let i = 0; i < n; i++) {
    const v = data[i]!;
    if (v < min) min = v;
    if (v > max) max = v;
  }
  return max - min <= NARROW_UINT8_LEVELS;
}
