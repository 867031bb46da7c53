// The hostile-file corpus (test/fixtures/bad/, see its manifest.json) through the element: every
// file that a layer would load (volumes through `src`, tractograms through `tracts`) fires `error`
// with the code its manifest gives (or `load`, for the valid NaN/Inf and non-UTF-8 files), the
// picture stays exactly as it was, and the element loads a good file afterwards. The gzip bomb must
// be refused once its stream passes what its header declares (the inflated byte count the error
// reports), in the parse worker and on the page. Network JSON is not tested here: networks are not
// wired into the element yet.
import { expect } from '@esm-bundle/chai';
import '../../src/brain-volume-viewer.js';
import type { BrainVolumeViewer } from '../../src/brain-volume-viewer.js';
import type { ErrorEventDetail } from '../../src/events.js';
import { difference, expectMatch, mountViewer, unmountAll, viewerPixels, TEST_SIZE_PX } from './support/images.js';
import { referenceRender } from './support/reference-raycaster.js';
import { referenceOfViewer } from './support/viewer-reference.js';
import { lastParseThread } from '../../src/parse/client.js';
import { setParseWorkerForTesting } from '../../src/test-hooks.js';

const BAD = '/test/fixtures/bad';
const GOOD = { volume: '/test/fixtures/mni152_brain_mask_2mm.nii.gz', tracts: '/test/fixtures/nibabel_standard.trk' } as const;
const ATTRIBUTE = { volume: 'src', tracts: 'tracts' } as const;
const BOMB = 'nii_gzip_bomb.nii.gz';
/** What the bomb's header declares (a 352-byte NIfTI-1 header, 64³ uint8 voxels), and the bound on what may be inflated at refusal. */
const BOMB_DECLARED_BYTES = 352 + 64 ** 3;
const BOMB_MAX_INFLATED_BYTES = BOMB_DECLARED_BYTES + 4 * 2 ** 20;

type Layer = 'volume' | 'tracts';
interface ManifestEntry {
  file: string;
  expect: Record<string, string>;
  layer: Layer | null;
}
const manifest: { files: ManifestEntry[] } = await (await fetch(`${BAD}/manifest.json`)).json();

/** What the element must report for a file: the code of the loader its layer uses (by content). */
function elementExpectation(entry: ManifestEntry): string {
  const codes = entry.expect;
  const code = entry.layer === 'tracts' ? codes.parseTractogram : (codes.parseVolume ?? codes.decodePngGrey);
  if (code === undefined) throw new Error(`${entry.file}: the manifest gives no code for the ${entry.layer} layer`);
  return code;
}

type Outcome = { type: 'error'; detail: ErrorEventDetail } | { type: 'load'; detail: { layer: string; url: string } };

/** The first `error` or `load` event of `layer` after now. */
function nextOutcome(viewer: BrainVolumeViewer, layer: Layer): Promise<Outcome> {
  return new Promise((resolve) => {
    const done = (type: 'error' | 'load') => (event: Event) => {
      const detail = (event as CustomEvent).detail;
      if (detail.layer !== layer) return;
      cleanup();
      resolve({ type, detail } as Outcome);
    };
    const onError = done('error');
    const onLoad = done('load');
    function cleanup() {
      viewer.removeEventListener('error', onError);
      viewer.removeEventListener('load', onLoad);
    }
    viewer.addEventListener('error', onError);
    viewer.addEventListener('load', onLoad);
  });
}

/** Points `layer` at `url` and waits for its outcome. */
async function load(viewer: BrainVolumeViewer, layer: Layer, url: string): Promise<Outcome> {
  const outcome = nextOutcome(viewer, layer);
  viewer.setAttribute(ATTRIBUTE[layer], url);
  return outcome;
}

/**
 * The first picture of a freshly mounted viewer. Loads that finish before the ResizeObserver has
 * sized the canvas let renderComplete resolve with nothing drawn yet; wait a few frames for it.
 */
async function firstPixels(viewer: BrainVolumeViewer): Promise<Uint8ClampedArray> {
  for (let attempt = 0; ; attempt++) {
    try {
      return await viewerPixels(viewer);
    } catch (error) {
      if (attempt >= 20 || !/nothing is drawn/.test(String(error))) throw error;
      await new Promise((resolve) => requestAnimationFrame(() => requestAnimationFrame(resolve)));
    }
  }
}

describe('<brain-volume-viewer> with hostile files', function () {
  this.timeout(60000);

  for (const layer of ['volume', 'tracts'] as const) {
    describe(`${layer} layer (${ATTRIBUTE[layer]})`, () => {
      let viewer: BrainVolumeViewer;
      let baseline: Uint8ClampedArray;

      before(async () => {
        viewer = mountViewer();
        const loaded = [nextOutcome(viewer, 'volume'), nextOutcome(viewer, 'tracts')];
        viewer.src = GOOD.volume;
        viewer.tracts = GOOD.tracts;
        for (const outcome of await Promise.all(loaded)) expect(outcome.type).to.equal('load');
        baseline = await firstPixels(viewer);
        expectMatch(baseline, referenceRender(referenceOfViewer(viewer, TEST_SIZE_PX, TEST_SIZE_PX)), 'mask-and-trk', 'the good scene');
        // Below, "picture unchanged" is an invariant against this baseline, which matches the reference.
      });
      after(unmountAll);

      const entries = manifest.files.filter((e) => e.layer === layer && e.file !== BOMB);
      it(`has corpus files for this layer`, () => {
        expect(entries.length).to.be.greaterThan(20);
      });

      for (const entry of entries) {
        const expected = elementExpectation(entry);
        it(`${entry.file}: ${expected === 'ok' ? 'loads' : `error ${expected}`}, then a good file loads`, async () => {
          const url = `${BAD}/${entry.file}`;
          const outcome = await load(viewer, layer, url);
          if (expected === 'ok') {
            expect(outcome.type, `${entry.file}: ${outcome.type === 'error' ? outcome.detail.message : ''}`).to.equal('load');
            await viewer.renderComplete;
          } else {
            expect(outcome.type, `${entry.file} loaded instead of failing`).to.equal('error');
            const detail = (outcome as Extract<Outcome, { type: 'error' }>).detail;
            expect(detail.code, detail.message).to.equal(expected);
            expect(detail.layer).to.equal(layer);
            expect(detail.url).to.contain(entry.file);
            expect(detail.message.length).to.be.greaterThan(20);
            expect(difference(baseline, await viewerPixels(viewer)).maxAbs, 'picture unchanged').to.equal(0);
          }
          // Still usable: the good file loads again and gives the same picture as before.
          const again = await load(viewer, layer, GOOD[layer]);
          expect(again.type, `the good ${layer} after ${entry.file}`).to.equal('load');
          expect(difference(baseline, await viewerPixels(viewer)).maxAbs, 'the good scene again').to.equal(0);
        });
      }
    });
  }

  // The bomb's header declares 262 496 bytes; its stream inflates to 2112 MiB. Refused once the
  // stream passes the declaration (plus the 1 MiB allowance), whichever thread inflates it.
  for (const thread of ['worker', 'page'] as const) {
    it(`the gzip bomb fires too-large after inflating at most its header's claim + 4 MiB (inflated in the ${thread === 'worker' ? 'parse worker' : 'page'})`, async () => {
      setParseWorkerForTesting(thread === 'worker');
      try {
        const viewer = mountViewer({ src: GOOD.volume });
        const baseline = await firstPixels(viewer);
        const outcome = await load(viewer, 'volume', `${BAD}/${BOMB}`);
        expect(outcome.type).to.equal('error');
        const detail = (outcome as Extract<Outcome, { type: 'error' }>).detail;
        expect(detail.code, detail.message).to.equal('too-large');
        expect(lastParseThread, 'where the bomb was inflated').to.equal(thread);
        expect(detail.inflatedBytes, 'bytes inflated at refusal').to.be.a('number');
        expect(detail.inflatedBytes!).to.be.greaterThan(BOMB_DECLARED_BYTES);
        expect(detail.inflatedBytes!, "at most the header's claim + 4 MiB").to.be.at.most(BOMB_MAX_INFLATED_BYTES);
        console.log(`gzip bomb refused in the ${thread} after inflating ${detail.inflatedBytes} bytes (the header declares ${BOMB_DECLARED_BYTES})`);
        expect(detail.message).to.match(/64×64×64 uint8 voxels/);
        expect(difference(baseline, await viewerPixels(viewer)).maxAbs, 'picture unchanged').to.equal(0);
        expect((await load(viewer, 'volume', `${GOOD.volume}?after-bomb-${thread}`)).type).to.equal('load');
      } finally {
        setParseWorkerForTesting(true);
        unmountAll();
      }
    });
  }
});
