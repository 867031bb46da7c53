// The GPU ray caster against the CPU reference of the paper's equations, scene by scene, on both
// WebGL paths; then every injected defect on every scene (against the WebGL2 picture; the tile bleed,
// WebGL1's own, against the WebGL1 picture): each must exceed the scene's tolerance, except where
// tolerance.ts lists it as uncaught and says why.
import { expect } from '@esm-bundle/chai';
import '../../src/brain-volume-viewer.js';
import {
  expectMatch,
  expectMismatch,
  expectNotBlank,
  expectSameAsGpu,
  mountViewer,
  saveImage,
  unmountAll,
  viewerPixels,
  ENGINE_RASTERISATION,
  TEST_SIZE_PX,
} from './support/images.js';
import { referenceRender } from './support/reference-raycaster.js';
import { expectDefectsCaught } from './support/defects.js';
import { DEFECTS } from './support/tolerance.js';
import { edgeVolume, straight, syntheticVolume, tractsFrom, uniformVolume } from './support/synthetic.js';
import { setDisabledExtensionsForTesting } from '../../src/test-hooks.js';
import { referenceSceneOf, sceneAttributes, SCENES, type Scene } from './support/scenes.js';

type Renderer = 'webgl2' | 'webgl1';

/** Renders a scene on the GPU through the element. */
async function gpuRender(scene: Scene, renderer: Renderer = 'webgl2', extra: Record<string, string> = {}): Promise<Uint8ClampedArray> {
  const viewer = mountViewer({ ...sceneAttributes(scene, renderer), ...extra });
  if (scene.volume) viewer.volume = scene.volume;
  if (scene.tracts) viewer.tractogram = scene.tracts;
  const pixels = await viewerPixels(viewer);
  expect(viewer.activeRenderer).to.equal(renderer);
  viewer.remove();
  return pixels;
}

describe('the engine under test', function () {
  it('has a measured sub-pixel precision and line rule, which the reference models', () => {
    const { subpixelBits, lineRule } = ENGINE_RASTERISATION;
    console.log(`rasterisation: triangle vertices snap to ${subpixelBits} sub-pixel bits; lines by the ${lineRule} rule`);
    // OpenGL ES requires at least 4 bits; the probe tells up to 10.
    expect(subpixelBits).to.be.within(4, 10);
    expect(['diamond', 'rectangle']).to.include(lineRule);
  });
});

const RENDERERS: Renderer[] = ['webgl2', 'webgl1'];
/** WebGL2 images by scene name, so each WebGL1 image is also compared with its WebGL2 twin. */
const webgl2Images = new Map<string, Uint8ClampedArray>();

for (const renderer of RENDERERS) {
  describe(`GPU ray caster vs the CPU reference (${renderer})`, function () {
    afterEach(unmountAll);

    for (const scene of SCENES) {
      it(`matches the reference, and every defect that changes its picture exceeds the tolerance: ${scene.name}`, async () => {
        const gpu = await gpuRender(scene, renderer);
        const reference = referenceRender(referenceSceneOf(scene, renderer));
        await saveImage(`${scene.name}.${renderer}`, gpu);
        await saveImage(`${scene.name}.reference-${renderer}`, reference);
        expectNotBlank(gpu, scene.name);
        const d = expectMatch(gpu, reference, scene.name, `${scene.name} (${renderer})`);
        console.log(`${renderer} ${scene.name}: mean ${d.meanAbs.toFixed(3)} max ${d.maxAbs} outliers ${d.outliers}`);
        if (renderer === 'webgl2') webgl2Images.set(scene.name, gpu);

        // Every defect against the WebGL2 picture; the WebGL1 picture (same tolerance) against its own, the tile bleed.
        await expectDefectsCaught(gpu, referenceSceneOf(scene, renderer), reference, scene.name, `${scene.name}.${renderer}`, renderer === 'webgl2' ? DEFECTS : ['tile-bleed']);
      });
    }

    if (renderer === 'webgl1') {
      it('WebGL1 draws every scene like WebGL2', async () => {
        for (const scene of SCENES) {
          const gpu = await gpuRender(scene, 'webgl1');
          const twin = webgl2Images.get(scene.name) ?? (await gpuRender(scene, 'webgl2'));
          expectSameAsGpu(gpu, twin, 'webgl1-vs-webgl2', `${scene.name}: WebGL1 vs WebGL2`);
        }
      });
    }

    it('a uniform opaque block hides a fibre behind its front face; a faint one lets it show', async () => {
      const block = uniformVolume(0.8);
      const fibre = tractsFrom([straight([-20, 0, -20], [20, 0, 20])]);
      const opaque: Scene = { name: 'opaque-block', volume: block, window: [0, 255], opacity: 60, steps: 64 };
      const faint: Scene = { ...opaque, name: 'faint-block', opacity: 0.5 };
      for (const scene of [opaque, faint]) {
        const withFibre = { ...scene, name: `${scene.name}-fibre`, tracts: fibre };
        for (const s of [scene, withFibre]) {
          const gpu = await gpuRender(s, renderer);
          await saveImage(`${s.name}.${renderer}`, gpu);
          expectMatch(gpu, referenceRender(referenceSceneOf(s, renderer)), s.name, `${s.name} (${renderer})`);
        }
      }
      // The reference itself says what the two must show at the centre, where the fibre crosses.
      const centre = ((TEST_SIZE_PX / 2) * TEST_SIZE_PX + TEST_SIZE_PX / 2) * 4;
      const at = (p: Uint8ClampedArray) => [p[centre]!, p[centre + 1]!, p[centre + 2]!];
      const ref = (s: Scene) => at(referenceRender(referenceSceneOf(s, renderer)));
      expect(ref({ ...opaque, tracts: fibre }), 'opaque volume hides the fibre').to.deep.equal(ref(opaque));
      const faintDelta = ref({ ...faint, tracts: fibre }).map((v, c) => Math.abs(v - ref(faint)[c]!));
      expect(Math.max(...faintDelta), 'faint volume lets the fibre show').to.be.greaterThan(40);
    });
  });
}

describe('WebGL1 mosaic path', function () {
  afterEach(() => {
    setDisabledExtensionsForTesting([]);
    unmountAll();
  });

  it('a tile bleed (sampling without the in-tile clamp) exceeds the tolerance on a volume bright at its slice edges', async () => {
    const scene: Scene = { name: 'edge-volume', volume: edgeVolume(), window: [0, 255], opacity: 3, steps: 64, azimuth: 25, elevation: 15 };
    const gpu = await gpuRender(scene, 'webgl1');
    const reference = referenceRender(referenceSceneOf(scene, 'webgl1'));
    await saveImage('edge-volume.webgl1', gpu);
    expectMatch(gpu, reference, scene.name, 'edge volume (webgl1)');
    const bleeding = referenceRender(referenceSceneOf(scene, 'webgl1', { tileBleed: true }));
    await saveImage('edge-volume.defect-tile-bleed', bleeding);
    const d = expectMismatch(gpu, bleeding, scene.name, 'tile bleed');
    console.log(`tileBleed: mean ${d.meanAbs.toFixed(3)} max ${d.maxAbs} outliers ${d.outliers}`);
  });

  for (const [label, disabled] of [
    ['without WEBGL_depth_texture (depth packed into RGBA8)', ['WEBGL_depth_texture']],
    ['without OES_element_index_uint (16-bit indices in chunks)', ['OES_element_index_uint']],
    ['without float render targets (exit by the slab test)', ['WEBGL_color_buffer_float', 'EXT_color_buffer_half_float']],
    ['with mediump fragment shaders', ['highp']],
  ] as const) {
    it(`matches the reference ${label}`, async () => {
      setDisabledExtensionsForTesting(disabled);
      const scene = SCENES.find((s) => s.name === 'fibres-in-translucent-volume')!;
      const gpu = await gpuRender(scene, 'webgl1');
      await saveImage(`fallback-${disabled.join('-')}`, gpu);
      expectMatch(gpu, referenceRender(referenceSceneOf(scene, 'webgl1')), scene.name, `${scene.name} ${label}`);
    });
  }

  it('max-mosaic-size downsamples by a box filter and reports it; the picture matches the box-filtered reference', async () => {
    // Not divisible by the factors: the last block of each axis is partial.
    const volume = syntheticVolume('uint8', [47, 39, 31], [2, 2, 2]);
    const scene: Scene = { name: 'downsampled', volume, window: [0, 255], opacity: 3, steps: 64, azimuth: 30 };
    const viewer = mountViewer({ ...sceneAttributes(scene, 'webgl1'), 'max-mosaic-size': '128' });
    viewer.volume = volume;
    const gpu = await viewerPixels(viewer);
    const layout = viewer.mosaicLayout!;
    // docs/architecture.md's rule for 47×39×31 in 128²: of the balanced factors that fit, 2×2×2 keeps the most voxels.
    expect(layout.downsample, 'box-filter factors').to.deep.equal([2, 2, 2]);
    expect(layout.textureWidth).to.be.at.most(128);
    expect(layout.textureHeight).to.be.at.most(128);
    await saveImage('downsampled.webgl1', gpu);
    const filtered = referenceRender(referenceSceneOf(scene, 'webgl1', undefined, layout.downsample));
    await saveImage('downsampled.reference', filtered);
    expectMatch(gpu, filtered, 'downsampled', 'downsampled mosaic');
    expectMismatch(gpu, referenceRender(referenceSceneOf(scene, 'webgl1')), 'downsampled', 'downsampled against full resolution');
  });
});
