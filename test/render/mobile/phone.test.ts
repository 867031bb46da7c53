// On an emulated phone (390x844 CSS px, devicePixelRatio 3, touch; Chromium): one-finger orbit and
// pinch zoom with real touch input, page scrolling from outside the element, the drawing-buffer
// budget, and the mobile-sized mosaic when there is no WebGL2.
import { expect } from '@esm-bundle/chai';
import { executeServerCommand } from '@web/test-runner-commands';
import '../../../src/brain-volume-viewer.js';
import type { BrainVolumeViewer } from '../../../src/brain-volume-viewer.js';
import { MAX_PIXEL_RATIO, MOBILE_MOSAIC_SIZE } from '../../../src/brain-volume-viewer.js';
import { setDisabledExtensionsForTesting } from '../../../src/test-hooks.js';
import { animationFrames, decodePng, expectMatch, unmountAll } from '../support/images.js';
import { referenceRender } from '../support/reference-raycaster.js';
import { referenceOfViewer } from '../support/viewer-reference.js';
import { syntheticVolume } from '../support/synthetic.js';

type Point = { x: number; y: number };
type TouchEvent = { type: 'touchStart' | 'touchMove' | 'touchEnd'; points: Point[]; pauseMs?: number };

/** Real touch input through the test runner (CSS px from the viewport's top left). */
async function touch(events: TouchEvent[]): Promise<void> {
  await executeServerCommand('bvv-touch', { events });
}

/** A straight drag of `fingers` points, in steps. */
function gesture(from: Point[], to: Point[], steps = 8): TouchEvent[] {
  const at = (t: number) => from.map((p, i) => ({ x: p.x + (to[i]!.x - p.x) * t, y: p.y + (to[i]!.y - p.y) * t }));
  const events: TouchEvent[] = [{ type: 'touchStart', points: from, pauseMs: 20 }];
  for (let s = 1; s <= steps; s++) events.push({ type: 'touchMove', points: at(s / steps), pauseMs: 20 });
  events.push({ type: 'touchEnd', points: [] });
  return events;
}

/** Frames until the page's scroll position holds for `quiet` frames in a row (a fling's momentum ends). */
async function scrollSettled(quiet = 10): Promise<void> {
  let still = 0;
  let last = window.scrollY;
  while (still < quiet) {
    await animationFrames(1);
    still = window.scrollY === last ? still + 1 : 0;
    last = window.scrollY;
  }
}

/**
 * Compares a phone viewer's picture (drawing-buffer pixels) with the reference at that size; the
 * reference renders every fourth pixel of every fourth row (its rays are independent).
 */
async function expectPhoneMatches(viewer: BrainVolumeViewer, key: string, label: string): Promise<void> {
  await viewer.renderComplete;
  const { pixels, width, height } = await decodePng(await viewer.snapshot());
  expectMatch(pixels, referenceRender(referenceOfViewer(viewer, width, height, { pixelStep: 4 })), key, label);
}

function mountPhoneViewer(attributes: Record<string, string> = {}) {
  const viewer = document.createElement('brain-volume-viewer');
  viewer.style.cssText = 'display: block; width: 100%; height: 300px; margin-top: 20px';
  for (const [name, value] of Object.entries(attributes)) viewer.setAttribute(name, value);
  document.body.append(viewer);
  return viewer;
}

describe('on an emulated phone', function () {
  before(async () => {
    // The test page has no viewport meta: without one a phone lays pages out 980 px wide.
    const meta = document.createElement('meta');
    meta.name = 'viewport';
    meta.content = 'width=device-width, initial-scale=1';
    document.head.append(meta);
    await animationFrames(5);
  });

  afterEach(() => {
    setDisabledExtensionsForTesting([]);
    unmountAll();
    window.scrollTo(0, 0);
    document.body.style.height = '';
  });

  it('really is a phone: 390 CSS px wide, devicePixelRatio 3, touch', () => {
    expect(window.innerWidth).to.equal(390);
    expect(window.devicePixelRatio).to.equal(3);
    expect(navigator.maxTouchPoints).to.be.greaterThan(0);
  });

  it(`caps the drawing buffer at devicePixelRatio ${MAX_PIXEL_RATIO}`, async () => {
    const viewer = mountPhoneViewer({ window: '0 255' });
    viewer.volume = syntheticVolume('uint8');
    await expectPhoneMatches(viewer, 'phone-synthetic', 'phone viewer');
    const canvas = viewer.shadowRoot!.querySelector('canvas')!;
    expect(viewer.clientWidth).to.be.greaterThan(300);
    expect(canvas.width, 'not 3 device pixels per CSS pixel').to.equal(viewer.clientWidth * MAX_PIXEL_RATIO);
    expect(canvas.height).to.equal(300 * MAX_PIXEL_RATIO);
  });

  it('one finger orbits, two fingers pinch-zoom', async () => {
    const viewer = mountPhoneViewer({ window: '0 255' });
    viewer.volume = syntheticVolume('uint8');
    await viewer.renderComplete;
    const box = viewer.getBoundingClientRect();
    const mid = { x: box.left + box.width / 2, y: box.top + box.height / 2 };
    await touch(gesture([{ x: mid.x - 60, y: mid.y }], [{ x: mid.x + 60, y: mid.y + 30 }]));
    expect(viewer.azimuth, 'azimuth after a horizontal drag').to.be.greaterThan(20);
    expect(viewer.elevation, 'elevation after a downward drag').to.be.greaterThan(5);
    const zoom = viewer.zoom;
    await touch(gesture([{ x: mid.x - 30, y: mid.y }, { x: mid.x + 30, y: mid.y }], [{ x: mid.x - 90, y: mid.y }, { x: mid.x + 90, y: mid.y }]));
    expect(viewer.zoom, 'zoom after spreading two fingers').to.be.greaterThan(zoom * 2);
  });

  it('a swipe that starts outside the element scrolls the page; one on it does not', async () => {
    document.body.style.height = '3000px';
    const viewer = mountPhoneViewer();
    await viewer.updateComplete;
    const below = viewer.getBoundingClientRect().bottom + 100;
    await touch(gesture([{ x: 200, y: below + 200 }], [{ x: 200, y: below }], 10));
    // Scrolling settles within some frames; a page that never scrolls runs into the test's timeout.
    while (window.scrollY <= 50) await animationFrames(1);
    expect(window.scrollY, 'the page scrolled').to.be.greaterThan(50);
    // The swipe's fling may still be scrolling: a scroll after it would be blamed on the next drag.
    await scrollSettled();
    window.scrollTo(0, 0);
    await scrollSettled();
    expect(window.scrollY, 'back at the top before the drag').to.equal(0);
    const box = viewer.getBoundingClientRect();
    const azimuth = viewer.azimuth;
    await touch(gesture([{ x: 200, y: box.top + 250 }], [{ x: 200, y: box.top + 50 }], 10));
    await animationFrames(20);
    expect(viewer.elevation !== 0 || viewer.azimuth !== azimuth, 'the drag orbited the camera').to.equal(true);
    expect(window.scrollY, 'a drag on the viewer orbits instead of scrolling').to.equal(0);
  });

  it(`renderer="auto" without WebGL2 picks the mosaic path with the ${MOBILE_MOSAIC_SIZE}² mobile mosaic`, async () => {
    setDisabledExtensionsForTesting(['webgl2']);
    const viewer = mountPhoneViewer({ src: '/shared-data/paper/orig_T1_256.nii.gz' });
    await expectPhoneMatches(viewer, 'phone-paper-t1-mosaic', 'mosaic path on a phone');
    expect(viewer.activeRenderer).to.equal('webgl1');
    const layout = viewer.mosaicLayout!;
    expect(Math.max(layout.textureWidth, layout.textureHeight)).to.be.at.most(MOBILE_MOSAIC_SIZE);
    expect([layout.tileWidth, layout.tileHeight, layout.slices]).to.deep.equal([128, 128, 64]);
  });
});
