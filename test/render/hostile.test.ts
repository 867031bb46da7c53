// The hostile-file corpus (test/fixtures/bad/, see its manifest.json) through the element: every
// file that a layer would load (volumes through `src`, tractograms through `tracts`) fires `error`
// with the code its manifest gives (or `load`, for the valid NaN/Inf and non-UTF-8 files), the
// picture stays exactly as it was, and the element loads a good file afterwards. The gzip bomb must
// be refused within BOMB_BOUND_MS while the page keeps running timers. Network JSON is not tested
// here: networks are not wired into the element yet.
import { expect } from '@esm-bundle/chai';
import '../../src/brain-volume-viewer.js';
import type { BrainVolumeViewer } from '../../src/brain-volume-viewer.js';
import type { ErrorEventDetail } from '../../src/events.js';
import { difference, expectMatch, mountViewer, unmountAll, viewerPixels, TEST_SIZE_PX } from './support/images.js';
import { referenceRender } from './support/reference-raycaster.js';
import { referenceOfViewer } from './support/viewer-reference.js';

const BAD = '/test/fixtures/bad';
const GOOD = { volume: '/test/fixtures/mni152_brain_mask_2mm.nii.gz', tracts: '/test/fixtures/nibabel_standard.trk' } as const;
const ATTRIBUTE = { volume: 'src', tracts: 'tracts' } as const;
/** Longest wait for one file's `error` or `load` event (every corpus file but the bomb parses in ms). */
const OUTCOME_TIMEOUT_MS = 10000;
const BOMB = 'nii_gzip_bomb.nii.gz';
/** The bomb (2.1 MB inflating to 2112 MiB) must be refused within this. */
const BOMB_BOUND_MS = 5000;
/** Longest the main thread may be blocked while the bomb is handled (a 50 ms interval keeps ticking). */
const BOMB_MAX_STALL_MS = 1000;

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
function nextOutcome(viewer: BrainVolumeViewer, layer: Layer, what: string): Promise<Outcome> {
  return new Promise((resolve, reject) => {
    const done = (type: 'error' | 'load') => (event: Event) => {
      const detail = (event as CustomEvent).detail;
      if (detail.layer !== layer) return;
      cleanup();
      resolve({ type, detail } as Outcome);
    };
    const onError = done('error');
    const onLoad = done('load');
    const timer = setTimeout(() => {
      cleanup();
      reject(new Error(`${what}: neither error nor load within ${OUTCOME_TIMEOUT_MS} ms`));
    }, OUTCOME_TIMEOUT_MS);
    function cleanup() {
      clearTimeout(timer);
      viewer.removeEventListener('error', onError);
      viewer.removeEventListener('load', onLoad);
    }
    viewer.addEventListener('error', onError);
    viewer.addEventListener('load', onLoad);
  });
}

/** Points `layer` at `url` and waits for its outcome. */
async function load(viewer: BrainVolumeViewer, layer: Layer, url: string): Promise<Outcome> {
  const outcome = nextOutcome(viewer, layer, url);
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
        const loaded = [nextOutcome(viewer, 'volume', GOOD.volume), nextOutcome(viewer, 'tracts', GOOD.tracts)];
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

  // The bomb's gzip trailer says 2112 MiB, over the cap: refused before anything is inflated.
  it(`the gzip bomb fires too-large within ${BOMB_BOUND_MS} ms and the page keeps running timers`, async () => {
    const viewer = mountViewer({ src: GOOD.volume });
    const baseline = await firstPixels(viewer);
    let ticks = 0;
    let last = performance.now();
    let longestStall = 0;
    const interval = setInterval(() => {
      const now = performance.now();
      longestStall = Math.max(longestStall, now - last);
      last = now;
      ticks++;
    }, 50);
    const start = performance.now();
    try {
      const outcome = await load(viewer, 'volume', `${BAD}/${BOMB}`);
      const elapsed = performance.now() - start;
      expect(outcome.type).to.equal('error');
      expect((outcome as Extract<Outcome, { type: 'error' }>).detail.code).to.equal('too-large');
      expect(elapsed, 'ms until the error').to.be.lessThan(BOMB_BOUND_MS);
      await new Promise((resolve) => setTimeout(resolve, 120));
      expect(ticks, 'timer ticks while the bomb was handled').to.be.greaterThan(0);
      expect(longestStall, 'longest main-thread stall, ms').to.be.lessThan(BOMB_MAX_STALL_MS);
    } finally {
      clearInterval(interval);
    }
    expect(difference(baseline, await viewerPixels(viewer)).maxAbs, 'picture unchanged').to.equal(0);
    expect((await load(viewer, 'volume', `${GOOD.volume}?after-bomb`)).type).to.equal('load');
  });
});
