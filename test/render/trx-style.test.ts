// TRX tracts: per-streamline (dps) and per-point (dpv) arrays as colouring choices, groups as
// toggles (attribute and controls panel), unknown names reported as `error` without losing the scene.
import { expect } from '@esm-bundle/chai';
import '../../src/brain-volume-viewer.js';
import type { ErrorEventDetail } from '../../src/events.js';
import { difference, expectMismatch, expectNotBlank, mountViewer, saveImage, unmountAll, viewerPixels } from './support/images.js';

const TRX = '/shared-data/tracts/synthetic_10k.trx';

describe('TRX colouring and groups', function () {
  afterEach(unmountAll);

  it('tract-color="dps:length_mm" and "dpv:arc_mm" recolour the tracts; tract-groups shows one group', async () => {
    const viewer = mountViewer({ tracts: TRX, azimuth: '30' });
    const direction = await viewerPixels(viewer);
    expectNotBlank(direction, 'direction colours');
    viewer.tractColormap = 'blue-white-red';
    viewer.tractColor = 'dps:length_mm';
    const byLength = await viewerPixels(viewer);
    viewer.tractColor = 'dpv:arc_mm';
    const byArc = await viewerPixels(viewer);
    await saveImage('trx-direction', direction);
    await saveImage('trx-dps-length', byLength);
    await saveImage('trx-dpv-arc', byArc);
    expectMismatch(byLength, direction, 'dps colouring');
    expectMismatch(byArc, byLength, 'dpv colouring');
    // Blue through white to red (tract-colormap): no green-dominant pixel is left, unlike the direction colours.
    const greenDominant = (p: Uint8ClampedArray) => {
      let n = 0;
      for (let i = 0; i < p.length; i += 4) if (p[i + 1]! > 100 && p[i + 1]! > p[i]! + 40 && p[i + 1]! > p[i + 2]! + 40) n++;
      return n;
    };
    expect(greenDominant(direction)).to.be.greaterThan(100);
    expect(greenDominant(byLength)).to.equal(0);

    viewer.tractColor = 'direction';
    viewer.tractGroups = 'long';
    const long = await viewerPixels(viewer);
    viewer.tractGroups = 'short';
    const short = await viewerPixels(viewer);
    viewer.tractGroups = '';
    const all = await viewerPixels(viewer);
    expect(difference(all, direction).maxAbs, 'all groups = no filter').to.equal(0);
    expectMismatch(long, all, 'the long group alone');
    expectMismatch(short, long, 'short vs long');
  });

  it('an unknown array or group fires error "unsupported" naming the choices, and keeps drawing the tracts', async () => {
    const viewer = mountViewer({ tracts: TRX });
    const before = await viewerPixels(viewer);
    const errors: ErrorEventDetail[] = [];
    viewer.addEventListener('error', (e) => errors.push(e.detail));
    viewer.tractColor = 'dps:nope';
    const after = await viewerPixels(viewer);
    expect(errors).to.have.length(1);
    expect(errors[0]).to.include({ layer: 'tracts', code: 'unsupported' });
    expect(errors[0]!.message).to.contain('dps:length_mm');
    expect(difference(after, before).maxAbs, 'direction colours kept').to.equal(0);
    viewer.tractColor = 'direction';
    viewer.tractGroups = 'medium';
    await viewer.renderComplete;
    expect(errors).to.have.length(2);
    expect(errors[1]!.message).to.contain('long, short');
  });

  it('the controls panel has a toggle per group; unchecking one shows the other group only', async () => {
    const viewer = mountViewer({ tracts: TRX, controls: '' });
    await viewer.renderComplete;
    await viewer.updateComplete;
    const boxes = [...viewer.shadowRoot!.querySelectorAll<HTMLInputElement>('input[type="checkbox"][id^="bvv-group-"]')];
    expect(boxes.map((b) => b.labels?.[0]?.textContent?.trim())).to.deep.equal(['Group long', 'Group short']);
    expect(boxes.every((b) => b.checked)).to.equal(true);
    boxes[1]!.click();
    expect(viewer.tractGroups).to.equal('long');
    await viewer.updateComplete;
    boxes[0]!.click();
    expect(viewer.hideTracts, 'no group left: the tracts are hidden').to.equal(true);
  });
});
