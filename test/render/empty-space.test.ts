// Empty-space skipping (and the two-samples-an-iteration loop inside non-empty bricks, which only
// runs with it) must not change the picture: every scene is drawn with the brick grid in use
// and without it, and the two images may differ by at most one level per channel (floating point).
// A grid that marks every brick empty must blank the volume, which shows the grid is really read;
// a leap one brick too far, or an occupied box one brick too small, must change the picture.
import { expect } from '@esm-bundle/chai';
import '../../src/brain-volume-viewer.js';
import { setEmptySpaceSkippingForTesting, type EmptySpaceSkipping } from '../../src/test-hooks.js';
import { difference, expectMatch, mountViewer, saveImage, unmountAll, viewerPixels, TEST_SIZE_PX } from './support/images.js';
import { referenceRender, type ReferenceScene } from './support/reference-raycaster.js';
import { referenceSceneOf, SCENES } from './support/scenes.js';
import { referenceOfViewer } from './support/viewer-reference.js';

/** What skipping may change: no pixel by more than 1/255 (the bound). */
const SKIP_MAX_LEVELS = 1;
const MNI = '/shared-data/volumes/mni_icbm152_t1_tal_nlin_sym_09a_converted.nii.gz';

let lastReference: ReferenceScene | null = null;

async function render(mode: EmptySpaceSkipping, setup: (viewer: ReturnType<typeof mountViewer>) => void, attributes: Record<string, string>): Promise<Uint8ClampedArray> {
  setEmptySpaceSkippingForTesting(mode);
  const viewer = mountViewer({ renderer: 'webgl2', ...attributes });
  setup(viewer);
  const pixels = await viewerPixels(viewer);
  lastReference = referenceOfViewer(viewer, TEST_SIZE_PX, TEST_SIZE_PX);
  viewer.remove();
  return pixels;
}

function expectSame(skipped: Uint8ClampedArray, full: Uint8ClampedArray, label: string): void {
  const d = difference(skipped, full);
  console.log(`skipping ${label}: max ${d.maxAbs} mean ${d.meanAbs.toFixed(4)}`);
  expect(d.maxAbs, `${label}: largest change by skipping`).to.be.at.most(SKIP_MAX_LEVELS);
}

describe('empty-space skipping (WebGL2)', function () {
  afterEach(() => {
    setEmptySpaceSkippingForTesting('on');
    unmountAll();
  });

  for (const scene of SCENES.filter((s) => s.volume)) {
    it(`changes no pixel: ${scene.name}`, async () => {
      const attributes: Record<string, string> = {};
      if (scene.window) attributes.window = scene.window.join(' ');
      for (const key of ['opacity', 'light', 'steps', 'azimuth', 'elevation', 'zoom'] as const) {
        if (scene[key] !== undefined) attributes[key] = String(scene[key]);
      }
      const setup = (viewer: ReturnType<typeof mountViewer>) => {
        viewer.volume = scene.volume!;
        if (scene.tracts) viewer.tractogram = scene.tracts;
      };
      const skipped = await render('on', setup, attributes);
      const full = await render('off', setup, attributes);
      expectMatch(skipped, referenceRender(referenceSceneOf(scene, 'webgl2')), scene.name, `${scene.name} with skipping`);
      expectSame(skipped, full, scene.name);
    });
  }

  it('changes no pixel of the MNI T1 at one sample per voxel, with a translucent surface crossing it', async () => {
    const attributes = {
      src: MNI,
      steps: '233',
      azimuth: '35',
      elevation: '20',
      surfaces: '/shared-data/surfaces/lh.pial',
      'surface-opacity': '0.4',
    };
    const skipped = await render('on', () => {}, attributes);
    const full = await render('off', () => {}, attributes);
    await saveImage('mni-skipping-on', skipped);
    await saveImage('mni-skipping-off', full);
    // The reference: the MNI T1 at its default window with the pial surface at opacity 0.4.
    const reference = referenceRender(lastReference!);
    await saveImage('mni-skipping.reference', reference);
    expectMatch(skipped, reference, 'mni1mm-translucent-pial', 'MNI T1 + translucent surface, skipping');
    expectSame(skipped, full, 'MNI T1 + translucent surface');
  });

  it('changes no pixel of the paper T1 at one sample per voxel (the ray caster without layers, two samples an iteration)', async () => {
    const attributes = { src: '/shared-data/paper/orig_T1_256.nii.gz', steps: '256', azimuth: '-40', elevation: '25', opacity: '4' };
    const skipped = await render('on', () => {}, attributes);
    const full = await render('off', () => {}, attributes);
    await saveImage('paper-skipping-on', skipped);
    expectMatch(skipped, referenceRender(lastReference!), 'paper-t1-256-steps', 'paper T1, skipping');
    expectSame(skipped, full, 'paper T1');
  });

  it('a grid that marks every brick empty blanks the volume (the defect the comparison would catch)', async () => {
    const attributes = { src: MNI, steps: '100' };
    const broken = await render('skip-everything', () => {}, attributes);
    const full = await render('on', () => {}, attributes);
    const lit = (p: Uint8ClampedArray) => p.filter((_, i) => i % 4 === 0 && p[i]! > 10).length;
    expect(lit(full), 'the MNI lights pixels').to.be.greaterThan(1000);
    expect(lit(broken), 'nothing is sampled when every brick is empty').to.equal(0);
    expect(difference(broken, full).maxAbs).to.be.greaterThan(SKIP_MAX_LEVELS);
  });

  for (const defect of ['leap-too-far', 'box-too-small'] as const) {
    it(`${defect}: the defect changes the MNI T1 at one sample per voxel by more than the bound`, async () => {
      const attributes = { src: MNI, steps: '233', azimuth: '30', elevation: '20' };
      const broken = await render(defect, () => {}, attributes);
      const full = await render('on', () => {}, attributes);
      const d = difference(broken, full);
      console.log(`${defect}: max ${d.maxAbs} mean ${d.meanAbs.toFixed(4)}`);
      expect(d.maxAbs, `${defect} changes the picture`).to.be.greaterThan(SKIP_MAX_LEVELS);
    });
  }
});
