// Frames drawn while the user moves the camera are drafts at `interaction-scale`; once the user
// stops, the full picture follows, and it must be the picture of a viewer that was never touched.
import { expect } from '@esm-bundle/chai';
import '../../src/brain-volume-viewer.js';
import type { RenderEventDetail } from '../../src/events.js';
import { difference, expectMatch, mountViewer, saveImage, unmountAll, viewerPixels, TEST_SIZE_PX, animationFrames } from './support/images.js';
import { referenceRender } from './support/reference-raycaster.js';
import { referenceOfViewer } from './support/viewer-reference.js';
import { IDLE_REFINE_DELAY_MS } from '../../src/brain-volume-viewer.js';
import { setClockForTesting } from '../../src/test-hooks.js';
import { syntheticVolume } from './support/synthetic.js';
import { nextDraftSegments } from '../../src/element/drafts.js';
import { parseTrk } from '../../src/loaders/index.js';
import { buildFibreGeometry, DRAFT_SEGMENT_BUDGET, draftTracts } from '../../src/tracts/fibre-geometry.js';

/** What refinement may change against an untouched viewer: nothing beyond float rounding. */
const REFINED_MAX_LEVELS = 1;
const ATTRIBUTES = { renderer: 'webgl2', window: '0 255', opacity: '4', steps: '64', elevation: '10' };

/** The pixels on the viewer's canvas right now (a draft is never returned by snapshot()). */
function canvasPixels(viewer: HTMLElement): Uint8ClampedArray {
  const canvas = viewer.shadowRoot!.querySelector('canvas')!;
  return canvas.getContext('2d')!.getImageData(0, 0, canvas.width, canvas.height).data;
}

describe('interactive drafts and refinement', function () {
  afterEach(() => {
    setClockForTesting(null);
    unmountAll();
  });

  for (const renderer of ['webgl2', 'webgl1']) {
    it(`turning with the keys draws half-resolution drafts, then the untouched viewer's picture (${renderer})`, async () => {
      const volume = syntheticVolume('uint8');
      const viewer = mountViewer({ ...ATTRIBUTES, renderer });
      viewer.volume = volume;
      await viewer.renderComplete;
      const renders: RenderEventDetail[] = [];
      let draft: Uint8ClampedArray | null = null;
      viewer.addEventListener('render', (e) => {
        renders.push(e.detail);
        if (e.detail.quality === 'interactive') draft = canvasPixels(viewer);
      });
      // A fake clock that stands still while the keys are pressed and the drafts drawn, however slow
      // the machine: the interaction is over only when the test moves the clock on.
      let clock = 0;
      setClockForTesting(() => clock);
      for (let i = 0; i < 6; i++) {
        viewer.dispatchEvent(new KeyboardEvent('keydown', { key: 'ArrowRight', bubbles: true, composed: true }));
        await animationFrames(1);
      }
      while (!renders.some((r) => r.quality === 'interactive' && viewer.azimuth === 30)) await animationFrames(1);
      clock += 10 * IDLE_REFINE_DELAY_MS;
      const refined = await viewerPixels(viewer);
      expect(viewer.azimuth).to.equal(30);
      expect(renders.length, 'frames drawn').to.be.at.least(2);
      expect(renders[0]).to.include({ quality: 'interactive', scale: 0.5 });
      expect(renders[renders.length - 1]).to.include({ quality: 'full', scale: 1 });
      expect(renders.slice(0, -1).every((r) => r.quality === 'interactive'), 'only the last frame is full').to.equal(true);

      const untouched = mountViewer({ ...ATTRIBUTES, renderer, azimuth: '30' });
      untouched.volume = volume;
      const expected = await viewerPixels(untouched);
      await saveImage(`interaction-draft.${renderer}`, draft!);
      await saveImage(`interaction-refined.${renderer}`, refined);
      expectMatch(refined, referenceRender(referenceOfViewer(viewer, TEST_SIZE_PX, TEST_SIZE_PX)), 'refined-after-keys', `refined frame at azimuth 30 (${renderer})`);
      const refinedDiff = difference(refined, expected);
      expect(refinedDiff.maxAbs, 'refined frame vs untouched viewer').to.be.at.most(REFINED_MAX_LEVELS);
      // The comparison can tell a draft from the full picture: the test fails if refinement is skipped.
      // (No reference for the draft itself: it is drawn at half resolution and scaled up by the 2D
      // canvas, whose filter is the browser's, not one the documents state.)
      expect(draft!.length).to.equal(TEST_SIZE_PX * TEST_SIZE_PX * 4);
      expect(difference(draft!, expected).maxAbs, 'the draft differs from the full picture').to.be.greaterThan(REFINED_MAX_LEVELS);
    });
  }

  it('with a large tractogram the refined frame, not the draft (every n-th tract), is what stays', async () => {
    const attributes = { src: '/test/fixtures/mni152_brain_mask_2mm.nii.gz', tracts: '/shared-data/tracts/synthetic_10k.trk', opacity: '1' };
    const viewer = mountViewer(attributes);
    await viewer.renderComplete;
    let draft: Uint8ClampedArray | null = null;
    const drawn: [string, number][] = [];
    viewer.addEventListener('render', (e) => {
      drawn.push([e.detail.quality, e.detail.tracts]);
      if (e.detail.quality === 'interactive') draft = canvasPixels(viewer);
    });
    let clock = 0;
    setClockForTesting(() => clock);
    viewer.dispatchEvent(new KeyboardEvent('keydown', { key: 'ArrowUp', bubbles: true, composed: true }));
    while (draft === null) await animationFrames(1);
    clock += 10 * IDLE_REFINE_DELAY_MS;
    const refined = await viewerPixels(viewer);
    const untouched = mountViewer({ ...attributes, elevation: '5' });
    const expected = await viewerPixels(untouched);
    await saveImage('interaction-tracts-draft', draft!);
    await saveImage('interaction-tracts-refined', refined);
    expect(difference(refined, expected).maxAbs, 'refined frame vs untouched viewer').to.be.at.most(REFINED_MAX_LEVELS);
    expect(difference(draft!, expected).maxAbs, 'the draft differs from the full picture').to.be.greaterThan(REFINED_MAX_LEVELS);
    // The render events say what was drawn: the draft a subset of the tracts, the refined frame all of them.
    const draftTracts = drawn.find(([quality]) => quality === 'interactive')![1];
    expect(draftTracts).to.be.above(0).and.below(10000);
    expect(drawn.at(-1)).to.deep.equal(['full', 10000]);
  });

  it('each draft draws the tracts that fit the segment budget its predecessors fitted to their time', async () => {
    const url = '/shared-data/tracts/synthetic_10k.trk';
    const geometry = buildFibreGeometry(parseTrk(new Uint8Array(await (await fetch(url)).arrayBuffer())));
    const viewer = mountViewer({ src: '/test/fixtures/mni152_brain_mask_2mm.nii.gz', tracts: url, opacity: '1' });
    await viewer.renderComplete;
    const drafts: RenderEventDetail[] = [];
    viewer.addEventListener('render', (e) => {
      if (e.detail.quality === 'interactive') drafts.push(e.detail);
    });
    // The clock stands still: every frame below is a draft.
    setClockForTesting(() => 0);
    for (let i = 0; i < 5; i++) {
      const before = drafts.length;
      viewer.dispatchEvent(new KeyboardEvent('keydown', { key: i % 2 ? 'ArrowLeft' : 'ArrowRight', bubbles: true, composed: true }));
      while (drafts.length === before) await animationFrames(1);
    }
    let budget = DRAFT_SEGMENT_BUDGET;
    for (const [i, draft] of drafts.entries()) {
      const tracts = draftTracts(geometry, budget);
      expect(draft.tracts, `draft ${i} with a budget of ${budget} segments`).to.equal(tracts);
      budget = nextDraftSegments(budget, geometry.simplifiedStarts[tracts]! / 2, tracts < geometry.tractCount, draft.ms);
    }
    expect(drafts[0]!.tracts).to.be.above(0).and.below(geometry.tractCount);
    setClockForTesting(() => 10 * IDLE_REFINE_DELAY_MS);
    await viewer.renderComplete;
  });

  it('interaction-scale="1" draws every frame in full', async () => {
    const viewer = mountViewer({ ...ATTRIBUTES, 'interaction-scale': '1' });
    viewer.volume = syntheticVolume('uint8');
    await viewer.renderComplete;
    const renders: RenderEventDetail[] = [];
    viewer.addEventListener('render', (e) => renders.push(e.detail));
    viewer.dispatchEvent(new KeyboardEvent('keydown', { key: 'ArrowLeft', bubbles: true, composed: true }));
    await viewer.renderComplete;
    expect(renders.length).to.be.at.least(1);
    expect(renders.every((r) => r.quality === 'full' && r.scale === 1)).to.equal(true);
  });
});
