// Regions (`<bvv-roi>`, issue 14, first part): spheres, boxes and a label volume select streamlines
// as src/tracts/selection.ts rules (unit-tested against a brute force); here the element's side: the
// selection hides what is not selected in the picture, `selectedStreamlines`, the `selection` event,
// `target`, refused values (radius <= 0, a label no voxel holds, a target naming no layer) keeping the
// selection, and `exportTracts` read back by the project's loaders.
import { expect } from '@esm-bundle/chai';
import '../../src/brain-volume-viewer.js';
import type { BrainVolumeViewer } from '../../src/brain-volume-viewer.js';
import type { ErrorEventDetail, SelectionEventDetail } from '../../src/events.js';
import { parseTractogram } from '../../src/loaders/index.js';
import { difference, mountViewer, pixelAt, saveImage, unmountAll, viewerPixels, TEST_SIZE_PX } from './support/images.js';
import { projectToPixel } from './support/reference-raycaster.js';
import { straight, tractsFrom, uniformVolume } from './support/synthetic.js';
import { buildRegionMesh } from '../../src/render/mesh-geometry.js';
import { lastSelectionThread, selectionSent } from '../../src/parse/client.js';
import { setParseWorkerForTesting, setSelectionDeviceForTesting } from '../../src/test-hooks.js';

type P = [number, number, number];
/** Three red lines along x at z = -15, 0 and 15 (y = 0), in a 64 mm block seen from the front: one above the other. */
const LINES: P[][] = [straight([-25, 0, -15], [25, 0, -15]), straight([-25, 0, 0], [25, 0, 0]), straight([-25, 0, 15], [25, 0, 15])];
const Z = [-15, 0, 15];

function viewerWithLines(): BrainVolumeViewer {
  const viewer = mountViewer({ 'hide-volume': '', 'tract-color': '#ff0000', 'tract-width': '3' });
  viewer.volume = uniformVolume(0);
  viewer.tractogram = tractsFrom(LINES);
  return viewer;
}

/** A `<bvv-roi>` child; its shape is hidden (so the lines' colours are read through nothing) unless `shown`. */
function addRoi(viewer: BrainVolumeViewer, attributes: Record<string, string>, shown = false): HTMLElement {
  const roi = document.createElement('bvv-roi');
  roi.hidden = !shown;
  for (const [name, value] of Object.entries(attributes)) roi.setAttribute(name, value);
  viewer.append(roi);
  return roi;
}

const FRONT = { widthPx: TEST_SIZE_PX, heightPx: TEST_SIZE_PX, pose: { azimuthDeg: 0, elevationDeg: 0, zoom: 1 }, background: [0, 0, 0] as [number, number, number], volume: { data: uniformVolume(0), window: { min: 0, max: 1 }, opacity: 1, light: 1, steps: 50 } };

/** The pixel where each line crosses x = 0 (seen from the front). */
function linePixels(): [number, number][] {
  return Z.map((z) => projectToPixel(FRONT, [0, 0, z])!.map(Math.floor) as [number, number]);
}

/** What each of the three lines looks like near x = 0: 'red' (drawn as it is), 'grey' (dimmed: r = g = b, dark but not black) or 'none'. */
async function lineLooks(viewer: BrainVolumeViewer, x = 0): Promise<('red' | 'grey' | 'none')[]> {
  const pixels = await viewerPixels(viewer);
  return linePixels().map(([px, py]) => {
    const around = [-1, 0, 1].map((dy) => pixelAt(pixels, TEST_SIZE_PX, px + x, py + dy));
    if (around.some(([r, g, b]) => r > 120 && g < 60 && b < 60)) return 'red';
    if (around.some(([r, g, b]) => Math.max(r, g, b) - Math.min(r, g, b) <= 4 && r >= 20 && r <= 90)) return 'grey';
    return 'none';
  });
}

/** Which of the three lines show: a red pixel near where each crosses x = 0. */
async function linesShown(viewer: BrainVolumeViewer): Promise<boolean[]> {
  return (await lineLooks(viewer)).map((look) => look === 'red');
}

function nextEvent<T>(viewer: BrainVolumeViewer, type: string): Promise<T> {
  return new Promise((resolve) => viewer.addEventListener(type, (e) => resolve((e as CustomEvent<T>).detail), { once: true }));
}

describe('regions (<bvv-roi>)', () => {
  afterEach(() => {
    setSelectionDeviceForTesting('auto');
    setParseWorkerForTesting(true);
    unmountAll();
  });

  it('a sphere around the middle line selects it alone: the others are hidden, selectedStreamlines and the selection event say so', async () => {
    const viewer = viewerWithLines();
    expect(await linesShown(viewer)).to.deep.equal([true, true, true]);
    const event = nextEvent<SelectionEventDetail>(viewer, 'selection');
    const roi = addRoi(viewer, { shape: 'sphere', center: '3 0 2', radius: '5', mode: 'include' });
    const detail = await event;
    expect([detail.selected, detail.total, detail.target]).to.deep.equal([1, 3, viewer]);
    const shown = await linesShown(viewer);
    await saveImage('roi-sphere', await viewerPixels(viewer));
    expect(shown).to.deep.equal([false, true, false]);
    expect([...viewer.selectedStreamlines()]).to.deep.equal([1]);
    // Exclude instead: the other two.
    roi.setAttribute('mode', 'exclude');
    expect(await linesShown(viewer)).to.deep.equal([true, false, true]);
    expect([...viewer.selectedStreamlines()]).to.deep.equal([0, 2]);
    // Removed: every line again.
    const back = nextEvent<SelectionEventDetail>(viewer, 'selection');
    roi.remove();
    expect((await back).selected).to.equal(3);
    expect(await linesShown(viewer)).to.deep.equal([true, true, true]);
  });

  it('Shift+wheel over a box scales its size about its centre (all edges by the zoom step), and selects again', async () => {
    const viewer = viewerWithLines();
    const roi = addRoi(viewer, { shape: 'box', center: '0 0 8', size: '10 4 20', mode: 'include' }, true) as HTMLElement & { center: string; size: string };
    await viewer.renderComplete;
    // (The box is drawn over the lines it selects: the selection is read, not the picture.)
    expect([...viewer.selectedStreamlines()]).to.deep.equal([1, 2]);
    const canvas = viewer.shadowRoot!.querySelector('canvas')!;
    const rect = viewer.getBoundingClientRect();
    const [x, y] = projectToPixel(FRONT, [0, 0, 8])!;
    const wheel = (deltaY: number) =>
      canvas.dispatchEvent(new WheelEvent('wheel', { clientX: rect.left + x, clientY: rect.top + y, deltaY, shiftKey: true, bubbles: true, composed: true, cancelable: true }));
    wheel(-100);
    expect(roi.size.split(' ').map(Number)).to.deep.equal([11, 4.4, 22]);
    expect(roi.center).to.equal('0 0 8');
    expect(viewer.zoom, 'no zoom').to.equal(1);
    // Shrunk far: the edges stop at 1 mm, and the box (z 7.5 to 8.5) no longer meets the lines it held.
    for (let i = 0; i < 40; i++) wheel(100);
    expect(roi.size.split(' ').map(Number)).to.deep.equal([1, 1, 1]);
    await viewer.renderComplete;
    expect([...viewer.selectedStreamlines()]).to.deep.equal([]);
  });

  it('a box and an endpoint sphere together (every region must be met)', async () => {
    const viewer = viewerWithLines();
    addRoi(viewer, { shape: 'box', center: '0 0 8', size: '10 4 20', mode: 'include' });
    addRoi(viewer, { shape: 'sphere', center: '25 0 15', radius: '1', mode: 'endpoint' });
    expect(await linesShown(viewer)).to.deep.equal([false, false, true]);
    expect([...viewer.selectedStreamlines()]).to.deep.equal([2]);
  });

  it('a label volume region (labels_int16, in its own affine) with labels, and a label no voxel holds refused', async () => {
    const viewer = viewerWithLines();
    // Label 2 (white matter) spans x -9..-2, y -10..8, z -6..5 mm in the fixture: the lines at z = -15 and 15 miss it.
    const roi = addRoi(viewer, { src: '/test/fixtures/colour/labels_int16.nii.gz', labels: '2', mode: 'include' });
    await nextEvent(viewer, 'load');
    expect(await linesShown(viewer)).to.deep.equal([false, true, false]);
    const refused = nextEvent<ErrorEventDetail>(viewer, 'error');
    roi.setAttribute('labels', '999');
    const detail = await refused;
    expect([detail.code, detail.attribute, detail.layer]).to.deep.equal(['empty-region', 'labels', 'regions']);
    expect([...viewer.selectedStreamlines()]).to.deep.equal([1]);
  });

  it('a label volume whose region lies away from the tracts is refused (empty-region), the selection unchanged', async () => {
    const viewer = viewerWithLines();
    addRoi(viewer, { shape: 'sphere', center: '0 0 15', radius: '4', mode: 'include' });
    await viewer.renderComplete;
    // 100 mm to the right with the volume: label 2 then spans x 90.5..98.5 mm, the lines -25..25.
    viewer.setAttribute('volume-transform', '1 0 0 100  0 1 0 0  0 0 1 0  0 0 0 1');
    const refused = nextEvent<ErrorEventDetail>(viewer, 'error');
    addRoi(viewer, { src: '/test/fixtures/colour/labels_int16.nii.gz', labels: '2', mode: 'include' }, true);
    const detail = await refused;
    expect([detail.code, detail.layer, detail.url]).to.deep.equal(['empty-region', 'regions', '/test/fixtures/colour/labels_int16.nii.gz']);
    expect(detail.message).to.contain('90.5 -10.5 -6.5 to 98.5 8.5 5.5 mm');
    await viewer.renderComplete;
    expect([...viewer.selectedStreamlines()], 'the sphere alone still selects').to.deep.equal([2]);
  });

  it('on the CPU the selection runs in the parse worker: streamlines and label volume sent once, a region moved sends the regions alone; the page gives the same answer without a worker', async () => {
    setSelectionDeviceForTesting('cpu');
    const run = async () => {
      const viewer = viewerWithLines();
      addRoi(viewer, { src: '/test/fixtures/colour/labels_int16.nii.gz', labels: '2', mode: 'include' });
      const sphere = addRoi(viewer, { shape: 'sphere', center: '0 0 0', radius: '40', mode: 'include' });
      await nextEvent(viewer, 'load');
      await viewer.renderComplete;
      const first = [...viewer.selectedStreamlines()];
      const sent = { ...selectionSent };
      // Shrunk to the middle line's neighbourhood, then moved off every line.
      sphere.setAttribute('radius', '3');
      await viewer.renderComplete;
      const second = [...viewer.selectedStreamlines()];
      sphere.setAttribute('center', '0 20 0');
      await viewer.renderComplete;
      const pixels = await viewerPixels(viewer);
      return { first, second, third: [...viewer.selectedStreamlines()], thread: lastSelectionThread, resent: { tracts: selectionSent.tracts - sent.tracts, volumes: selectionSent.volumes - sent.volumes }, pixels };
    };
    const before = { ...selectionSent };
    const inWorker = await run();
    expect(inWorker.thread).to.equal('worker');
    expect([inWorker.first, inWorker.second, inWorker.third]).to.deep.equal([[1], [1], []]);
    expect([selectionSent.tracts - before.tracts, selectionSent.volumes - before.volumes], 'the first selection sends the streamlines and the label volume').to.deep.equal([1, 1]);
    expect(inWorker.resent, 'a region changed sends neither again').to.deep.equal({ tracts: 0, volumes: 0 });
    unmountAll();
    setParseWorkerForTesting(false);
    const onPage = await run();
    expect(onPage.thread).to.equal('page');
    expect([onPage.first, onPage.second, onPage.third]).to.deep.equal([inWorker.first, inWorker.second, inWorker.third]);
    expect(difference(inWorker.pixels, onPage.pixels).maxAbs).to.equal(0);
  });

  it('refused values keep the selection: radius 0, a target naming no layer', async () => {
    const viewer = viewerWithLines();
    const roi = addRoi(viewer, { center: '0 0 15', radius: '4' });
    await viewerPixels(viewer);
    expect([...viewer.selectedStreamlines()]).to.deep.equal([2]);
    const refused = nextEvent<ErrorEventDetail>(viewer, 'error');
    roi.setAttribute('radius', '0');
    expect([(await refused).code, (await refused).attribute]).to.deep.equal(['bad-attribute', 'radius']);
    expect([...viewer.selectedStreamlines()]).to.deep.equal([2]);
    const noLayer = nextEvent<ErrorEventDetail>(viewer, 'error');
    roi.setAttribute('target', 'nowhere');
    expect([(await noLayer).code, (await noLayer).attribute]).to.deep.equal(['bad-attribute', 'target']);
    // A region for another layer leaves the root's lines alone.
    expect([...viewer.selectedStreamlines()]).to.deep.equal([0, 1, 2]);
  });

  it('target: a region applies to the <bvv-tracts> it names only', async () => {
    const viewer = mountViewer({ 'hide-volume': '' });
    viewer.volume = uniformVolume(0);
    const a = document.createElement('bvv-tracts');
    a.id = 'a';
    a.tractogram = tractsFrom(LINES);
    const b = document.createElement('bvv-tracts');
    b.tractogram = tractsFrom(LINES);
    viewer.append(a, b);
    addRoi(viewer, { center: '0 0 -15', radius: '3', target: 'a' });
    await viewerPixels(viewer);
    expect([...viewer.selectedStreamlines(a)]).to.deep.equal([0]);
    expect([...viewer.selectedStreamlines(b)]).to.deep.equal([0, 1, 2]);
  });

  it('unselected="dim" draws the unselected in dark grey for every shape (lines, wide lines, tubes, dots); they are picked then, and not when hidden', async () => {
    const viewer = viewerWithLines();
    viewer.setAttribute('unselected', 'dim');
    addRoi(viewer, { center: '3 0 2', radius: '5' });
    expect(await lineLooks(viewer)).to.deep.equal(['grey', 'red', 'grey']);
    await saveImage('roi-dim-wide', await viewerPixels(viewer));
    viewer.setAttribute('tract-width', '1');
    expect(await lineLooks(viewer), '1-pixel lines').to.deep.equal(['grey', 'red', 'grey']);
    viewer.setAttribute('tract-shape', 'tubes');
    viewer.setAttribute('tract-radius', '1.5');
    expect(await lineLooks(viewer), 'tubes').to.deep.equal(['grey', 'red', 'grey']);
    await saveImage('roi-dim-tubes', await viewerPixels(viewer));
    // Endpoint dots at x = 25: dimmed too (the tubes end there; the dots are twice their radius).
    viewer.setAttribute('tract-endpoints', '');
    const [px] = projectToPixel(FRONT, [25 + 2, 0, 0])!;
    const [cx] = projectToPixel(FRONT, [0, 0, 0])!;
    expect(await lineLooks(viewer, Math.floor(px - cx)), 'dots').to.deep.equal(['grey', 'red', 'grey']);
    // Picking: a dimmed line is drawn, so picked; hidden, it is not.
    const [lx, ly] = linePixels()[0]!;
    const rect = viewer.getBoundingClientRect();
    const picked = await viewer.pickAt(rect.left + lx + 0.5, rect.top + ly + 0.5);
    expect(picked?.layer === 'tracts' && picked.streamline, 'dimmed line picked').to.equal(0);
    viewer.setAttribute('unselected', 'hide');
    expect(await lineLooks(viewer)).to.deep.equal(['none', 'red', 'none']);
    const missed = await viewer.pickAt(rect.left + lx + 0.5, rect.top + ly + 0.5);
    expect(missed?.layer === 'tracts' ? missed.streamline : null, 'hidden line not picked').to.equal(null);
  });

  it('regions are drawn as translucent shapes in their mode\'s colour (include green, exclude red), hidden hides one', async () => {
    const viewer = viewerWithLines();
    const sphere = addRoi(viewer, { center: '-12 0 7', radius: '5', mode: 'include' }, true);
    addRoi(viewer, { shape: 'box', center: '12 0 7', size: '8 8 8', mode: 'exclude' }, true);
    const pixels = await viewerPixels(viewer);
    await saveImage('roi-shapes', pixels);
    const [sx, sy] = projectToPixel(FRONT, [-12, 0, 7])!.map(Math.floor) as [number, number];
    const [bx, by] = projectToPixel(FRONT, [12, 0, 7])!.map(Math.floor) as [number, number];
    const [sr, sg, sb] = pixelAt(pixels, TEST_SIZE_PX, sx, sy);
    const [br, bg, bb] = pixelAt(pixels, TEST_SIZE_PX, bx, by);
    expect(sg > 40 && sg > 2 * sr && sg > 2 * sb, `sphere pixel ${[sr, sg, sb]}`).to.equal(true);
    expect(br > 40 && br > 2 * bg && br > 2 * bb, `box pixel ${[br, bg, bb]}`).to.equal(true);
    (sphere as HTMLElement).hidden = true;
    const hidden = await viewerPixels(viewer);
    expect(pixelAt(hidden, TEST_SIZE_PX, sx, sy), 'hidden sphere').to.deep.equal([0, 0, 0]);
    expect(pixelAt(hidden, TEST_SIZE_PX, bx, by)[0], 'the box stays').to.equal(br);
  });

  it('a label-volume region is drawn as its voxels\' outline in its mode\'s colour, hidden hides it, and it moves (selection and outline) with volume-transform', async () => {
    const viewer = viewerWithLines();
    // Label 2 of the fixture: voxels i 1-8, j 2-20, k 2-13 at 1 mm from (-10, -12, -8): x -9.5..-1.5, z -6.5..5.5 mm.
    const roi = addRoi(viewer, { src: '/test/fixtures/colour/labels_int16.nii.gz', labels: '2', mode: 'include' }, true);
    await nextEvent(viewer, 'load');
    await viewer.renderComplete;
    const pixels = await viewerPixels(viewer);
    await saveImage('roi-labels', pixels);
    const at = (p: P, image = pixels) => pixelAt(image, TEST_SIZE_PX, ...(projectToPixel(FRONT, p)!.map(Math.floor) as [number, number]));
    const [r, g, b] = at([-6, 0, 3]);
    expect(g > 40 && g > 2 * r && g > 2 * b, `inside the label region ${[r, g, b]}`).to.equal(true);
    expect(at([6, 0, 3]), 'beside it').to.deep.equal([0, 0, 0]);
    expect(at([-6, 0, 9]), 'above it').to.deep.equal([0, 0, 0]);
    expect([...viewer.selectedStreamlines()]).to.deep.equal([1]);
    roi.hidden = true;
    expect(at([-6, 0, 3], await viewerPixels(viewer)), 'hidden').to.deep.equal([0, 0, 0]);
    roi.hidden = false;
    // 15 mm up with the volume: z 8.5..20.5 holds the top line only.
    viewer.setAttribute('volume-transform', '1 0 0 0  0 1 0 0  0 0 1 15  0 0 0 1');
    await viewer.renderComplete;
    expect([...viewer.selectedStreamlines()], 'the selection follows the region').to.deep.equal([2]);
    // The camera frames the moved volume, 15 mm up: the top line now crosses the middle of the picture,
    // and the outline, moved with it, lies on it as it lay on the middle line.
    const moved = await viewerPixels(viewer);
    await saveImage('roi-labels-moved', moved);
    expect(difference(moved, pixels).maxAbs).to.be.at.most(2);
  });

  it('a region change uploads a byte per vertex (and the region\'s mesh) and keeps the packed tracts; the bytes go with the region', async () => {
    setSelectionDeviceForTesting('cpu');
    const viewer = viewerWithLines();
    await viewerPixels(viewer);
    const before = viewer.gpuResources;
    const roi = addRoi(viewer, { center: '0 0 -15', radius: '3' });
    expect(await linesShown(viewer)).to.deep.equal([true, false, false]);
    const selecting = viewer.gpuResources;
    // Two byte buffers (the full and the simplified vertices, padding included) and, for the wide lines,
    // their R8 copies; the region's shape, a mesh of two buffers (drawn or hidden). The selection on
    // the CPU here (the GPU's inputs: test/render/selection-gpu.test.ts).
    // Straight lines simplify to their two ends.
    const selectionBytes = LINES.reduce((n, line) => n + line.length, 2) + (2 * LINES.length + 2);
    const mesh = buildRegionMesh({ kind: 'sphere', center: [0, 0, -15], radius: 3 }, [1, 1, 1]);
    const meshBytes = mesh.vertices.byteLength + mesh.indices.byteLength;
    expect(selecting.buffers - before.buffers).to.equal(4);
    expect(selecting.bytes - before.bytes - meshBytes).to.be.within(selectionBytes, 2 * selectionBytes);
    roi.setAttribute('center', '0 0 15');
    expect(await linesShown(viewer)).to.deep.equal([false, false, true]);
    expect(viewer.gpuResources.buffers).to.equal(selecting.buffers);
    roi.remove();
    expect(await linesShown(viewer)).to.deep.equal([true, true, true]);
    expect([viewer.gpuResources.buffers, viewer.gpuResources.bytes]).to.deep.equal([before.buffers, before.bytes]);
  });

  it('Shift-dragging a sphere moves it along the view plane and selects again; Shift+wheel over it changes its radius; without Shift the camera turns', async () => {
    const viewer = viewerWithLines();
    const roi = addRoi(viewer, { center: '0 0 0', radius: '4' }, true) as HTMLElement & { center: string; radius: number };
    await viewer.renderComplete;
    // (The sphere is drawn over the line it selects: the selection is read, not the picture.)
    expect([...viewer.selectedStreamlines()]).to.deep.equal([1]);
    const canvas = viewer.shadowRoot!.querySelector('canvas')!;
    const rect = viewer.getBoundingClientRect();
    const at = (p: P) => {
      const [x, y] = projectToPixel(FRONT, p)!;
      return [rect.left + x, rect.top + y] as [number, number];
    };
    const pointer = (type: string, [x, y]: [number, number], shiftKey: boolean) =>
      canvas.dispatchEvent(new PointerEvent(type, { clientX: x, clientY: y, pointerId: 5, button: 0, shiftKey, bubbles: true, composed: true, pointerType: 'mouse' }));
    // Up the screen by 15 mm at the sphere's depth (seen from the front: +z), with a sideways start off the centre.
    const start = at([1, 0, 1]);
    const end = at([1, 0, 16]);
    const selected = nextEvent<SelectionEventDetail>(viewer, 'selection');
    pointer('pointerdown', start, true);
    pointer('pointermove', [(start[0] + end[0]) / 2, (start[1] + end[1]) / 2], true);
    pointer('pointermove', end, true);
    pointer('pointerup', end, true);
    expect((await selected).selected).to.equal(1);
    const centre = roi.center.split(' ').map(Number);
    expect(centre.every((v, a) => Math.abs(v - [0, 0, 15][a]!) < 0.6), `centre ${roi.center}`).to.equal(true);
    expect(viewer.azimuth, 'the camera stays').to.equal(0);
    expect([...viewer.selectedStreamlines()]).to.deep.equal([2]);
    // The wheel over it, Shift held: a 100 px turn towards the user grows the radius by the zoom step.
    canvas.dispatchEvent(new WheelEvent('wheel', { clientX: end[0], clientY: end[1], deltaY: -100, shiftKey: true, bubbles: true, composed: true, cancelable: true }));
    expect(roi.radius).to.be.closeTo(4.4, 0.01);
    expect(viewer.zoom, 'no zoom').to.equal(1);
    // Without Shift: the drag turns the camera; the region stays.
    pointer('pointerdown', end, false);
    pointer('pointermove', [end[0] + 30, end[1]], false);
    pointer('pointerup', [end[0] + 30, end[1]], false);
    expect(viewer.azimuth).to.not.equal(0);
    expect(roi.center).to.equal(centre.join(' '));
  });

  it('the controls panel lists the regions: add a sphere at the scene centre, change its mode and radius, remove it; the count follows', async () => {
    const viewer = viewerWithLines();
    viewer.setAttribute('controls', '');
    await viewerPixels(viewer);
    const panel = () => viewer.shadowRoot!.querySelector('[part~="regions"]')!;
    const count = () => panel().querySelector('output.selected')!.textContent!.trim();
    expect(count()).to.equal('3 of 3 streamlines selected');
    const selected = nextEvent<SelectionEventDetail>(viewer, 'selection');
    panel().querySelector<HTMLButtonElement>('#bvv-add-region')!.click();
    const roi = viewer.querySelector('bvv-roi')!;
    // The scene's centre (no slices shown): the lines' block is centred on the origin; radius 8 mm reaches the middle line only.
    expect([roi.center, roi.radius, roi.mode, roi.label]).to.deep.equal(['0 0 0', 8, 'include', 'Region 1']);
    expect((await selected).selected).to.equal(1);
    await viewer.updateComplete;
    expect(count()).to.equal('1 of 3 streamlines selected');
    const mode = panel().querySelector<HTMLSelectElement>('#bvv-region-0-mode')!;
    mode.value = 'exclude';
    mode.dispatchEvent(new Event('change'));
    expect(roi.mode).to.equal('exclude');
    roi.hidden = true;
    expect(await linesShown(viewer)).to.deep.equal([true, false, true]);
    const radius = panel().querySelector<HTMLInputElement>('#bvv-region-0-radius')!;
    radius.value = '20';
    radius.dispatchEvent(new Event('input'));
    expect(roi.radius).to.equal(20);
    // 20 mm reaches all three lines (z = -15, 0, 15): all excluded.
    expect(await linesShown(viewer)).to.deep.equal([false, false, false]);
    await viewer.updateComplete;
    panel().querySelector<HTMLButtonElement>('button[aria-label="Remove Region 1"]')!.click();
    expect(viewer.querySelector('bvv-roi')).to.equal(null);
    expect(await linesShown(viewer)).to.deep.equal([true, true, true]);
    await viewer.updateComplete;
    expect(count()).to.equal('3 of 3 streamlines selected');
    expect(panel().querySelector('#bvv-export'), 'the export button').to.not.equal(null);
  });

  it('exportTracts writes the selection in each format, read back by the loaders with the same points', async () => {
    const viewer = viewerWithLines();
    addRoi(viewer, { center: '0 0 15', radius: '4', label: 'top' });
    await viewerPixels(viewer);
    expect([...viewer.selectedStreamlines()]).to.deep.equal([2]);
    for (const format of ['trx', 'tck', 'trk'] as const) {
      const blob = await viewer.exportTracts({ format });
      const back = parseTractogram(new Uint8Array(await blob.arrayBuffer()));
      expect(back.offsets.length - 1, format).to.equal(1);
      const expected = LINES[2]!.flat();
      expect(Array.from(back.points).every((v, i) => Math.abs(v - expected[i]!) < 1e-3), `${format} points`).to.equal(true);
      if (format === 'trx') expect(Object.keys((back as unknown as { groups: Record<string, Uint32Array> }).groups)).to.deep.equal(['top']);
    }
    const all = parseTractogram(new Uint8Array(await (await viewer.exportTracts({ format: 'tck', selection: false })).arrayBuffer()));
    expect(all.offsets.length - 1).to.equal(3);
  });
});
