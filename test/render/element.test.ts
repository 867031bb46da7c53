// The element's contract: URL loading and events, errors that keep the scene, aborts, sliders that
// upload nothing, teardown that frees the GPU, and input handling.
import { expect } from '@esm-bundle/chai';
import { BrainVolumeViewer } from '../../src/brain-volume-viewer.js';
import { GpuContext } from '../../src/render/gpu-context.js';
import type { ErrorEventDetail } from '../../src/events.js';
import { difference, expectMatch, expectMismatch, mountViewer, saveImage, unmountAll, viewerPixels, TEST_SIZE_PX } from './support/images.js';
import { referenceRender, type ReferenceScene } from './support/reference-raycaster.js';
import type { Tractogram, Volume } from '../../src/loaders/types.js';
import { straight, syntheticVolume, tractsFrom } from './support/synthetic.js';

const FIXTURES = '/test/fixtures';

/** The reference of a viewer at the element's defaults (opacity 6, light 1, 50 steps, front view). */
function defaultScene(volume: Volume, window: { min: number; max: number }, tracts?: Tractogram, extra: Partial<ReferenceScene> = {}): ReferenceScene {
  return {
    widthPx: TEST_SIZE_PX,
    heightPx: TEST_SIZE_PX,
    pose: { azimuthDeg: 0, elevationDeg: 0, zoom: 1 },
    background: [0, 0, 0],
    volume: { data: volume, window, opacity: 6, light: 1, steps: 50 },
    ...(tracts ? { tracts: { data: tracts, minLengthMm: 0, offsetMm: [0, 0, 0] as [number, number, number] } } : {}),
    ...extra,
  };
}

/** docs/api.md's default window for the 0/1 brain mask: its 0.5 %–99.5 % range, all of it (no cal_min/cal_max). */
const MASK_WINDOW = { min: 0, max: 1 };

function nextEvent<T>(target: EventTarget, type: string): Promise<CustomEvent<T>> {
  return new Promise((resolve) => target.addEventListener(type, (e) => resolve(e as CustomEvent<T>), { once: true }));
}

describe('<brain-volume-viewer> element', function () {
  afterEach(unmountAll);

  it('loads a NIfTI and a TRK by URL, firing progress, load and render', async () => {
    const viewer = mountViewer();
    const events: string[] = [];
    for (const type of ['progress', 'load', 'render', 'error']) {
      viewer.addEventListener(type, (e) => events.push(`${type}:${(e as CustomEvent).detail.layer ?? ''}`));
    }
    viewer.src = `${FIXTURES}/mni152_brain_mask_2mm.nii.gz`;
    viewer.tracts = `${FIXTURES}/nibabel_standard.trk`;
    const pixels = await viewerPixels(viewer);
    expect(events).to.include.members(['progress:volume', 'load:volume', 'progress:tracts', 'load:tracts', 'render:']);
    expect(events.some((e) => e.startsWith('error'))).to.equal(false);
    expect(viewer.volume?.dims).to.deep.equal([99, 117, 95]);
    expect(viewer.tractogram?.offsets.length).to.equal(121);
    expect(viewer.activeRenderer).to.equal('webgl2');
    const reference = referenceRender(defaultScene(viewer.volume!, MASK_WINDOW, viewer.tractogram!));
    await saveImage('mask-and-trk.gpu', pixels);
    await saveImage('mask-and-trk.reference', reference);
    expectMatch(pixels, reference, 'mask-and-trk', 'mask volume and TRK by URL');
  });

  for (const [what, attribute, file, code] of [
    ['a truncated .nii.gz', 'src', 'bad/truncated_half.nii.gz', 'truncated'],
    ['an HTML page named .nii', 'src', 'bad/not_a_volume.nii', 'bad-magic'],
    ['a missing volume', 'src', 'bad/does-not-exist.nii.gz', 'http-404'],
    ['a truncated .trk', 'tracts', 'bad/truncated_records.trk', 'truncated'],
  ] as const) {
    it(`${what} fires error ${code} and leaves the previous scene drawn`, async () => {
      const viewer = mountViewer({ src: `${FIXTURES}/mni152_brain_mask_2mm.nii.gz`, tracts: `${FIXTURES}/nibabel_standard.trk` });
      const before = await viewerPixels(viewer);
      const volumeBefore = viewer.volume;
      const failed = nextEvent<ErrorEventDetail>(viewer, 'error');
      viewer.setAttribute(attribute, `${FIXTURES}/${file}`);
      const { detail } = await failed;
      expect(detail.code).to.equal(code);
      expect(detail.layer).to.equal(attribute === 'src' ? 'volume' : 'tracts');
      expect(detail.url).to.contain(file);
      expect(detail.message.length).to.be.greaterThan(20);
      const after = await viewerPixels(viewer);
      expect(viewer.volume).to.equal(volumeBefore);
      // An invariant, not a picture check: the failed load changes no pixel (the first test compares this scene with the reference).
      expect(difference(before, after).maxAbs, 'picture unchanged').to.equal(0);
      // Still usable: a good file loads afterwards.
      viewer.src = `${FIXTURES}/mni152_brain_mask_2mm.nii.gz?again`;
      await nextEvent(viewer, 'load');
    });
  }

  it('setting src while a load runs aborts the first one', async () => {
    const viewer = mountViewer();
    const loads: string[] = [];
    viewer.addEventListener('load', (e) => loads.push(e.detail.url));
    viewer.src = '/shared-data/volumes/mni152_t1_2mm_float32.nii';
    await new Promise((r) => setTimeout(r, 0));
    viewer.src = `${FIXTURES}/mni152_brain_mask_2mm.nii.gz`;
    await viewer.renderComplete;
    expect(loads).to.deep.equal([`${FIXTURES}/mni152_brain_mask_2mm.nii.gz`]);
    expect(viewer.volume?.datatype).to.equal('uint8');
  });

  describe('minimum tract length and tract offset', () => {
    // x off the pixel grid: a line exactly on a pixel edge may go either way on a GPU.
    const tracts = tractsFrom([
      straight([-20.3, 0, -30], [-20.3, 0, 30]), // 60 mm
      straight([0.4, 0, -20], [0.4, 0, 20]), // 40 mm
      straight([20.2, 0, -15], [20.2, 0, 15]), // 30 mm
    ]);
    const volume = syntheticVolume('uint8');
    const scene = (minLengthMm: number, offsetMm: [number, number, number]): ReferenceScene => ({
      widthPx: TEST_SIZE_PX,
      heightPx: TEST_SIZE_PX,
      pose: { azimuthDeg: 0, elevationDeg: 0, zoom: 1 },
      background: [0, 0, 0],
      volume: { data: volume, window: { min: 0, max: 255 }, opacity: 1, light: 1, steps: 50 },
      tracts: { data: tracts, minLengthMm, offsetMm },
    });
    const KEY = 'tract-length-offset';

    it('hide tracts shorter than the minimum and move all of them by the offset, without uploading anything', async () => {
      const viewer = mountViewer({ window: '0 255', opacity: '1' });
      viewer.volume = volume;
      viewer.tractogram = tracts;
      expectMatch(await viewerPixels(viewer), referenceRender(scene(0, [0, 0, 0])), KEY, 'all tracts');

      const gl = GpuContext.live().find((c) => c.kind === 'webgl2')!.gl as WebGL2RenderingContext;
      let uploads = 0;
      for (const name of ['bufferData', 'bufferSubData', 'texImage2D', 'texImage3D', 'texSubImage3D'] as const) {
        const original = (gl[name] as (...args: unknown[]) => void).bind(gl);
        (gl as unknown as Record<string, unknown>)[name] = (...args: unknown[]) => {
          uploads++;
          original(...args);
        };
      }
      const resourcesBefore = viewer.gpuResources;

      viewer.minTractLength = 35;
      const filtered = await viewerPixels(viewer);
      expectMatch(filtered, referenceRender(scene(35, [0, 0, 0])), KEY, 'min length 35');
      expectMismatch(filtered, referenceRender(scene(0, [0, 0, 0])), KEY, 'min length 35 against all tracts');

      viewer.minTractLength = 50;
      expectMatch(await viewerPixels(viewer), referenceRender(scene(50, [0, 0, 0])), KEY, 'min length 50');

      viewer.setAttribute('tract-offset', '8 0 -6');
      const moved = await viewerPixels(viewer);
      expectMatch(moved, referenceRender(scene(50, [8, 0, -6])), KEY, 'offset');
      expectMismatch(moved, referenceRender(scene(50, [0, 0, 0])), KEY, 'offset against no offset');

      expect(uploads, 'buffer/texture uploads while moving the sliders').to.equal(0);
      expect(viewer.gpuResources).to.deep.equal(resourcesBefore);
    });
  });

  it('renderComplete after a property change gives the new picture', async () => {
    const viewer = mountViewer({ window: '0 255' });
    const volume = syntheticVolume('uint8');
    viewer.volume = volume;
    const window = { min: 0, max: 255 };
    const front = await viewerPixels(viewer);
    expectMatch(front, referenceRender(defaultScene(volume, window)), 'property-change', 'front view');
    viewer.azimuth = 90;
    const side = await viewerPixels(viewer);
    const sideScene = defaultScene(volume, window, undefined, { pose: { azimuthDeg: 90, elevationDeg: 0, zoom: 1 } });
    expectMatch(side, referenceRender(sideScene), 'property-change', 'after azimuth = 90');
    expectMismatch(side, referenceRender(defaultScene(volume, window)), 'property-change', 'after azimuth = 90, against the front view');
    viewer.azimuth = 0;
    expect(difference(front, await viewerPixels(viewer)).maxAbs, 'back at azimuth 0: the same picture').to.equal(0);
  });

  it('removing the element frees every GPU resource it made', async () => {
    const base = BrainVolumeViewer.pageGpuResources;
    const viewer = mountViewer({ window: '0 255' });
    const volume = syntheticVolume('int16');
    const tracts = tractsFrom([straight([-20.3, 0, -25], [20.4, 0, 25])]);
    viewer.volume = volume;
    viewer.tractogram = tracts;
    await viewer.renderComplete;
    const live = BrainVolumeViewer.pageGpuResources;
    expect(live.textures).to.be.greaterThan(base.textures);
    expect(live.buffers).to.be.greaterThan(base.buffers);
    expect(live.bytes).to.be.greaterThan(base.bytes + 40 * 32 * 24 * 2);
    viewer.remove();
    expect(BrainVolumeViewer.pageGpuResources).to.deep.equal(base);
    expect(viewer.gpuResources.bytes).to.equal(0);
    // Back on the page, it rebuilds from the data it kept.
    document.body.append(viewer);
    expectMatch(await viewerPixels(viewer), referenceRender(defaultScene(volume, { min: 0, max: 255 }, tracts)), 're-attached', 're-attached');
    expect(BrainVolumeViewer.pageGpuResources).to.deep.equal(live);
  });

  it('orbits with arrow keys and zooms with the wheel only while focused', async () => {
    const viewer = mountViewer();
    await viewer.updateComplete;
    const wheel = () => viewer.dispatchEvent(new WheelEvent('wheel', { deltaY: -100, bubbles: true, cancelable: true, composed: true }));
    expect(wheel(), 'an unfocused viewer leaves the wheel to the page').to.equal(true);
    expect(viewer.zoom).to.equal(1);
    viewer.focus();
    expect(wheel(), 'a focused viewer takes the wheel').to.equal(false);
    expect(viewer.zoom).to.be.greaterThan(1);
    viewer.dispatchEvent(new KeyboardEvent('keydown', { key: 'ArrowRight', bubbles: true }));
    expect(viewer.azimuth).to.equal(5);
    viewer.dispatchEvent(new KeyboardEvent('keydown', { key: 'ArrowUp', bubbles: true }));
    expect(viewer.elevation).to.equal(5);
    viewer.dispatchEvent(new KeyboardEvent('keydown', { key: '-', bubbles: true }));
    expect(viewer.zoom, 'wheel in then - out').to.be.closeTo(1, 1e-9);
  });
});
