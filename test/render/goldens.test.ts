// Golden images: every scene of the render suite, and scenes of real data with surfaces, curvature,
// the network and a translucent layer, compared with the PNGs in test/render/goldens/ (one per scene,
// the same for every engine and for both WebGL paths) within the one tolerance of
// support/tolerance.ts. The CPU reference (raycast.test.ts) says the pictures are right; the goldens
// catch any later change of the picture, including in what the reference does not model (meshes,
// lighting, labels). Regenerate on purpose: rm the file, then BVV_UPDATE_GOLDENS=1 npm test.
import '../../src/brain-volume-viewer.js';
import { expectGolden, mountViewer, saveImage, unmountAll, viewerPixels } from './support/images.js';
import { SCENES, type Scene } from './support/scenes.js';

const DATA = '/shared-data';

function hex(rgb: [number, number, number]): string {
  return `#${rgb.map((c) => Math.round(c * 255).toString(16).padStart(2, '0')).join('')}`;
}

function attributesOf(scene: Scene, renderer: string): Record<string, string> {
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

  for (const renderer of ['webgl2', 'webgl1']) {
    for (const scene of SCENES) {
      it(`${scene.name} (${renderer}) matches its golden`, async () => {
        const viewer = mountViewer(attributesOf(scene, renderer));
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
