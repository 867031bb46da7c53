// Colour volumes (src/volume/colour-volume.ts): RGB24 from the fixture (its bytes against the nibabel
// golden), vector volumes recognised by NIfTI's vector intent or the x y z 1 3 shape, interleaved and
// coloured |v| per axis; the intensity (largest channel) and the RGBA8 texels the GPU gets.
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { describe, test } from 'node:test';
import { parseVolume } from '../../../src/loaders/index.js';
import type { Volume } from '../../../src/loaders/types.js';
import { asColourVolume, colourIntensity, colourTexels, isVectorVolume } from '../../../src/volume/colour-volume.js';
import { REPO_ROOT } from '../../helpers/shared-data.js';

const COLOUR = join(REPO_ROOT, 'test', 'fixtures', 'colour');

function vectors(dims: number[], header: Record<string, unknown> = {}): Volume {
  const n = dims[0]! * dims[1]! * dims[2]!;
  const data = new Float32Array(3 * n);
  // Voxel v: (0.5, -0.25, 2) in planes x, y, z (NIfTI order: component planes one after another).
  for (let v = 0; v < n; v++) [data[v], data[n + v], data[2 * n + v]] = [0.5, -0.25, 2];
  data[0] = NaN;
  return { dims, voxelSize: [1, 1, 1], datatype: 'float32', data, slope: 1, inter: 0, affine: [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1], header };
}

describe('colour volumes', () => {
  test('RGB24: the voxel bytes as nibabel reads them become R, G, B of the texels, their largest A', () => {
    const golden = JSON.parse(readFileSync(join(COLOUR, 'colour_fa_rgb24.nii.gz.golden.json'), 'utf8'));
    const volume = asColourVolume(parseVolume(new Uint8Array(readFileSync(join(COLOUR, 'colour_fa_rgb24.nii.gz')))))!;
    assert.equal(volume.components, 3);
    const { texels, rawPerTexel } = colourTexels(volume);
    const intensity = colourIntensity(volume);
    assert.equal(rawPerTexel, 255);
    for (const { index: [i, j, k], rgb } of golden.voxel_samples as { index: number[]; rgb: number[] }[]) {
      const v = i! + 16 * (j! + 16 * k!);
      assert.deepEqual([...texels.subarray(4 * v, 4 * v + 4)], [...rgb, Math.max(...rgb)]);
      assert.equal(intensity.data[v], Math.max(...rgb));
    }
  });

  test('vectors: the vector intent or dims x y z 1 3; interleaved, |v| per axis clamped to 1, NaN as 0', () => {
    assert.equal(isVectorVolume(vectors([2, 2, 2, 1, 3])), true);
    assert.equal(isVectorVolume(vectors([2, 2, 2, 3], { intent_code: 1007 })), true);
    // Three frames of a series are frames, not a vector.
    assert.equal(isVectorVolume(vectors([2, 2, 2, 3])), false);
    const volume = asColourVolume(vectors([2, 2, 2, 1, 3]))!;
    assert.deepEqual(volume.dims, [2, 2, 2]);
    assert.deepEqual([...volume.data.subarray(0, 6)], [0, -0.25, 2, 0.5, -0.25, 2]);
    const { texels, rawPerTexel } = colourTexels(volume);
    assert.equal(rawPerTexel, 1);
    assert.deepEqual([...texels.subarray(4, 8)], [128, 64, 255, 255]);
    assert.deepEqual([...colourIntensity(volume).data.subarray(0, 2)], [2, 2]);
    assert.equal(asColourVolume(vectors([2, 2, 2, 3])), null);
  });
});
