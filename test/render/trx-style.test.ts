// TRX tracts: per-streamline (dps) and per-point (dpv) arrays as colouring choices, groups as
// toggles (attribute and controls panel), unknown names reported as `error` without losing the scene.
// Each picture is compared with the CPU reference of what docs/api.md says it shows (`tract-color`,
// `tract-groups`), so a swapped group or a reversed colour scale fails.
import { expect } from '@esm-bundle/chai';
import '../../src/brain-volume-viewer.js';
import type { ErrorEventDetail } from '../../src/events.js';
import type { TrxTractogram } from '../../src/loaders/types.js';
import { difference, expectMatch, expectMismatch, mountViewer, saveImage, unmountAll, viewerPixels, TEST_SIZE_PX } from './support/images.js';
import { referenceRender, type ReferenceScene, type ReferenceTracts } from './support/reference-raycaster.js';

const TRX = '/shared-data/tracts/synthetic_10k.trx';
const KEY = 'trx-10k';

/** The reference of the TRX tracts alone at azimuth 30, in a colouring and a group selection. */
function trxScene(trx: TrxTractogram, colour: ReferenceTracts['colour'] | undefined, groups: string[] = []): ReferenceScene {
  const include = groups.length ? new Set(groups.flatMap((g) => [...trx.groups[g]!])) : undefined;
  return {
    widthPx: TEST_SIZE_PX,
    heightPx: TEST_SIZE_PX,
    pose: { azimuthDeg: 30, elevationDeg: 0, zoom: 1 },
    background: [0, 0, 0],
    tracts: { data: trx, minLengthMm: 0, offsetMm: [0, 0, 0], ...(colour ? { colour } : {}), ...(include ? { include } : {}) },
  };
}

describe('TRX colouring and groups', function () {
  afterEach(unmountAll);

  it('tract-color="dps:length_mm" and "dpv:arc_mm" recolour the tracts; tract-groups shows one group', async () => {
    // tract-detail="full": the reference draws every point (simplification has its own test, fibre-lod).
    // The map and the range are set: the reference draws `t = (value − lo)/(hi − lo)` through
    // blue-white-red as docs/api.md states it (the default range is a percentile rule of its own).
    const viewer = mountViewer({ tracts: TRX, azimuth: '30', 'tract-detail': 'full', 'tract-colormap': 'blue-white-red' });
    const direction = await viewerPixels(viewer);
    const trx = viewer.tractogram as TrxTractogram;
    const byLengthColour = { kind: 'dps' as const, ...trx.dps.length_mm!, range: [30, 150] as [number, number] };
    const byArcColour = { kind: 'dpv' as const, ...trx.dpv.arc_mm!, range: [0, 150] as [number, number] };
    viewer.tractColor = 'dps:length_mm';
    viewer.tractRange = byLengthColour.range.join(' ');
    const byLength = await viewerPixels(viewer);
    viewer.tractColor = 'dpv:arc_mm';
    viewer.tractRange = byArcColour.range.join(' ');
    const byArc = await viewerPixels(viewer);
    await saveImage('trx-direction', direction);
    await saveImage('trx-dps-length', byLength);
    await saveImage('trx-dpv-arc', byArc);
    const directionReference = referenceRender(trxScene(trx, undefined));
    const lengthReference = referenceRender(trxScene(trx, byLengthColour));
    await saveImage('trx-direction.reference', directionReference);
    await saveImage('trx-dps-length.reference', lengthReference);
    expectMatch(direction, directionReference, KEY, 'direction colours');
    expectMatch(byLength, lengthReference, KEY, 'dps:length_mm');
    expectMatch(byArc, referenceRender(trxScene(trx, byArcColour)), KEY, 'dpv:arc_mm');
    // A reversed scale (red for the minimum) must not pass.
    const reversed = { ...byLengthColour, range: [byLengthColour.range[1], byLengthColour.range[0]] as [number, number] };
    expectMismatch(byLength, referenceRender(trxScene(trx, reversed)), KEY, 'dps:length_mm with the scale reversed');

    viewer.tractColor = 'direction';
    viewer.tractRange = '';
    viewer.tractGroups = 'long';
    const long = await viewerPixels(viewer);
    viewer.tractGroups = 'short';
    const short = await viewerPixels(viewer);
    viewer.tractGroups = '';
    const all = await viewerPixels(viewer);
    expect(difference(all, direction).maxAbs, 'all groups = no filter').to.equal(0);
    const longReference = referenceRender(trxScene(trx, undefined, ['long']));
    const shortReference = referenceRender(trxScene(trx, undefined, ['short']));
    await saveImage('trx-group-long', long);
    await saveImage('trx-group-long.reference', longReference);
    await saveImage('trx-group-short', short);
    await saveImage('trx-group-short.reference', shortReference);
    expectMatch(long, longReference, KEY, 'the long group alone');
    expectMatch(short, shortReference, KEY, 'the short group alone');
    expectMismatch(long, shortReference, KEY, 'the long group against the short one');
    expectMismatch(short, longReference, KEY, 'the short group against the long one');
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
    // An invariant: the rejected request changes no pixel (the colours themselves are compared above).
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
