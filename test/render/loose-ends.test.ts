// Defects found by driving the element through its public API as a new user would (the loose-ends
// issue): each test failed before its fix.
import { expect } from '@esm-bundle/chai';
import { sendKeys } from '@web/test-runner-commands';
import '../../src/brain-volume-viewer.js';
import { MIN_ZOOM, SnapshotError, type BrainVolumeViewer } from '../../src/brain-volume-viewer.js';
import type { AbortEventDetail, ErrorEventDetail } from '../../src/events.js';
import { animationFrames, difference, expectSameAsGpu, expectNotBlank, mountViewer, unmountAll, viewerPixels } from './support/images.js';
import { nextEvent } from './support/events.js';
import { syntheticVolume } from './support/synthetic.js';

const MNI_1MM = '/shared-data/volumes/mni_icbm152_t1_tal_nlin_sym_09a_converted.nii.gz';
const TRACTS = '/test/fixtures/nibabel_standard.trk';
/** support/tolerance.ts: two states that must draw the same scene. */
const SAME_SCENE = 'same-scene';

function part(viewer: BrainVolumeViewer, name: string): HTMLElement | null {
  return viewer.shadowRoot!.querySelector(`[part~="${name}"]`);
}

describe('loose ends', function () {
  this.timeout(60000);
  afterEach(unmountAll);

  describe('a cancelled load', () => {
    for (const how of ['removing the attribute', 'setting it to ""'] as const) {
      it(`takes its progress bar away and fires abort (${how})`, async () => {
        const viewer = mountViewer();
        const progress = nextEvent(viewer, 'progress');
        viewer.setAttribute('tracts', '/slow?file=tracks300.trk');
        await progress;
        await viewer.updateComplete;
        expect(part(viewer, 'progress'), 'a progress bar while loading').to.not.equal(null);
        const aborted = nextEvent<AbortEventDetail>(viewer, 'abort');
        if (how === 'removing the attribute') viewer.removeAttribute('tracts');
        else viewer.setAttribute('tracts', '');
        const detail = await aborted;
        expect(detail).to.deep.equal({ layer: 'tracts', url: '/slow?file=tracks300.trk' });
        await viewer.updateComplete;
        expect(part(viewer, 'progress'), 'the bar is gone').to.equal(null);
        // Nothing half-loaded turns up later: renderComplete settles with no tracts.
        await viewer.renderComplete;
        expect(viewer.tractogram).to.equal(null);
      });
    }

    it('a newer load replaces a running one: abort for the old URL, then the new one loads', async () => {
      const viewer = mountViewer();
      const progress = nextEvent(viewer, 'progress');
      viewer.tracts = '/slow?file=tracks300.trk';
      await progress;
      const aborted = nextEvent<AbortEventDetail>(viewer, 'abort');
      const loaded = nextEvent(viewer, 'load');
      viewer.tracts = TRACTS;
      expect((await aborted).url).to.equal('/slow?file=tracks300.trk');
      await loaded;
      expect(viewer.tractogram?.offsets.length).to.equal(121);
    });
  });

  describe('an element without a size', () => {
    it('renderComplete resolves and snapshot() rejects with code no-size; with a size it draws', async () => {
      const viewer = mountViewer({ window: '0 255', opacity: '4' }, 0);
      viewer.volume = syntheticVolume('uint8');
      await viewer.renderComplete;
      let error: unknown = null;
      try {
        await viewer.snapshot();
      } catch (caught) {
        error = caught;
      }
      expect(error).to.be.instanceOf(SnapshotError);
      expect((error as SnapshotError).code).to.equal('no-size');
      viewer.style.width = '128px';
      viewer.style.height = '128px';
      const pixels = await viewerPixels(viewer);
      expectNotBlank(pixels, 'drawn once it has a size');
      // The same picture as a viewer that had its size from the start.
      const twin = mountViewer({ window: '0 255', opacity: '4' });
      twin.volume = syntheticVolume('uint8');
      expectSameAsGpu(pixels, await viewerPixels(twin), SAME_SCENE, 'sized later vs sized at once');
    });

    it('a display:none viewer: renderComplete resolves, snapshot() rejects with no-size', async () => {
      const viewer = mountViewer({ window: '0 255' });
      viewer.style.display = 'none';
      viewer.volume = syntheticVolume('uint8');
      await viewer.renderComplete;
      const error = await viewer.snapshot().then(
        () => null,
        (caught: unknown) => caught,
      );
      expect((error as SnapshotError | null)?.code).to.equal('no-size');
    });
  });

  describe('auto-rotate', () => {
    it('renderComplete and snapshot() settle while the camera keeps turning, each on a newer frame', async () => {
      const viewer = mountViewer({ window: '0 255', opacity: '4', 'auto-rotate': '90' });
      viewer.volume = syntheticVolume('uint8');
      await viewer.renderComplete;
      const first = viewer.framesDrawn;
      const azimuth = viewer.azimuth;
      // The camera turns at the next animation frames (a page that asks for reduced motion never turns).
      expect(matchMedia('(prefers-reduced-motion: reduce)').matches, 'the test browser asks for reduced motion').to.equal(false);
      while (viewer.azimuth === azimuth) await animationFrames(1);
      // Changed since: each call waits for a frame of a camera at least as recent, and settles.
      const blob = await viewer.snapshot();
      expect(blob.type).to.equal('image/png');
      expect(viewer.framesDrawn, 'a frame of the turned camera was drawn for the snapshot').to.be.greaterThan(first);
      const turned = viewer.azimuth;
      while (viewer.azimuth === turned) await animationFrames(1);
      const before = viewer.framesDrawn;
      await viewer.renderComplete;
      expect(viewer.framesDrawn, 'and again for renderComplete').to.be.greaterThan(before);
    });
  });

  describe('max-mosaic-size lowered under a loaded volume', () => {
    it('reports too-large on the volume layer and keeps the viewer and the tracts (WebGL1)', async () => {
      const attributes = { renderer: 'webgl1', src: MNI_1MM, tracts: TRACTS, opacity: '4' };
      const viewer = mountViewer(attributes);
      await viewer.renderComplete;
      expect(viewer.activeRenderer).to.equal('webgl1');
      const failed = nextEvent<ErrorEventDetail>(viewer, 'error');
      viewer.setAttribute('max-mosaic-size', '16');
      const detail = await failed;
      expect(detail.layer, detail.message).to.equal('volume');
      expect(detail.code).to.equal('too-large');
      const pixels = await viewerPixels(viewer);
      expect(viewer.activeRenderer, 'the renderer lives on').to.equal('webgl1');
      // The scene without the volume: what a viewer with the volume hidden draws.
      const twin = mountViewer({ ...attributes, 'hide-volume': '' });
      expectSameAsGpu(pixels, await viewerPixels(twin), SAME_SCENE, 'lowered mosaic size vs the volume hidden');
      // Raised again, the volume is back.
      viewer.setAttribute('max-mosaic-size', '4096');
      const withVolume = mountViewer(attributes);
      expectSameAsGpu(await viewerPixels(viewer), await viewerPixels(withVolume), SAME_SCENE, 'raised again');
    });
  });

  describe('attribute values that used to be taken silently', () => {
    for (const zoom of ['0', '-1', '1e-30']) {
      it(`zoom="${zoom}" is clamped to MIN_ZOOM (${MIN_ZOOM}): the same picture`, async () => {
        const attributes = { window: '0 255', opacity: '4' };
        const viewer = mountViewer({ ...attributes, zoom });
        viewer.volume = syntheticVolume('uint8');
        const reference = mountViewer({ ...attributes, zoom: String(MIN_ZOOM) });
        reference.volume = syntheticVolume('uint8');
        const pixels = await viewerPixels(viewer);
        expectNotBlank(pixels, `zoom ${zoom}`);
        expectSameAsGpu(pixels, await viewerPixels(reference), SAME_SCENE, `zoom ${zoom} vs ${MIN_ZOOM}`);
      });
    }

    it('a singular layer transform is refused with bad-attribute; the previous transform stays', async () => {
      const shifted = '1 0 0 5 0 1 0 0 0 0 1 0 0 0 0 1';
      const viewer = mountViewer({ window: '0 255', opacity: '4', 'volume-transform': shifted });
      viewer.volume = syntheticVolume('uint8');
      const before = await viewerPixels(viewer);
      const refused = nextEvent<ErrorEventDetail>(viewer, 'error');
      viewer.setAttribute('volume-transform', '0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0');
      const detail = await refused;
      expect(detail).to.include({ layer: 'volume', code: 'bad-attribute', attribute: 'volume-transform' });
      expect(detail.message).to.match(/singular/);
      expectSameAsGpu(await viewerPixels(viewer), before, SAME_SCENE, 'the previous transform stays');
    });

    it('tracts with two URLs loads both, as two tract layers', async () => {
      const viewer = mountViewer({ tracts: TRACTS });
      const one = await viewerPixels(viewer);
      const loads: string[] = [];
      viewer.addEventListener('load', (e) => loads.push(e.detail.url));
      viewer.tracts = `${TRACTS} /test/fixtures/tracks300.trk`;
      const both = await viewerPixels(viewer);
      expect(loads.sort()).to.deep.equal(['/test/fixtures/tracks300.trk', TRACTS].sort());
      // Framed on both tractograms' box now: the picture differs from the first one's alone.
      expect(difference(both, one).maxAbs).to.be.greaterThan(100);
      const second = mountViewer({ tracts: '/test/fixtures/tracks300.trk' });
      await viewerPixels(second);
      expect(viewer.tractogram?.offsets.length, 'the first URL is the tractogram property').to.equal(121);
    });
  });

  describe('the controls panel', () => {
    it('folds away with a keyboard-reachable toggle, and stays folded while the viewer lives', async () => {
      const viewer = mountViewer({ window: '0 255', controls: '' }, 640);
      viewer.style.height = '480px';
      viewer.volume = syntheticVolume('uint8');
      await viewer.renderComplete;
      const panelArea = () => {
        const box = part(viewer, 'controls')!.getBoundingClientRect();
        return (box.width * box.height) / (640 * 480);
      };
      const open = panelArea();
      const toggle = part(viewer, 'controls-toggle') as HTMLButtonElement;
      expect(toggle.tagName).to.equal('BUTTON');
      expect(toggle.getAttribute('aria-expanded')).to.equal('true');
      toggle.focus();
      await sendKeys({ press: 'Enter' });
      await viewer.updateComplete;
      const folded = part(viewer, 'controls-toggle')!;
      expect(folded.getAttribute('aria-expanded')).to.equal('false');
      expect(viewer.shadowRoot!.querySelector('#bvv-opacity'), 'the sliders are gone').to.equal(null);
      expect(panelArea(), 'folded, it covers little').to.be.lessThan(Math.min(0.02, open / 5));
      // Hidden and shown again: still folded.
      viewer.controls = false;
      await viewer.updateComplete;
      viewer.controls = true;
      await viewer.updateComplete;
      expect(part(viewer, 'controls-toggle')!.getAttribute('aria-expanded')).to.equal('false');
      (part(viewer, 'controls-toggle') as HTMLButtonElement).click();
      await viewer.updateComplete;
      expect(viewer.shadowRoot!.querySelector('#bvv-opacity'), 'unfolded again').to.not.equal(null);
    });
  });
});
