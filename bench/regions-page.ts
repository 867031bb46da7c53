// Benchmark page of bench/regions.mjs (served from source: the GPU / CPU switch is a test hook).
// window.regionBench(params) loads the MNI T1 and a tractogram (the 10k file, or it ten times: 100k
// streamlines), puts an include sphere on it, then moves the sphere `moves` times and reads, per move,
// the time until the new selection (the `selection` event) and until the picture shows it (renderComplete).
import '../src/brain-volume-viewer.js';
import type { BrainVolumeViewer } from '../src/brain-volume-viewer.js';
import { lastSelectionThread } from '../src/parse/client.js';
import { setSelectionDeviceForTesting } from '../src/test-hooks.js';

interface Params {
  copies: number;
  gpu: boolean;
  moves: number;
  sizePx: number;
}

/** The 10k TRK's records `copies` times under its header (n_count updated). */
async function repeatedTrk(copies: number): Promise<Uint8Array> {
  const one = new Uint8Array(await (await fetch('/shared-data/tracts/synthetic_10k.trk')).arrayBuffer());
  const body = one.subarray(1000);
  const big = new Uint8Array(1000 + body.length * copies);
  big.set(one.subarray(0, 1000));
  for (let k = 0; k < copies; k++) big.set(body, 1000 + k * body.length);
  new DataView(big.buffer).setInt32(988, new DataView(one.buffer).getInt32(988, true) * copies, true);
  return big;
}

const median = (values: number[]) => [...values].sort((a, b) => a - b)[Math.floor(values.length / 2)]!;

declare global {
  interface Window {
    regionBench(params: Params): Promise<Record<string, unknown>>;
  }
}

window.regionBench = async ({ copies, gpu, moves, sizePx }) => {
  // 'gpu' even on a software context (by default the CPU runs it there).
  setSelectionDeviceForTesting(gpu ? 'gpu' : 'cpu');
  const viewer = document.createElement('brain-volume-viewer') as BrainVolumeViewer;
  viewer.style.width = viewer.style.height = `${sizePx}px`;
  viewer.setAttribute('opacity', '2');
  viewer.setAttribute('unselected', 'dim');
  document.body.append(viewer);
  viewer.src = '/shared-data/volumes/mni_icbm152_t1_tal_nlin_sym_09a_converted.nii.gz';
  viewer.tractogram = await repeatedTrk(copies);
  await viewer.renderComplete;
  const streamlines = viewer.tractogram!.offsets.length - 1;
  const points = viewer.tractogram!.points.length / 3;
  const roi = document.createElement('bvv-roi');
  roi.setAttribute('radius', '8');
  roi.setAttribute('center', '-30 -20 20');
  const first = new Promise((resolve) => viewer.addEventListener('selection', resolve, { once: true }));
  viewer.append(roi);
  await first;
  await viewer.renderComplete;
  const selectMs: number[] = [];
  const pictureMs: number[] = [];
  const selected: number[] = [];
  for (let k = 0; k < moves; k++) {
    const event = new Promise<CustomEvent>((resolve) => viewer.addEventListener('selection', (e) => resolve(e as CustomEvent), { once: true }));
    const t0 = performance.now();
    roi.setAttribute('center', `${-30 + 4 * (k + 1)} -20 20`);
    selected.push((await event).detail.selected);
    selectMs.push(performance.now() - t0);
    await viewer.renderComplete;
    pictureMs.push(performance.now() - t0);
  }
  // A frame alone (a camera change), for comparison.
  const frameMs: number[] = [];
  for (let k = 0; k < 3; k++) {
    const t0 = performance.now();
    viewer.azimuth = 10 * (k + 1);
    await viewer.renderComplete;
    frameMs.push(performance.now() - t0);
  }
  const result = { streamlines, points, renderer: viewer.activeRenderer, thread: lastSelectionThread, selectMs: median(selectMs), pictureMs: median(pictureMs), frameMs: median(frameMs), selected };
  viewer.remove();
  return result;
};
