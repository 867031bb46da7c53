// The paper's own input format: a 4096² PNG of 16 x 16 slices of 256², read as a volume.
import { expect } from '@esm-bundle/chai';
import '../../src/brain-volume-viewer.js';
import { expectMatch, expectSameAsGpu, mountViewer, saveImage, unmountAll, viewerPixels, TEST_SIZE_PX } from './support/images.js';
import { referenceRender } from './support/reference-raycaster.js';
import { referenceOfViewer } from './support/viewer-reference.js';

const PAPER = '/shared-data/paper';

describe('mosaic images as src', function () {
  afterEach(unmountAll);

  for (const renderer of ['webgl1', 'webgl2'] as const) {
    it(`the paper's mosaic PNG renders like the NIfTI made from the same slices (${renderer})`, async () => {
      const attributes = { renderer, opacity: '12', azimuth: '30', elevation: '10' };
      const fromMosaic = mountViewer({ ...attributes, src: `${PAPER}/mosaic_4096.png`, 'mosaic-slices': '256', 'mosaic-columns': '16' });
      const mosaicPixels = await viewerPixels(fromMosaic);
      expect(fromMosaic.volume?.dims).to.deep.equal([256, 256, 256]);
      if (renderer === 'webgl1') expect(fromMosaic.mosaicLayout?.downsample).to.deep.equal([1, 1, 1]);
      fromMosaic.remove();
      const fromNifti = mountViewer({ ...attributes, src: `${PAPER}/orig_T1_256.nii.gz` });
      const niftiPixels = await viewerPixels(fromNifti);
      await saveImage(`paper-mosaic.${renderer}`, mosaicPixels);
      await saveImage(`paper-nifti.${renderer}`, niftiPixels);
      expectMatch(niftiPixels, referenceRender(referenceOfViewer(fromNifti, TEST_SIZE_PX, TEST_SIZE_PX)), 'paper-t1', `paper T1 NIfTI (${renderer})`);
      expectSameAsGpu(mosaicPixels, niftiPixels, 'paper-mosaic-vs-nifti', `mosaic vs NIfTI (${renderer})`);
    });
  }

  it('a mosaic without mosaic-slices / mosaic-columns fires error unsupported', async () => {
    const viewer = mountViewer();
    const failed = new Promise<CustomEvent>((resolve) => viewer.addEventListener('error', (e) => resolve(e as CustomEvent), { once: true }));
    viewer.src = `${PAPER}/mosaic_4096.png`;
    const { detail } = await failed;
    expect(detail.code).to.equal('unsupported');
    expect(detail.message).to.match(/mosaic-slices/);
  });

  it('max-mosaic-size 1024 packs the paper volume as 128 x 128 x 64 (the paper\'s mobile size)', async () => {
    const viewer = mountViewer({ renderer: 'webgl1', 'max-mosaic-size': '1024', src: `${PAPER}/orig_T1_256.nii.gz` });
    const pixels = await viewerPixels(viewer);
    const layout = viewer.mosaicLayout!;
    // The reference box-filters by the reported factors itself (reference/volume.ts mosaicStorage).
    expectMatch(pixels, referenceRender(referenceOfViewer(viewer, TEST_SIZE_PX, TEST_SIZE_PX)), 'paper-t1-mosaic-1024', 'mobile-sized mosaic');
    expect([layout.tileWidth, layout.tileHeight, layout.slices]).to.deep.equal([128, 128, 64]);
    expect(layout.downsample).to.deep.equal([2, 2, 4]);
    expect([layout.textureWidth, layout.textureHeight]).to.deep.equal([1024, 1024]);
  });
});
