// The GPU ray caster against the CPU reference of the paper's equations, scene by scene.
import { expect } from '@esm-bundle/chai';
import '../../src/brain-volume-viewer.js';
import { expectMatch, expectMismatch, expectNotBlank, mountViewer, saveImage, unmountAll, viewerPixels, TEST_SIZE_PX } from './support/images.js';
import { referenceRender, type ReferenceDefects, type ReferenceScene } from './support/reference-raycaster.js';
import { straight, syntheticVolume, tractsFrom, uniformVolume } from './support/synthetic.js';
import type { Tractogram, Volume } from '../../src/loaders/types.js';

interface Scene {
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

const DEFAULTS = { opacity: 6, light: 1, steps: 50 };

function hex(rgb: [number, number, number]): string {
  return `#${rgb.map((c) => Math.round(c * 255).toString(16).padStart(2, '0')).join('')}`;
}

/** Renders a scene on the GPU through the element. */
async function gpuRender(scene: Scene): Promise<Uint8ClampedArray> {
  const attributes: Record<string, string> = {};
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
  expect(viewer.activeRenderer).to.equal('webgl2');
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

describe('GPU ray caster vs the CPU reference (WebGL2)', function () {
  afterEach(unmountAll);

  for (const scene of SCENES) {
    it(`matches the reference: ${scene.name}`, async () => {
      const gpu = await gpuRender(scene);
      const reference = referenceRender(referenceScene(scene));
      await saveImage(`${scene.name}.gpu`, gpu);
      await saveImage(`${scene.name}.reference`, reference);
      expectNotBlank(gpu, scene.name);
      const d = expectMatch(gpu, reference, scene.name);
      console.log(`${scene.name}: mean ${d.meanAbs.toFixed(3)} max ${d.maxAbs} outliers ${d.outliers}`);
    });
  }

  it('the tolerance catches a half-texel shift, reversed slices, an off-by-one slice and a ray that ignores the fibres', async () => {
    const volumeScene = SCENES[0]!;
    const gpu = await gpuRender(volumeScene);
    for (const defect of ['halfTexelShift', 'reversedSlices', 'sliceOffByOne'] as const) {
      const defective = referenceRender(referenceScene(volumeScene, { [defect]: true }));
      await saveImage(`${volumeScene.name}.defect-${defect}`, defective);
      const d = expectMismatch(gpu, defective, defect);
      console.log(`${defect}: mean ${d.meanAbs.toFixed(3)} max ${d.maxAbs} outliers ${d.outliers}`);
    }
    const fibreScene = SCENES.find((s) => s.name === 'fibres-in-translucent-volume')!;
    const gpuFibres = await gpuRender(fibreScene);
    const d = expectMismatch(gpuFibres, referenceRender(referenceScene(fibreScene, { ignoreGeometryDepth: true })), 'ignoreGeometryDepth');
    console.log(`ignoreGeometryDepth: mean ${d.meanAbs.toFixed(3)} max ${d.maxAbs} outliers ${d.outliers}`);
  });

  it('a uniform opaque block hides a fibre behind its front face; a faint one lets it show', async () => {
    const block = uniformVolume(0.8);
    const fibre = tractsFrom([straight([-20, 0, -20], [20, 0, 20])]);
    const opaque = { name: 'opaque', volume: block, window: [0, 255] as [number, number], opacity: 60, steps: 64 };
    const faint = { ...opaque, name: 'faint', opacity: 0.5 };
    const opaqueWith = await gpuRender({ ...opaque, tracts: fibre });
    const opaqueWithout = await gpuRender(opaque);
    const faintWith = await gpuRender({ ...faint, tracts: fibre });
    const faintWithout = await gpuRender(faint);
    // Centre pixel: the fibre passes through the volume's centre.
    const centre = ((TEST_SIZE_PX / 2) * TEST_SIZE_PX + TEST_SIZE_PX / 2) * 4;
    const at = (p: Uint8ClampedArray) => [p[centre], p[centre + 1], p[centre + 2]];
    expect(at(opaqueWith), 'opaque volume hides the fibre').to.deep.equal(at(opaqueWithout));
    const faintDelta = at(faintWith).map((v, c) => Math.abs(v! - at(faintWithout)[c]!));
    expect(Math.max(...faintDelta), 'faint volume lets the fibre show').to.be.greaterThan(40);
    expectMatch(faintWith, referenceRender(referenceScene({ ...faint, tracts: fibre })), 'faint block with fibre');
  });
});
