// render-mode and colormap of the volume (issue 15): maximum and minimum intensity projections
// against the CPU reference's projection of the same samples, on both paths (one bright or dark voxel
// in a uniform block is where it projects from every side, and the fibres keep their depth); the
// paper's compositing with Vrgb from the `hot` colour map against the reference, and on the slices.
import { expect } from '@esm-bundle/chai';
import '../../src/brain-volume-viewer.js';
import type { Volume } from '../../src/loaders/types.js';
import { expectMatch, expectMismatch, mountViewer, pixelAt, saveImage, unmountAll, viewerPixels, TEST_SIZE_PX } from './support/images.js';
import { projectToPixel, referenceRender, type ReferenceScene } from './support/reference-raycaster.js';
import { straight, syntheticVolume, tractsFrom, uniformVolume } from './support/synthetic.js';

type P = [number, number, number];
type Renderer = 'webgl2' | 'webgl1';

/** A uniform 16³ block of `base` (0..1) with voxel `at` set to `marker`. */
function blockWithMarker(base: number, marker: number, at: P): Volume {
  const volume = uniformVolume(base);
  const [nx, ny] = volume.dims;
  (volume.data as Uint8Array)[at[0] + nx! * (at[1] + ny! * at[2])] = Math.round(marker * 255);
  return volume;
}

/** RAS+ mm of voxel `at`. */
function voxelMm(volume: Volume, at: P): P {
  const a = volume.affine;
  return [0, 1, 2].map((r) => a[4 * r]! * at[0] + a[4 * r + 1]! * at[1] + a[4 * r + 2]! * at[2] + a[4 * r + 3]!) as P;
}

const POSES = [
  { azimuthDeg: 0, elevationDeg: 0, zoom: 1 },
  { azimuthDeg: 90, elevationDeg: 0, zoom: 1 },
  { azimuthDeg: 200, elevationDeg: 30, zoom: 1 },
  { azimuthDeg: -60, elevationDeg: -70, zoom: 1 },
];
const MARKER: P = [11, 4, 9];
const FIBRE = tractsFrom([straight([-30, 10, -25], [30, 10, 25])]);

describe('render-mode and colormap', () => {
  afterEach(unmountAll);

  for (const renderer of ['webgl2', 'webgl1'] as Renderer[]) {
    for (const mode of ['mip', 'minip'] as const) {
      it(`${renderer}: ${mode} of a block with one ${mode === 'mip' ? 'bright' : 'dark'} voxel matches the reference from every side`, async () => {
        const volume = mode === 'mip' ? blockWithMarker(0.2, 1, MARKER) : blockWithMarker(0.8, 0, MARKER);
        const viewer = mountViewer({ renderer, 'render-mode': mode, window: '0 255', steps: '128', light: '1' });
        viewer.volume = volume;
        viewer.tractogram = FIBRE;
        for (const pose of POSES) {
          viewer.azimuth = pose.azimuthDeg;
          viewer.elevation = pose.elevationDeg;
          const gpu = await viewerPixels(viewer);
          const scene: ReferenceScene = {
            widthPx: TEST_SIZE_PX,
            heightPx: TEST_SIZE_PX,
            pose,
            background: [0, 0, 0],
            volume: { data: volume, window: { min: 0, max: 255 }, opacity: 6, light: 1, steps: 128, projection: mode, ...(renderer === 'webgl1' ? { mosaic: { factors: [1, 1, 1] as [number, number, number] } } : {}) },
            tracts: { data: FIBRE, minLengthMm: 0, offsetMm: [0, 0, 0] },
          };
          const label = `${mode} ${renderer} az ${pose.azimuthDeg} el ${pose.elevationDeg}`;
          await saveImage(`projection-${mode}.${renderer}.az${pose.azimuthDeg}`, gpu);
          expectMatch(gpu, referenceRender(scene), 'projection', label);
          // The paper's compositing of the same samples is another picture.
          const { projection: _, ...composite } = scene.volume!;
          expectMismatch(gpu, referenceRender({ ...scene, volume: composite }), 'projection', `${label}: composited instead`);
          // The marker is where it projects (within a pixel): far brighter (darker) than the block's 51 (204).
          const [mx, my] = projectToPixel(scene, voxelMm(volume, MARKER))!.map(Math.floor) as [number, number];
          const around = [-1, 0, 1].flatMap((dy) => [-1, 0, 1].map((dx) => pixelAt(gpu, TEST_SIZE_PX, mx + dx, my + dy)[0]));
          if (mode === 'mip') expect(Math.max(...around), `${label}: the bright voxel at (${mx}, ${my})`).to.be.above(200);
          else expect(Math.min(...around), `${label}: the dark voxel at (${mx}, ${my})`).to.be.below(60);
        }
      });
    }
  }

  for (const renderer of ['webgl2', 'webgl1'] as Renderer[]) {
    it(`${renderer}: colormap="hot" gives each sample its colour (Vrgb of equation 2), as the reference composes it`, async () => {
      const volume = syntheticVolume('uint8');
      const pose = { azimuthDeg: 30, elevationDeg: 15, zoom: 1 };
      const viewer = mountViewer({ renderer, colormap: 'hot', window: '0 255', opacity: '3', steps: '64', azimuth: '30', elevation: '15' });
      viewer.volume = volume;
      const gpu = await viewerPixels(viewer);
      await saveImage(`colormap-hot.${renderer}`, gpu);
      const scene: ReferenceScene = {
        widthPx: TEST_SIZE_PX,
        heightPx: TEST_SIZE_PX,
        pose,
        background: [0, 0, 0],
        volume: { data: volume, window: { min: 0, max: 255 }, opacity: 3, light: 1, steps: 64, colormap: 'hot', ...(renderer === 'webgl1' ? { mosaic: { factors: [1, 1, 1] as [number, number, number] } } : {}) },
      };
      expectMatch(gpu, referenceRender(scene), 'projection', `hot ${renderer}`);
      const { colormap: _, ...grey } = scene.volume!;
      expectMismatch(gpu, referenceRender({ ...scene, volume: grey }), 'projection', `hot ${renderer}: grey instead`);
      // The slices take the same map: hot has red >= green >= blue everywhere, and the slice is not grey.
      viewer.hideVolume = true;
      viewer.showSlices = 'axial';
      const slice = await viewerPixels(viewer);
      let coloured = 0;
      for (let p = 0; p < slice.length; p += 4) {
        const [r, g, b] = [slice[p]!, slice[p + 1]!, slice[p + 2]!];
        expect(r + 1 >= g && g + 1 >= b, `pixel ${p / 4}: ${r} ${g} ${b}`).to.equal(true);
        if (r - b > 40) coloured++;
      }
      expect(coloured, 'hot-coloured slice pixels').to.be.greaterThan(500);
    });
  }
});
