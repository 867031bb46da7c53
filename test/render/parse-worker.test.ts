// Volumes and tracts are parsed (and tracts packed) in a worker when one can start, on the page
// otherwise; both must give the same picture, the same coded errors, and leave the page's own
// buffers alone.
import { expect } from '@esm-bundle/chai';
import '../../src/brain-volume-viewer.js';
import type { ErrorEventDetail } from '../../src/events.js';
import { lastParseThread } from '../../src/parse/client.js';
import { setParseWorkerForTesting } from '../../src/test-hooks.js';
import { difference, expectMatch, mountViewer, saveImage, unmountAll, viewerPixels, TEST_SIZE_PX } from './support/images.js';
import { referenceRender } from './support/reference-raycaster.js';
import { referenceOfViewer } from './support/viewer-reference.js';

const VOLUME = '/test/fixtures/mni152_brain_mask_2mm.nii.gz';
const TRACTS = '/shared-data/tracts/synthetic_10k.trk';

describe('the parse worker', function () {
  afterEach(() => {
    setParseWorkerForTesting(true);
    unmountAll();
  });

  it('parses and packs in the worker, with the picture of parsing on the page', async () => {
    // tract-detail="full": the reference draws every point.
    const attributes = { src: VOLUME, tracts: TRACTS, opacity: '2', azimuth: '20', 'tract-detail': 'full' };
    const viewer = mountViewer(attributes);
    const inWorker = await viewerPixels(viewer);
    expect(lastParseThread).to.equal('worker');
    const reference = referenceRender(referenceOfViewer(viewer, TEST_SIZE_PX, TEST_SIZE_PX));
    await saveImage('mask-10k-tracts.gpu', inWorker);
    await saveImage('mask-10k-tracts.reference', reference);
    expectMatch(inWorker, reference, 'mask-10k-tracts', 'parsed in the worker');
    unmountAll();
    setParseWorkerForTesting(false);
    const onPage = await viewerPixels(mountViewer(attributes));
    expect(lastParseThread).to.equal('page');
    expect(difference(inWorker, onPage).maxAbs).to.equal(0);
  });

  it('a bad file gives the same coded error from the worker', async () => {
    const viewer = mountViewer({ src: VOLUME });
    await viewer.renderComplete;
    const errors: ErrorEventDetail[] = [];
    viewer.addEventListener('error', (e) => errors.push(e.detail));
    viewer.src = '/test/fixtures/bad/nii_bad_magic.nii';
    await viewer.renderComplete;
    viewer.tracts = '/test/fixtures/bad/trk_n_count_too_large.trk';
    await viewer.renderComplete;
    expect(lastParseThread).to.equal('worker');
    expect(errors.map((e) => [e.layer, e.code])).to.deep.equal([
      ['volume', 'bad-magic'],
      ['tracts', 'truncated'],
    ]);
    expect(viewer.volume?.dims.slice(0, 3), 'the previous volume stays').to.deep.equal([99, 117, 95]);
  });

  it('a buffer the page hands over is not detached', async () => {
    const bytes = await (await fetch('/test/fixtures/nibabel_standard.trk')).arrayBuffer();
    const viewer = mountViewer();
    viewer.tractogram = bytes;
    await viewer.renderComplete;
    expect(viewer.tractogram?.offsets.length).to.be.greaterThan(1);
    expect(bytes.byteLength, 'still usable by the page').to.be.greaterThan(0);
  });
});
