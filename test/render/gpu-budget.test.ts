// `gpu-memory-budget` (issue 16): a tract layer larger than the budget keeps the first tracts in
// fraction-hash order that fit, which draws exactly what `max-tracts` = that count draws of the whole
// layer; `gpu-budget` and the layer's summary say so, the GPU holds less, and a larger budget brings
// every tract back. A budget that is not a size is refused.
import { expect } from '@esm-bundle/chai';
import '../../src/brain-volume-viewer.js';
import { BrainVolumeViewer } from '../../src/brain-volume-viewer.js';
import type { ErrorEventDetail, GpuBudgetEventDetail } from '../../src/events.js';
import type { BvvTracts } from '../../src/layers/bvv-tracts.js';
import { lastParseThread, workerTraffic } from '../../src/parse/client.js';
import { releasePackedArrays, tractStaging } from '../../src/element/tract-layers.js';
import { parseTrk } from '../../src/loaders/index.js';
import { buildFibreGeometry } from '../../src/tracts/fibre-geometry.js';
import { difference, expectSameAsGpu, mountViewer, unmountAll, viewerPixels } from './support/images.js';

const TRACTS = '/shared-data/tracts/synthetic_10k.trk';
/** support/tolerance.ts: two states that must draw the same scene. */
const SAME_SCENE = 'same-scene';

async function layerViewer(attributes: Record<string, string>, layerAttributes: Record<string, string> = {}): Promise<{ viewer: BrainVolumeViewer; layer: BvvTracts; budgets: GpuBudgetEventDetail[] }> {
  const viewer = mountViewer(attributes);
  const budgets: GpuBudgetEventDetail[] = [];
  viewer.addEventListener('gpu-budget', (e) => budgets.push((e as CustomEvent<GpuBudgetEventDetail>).detail));
  const layer = document.createElement('bvv-tracts') as BvvTracts;
  for (const [name, value] of Object.entries({ src: TRACTS, ...layerAttributes })) layer.setAttribute(name, value);
  viewer.append(layer);
  await viewer.renderComplete;
  return { viewer, layer, budgets };
}

describe('gpu-memory-budget', function () {
  this.timeout(120000);
  afterEach(unmountAll);

  it('keeps the first tracts that fit: the picture of max-tracts = kept, less on the GPU, said by gpu-budget and the summary', async () => {
    const whole = await layerViewer({});
    const all = whole.layer.summary!;
    expect(all.budget).to.equal(null);
    expect(whole.budgets).to.deep.equal([]);
    const wholePixels = await viewerPixels(whole.viewer);
    const wholeBytes = whole.viewer.gpuResources.bytes;
    expect(all.gpuMb).to.be.above(4);

    const cut = await layerViewer({ 'gpu-memory-budget': '2' });
    const summary = cut.layer.summary!;
    expect(summary.budget).to.not.equal(null);
    const { kept, of } = summary.budget!;
    expect(of).to.equal(all.drawn);
    expect(kept).to.be.above(100).and.below(of);
    expect(summary.drawn).to.equal(kept);
    expect(summary.gpuMb).to.be.at.most(2);
    expect(cut.budgets).to.have.length(1);
    expect(cut.budgets[0]).to.include({ layer: 'tracts', kept, of, budgetMb: 2 });
    expect(cut.budgets[0]!.target).to.equal(cut.layer);
    expect(whole.viewer.gpuResources.bytes - cut.viewer.gpuResources.bytes).to.be.above((all.gpuMb - 2) * 2 ** 20 * 0.9);
    expect(wholeBytes).to.equal(whole.viewer.gpuResources.bytes);
    const cutPixels = await viewerPixels(cut.viewer);
    expect(cut.viewer.shadowRoot!.textContent).to.not.include('GPU budget');

    // The same tracts as the whole layer's first `kept`.
    const capped = await layerViewer({}, { 'max-tracts': String(kept) });
    expectSameAsGpu(cutPixels, await viewerPixels(capped.viewer), SAME_SCENE, 'budget vs max-tracts');
    expect(difference(cutPixels, wholePixels).outliers).to.be.above(100);

    // A budget big enough brings every tract back; 0 is the automatic budget (1 GB here).
    cut.viewer.setAttribute('gpu-memory-budget', '0');
    const back = await viewerPixels(cut.viewer);
    expect(cut.layer.summary!.budget).to.equal(null);
    expect(cut.layer.summary!.drawn).to.equal(all.drawn);
    expectSameAsGpu(back, wholePixels, SAME_SCENE, 'budget lifted vs whole');
  });

  it('the packed arrays are freed once uploaded: those that own their buffer are detached, the rest kept', async function () {
    if (typeof (ArrayBuffer.prototype as { transfer?: unknown }).transfer !== 'function') this.skip();
    const bytes = new Uint8Array(await (await fetch('/shared-data/tracts/tracks300.trk')).arrayBuffer());
    const geometry = buildFibreGeometry(parseTrk(bytes));
    const starts = Array.from(geometry.vertexStarts);
    const vertices = geometry.vertices.byteLength;
    // A view into a larger buffer (as a structured clone of a view would give) is not this layer's to free.
    const larger = new ArrayBuffer(geometry.simplifiedLines.byteLength + 64);
    const view = new Uint32Array(larger, 64, geometry.simplifiedLines.length);
    view.set(geometry.simplifiedLines);
    const layer = { ...geometry, simplifiedLines: view };
    releasePackedArrays(layer);
    expect(vertices).to.be.above(0);
    for (const name of ['vertices', 'lineIndices', 'simplifiedVertices'] as const) expect(layer[name].byteLength, name).to.equal(0);
    expect(view.byteLength, 'a view into a larger buffer').to.equal(4 * geometry.simplifiedLines.length);
    expect(Array.from(layer.vertexStarts), 'the per-tract tables stay').to.deep.equal(starts);
    expect(layer.lengthsMm.length).to.equal(geometry.tractCount);
  });

  it('packed tracts (streamed, or a file handed over whole) go on the GPU ahead of their tractogram and are shown from there: the picture of the same tracts packed on the page', async () => {
    const before = { ...tractStaging };
    const streamed = await layerViewer({});
    expect(lastParseThread).to.equal('worker');
    expect(tractStaging.staged - before.staged, 'staged').to.equal(1);
    expect(tractStaging.shown - before.shown, 'shown from the staged buffers').to.equal(1);
    const streamedPixels = await viewerPixels(streamed.viewer);
    const gpuBytes = BrainVolumeViewer.pageGpuResources.bytes;
    unmountAll();
    expect(BrainVolumeViewer.pageGpuResources.bytes, 'GPU bytes once the viewer left').to.be.below(gpuBytes);
    // The same tracts handed over parsed: packed on the page, uploaded by setFibres.
    const viewer = mountViewer({});
    const layer = document.createElement('bvv-tracts') as BvvTracts;
    layer.tractogram = parseTrk(new Uint8Array(await (await fetch(TRACTS)).arrayBuffer()));
    viewer.append(layer);
    await viewer.renderComplete;
    expect(tractStaging.shown - before.shown).to.equal(1);
    expect(layer.summary!.streamlines).to.equal(streamed.layer.summary!.streamlines);
    const d = difference(await viewerPixels(viewer), streamedPixels);
    expect(d.pixels, 'pixels compared').to.be.above(0);
    expect(d.maxAbs, 'largest difference').to.equal(0);
    unmountAll();
    // A file handed over whole (a fetchBytes hook) takes the same way: packed in the worker, sent ahead.
    const hooked = mountViewer({});
    hooked.fetchBytes = async (url) => new Uint8Array(await (await fetch(url)).arrayBuffer());
    const hookedLayer = document.createElement('bvv-tracts') as BvvTracts;
    hookedLayer.src = TRACTS;
    hooked.append(hookedLayer);
    await hooked.renderComplete;
    expect(lastParseThread).to.equal('worker');
    expect(tractStaging.staged - before.staged, 'staged, with the hook').to.equal(2);
    expect(tractStaging.shown - before.shown, 'shown, with the hook').to.equal(2);
    expect(difference(await viewerPixels(hooked), streamedPixels).maxAbs, 'largest difference, with the hook').to.equal(0);
  });

  it('the parse worker sends only the tracts the budget keeps', async () => {
    const before = workerTraffic.geometryBytes;
    const whole = await layerViewer({});
    expect(lastParseThread).to.equal('worker');
    const wholeBytes = workerTraffic.geometryBytes - before;
    expect(wholeBytes).to.be.at.least(whole.layer.summary!.gpuMb * 2 ** 20 * 0.9);

    const start = workerTraffic.geometryBytes;
    const cut = await layerViewer({ 'gpu-memory-budget': '2' });
    expect(cut.layer.summary!.budget!.kept).to.be.below(cut.layer.summary!.budget!.of);
    // The whole file's cut, and a partial picture's if one was shown (each cut to 2 MB), with their
    // per-tract tables (hashes, starts, lengths: 28 bytes a tract kept).
    const sent = workerTraffic.geometryBytes - start;
    expect(sent).to.be.above(0).and.at.most(2 * (2 * 2 ** 20 + 28 * cut.layer.summary!.budget!.kept));
    expect(sent).to.be.below(wholeBytes / 3);
  });

  it('the controls panel says what the budget kept; tubes (a texture copy on WebGL2) keep fewer', async () => {
    const { viewer, layer } = await layerViewer({ 'gpu-memory-budget': '2', controls: '' });
    expect(viewer.shadowRoot!.querySelector('[part~="tract-layer"]')!.textContent).to.match(/GPU budget: \d+ % of the tracts \([\d,]+ of 10,000\)/);
    const lines = layer.summary!.budget!.kept;
    layer.setAttribute('shape', 'tubes');
    await viewer.renderComplete;
    expect(layer.summary!.budget!.kept).to.be.below(lines);
    expect(layer.summary!.gpuMb).to.be.at.most(2);
  });

  it('a budget that is not a size is refused with bad-attribute; the budget stays', async () => {
    const { viewer, layer } = await layerViewer({ 'gpu-memory-budget': '2' });
    const kept = layer.summary!.budget!.kept;
    const errors: ErrorEventDetail[] = [];
    viewer.addEventListener('error', (e) => errors.push((e as CustomEvent<ErrorEventDetail>).detail));
    viewer.setAttribute('gpu-memory-budget', '-5');
    await viewer.renderComplete;
    expect(errors.map((e) => [e.code, e.attribute])).to.deep.equal([['bad-attribute', 'gpu-memory-budget']]);
    expect(layer.summary!.budget!.kept).to.equal(kept);
  });
});
