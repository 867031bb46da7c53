// Surfaces and the network against the CPU reference's rasteriser (reference/raster.ts, meshes.ts):
// an opaque surface stops the raymarch exactly like a fibre, a translucent one lets the fibres inside
// show through (depth peeling), network spheres and tubes sit where their coordinates say in their
// documented sizes and colours, and the real-data scenes (the MNI T1 with the fsaverage pial
// surfaces coloured by curvature and the synthetic network) are compared with a model, not only with
// their goldens.
import { expect } from '@esm-bundle/chai';
import type { Network, Surface } from '../../src/loaders/types.js';
import type { BrainVolumeViewer } from '../../src/brain-volume-viewer.js';
import '../../src/brain-volume-viewer.js';
import { difference, expectMatch, expectMismatch, mountViewer, saveImage, unmountAll, viewerPixels, TEST_SIZE_PX } from './support/images.js';
import { projectToPixel, referenceRender, type ReferenceScene, type ReferenceVolume } from './support/reference-raycaster.js';
import { expectDefectsCaught } from './support/defects.js';
import { straight, syntheticVolume, tractsFrom } from './support/synthetic.js';

type P = [number, number, number];
type Renderer = 'webgl2' | 'webgl1';

/** A planar quad as a two-triangle FreeSurfer-like surface. */
function quad(corners: P[]): Surface {
  return {
    positions: new Float32Array(corners.flat()),
    indices: new Uint32Array([0, 1, 2, 0, 2, 3]),
    header: { createStamp: 'test quad', volumeInfo: null },
  };
}

/** A coronal plane (constant y) through the synthetic volume, slightly tilted so no edge sits on a pixel boundary. */
const PLANE: P[] = [
  [-30.3, 4, -25.7],
  [31.1, 6, -25.7],
  [31.1, 6, 26.2],
  [-30.3, 4, 26.2],
];
const FIBRE = tractsFrom([straight([-12.4, -10, -20.6], [14.2, -10, 21.3])]);
const FIBRE_REF = { data: FIBRE, minLengthMm: 0, offsetMm: [0, 0, 0] as P };

function scene(extra: Partial<ReferenceScene>, size = TEST_SIZE_PX): ReferenceScene {
  return { widthPx: size, heightPx: size, pose: { azimuthDeg: 0, elevationDeg: 0, zoom: 1 }, background: [0, 0, 0], ...extra };
}

const volume = syntheticVolume('uint8');
const WINDOW = { min: 0, max: 255 };
function volumeState(renderer: Renderer): ReferenceVolume {
  return { data: volume, window: WINDOW, opacity: 2, light: 1, steps: 64, ...(renderer === 'webgl1' ? { mosaic: { factors: [1, 1, 1] as P } } : {}) };
}
const surfaces = (opacity: number, ...planes: P[][]) => ({ layers: planes.map((p) => ({ data: quad(p) })), settings: { opacity } });

/**
 * Compares a GPU picture with its reference, saves both, and runs every defect on the scene (on the
 * WebGL2 picture; a WebGL1 one is held to the same tolerance, and the tile bleed, WebGL1's own
 * defect, is tried on raycast.test.ts's scenes).
 */
async function expectModel(gpu: Uint8ClampedArray, reference: ReferenceScene, key: string, label: string): Promise<void> {
  const expected = referenceRender(reference);
  await saveImage(`${label}.gpu`, gpu, reference.widthPx, reference.heightPx);
  await saveImage(`${label}.reference`, expected, reference.widthPx, reference.heightPx);
  const d = expectMatch(gpu, expected, key, label);
  console.log(`${label}: mean ${d.meanAbs.toFixed(3)} max ${d.maxAbs} outliers ${d.outliers} of ${d.pixels}`);
  if (!reference.volume?.mosaic) await expectDefectsCaught(gpu, reference, expected, key, label);
}

const NETWORK: Network = {
  nodes: [
    { name: 'left <b>node</b>', position: [-30, 0, 10], group: 'L' },
    { name: 'right', position: [30, 0, -10], group: 'R' },
    { name: 'top', position: [0, 10, 35], group: 'L' },
  ],
  edges: [
    { source: 0, target: 1, weight: 10 },
    { source: 1, target: 2, weight: 1 },
  ],
};

/** Loads the real-data scene's layers by URL and returns the viewer once drawn. */
async function dataViewer(attributes: Record<string, string>): Promise<{ viewer: BrainVolumeViewer; pixels: Uint8ClampedArray }> {
  const viewer = mountViewer(attributes);
  const pixels = await viewerPixels(viewer);
  return { viewer, pixels };
}

describe('surfaces and networks', function () {
  afterEach(unmountAll);

  for (const renderer of ['webgl2', 'webgl1'] as const) {
    it(`an opaque surface stops the raymarch exactly where it is (${renderer})`, async () => {
      const viewer = mountViewer({ renderer, window: '0 255', opacity: '2', steps: '64' });
      viewer.volume = volume;
      viewer.surfaceData = [quad(PLANE)];
      const gpu = await viewerPixels(viewer);
      const reference = scene({ volume: volumeState(renderer), surfaces: surfaces(1, PLANE) });
      await expectModel(gpu, reference, 'opaque-surface', `opaque-surface.${renderer}`);
      // The surface ignored altogether (the volume behind it shows): a mistake the comparison must see.
      expectMismatch(gpu, referenceRender(scene({ volume: volumeState(renderer) })), 'opaque-surface', 'volume without the surface');
    });

    it(`a translucent surface lets the fibre behind it show through, composed in depth order (${renderer})`, async () => {
      const viewer = mountViewer({ renderer, window: '0 255', opacity: '2', steps: '64', 'surface-opacity': '0.5' });
      viewer.volume = volume;
      viewer.surfaceData = [quad(PLANE)];
      viewer.tractogram = FIBRE;
      const gpu = await viewerPixels(viewer);
      await expectModel(gpu, scene({ volume: volumeState(renderer), tracts: FIBRE_REF, surfaces: surfaces(0.5, PLANE) }), 'translucent-surface', `translucent-surface.${renderer}`);
      viewer.tractogram = null;
      const withoutFibre = await viewerPixels(viewer);
      expectMatch(withoutFibre, referenceRender(scene({ volume: volumeState(renderer), surfaces: surfaces(0.5, PLANE) })), 'translucent-surface', 'translucent surface without the fibre');
      // The fibre behind the translucent surface is part of the picture: drawn without it, the reference must not match.
      expectMismatch(gpu, referenceRender(scene({ volume: volumeState(renderer), surfaces: surfaces(0.5, PLANE) })), 'translucent-surface', 'translucent surface: fibre missing');
      viewer.setAttribute('surface-opacity', '1');
      viewer.tractogram = FIBRE;
      const opaque = await viewerPixels(viewer);
      expectMatch(opaque, referenceRender(scene({ volume: volumeState(renderer), tracts: FIBRE_REF, surfaces: surfaces(1, PLANE) })), 'opaque-surface', 'opaque surface over the fibre');
      viewer.tractogram = null;
      // An invariant rather than a comparison: behind an opaque surface the fibre changes no pixel.
      expect(difference(opaque, await viewerPixels(viewer)).maxAbs, 'an opaque surface hides the fibre').to.equal(0);
    });
  }

  it('two translucent surfaces and a fibre between them compose front to back', async () => {
    const front: P[] = PLANE.map(([x, y, z]) => [x, y - 14, z]);
    const viewer = mountViewer({ window: '0 255', opacity: '2', steps: '64', 'surface-opacity': '0.4' });
    viewer.volume = volume;
    viewer.surfaceData = [quad(PLANE), quad(front)];
    viewer.tractogram = FIBRE;
    const gpu = await viewerPixels(viewer);
    await expectModel(gpu, scene({ volume: volumeState('webgl2'), tracts: FIBRE_REF, surfaces: surfaces(0.4, PLANE, front) }), 'two-translucent-layers', 'two-translucent-layers');
  });

  it('network nodes and edges appear where their coordinates say, in their documented sizes and colours', async () => {
    const viewer = mountViewer();
    viewer.networkData = NETWORK;
    const pixels = await viewerPixels(viewer);
    const reference = scene({ network: { data: NETWORK } });
    await expectModel(pixels, reference, 'network', 'network');

    viewer.setAttribute('network-min-weight', '5');
    const filtered = await viewerPixels(viewer);
    await expectModel(filtered, scene({ network: { data: NETWORK, minWeight: 5 } }), 'network', 'network-min-weight-5');
    // The light edge (weight 1) is hidden: the reference that still draws it must not match.
    expectMismatch(filtered, referenceRender(reference), 'network', 'network-min-weight 5 against every edge');
  });

  it('node labels are text next to each node, never markup', async () => {
    const viewer = mountViewer({ 'network-labels': '' });
    viewer.networkData = NETWORK;
    const labelled = await viewerPixels(viewer);
    expect(viewer.shadowRoot!.innerHTML.includes('<b>'), 'names are never markup').to.equal(false);
    viewer.removeAttribute('network-labels');
    const plain = await viewerPixels(viewer);
    expectMatch(plain, referenceRender(scene({ network: { data: NETWORK } })), 'network', 'network without labels');
    // No reference for text: the browser's font engine draws it. What the labels may change is
    // bounded instead: only pixels in a band to the right of each node's projected centre, and in
    // each band some.
    const reference = scene({ network: { data: NETWORK } });
    const bands = NETWORK.nodes.map((node) => projectToPixel(reference, node.position)!);
    let outside = 0;
    const inside = bands.map(() => 0);
    for (let y = 0; y < TEST_SIZE_PX; y++) {
      for (let x = 0; x < TEST_SIZE_PX; x++) {
        const o = (y * TEST_SIZE_PX + x) * 4;
        if (Math.max(...[0, 1, 2].map((c) => Math.abs(labelled[o + c]! - plain[o + c]!))) === 0) continue;
        const band = bands.findIndex(([bx, by]) => x >= bx && x <= bx + 100 && Math.abs(y - by) <= 9);
        if (band < 0) outside++;
        else inside[band]!++;
      }
    }
    expect(outside, 'pixels changed away from every label').to.equal(0);
    inside.forEach((n, i) => expect(n, `pixels of label ${i}`).to.be.greaterThan(10));
  });

  it('surfaces load by URL with their curvature overlays (the footer-less fsaverage mesh) and match the reference with and without them', async () => {
    const { viewer, pixels } = await dataViewer({
      surfaces: '/shared-data/surfaces/lh.pial /shared-data/surfaces/rh.pial',
      overlays: '/shared-data/surfaces/lh.curv /shared-data/surfaces/rh.curv',
      azimuth: '-90',
    });
    expect(viewer.surfaceData).to.have.length(2);
    expect(viewer.overlayData.map((o) => o.length)).to.deep.equal([10242, 10242]);
    const layers = viewer.surfaceData.map((data, i) => ({ data, overlay: viewer.overlayData[i]! }));
    const pose = { azimuthDeg: -90, elevationDeg: 0, zoom: 1 };
    await expectModel(pixels, scene({ pose, surfaces: { layers, settings: { opacity: 1 } } }), 'fsaverage-pial-curv', 'fsaverage-pial-curv');
    viewer.setAttribute('overlays', '');
    viewer.overlayData = [];
    const plain = await viewerPixels(viewer);
    const plainLayers = viewer.surfaceData.map((data) => ({ data }));
    await expectModel(plain, scene({ pose, surfaces: { layers: plainLayers, settings: { opacity: 1 } } }), 'fsaverage-pial', 'fsaverage-pial');
    // The curvature shading must be seen: the reference with it does not match the plain picture.
    expectMismatch(plain, referenceRender(scene({ pose, surfaces: { layers, settings: { opacity: 1 } } })), 'fsaverage-pial', 'plain pial against the curvature reference');
  });

  for (const [name, attributes, opacity, overlays] of [
    [
      'mni2mm-pial-curv-network',
      {
        surfaces: '/shared-data/surfaces/lh.pial /shared-data/surfaces/rh.pial',
        overlays: '/shared-data/surfaces/lh.curv /shared-data/surfaces/rh.curv',
        azimuth: '-60',
        elevation: '20',
      },
      1,
      true,
    ],
    ['mni2mm-translucent-pial', { surfaces: '/shared-data/surfaces/lh.pial', 'surface-opacity': '0.4', azimuth: '90' }, 0.4, false],
  ] as const) {
    it(`the real-data scene ${name} matches the reference (the MNI 2 mm T1, fsaverage pial, the synthetic network)`, async () => {
      const { viewer, pixels } = await dataViewer({
        src: '/shared-data/volumes/mni152_t1_2mm_float32.nii',
        network: '/shared-data/connectome/synthetic_10k_dosenbach68.json',
        window: '0 0.9',
        ...attributes,
      });
      const layers = viewer.surfaceData.map((data, i) => ({ data, overlay: overlays ? viewer.overlayData[i]! : null }));
      const reference = scene({
        pose: { azimuthDeg: viewer.azimuth, elevationDeg: viewer.elevation, zoom: 1 },
        volume: { data: viewer.volume!, window: { min: 0, max: 0.9 }, opacity: 6, light: 1, steps: 50 },
        surfaces: { layers, settings: { opacity } },
        network: { data: viewer.networkData! },
      });
      await expectModel(pixels, reference, name, name);
    });
  }

  it('an overlay whose length does not match its surface fires error and keeps the scene', async () => {
    const viewer = mountViewer({ surfaces: '/shared-data/surfaces/lh.pial' });
    const before = await viewerPixels(viewer);
    const failed = new Promise<CustomEvent>((resolve) => viewer.addEventListener('error', (e) => resolve(e as CustomEvent), { once: true }));
    viewer.overlayData = [new Float32Array(5)];
    const { detail } = await failed;
    expect(detail.layer).to.equal('overlays');
    expect(detail.code).to.equal('too-large');
    // An invariant: the failed overlay changes no pixel (the picture itself is compared in the tests above).
    expect(difference(before, await viewerPixels(viewer)).maxAbs).to.equal(0);
  });
});
