// Benchmark page for NiiVue, called as a library. Its package's ESM entry (build/niivue/index.js)
// imports a CommonJS dependency (array-equal) that a browser cannot import without a bundler step,
// so the page loads the package's own self-contained ESM bundle, dist/index.js, of the same version.
import { Niivue } from '/node_modules/@niivue/niivue/dist/index.js';
import { animationFrames, azimuthForFrame, glRendererName, heapPeakSampler, longTaskRecorder, median, sleep } from './page-util.js';

/**
 * Our camera (src/scene/camera.ts, volume-space.ts): perspective, 30° vertical field of view, fitting
 * a sphere of 1.08 × half the longest edge of the volume's world box. At the volume's centre that
 * shows this many mm from the middle to the top edge of a landscape canvas. NiiVue's camera is
 * orthographic; its scale is set so that it shows the same at the centre.
 */
const OUR_FIELD_OF_VIEW_DEG = 30;
const OUR_FIT_MARGIN = 1.08;

function ourHalfHeightMm(hdr) {
  const [nx, ny, nz] = [hdr.dims[1], hdr.dims[2], hdr.dims[3]];
  const a = hdr.affine; // row-major voxel index -> RAS+ mm, the matrix NiiVue uses
  const min = [Infinity, Infinity, Infinity];
  const max = [-Infinity, -Infinity, -Infinity];
  for (let c = 0; c < 8; c++) {
    // Voxel corners, as our texture cube spans them: -0.5 .. n-0.5.
    const ijk = [c & 1 ? nx - 0.5 : -0.5, c & 2 ? ny - 0.5 : -0.5, c & 4 ? nz - 0.5 : -0.5];
    for (let r = 0; r < 3; r++) {
      const w = a[r][0] * ijk[0] + a[r][1] * ijk[1] + a[r][2] * ijk[2] + a[r][3];
      min[r] = Math.min(min[r], w);
      max[r] = Math.max(max[r], w);
    }
  }
  const fitRadius = (OUR_FIT_MARGIN * Math.max(max[0] - min[0], max[1] - min[1], max[2] - min[2])) / 2;
  return fitRadius / Math.cos((OUR_FIELD_OF_VIEW_DEG * Math.PI) / 360);
}

window.benchmark = async (p) => {
  const canvas = document.getElementById('gl');
  const nv = new Niivue({
    backColor: [0, 0, 0, 1],
    show3Dcrosshair: false,
    isOrientCube: false,
    isColorbar: false,
    loadingText: '',
    logLevel: 'warn',
    dragAndDropEnabled: false,
    ...p.niivueOptions,
  });

  // Count every drawScene, including NiiVue's own internal calls (they go through this.drawScene),
  // to prove that each measured frame is exactly one draw and that nothing redraws in between.
  let draws = 0;
  const drawScene = nv.drawScene.bind(nv);
  nv.drawScene = () => {
    draws++;
    return drawScene();
  };

  // isAntiAlias false: our context has no MSAA either (NiiVue's own default is
  // navigator.hardwareConcurrency > 6, i.e. also false on this 2-core machine).
  await nv.attachToCanvas(canvas, p.niivueAntiAlias);
  nv.setSliceType(nv.sliceTypeRender);
  // The scene setters only store the angles; drawing is left to the explicit drawScene calls below.
  nv.scene.renderAzimuth = p.azimuthDeg;
  nv.scene.renderElevation = p.elevationDeg;
  // attachToCanvas' ResizeObserver redraws once in a later animation frame: let it happen before t0.
  await animationFrames(3);
  await sleep(50);

  const gl = nv.gl;
  const pixel = new Uint8Array(4);
  // drawScene() ends with gl.finish(), but in Chromium that returns after ~1 ms without waiting for
  // the GPU process to execute the frame (measured: drawScene takes 0-6 ms, the frame 0.3-1.5 s on
  // SwiftShader). A 1-pixel readPixels of the default framebuffer has to wait for the finished image.
  const syncGpu = () => {
    gl.finish();
    gl.bindFramebuffer(gl.FRAMEBUFFER, null);
    gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, pixel);
  };

  const drawsBeforeLoad = draws;
  const heap = heapPeakSampler();
  const longTasks = longTaskRecorder();
  const t0 = performance.now();
  const loads = [nv.loadVolumes([{ url: p.volumeUrl }])];
  if (p.tractsUrl) loads.push(nv.loadMeshes([{ url: p.tractsUrl }]));
  await Promise.all(loads);
  // NiiVue's tubes: a mesh built on the CPU from the streamlines when fiberRadius is set (part of its load).
  if (p.fiberRadius > 0 && nv.meshes[0]) nv.setMeshProperty(nv.meshes[0].id, 'fiberRadius', p.fiberRadius);
  const loadedMs = performance.now() - t0;
  // loadVolumes resolves once the upload and NiiVue's GPU preprocessing (its per-slice passes that
  // build the RGBA volume and the gradient texture) are issued, not executed: wait for them here to
  // split the time (the first frame's readPixels would wait for them anyway, so the total is the same).
  syncGpu();
  const pendingGpuMs = performance.now() - t0 - loadedMs;
  if (nv.volumes.length !== 1) return { ok: false, error: `NiiVue has ${nv.volumes.length} volumes after loading` };
  if (p.tractsUrl && nv.meshes.length !== 1) return { ok: false, error: `NiiVue has ${nv.meshes.length} meshes after loading` };

  // Same framing as ours at the volume centre (see ourHalfHeightMm). NiiVue's orthographic
  // half-height is 0.8 × (half the scene box diagonal) / volScaleMultiplier (calculateMvpMatrix).
  const hdr = nv.volumes[0].hdr;
  let volScale = 1;
  if (p.matchFraming) {
    const [mn, mx] = nv.sceneExtentsMinMax();
    const halfDiagonal = Math.hypot(mx[0] - mn[0], mx[1] - mn[1], mx[2] - mn[2]) / 2;
    volScale = (0.8 * halfDiagonal) / ourHalfHeightMm(hdr);
    nv.scene.volScaleMultiplier = volScale;
  }
  nv.drawScene();
  syncGpu();
  const loadToFirstFrameMs = performance.now() - t0;
  const longestLoadTaskMs = longTasks.stop();
  const drawsDuringLoad = draws - drawsBeforeLoad;
  const fibres = nv.meshes.find((m) => m.offsetPt0);

  const wallMs = [];
  let extraDraws = 0;
  for (let i = 0; i < p.warmupFrames + p.frames; i++) {
    const before = draws;
    const t = performance.now();
    nv.scene.renderAzimuth = azimuthForFrame(p.azimuthDeg, i);
    nv.drawScene();
    syncGpu();
    const wall = performance.now() - t;
    extraDraws += draws - before - 1;
    if (i >= p.warmupFrames) wallMs.push(wall);
  }
  const peakJsHeapBytes = heap.stop();

  const idleBefore = draws;
  await sleep(p.idleCheckMs);
  const idleDraws = draws - idleBefore;

  return {
    ok: true,
    loadToFirstFrameMs,
    loadedMs,
    pendingGpuMs,
    drawsDuringLoad,
    streamlines: fibres ? fibres.offsetPt0.length - 1 : null,
    points: fibres?.pts ? fibres.pts.length / 3 : null,
    frameWallMs: wallMs,
    frameGpuMs: null,
    medianFrameMs: median(wallMs),
    medianRenderEventMs: null,
    extraDraws,
    idleDraws,
    jsHeapBytes: peakJsHeapBytes,
    longestLoadTaskMs,
    medianDraftMs: null,
    gpuBytes: null,
    volScaleMultiplier: volScale,
    drawingBuffer: [gl.drawingBufferWidth, gl.drawingBufferHeight],
    glRenderer: glRendererName(gl),
    dims: [hdr.dims[1], hdr.dims[2], hdr.dims[3]],
    hardwareConcurrency: navigator.hardwareConcurrency,
    devicePixelRatio: window.devicePixelRatio,
  };
};
window.benchmarkReady = true;
