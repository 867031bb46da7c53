// Overlay volumes (`<bvv-volume>`, issue 15): a real z-map (positive values through `hot`, negative
// through `cool`, under a threshold) and a label volume with its FreeSurfer colour table, each in
// a grid of its own, against the CPU reference's rule (test/render/support/reference/overlays.ts);
// a one-voxel marker in a rotated grid lands on the pixel its RAS position projects to; the frames of
// a 4D z-map, with one frame on the GPU; and the hostile cases (no overlap, a bad colour table, a
// frame past the last), each a coded error that keeps what was on show.
import { expect } from '@esm-bundle/chai';
import '../../src/brain-volume-viewer.js';
import type { BrainVolumeViewer } from '../../src/brain-volume-viewer.js';
import type { BvvVolume } from '../../src/layers/bvv-volume.js';
import { parseFreeSurferLut, parseVolume } from '../../src/loaders/index.js';
import { planMosaic } from '../../src/volume/mosaic.js';
import type { Volume } from '../../src/loaders/types.js';
import type { ErrorEventDetail } from '../../src/events.js';
import { expectMatch, expectMismatch, mountViewer, saveImage, unmountAll, viewerPixels, TEST_SIZE_PX } from './support/images.js';
import { projectToPixel, referenceRender, type ReferenceOverlay, type ReferenceScene } from './support/reference-raycaster.js';
import { sliceReference } from './support/slice-reference.js';
import { affineFor, uniformVolume } from './support/synthetic.js';

type P = [number, number, number];
const FIXTURES = '/test/fixtures/colour';
const POSE = { azimuthDeg: 30, elevationDeg: 20, zoom: 1 };
/** The base: a uniform 16 x 16 x 12 block at 3 mm around the z-map's and the labels' grids. */
const base = () => uniformVolume(0.7, [16, 16, 12], [3, 3, 3]);
const VIEW = { window: '0 255', opacity: '1.5', steps: '64', light: '1', azimuth: String(POSE.azimuthDeg), elevation: String(POSE.elevationDeg) };

async function fetchVolume(name: string): Promise<Volume> {
  return parseVolume(new Uint8Array(await (await fetch(`${FIXTURES}/${name}`)).arrayBuffer()));
}

function addOverlay(viewer: BrainVolumeViewer, attributes: Record<string, string>): BvvVolume {
  const child = document.createElement('bvv-volume');
  for (const [name, value] of Object.entries(attributes)) child.setAttribute(name, value);
  viewer.append(child);
  return child;
}

/** Resolves with the next `load` (or rejects with the next `error`) of `child`. */
function loadOf(viewer: BrainVolumeViewer, child: Element, count = 1): Promise<void> {
  return new Promise((resolve, reject) => {
    let left = count;
    const onLoad = (e: Event) => {
      if ((e as CustomEvent).detail.target !== child) return;
      if (--left > 0) return;
      off();
      resolve();
    };
    const onError = (e: Event) => {
      if ((e as CustomEvent).detail.target !== child) return;
      off();
      reject(new Error((e as CustomEvent<ErrorEventDetail>).detail.message));
    };
    const off = () => {
      viewer.removeEventListener('load', onLoad);
      viewer.removeEventListener('error', onError);
    };
    viewer.addEventListener('load', onLoad);
    viewer.addEventListener('error', onError);
  });
}

/** The next `error` whose target is `child`. */
function errorOf(viewer: BrainVolumeViewer, child: Element): Promise<ErrorEventDetail> {
  return new Promise((resolve) => {
    const listener = (e: Event) => {
      const detail = (e as CustomEvent<ErrorEventDetail>).detail;
      if (detail.target !== child) return;
      viewer.removeEventListener('error', listener);
      resolve(detail);
    };
    viewer.addEventListener('error', listener);
  });
}

const RENDERERS = ['webgl2', 'webgl1'] as const;
type Renderer = (typeof RENDERERS)[number];

/** The scene of VIEW; on WebGL1 the base volume is stored as its 8-bit mosaic. */
function scene(volume: Volume, overlays: ReferenceOverlay[], renderer: Renderer = 'webgl2'): ReferenceScene {
  return {
    widthPx: TEST_SIZE_PX,
    heightPx: TEST_SIZE_PX,
    pose: POSE,
    background: [0, 0, 0],
    volume: { data: volume, window: { min: 0, max: 255 }, opacity: 1.5, light: 1, steps: 64, overlays, ...(renderer === 'webgl1' ? { mosaic: { factors: [1, 1, 1] as P } } : {}) },
  };
}

describe('overlay volumes', () => {
  afterEach(unmountAll);

  for (const renderer of RENDERERS) {
    it(`a z-map: hot above the threshold, cool below minus it, nothing between, as the reference (${renderer})`, async () => {
      const volume = base();
      const viewer = mountViewer({ ...VIEW, renderer });
      viewer.volume = volume;
      const child = addOverlay(viewer, { src: `${FIXTURES}/zstat_float32.nii.gz`, colormap: 'hot', 'negative-colormap': 'cool', threshold: '2', range: '2 8' });
      await loadOf(viewer, child);
      const gpu = await viewerPixels(viewer);
      expect(viewer.activeRenderer).to.equal(renderer);
      const zstat = await fetchVolume('zstat_float32.nii.gz');
      const overlay: ReferenceOverlay = { data: zstat, colormap: 'hot', negativeColormap: 'cool', threshold: 2, range: [2, 8] };
      const reference = referenceRender(scene(volume, [overlay], renderer));
      await saveImage(`overlay-zstat-${renderer}`, gpu);
      await saveImage(`overlay-zstat-${renderer}.reference`, reference);
      expectMatch(gpu, reference, 'overlay', 'z-map hot/cool threshold 2');
      // A threshold of 4 instead of 2, no negative map, and the base alone are each told apart.
      expectMismatch(gpu, referenceRender(scene(volume, [{ ...overlay, threshold: 4, range: [4, 8] }], renderer)), 'overlay', 'threshold 4');
      expectMismatch(gpu, referenceRender(scene(volume, [{ ...overlay, negativeColormap: undefined }], renderer)), 'overlay', 'no negative map');
      expectMismatch(gpu, referenceRender(scene(volume, [], renderer)), 'overlay', 'no overlay');
      // Hidden: the base alone.
      child.hidden = true;
      expectMatch(await viewerPixels(viewer), referenceRender(scene(volume, [], renderer)), 'overlay', 'hidden');
    });
  }

  for (const renderer of RENDERERS) {
    it(`a label volume on a slice: its colour table, nearest voxel, only the labels asked for, at opacity 0.8 (${renderer})`, async () => {
      // The base moved by 0.3 mm: its 1 mm colour grid would otherwise sample the labels exactly on
      // their voxels' faces, where which side is nearest is float32 rounding.
      const volume = base();
      volume.affine = volume.affine.map((v, i) => (i === 3 || i === 7 || i === 11 ? v + 0.3 : v));
      // The axial plane through the hippocampi and thalami (z = -3 .. -1 and 0 .. 1 mm), seen from 50 degrees up.
      const pose = { azimuthDeg: 20, elevationDeg: 60, zoom: 1 };
      const at = -2.5;
      const viewer = mountViewer({ renderer, window: '0 255', azimuth: '20', elevation: '60', 'hide-volume': '', 'show-slices': 'axial', slices: `0 0 ${at}` });
      viewer.volume = volume;
      const child = addOverlay(viewer, { src: `${FIXTURES}/labels_int16.nii.gz`, lut: `${FIXTURES}/labels_lut.txt`, opacity: '0.8', labels: '17 53' });
      await loadOf(viewer, child, 2);
      const gpu = await viewerPixels(viewer);
      expect(viewer.activeRenderer).to.equal(renderer);
      const table = parseFreeSurferLut(await (await fetch(`${FIXTURES}/labels_lut.txt`)).text());
      const colours = (shown: number[] | null) => {
        const map = new Map<number, [number, number, number]>();
        table.labels.forEach((label, i) => {
          if (!shown || shown.includes(label)) map.set(label, [table.rgba[4 * i]!, table.rgba[4 * i + 1]!, table.rgba[4 * i + 2]!]);
        });
        return map;
      };
      const labels = await fetchVolume('labels_int16.nii.gz');
      const overlay: ReferenceOverlay = { data: labels, labels: colours([17, 53]), opacity: 0.8 };
      const reference = (overlays: ReferenceOverlay[]) => sliceReference(volume, [0, 255], pose, 2, at, renderer, [1, 1, 1], {}, overlays);
      await saveImage(`overlay-labels-${renderer}`, gpu);
      await saveImage(`overlay-labels-${renderer}.reference`, reference([overlay]));
      expectMatch(gpu, reference([overlay]), 'overlay-slice', 'labels 17 53');
      expectMismatch(gpu, reference([{ ...overlay, labels: colours(null) }]), 'overlay-slice', 'every label');
      expectMismatch(gpu, reference([{ ...overlay, opacity: 0.6 }]), 'overlay-slice', 'opacity 0.6');
      expectMismatch(gpu, reference([{ ...overlay, data: { ...labels, affine: labels.affine.map((v, i) => (i === 3 ? v + 1 : v)) } }]), 'overlay-slice', 'one voxel off');
      // A click on the left hippocampus (voxel 4 9 5 of the labels, world -6 -3 on this plane) reports it.
      const [px, py] = projectToPixel({ ...scene(volume, [], renderer), pose }, [-6, -3, at])!;
      const rect = viewer.getBoundingClientRect();
      const picked = await viewer.pickAt(rect.left + px, rect.top + py);
      expect(picked.layer).to.equal('slice');
      expect(picked.overlayVolumes?.length).to.equal(1);
      expect(picked.overlayVolumes![0]!.target).to.equal(child);
      expect([picked.overlayVolumes![0]!.value, picked.overlayVolumes![0]!.label]).to.deep.equal([17, 'Left-Hippocampus']);
      expect(picked.overlayVolumes![0]!.voxel.slice(0, 2)).to.deep.equal([4, 9]);
      // Every label once `labels` is emptied.
      child.labels = '';
      const every = await viewerPixels(viewer);
      await saveImage(`overlay-labels-every-${renderer}`, every);
      expectMatch(every, reference([{ ...overlay, labels: colours(null) }]), 'overlay-slice', 'every label shown');
    });
  }

  for (const renderer of RENDERERS) {
    it(`a one-voxel marker in a rotated 2.5 mm grid shows on the slice through it, at the pixel its RAS position projects to (${renderer})`, async () => {
      const volume = uniformVolume(0.15, [16, 16, 16], [4, 4, 4]);
      const dims: P = [12, 12, 12];
      const marker: P = [8, 3, 7];
      const affine = affineFor(dims, [2.5, 2.5, 2.5], 30);
      const data = new Float32Array(dims[0] * dims[1] * dims[2]);
      data[marker[0] + dims[0] * (marker[1] + dims[1] * marker[2])] = 10;
      const markerVolume: Volume = { dims, voxelSize: [2.5, 2.5, 2.5], datatype: 'float32', data, slope: 1, inter: 0, affine, header: { format: 'synthetic' } };
      const rasMm = [0, 1, 2].map((r) => affine[4 * r]! * marker[0] + affine[4 * r + 1]! * marker[1] + affine[4 * r + 2]! * marker[2] + affine[4 * r + 3]!) as P;
      const pose = { azimuthDeg: 0, elevationDeg: 90, zoom: 1 };
      const viewer = mountViewer({ renderer, window: '0 255', elevation: '90', 'hide-volume': '', 'show-slices': 'axial', slices: rasMm.join(' ') });
      viewer.volume = volume;
      const child = addOverlay(viewer, { colormap: 'hot', range: '0 1' });
      child.volume = markerVolume;
      await loadOf(viewer, child);
      const pixels = await viewerPixels(viewer);
      await saveImage(`overlay-marker-${renderer}`, pixels);
      // Where the overlay shows on the slice, and the centre of that.
      let [sx, sy, count] = [0, 0, 0];
      for (let y = 0; y < TEST_SIZE_PX; y++) {
        for (let x = 0; x < TEST_SIZE_PX; x++) {
          const o = 4 * (y * TEST_SIZE_PX + x);
          // The slice's grey is 0.15 (38 of 255): the marker is white, its trilinear fringe red to yellow.
          if (pixels[o]! > 80) {
            sx += x + 0.5;
            sy += y + 0.5;
            count++;
          }
        }
      }
      expect(count, 'red pixels').to.be.greaterThan(0);
      const expected = projectToPixel({ widthPx: TEST_SIZE_PX, heightPx: TEST_SIZE_PX, pose, background: [0, 0, 0], volume: { data: volume, window: { min: 0, max: 255 }, opacity: 1, light: 1, steps: 50 } }, rasMm)!;
      const off = Math.hypot(sx / count - expected[0], sy / count - expected[1]);
      // 2 px a mm here: the colour grid (2.46 mm) may move the blob's centre by up to half its voxel.
      expect(off, `marker centre (${sx / count}, ${sy / count}) vs ${expected}`).to.be.lessThan(3);
      expect(count, 'red pixels: the marker and its trilinear fringe').to.be.lessThan(120);
      // And pixel for pixel as the reference resamples it; the marker half a voxel off is told apart.
      const overlay: ReferenceOverlay = { data: markerVolume, colormap: 'hot', range: [0, 1] };
      expectMatch(pixels, sliceReference(volume, [0, 255], pose, 2, rasMm[2], renderer, [1, 1, 1], {}, [overlay]), 'overlay-slice', 'marker');
      const shifted = { ...markerVolume, affine: affine.map((v, i) => (i === 3 ? v + 1.25 : v)) };
      expectMismatch(pixels, sliceReference(volume, [0, 255], pose, 2, rasMm[2], renderer, [1, 1, 1], {}, [{ ...overlay, data: shifted }]), 'overlay-slice', 'marker half a voxel off');
    });
  }

  for (const renderer of RENDERERS) {
    it(`4D: each frame shows its own values, with one frame on the GPU; frame past the last is refused (${renderer})`, async () => {
      const volume = base();
      const viewer = mountViewer({ ...VIEW, renderer });
      viewer.volume = volume;
      const child = addOverlay(viewer, { src: `${FIXTURES}/zstat_4d_int16.nii.gz`, colormap: 'hot', 'negative-colormap': 'cool', threshold: '1', range: '1 8' });
      await loadOf(viewer, child);
      const zstat = await fetchVolume('zstat_4d_int16.nii.gz');
      expect(child.frames).to.equal(3);
      let bytesAtFrame0 = 0;
      for (const frame of [0, 2, 1]) {
        child.frame = frame;
        const gpu = await viewerPixels(viewer);
        await saveImage(`overlay-4d-frame${frame}-${renderer}`, gpu);
        const overlay: ReferenceOverlay = { data: zstat, frame, colormap: 'hot', negativeColormap: 'cool', threshold: 1, range: [1, 8] };
        expectMatch(gpu, referenceRender(scene(volume, [overlay], renderer)), 'overlay', `frame ${frame}`);
        expectMismatch(gpu, referenceRender(scene(volume, [{ ...overlay, frame: (frame + 1) % 3 }], renderer)), 'overlay', `frame ${frame} vs ${(frame + 1) % 3}`);
        // One frame of int16 values whatever the frame.
        if (frame === 0) bytesAtFrame0 = viewer.gpuResources.bytes;
        expect(viewer.gpuResources.bytes, `GPU bytes at frame ${frame}`).to.equal(bytesAtFrame0);
      }
      const refused = errorOf(viewer, child);
      child.frame = 3;
      const detail = await refused;
      expect(detail.code).to.equal('bad-attribute');
      expect(detail.attribute).to.equal('frame');
      expect(child.summary?.frame).to.equal(1);
      // What the overlay holds on the GPU: one frame of 20 x 24 x 16 int16 values (WebGL2: half floats;
      // WebGL1: 16 bits a voxel in a mosaic) and the colour grid (the base's 48 x 48 x 36 mm cube at the
      // overlay's 2 mm: 24 x 24 x 18 RGBA8; WebGL1: a mosaic of those tiles).
      const withOverlay = viewer.gpuResources.bytes;
      child.remove();
      await viewerPixels(viewer);
      const texels = (dims: P) => {
        if (renderer === 'webgl2') return dims[0] * dims[1] * dims[2];
        const layout = planMosaic(dims, 4096);
        expect(layout.downsample).to.deep.equal([1, 1, 1]);
        return layout.textureWidth * layout.textureHeight;
      };
      expect(withOverlay - viewer.gpuResources.bytes).to.equal(texels([20, 24, 16]) * 2 + texels([24, 24, 18]) * 4);
    });
  }

  it('4D base volume (small_64D, a real diffusion series): frames, each frame as the reference draws it, one frame on the GPU', async () => {
    const viewer = mountViewer({ window: '0 600', opacity: '4', steps: '64', light: '1', azimuth: '30', elevation: '20' });
    const loaded = new Promise((resolve) => viewer.addEventListener('load', resolve, { once: true }));
    viewer.src = '/shared-data/volumes/small_64D.nii';
    await loaded;
    expect(viewer.frames).to.equal(65);
    const file = parseVolume(new Uint8Array(await (await fetch('/shared-data/volumes/small_64D.nii')).arrayBuffer()));
    const n = 10 * 10 * 10;
    const frameOf = (t: number): Volume => ({ ...file, dims: [10, 10, 10], data: file.data.subarray(t * n, (t + 1) * n) });
    const reference = (t: number) =>
      referenceRender({ widthPx: TEST_SIZE_PX, heightPx: TEST_SIZE_PX, pose: POSE, background: [0, 0, 0], volume: { data: frameOf(t), window: { min: 0, max: 600 }, opacity: 4, light: 1, steps: 64 } });
    let bytes = 0;
    for (const frame of [0, 40, 7]) {
      viewer.frame = frame;
      const gpu = await viewerPixels(viewer);
      await saveImage(`base-4d-frame${frame}`, gpu);
      expectMatch(gpu, reference(frame), 'volume-frame', `base frame ${frame}`);
      expectMismatch(gpu, reference(frame === 0 ? 1 : frame - 1), 'volume-frame', `base frame ${frame} vs the one before`);
      if (frame === 0) bytes = viewer.gpuResources.bytes;
      expect(viewer.gpuResources.bytes, `GPU bytes at frame ${frame}`).to.equal(bytes);
    }
    const refused = new Promise<ErrorEventDetail>((resolve) => viewer.addEventListener('error', (e) => resolve((e as CustomEvent<ErrorEventDetail>).detail), { once: true }));
    viewer.frame = 65;
    const detail = await refused;
    expect([detail.code, detail.attribute]).to.deep.equal(['bad-attribute', 'frame']);
    expectMatch(await viewerPixels(viewer), reference(7), 'volume-frame', 'frame 7 kept');
  });

  for (const renderer of ['webgl2', 'webgl1'] as const) {
    it(`RGB24 colour FA as the volume (${renderer}${renderer === 'webgl1' ? ': an RGBA mosaic' : ''}): the ray caster as the reference draws it, and slice pixels carry the voxel colours`, async () => {
      const rgb = await fetchVolume('colour_fa_rgb24.nii.gz');
      expect([rgb.datatype, rgb.components]).to.deep.equal(['rgb24', 3]);
      const viewer = mountViewer({ renderer, window: '0 255', opacity: '3', steps: '64', light: '1', azimuth: '30', elevation: '20' });
      const loaded = new Promise((resolve) => viewer.addEventListener('load', resolve, { once: true }));
      viewer.src = `${FIXTURES}/colour_fa_rgb24.nii.gz`;
      await loaded;
      const gpu = await viewerPixels(viewer);
      await saveImage(`rgb24-volume-${renderer}`, gpu);
      expect(viewer.activeRenderer).to.equal(renderer);
      const reference = referenceRender({ ...scene(rgb, []), volume: { data: rgb, window: { min: 0, max: 255 }, opacity: 3, light: 1, steps: 64 } });
      await saveImage('rgb24-volume.reference', reference);
      expectMatch(gpu, reference, 'overlay', 'RGB24 volume');
      // Grey (the largest channel) instead of the voxels' colours is told apart.
      const grey = { ...rgb, components: 1, datatype: 'uint8' as const, data: Uint8Array.from({ length: rgb.data.length / 3 }, (_, v) => Math.max(rgb.data[3 * v]!, rgb.data[3 * v + 1]!, rgb.data[3 * v + 2]!)) };
      expectMismatch(gpu, referenceRender({ ...scene(grey, []), volume: { data: grey, window: { min: 0, max: 255 }, opacity: 3, light: 1, steps: 64 } }), 'overlay', 'RGB24 drawn grey');
      // The axial slice through voxel layer k = 3 from above: at each voxel's centre, that voxel's colour.
      viewer.setAttribute('show-slices', 'axial');
      viewer.setAttribute('slices', '0 0 -1');
      viewer.setAttribute('hide-volume', '');
      viewer.elevation = 90;
      viewer.azimuth = 0;
      const slice = await viewerPixels(viewer);
      await saveImage(`rgb24-slice-${renderer}`, slice);
      const pose = { azimuthDeg: 0, elevationDeg: 90, zoom: 1 };
      const at = (i: number, j: number) => projectToPixel({ ...scene(rgb, []), pose }, [-15 + 2 * i, -15 + 2 * j, -1])!;
      let checked = 0;
      for (const [i, j] of [[0, 0], [15, 0], [3, 12], [12, 4], [8, 8], [5, 10]] as [number, number][]) {
        const [x, y] = at(i, j).map(Math.floor) as [number, number];
        const o = 4 * (y * TEST_SIZE_PX + x);
        const v = 3 * (i + 16 * (j + 16 * 3));
        const expected = [rgb.data[v]!, rgb.data[v + 1]!, rgb.data[v + 2]!];
        const got = [slice[o]!, slice[o + 1]!, slice[o + 2]!];
        expect(got.every((c, ch) => Math.abs(c - expected[ch]!) <= 6), `voxel (${i}, ${j}, 3): ${got} vs ${expected}`).to.equal(true);
        checked++;
      }
      expect(checked).to.equal(6);
    });
  }

  for (const renderer of RENDERERS) {
    it(`RGB24 colour FA as an overlay: its own colours over the grey block, as the reference (${renderer})`, async () => {
      const volume = base();
      const viewer = mountViewer({ ...VIEW, renderer });
      viewer.volume = volume;
      const child = addOverlay(viewer, { src: `${FIXTURES}/colour_fa_rgb24.nii.gz`, opacity: '0.9' });
      await loadOf(viewer, child);
      const gpu = await viewerPixels(viewer);
      await saveImage(`rgb24-overlay-${renderer}`, gpu);
      const rgb = await fetchVolume('colour_fa_rgb24.nii.gz');
      const reference = referenceRender(scene(volume, [{ data: rgb, opacity: 0.9 }], renderer));
      await saveImage(`rgb24-overlay-${renderer}.reference`, reference);
      expectMatch(gpu, reference, 'overlay', 'RGB24 overlay');
      expectMismatch(gpu, referenceRender(scene(volume, [], renderer)), 'overlay', 'RGB24 overlay missing');
    });
  }

  it('hostile: an overlay that misses the base, a colour table with a bad line: coded errors, the picture kept', async () => {
    const volume = base();
    const viewer = mountViewer(VIEW);
    viewer.volume = volume;
    const child = addOverlay(viewer, { src: `${FIXTURES}/zstat_float32.nii.gz`, threshold: '2' });
    await loadOf(viewer, child);
    const before = await viewerPixels(viewer);
    // The same z-map 500 mm away.
    const far = await fetchVolume('zstat_float32.nii.gz');
    far.affine = far.affine.map((v, i) => (i === 3 ? v + 500 : v));
    const missed = errorOf(viewer, child);
    child.volume = far;
    expect((await missed).code).to.equal('mismatch');
    expectMatch(await viewerPixels(viewer), before, 'overlay', 'kept after the miss');
    // A colour table with a short line.
    const labels = addOverlay(viewer, { src: `${FIXTURES}/labels_int16.nii.gz`, lut: '/test/fixtures/bad/lut_short_line.txt' });
    const bad = await errorOf(viewer, labels);
    expect(bad.code).to.equal('corrupt');
    expectMatch(await viewerPixels(viewer), before, 'overlay', 'kept after the bad table');
  });

  it('WebGL1: a label volume too large for a mosaic without averaging is refused with code too-large, the overlay on show stays', async () => {
    const viewer = mountViewer({ ...VIEW, renderer: 'webgl1' });
    viewer.volume = base();
    const child = addOverlay(viewer, { src: `${FIXTURES}/labels_int16.nii.gz`, lut: `${FIXTURES}/labels_lut.txt` });
    await loadOf(viewer, child, 2);
    const before = await viewerPixels(viewer);
    // 8192 x 2 x 2 labels: a tile 8192 texels wide, past the 4096 an overlay's mosaic holds at most.
    const large: Volume = { ...uniformVolume(1, [8192, 2, 2], [0.01, 1, 1]), datatype: 'int16' };
    large.data = new Int16Array(8192 * 4).fill(17);
    const refused = errorOf(viewer, child);
    child.volume = large;
    const detail = await refused;
    expect(detail.code).to.equal('too-large');
    expect(detail.message).to.match(/without averaging its labels/);
    expectMatch(await viewerPixels(viewer), before, 'overlay', 'WebGL1 kept');
  });
});
