// Slices, the tract slab, clip planes and picking (issue 13), on both rendering paths: each slice
// pixel against the trilinear sample the CPU reference takes at that pixel's RAS+ point (on an
// axis-aligned and an oblique volume), an opaque slice hiding what is behind it, the slab keeping
// only the tract points near a plane, a clip plane leaving the uncut half unchanged pixel for pixel,
// refused attribute values, and pickAt against known fibres, voxels, surface vertices and the background.
import { expect } from '@esm-bundle/chai';
import '../../src/brain-volume-viewer.js';
import type { BrainVolumeViewer } from '../../src/brain-volume-viewer.js';
import type { ErrorEventDetail, PickResult, SliceChangeEventDetail } from '../../src/events.js';
import type { Surface, Tractogram, Volume } from '../../src/loaders/types.js';
import { animationFrames, difference, expectMatch, expectMismatch, mountViewer, pixelAt, saveImage, unmountAll, viewerPixels, TEST_SIZE_PX } from './support/images.js';
import { straight, syntheticVolume, tractsFrom, uniformVolume } from './support/synthetic.js';
import { boxOfPoints, referenceCamera, type Pose, type ReferenceCamera } from './support/reference/camera.js';
import { transform } from './support/reference/matrix.js';
import { placeVolume } from './support/reference/volume.js';
import { sliceReference } from './support/slice-reference.js';

type P = [number, number, number];
type Renderer = 'webgl2' | 'webgl1';
const RENDERERS: Renderer[] = ['webgl2', 'webgl1'];
/** support/tolerance.ts: a picture against a second picture of the same scene. */
const SAME_SCENE = 'same-scene';

/** Pixel (x, y from the top) of a world point for the camera framing `box`. */
function pixelOf(camera: ReferenceCamera, p: P): [number, number] {
  const [x, y, , w] = transform(camera.worldToClip, ...p);
  return [((x / w + 1) / 2) * TEST_SIZE_PX, ((1 - y / w) / 2) * TEST_SIZE_PX];
}

function red(pixels: Uint8ClampedArray, x: number, y: number): boolean {
  const [r, g, b] = pixelAt(pixels, TEST_SIZE_PX, x, y);
  return r > 120 && g < 60 && b < 60;
}

/** Client coordinates of pixel (x, y) of a viewer (its centre). */
function client(viewer: BrainVolumeViewer, [x, y]: [number, number]): [number, number] {
  const rect = viewer.getBoundingClientRect();
  return [rect.left + x, rect.top + y];
}

/** The picture of a volume (window 0..255, opacity 3, 64 steps) with tracts under `attributes`, in a viewer removed afterwards. */
async function renderOnce(volume: Volume, tracts: Tractogram, attributes: Record<string, string>): Promise<Uint8ClampedArray> {
  const viewer = mountViewer({ window: '0 255', opacity: '3', steps: '64', ...attributes });
  viewer.volume = volume;
  viewer.tractogram = tracts;
  const pixels = await viewerPixels(viewer);
  viewer.remove();
  return pixels;
}

/** A viewer showing `volume` only as an axial slice through the origin (window 0..1), with red fibres along `lines`. */
function redFibresOnSlice(volume: Volume, lines: P[][], attributes: Record<string, string>): BrainVolumeViewer {
  const viewer = mountViewer({ 'hide-volume': '', 'show-slices': 'axial', slices: '0 0 0', window: '0 1', ...attributes });
  viewer.volume = volume;
  const layer = document.createElement('bvv-tracts');
  layer.setAttribute('color', '#ff0000');
  layer.tractogram = tractsFrom(lines);
  viewer.append(layer);
  return viewer;
}

function errors(viewer: BrainVolumeViewer): ErrorEventDetail[] {
  const seen: ErrorEventDetail[] = [];
  viewer.addEventListener('error', (e) => seen.push(e.detail));
  return seen;
}

describe('slices, slab, clip planes and picking', () => {
  afterEach(unmountAll);

  const OBLIQUE = syntheticVolume('uint8', [36, 28, 20], [2.5, 2, 3], 25, true);
  const STRAIGHT = syntheticVolume('uint8');
  const SLICE_CASES: { name: string; volume: Volume; axis: number; at: number; show: string; pose: Pose }[] = [
    { name: 'axial-straight', volume: STRAIGHT, axis: 2, at: 4.3, show: 'axial', pose: { azimuthDeg: 25, elevationDeg: 55, zoom: 1 } },
    { name: 'coronal-oblique', volume: OBLIQUE, axis: 1, at: -3.7, show: 'coronal', pose: { azimuthDeg: -20, elevationDeg: 15, zoom: 1 } },
  ];

  for (const renderer of RENDERERS) {
    for (const c of SLICE_CASES) {
      it(`${renderer}: each pixel of a ${c.name} slice is the volume's trilinear sample at that RAS point`, async () => {
        const point = [0, 0, 0];
        point[c.axis] = c.at;
        const viewer = mountViewer({
          renderer,
          'hide-volume': '',
          'show-slices': c.show,
          slices: point.join(' '),
          window: '20 230',
          azimuth: String(c.pose.azimuthDeg),
          elevation: String(c.pose.elevationDeg),
        });
        viewer.volume = c.volume;
        const gpu = await viewerPixels(viewer);
        const factors = viewer.mosaicLayout?.downsample ?? [1, 1, 1];
        const reference = sliceReference(c.volume, [20, 230], c.pose, c.axis, c.at, renderer, factors);
        await saveImage(`slice-${c.name}.${renderer}`, gpu);
        await saveImage(`slice-${c.name}.${renderer}.reference`, reference);
        expectMatch(gpu, reference, 'slice-sample', `${c.name} ${renderer}`);
        // Sampling half a voxel off, and the plane 3 mm off, are told apart.
        expectMismatch(gpu, sliceReference(c.volume, [20, 230], c.pose, c.axis, c.at, renderer, factors, { halfTexelShift: true }), 'slice-sample', `${c.name} ${renderer}: half a voxel off`);
        expectMismatch(gpu, sliceReference(c.volume, [20, 230], c.pose, c.axis, c.at + 3, renderer, factors), 'slice-sample', `${c.name} ${renderer}: 3 mm off`);
      });
    }

    it(`${renderer}: an opaque slice hides a fibre behind it and shows one in front`, async () => {
      const pose: Pose = { azimuthDeg: 0, elevationDeg: 50, zoom: 1 };
      const volume = uniformVolume(0.5);
      const above = straight([-20, -5, 12], [20, -5, 12]);
      const below = straight([-20, 20, -12], [20, 20, -12]);
      const viewer = redFibresOnSlice(volume, [above, below], { renderer, elevation: '50' });
      const pixels = await viewerPixels(viewer);
      await saveImage(`slice-hides-fibre.${renderer}`, pixels);
      const camera = referenceCamera(pose, placeVolume(volume).box, TEST_SIZE_PX, TEST_SIZE_PX);
      const at = (p: P) => pixelOf(camera, p).map(Math.floor) as [number, number];
      const near = (p: P) => {
        const [x, y] = at(p);
        return [-1, 0, 1].some((dy) => [-1, 0, 1].some((dx) => red(pixels, x + dx, y + dy)));
      };
      expect(near([0, -5, 12]), 'the fibre above the slice').to.equal(true);
      expect(near([0, 20, -12]), 'the fibre below the slice').to.equal(false);
      // Without the slice both show.
      viewer.showSlices = '';
      const open = await viewerPixels(viewer);
      expect(red(open, ...at([0, 20, -12])) || red(open, at([0, 20, -12])[0], at([0, 20, -12])[1] + 1) || red(open, at([0, 20, -12])[0], at([0, 20, -12])[1] - 1), 'the fibre below, no slice').to.equal(true);
    });

    it(`${renderer}: the tract slab keeps only tract points within its mm of a shown plane`, async () => {
      const volume = uniformVolume(0);
      const far = straight([-20, 0, 20], [20, 0, 20]);
      const crossing = straight([5, 0, -30], [5, 0, 30], 30);
      const viewer = redFibresOnSlice(volume, [far, crossing], { renderer, 'tract-slab': '5' });
      const pixels = await viewerPixels(viewer);
      await saveImage(`tract-slab.${renderer}`, pixels);
      const camera = referenceCamera({ azimuthDeg: 0, elevationDeg: 0, zoom: 1 }, placeVolume(volume).box, TEST_SIZE_PX, TEST_SIZE_PX);
      const top = pixelOf(camera, [5, 0, 5])[1];
      const bottom = pixelOf(camera, [5, 0, -5])[1];
      let inside = 0;
      for (let y = 0; y < TEST_SIZE_PX; y++) {
        for (let x = 0; x < TEST_SIZE_PX; x++) {
          if (!red(pixels, x, y)) continue;
          expect(y, `a red pixel at (${x}, ${y}), the slab spans rows ${top.toFixed(1)} to ${bottom.toFixed(1)}`).to.be.within(Math.floor(top) - 1, Math.ceil(bottom) + 1);
          inside++;
        }
      }
      expect(inside, 'the crossing fibre within the slab').to.be.greaterThan(Math.floor(bottom - top) - 2);
      // Off: the whole crossing fibre and the far one show.
      viewer.tractSlab = 0;
      const all = await viewerPixels(viewer);
      const farRow = Math.floor(pixelOf(camera, [0, 0, 20])[1]);
      expect([farRow - 1, farRow, farRow + 1].some((y) => red(all, TEST_SIZE_PX / 2, y)), 'the far fibre without the slab').to.equal(true);
    });

    it(`${renderer}: a clip plane through the middle leaves the cut half background (or fibres) and the other half unchanged`, async () => {
      const volume = syntheticVolume('uint8');
      const centreX = (placeVolume(volume).box.min[0] + placeVolume(volume).box.max[0]) / 2;
      const fibres = tractsFrom([straight([-25, -5, -20], [25, -5, 20]), straight([18, 10, -25], [18, 10, 25])]);
      const render = (attributes: Record<string, string>) => renderOnce(volume, fibres, { renderer, ...attributes });
      const whole = await render({});
      const cut = await render({ 'clip-planes': `1 0 0 ${centreX}` });
      const fibresOnly = await render({ 'hide-volume': '' });
      const cutTracts = await render({ 'clip-planes': `1 0 0 ${centreX}`, 'clip-layers': 'volume tracts' });
      await saveImage(`clip-half.${renderer}`, cut);
      await saveImage(`clip-half-tracts.${renderer}`, cutTracts);
      // Front view: +x (the patient's right) is on the left of the picture; rays there never reach x < centre.
      const half = (pixels: Uint8ClampedArray, left: boolean) => {
        const out = new Uint8ClampedArray(pixels.length);
        for (let y = 0; y < TEST_SIZE_PX; y++) {
          for (let x = 0; x < TEST_SIZE_PX; x++) {
            const keep = left ? x < TEST_SIZE_PX / 2 - 1 : x > TEST_SIZE_PX / 2;
            if (keep) out.set(pixels.subarray(4 * (y * TEST_SIZE_PX + x), 4 * (y * TEST_SIZE_PX + x) + 4), 4 * (y * TEST_SIZE_PX + x));
          }
        }
        return out;
      };
      expectMatch(half(cut, false), half(whole, false), SAME_SCENE, 'the uncut half');
      expectMatch(half(cut, true), half(fibresOnly, true), SAME_SCENE, 'the cut half: the fibres alone');
      const blank = new Uint8ClampedArray(whole.length);
      for (let p = 0; p < blank.length; p += 4) blank[p + 3] = 255;
      expectMatch(half(cutTracts, true), half(blank, true), SAME_SCENE, 'the cut half with clip-layers tracts: background');
      expect(difference(half(cut, true), half(whole, true)).meanAbs, 'the cut half changed').to.be.greaterThan(1);
    });
  }

  it('show-slices empty, a slab and clip layers without planes change no pixel', async () => {
    const volume = syntheticVolume('uint8');
    const fibres = tractsFrom([straight([-25, -5, -20], [25, -5, 20])]);
    const render = (attributes: Record<string, string>) => renderOnce(volume, fibres, { azimuth: '30', ...attributes });
    const plain = await render({});
    const idle = await render({ 'show-slices': '', slices: '3 4 5', 'tract-slab': '4', 'clip-layers': 'volume tracts surfaces slices', 'slice-opacity': '0.4' });
    expectMatch(idle, plain, SAME_SCENE, 'nothing shown, nothing cut');
  });

  it('refused slice and clip values fire bad-attribute and keep the previous ones', async () => {
    const viewer = mountViewer({ window: '0 255', opacity: '3', steps: '64', 'clip-planes': '1 0 0 0' });
    viewer.volume = syntheticVolume('uint8');
    const seen = errors(viewer);
    const before = await viewerPixels(viewer);
    const bad: [keyof BrainVolumeViewer & string, string, string][] = [
      ['clipPlanes', '1 0 0', 'clip-planes'],
      ['clipPlanes', '1 0 NaN 0', 'clip-planes'],
      ['clipPlanes', '0 0 0 5', 'clip-planes'],
      ['clipPlanes', Array(7).fill('1 0 0 0').join(', '), 'clip-planes'],
      ['clipBox', '1 2 3 4 5', 'clip-box'],
      ['clipLayers', 'volume bones', 'clip-layers'],
      ['showSlices', 'diagonal', 'show-slices'],
      ['slices', '1 2', 'slices'],
    ];
    for (const [property, value, attribute] of bad) {
      (viewer as unknown as Record<string, string>)[property] = value;
      await viewer.updateComplete;
      const last = seen.at(-1);
      expect(last?.code, `${attribute}="${value}"`).to.equal('bad-attribute');
      expect(last?.attribute).to.equal(attribute);
      expect(last?.layer).to.equal('view');
    }
    expect(seen).to.have.length(bad.length);
    expectMatch(await viewerPixels(viewer), before, SAME_SCENE, 'refused values change nothing');
    // A box and planes together may not pass six.
    viewer.clipPlanes = '1 0 0 0';
    viewer.clipBox = '-10 -10 -10 10 10 10';
    await viewer.updateComplete;
    expect(seen.at(-1)?.attribute).to.equal('clip-box');
  });

  for (const renderer of RENDERERS) {
    it(`${renderer}: pickAt returns the streamline under a fibre point, the voxel and value on a slice, and null on the background`, async () => {
      const volume = syntheticVolume('uint8');
      const lines = tractsFrom([straight([-25, -10, -18], [25, -10, 18]), straight([15, 6, -25], [15, 6, 25])]);
      const viewer = mountViewer({ renderer, 'hide-volume': '', window: '0 255' });
      viewer.volume = volume;
      viewer.tractogram = lines;
      await viewer.renderComplete;
      const placement = placeVolume(volume);
      const camera = referenceCamera({ azimuthDeg: 0, elevationDeg: 0, zoom: 1 }, placement.box, TEST_SIZE_PX, TEST_SIZE_PX);
      const onSecond = pixelOf(camera, [15, 6, 7]);
      const fibre = await viewer.pickAt(...client(viewer, onSecond));
      expect(fibre.layer).to.equal('tracts');
      expect(fibre.streamline).to.equal(1);
      expect(fibre.target).to.equal(viewer);
      expect(Math.abs(fibre.rasMm![2] - 7), `picked z ${fibre.rasMm![2]}`).to.be.below(1.5);
      // Background: a corner of the canvas.
      const empty = await viewer.pickAt(...client(viewer, [1, 1]));
      expect(empty.layer).to.equal(null);
      expect(empty.rasMm).to.equal(null);
      // An opaque coronal slice in front of the fibres: its voxel and the stored value there.
      viewer.showSlices = 'coronal';
      viewer.slices = '0 20 0';
      const voxel: P = [29, 17, 9];
      const affine = volume.affine;
      const ras = [0, 1, 2].map((r) => affine[4 * r]! * voxel[0] + affine[4 * r + 1]! * voxel[1] + affine[4 * r + 2]! * voxel[2] + affine[4 * r + 3]!) as P;
      viewer.slices = `0 ${ras[1]} 0`;
      const onSlice = await viewer.pickAt(...client(viewer, pixelOf(camera, ras)));
      expect(onSlice.layer).to.equal('slice');
      expect(onSlice.plane).to.equal('coronal');
      expect(onSlice.voxel).to.deep.equal(voxel);
      const [nx, ny] = volume.dims;
      expect(onSlice.value).to.equal(volume.data[voxel[0] + nx! * (voxel[1] + ny! * voxel[2])]! * volume.slope + volume.inter);
      // The same pixel through the volume (no slice, volume shown): where the opacity passes 0.5.
      viewer.showSlices = '';
      viewer.hideVolume = false;
      viewer.opacity = 20;
      const inVolume = await viewer.pickAt(...client(viewer, [TEST_SIZE_PX / 2, TEST_SIZE_PX / 2 - 20]));
      expect(inVolume.layer).to.equal('volume');
      expect(inVolume.voxel).to.not.equal(null);
    });

    it(`${renderer}: pickAt on a surface returns a vertex of the triangle under the pointer`, async () => {
      // A 5 x 5 grid of vertices in the coronal plane y = 0, 10 mm apart.
      const positions: number[] = [];
      for (let j = 0; j < 5; j++) for (let i = 0; i < 5; i++) positions.push(-20 + 10 * i, 0, -20 + 10 * j);
      const indices: number[] = [];
      for (let j = 0; j < 4; j++) {
        for (let i = 0; i < 4; i++) {
          const a = j * 5 + i;
          indices.push(a, a + 1, a + 6, a, a + 6, a + 5);
        }
      }
      const surface: Surface = { positions: new Float32Array(positions), indices: new Uint32Array(indices), header: { createStamp: 'grid', volumeInfo: null } };
      const viewer = mountViewer({ renderer });
      viewer.surfaceData = [surface];
      viewer.overlayData = [new Float32Array(25).map((_, i) => i / 10)];
      await viewer.renderComplete;
      const camera = referenceCamera({ azimuthDeg: 0, elevationDeg: 0, zoom: 1 }, boxOfPoints(positions), TEST_SIZE_PX, TEST_SIZE_PX);
      const target = 12; // the middle vertex (0, 0, 0)
      const hit = await viewer.pickAt(...client(viewer, pixelOf(camera, [1.5, 0, 1])));
      expect(hit.layer).to.equal('surface');
      // Within one triangle: the vertex itself or one of its neighbours in the grid.
      expect([target, target + 1, target + 5, target + 6], `vertex ${hit.vertex}`).to.include(hit.vertex);
      expect(hit.overlayValue).to.be.closeTo(hit.vertex! / 10, 1e-6);
      expect(Math.abs(hit.rasMm![1]), 'on the plane y = 0').to.be.below(1e-3);
    });
  }

  it('a click fires pick and moves the slices there; Page Up moves the active plane one voxel, with slice-change', async () => {
    const volume = syntheticVolume('uint8');
    const viewer = mountViewer({ 'show-slices': 'axial', 'hide-volume': '', window: '0 255', elevation: '60' });
    viewer.volume = volume;
    await viewer.renderComplete;
    const picks: PickResult[] = [];
    const changes: SliceChangeEventDetail[] = [];
    viewer.addEventListener('pick', (e) => picks.push(e.detail));
    viewer.addEventListener('slice-change', (e) => changes.push(e.detail));
    const canvas = viewer.shadowRoot!.querySelector('canvas')!;
    const [x, y] = client(viewer, [TEST_SIZE_PX / 2 + 10, TEST_SIZE_PX / 2 + 5]);
    const pointer = (type: string, cx: number, cy: number) =>
      canvas.dispatchEvent(new PointerEvent(type, { clientX: cx, clientY: cy, pointerId: 7, button: 0, bubbles: true, composed: true, pointerType: 'mouse' }));
    pointer('pointerdown', x, y);
    pointer('pointerup', x + 1, y);
    // The pick answers after the viewer settles: wait for it in frames, not milliseconds.
    for (let i = 0; i < 120 && picks.length === 0; i++) await animationFrames(1);
    await viewer.updateComplete;
    expect(picks).to.have.length(1);
    expect(picks[0]!.layer).to.equal('slice');
    expect(changes).to.have.length(1);
    const picked = picks[0]!.rasMm!;
    expect(viewer.slices.split(" ").map(Number)).to.deep.equal(picked.map((v) => Math.round(v * 1000) / 1000 || 0));
    // A drag is not a click.
    pointer('pointerdown', x, y);
    pointer('pointermove', x + 30, y);
    pointer('pointerup', x + 30, y);
    await viewer.updateComplete;
    expect(picks).to.have.length(1);
    // Page Up: the axial plane one voxel (3 mm) up.
    const z = Number(viewer.slices.split(' ')[2]);
    viewer.focus();
    viewer.dispatchEvent(new KeyboardEvent('keydown', { key: 'PageUp', bubbles: true, composed: true }));
    await viewer.updateComplete;
    expect(Number(viewer.slices.split(' ')[2])).to.be.closeTo(z + 3, 1e-6);
    expect(changes.at(-1)).to.deep.include({ plane: 'axial' });
  });

  it('dragging a shown plane\'s edge moves that plane along its axis and does not turn the camera', async () => {
    const volume = syntheticVolume('uint8');
    const pose: Pose = { azimuthDeg: 40, elevationDeg: 25, zoom: 1 };
    const viewer = mountViewer({ 'show-slices': 'coronal', slices: '0 -10 0', 'hide-volume': '', window: '0 255', azimuth: '40', elevation: '25' });
    viewer.volume = volume;
    await viewer.renderComplete;
    const box = placeVolume(volume).box;
    const camera = referenceCamera(pose, box, TEST_SIZE_PX, TEST_SIZE_PX);
    // The middle of the coronal plane's top edge, and where 1 mm along +y moves it on screen.
    const edge: P = [(box.min[0] + box.max[0]) / 2, -10, box.max[2]];
    const [ex, ey] = pixelOf(camera, edge);
    const [mx, my] = pixelOf(camera, [edge[0], edge[1] + 1, edge[2]]);
    const changes: SliceChangeEventDetail[] = [];
    viewer.addEventListener('slice-change', (e) => changes.push(e.detail));
    const canvas = viewer.shadowRoot!.querySelector('canvas')!;
    const pointer = (type: string, [x, y]: [number, number]) =>
      canvas.dispatchEvent(new PointerEvent(type, { clientX: x, clientY: y, pointerId: 3, button: 0, bubbles: true, composed: true, pointerType: 'mouse' }));
    const start = client(viewer, [ex, ey]);
    const moveMm = 8;
    pointer('pointerdown', start);
    pointer('pointermove', [start[0] + moveMm * (mx - ex), start[1] + moveMm * (my - ey)]);
    pointer('pointerup', [start[0] + moveMm * (mx - ex), start[1] + moveMm * (my - ey)]);
    await viewer.updateComplete;
    const [, y] = viewer.slices.split(' ').map(Number);
    expect(y, `slices="${viewer.slices}"`).to.be.closeTo(-10 + moveMm, 0.5);
    expect(changes.at(-1)?.plane).to.equal('coronal');
    expect(viewer.azimuth, 'the camera stayed').to.equal(40);
    expect(viewer.elevation).to.equal(25);
  });
});
