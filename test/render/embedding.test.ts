// Embedding: the published bundles on pages of their own, as a site would use them. Each page runs in
// an iframe (its own window, its own custom element registry): the CDN bundle on a bare HTML page,
// the framework examples of docs/examples/ as `npm run build` built them, and a page that loads the
// bundle twice. The built files (dist/, docs/examples/*/dist/) must exist: `npm run build` first.
import { expect } from '@esm-bundle/chai';
import type { BrainVolumeViewer } from '../../src/brain-volume-viewer.js';
import { decodePng, expectMatch, expectMismatch } from './support/images.js';
import { referenceRender } from './support/reference-raycaster.js';
import { referenceOfViewer } from './support/viewer-reference.js';

/** Small files, so that each page loads in well under a second. */
const FIXTURE_DATA = '?src=/test/fixtures/mni152_brain_mask_2mm.nii.gz&tracts=/test/fixtures/tracks300.trk';

interface Frame {
  frame: HTMLIFrameElement;
  win: Window & typeof globalThis & { bvvErrors?: string[]; bvvScripts?: string[] };
  doc: Document;
}

const frames: HTMLIFrameElement[] = [];

/** Opens `url` in an iframe at the top left of the page (in view: the element draws only when visible). */
async function openFrame(url: string): Promise<Frame> {
  const frame = document.createElement('iframe');
  frame.style.cssText = 'position: fixed; left: 0; top: 0; width: 320px; height: 440px; border: 0; background: white';
  const loaded = new Promise((resolve) => frame.addEventListener('load', resolve, { once: true }));
  frame.src = url;
  document.body.append(frame);
  frames.push(frame);
  await loaded;
  return { frame, win: frame.contentWindow as Frame['win'], doc: frame.contentDocument! };
}

/**
 * Polls (once an animation frame) until `probe` returns something truthy. A page that never gets
 * there runs into the test's timeout (a hang guard, not a time bound); `what` is logged then.
 */
async function waitFor<T>(what: string, probe: () => T | null | undefined | false | ''): Promise<T> {
  for (let polls = 1; ; polls++) {
    const value = probe();
    if (value) return value;
    if (polls % 600 === 0) console.log(`still waiting for ${what} (${polls} frames)`);
    await new Promise((resolve) => requestAnimationFrame(resolve));
  }
}

/** The page's viewer once it is defined and upgraded in the page's own registry. */
async function viewerIn({ win, doc }: Frame): Promise<BrainVolumeViewer> {
  await waitFor('the element to be defined', () => win.customElements.get('brain-volume-viewer'));
  return waitFor('the element on the page', () => doc.querySelector('brain-volume-viewer'));
}

/** RGBA pixels of the viewer's current picture (snapshot() after renderComplete), and its size. */
async function pictureOf(viewer: BrainVolumeViewer): Promise<{ pixels: Uint8ClampedArray; width: number; height: number }> {
  await viewer.renderComplete;
  return decodePng(await viewer.snapshot());
}

/**
 * Compares a page's viewer with the CPU reference of what its attributes and data say it shows (the
 * mask volume at its default window, the tracts). The examples' canvases are larger than the tests'
 * own: the reference renders every second pixel (its rays are independent, so those are exact).
 */
async function expectPageMatches(viewer: BrainVolumeViewer, key: string, label: string): Promise<Uint8ClampedArray> {
  const { pixels, width, height } = await pictureOf(viewer);
  expectMatch(pixels, referenceRender(referenceOfViewer(viewer, width, height, { pixelStep: 2 })), key, label);
  return pixels;
}

/** Waits for the example page's own `load` listener to have seen both layers (it writes data-loaded). */
async function bothLayersLoaded({ doc }: Frame): Promise<void> {
  await waitFor('load events for both layers', () => {
    const { loaded, error } = doc.documentElement.dataset;
    if (error) throw new Error(`the page's error listener got ${error}: ${doc.getElementById('status')?.textContent}`);
    return loaded === 'tracts volume';
  });
}

/** Moves the page's opacity slider as a person would: a new value, then an `input` event. */
function moveSlider({ win, doc }: Frame, value: string): void {
  const input = doc.getElementById('opacity') as HTMLInputElement;
  // The native setter, so that frameworks tracking the value (React) see a change.
  Object.getOwnPropertyDescriptor(win.HTMLInputElement.prototype, 'value')!.set!.call(input, value);
  input.dispatchEvent(new win.Event('input', { bubbles: true }));
}

/** What `npm run build` writes and these pages load. */
const BUILT = ['/dist/brain-volume-viewer.min.js', '/dist/brain-volume-viewer.js', ...['react', 'vue', 'svelte'].map((n) => `/docs/examples/${n}/dist/app.js`)];

describe('embedding: the published bundles on their own pages', function () {
  before(async () => {
    const missing: string[] = [];
    for (const url of BUILT) if (!(await fetch(url, { method: 'HEAD' })).ok) missing.push(url);
    if (missing.length) throw new Error(`${missing.join(', ')} missing: run \`npm run build\` before the tests`);
  });

  afterEach(() => {
    for (const frame of frames.splice(0)) frame.remove();
  });

  it('the CDN bundle (dist/brain-volume-viewer.min.js) on a bare HTML page renders the tag', async () => {
    const page = await openFrame('/test/fixtures/embed/bare.html');
    const viewer = await viewerIn(page);
    await viewer.renderComplete;
    expect(viewer.volume?.dims, 'volume from the src attribute').to.deep.equal([99, 117, 95]);
    expect(viewer.tractogram, 'tracts from the tracts attribute').to.not.equal(null);
    expect(viewer.opacity).to.equal(4);
    await expectPageMatches(viewer, 'embedded-mask-tracks300', 'bare page');
  });

  it('loading the bundle twice (minified and plain) throws nothing and the element works', async () => {
    const page = await openFrame('/test/fixtures/embed/twice.html');
    const viewer = await viewerIn(page);
    await waitFor('both scripts to run', () => page.win.bvvScripts?.length === 2 || page.win.bvvErrors?.length);
    expect(page.win.bvvErrors, 'errors on the page').to.deep.equal([]);
    expect(page.win.bvvScripts).to.have.members(['min', 'plain']);
    await viewer.renderComplete;
    expect(viewer.volume?.dims).to.deep.equal([99, 117, 95]);
    await expectPageMatches(viewer, 'embedded-mask-tracks300', 'bundle loaded twice');
    expect(page.win.bvvErrors, 'errors on the page after rendering').to.deep.equal([]);
  });

  it('the CDN bundle reads OME-Zarr images (NGFF 0.4 and 0.5): their Zstandard codec loads from dist/codecs/', async () => {
    const page = await openFrame('/test/fixtures/embed/ome-zarr.html');
    await waitFor('the element defined', () => page.win.customElements.get('brain-volume-viewer'));
    for (const id of ['v04', 'v05']) {
      const viewer = page.doc.getElementById(id) as BrainVolumeViewer;
      await viewer.renderComplete;
      expect(viewer.volume?.dims, `${id}: level 1 (max-volume-mb 2)`).to.deep.equal([99, 117, 95]);
    }
    const codecs = page.win.performance.getEntriesByType('resource').map((e) => new URL(e.name).pathname).filter((p) => p.startsWith('/dist/codecs/'));
    // zarr-python 3 writes Zstandard chunks in both formats; no other codec file is fetched.
    expect(codecs.filter((p) => !p.startsWith('/dist/codecs/chunk-'))).to.deep.equal(['/dist/codecs/zstd.js']);
  });

  for (const name of ['plain-html', 'react', 'vue', 'svelte']) {
    it(`docs/examples/${name} renders, hears load, and its opacity slider reaches the element`, async () => {
      const page = await openFrame(`/docs/examples/${name}/index.html${FIXTURE_DATA}`);
      const viewer = await viewerIn(page);
      await bothLayersLoaded(page);
      expect(viewer.volume?.dims, 'the volume given by the page').to.deep.equal([99, 117, 95]);
      expect(viewer.opacity, 'opacity from the page state').to.equal(4);
      await expectPageMatches(viewer, 'embedded-mask-tracks300', `${name} example`);
      const { width, height } = await pictureOf(viewer);
      const atOpacity4 = referenceRender(referenceOfViewer(viewer, width, height, { pixelStep: 2 }));

      moveSlider(page, '20');
      await waitFor('opacity 20 on the element', () => viewer.opacity === 20);
      const after = await expectPageMatches(viewer, 'embedded-mask-tracks300', `${name} example at opacity 20`);
      expectMismatch(after, atOpacity4, 'embedded-mask-tracks300', `${name} example at opacity 20 against opacity 4`);
      expect(page.doc.getElementById('status')?.textContent).to.match(/^Loaded (volume and tracts|tracts and volume)\./);
    });
  }
});
