// An OME-Zarr image as the viewer's `src` (issue 16): the MNI T1 written by ome-zarr-py (NGFF 0.4 on
// Zarr v2, 0.5 on Zarr v3; scripts/ome-zarr-fixtures.mjs, from the shared MNI NIfTI) draws what the
// NIfTI draws on both paths; the coarsest level is on show before the finest that fits; a budget
// (`max-volume-mb`) or a small mosaic picks a coarser level; `frame` reads that `t` of a 5D image;
// a new `src` aborts a running read (its chunk requests stop); bad images give a coded `error` and
// keep what was on show. Waits on events and renderComplete, never on time.
import { expect } from '@esm-bundle/chai';
import '../../src/brain-volume-viewer.js';
import type { BrainVolumeViewer } from '../../src/brain-volume-viewer.js';
import type { AbortEventDetail, ErrorEventDetail, ProgressEventDetail } from '../../src/events.js';
import type { Volume } from '../../src/loaders/types.js';
import { expectMatch, expectMismatch, expectNotBlank, expectSameAsGpu, mountViewer, saveImage, unmountAll, viewerPixels, TEST_SIZE_PX } from './support/images.js';
import { nextEvent } from './support/events.js';
import { referenceRender } from './support/reference-raycaster.js';
import { parseVolume } from '../../src/loaders/index.js';
import { syntheticVolume, uniformVolume } from './support/synthetic.js';

const MNI_NIFTI = '/shared-data/volumes/mni_icbm152_t1_tal_nlin_sym_09a_converted.nii.gz';
const ZARR = '/range/ome-zarr';
const BAD = '/range/ome-zarr-bad';
/** support/tolerance.ts: the same voxels and affine from an OME-Zarr image and from the NIfTI. */
const ZARR_VS_NIFTI = 'ome-zarr-vs-nifti';
/** support/tolerance.ts: a frame of the 5D image against the reference ray caster. */
const ZARR_FRAME = 'ome-zarr-5d-frame';
/** support/tolerance.ts: a detail region of level 0 against the NIfTI (the same voxels, the ray's samples placed from the region's cube). */
const DETAIL_VS_NIFTI = 'ome-zarr-detail-vs-nifti';
const SAME_SCENE = 'same-scene';
const VIEW = { opacity: '3', steps: '64', azimuth: '30', elevation: '20' };
/** MNI levels (ome-zarr-py's 2x2x2 means): 1, 2 and 4 mm. */
const MNI_DIMS = [
  [197, 233, 189],
  [99, 117, 95],
  [50, 59, 48],
];

/** Every event of these types on `viewer`, in order, with the dims of the volume on show at that moment. */
function recordEvents(viewer: BrainVolumeViewer, types: string[]): { type: string; detail: unknown; dims: number[] | null }[] {
  const log: { type: string; detail: unknown; dims: number[] | null }[] = [];
  for (const type of types) {
    viewer.addEventListener(type, (event) => log.push({ type, detail: (event as CustomEvent).detail, dims: viewer.volume ? [...viewer.volume.dims] : null }));
  }
  return log;
}

function header(viewer: BrainVolumeViewer): Record<string, unknown> {
  return (viewer.volume?.header ?? {}) as Record<string, unknown>;
}

/** Chunk requests (not metadata) of a level of an image, from the page's resource timing. */
function chunkRequests(image: string, level: string): number {
  const pattern = new RegExp(`${image.replace(/\./g, '\\.')}/${level}/\\d`);
  return performance.getEntriesByType('resource').filter((e) => pattern.test(e.name)).length;
}

describe('OME-Zarr as src', function () {
  this.timeout(120000);
  afterEach(unmountAll);

  it('a URL ending in .zarr loads as OME-Zarr; the NIfTI picture, v0.4 and v0.5, on WebGL2 and WebGL1', async () => {
    for (const renderer of ['webgl2', 'webgl1'] as const) {
      const nifti = mountViewer({ ...VIEW, renderer, src: MNI_NIFTI });
      await nextEvent(nifti, 'load');
      const want = await viewerPixels(nifti);
      expectNotBlank(want, `NIfTI ${renderer}`);
      await saveImage(`ome-zarr-nifti-${renderer}`, want);
      for (const name of ['mni_v04.ome.zarr', 'mni_v05.ome.zarr']) {
        const viewer = mountViewer({ ...VIEW, renderer, src: `${ZARR}/${name}/` });
        const loaded = nextEvent(viewer, 'load');
        const detail = await Promise.race([loaded, nextEvent<ErrorEventDetail>(viewer, 'error').then((e) => Promise.reject(new Error(e.message)))]);
        expect(detail).to.deep.equal({ layer: 'volume', url: `${ZARR}/${name}/` });
        expect(viewer.volume?.dims, `${name} ${renderer}: the finest level`).to.deep.equal(MNI_DIMS[0]);
        expect(header(viewer).format).to.equal('ome-zarr');
        const gpu = await viewerPixels(viewer);
        await saveImage(`ome-zarr-${name}-${renderer}`, gpu);
        expectSameAsGpu(gpu, want, ZARR_VS_NIFTI, `${name} ${renderer} vs the NIfTI`);
        if (renderer === 'webgl1') expect(viewer.mosaicLayout?.downsample).to.deep.equal([1, 1, 1]);
        viewer.remove();
      }
      nifti.remove();
    }
  });

  it('shows the coarsest level first, then the finest; progress counts the chunks of both; renderComplete waits for the last', async () => {
    const viewer = mountViewer(VIEW);
    const log = recordEvents(viewer, ['progress', 'load', 'error', 'render']);
    viewer.src = `${ZARR}/mni_v04.ome.zarr`;
    await viewer.renderComplete;
    const progress = log.filter((e) => e.type === 'progress');
    const details = progress.map((e) => e.detail as ProgressEventDetail);
    // Level 2 is one 64^3 chunk, level 0 is 4 x 4 x 3.
    expect(details.every((d) => d.unit === 'chunks' && d.total === 1 + 48 && d.layer === 'volume')).to.equal(true);
    expect(details.map((d) => d.loaded)).to.deep.equal(Array.from({ length: 49 }, (_, i) => i + 1));
    // Nothing on show while the coarse chunk came; the coarse level on show while the fine chunks came.
    expect(progress[0]!.dims).to.equal(null);
    expect(progress.slice(1).every((e) => JSON.stringify(e.dims) === JSON.stringify(MNI_DIMS[2]))).to.equal(true);
    expect(log.filter((e) => e.type === 'load').map((e) => e.dims)).to.deep.equal([MNI_DIMS[0]]);
    expect(log.some((e) => e.type === 'error')).to.equal(false);
    // renderComplete resolved after the final level was drawn: the last frame drew it.
    const renders = log.filter((e) => e.type === 'render');
    expect(renders.length).to.be.greaterThan(0);
    expect(renders[renders.length - 1]!.dims).to.deep.equal(MNI_DIMS[0]);
    expect(header(viewer).levelIndex).to.equal(0);
  });

  it('max-volume-mb picks a coarser level (and a bad value is refused); a small mosaic picks the level it holds unfiltered', async () => {
    // 2 MiB: level 1 (99 x 117 x 95 bytes = 1.05 MiB) fits, level 0 (8.3 MiB) does not.
    const viewer = mountViewer({ ...VIEW, 'max-volume-mb': '2' });
    const log = recordEvents(viewer, ['load']);
    viewer.src = `${ZARR}/mni_v05.ome.zarr`;
    await viewer.renderComplete;
    expect(viewer.volume?.dims).to.deep.equal(MNI_DIMS[1]);
    expect(log.length).to.equal(1);
    expectNotBlank(await viewerPixels(viewer), 'level 1');
    // A negative budget is refused; the one before stays (a reload still picks level 1).
    const refused = nextEvent<ErrorEventDetail>(viewer, 'error');
    viewer.setAttribute('max-volume-mb', '-1');
    expect(await refused).to.deep.include({ code: 'bad-attribute', attribute: 'max-volume-mb' });
    viewer.src = `${ZARR}/mni_v05.ome.zarr`;
    await viewer.renderComplete;
    expect(viewer.volume?.dims).to.deep.equal(MNI_DIMS[1]);
    // 0.1 MiB: not even level 2 (141,600 bytes) fits: too-large, and level 1 stays on show.
    const tooLarge = nextEvent<ErrorEventDetail>(viewer, 'error');
    viewer.maxVolumeMb = 0.1;
    viewer.src = `${ZARR}/mni_v05.ome.zarr`;
    expect((await tooLarge).code).to.equal('too-large');
    await viewer.renderComplete;
    expect(viewer.volume?.dims).to.deep.equal(MNI_DIMS[1]);

    // WebGL1 with 1024² mosaics: level 0 needs 340 tiles of 197 x 233 (20 fit), level 1 95 of 99 x 117 (80 fit), level 2 fits.
    const small = mountViewer({ ...VIEW, renderer: 'webgl1', 'max-mosaic-size': '1024', src: `${ZARR}/mni_v04.ome.zarr` });
    await nextEvent(small, 'load');
    await small.renderComplete;
    expect(small.volume?.dims).to.deep.equal(MNI_DIMS[2]);
    expect(small.mosaicLayout?.downsample).to.deep.equal([1, 1, 1]);
  });

  it('zoomed in on an image too large to show whole: a box of the finer level around the view, read when the view settles; zoomed out, the whole level again', async () => {
    // 6 MiB: level 1 fits whole, level 0 (8.3 MiB) does not; zoomed in 4x, level 0 around the view does.
    // Opaque: the picture is the head's surface; one window for all (each volume's own robust window would differ).
    const view = { ...VIEW, opacity: '20', steps: '1000', azimuth: '0', elevation: '0', window: '40 220' };
    const image = 'mni_v04.ome.zarr';
    const viewer = mountViewer({ ...view, 'max-volume-mb': '6', src: `${ZARR}/${image}` });
    await nextEvent(viewer, 'load');
    const whole = await viewerPixels(viewer);
    expect(viewer.detailRegion, 'zoom 1: level 1 shows everything').to.equal(null);
    const level1 = viewer.volume!;
    expect(level1.dims).to.deep.equal(MNI_DIMS[1]);
    const log = recordEvents(viewer, ['load']);
    performance.setResourceTimingBufferSize(100000);
    performance.clearResourceTimings();
    viewer.zoom = 4;
    // renderComplete waits for the region's read, started by the settled frame.
    const zoomed = await viewerPixels(viewer);
    await saveImage('ome-zarr-detail-zoom', zoomed);
    const region = viewer.detailRegion!;
    expect(region, 'a detail region').to.not.equal(null);
    expect(region.level).to.equal(0);
    const size = [0, 1, 2].map((a) => region.box.max[a]! - region.box.min[a]!);
    expect(size[0]! * size[1]! * size[2]!, 'the region within the budget').to.be.at.most(6 * 2 ** 20);
    expect(size.some((n, a) => n < MNI_DIMS[0]![a]!), 'a part of level 0').to.equal(true);
    expect(log.map((e) => (e.detail as { part?: string }).part), 'one load: the region').to.deep.equal(['region']);
    // The volume stays level 1 (its window, placement and picking); only the GPU draws the region.
    expect(viewer.volume).to.equal(level1);
    const regionChunks = chunkRequests(image, 's0');
    expect(regionChunks).to.be.greaterThan(0);
    // The picture: level 0's voxels (the NIfTI's) zoomed in, not level 1's. The reference is the NIfTI
    // grown by one empty voxel along each axis, so that its box is level 1's (2 x 99 = 197 + 1 mm ...)
    // and the camera frames both alike.
    const file = parseVolume(new Uint8Array(await (await fetch(MNI_NIFTI)).arrayBuffer()));
    const [nx, ny, nz] = MNI_DIMS[0]!;
    const grown = new Uint8Array((nx + 1) * (ny + 1) * (nz + 1));
    for (let k = 0; k < nz; k++) for (let j = 0; j < ny; j++) grown.set(file.data.subarray(nx * (j + ny * k), nx * (j + ny * k) + nx) as Uint8Array, (nx + 1) * (j + (ny + 1) * k));
    const reference = mountViewer({ ...view, zoom: '4' });
    reference.volume = { ...file, dims: [nx + 1, ny + 1, nz + 1], data: grown };
    const fine = await viewerPixels(reference);
    await saveImage('ome-zarr-detail-nifti-zoom', fine);
    const coarse = mountViewer({ ...view, zoom: '4' });
    coarse.volume = level1;
    const coarsePixels = await viewerPixels(coarse);
    await saveImage('ome-zarr-detail-level1-zoom', coarsePixels);
    expectMatch(zoomed, fine, DETAIL_VS_NIFTI, 'detail region vs NIfTI');
    expectMismatch(zoomed, coarsePixels, DETAIL_VS_NIFTI, 'detail region vs level 1');
    // Zoomed out: level 1 again, at once (nothing read), the picture of before.
    viewer.zoom = 1;
    const back = await viewerPixels(viewer);
    expect(viewer.detailRegion).to.equal(null);
    expectSameAsGpu(back, whole, SAME_SCENE, 'zoomed out');
    // Zoomed in again: the same region, its chunks from the cache (no request).
    viewer.zoom = 4;
    expectSameAsGpu(await viewerPixels(viewer), zoomed, SAME_SCENE, 'zoomed in again');
    expect(viewer.detailRegion).to.deep.equal(region);
    expect(chunkRequests(image, 's0'), 'chunks from the cache').to.equal(regionChunks);
    // An overlay child: no region under it (overlays are resampled into the volume's own grid).
    const overlay = document.createElement('bvv-volume');
    overlay.volume = level1;
    viewer.append(overlay);
    await viewerPixels(viewer);
    expect(viewer.detailRegion, 'with an overlay').to.equal(null);
  });

  it('a 5D image: frame selects t (channel 0), each frame as the reference draws it; frame past the last is refused', async () => {
    // tczyx_v04: 3 x 2 x 20 x 24 x 16 uint16, value 1000 t + 100 c + (x + 2y + 3z) % 97, 2 mm, origin (-16, -24, -20) mm.
    const volumeOf = (t: number, c = 0): Volume => {
      const data = new Uint16Array(16 * 24 * 20);
      for (let z = 0; z < 20; z++) for (let y = 0; y < 24; y++) for (let x = 0; x < 16; x++) data[(z * 24 + y) * 16 + x] = 1000 * t + 100 * c + ((x + 2 * y + 3 * z) % 97);
      return { dims: [16, 24, 20], voxelSize: [2, 2, 2], datatype: 'uint16', data, slope: 1, inter: 0, affine: [2, 0, 0, -16, 0, 2, 0, -24, 0, 0, 2, -20, 0, 0, 0, 1], header: {} };
    };
    // One window for every frame, so that frames (and channels) draw apart.
    const reference = (t: number, c = 0) =>
      referenceRender({
        widthPx: TEST_SIZE_PX,
        heightPx: TEST_SIZE_PX,
        pose: { azimuthDeg: 30, elevationDeg: 20, zoom: 1 },
        background: [0, 0, 0],
        volume: { data: volumeOf(t, c), window: { min: 0, max: 2300 }, opacity: 3, light: 1, steps: 64 },
      });
    const viewer = mountViewer({ ...VIEW, frame: '2', window: '0 2300' });
    viewer.src = `${ZARR}/tczyx_v04.ome.zarr`;
    await nextEvent(viewer, 'load');
    expect(viewer.frames).to.equal(3);
    expect(viewer.volume?.dims).to.deep.equal([16, 24, 20]);
    expect(viewer.volume?.data[(19 * 24 + 23) * 16 + 15]).to.equal(2000 + ((15 + 46 + 57) % 97));
    let gpu = await viewerPixels(viewer);
    await saveImage('ome-zarr-5d-frame2', gpu);
    expectMatch(gpu, reference(2), ZARR_FRAME, 'frame 2');
    expectMismatch(gpu, reference(1), ZARR_FRAME, 'frame 2 vs frame 1');
    expectMismatch(gpu, reference(2, 1), ZARR_FRAME, 'frame 2 vs its channel 1');
    // Another frame: read from the same level, with the volume's events.
    const log = recordEvents(viewer, ['progress', 'load']);
    viewer.frame = 1;
    await viewer.renderComplete;
    expect(log.filter((e) => e.type === 'load').length).to.equal(1);
    expect((log[0]!.detail as ProgressEventDetail).unit).to.equal('chunks');
    expect(viewer.volume?.data[0]).to.equal(1000);
    gpu = await viewerPixels(viewer);
    await saveImage('ome-zarr-5d-frame1', gpu);
    expectMatch(gpu, reference(1), ZARR_FRAME, 'frame 1');
    expectMismatch(gpu, reference(2), ZARR_FRAME, 'frame 1 vs frame 2');
    // Past the last frame: refused, frame 1 stays.
    const refused = nextEvent<ErrorEventDetail>(viewer, 'error');
    viewer.frame = 3;
    expect(await refused).to.deep.include({ code: 'bad-attribute', attribute: 'frame' });
    expectSameAsGpu(await viewerPixels(viewer), gpu, SAME_SCENE, 'frame 1 kept');
    expect(viewer.volume?.data[0]).to.equal(1000);
  });

  it('an OME-Zarr overlay (<bvv-volume src=".zarr">): the picture of the same frame given as a volume; frame reads another t; frames is the image\'s', async () => {
    // tczyx_v04 (above) over a uniform block, through `hot` from 0 to 2300: frames 1 and 2 colour apart.
    const volumeOf = (t: number): Volume => {
      const data = new Uint16Array(16 * 24 * 20);
      for (let z = 0; z < 20; z++) for (let y = 0; y < 24; y++) for (let x = 0; x < 16; x++) data[(z * 24 + y) * 16 + x] = 1000 * t + ((x + 2 * y + 3 * z) % 97);
      return { dims: [16, 24, 20], voxelSize: [2, 2, 2], datatype: 'uint16', data, slope: 1, inter: 0, affine: [2, 0, 0, -16, 0, 2, 0, -24, 0, 0, 2, -20, 0, 0, 0, 1], header: {} };
    };
    const overlaid = async (source: string | Volume, frame: number) => {
      const viewer = mountViewer({ ...VIEW, window: '0 1', opacity: '1.5' });
      viewer.volume = uniformVolume(0.5, [16, 16, 16], [3, 3, 3]);
      const child = document.createElement('bvv-volume');
      for (const [name, value] of Object.entries({ colormap: 'hot', range: '0 2300', opacity: '0.8', frame: String(frame) })) child.setAttribute(name, value);
      if (typeof source === 'string') child.setAttribute('src', source);
      else child.volume = source;
      const loaded = new Promise<void>((resolve) => viewer.addEventListener('load', (e) => (e as CustomEvent).detail.target === child && resolve()));
      viewer.append(child);
      await loaded;
      return { viewer, child, pixels: await viewerPixels(viewer) };
    };
    const fromZarr = await overlaid(`${ZARR}/tczyx_v04.ome.zarr`, 2);
    await saveImage('ome-zarr-overlay-frame2', fromZarr.pixels);
    expect(fromZarr.child.frames).to.equal(3);
    expect(fromZarr.child.volume?.dims).to.deep.equal([16, 24, 20]);
    const asVolume = await overlaid(volumeOf(2), 0);
    expectSameAsGpu(fromZarr.pixels, asVolume.pixels, SAME_SCENE, 'frame 2 from the image and as a volume');
    // Another frame: one read of that t, with the overlay's load event.
    const log = recordEvents(fromZarr.viewer, ['load']);
    fromZarr.child.setAttribute('frame', '1');
    await fromZarr.viewer.renderComplete;
    expect(log.filter((e) => (e.detail as { target?: Element }).target === fromZarr.child).length).to.equal(1);
    expect(fromZarr.child.volume?.data[0]).to.equal(1000);
    const frame1 = await viewerPixels(fromZarr.viewer);
    await saveImage('ome-zarr-overlay-frame1', frame1);
    expectSameAsGpu(frame1, (await overlaid(volumeOf(1), 0)).pixels, SAME_SCENE, 'frame 1 from the image and as a volume');
    expectMismatch(frame1, fromZarr.pixels, ZARR_FRAME, 'frame 1 vs frame 2');
    // Past the last frame: refused, frame 1 stays.
    const refused = nextEvent<ErrorEventDetail>(fromZarr.viewer, 'error');
    fromZarr.child.setAttribute('frame', '3');
    expect(await refused).to.deep.include({ code: 'bad-attribute', attribute: 'frame' });
    expectSameAsGpu(await viewerPixels(fromZarr.viewer), frame1, SAME_SCENE, 'frame 1 kept');
  });

  it('a new src during a read aborts it: abort fires, its chunk requests stop, the new volume is shown', async () => {
    // Resource timing of this test alone (the earlier tests read the same image).
    performance.clearResourceTimings();
    performance.setResourceTimingBufferSize(1000);
    const viewer = mountViewer(VIEW);
    const image = 'mni_v04.ome.zarr';
    const url = `${ZARR}/${image}`;
    const log = recordEvents(viewer, ['progress', 'abort', 'load', 'error']);
    // The second chunk is the fine level's first: replace the load there.
    const intoFine = nextEvent<ProgressEventDetail>(viewer, 'progress', (d) => d.loaded >= 2);
    viewer.src = url;
    await intoFine;
    const aborted = nextEvent<AbortEventDetail>(viewer, 'abort');
    viewer.src = MNI_NIFTI;
    expect(await aborted).to.deep.equal({ layer: 'volume', url });
    await viewer.renderComplete;
    expect(header(viewer).format).to.not.equal('ome-zarr');
    expect(viewer.volume?.dims).to.deep.equal(MNI_DIMS[0]);
    const afterAbort = log.slice(log.findIndex((e) => e.type === 'abort') + 1);
    expect(afterAbort.some((e) => e.type === 'progress' && (e.detail as ProgressEventDetail).unit === 'chunks'), 'no chunk progress after abort').to.equal(false);
    expect(log.filter((e) => e.type === 'load').map((e) => (e.detail as { url: string }).url)).to.deep.equal([MNI_NIFTI]);
    expect(log.some((e) => e.type === 'error')).to.equal(false);
    // At most the requests in flight when it was aborted (6 at a time), not the level's 48.
    const fine = chunkRequests(image, 's0');
    expect(fine, 'level-0 chunk requests').to.be.lessThan(48);
  });

  it('bad images: a coded error, and the volume on show stays (also when the fine level fails after the coarse one)', async () => {
    const viewer = mountViewer({ ...VIEW, window: '0 255' });
    const previous = syntheticVolume('uint8');
    viewer.volume = previous;
    const before = await viewerPixels(viewer);
    expectNotBlank(before, 'the synthetic volume');
    const cases: [string, string][] = [
      [`${BAD}/not-ome.zarr`, 'bad-magic'],
      [`${ZARR}/nothing-here.zarr`, 'bad-magic'],
      [`${BAD}/missing-level.zarr`, 'corrupt'],
      [`${BAD}/absurd.zarr`, 'too-large'],
    ];
    for (const [url, code] of cases) {
      const failed = nextEvent<ErrorEventDetail>(viewer, 'error');
      viewer.src = url;
      const detail = await failed;
      expect([detail.layer, detail.url, detail.code], url).to.deep.equal(['volume', url, code]);
      expect(viewer.volume, `${url}: the volume on show stays`).to.equal(previous);
      expectSameAsGpu(await viewerPixels(viewer), before, SAME_SCENE, `${url}: the picture stays`);
    }
    // The coarse level (8^3, a ball) reads and is shown; the fine level's chunk is cut: corrupt, the coarse level stays.
    const log = recordEvents(viewer, ['load', 'error']);
    viewer.src = `${BAD}/fine-cut.zarr`;
    await viewer.renderComplete;
    expect(log.map((e) => [e.type, (e.detail as ErrorEventDetail).code])).to.deep.equal([['error', 'corrupt']]);
    expect(viewer.volume?.dims).to.deep.equal([8, 8, 8]);
    const coarse = await viewerPixels(viewer);
    await saveImage('ome-zarr-fine-cut-coarse-kept', coarse);
    expectNotBlank(coarse, 'the coarse level');
  });
});
