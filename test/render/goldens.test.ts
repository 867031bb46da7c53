// Golden images, the second net: every scene of the render suite, and scenes of real data with
// surfaces, curvature, the network and a translucent layer, compared with the PNGs in
// test/render/goldens/ (one per scene, the same for every engine and for both WebGL paths) within
// GPU_TOLERANCE of support/tolerance.ts. The CPU reference (raycast.test.ts, meshes.test.ts, which
// draw the same scenes) says the pictures are right; the goldens catch any later change of the
// picture, at the engine's own precision. Regenerate on purpose: rm the file, then
// BVV_UPDATE_GOLDENS=1 npm test.
import '../../src/brain-volume-viewer.js';
import { expectGolden, mountViewer, saveImage, unmountAll, viewerPixels } from './support/images.js';
import { sceneAttributes, SCENES } from './support/scenes.js';

const DATA = '/shared-data';

/** Scenes of the reference data, by URL. */
const DATA_SCENES: { name: string; attributes: Record<string, string> }[] = [
  {
    name: 'mni2mm-pial-curv-network',
    attributes: {
      src: `${DATA}/volumes/mni152_t1_2mm_float32.nii`,
      surfaces: `${DATA}/surfaces/lh.pial ${DATA}/surfaces/rh.pial`,
      overlays: `${DATA}/surfaces/lh.curv ${DATA}/surfaces/rh.curv`,
      network: `${DATA}/connectome/synthetic_10k_dosenbach68.json`,
      azimuth: '-60',
      elevation: '20',
    },
  },
  {
    name: 'mni2mm-translucent-pial',
    attributes: {
      src: `${DATA}/volumes/mni152_t1_2mm_float32.nii`,
      surfaces: `${DATA}/surfaces/lh.pial`,
      'surface-opacity': '0.4',
      network: `${DATA}/connectome/synthetic_10k_dosenbach68.json`,
      azimuth: '90',
    },
  },
];

describe('golden images', function () {
  afterEach(unmountAll);

  for (const renderer of ['webgl2', 'webgl1'] as const) {
    for (const scene of SCENES) {
      it(`${scene.name} (${renderer}) matches its golden`, async () => {
        const viewer = mountViewer(sceneAttributes(scene, renderer));
        if (scene.volume) viewer.volume = scene.volume;
        if (scene.tracts) viewer.tractogram = scene.tracts;
        const pixels = await viewerPixels(viewer);
        await saveImage(`golden-${scene.name}.${renderer}`, pixels);
        await expectGolden(`scene-${scene.name}`, pixels);
      });
    }
    for (const scene of DATA_SCENES) {
      it(`${scene.name} (${renderer}) matches its golden`, async () => {
        const viewer = mountViewer({ renderer, ...scene.attributes });
        const pixels = await viewerPixels(viewer);
        await saveImage(`golden-${scene.name}.${renderer}`, pixels);
        await expectGolden(scene.name, pixels);
      });
    }
  }
});
