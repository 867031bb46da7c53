// What users of a web component expect: the built-in controls, the progress and error display,
// accessibility, and loading from a portal that keeps its data behind a token.
import { expect } from '@esm-bundle/chai';
import { sendKeys } from '@web/test-runner-commands';
import '../../src/brain-volume-viewer.js';
import type { BrainVolumeViewer } from '../../src/brain-volume-viewer.js';
import type { ErrorEventDetail } from '../../src/events.js';
import { expectMatch, expectMismatch, mountViewer, unmountAll, viewerPixels, animationFrames } from './support/images.js';
import { referenceRender } from './support/reference-raycaster.js';
import { referenceOfViewer } from './support/viewer-reference.js';
import { straight, syntheticVolume, tractsFrom } from './support/synthetic.js';

/** The token scripts/test-server-routes.mjs wants for /secure. */
const TEST_TOKEN = 'bvv-test-token';
const MASK = 'mni152_brain_mask_2mm.nii.gz';

function nextEvent<T = unknown>(target: EventTarget, type: string): Promise<CustomEvent<T>> {
  return new Promise((resolve) => target.addEventListener(type, (e) => resolve(e as CustomEvent<T>), { once: true }));
}

function part(viewer: BrainVolumeViewer, name: string): Element | null {
  return viewer.shadowRoot!.querySelector(`[part~="${name}"]`);
}

/** Moves a range input as a user would: value, then the input event. */
function slide(input: HTMLInputElement, value: number): void {
  input.value = String(value);
  input.dispatchEvent(new Event('input', { bubbles: true, composed: true }));
}

describe('controls, status display, accessibility, portals', function () {
  afterEach(unmountAll);

  describe('the controls attribute', () => {
    it('is off by default; on, it shows labelled sliders that change the picture', async () => {
      const viewer = mountViewer({ window: '0 255', opacity: '2' }, 320);
      viewer.volume = syntheticVolume('uint8');
      viewer.tractogram = tractsFrom([straight([-20.3, 0, -25], [20.2, 5, 25])]);
      await viewerPixels(viewer);
      expect(part(viewer, 'controls'), 'hidden by default').to.equal(null);
      viewer.controls = true;
      await viewer.updateComplete;
      const panel = part(viewer, 'controls')!;
      expect(panel).to.not.equal(null);
      const inputs = [...panel.querySelectorAll('input')];
      expect(inputs.length).to.be.greaterThan(6);
      for (const input of inputs) expect(input.labels?.length, `${input.id} has a label`).to.be.greaterThan(0);
      const before = await viewerPixels(viewer);
      // The reference at every second pixel of the 320 px canvas (its rays are independent).
      const atOpacity2 = referenceRender(referenceOfViewer(viewer, 320, 320, { pixelStep: 2 }));
      expectMatch(before, atOpacity2, 'controls-panel', 'before the opacity slider moves');
      slide(panel.querySelector<HTMLInputElement>('#bvv-opacity')!, 20);
      await viewer.updateComplete;
      expect(viewer.opacity).to.equal(20);
      const after = await viewerPixels(viewer);
      expectMatch(after, referenceRender(referenceOfViewer(viewer, 320, 320, { pixelStep: 2 })), 'controls-panel', 'the opacity slider at 20');
      expectMismatch(after, atOpacity2, 'controls-panel', 'the opacity slider at 20 against opacity 2');
      const showTracts = panel.querySelector<HTMLInputElement>('#bvv-show-tracts')!;
      showTracts.click();
      await viewer.updateComplete;
      expect(viewer.hideTracts).to.equal(true);
      slide(panel.querySelector<HTMLInputElement>('#bvv-offset-x')!, 7);
      expect(viewer.tractOffset).to.equal('7 0 0');
    });

    it('is keyboard operable: arrow keys move a focused slider, not the camera', async () => {
      const viewer = mountViewer({ window: '0 255', controls: '' }, 320);
      viewer.volume = syntheticVolume('uint8');
      await viewer.renderComplete;
      const steps = part(viewer, 'controls')!.querySelector<HTMLInputElement>('#bvv-steps')!;
      steps.focus();
      const start = viewer.steps;
      await sendKeys({ press: 'ArrowRight' });
      await sendKeys({ press: 'ArrowRight' });
      await viewer.updateComplete;
      expect(viewer.steps).to.equal(start + 2);
      expect(viewer.azimuth, 'the camera did not move').to.equal(0);
    });
  });

  describe('progress and error display', () => {
    it('shows a progress bar per layer while it loads, then nothing', async () => {
      const viewer = mountViewer();
      const progress = nextEvent(viewer, 'progress');
      viewer.tracts = '/slow?file=tracks300.trk';
      await progress;
      await viewer.updateComplete;
      const bar = part(viewer, 'progress');
      expect(bar, 'a progress bar while loading').to.not.equal(null);
      expect(bar!.textContent).to.match(/Tracts: [\d.]+ of 0\.2 MB/);
      await nextEvent(viewer, 'load');
      await viewer.updateComplete;
      expect(part(viewer, 'progress'), 'gone once loaded').to.equal(null);
    });

    it('shows a readable message when a load fails, as text; it can be dismissed, or switched off', async () => {
      const viewer = mountViewer();
      const failed = nextEvent<ErrorEventDetail>(viewer, 'error');
      viewer.src = '/test/fixtures/bad/not_a_volume.nii';
      await failed;
      await viewer.updateComplete;
      const message = part(viewer, 'error')!;
      expect(message.getAttribute('role')).to.equal('alert');
      expect(message.textContent).to.match(/Volume could not be loaded \(bad-magic\)/);
      expect(message.querySelector('b, script, img'), 'nothing from the message became markup').to.equal(null);
      message.querySelector('button')!.click();
      await viewer.updateComplete;
      expect(part(viewer, 'error'), 'dismissed').to.equal(null);
      viewer.hideErrors = true;
      viewer.hideProgress = true;
      const again = nextEvent(viewer, 'error');
      viewer.src = '/test/fixtures/bad/not_a_volume.nii';
      await again;
      await viewer.updateComplete;
      expect(part(viewer, 'error'), 'hide-errors').to.equal(null);
    });
  });

  describe('accessibility', () => {
    it('is focusable, a labelled image, an application while focused', async () => {
      const viewer = mountViewer({ alt: 'T1 brain volume with tractography' });
      await viewer.updateComplete;
      expect(viewer.tabIndex).to.equal(0);
      expect(viewer.getAttribute('role')).to.equal('img');
      expect(viewer.getAttribute('aria-label')).to.equal('T1 brain volume with tractography');
      viewer.focus();
      expect(viewer.getAttribute('role')).to.equal('application');
      viewer.blur();
      expect(viewer.getAttribute('role')).to.equal('img');
    });

    it('auto-rotates, except when the user asked for reduced motion', async () => {
      const spin = mountViewer({ 'auto-rotate': '90' });
      // Each renderComplete waits for a frame of a newer camera (docs/api.md, renderComplete).
      for (let i = 0; i < 3; i++) await spin.renderComplete;
      await animationFrames(3);
      expect(Math.abs(spin.azimuth), 'turned by itself').to.be.greaterThan(0);
      spin.remove();
      const original = window.matchMedia;
      window.matchMedia = ((query: string) => ({ ...original.call(window, query), matches: query.includes('reduce') })) as typeof window.matchMedia;
      try {
        const still = mountViewer({ 'auto-rotate': '90' });
        await still.renderComplete;
        await animationFrames(30);
        expect(still.azimuth, 'prefers-reduced-motion: no auto-rotation').to.equal(0);
      } finally {
        window.matchMedia = original;
      }
    });
  });

  describe('a portal that keeps its data behind a token', () => {
    it('reports http-401 without the token, http-403 with a wrong one, loads with requestInit, and retries', async () => {
      const viewer = mountViewer();
      let failed = nextEvent<ErrorEventDetail>(viewer, 'error');
      viewer.src = `/secure?file=${MASK}`;
      expect((await failed).detail.code).to.equal('http-401');
      failed = nextEvent<ErrorEventDetail>(viewer, 'error');
      viewer.requestInit = { headers: { Authorization: 'Bearer wrong' } };
      viewer.src = `/secure?file=${MASK}`;
      expect((await failed).detail.code, 'same URL again: a retry').to.equal('http-403');
      const loaded = nextEvent(viewer, 'load');
      viewer.requestInit = { headers: { Authorization: `Bearer ${TEST_TOKEN}` } };
      viewer.setAttribute('src', `/secure?file=${MASK}`);
      await loaded;
      expect(viewer.volume?.dims).to.deep.equal([99, 117, 95]);
    });

    it('hands every URL to a fetchBytes hook when one is set (signed URLs, a portal API)', async () => {
      const viewer = mountViewer();
      const asked: string[] = [];
      viewer.fetchBytes = async (url, { signal }) => {
        asked.push(url);
        const response = await fetch(url.replace('portal://', '/secure?file='), { headers: { Authorization: `Bearer ${TEST_TOKEN}` }, signal });
        return response.arrayBuffer();
      };
      const loaded = nextEvent(viewer, 'load');
      viewer.tracts = 'portal://nibabel_standard.trk';
      await loaded;
      expect(asked).to.deep.equal(['portal://nibabel_standard.trk']);
      expect(viewer.tractogram?.offsets.length).to.equal(121);
    });

    it('reports network failures as network and missing files as http-404', async () => {
      const viewer = mountViewer();
      let failed = nextEvent<ErrorEventDetail>(viewer, 'error');
      viewer.tracts = 'http://127.0.0.1:9/nothing-listens-here.trk';
      expect((await failed).detail.code).to.equal('network');
      failed = nextEvent<ErrorEventDetail>(viewer, 'error');
      viewer.tracts = '/test/fixtures/no-such-file.trk';
      expect((await failed).detail.code).to.equal('http-404');
    });
  });
});
