// Tract layers (issue 12): <bvv-tracts> children, every colour mode against colours computed here
// from the tracts, wide lines and tubes measured in pixels, the raymarch stopping at a tube's
// surface, translucent bundles composed in depth order, fraction / max-tracts / threshold, colour
// bars, weights and TSF files (real fixtures and the hostile corpus), mismatches.
import { expect } from '@esm-bundle/chai';
import '../../src/brain-volume-viewer.js';
import type { BrainVolumeViewer } from '../../src/brain-volume-viewer.js';
import type { BvvTracts } from '../../src/layers/bvv-tracts.js';
import type { ErrorEventDetail, LoadEventDetail } from '../../src/events.js';
import type { Tractogram } from '../../src/loaders/types.js';
import { MAX_PEELED_LAYERS } from '../../src/limits.js';
import { setDisabledExtensionsForTesting } from '../../src/test-hooks.js';
import { animationFrames, difference, expectMatch, expectMismatch, expectNotBlank, mountViewer, pixelAt, saveImage, unmountAll, viewerPixels, TEST_SIZE_PX } from './support/images.js';
import { straight, tractsFrom, uniformVolume } from './support/synthetic.js';
import { referenceRender } from './support/reference-raycaster.js';
import { referenceSceneOf, sceneAttributes, SCENES } from './support/scenes.js';
import { boxOfPoints, referenceCamera, type Pose } from './support/reference/camera.js';
import { transform, type M4 } from './support/reference/matrix.js';
import { referenceFractionHash as fractionHash, referenceRandomColour as randomTractColour } from './support/reference/tract-hash.js';

type P = [number, number, number];
type RGB = [number, number, number];
/** support/tolerance.ts: the same engine drawing the same scene twice. */
const SAME_SCENE = 'same-scene';
const FRONT: Pose = { azimuthDeg: 0, elevationDeg: 0, zoom: 1 };
const BAD = '/test/fixtures/bad';

/** The camera the element frames tracts alone with (docs/api.md: their points' box), from the reference. */
function tractCamera(tracts: Tractogram, pose: Pose = FRONT) {
  return referenceCamera(pose, boxOfPoints(tracts.points), TEST_SIZE_PX, TEST_SIZE_PX);
}

/** Pixel (x, y from the top) of a world point. */
function pixelOf(worldToClip: M4, p: P, size = TEST_SIZE_PX): [number, number] {
  const [x, y, , w] = transform(worldToClip, ...p);
  return [Math.floor(((x / w + 1) / 2) * size), Math.floor(((1 - y / w) / 2) * size)];
}

/** Largest channel difference between `expected` and the closest pixel within `radius` of (x, y). */
function closest(pixels: Uint8ClampedArray, [x, y]: [number, number], expected: RGB, radius = 1, size = TEST_SIZE_PX): number {
  let best = Infinity;
  for (let dy = -radius; dy <= radius; dy++) {
    for (let dx = -radius; dx <= radius; dx++) {
      const rgb = pixelAt(pixels, size, x + dx, y + dy);
      best = Math.min(best, Math.max(...rgb.map((v, c) => Math.abs(v - expected[c]!))));
    }
  }
  return best;
}

/** 8-bit RGB of a CSS hex colour. */
function hexRgb(hex: string): RGB {
  return [1, 3, 5].map((i) => parseInt(hex.slice(i, i + 2), 16)) as RGB;
}

/** The paper's direction colour: |end - start| / its length, 8 bits. */
function directionColour(a: P, b: P): RGB {
  const d = [0, 1, 2].map((i) => Math.abs(b[i]! - a[i]!));
  const n = Math.hypot(...d);
  return d.map((v) => Math.round((v / n) * 255)) as RGB;
}

/** The `grey` colour map at t (its 256 texels, nearest). */
function grey(t: number): RGB {
  const v = Math.round(Math.min(1, Math.max(0, t)) * 255);
  return [v, v, v];
}

/** Appends a <bvv-tracts> child with attributes (and parsed tracts). */
function addLayer(viewer: BrainVolumeViewer, attributes: Record<string, string>, tracts?: Tractogram): BvvTracts {
  const layer = document.createElement('bvv-tracts');
  for (const [name, value] of Object.entries(attributes)) layer.setAttribute(name, value);
  if (tracts) layer.tractogram = tracts;
  viewer.append(layer);
  return layer;
}

/** The L: up the patient's left side, then across the top; and a slanted streamline below it. */
const L_VERTICAL: [P, P] = [
  [-20, 0, -20],
  [-20, 0, 20],
];
const L_ACROSS: [P, P] = [
  [-20, 0, 20],
  [20, 0, 20],
];
const SLANT: [P, P] = [
  [0, 0, -20],
  [15, 0, 5],
];
function lScene(): Tractogram {
  const l = [...straight(...L_VERTICAL, 10), ...straight(...L_ACROSS, 10).slice(1)];
  const slant = straight(...SLANT, 8);
  const tracts = tractsFrom([l, slant]);
  // Per streamline: 0.25 and 0.75. Per point: (z + 20) / 40, 0 at the bottom, 1 at the top.
  const height = new Float32Array(tracts.points.length / 3).map((_, i) => (tracts.points[3 * i + 2]! + 20) / 40);
  return {
    ...tracts,
    dataPerStreamline: { weight: { components: 1, values: new Float32Array([0.25, 0.75]) } },
    dataPerPoint: { height: { components: 1, values: height } },
  };
}

describe('tract layers', function () {
  afterEach(unmountAll);

  it('a layer still loading draws no frame (appended, or styled): the next frame is the one with its tracts', async () => {
    const viewer = mountViewer({ src: '/test/fixtures/mni152_brain_mask_2mm.nii.gz' });
    await viewer.renderComplete;
    let release!: () => void;
    const held = new Promise<void>((resolve) => (release = resolve));
    viewer.fetchBytes = async (url) => {
      await held;
      return (await fetch(url)).arrayBuffer();
    };
    const drawn: number[] = [];
    viewer.addEventListener('render', (e) => drawn.push(e.detail.tracts));
    const layer = document.createElement('bvv-tracts') as BvvTracts;
    layer.setAttribute('src', '/shared-data/tracts/tracks300.trk');
    viewer.append(layer);
    await animationFrames(3);
    layer.setAttribute('color', 'random');
    await animationFrames(3);
    expect(drawn, 'frames drawn while the layer loads').to.deep.equal([]);
    release();
    await viewer.renderComplete;
    expect(drawn).to.have.length(1);
    expect(drawn[0]).to.be.above(0);
  });

  describe('colour modes against colours computed from the tracts', function () {
    const tracts = lScene();
    const { worldToClip } = tractCamera(tracts);
    const mid = (a: P, b: P): P => [0, 1, 2].map((i) => (a[i]! + b[i]!) / 2) as P;
    const samples = { up: mid(...L_VERTICAL), across: mid(...L_ACROSS), slant: mid(...SLANT) };
    const lDirection = directionColour(L_VERTICAL[0], L_ACROSS[1]);
    const slantDirection = directionColour(...SLANT);
    const modes: { color: string; extra?: Record<string, string>; expected: Record<keyof typeof samples, RGB> }[] = [
      { color: 'direction', expected: { up: lDirection, across: lDirection, slant: slantDirection } },
      { color: 'local', expected: { up: [0, 0, 255], across: [255, 0, 0], slant: slantDirection } },
      { color: 'random', expected: { up: randomTractColour(0), across: randomTractColour(0), slant: randomTractColour(1) } },
      { color: '#e41a1c', expected: { up: hexRgb('#e41a1c'), across: hexRgb('#e41a1c'), slant: hexRgb('#e41a1c') } },
      { color: 'steelblue', expected: { up: [70, 130, 180], across: [70, 130, 180], slant: [70, 130, 180] } },
      { color: 'dps:weight', extra: { colormap: 'grey', range: '0 1' }, expected: { up: grey(0.25), across: grey(0.25), slant: grey(0.75) } },
      { color: 'dpv:height', extra: { colormap: 'grey', range: '0 1' }, expected: { up: grey(0.5), across: grey(1), slant: grey(12.5 / 40) } },
      { color: 'dps:weight', extra: { colormap: 'grey', range: '0.5 1' }, expected: { up: grey(0), across: grey(0), slant: grey(0.5) } },
    ];
    const shapes: { name: string; attributes: Record<string, string>; radius: number }[] = [
      { name: '1-pixel lines', attributes: {}, radius: 1 },
      { name: 'lines 5 px wide', attributes: { width: '5' }, radius: 0 },
      { name: 'tubes', attributes: { shape: 'tubes', radius: '1.5' }, radius: 0 },
    ];
    for (const shape of shapes) {
      it(`${shape.name}: direction, local, random, CSS colours, dps and dpv through a colour map`, async () => {
        const viewer = mountViewer({ background: '#000000' });
        const layer = addLayer(viewer, shape.attributes, tracts);
        for (const mode of modes) {
          layer.removeAttribute('range');
          for (const [name, value] of Object.entries({ color: mode.color, ...mode.extra })) layer.setAttribute(name, value);
          const pixels = await viewerPixels(viewer);
          await saveImage(`tract-colour-${mode.color.replace(/[^a-z0-9]/gi, '')}-${shape.name.replace(/\W+/g, '-')}`, pixels);
          for (const [where, p] of Object.entries(samples)) {
            const expected = mode.expected[where as keyof typeof samples];
            expect(closest(pixels, pixelOf(worldToClip, p), expected, shape.radius), `${shape.name}, ${mode.color} ${mode.extra?.range ?? ''} at ${where}: ${expected}`).to.be.at.most(3);
          }
        }
      });
    }

    it('the L shows two colours under local and one under direction', async () => {
      const viewer = mountViewer();
      const layer = addLayer(viewer, { color: 'local', width: '5' }, tracts);
      const at = (pixels: Uint8ClampedArray, p: P) => pixelAt(pixels, TEST_SIZE_PX, ...pixelOf(worldToClip, p));
      const local = await viewerPixels(viewer);
      layer.color = 'direction';
      const direction = await viewerPixels(viewer);
      expect(at(local, samples.up)).to.not.deep.equal(at(local, samples.across));
      expect(at(direction, samples.up)).to.deep.equal(at(direction, samples.across));
    });
  });

  describe('shapes in pixels', function () {
    const radiusMm = 3;
    const axis = tractsFrom([straight([0, 0, -30], [0, 0, 30], 12)]);
    /** Pixels drawn along the middle row. */
    const bandWidth = (pixels: Uint8ClampedArray) => {
      let n = 0;
      for (let x = 0; x < TEST_SIZE_PX; x++) if (Math.max(...pixelAt(pixels, TEST_SIZE_PX, x, TEST_SIZE_PX / 2)) > 20) n++;
      return n;
    };

    for (const renderer of ['webgl2', 'webgl1']) {
      it(`${renderer}: a tube is as wide as its projected diameter, a wide line as its width (within 1 px)`, async () => {
        const viewer = mountViewer({ renderer });
        const layer = addLayer(viewer, { shape: 'tubes', radius: String(radiusMm), color: '#ffffff' }, axis);
        const tube = await viewerPixels(viewer);
        await saveImage(`tract-tube-width.${renderer}`, tube);
        expect(viewer.activeRenderer).to.equal(renderer);
        // The silhouette of a cylinder of radius r at distance D: tan(asin(r / D)) from the axis.
        // The axis passes through the framed box's centre; docs/api.md: a 30° vertical field of view.
        const camera = tractCamera(axis);
        const box = boxOfPoints(axis.points)!;
        const distance = Math.hypot(...camera.eye.map((e, a) => e - (box.min[a]! + box.max[a]!) / 2));
        const focalPx = TEST_SIZE_PX / 2 / Math.tan((15 * Math.PI) / 180);
        const expectedPx = 2 * Math.tan(Math.asin(radiusMm / distance)) * focalPx;
        expect(Math.abs(bandWidth(tube) - expectedPx), `tube ${bandWidth(tube)} px, projected ${expectedPx.toFixed(2)} px`).to.be.at.most(1);
        layer.shape = 'lines';
        layer.width = 7;
        const wide = await viewerPixels(viewer);
        expect(Math.abs(bandWidth(wide) - 7), `line ${bandWidth(wide)} px`).to.be.at.most(1);
        layer.width = 1;
        expect(bandWidth(await viewerPixels(viewer))).to.equal(1);
      });

      it(`${renderer}: the raymarch stops at a tube's surface, not at its axis`, async () => {
        // A tube across a translucent block, and a line where the tube's front surface is: the
        // eye is on the +y side, so the surface is radius mm towards +y at the centre pixel.
        const radius = 6;
        const block = uniformVolume(0.8);
        const across = tractsFrom([straight([-24, 0, 0], [24, 0, 0], 8)]);
        const centre = (pixels: Uint8ClampedArray) => pixelAt(pixels, TEST_SIZE_PX, TEST_SIZE_PX / 2, TEST_SIZE_PX / 2);
        const render = async (attributes: Record<string, string>) => {
          const viewer = mountViewer({ renderer, window: '0 255', opacity: '1.5', steps: '128' });
          viewer.volume = block;
          addLayer(viewer, { color: '#ffffff', ...attributes }, across);
          const pixels = await viewerPixels(viewer);
          viewer.remove();
          return pixels;
        };
        const tube = await render({ shape: 'tubes', radius: String(radius) });
        const atSurface = await render({ offset: `0 ${radius} 0` });
        const atAxis = await render({});
        await saveImage(`tract-tube-depth.${renderer}`, tube);
        const gap = (a: RGB, b: RGB) => Math.max(...a.map((v, c) => Math.abs(v - b[c]!)));
        expect(gap(centre(tube), centre(atSurface)), `tube ${centre(tube)} vs a line at its surface ${centre(atSurface)}`).to.be.at.most(3);
        expect(gap(centre(tube), centre(atAxis)), `tube ${centre(tube)} vs a line at its axis ${centre(atAxis)}`).to.be.greaterThan(10);
      });
    }

    it('WebGL1 without ANGLE_instanced_arrays draws tubes and wide lines as 1-pixel lines', async () => {
      setDisabledExtensionsForTesting(['ANGLE_instanced_arrays']);
      try {
        const viewer = mountViewer({ renderer: 'webgl1' });
        const layer = addLayer(viewer, { color: '#ffffff' }, axis);
        const lines = await viewerPixels(viewer);
        layer.shape = 'tubes';
        layer.radius = radiusMm;
        expect(difference(await viewerPixels(viewer), lines).maxAbs, 'tubes').to.equal(0);
        layer.shape = 'lines';
        layer.width = 6;
        expect(difference(await viewerPixels(viewer), lines).maxAbs, 'wide lines').to.equal(0);
        expect(viewer.activeRenderer).to.equal('webgl1');
      } finally {
        unmountAll();
        setDisabledExtensionsForTesting([]);
      }
    });

    it('WebGL2 tubes copy the drawn vertex buffer into one texture (12 bytes a vertex) once, and free it with the layer', async () => {
      // Tracts with a per-point scalar colour draw the full tracts: the copy holds every point and its scalar.
      const tracts: Tractogram = { ...axis, dataPerPoint: { h: { components: 1, values: new Float32Array(axis.points.length / 3).map((_, i) => i) } } };
      const viewer = mountViewer({ renderer: 'webgl2' });
      const layer = addLayer(viewer, { color: 'dpv:h', colormap: 'grey' }, tracts);
      await viewerPixels(viewer);
      const lines = viewer.gpuResources;
      layer.shape = 'tubes';
      await viewerPixels(viewer);
      const tubes = viewer.gpuResources;
      // The points and the two padding vertices, as RGB32UI (12 bytes) and R32F (4 bytes) texels.
      const vertices = axis.points.length / 3 + 2;
      expect(tubes.textures - lines.textures, 'textures made for the tubes').to.equal(2);
      expect(tubes.bytes - lines.bytes, 'bytes of the copies').to.equal(vertices * (12 + 4));
      viewer.azimuth = 10;
      await viewerPixels(viewer);
      expect(viewer.gpuResources, 'another frame makes nothing new').to.deep.equal(tubes);
      layer.remove();
      await viewerPixels(viewer);
      expect(viewer.gpuResources.bytes, 'the layer and its copies freed').to.be.below(lines.bytes);
    });

    it('endpoint dots at both ends of every shown streamline, none in between', async () => {
      const viewer = mountViewer();
      const layer = addLayer(viewer, { color: '#ffffff', endpoints: '' }, axis);
      const dots = await viewerPixels(viewer);
      await saveImage('tract-endpoints', dots);
      const { worldToClip } = tractCamera(axis);
      const row = (pixels: Uint8ClampedArray, p: P) => {
        const [, y] = pixelOf(worldToClip, p);
        let n = 0;
        for (let x = 0; x < TEST_SIZE_PX; x++) if (Math.max(...pixelAt(pixels, TEST_SIZE_PX, x, Math.min(TEST_SIZE_PX - 1, Math.max(0, y)))) > 20) n++;
        return n;
      };
      expect(row(dots, [0, 0, 30]), 'a dot at the top end').to.be.at.least(3);
      expect(row(dots, [0, 0, -30]), 'a dot at the bottom end').to.be.at.least(3);
      expect(row(dots, [0, 0, 0]), 'only the line in the middle').to.equal(1);
      layer.endpoints = false;
      expect(row(await viewerPixels(viewer), [0, 0, 30])).to.be.at.most(1);
    });
  });

  describe('translucent bundles in depth order', function () {
    for (const renderer of ['webgl2', 'webgl1'] as const) {
      it(`${renderer}: a translucent bundle inside a translucent volume matches the reference compositor`, async () => {
        // The ray caster's crossing fibres in the synthetic volume, at tract-opacity 0.5: each fibre
        // fragment is composed at its depth between the volume samples in front of and behind it.
        const scene = SCENES.find((s) => s.name === 'fibres-in-translucent-volume')!;
        const viewer = mountViewer({ ...sceneAttributes(scene, renderer), 'tract-opacity': '0.5' });
        viewer.volume = scene.volume!;
        viewer.tractogram = scene.tracts!;
        const pixels = await viewerPixels(viewer);
        expect(viewer.activeRenderer).to.equal(renderer);
        const reference = referenceSceneOf(scene, renderer);
        const translucent = referenceRender({ ...reference, tracts: { ...reference.tracts!, opacity: 0.5 } });
        await saveImage(`tract-translucent-in-volume.${renderer}`, pixels);
        await saveImage(`tract-translucent-in-volume.${renderer}.reference`, translucent);
        expectMatch(pixels, translucent, 'translucent-tracts-in-volume', `${renderer}: bundle at 0.5 in the volume`);
        // The same bundle opaque, or composed over the volume instead of inside it, is another picture.
        expectMismatch(pixels, referenceRender(reference), 'translucent-tracts-in-volume', `${renderer}: the bundle drawn opaque`);
      });
    }

    /** A sheet of tubes that touch without overlapping, at depth y, along `along`. */
    const sheet = (y: number, along: 'x' | 'z'): Tractogram =>
      tractsFrom(
        [-2, -1, 0, 1, 2].map((k) => {
          const offset = k * 2.6;
          return along === 'x' ? straight([-8, y, offset], [8, y, offset], 4) : straight([offset, y, -8], [offset, y, 8], 4);
        }),
      );
    const render = async (pose: { azimuth: string }, layers: { y: number; along: 'x' | 'z'; color: string }[]) => {
      const viewer = mountViewer({ ...pose, background: '#000000' });
      // A box around every layer, so both sides are framed alike.
      addLayer(viewer, { color: '#000000', opacity: '0' }, tractsFrom([straight([-12, -12, -12], [12, 12, 12], 1)]));
      for (const layer of layers) addLayer(viewer, { shape: 'tubes', radius: '1.2', color: layer.color, opacity: '0.5' }, sheet(layer.y, layer.along));
      const pixels = await viewerPixels(viewer);
      viewer.remove();
      return pixels;
    };
    const over = (colours: RGB[], alpha: number): RGB => {
      const out = [0, 0, 0];
      let transmitted = 1;
      for (const colour of colours) {
        for (let c = 0; c < 3; c++) out[c] += transmitted * alpha * colour[c]!;
        transmitted *= 1 - alpha;
      }
      return out as RGB;
    };
    const centre = (pixels: Uint8ClampedArray) => pixelAt(pixels, TEST_SIZE_PX, TEST_SIZE_PX / 2, TEST_SIZE_PX / 2);
    const near = (a: RGB, b: RGB) => Math.max(...a.map((v, c) => Math.abs(v - b[c]!)));
    const RED: RGB = [255, 0, 0];
    const BLUE: RGB = [0, 0, 255];

    it('two crossing translucent bundles compose nearest first, seen from either side', async () => {
      const bundles = [
        { y: 5, along: 'x' as const, color: '#ff0000' },
        { y: -5, along: 'z' as const, color: '#0000ff' },
      ];
      const front = await render({ azimuth: '0' }, bundles);
      const back = await render({ azimuth: '180' }, bundles);
      await saveImage('tract-translucent-front', front);
      await saveImage('tract-translucent-back', back);
      // The eye is on the +y side at azimuth 0: red in front; at 180, blue.
      expect(near(centre(front), over([RED, BLUE], 0.5)), `front ${centre(front)}`).to.be.at.most(4);
      expect(near(centre(back), over([BLUE, RED], 0.5)), `back ${centre(back)}`).to.be.at.most(4);
    });

    it(`beyond ${MAX_PEELED_LAYERS} translucent layers on a pixel, the farther fragments are left out`, async () => {
      const colours: [string, RGB][] = [
        ['#ff0000', [255, 0, 0]],
        ['#00ff00', [0, 255, 0]],
        ['#0000ff', [0, 0, 255]],
        ['#ffffff', [255, 255, 255]],
        ['#ffff00', [255, 255, 0]],
        ['#00ffff', [0, 255, 255]],
      ];
      const layers = colours.map(([color], i) => ({ y: 9 - 3.5 * i, along: (i % 2 ? 'z' : 'x') as 'x' | 'z', color }));
      const pixels = await render({ azimuth: '0' }, layers);
      const expected = over(colours.slice(0, MAX_PEELED_LAYERS).map(([, rgb]) => rgb), 0.5);
      expect(near(centre(pixels), expected), `${centre(pixels)} vs the nearest ${MAX_PEELED_LAYERS}: ${expected.map(Math.round)}`).to.be.at.most(4);
    });
  });

  describe('how many', function () {
    const TRX = '/shared-data/tracts/synthetic_10k.trx';
    const drawn = (pixels: Uint8ClampedArray) => {
      const set = new Set<number>();
      for (let i = 0; i < pixels.length; i += 4) if (pixels[i]! + pixels[i + 1]! + pixels[i + 2]! > 30) set.add(i);
      return set;
    };

    it('fraction shows the streamlines whose hash is below it (0.1 inside 0.2); max-tracts caps the same order', async () => {
      const viewer = mountViewer({ azimuth: '30' });
      const layer = addLayer(viewer, { src: TRX, fraction: '0.1' });
      const tenth = await viewerPixels(viewer);
      const count = (f: number) => Array.from({ length: layer.summary!.drawn }, (_, s) => s).filter((s) => fractionHash(s) < f).length;
      expect(layer.summary!.shown).to.equal(count(0.1));
      layer.fraction = 0.2;
      const fifth = await viewerPixels(viewer);
      expect(layer.summary!.shown).to.equal(count(0.2));
      layer.maxTracts = 50;
      const fifty = await viewerPixels(viewer);
      expect(layer.summary!.shown).to.equal(50);
      const inFifth = drawn(fifth);
      const inTenth = drawn(tenth);
      expect(inTenth.size).to.be.greaterThan(200);
      expect(inFifth.size).to.be.greaterThan(inTenth.size);
      expect([...inTenth].filter((i) => !inFifth.has(i)), 'pixels of 0.1 missing at 0.2').to.have.length(0);
      expect([...drawn(fifty)].filter((i) => !inTenth.has(i)), 'pixels of 50 tracts missing at 0.1').to.have.length(0);
    });

    it('threshold hides the streamlines outside it, on the GPU: nothing is uploaded', async () => {
      // 21 vertical lines side by side, weights 0, 0.05 ... 1.
      const lines = Array.from({ length: 21 }, (_, i) => straight([-20 + 2 * i, 0, -20], [-20 + 2 * i, 0, 20], 4));
      const tracts: Tractogram = { ...tractsFrom(lines), dataPerStreamline: { w: { components: 1, values: new Float32Array(lines.map((_, i) => i / 20)) } } };
      const viewer = mountViewer({ background: '#000000' });
      const layer = addLayer(viewer, { color: 'dps:w', colormap: 'hot', range: '-1 1', width: '1' }, tracts);
      await viewerPixels(viewer);
      const bytes = viewer.gpuResources.bytes;
      layer.threshold = '0.3 0.6';
      const pixels = await viewerPixels(viewer);
      await saveImage('tract-threshold', pixels);
      expect(viewer.gpuResources.bytes, 'GPU bytes after moving the threshold').to.equal(bytes);
      const { worldToClip } = tractCamera(tracts);
      lines.forEach((line, i) => {
        const [x, y] = pixelOf(worldToClip, line[2]!);
        let lit = 0;
        for (let dx = -1; dx <= 1; dx++) lit = Math.max(lit, ...pixelAt(pixels, TEST_SIZE_PX, x + dx, y));
        const inside = i / 20 >= 0.3 - 1e-6 && i / 20 <= 0.6 + 1e-6;
        expect(lit > 30, `line ${i} (weight ${i / 20}) ${inside ? 'shown' : 'hidden'}`).to.equal(inside);
      });
    });
  });

  describe('colour bars', function () {
    it('a colour bar with the map, the range and the array name while a scalar mode is on; hide-colorbar hides it', async () => {
      const viewer = mountViewer();
      const layer = addLayer(viewer, { color: 'dps:weight', colormap: 'hot', range: '0 2', label: 'L' }, lScene());
      await viewer.renderComplete;
      await viewer.updateComplete;
      const bars = () => [...viewer.shadowRoot!.querySelectorAll('[part="colorbar"]')];
      expect(bars()).to.have.length(1);
      const label = bars()[0]!.getAttribute('aria-label')!;
      expect(label).to.contain('dps:weight');
      expect(label).to.contain('0');
      expect(label).to.contain('2');
      viewer.hideColorbar = true;
      await viewer.updateComplete;
      expect(bars()).to.have.length(0);
      viewer.hideColorbar = false;
      layer.color = 'direction';
      await viewer.renderComplete;
      await viewer.updateComplete;
      expect(bars()).to.have.length(0);
    });
  });

  describe('weights and TSF files', function () {
    const FORNIX = '/shared-data/tracts/fornix.tck';
    const TSF = '/test/fixtures/tsf/fornix_arc_mm.tsf';
    const WEIGHTS = '/test/fixtures/tsf/fornix_sift2_weights.txt';

    it('tsf: and weights: colour fornix.tck; the summary names the file and its range', async () => {
      const viewer = mountViewer({ azimuth: '90' });
      const layer = addLayer(viewer, { src: FORNIX });
      const direction = await viewerPixels(viewer);
      layer.color = `tsf:${TSF}`;
      const byTsf = await viewerPixels(viewer);
      expect(layer.summary!.scalar!.name).to.equal('tsf:fornix_arc_mm.tsf');
      layer.color = `weights:${WEIGHTS}`;
      const byWeights = await viewerPixels(viewer);
      expect(layer.summary!.scalar!.name).to.equal('weights:fornix_sift2_weights.txt');
      await saveImage('tract-tsf', byTsf);
      await saveImage('tract-weights', byWeights);
      expectNotBlank(byTsf, 'tsf');
      expectMismatch(byTsf, direction, SAME_SCENE, 'TSF colours');
      expectMismatch(byWeights, byTsf, SAME_SCENE, 'weights colours');
    });

    it('a weights file of another tractogram is error "mismatch": the tracts keep their direction colours', async () => {
      const viewer = mountViewer();
      const layer = addLayer(viewer, { src: '/shared-data/tracts/synthetic_10k.tck' });
      const direction = await viewerPixels(viewer);
      const errors: ErrorEventDetail[] = [];
      viewer.addEventListener('error', (e) => errors.push(e.detail));
      layer.color = `weights:${WEIGHTS}`;
      const after = await viewerPixels(viewer);
      expect(errors.map((e) => e.code)).to.deep.equal(['mismatch']);
      expect(errors[0]!.target).to.equal(layer);
      expect(difference(after, direction).maxAbs, 'nothing coloured by half a file').to.equal(0);
    });

    it('every bad TSF and weights file of the corpus fires its loader code, and the tracts stay drawn', async () => {
      const manifest: { files: { file: string; expect: Record<string, string> }[] } = await (await fetch(`${BAD}/manifest.json`)).json();
      const entries = manifest.files.filter((e) => e.expect.parseTsf || e.expect.parseStreamlineWeights);
      expect(entries.length).to.be.greaterThan(10);
      const viewer = mountViewer();
      const layer = addLayer(viewer, { src: FORNIX });
      const direction = await viewerPixels(viewer);
      for (const entry of entries) {
        const errors: ErrorEventDetail[] = [];
        const loads: LoadEventDetail[] = [];
        const onError = (e: CustomEvent<ErrorEventDetail>) => errors.push(e.detail);
        const onLoad = (e: CustomEvent<LoadEventDetail>) => loads.push(e.detail);
        viewer.addEventListener('error', onError);
        viewer.addEventListener('load', onLoad);
        const kind = entry.expect.parseTsf ? 'tsf' : 'weights';
        layer.color = `${kind}:${BAD}/${entry.file}`;
        const pixels = await viewerPixels(viewer);
        viewer.removeEventListener('error', onError);
        viewer.removeEventListener('load', onLoad);
        const code = entry.expect.parseTsf ?? entry.expect.parseStreamlineWeights;
        if (code === 'ok') {
          // A valid file, written for other tracts than these: at most a mismatch.
          expect(errors.filter((e) => e.code !== 'mismatch'), `${entry.file}: no error but mismatch`).to.have.length(0);
        } else {
          expect(errors.map((e) => e.code), entry.file).to.deep.equal([code]);
          expect(errors[0]!.target, entry.file).to.equal(layer);
          expect(difference(pixels, direction).maxAbs, `${entry.file}: the tracts keep their direction colours`).to.equal(0);
        }
        layer.color = 'direction';
        await viewer.renderComplete;
      }
    });
  });

  describe('controls', function () {
    it('a row per tract layer: its label, a visibility toggle, a swatch or the mode, opacity and fraction sliders that set the child', async () => {
      const viewer = mountViewer({ controls: '' }, 300);
      const red = addLayer(viewer, { color: '#ff0000', label: 'Red one' }, lScene());
      const scalar = addLayer(viewer, { color: 'dps:weight' }, lScene());
      await viewer.renderComplete;
      await viewer.updateComplete;
      const rows = [...viewer.shadowRoot!.querySelectorAll('[part="tract-layer"]')];
      expect(rows).to.have.length(2);
      expect(rows[0]!.textContent).to.contain('Red one');
      expect(rows[0]!.querySelector('.swatch rect')!.getAttribute('fill')).to.equal('rgb(255,0,0)');
      expect(rows[1]!.querySelector('.mode')!.textContent).to.contain('dps:weight');
      const input = (row: Element, id: string) => row.querySelector<HTMLInputElement>(`input[id$="-${id}"]`)!;
      input(rows[0]!, 'shown').click();
      expect(red.hidden).to.equal(true);
      const opacity = input(rows[1]!, 'opacity');
      opacity.value = '0.4';
      opacity.dispatchEvent(new Event('input', { bubbles: true }));
      expect(scalar.opacity).to.equal(0.4);
      const fraction = input(rows[1]!, 'fraction');
      fraction.value = '0.3';
      fraction.dispatchEvent(new Event('input', { bubbles: true }));
      expect(scalar.fraction).to.equal(0.3);
    });
  });

  describe('children', function () {
    it('the markup of docs/api.md: three layers in three formats load, each load event names its child', async () => {
      const viewer = mountViewer({ src: '/shared-data/volumes/mni152_t1_2mm_float32.nii', azimuth: '60', elevation: '10' }, 256);
      const loads: LoadEventDetail[] = [];
      viewer.addEventListener('load', (e) => loads.push(e.detail));
      const layers = [
        addLayer(viewer, { src: '/shared-data/tracts/synthetic_10k.trx', groups: 'long', fraction: '0.06', color: '#e41a1c', label: 'Long' }),
        addLayer(viewer, { src: '/shared-data/tracts/synthetic_10k.trk', fraction: '0.03', color: 'local', opacity: '0.5', shape: 'tubes', radius: '0.6' }),
        addLayer(viewer, { src: '/shared-data/tracts/synthetic_10k.trx', groups: 'short', fraction: '0.1', color: 'dps:length_mm', colormap: 'viridis', range: '40 90' }),
      ];
      const pixels = await viewerPixels(viewer);
      await saveImage('tract-layers-markup', pixels, 256, 256);
      for (const layer of layers) {
        expect(loads.some((d) => d.layer === 'tracts' && d.target === layer), `load for ${layer.src}`).to.equal(true);
        expect(layer.summary!.shown).to.be.greaterThan(0);
        expect(layer.tractogram).to.not.equal(null);
      }
      expect(layers[0]!.summary!.drawn, 'the long group').to.equal(5000);
      expect(layers[2]!.summary!.scalar).to.deep.equal({ name: 'dps:length_mm', range: [40, 90] });
    });

    it('the root takes an array of tractograms as one layer each, all styled by its tract-* attributes', async () => {
      const leftLine = straight([-20, 0, -20], [-20, 0, 20], 8);
      const rightLine = straight([20, 0, -20], [20, 0, 20], 8);
      const viewer = mountViewer({ background: '#000000', 'tract-color': '#00ff00' });
      const loads: LoadEventDetail[] = [];
      viewer.addEventListener('load', (e) => loads.push(e.detail));
      viewer.tractogram = [tractsFrom([leftLine]), tractsFrom([rightLine])];
      const pixels = await viewerPixels(viewer);
      await saveImage('tract-root-array', pixels);
      expect(loads.filter((d) => d.layer === 'tracts'), 'a load event per layer').to.have.length(2);
      // The camera frames the tracts of both layers.
      const { worldToClip } = tractCamera(tractsFrom([leftLine, rightLine]));
      for (const [name, line] of [['left', leftLine], ['right', rightLine]] as const) {
        expect(closest(pixels, pixelOf(worldToClip, line[4]!), [0, 255, 0]), `${name} layer in tract-color`).to.be.at.most(3);
      }
      viewer.tractColor = '#ff0000';
      const red = await viewerPixels(viewer);
      for (const line of [leftLine, rightLine]) expect(closest(red, pixelOf(worldToClip, line[4]!), [255, 0, 0])).to.be.at.most(3);
      viewer.tractogram = null;
      const cleared = await viewerPixels(viewer);
      expect(cleared.every((v, i) => (i % 4 === 3 ? v === 255 : v === 0)), 'only the background after tractogram = null').to.equal(true);
    });

    it('adding, editing, hiding and removing a child updates the picture; reordering keeps it', async () => {
      const tracts = lScene();
      const viewer = mountViewer();
      const first = addLayer(viewer, { color: '#ff0000', width: '3' }, tracts);
      const one = await viewerPixels(viewer);
      // Offset towards the eye too: no pixel has two layers at one depth (where draw order would decide).
      const second = addLayer(viewer, { color: '#00ff00', width: '3', offset: '4 3 4' }, tracts);
      const two = await viewerPixels(viewer);
      expectMismatch(two, one, SAME_SCENE, 'a second layer');
      viewer.insertBefore(second, first);
      expect(difference(await viewerPixels(viewer), two).maxAbs, 'reordered opaque layers').to.equal(0);
      second.color = '#0000ff';
      const recoloured = await viewerPixels(viewer);
      expectMismatch(recoloured, two, SAME_SCENE, 'recoloured');
      const blue = (pixels: Uint8ClampedArray) => {
        let n = 0;
        for (let i = 0; i < pixels.length; i += 4) if (pixels[i + 2]! > 200 && pixels[i]! < 50) n++;
        return n;
      };
      expect(blue(recoloured)).to.be.greaterThan(50);
      // A hidden layer still frames the scene (the camera does not jump), but draws nothing.
      second.hidden = true;
      const hidden = await viewerPixels(viewer);
      expect(blue(hidden), 'hidden').to.equal(0);
      expectNotBlank(hidden, 'the first layer stays');
      second.hidden = false;
      expect(difference(await viewerPixels(viewer), recoloured).maxAbs, 'shown again').to.equal(0);
      second.remove();
      expect(difference(await viewerPixels(viewer), one).maxAbs, 'removed').to.equal(0);
      expect(viewer.gpuResources.buffers, 'the removed layer freed its buffers').to.be.greaterThan(0);
      first.remove();
      await viewer.renderComplete;
      expect(viewer.gpuResources.buffers).to.equal(0);
    });
  });
});
