// Benchmark page for <brain-volume-viewer> (the built bundle, as a user would load it).
// run.mjs calls window.benchmark(params) once per fresh page and reads back the numbers.
import '/dist/brain-volume-viewer.js';
import { animationFrames, azimuthForFrame, glRendererName, heapPeakSampler, longTaskRecorder, median, sleep } from './page-util.js';

window.benchmark = async (p) => {
  await customElements.whenDefined('brain-volume-viewer');
  const v = document.createElement('brain-volume-viewer');
  v.id = 'subject';
  v.style.width = `${p.widthCss}px`;
  v.style.height = `${p.heightCss}px`;
  v.steps = p.steps;
  v.opacity = p.opacity;
  v.renderer = p.renderer;
  if (p.maxMosaicSize) v.maxMosaicSize = p.maxMosaicSize;
  v.tractDetail = p.tractDetail;
  v.tractShape = p.tractShape;
  v.tractRadius = p.tractRadius;
  v.tractOpacity = p.tractOpacity;
  v.showSlices = p.showSlices ?? '';
  v.clipPlanes = p.clipPlanes ?? '';
  v.azimuth = p.azimuthDeg;
  v.elevation = p.elevationDeg;
  const errors = [];
  v.addEventListener('error', (e) => errors.push(`${e.detail.layer}: ${e.detail.code} ${e.detail.message}`));
  const renders = [];
  v.addEventListener('render', (e) => renders.push(e.detail));
  document.body.append(v);

  // The empty scene first, so that context and shader creation happen before t0, as they do in
  // NiiVue's attachToCanvas(), which also runs before its t0.
  await v.renderComplete;
  await animationFrames(2);

  // When the last layer was parsed and handed to the GPU: the rest of load→first frame is the frame.
  let loadedAt = NaN;
  v.addEventListener('load', () => (loadedAt = performance.now()));
  renders.length = 0;
  const heap = heapPeakSampler();
  const longTasks = longTaskRecorder();
  const t0 = performance.now();
  for (const attributes of p.overlays ?? []) {
    const overlay = document.createElement('bvv-volume');
    for (const [name, value] of Object.entries(attributes)) overlay.setAttribute(name, value);
    v.append(overlay);
  }
  v.src = p.volumeUrl;
  if (p.tractsUrl) v.tracts = p.tractsUrl;
  await v.renderComplete;
  const loadToFirstFrameMs = performance.now() - t0;
  const longestLoadTaskMs = longTasks.stop();
  const drawsDuringLoad = renders.length;

  if (errors.length) return { ok: false, error: errors.join('; ') };
  if (!v.volume) return { ok: false, error: 'no volume after renderComplete' };
  if (p.tractsUrl && !v.tractogram) return { ok: false, error: 'no tractogram after renderComplete' };
  const dims = Array.from(v.volume.dims).slice(0, 3);

  // Each frame: one camera change, wall time from the property change until renderComplete (the
  // frame is finished on the GPU: the element waits on a fence), and the element's own `render`
  // event ms (draw calls to fence, without the wait for the animation frame it is scheduled in).
  const wallMs = [];
  const renderMs = [];
  let extraRenders = 0;
  for (let i = 0; i < p.warmupFrames + p.frames; i++) {
    renders.length = 0;
    const t = performance.now();
    v.azimuth = azimuthForFrame(p.azimuthDeg, i);
    await v.renderComplete;
    const wall = performance.now() - t;
    if (renders.length !== 1) extraRenders += renders.length - 1;
    if (i < p.warmupFrames) continue;
    wallMs.push(wall);
    renderMs.push(renders.length ? renders[renders.length - 1].ms : NaN);
  }

  // Drafts: what a user dragging the camera sees (keyboard orbit, the same code path as a drag):
  // wall time from the key press until the draft is finished on the GPU.
  const draftWallMs = [];
  const draftRenderMs = [];
  for (let i = 0; i < p.draftFrames; i++) {
    const t = performance.now();
    const drawn = new Promise((resolve) => {
      const onRender = (e) => {
        if (e.detail.quality !== 'interactive') return;
        v.removeEventListener('render', onRender);
        resolve(e.detail);
      };
      v.addEventListener('render', onRender);
    });
    v.dispatchEvent(new KeyboardEvent('keydown', { key: i % 2 ? 'ArrowLeft' : 'ArrowRight', bubbles: true, composed: true }));
    const detail = await drawn;
    draftWallMs.push(performance.now() - t);
    draftRenderMs.push(detail.ms);
  }
  // An even number of key presses ends on the front view; the refined frame follows.
  await v.renderComplete;
  // pickAt latency: a 3 x 3 grid of points over the middle of the canvas, each timed alone.
  const pickMs = [];
  const rect = v.getBoundingClientRect();
  for (let i = 0; i < 9; i++) {
    const t = performance.now();
    await v.pickAt(rect.left + rect.width * (0.35 + 0.15 * (i % 3)), rect.top + rect.height * (0.35 + 0.15 * Math.floor(i / 3)));
    pickMs.push(performance.now() - t);
  }
  const peakJsHeapBytes = heap.stop();

  // The element renders on demand: nothing should be drawn while nothing changes.
  renders.length = 0;
  await sleep(p.idleCheckMs);
  const idleRenders = renders.length;

  const canvas = v.shadowRoot.querySelector('canvas');
  // The element draws on one shared WebGL context and copies each frame into its own 2D canvas.
  const gl = document.createElement('canvas').getContext(v.activeRenderer === 'webgl1' ? 'webgl' : 'webgl2');
  return {
    ok: errors.length === 0,
    error: errors.join('; ') || undefined,
    loadToFirstFrameMs,
    loadedMs: loadedAt - t0,
    drawsDuringLoad,
    streamlines: v.tractogram ? v.tractogram.offsets.length - 1 : null,
    points: v.tractogram ? v.tractogram.points.length / 3 : null,
    frameWallMs: wallMs,
    frameGpuMs: renderMs,
    medianFrameMs: median(wallMs),
    medianRenderEventMs: median(renderMs),
    extraDraws: extraRenders,
    idleDraws: idleRenders,
    jsHeapBytes: peakJsHeapBytes,
    longestLoadTaskMs,
    draftWallMs,
    medianDraftMs: draftWallMs.length ? median(draftWallMs) : null,
    medianDraftRenderEventMs: draftRenderMs.length ? median(draftRenderMs) : null,
    medianPickMs: median(pickMs),
    maxPickMs: Math.max(...pickMs),
    gpuBytes: v.gpuResources.bytes,
    activeRenderer: v.activeRenderer,
    mosaic: v.mosaicLayout
      ? `${v.mosaicLayout.tileWidth}×${v.mosaicLayout.tileHeight}×${v.mosaicLayout.slices} voxels in ${v.mosaicLayout.textureWidth}×${v.mosaicLayout.textureHeight}`
      : null,
    drawingBuffer: canvas ? [canvas.width, canvas.height] : null,
    glRenderer: gl ? glRendererName(gl) : null,
    dims,
    hardwareConcurrency: navigator.hardwareConcurrency,
    devicePixelRatio: window.devicePixelRatio,
  };
};
window.benchmarkReady = true;
