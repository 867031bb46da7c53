// The regions' selection evaluated on the GPU (src/render/selection-pass.ts, WebGL2) equals the CPU
// rule (src/tracts/selection.ts, unit-tested against a brute force), index for index, on the 10k
// demo tractogram: spheres, a box, an endpoint region, a label volume, five regions at once (two
// draw targets of four channels), and a moved region. The GPU path is forced (by default a software
// context, as on this machine, leaves the selection to the CPU) and seen to run: its inputs (the
// points and their streamline, 16 bytes a point) are on the GPU while it selects and not without it.
import { expect } from '@esm-bundle/chai';
import '../../src/brain-volume-viewer.js';
import type { BrainVolumeViewer } from '../../src/brain-volume-viewer.js';
import type { SelectionEventDetail } from '../../src/events.js';
import { parseNifti, parseTractogram } from '../../src/loaders/index.js';
import type { Tractogram } from '../../src/loaders/types.js';
import { setSelectionDeviceForTesting } from '../../src/test-hooks.js';
import { invertRowMajor, regionSelection, selectedIndices, type Region } from '../../src/tracts/selection.js';
import { mountViewer, unmountAll } from './support/images.js';

const TRACTS = '/shared-data/tracts/synthetic_10k.trk';
const LABELS = '/test/fixtures/colour/labels_int16.nii.gz';

type Roi = Record<string, string>;
/** Region sets as markup, each with the regions the CPU reference gets. */
const SETS: { name: string; rois: Roi[] }[] = [
  { name: 'an include sphere', rois: [{ center: '-30 -20 20', radius: '8' }] },
  { name: 'an include sphere and an exclude box', rois: [{ center: '-30 -20 20', radius: '12' }, { shape: 'box', center: '0 -20 10', size: '4 60 40', mode: 'exclude' }] },
  { name: 'an endpoint sphere', rois: [{ center: '40 -30 10', radius: '10', mode: 'endpoint' }] },
  { name: 'a label volume (labels 2 and 3)', rois: [{ src: LABELS, labels: '2 3' }] },
  {
    name: 'five regions (two draw targets)',
    rois: [
      { center: '0 0 0', radius: '30' },
      { shape: 'box', center: '0 0 0', size: '80 80 80' },
      { center: '60 0 0', radius: '5', mode: 'exclude' },
      { center: '-60 0 0', radius: '5', mode: 'exclude' },
      { center: '0 -10 0', radius: '45', mode: 'endpoint' },
    ],
  },
];

const triple = (text: string) => text.trim().split(/\s+/).map(Number) as [number, number, number];

async function referenceRegions(rois: Roi[]): Promise<Region[]> {
  const regions: Region[] = [];
  for (const roi of rois) {
    const mode = (roi.mode ?? 'include') as Region['mode'];
    if (roi.src) {
      const volume = parseNifti(new Uint8Array(await (await fetch(roi.src)).arrayBuffer()));
      const labels = new Set(roi.labels!.split(' ').map(Number));
      regions.push({ shape: { kind: 'labels', volume, labels, worldToVoxel: invertRowMajor(Array.from(volume.affine)) }, mode });
    } else if (roi.shape === 'box') {
      const c = triple(roi.center!);
      const size = triple(roi.size!);
      const min = c.map((v, a) => v - size[a]! / 2) as [number, number, number];
      const max = c.map((v, a) => v + size[a]! / 2) as [number, number, number];
      regions.push({ shape: { kind: 'box', min, max }, mode });
    } else regions.push({ shape: { kind: 'sphere', center: triple(roi.center!), radius: Number(roi.radius) }, mode });
  }
  return regions;
}

function nextSelection(viewer: BrainVolumeViewer): Promise<SelectionEventDetail> {
  return new Promise((resolve) => viewer.addEventListener('selection', (e) => resolve((e as CustomEvent<SelectionEventDetail>).detail), { once: true }));
}

async function select(viewer: BrainVolumeViewer, rois: Roi[]): Promise<HTMLElement[]> {
  const selected = nextSelection(viewer);
  const elements = rois.map((attributes) => {
    const roi = document.createElement('bvv-roi');
    roi.hidden = true;
    for (const [name, value] of Object.entries(attributes)) roi.setAttribute(name, value);
    return roi;
  });
  viewer.append(...elements);
  await selected;
  return elements;
}

describe('the regions\' selection on the GPU', function () {
  let tracts: Tractogram;
  before(async () => {
    tracts = parseTractogram(new Uint8Array(await (await fetch(TRACTS)).arrayBuffer()));
  });
  // On the GPU even where the context is software (as here: by default the CPU runs it there).
  beforeEach(() => setSelectionDeviceForTesting('gpu'));
  afterEach(() => {
    setSelectionDeviceForTesting('auto');
    unmountAll();
  });

  for (const { name, rois } of SETS) {
    it(`equals the CPU's index for index: ${name}`, async () => {
      const viewer = mountViewer({ 'hide-volume': '', tracts: TRACTS });
      await viewer.renderComplete;
      const before = viewer.gpuResources.bytes;
      await select(viewer, rois);
      const onGpu = viewer.selectedStreamlines();
      const reference = selectedIndices(regionSelection(tracts, await referenceRegions(rois)));
      expect(reference.length, 'the regions select some streamlines, not all').to.be.within(1, tracts.offsets.length - 2);
      expect(onGpu.length, 'as many').to.equal(reference.length);
      expect([...onGpu].every((s, i) => s === reference[i]), 'the same streamlines').to.equal(true);
      if (viewer.activeRenderer === 'webgl2') {
        const points = tracts.points.length / 3;
        expect(viewer.gpuResources.bytes - before, 'the GPU path ran: its inputs are on the GPU').to.be.at.least((points + 2) * 16);
      }
    });
  }

  it('a moved region selects again on the GPU as on the CPU; without the GPU path the same', async () => {
    const viewer = mountViewer({ 'hide-volume': '', tracts: TRACTS });
    await viewer.renderComplete;
    const [roi] = await select(viewer, [{ center: '-30 -20 20', radius: '8' }]);
    for (const center of ['-20 -20 20', '10 30 -5']) {
      const moved = nextSelection(viewer);
      roi!.setAttribute('center', center);
      await moved;
      const reference = selectedIndices(regionSelection(tracts, await referenceRegions([{ center, radius: '8' }])));
      expect([...viewer.selectedStreamlines()], center).to.deep.equal([...reference]);
    }
    unmountAll();
    setSelectionDeviceForTesting('cpu');
    const cpu = mountViewer({ 'hide-volume': '', tracts: TRACTS });
    await cpu.renderComplete;
    const before = cpu.gpuResources.bytes;
    await select(cpu, [{ center: '10 30 -5', radius: '8' }]);
    const reference = selectedIndices(regionSelection(tracts, await referenceRegions([{ center: '10 30 -5', radius: '8' }])));
    expect([...cpu.selectedStreamlines()]).to.deep.equal([...reference]);
    const points = tracts.points.length / 3;
    expect(cpu.gpuResources.bytes - before, 'no GPU inputs on the CPU path').to.be.below(points * 2);
  });
});
