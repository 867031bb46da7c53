// Tracts drawn while they download (issue 16): a download held half-way by the test server (/held,
// released by /release: no timing) shows the streamlines received so far, with their count in
// `progress` and the layer's summary, and no `load` yet; once released the whole file is on show.
// A file that ends early after a partial picture fires `error` and brings back what was shown before.
import { expect } from '@esm-bundle/chai';
import '../../src/brain-volume-viewer.js';
import type { BrainVolumeViewer } from '../../src/brain-volume-viewer.js';
import type { ErrorEventDetail, ProgressEventDetail, RenderEventDetail } from '../../src/events.js';
import type { BvvTracts } from '../../src/layers/bvv-tracts.js';
import { tractStaging } from '../../src/element/tract-layers.js';
import { animationFrames, decodePng, difference, expectNotBlank, mountViewer, saveImage, unmountAll, viewerPixels } from './support/images.js';

const MNI_1MM = '/shared-data/volumes/mni_icbm152_t1_tal_nlin_sym_09a_converted.nii.gz';
const FILE = 'tracts/synthetic_10k.trk';
const STREAMLINES = 10000;
/** The first part of the file sent before the test releases the rest (about 3 % of it). */
const HELD_BYTES = 300_000;
const BEFORE = '/shared-data/tracts/fornix.tck';

let keys = 0;
function held(extra = ''): { url: string; release: () => Promise<unknown> } {
  const key = `${Date.now()}-${Math.random().toString(36).slice(2)}-${keys++}`;
  return { url: `/held?file=${FILE}&bytes=${HELD_BYTES}&key=${key}${extra}`, release: () => fetch(`/release?key=${key}`) };
}

/** A viewer whose framing is the MNI volume's (drawn at opacity 0: only the fibres show), with one tract layer. */
async function scene(): Promise<{ viewer: BrainVolumeViewer; layer: BvvTracts; events: { type: string; detail: unknown }[] }> {
  const viewer = mountViewer({ src: MNI_1MM, opacity: '0' });
  const layer = document.createElement('bvv-tracts') as BvvTracts;
  const events: { type: string; detail: unknown }[] = [];
  for (const type of ['progress', 'load', 'error']) viewer.addEventListener(type, (e) => events.push({ type, detail: (e as CustomEvent).detail }));
  viewer.append(layer);
  await viewer.renderComplete;
  return { viewer, layer, events };
}

/**
 * Waits (in animation frames) until the layer shows some streamlines, then for a frame drawn with
 * them; the canvas as it is. NOTE: the frame that first showed them may have finished already; a
 * change that draws the same picture (a minimum length no tract is short of) asks for one more.
 */
async function partialPicture(viewer: BrainVolumeViewer, layer: BvvTracts, atLeast = 1): Promise<Uint8ClampedArray> {
  while ((layer.summary?.streamlines ?? 0) < atLeast) await animationFrames(1);
  const drawn = viewer.framesDrawn;
  layer.setAttribute('min-length', layer.getAttribute('min-length') === '0.001' ? '0.002' : '0.001');
  while (viewer.framesDrawn <= drawn) await animationFrames(1);
  const canvas = viewer.shadowRoot!.querySelector('canvas')!;
  const blob = await new Promise<Blob>((resolve) => canvas.toBlob((b) => resolve(b!), 'image/png'));
  return (await decodePng(blob)).pixels;
}

/** Pixels where a fibre is drawn (the background is black). */
function covered(pixels: Uint8ClampedArray): boolean[] {
  const out: boolean[] = [];
  for (let i = 0; i < pixels.length; i += 4) out.push(pixels[i]! + pixels[i + 1]! + pixels[i + 2]! > 24);
  return out;
}

const count = (mask: boolean[]) => mask.filter(Boolean).length;

describe('tracts streamed while they download', function () {
  this.timeout(120000);
  afterEach(unmountAll);

  it('shows the streamlines received so far, counted in progress and the summary; then the whole file, and load once', async () => {
    const { viewer, layer, events } = await scene();
    const download = held();
    layer.src = download.url;
    const partial = await partialPicture(viewer, layer);
    const shown = layer.summary!.streamlines;
    expect(shown).to.be.above(0).and.below(STREAMLINES);
    expect(events.some((e) => e.type === 'load' && (e.detail as { layer: string }).layer === 'tracts')).to.equal(false);
    const counts = events.filter((e) => e.type === 'progress').map((e) => (e.detail as ProgressEventDetail).streamlines).filter((n) => n !== undefined);
    expect(counts.length).to.be.above(0);
    expect(counts.at(-1)).to.be.at.least(shown);
    await saveImage('streaming-partial', partial);
    expectNotBlank(partial, 'partial picture');

    await download.release();
    const whole = await viewerPixels(viewer);
    await saveImage('streaming-whole', whole);
    expect(layer.summary!.streamlines).to.equal(STREAMLINES);
    expect(events.filter((e) => e.type === 'load' && (e.detail as { layer: string }).layer === 'tracts').length).to.equal(1);
    expect(events.filter((e) => e.type === 'error')).to.deep.equal([]);
    // The partial picture is part of the whole one: the first streamlines of the same file, framed alike.
    const a = covered(partial);
    const b = covered(whole);
    const outside = a.filter((on, i) => on && !b[i]).length;
    expect(count(a)).to.be.above(50);
    expect(count(a)).to.be.below(0.9 * count(b));
    expect(outside).to.be.at.most(Math.ceil(0.01 * count(a)));
  });

  it('draws the first streamlines in a preview draft (interaction-scale), then in full without waiting for the rest', async () => {
    for (const interactionScale of ['0.5', '1']) {
      const { viewer, layer } = await scene();
      viewer.setAttribute('interaction-scale', interactionScale);
      await viewer.renderComplete;
      const renders: RenderEventDetail[] = [];
      viewer.addEventListener('render', (e) => renders.push((e as CustomEvent<RenderEventDetail>).detail));
      const download = held();
      layer.src = download.url;
      // The download stays held: the full frame of the first streamlines must come without the rest.
      while (!renders.some((r) => r.quality === 'full' && r.tracts > 0)) await animationFrames(1);
      const withTracts = renders.filter((r) => r.tracts > 0);
      if (interactionScale === '0.5') {
        expect(withTracts.map((r) => r.quality), 'frames with streamlines, held download').to.deep.equal(['preview', 'full']);
        expect(withTracts[0]!.scale).to.equal(0.5);
      } else {
        expect(withTracts.map((r) => r.quality), 'interaction-scale="1": no draft').to.deep.equal(['full']);
      }
      await download.release();
      await viewer.renderComplete;
      // The whole file is drawn in full: a preview only for the first streamlines of a download.
      expect(renders.filter((r) => r.quality === 'preview').length).to.equal(interactionScale === '0.5' ? 1 : 0);
      expect(renders.at(-1)).to.include({ quality: 'full', scale: 1, tracts: STREAMLINES });
      unmountAll();
    }
  });

  it('an off-screen viewer draws no preview and does not stall its download: the hold ends after PICTURE_HOLD_MAX_MS', async () => {
    const spacer = document.createElement('div');
    spacer.style.height = '3000px';
    document.body.prepend(spacer);
    try {
      const { viewer, layer, events } = await scene();
      const renders: RenderEventDetail[] = [];
      viewer.addEventListener('render', (e) => renders.push((e as CustomEvent<RenderEventDetail>).detail));
      const download = held();
      layer.src = download.url;
      while ((layer.summary?.streamlines ?? 0) === 0) await animationFrames(1);
      await download.release();
      while (!events.some((e) => e.type === 'load' && (e.detail as { layer: string }).layer === 'tracts')) await animationFrames(1);
      expect(layer.summary!.streamlines).to.equal(STREAMLINES);
      expect(renders, 'frames drawn off screen').to.deep.equal([]);
      viewer.scrollIntoView();
      await viewer.renderComplete;
      // The preview asked for off screen lapsed with the hold: the viewer draws in full once it shows.
      expect(renders.map((r) => r.quality)).to.deep.equal(['full']);
      expect(renders[0]!.tracts).to.equal(STREAMLINES);
    } finally {
      spacer.remove();
      window.scrollTo(0, 0);
    }
  });

  it('a colour that packs otherwise, set while the file streams, is packed again from the whole tractogram (not from the worker\'s buffers)', async () => {
    const reference = await scene();
    reference.layer.setAttribute('color', 'random');
    reference.layer.src = `/shared-data/${FILE}`;
    await reference.viewer.renderComplete;
    const randomPixels = await viewerPixels(reference.viewer);
    unmountAll();

    const { viewer, layer } = await scene();
    const before = { ...tractStaging };
    const download = held();
    layer.src = download.url;
    while ((layer.summary?.streamlines ?? 0) === 0) await animationFrames(1);
    layer.setAttribute('color', 'random');
    await download.release();
    await viewer.renderComplete;
    expect(layer.summary!.streamlines).to.equal(STREAMLINES);
    // The worker packed the file by direction: nothing of it went ahead to the GPU.
    expect(tractStaging.staged - before.staged).to.equal(0);
    expect(difference(await viewerPixels(viewer), randomPixels).maxAbs, 'largest difference from the file loaded in random colours').to.equal(0);
  });

  it('a file that ends early after a partial picture fires error (truncated) and shows the tracts from before again', async () => {
    const { viewer, layer, events } = await scene();
    layer.src = BEFORE;
    const before = await viewerPixels(viewer);
    const beforeCount = layer.summary!.streamlines;
    const download = held(`&cut=${HELD_BYTES + 1_000_000}`);
    layer.src = download.url;
    await partialPicture(viewer, layer, beforeCount + 1);
    await download.release();
    await viewer.renderComplete;
    const error = events.find((e) => e.type === 'error')?.detail as ErrorEventDetail | undefined;
    expect(error?.code).to.equal('truncated');
    expect(layer.summary!.streamlines).to.equal(beforeCount);
    const after = await viewerPixels(viewer);
    const d = after.reduce((n, v, i) => n + (Math.abs(v - before[i]!) > 2 ? 1 : 0), 0);
    expect(d, 'pixels that differ from the picture before the failed load').to.equal(0);
  });
});
