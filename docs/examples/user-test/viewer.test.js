// A rendering test of a page that embeds <brain-volume-viewer>, for @web/test-runner (mocha + chai).
// Copy it into your project; run with e.g. `npx wtr docs/examples/user-test/viewer.test.js --node-resolve`.
import { expect } from '@esm-bundle/chai';
import 'brain-volume-viewer';

/** Decodes a PNG blob into RGBA bytes, without colour management. */
async function pixelsOf(blob) {
  const bitmap = await createImageBitmap(blob, { colorSpaceConversion: 'none', premultiplyAlpha: 'none' });
  const canvas = new OffscreenCanvas(bitmap.width, bitmap.height);
  const context = canvas.getContext('2d');
  context.drawImage(bitmap, 0, 0);
  return context.getImageData(0, 0, bitmap.width, bitmap.height).data;
}

describe('my page shows the brain', () => {
  it('draws the volume with its tracts', async () => {
    const viewer = document.createElement('brain-volume-viewer');
    // A fixed size in CSS pixels; the test runner's page is at devicePixelRatio 1.
    viewer.style.width = viewer.style.height = '128px';
    viewer.setAttribute('src', '/test/fixtures/mni152_brain_mask_2mm.nii.gz');
    viewer.setAttribute('opacity', '3');
    document.body.append(viewer);

    const errors = [];
    viewer.addEventListener('error', (e) => errors.push(e.detail));
    // Resolves once every load has finished (or failed) and the current state is drawn and
    // finished on the GPU.
    await viewer.renderComplete;
    expect(errors).to.deep.equal([]);

    const pixels = await pixelsOf(await viewer.snapshot());
    expect(pixels.length).to.equal(128 * 128 * 4);
    // Not one flat colour: something was drawn. (No reference picture applies here: a page's own test
    // has none to compare with. This project's render tests compare every picture with a CPU model of
    // the documented conventions instead, test/render/support/reference-raycaster.ts.)
    const first = pixels.slice(0, 3).join();
    let distinct = false;
    for (let i = 4; i < pixels.length && !distinct; i += 4) distinct = pixels.slice(i, i + 3).join() !== first;
    expect(distinct).to.equal(true);

    // Change something, then wait for the frame that shows it.
    viewer.azimuth = 90;
    await viewer.renderComplete;
    const side = await pixelsOf(await viewer.snapshot());
    expect(side).to.not.deep.equal(pixels);
    viewer.remove();
  });
});
