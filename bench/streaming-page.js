// Benchmark page of bench/streaming.mjs, on the built bundle (dist/, with its parse worker).
// window.streamBench({ url, whole, sizePx }) shows the MNI T1, then adds a <bvv-tracts src=url> and
// measures from that moment: the first frame drawn with streamlines on show (a preview draft, or in
// full with interaction-scale 1 or a file parsed at once), the first full frame with them, the `load` event, and
// renderComplete (the whole file drawn). `whole` loads the file through a fetchBytes hook instead,
// which takes the whole-file path (download, then parse and pack): the same file, not streamed.
const MNI = '/shared-data/volumes/mni_icbm152_t1_tal_nlin_sym_09a_converted.nii.gz';

/**
 * The page's heap as each reply of the parse worker arrives (its transferred buffers are on the page
 * then): the peak of a task, which a sample once a frame does not see. Our listener is added before
 * the element's, so it samples (once the reply's data is read) before the reply is handled.
 */
let arrivalPeak = 0;
const PageWorker = window.Worker;
window.Worker = class extends PageWorker {
  constructor(...args) {
    super(...args);
    this.addEventListener('message', (event) => {
      // NOTE: a message's buffers come onto the page when its data is first read.
      if (event.data === undefined) return;
      arrivalPeak = Math.max(arrivalPeak, performance.memory?.usedJSHeapSize ?? 0);
    });
  }
};

/** The viewer's canvas as a PNG data URL (the context keeps its drawing buffer). */
const canvasShot = (viewer) => viewer.shadowRoot.querySelector('canvas').toDataURL('image/png');

window.streamBench = async ({ url, whole, sizePx, shots }) => {
  const viewer = document.createElement('brain-volume-viewer');
  viewer.style.width = viewer.style.height = `${sizePx}px`;
  viewer.setAttribute('opacity', '2');
  document.body.append(viewer);
  viewer.src = MNI;
  await viewer.renderComplete;
  if (whole) viewer.fetchBytes = async (u) => new Uint8Array(await (await fetch(u)).arrayBuffer());
  const layer = document.createElement('bvv-tracts');
  let firstPicture = null;
  let firstCount = 0;
  let firstQuality = null;
  let firstFull = null;
  let firstShot = null;
  let loadMs = null;
  const shownCounts = new Set();
  let peakHeap = 0;
  let sampling = true;
  const sample = () => {
    peakHeap = Math.max(peakHeap, performance.memory?.usedJSHeapSize ?? 0);
    if (sampling) requestAnimationFrame(sample);
  };
  sample();
  arrivalPeak = 0;
  const t0 = performance.now();
  viewer.addEventListener('render', (e) => {
    const n = layer.summary?.streamlines ?? 0;
    if (n === 0) return;
    shownCounts.add(n);
    if (firstPicture === null) {
      firstPicture = performance.now() - t0;
      firstCount = n;
      firstQuality = e.detail.quality;
      if (shots) firstShot = canvasShot(viewer);
    }
    if (firstFull === null && e.detail.quality === 'full') firstFull = performance.now() - t0;
  });
  const loaded = new Promise((resolve, reject) => {
    viewer.addEventListener('load', (e) => e.detail.layer === 'tracts' && resolve(undefined));
    viewer.addEventListener('error', (e) => reject(new Error(`${e.detail.code}: ${e.detail.message}`)));
  }).then(() => (loadMs = performance.now() - t0));
  layer.src = url;
  viewer.append(layer);
  await loaded;
  await viewer.renderComplete;
  const allMs = performance.now() - t0;
  sampling = false;
  return {
    firstPictureMs: firstPicture,
    firstCount,
    firstQuality,
    firstFullMs: firstFull,
    loadMs,
    allMs,
    pictures: shownCounts.size,
    streamlines: layer.summary?.streamlines ?? 0,
    drawn: layer.summary?.drawn ?? 0,
    gpuMb: layer.summary?.gpuMb ?? 0,
    budget: layer.summary?.budget ?? null,
    peakPageHeapMb: peakHeap / 2 ** 20,
    arrivalPeakHeapMb: arrivalPeak / 2 ** 20,
    renderer: viewer.renderer,
    ...(shots ? { firstShot, wholeShot: canvasShot(viewer) } : {}),
  };
};
