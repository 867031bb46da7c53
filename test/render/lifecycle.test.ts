// Context loss and restore, many viewers on one page, off-screen viewers, teardown, and embedding
// the element under a strict CSP, in an iframe and inside another shadow root.
import { expect } from '@esm-bundle/chai';
import { BrainVolumeViewer } from '../../src/brain-volume-viewer.js';
import { GpuContext } from '../../src/render/gpu-context.js';
import { decodePng, difference, expectMatch, expectMismatch, mountViewer, unmountAll, viewerPixels, TEST_SIZE_PX, animationFrames } from './support/images.js';
import { referenceRender } from './support/reference-raycaster.js';
import { referenceOfViewer } from './support/viewer-reference.js';
import { affineFor, straight, syntheticVolume, tractsFrom } from './support/synthetic.js';

/** Many viewers: more than the ~16 live WebGL contexts a browser allows a page. */
const VIEWER_COUNT = 24;
const SMALL_PX = 96;

function nextEvent(target: EventTarget, type: string): Promise<Event> {
  return new Promise((resolve) => target.addEventListener(type, resolve, { once: true }));
}

function sleep(ms: number): Promise<void> {
  return new Promise((resolve) => setTimeout(resolve, ms));
}

/** Counters of GPU objects that must all be back to zero once no viewer is on the page. */
function expectNoGpuObjects(): void {
  const counts = BrainVolumeViewer.pageGpuResources;
  expect(counts, 'GPU objects left after every viewer left').to.deep.equal({
    textures: 0,
    buffers: 0,
    framebuffers: 0,
    renderbuffers: 0,
    programs: 0,
    vertexArrays: 0,
    bytes: 0,
  });
  expect(GpuContext.live(), 'shared contexts left').to.have.length(0);
}

describe('lifecycle', function () {
  afterEach(unmountAll);

  for (const renderer of ['webgl2', 'webgl1'] as const) {
    it(`rebuilds everything after a lost context and draws the same picture (${renderer})`, async () => {
      const viewer = mountViewer({ renderer, window: '0 255', opacity: '3' });
      viewer.volume = syntheticVolume('uint8');
      viewer.tractogram = tractsFrom([straight([-20.3, 0, -25], [20.2, 5, 25])]);
      expectMatch(await viewerPixels(viewer), referenceRender(referenceOfViewer(viewer, TEST_SIZE_PX, TEST_SIZE_PX)), 'lifecycle-restore', `before the context is lost (${renderer})`);
      // Then translucent tubes with endpoint dots: the programs compiled on first use are rebuilt too.
      for (const [name, value] of Object.entries({ 'tract-shape': 'tubes', 'tract-radius': '2', 'tract-endpoints': '', 'tract-opacity': '0.6' })) viewer.setAttribute(name, value);
      const before = await viewerPixels(viewer);
      const context = GpuContext.live().find((c) => c.kind === renderer)!;
      const lose = context.gl.getExtension('WEBGL_lose_context')!;
      const lost = nextEvent(context.canvas, 'webglcontextlost');
      lose.loseContext();
      await lost;
      await viewer.updateComplete;
      expect(viewer.activeRenderer, 'no renderer while lost').to.equal(null);
      expect(viewer.shadowRoot!.querySelector('[part="notice"]')?.textContent).to.match(/lost/);
      expect(viewer.gpuResources.bytes, 'the lost objects are forgotten').to.equal(0);
      const restored = nextEvent(context.canvas, 'webglcontextrestored');
      // NOTE: Chromium ignores restoreContext() called in the same task chain as the lost event;
      // a page would restore later anyway, so give it one task.
      await sleep(50);
      lose.restoreContext();
      await restored;
      const after = await viewerPixels(viewer);
      expect(viewer.activeRenderer).to.equal(renderer);
      expect(viewer.shadowRoot!.querySelector('[part="notice"]')).to.equal(null);
      expect(difference(before, after).maxAbs, 'same picture after restore').to.equal(0);
    });
  }

  it(`shows ${VIEWER_COUNT} viewers with their own volumes and tracts on one shared context, and frees it all when they leave`, async () => {
    expectNoGpuObjects();
    const grid = document.createElement('div');
    grid.style.cssText = `display: grid; grid-template-columns: repeat(8, ${SMALL_PX}px); gap: 2px;`;
    document.body.append(grid);
    const viewers: BrainVolumeViewer[] = [];
    for (let n = 0; n < VIEWER_COUNT; n++) {
      const viewer = document.createElement('brain-volume-viewer');
      viewer.style.width = viewer.style.height = `${SMALL_PX}px`;
      viewer.setAttribute('window', '0 255');
      viewer.setAttribute('azimuth', String(n * 15));
      const volume = syntheticVolume('uint8', [24, 20, 16], [3, 3, 3]);
      volume.affine = affineFor([24, 20, 16], [3, 3, 3], n * 7);
      viewer.volume = volume;
      viewer.tractogram = tractsFrom([straight([-20, -5, -15], [20, 5, 15 - n])]);
      grid.append(viewer);
      viewers.push(viewer);
    }
    const pictures = await Promise.all(viewers.map((v) => viewerPixels(v)));
    expect(viewers.every((v) => v.activeRenderer === 'webgl2')).to.equal(true);
    expect(GpuContext.live(), 'one context for all').to.have.length(1);
    // Each shows its own scene: its own reference, and not its neighbour's.
    const references = viewers.map((v) => referenceRender(referenceOfViewer(v, SMALL_PX, SMALL_PX)));
    pictures.forEach((p, n) => {
      expectMatch(p, references[n]!, 'many-viewers', `viewer ${n}`);
      expectMismatch(p, references[(n + 1) % VIEWER_COUNT]!, 'many-viewers', `viewer ${n} against viewer ${(n + 1) % VIEWER_COUNT}'s scene`);
    });
    const perViewer = viewers[0]!.gpuResources;
    expect(perViewer.textures, "a viewer's volume and its brick grid").to.equal(2);
    expect(perViewer.buffers, "a viewer's vertex buffer, its full and simplified index buffers (drafts are a prefix of the simplified one) and the simplified vertices (wide lines, tubes)").to.equal(4);
    // Half of them leave: their memory comes back, the rest keep drawing.
    const total = BrainVolumeViewer.pageGpuResources.bytes;
    for (const viewer of viewers.splice(0, VIEWER_COUNT / 2)) viewer.remove();
    expect(BrainVolumeViewer.pageGpuResources.bytes).to.equal(total - (VIEWER_COUNT / 2) * perViewer.bytes);
    expectMatch(await viewerPixels(viewers[0]!), references[VIEWER_COUNT / 2]!, 'many-viewers', 'a remaining viewer');
    grid.remove();
    expectNoGpuObjects();
  });

  it('an off-screen viewer draws nothing until it is scrolled into view', async () => {
    const spacer = document.createElement('div');
    spacer.style.height = '3000px';
    document.body.append(spacer);
    const viewer = mountViewer({ window: '0 255' });
    let frames = 0;
    viewer.addEventListener('render', () => frames++);
    viewer.volume = syntheticVolume('uint8');
    await animationFrames(30);
    expect(frames, 'frames while off screen (30 animation frames)').to.equal(0);
    viewer.scrollIntoView();
    await viewer.renderComplete;
    expect(frames).to.be.greaterThan(0);
    spacer.remove();
    window.scrollTo(0, 0);
  });

  it('renders inside another shadow root', async () => {
    const host = document.createElement('div');
    document.body.append(host);
    const root = host.attachShadow({ mode: 'open' });
    const viewer = document.createElement('brain-volume-viewer');
    viewer.style.width = viewer.style.height = '128px';
    viewer.setAttribute('window', '0 255');
    root.append(viewer);
    viewer.volume = syntheticVolume('uint8');
    expectMatch(await viewerPixels(viewer), referenceRender(referenceOfViewer(viewer, 128, 128)), 'shadow-root', 'in a shadow root');
    host.remove();
  });

  for (const [label, page] of [
    ['in an iframe under a strict Content-Security-Policy (no eval, no inline script or style)', '/test/fixtures/embed/csp.html'],
  ] as const) {
    it(`renders ${label}`, async () => {
      const violations: string[] = [];
      const frame = document.createElement('iframe');
      frame.style.cssText = 'width: 200px; height: 200px; border: 0';
      frame.src = page;
      document.body.append(frame);
      await nextEvent(frame, 'load');
      const win = frame.contentWindow!;
      win.document.addEventListener('securitypolicyviolation', (e) => violations.push(`${e.violatedDirective}: ${e.blockedURI}`));
      await win.customElements.whenDefined('brain-volume-viewer');
      const viewer = win.document.querySelector('brain-volume-viewer') as BrainVolumeViewer;
      await viewer.renderComplete;
      const { pixels, width, height } = await decodePng(await viewer.snapshot());
      expectMatch(pixels, referenceRender(referenceOfViewer(viewer, width, height)), 'csp-iframe', label);
      expect(viewer.volume?.dims).to.deep.equal([99, 117, 95]);
      expect(violations, 'CSP violations').to.deep.equal([]);
      frame.remove();
    });
  }
});
