// The saturation cap (issue 16, level of detail): a refined frame with tract-detail="auto" whose tracts
// cover their pixels more than SATURATION_OVERDRAW times over draws the first tracts in fraction-hash
// order that do (the picture of max-tracts = that count), and says so in the `render` event; full detail,
// a larger view, a threshold, a minimum length or regions draw every tract shown.
import { expect } from '@esm-bundle/chai';
import '../../src/brain-volume-viewer.js';
import type { BrainVolumeViewer } from '../../src/brain-volume-viewer.js';
import type { RenderEventDetail } from '../../src/events.js';
import { difference, expectSameAsGpu, mountViewer, unmountAll, viewerPixels } from './support/images.js';

const TRACTS = '/shared-data/tracts/synthetic_10k.trk';
/** support/tolerance.ts: two states that must draw the same scene. */
const SAME_SCENE = 'same-scene';
/**
 * 10k tracts (879 m of them) at zoom 0.5 on 48 px: about 400 lines over each pixel of their box
 * (128 px at zoom 1: about 63, under the cap, as in the other render tests).
 */
const SATURATED = { tracts: TRACTS, zoom: '0.5', opacity: '0' };
const SMALL_PX = 48;

/** The viewer's last `render` event after `change`, once the refined frame is drawn. */
async function renderAfter(viewer: BrainVolumeViewer, change: () => void): Promise<RenderEventDetail> {
  let last: RenderEventDetail | null = null;
  const listen = (e: Event) => (last = (e as CustomEvent<RenderEventDetail>).detail);
  viewer.addEventListener('render', listen);
  change();
  await viewer.renderComplete;
  viewer.removeEventListener('render', listen);
  expect(last, 'a render event').to.not.equal(null);
  return last!;
}

async function mounted(attributes: Record<string, string>, size = SMALL_PX): Promise<{ viewer: BrainVolumeViewer; render: RenderEventDetail }> {
  const viewer = mountViewer(attributes, size);
  let last: RenderEventDetail | null = null;
  viewer.addEventListener('render', (e) => (last = (e as CustomEvent<RenderEventDetail>).detail));
  await viewer.renderComplete;
  return { viewer, render: last! };
}

describe('tract saturation cap', function () {
  this.timeout(120000);
  afterEach(unmountAll);

  it('draws the first tracts that saturate the pixels: the picture of max-tracts = that count; the render event says so', async () => {
    const { viewer, render } = await mounted(SATURATED);
    expect(render.quality).to.equal('full');
    expect(render.saturated).to.equal(true);
    const drawn = render.tracts;
    expect(drawn).to.be.above(1000).and.below(10000);
    const capped = await viewerPixels(viewer);

    const { viewer: prefix, render: prefixRender } = await mounted({ ...SATURATED, 'max-tracts': String(drawn) });
    expect(prefixRender).to.include({ tracts: drawn, saturated: false });
    expectSameAsGpu(capped, await viewerPixels(prefix), SAME_SCENE, 'saturation cap vs max-tracts');

    // Full detail draws them all: another picture.
    const { viewer: full, render: fullRender } = await mounted({ ...SATURATED, 'tract-detail': 'full' });
    expect(fullRender).to.include({ tracts: 10000, saturated: false });
    expect(difference(capped, await viewerPixels(full)).outliers).to.be.above(10);
  });

  it('a larger view, a minimum length or a threshold (hiding tracts the cap cannot count): every tract', async () => {
    const { render: large } = await mounted(SATURATED, 128);
    expect(large).to.include({ tracts: 10000, saturated: false });
    const { render: minLength } = await mounted({ ...SATURATED, 'min-tract-length': '1' });
    expect(minLength).to.include({ tracts: 10000, saturated: false });

    const { viewer } = await mounted({ zoom: SATURATED.zoom, opacity: SATURATED.opacity });
    const layer = document.createElement('bvv-tracts');
    layer.setAttribute('src', TRACTS);
    expect((await renderAfter(viewer, () => viewer.append(layer))).saturated).to.equal(true);
    expect(await renderAfter(viewer, () => layer.setAttribute('threshold', '0 1000'))).to.include({ tracts: 10000, saturated: false });
  });

  it('regions: every tract (the cap does not know the density the selection leaves)', async () => {
    const { viewer } = await mounted(SATURATED);
    const roi = document.createElement('bvv-roi');
    roi.setAttribute('shape', 'sphere');
    roi.setAttribute('center', '0 0 0');
    roi.setAttribute('radius', '30');
    expect(await renderAfter(viewer, () => viewer.append(roi))).to.include({ tracts: 10000, saturated: false });
  });
});
