// The GPU ray caster against the CPU reference of the paper's equations, scene by scene.
import { expect } from '@esm-bundle/chai';
import '../../src/brain-volume-viewer.js';
import { expectMatch, expectMismatch, expectNotBlank, mountViewer, saveImage, unmountAll, viewerPixels, TEST_SIZE_PX } from './support/images.js';
import { referenceRender, type ReferenceDefects, type ReferenceScene } from './support/reference-raycaster.js';
import { boxFiltered, edgeVolume, straight, syntheticVolume, tractsFrom, uniformVolume } from './support/synthetic.js';
import { setDisabledExtensionsForTesting } from '../../src/test-hooks.js';
import { SCENES, type Scene } from './support/scenes.js';

const DEFAULTS = { opacity: 6, light: 1, steps: 50 };

function hex(rgb: [number, number, number]): string {
  return `#${rgb.map((c) => Math.round(c * 255).toString(16).padStart(2, '0')).join('')}`;
}

type Renderer = 'webgl2' | 'webgl1';

/** Renders a scene on the GPU through the element. */
async function gpuRender(scene: Scene, renderer: Renderer = 'webgl2', extra: Record<string, string> = {}): Promise<Uint8ClampedArray> {
  const attributes: Record<string, string> = { renderer, ...extra };
  if (scene.window) attributes.window = scene.window.join(' ');
  if (scene.opacity !== undefined) attributes.opacity = String(scene.opacity);
  if (scene.light !== undefined) attributes.light = String(scene.light);
  if (scene.steps !== undefined) attributes.steps = String(scene.steps);
  if (scene.minTractLength !== undefined) attributes['min-tract-length'] = String(scene.minTractLength);
  if (scene.tractOffset) attributes['tract-offset'] = scene.tractOffset.join(' ');
  if (scene.azimuth !== undefined) attributes.azimuth = String(scene.azimuth);
  if (scene.elevation !== undefined) attributes.elevation = String(scene.elevation);
  if (scene.zoom !== undefined) attributes.zoom = String(scene.zoom);
  if (scene.background) attributes.background = hex(scene.background);
  const viewer = mountViewer(attributes);
  if (scene.volume) viewer.volume = scene.volume;
  if (scene.tracts) viewer.tractogram = scene.tracts;
  const pixels = await viewerPixels(viewer);
  expect(viewer.activeRenderer).to.equal(renderer);
  viewer.remove();
  return pixels;
}

function referenceScene(scene: Scene, defects?: ReferenceDefects): ReferenceScene {
  return {
    widthPx: TEST_SIZE_PX,
    heightPx: TEST_SIZE_PX,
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
          },
        }
      : {}),
    ...(scene.tracts
      ? { tracts: { data: scene.tracts, minLengthMm: scene.minTractLength ?? 0, offsetMm: scene.tractOffset ?? [0, 0, 0] } }
      : {}),
    ...(defects ? { defects } : {}),
  };
}

const RENDERERS: Renderer[] = ['webgl2', 'webgl1'];
/** WebGL2 images by scene name, so each WebGL1 image is also compared with its WebGL2 twin. */
const webgl2Images = new Map<string, Uint8ClampedArray>();

for (const renderer of RENDERERS) {
  describe(`GPU ray caster vs the CPU reference (${renderer})`, function () {
    afterEach(unmountAll);

    for (const scene of SCENES) {
      it(`matches the reference: ${scene.name}`, async () => {
        const gpu = await gpuRender(scene, renderer);
        const reference = referenceRender(referenceScene(scene));
        await saveImage(`${scene.name}.${renderer}`, gpu);
        await saveImage(`${scene.name}.reference`, reference);
        expectNotBlank(gpu, scene.name);
        const d = expectMatch(gpu, reference, `${scene.name} (${renderer})`);
        console.log(`${renderer} ${scene.name}: mean ${d.meanAbs.toFixed(3)} max ${d.maxAbs} outliers ${d.outliers}`);
        if (renderer === 'webgl2') webgl2Images.set(scene.name, gpu);
        else if (webgl2Images.has(scene.name)) expectMatch(gpu, webgl2Images.get(scene.name)!, `${scene.name}: WebGL1 vs WebGL2`);
      });
    }

    it('the tolerance catches a half-texel shift, reversed slices, an off-by-one slice and a ray that ignores the fibres', async () => {
      const volumeScene = SCENES[0]!;
      const gpu = await gpuRender(volumeScene, renderer);
      for (const defect of ['halfTexelShift', 'reversedSlices', 'sliceOffByOne'] as const) {
        const defective = referenceRender(referenceScene(volumeScene, { [defect]: true }));
        await saveImage(`${volumeScene.name}.defect-${defect}`, defective);
        const d = expectMismatch(gpu, defective, defect);
        console.log(`${renderer} ${defect}: mean ${d.meanAbs.toFixed(3)} max ${d.maxAbs} outliers ${d.outliers}`);
      }
      const fibreScene = SCENES.find((s) => s.name === 'fibres-in-translucent-volume')!;
      const gpuFibres = await gpuRender(fibreScene, renderer);
      const d = expectMismatch(gpuFibres, referenceRender(referenceScene(fibreScene, { ignoreGeometryDepth: true })), 'ignoreGeometryDepth');
      console.log(`${renderer} ignoreGeometryDepth: mean ${d.meanAbs.toFixed(3)} max ${d.maxAbs} outliers ${d.outliers}`);
    });

    it('a uniform opaque block hides a fibre behind its front face; a faint one lets it show', async () => {
      const block = uniformVolume(0.8);
      const fibre = tractsFrom([straight([-20, 0, -20], [20, 0, 20])]);
      const opaque = { name: 'opaque', volume: block, window: [0, 255] as [number, number], opacity: 60, steps: 64 };
      const faint = { ...opaque, name: 'faint', opacity: 0.5 };
      const opaqueWith = await gpuRender({ ...opaque, tracts: fibre }, renderer);
      const opaqueWithout = await gpuRender(opaque, renderer);
      const faintWith = await gpuRender({ ...faint, tracts: fibre }, renderer);
      const faintWithout = await gpuRender(faint, renderer);
      // Centre pixel: the fibre passes through the volume's centre.
      const centre = ((TEST_SIZE_PX / 2) * TEST_SIZE_PX + TEST_SIZE_PX / 2) * 4;
      const at = (p: Uint8ClampedArray) => [p[centre], p[centre + 1], p[centre + 2]];
      expect(at(opaqueWith), 'opaque volume hides the fibre').to.deep.equal(at(opaqueWithout));
      const faintDelta = at(faintWith).map((v, c) => Math.abs(v! - at(faintWithout)[c]!));
      expect(Math.max(...faintDelta), 'faint volume lets the fibre show').to.be.greaterThan(40);
      expectMatch(faintWith, referenceRender(referenceScene({ ...faint, tracts: fibre })), 'faint block with fibre');
    });
  });
}

describe('WebGL1 mosaic path', function () {
  afterEach(() => {
    setDisabledExtensionsForTesting([]);
    unmountAll();
  });

  it('a tile bleed (sampling without the in-tile clamp) exceeds the tolerance', async () => {
    const scene: Scene = { name: 'edges', volume: edgeVolume(), window: [0, 255], opacity: 3, steps: 64, azimuth: 25, elevation: 15 };
    const gpu = await gpuRender(scene, 'webgl1');
    expectMatch(gpu, referenceRender(referenceScene(scene)), 'edge volume');
    const bleeding = referenceRender(referenceScene(scene, { tileBleed: true }));
    await saveImage('edges.defect-tileBleed', bleeding);
    const d = expectMismatch(gpu, bleeding, 'tile bleed');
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
      expectMatch(gpu, referenceRender(referenceScene(scene)), label);
    });
  }

  it('max-mosaic-size downsamples by a box filter and reports it; the picture matches the filtered volume', async () => {
    const volume = syntheticVolume('uint8', [48, 40, 32], [2, 2, 2]);
    const scene: Scene = { name: 'downsampled', volume, window: [0, 255], opacity: 3, steps: 64, azimuth: 30 };
    const viewer = mountViewer({ renderer: 'webgl1', 'max-mosaic-size': '128', window: '0 255', opacity: '3', steps: '64', azimuth: '30' });
    viewer.volume = volume;
    const gpu = await viewerPixels(viewer);
    const layout = viewer.mosaicLayout!;
    expect(layout.downsample.some((f) => f > 1), `downsampled: ${layout.downsample}`).to.equal(true);
    expect(layout.textureWidth).to.be.at.most(128);
    expect(layout.textureHeight).to.be.at.most(128);
    await saveImage('downsampled.webgl1', gpu);
    const filtered = boxFiltered(volume, 128);
    const filteredReference = referenceRender(referenceScene({ ...scene, volume: filtered }));
    await saveImage('downsampled.reference', filteredReference);
    expectMatch(gpu, filteredReference, 'downsampled mosaic');
    expectMismatch(gpu, referenceRender(referenceScene(scene)), 'downsampled against full resolution');
  });
});
