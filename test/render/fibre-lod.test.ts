// Simplified tracts (Douglas-Peucker to FIBRE_SIMPLIFY_MM, drawn only where a pixel spans at least
// twice that) move no line by more than half a pixel, but in a dense tractogram a sub-pixel move
// changes which of the many fibres in a pixel wins the depth test, and whether a line covers a pixel
// centre. That is a change of which fibre colours a pixel, never a missing or misplaced fibre, so
// this comparison has its own, stated tolerance (measured on the 10k tracts at 128 px, SwiftShader:
// 1.2 % of pixels differ, mean 0.73 levels). `tract-detail="full"` turns simplification off.
import { expect } from '@esm-bundle/chai';
import '../../src/brain-volume-viewer.js';
import { setFibreSimplificationForTesting } from '../../src/test-hooks.js';
import { difference, expectMatch, expectMismatch, mountViewer, saveImage, unmountAll, viewerPixels, TEST_SIZE_PX } from './support/images.js';
import { referenceRender, type ReferenceScene } from './support/reference-raycaster.js';
import { referenceOfViewer } from './support/viewer-reference.js';
import { PIXEL_TOLERANCE } from './support/tolerance.js';

/** Share of pixels simplification may recolour (beyond PIXEL_TOLERANCE). */
const LOD_OUTLIER_FRACTION = 0.025;
/** Mean absolute channel change simplification may cause (levels of 255). */
const LOD_MEAN_TOLERANCE = 1.5;

const DATA = '/shared-data';
const SCENE = {
  src: `${DATA}/volumes/mni152_t1_2mm_float32.nii`,
  tracts: `${DATA}/tracts/synthetic_10k.trk`,
  opacity: '2',
  azimuth: '25',
  elevation: '15',
};

let lastReference: ReferenceScene | null = null;

async function render(attributes: Record<string, string>, simplify: boolean): Promise<Uint8ClampedArray> {
  setFibreSimplificationForTesting(simplify);
  const viewer = mountViewer(attributes);
  const pixels = await viewerPixels(viewer);
  lastReference = referenceOfViewer(viewer, TEST_SIZE_PX, TEST_SIZE_PX);
  viewer.remove();
  return pixels;
}

describe('simplified tracts', function () {
  afterEach(() => {
    setFibreSimplificationForTesting(true);
    unmountAll();
  });

  for (const renderer of ['webgl2', 'webgl1']) {
    it(`the 10k tracts in a translucent MNI T1 look the same simplified (${renderer})`, async () => {
      const attributes = { ...SCENE, renderer };
      const simplified = await render(attributes, true);
      const full = await render(attributes, false);
      const fullReference = lastReference!;
      await saveImage(`tracts-simplified.${renderer}`, simplified);
      await saveImage(`tracts-full.${renderer}`, full);
      // Every point drawn: the picture the reference draws (the MNI T1 at its default window, the 10k tracts).
      const reference = referenceRender(fullReference);
      await saveImage(`tracts-full.${renderer}.reference`, reference);
      expectMatch(full, reference, 'mni2mm-10k-tracts', `MNI T1 with the 10k tracts, every point (${renderer})`);
      const d = difference(simplified, full);
      console.log(`${renderer} simplified vs full: mean ${d.meanAbs.toFixed(3)} max ${d.maxAbs} outliers ${d.outliers} (> ${PIXEL_TOLERANCE} levels)`);
      expect(d.outliers / d.pixels, 'share of recoloured pixels').to.be.at.most(LOD_OUTLIER_FRACTION);
      expect(d.meanAbs, 'mean change').to.be.at.most(LOD_MEAN_TOLERANCE);
      // tract-detail="full" draws exactly what the element draws with simplification off.
      const detailFull = await render({ ...attributes, 'tract-detail': 'full' }, true);
      expect(difference(detailFull, full).maxAbs, 'tract-detail="full"').to.equal(0);
      // The fibres are a large part of this picture: the reference without them must not match.
      expectMismatch(full, referenceRender({ ...fullReference, tracts: undefined } as ReferenceScene), 'mni2mm-10k-tracts', 'the MNI T1 without its tracts');
    });
  }
});
