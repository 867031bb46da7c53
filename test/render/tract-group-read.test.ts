// A TRX read for its `groups` alone (issue 16): by HTTP range requests where the server serves them
// (/range/, scripts/range-server.mjs), else from one download (/no-range/). Asserts on the work done
// (bytes, requests, streamlines read) and on the picture: the same as the whole file drawn with the
// same `groups`, `fraction` and `random` colours (they hash the file's indices), never on time.
import { expect } from '@esm-bundle/chai';
import '../../src/brain-volume-viewer.js';
import type { BrainVolumeViewer } from '../../src/brain-volume-viewer.js';
import type { BvvTracts } from '../../src/layers/bvv-tracts.js';
import type { LoadEventDetail } from '../../src/events.js';
import { parseTrx } from '../../src/loaders/index.js';
import { difference, expectNotBlank, mountViewer, saveImage, unmountAll, viewerPixels } from './support/images.js';

const FILE = 'tracts/synthetic_10k.trx';
/** The file's dpv member (dpv/arc_mm.float16), which a range read leaves out. */
const DPV_BYTES = 1430068;
const VIEW = { src: '/shared-data/volumes/mni152_t1_2mm_float32.nii', 'hide-volume': '', background: '#000000', azimuth: '30', elevation: '20' };
const STYLE = { groups: 'long', fraction: '0.3', color: 'random' };

function addLayer(viewer: BrainVolumeViewer, attributes: Record<string, string>): BvvTracts {
  const child = document.createElement('bvv-tracts');
  for (const [name, value] of Object.entries(attributes)) child.setAttribute(name, value);
  viewer.append(child);
  return child;
}

/** The next `load` of `child` (after the viewer's own). */
function loadOf(viewer: BrainVolumeViewer, child: Element): Promise<LoadEventDetail> {
  return new Promise((resolve, reject) => {
    const onLoad = (e: Event) => {
      const detail = (e as CustomEvent<LoadEventDetail>).detail;
      if (detail.target !== child) return;
      off();
      resolve(detail);
    };
    const onError = (e: Event) => {
      if ((e as CustomEvent).detail.target !== child) return;
      off();
      reject(new Error((e as CustomEvent).detail.message));
    };
    const off = () => {
      viewer.removeEventListener('load', onLoad);
      viewer.removeEventListener('error', onError);
    };
    viewer.addEventListener('load', onLoad);
    viewer.addEventListener('error', onError);
  });
}

describe('a TRX read for its groups alone', () => {
  afterEach(unmountAll);

  it('by ranges, or one download without Range: only the group is read, and it draws as the whole file with the same groups', async () => {
    const bytes = new Uint8Array(await (await fetch(`/shared-data/${FILE}`)).arrayBuffer());
    const file = parseTrx(bytes);
    const long = new Set(file.groups.long);

    // The reference: the whole file handed over, drawn with the same groups, fraction and colours.
    const whole = mountViewer(VIEW);
    const wholeLayer = addLayer(whole, STYLE);
    const wholeLoaded = loadOf(whole, wholeLayer);
    wholeLayer.tractogram = bytes.slice().buffer;
    await wholeLoaded;
    const reference = await viewerPixels(whole);
    expect(wholeLayer.summary!.groupRead).to.equal(null);
    expect(wholeLayer.summary!.streamlines).to.equal(10000);
    expectNotBlank(reference, 'the long group');
    unmountAll();

    for (const route of ['range', 'no-range'] as const) {
      const viewer = mountViewer(VIEW);
      const layer = addLayer(viewer, { ...STYLE, src: `/${route}/${FILE}` });
      const progress: number[] = [];
      viewer.addEventListener('progress', (e) => {
        const streamlines = (e as CustomEvent).detail.streamlines;
        if ((e as CustomEvent).detail.target === layer && streamlines !== undefined) progress.push(streamlines);
      });
      await loadOf(viewer, layer);
      const pixels = await viewerPixels(viewer);
      await saveImage(`tract-group-read-${route}`, pixels);
      const summary = layer.summary!;
      // The group's 5000 streamlines were read, of the file's 10000.
      expect(summary.streamlines, route).to.equal(5000);
      expect(summary.drawn, route).to.equal(wholeLayer.summary!.drawn);
      const read = summary.groupRead!;
      expect(read.fileStreamlines).to.equal(10000);
      expect(read.fileBytes).to.equal(bytes.length);
      if (route === 'range') {
        expect(read.via).to.equal('ranges');
        // The directory, header, offsets, dps and groups, then the positions: several requests, and
        // never the dpv member. (This file's two groups interleave streamline by streamline, so the
        // gaps between the long group's positions are under the 64 KB that joins two ranges: nearly
        // all positions come, in a few large requests. A group stored in one run reads that run.)
        expect(read.requests).to.be.greaterThan(2);
        expect(read.bytesFetched).to.be.lessThan(bytes.length - DPV_BYTES / 2);
        expect(progress.length, 'progress with the streamlines read').to.be.greaterThan(0);
        expect(Math.max(...progress)).to.equal(5000);
      } else {
        expect(read.via).to.equal('download');
        expect(read.bytesFetched).to.equal(bytes.length);
      }
      const d = difference(pixels, reference);
      expect(d.maxAbs, `${route}: the picture of the whole file with the same groups`).to.equal(0);
      // A pick reports the streamline's index in the file: one of the long group's.
      const rect = viewer.getBoundingClientRect();
      let picked: number | undefined;
      const lit: [number, number][] = [];
      for (let y = 0; y < 128; y += 3) for (let x = 0; x < 128; x += 3) if (pixels[4 * (y * 128 + x)]! + pixels[4 * (y * 128 + x) + 1]! + pixels[4 * (y * 128 + x) + 2]! > 150) lit.push([x, y]);
      for (const [x, y] of lit.filter((_, i) => i % Math.max(1, Math.floor(lit.length / 6)) === 0).slice(0, 6)) {
        const result = await viewer.pickAt(rect.left + x + 0.5, rect.top + y + 0.5);
        if (result.layer === 'tracts') {
          picked = result.streamline;
          break;
        }
      }
      expect(picked, 'a picked streamline').to.not.equal(undefined);
      expect(long.has(picked!), `streamline ${picked} is in the long group`).to.equal(true);
      unmountAll();
    }
  });

  it('another group reads that group; no groups read the whole file; the picture follows', async () => {
    const viewer = mountViewer(VIEW);
    const layer = addLayer(viewer, { src: `/range/${FILE}`, groups: 'long', color: '#ff0000' });
    await loadOf(viewer, layer);
    const longPixels = await viewerPixels(viewer);
    const first = layer.summary!.groupRead!;
    expect([first.via, layer.summary!.streamlines]).to.deep.equal(['ranges', 5000]);
    // Another group: read again, by ranges.
    let loaded = loadOf(viewer, layer);
    layer.groups = 'short';
    await loaded;
    const shortPixels = await viewerPixels(viewer);
    expect([layer.summary!.groupRead?.via, layer.summary!.streamlines]).to.deep.equal(['ranges', 5000]);
    expect(difference(shortPixels, longPixels).maxAbs, 'another group, another picture').to.be.greaterThan(50);
    // Both groups: the whole of the file's streamlines, still by ranges.
    loaded = loadOf(viewer, layer);
    layer.groups = 'long short';
    await loaded;
    expect(layer.summary!.streamlines).to.equal(10000);
    // No groups: the whole file, read as any file (the same streamlines, so the same picture).
    const both = await viewerPixels(viewer);
    loaded = loadOf(viewer, layer);
    layer.groups = '';
    await loaded;
    expect(layer.summary!.groupRead).to.equal(null);
    expect(layer.summary!.streamlines).to.equal(10000);
    expect(difference(await viewerPixels(viewer), both).maxAbs, 'every group = no groups').to.equal(0);
    // A group set over the whole file filters what is loaded: nothing is read again.
    let reloads = 0;
    viewer.addEventListener('load', (e) => {
      if ((e as CustomEvent).detail.target === layer) reloads++;
    });
    layer.groups = 'long';
    expect(difference(await viewerPixels(viewer), longPixels).maxAbs, 'long, filtered from the whole file').to.equal(0);
    expect(reloads).to.equal(0);
    expect(layer.summary!.groupRead).to.equal(null);
  });
});
