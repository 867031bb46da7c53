// Surfaces and the network: an opaque surface stops the raymarch exactly like a fibre, a translucent
// one lets the fibres inside show through (depth peeling), network nodes and edges sit where their
// coordinates say.
import { expect } from '@esm-bundle/chai';
import type { Surface } from '../../src/loaders/types.js';
import { cameraMatrices } from '../../src/scene/camera.js';
import { boundsOfBox } from '../../src/scene/volume-space.js';
import { vec4 } from 'gl-matrix';
import '../../src/brain-volume-viewer.js';
import { difference, expectMatch, expectMismatch, expectNotBlank, mountViewer, pixelAt, saveImage, unmountAll, viewerPixels, TEST_SIZE_PX } from './support/images.js';
import { referenceRender, type ReferenceScene } from './support/reference-raycaster.js';
import { straight, syntheticVolume, tractsFrom } from './support/synthetic.js';

type P = [number, number, number];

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

function scene(extra: Partial<ReferenceScene>): ReferenceScene {
  return {
    widthPx: TEST_SIZE_PX,
    heightPx: TEST_SIZE_PX,
    pose: { azimuthDeg: 0, elevationDeg: 0, zoom: 1 },
    background: [0, 0, 0],
    ...extra,
  };
}

const volume = syntheticVolume('uint8');
const volumeState = { data: volume, window: { min: 0, max: 255 }, opacity: 2, light: 1, steps: 64 };

describe('surfaces and networks', function () {
  afterEach(unmountAll);

  for (const renderer of ['webgl2', 'webgl1'] as const) {
    it(`an opaque surface stops the raymarch exactly where it is (${renderer})`, async () => {
      const viewer = mountViewer({ renderer, window: '0 255', opacity: '2', steps: '64' });
      viewer.volume = volume;
      viewer.surfaceData = [quad(PLANE)];
      const gpu = await viewerPixels(viewer);
      await saveImage(`opaque-surface.${renderer}`, gpu);
      expectMatch(gpu, referenceRender(scene({ volume: volumeState, quads: [{ corners: PLANE, opacity: 1 }] })), 'opaque surface');
      // Without the surface the volume behind it shows: the picture must differ.
      expectMismatch(gpu, referenceRender(scene({ volume: volumeState })), 'volume alone');
    });

    it(`a translucent surface lets the fibre behind it show through, composed in depth order (${renderer})`, async () => {
      const viewer = mountViewer({ renderer, window: '0 255', opacity: '2', steps: '64', 'surface-opacity': '0.5' });
      viewer.volume = volume;
      viewer.surfaceData = [quad(PLANE)];
      viewer.tractogram = FIBRE;
      const gpu = await viewerPixels(viewer);
      await saveImage(`translucent-surface.${renderer}`, gpu);
      const tracts = { data: FIBRE, minLengthMm: 0, offsetMm: [0, 0, 0] as P };
      expectMatch(gpu, referenceRender(scene({ volume: volumeState, tracts, quads: [{ corners: PLANE, opacity: 0.5 }] })), 'translucent surface');
      viewer.tractogram = null;
      const withoutFibre = await viewerPixels(viewer);
      expect(difference(gpu, withoutFibre).outliers, 'the fibre shows through the surface').to.be.greaterThan(40);
      viewer.setAttribute('surface-opacity', '1');
      viewer.tractogram = FIBRE;
      const opaque = await viewerPixels(viewer);
      viewer.tractogram = null;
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
    const tracts = { data: FIBRE, minLengthMm: 0, offsetMm: [0, 0, 0] as P };
    const quads = [
      { corners: PLANE, opacity: 0.4 },
      { corners: front, opacity: 0.4 },
    ];
    expectMatch(gpu, referenceRender(scene({ volume: volumeState, tracts, quads })), 'two layers');
  });

  it('network nodes and edges appear where their coordinates say', async () => {
    const network = {
      nodes: [
        { name: 'left <b>node</b>', position: [-30, 0, 10] as P, group: 'L' },
        { name: 'right', position: [30, 0, -10] as P, group: 'R' },
        { name: 'top', position: [0, 10, 35] as P, group: 'L' },
      ],
      edges: [
        { source: 0, target: 1, weight: 10 },
        { source: 1, target: 2, weight: 1 },
      ],
    };
    const viewer = mountViewer({ 'network-labels': '' });
    viewer.networkData = network;
    const pixels = await viewerPixels(viewer);
    await saveImage('network', pixels);
    expectNotBlank(pixels, 'network');
    const shadow = viewer.shadowRoot!;
    expect(shadow.innerHTML.includes('<b>'), 'names are never markup').to.equal(false);
    const at = (p: P, image = pixels) => {
      const [x, y] = project(p, network.nodes.map((n) => n.position));
      return pixelAt(image, TEST_SIZE_PX, x, y);
    };
    for (const node of network.nodes) {
      const [r, g, b] = at(node.position);
      expect(r + g + b, `node ${node.name} is drawn at its centre`).to.be.greaterThan(150);
    }
    // The heavy edge's midpoint shows the edge colour (dark red end of the scale), the background does not.
    const mid: P = [0, 0, 0];
    const [r, g, b] = at(mid);
    expect(r, 'edge midpoint red').to.be.greaterThan(100);
    expect(r).to.be.greaterThan(g + 40);
    expect(r).to.be.greaterThan(b + 40);
    viewer.setAttribute('network-min-weight', '5');
    const filtered = await viewerPixels(viewer);
    // The light edge (weight 1) is gone; the heavy one stays.
    const lightMid = midpoint(network.nodes[1]!.position, network.nodes[2]!.position);
    const before = at(lightMid);
    expect(before[0] + before[1] + before[2], 'light edge drawn').to.be.greaterThan(150);
    const after = at(lightMid, filtered);
    expect(after[0] + after[1] + after[2], 'light edge hidden by network-min-weight').to.be.lessThan(30);
    expect(at(mid, filtered)[0], 'heavy edge stays').to.be.greaterThan(100);
  });

  it('surfaces load by URL with their curvature overlays, and the footer-less fsaverage mesh renders', async () => {
    const viewer = mountViewer({
      surfaces: '/shared-data/surfaces/lh.pial /shared-data/surfaces/rh.pial',
      overlays: '/shared-data/surfaces/lh.curv /shared-data/surfaces/rh.curv',
      azimuth: '-90',
    });
    const pixels = await viewerPixels(viewer);
    await saveImage('fsaverage-pial', pixels);
    expectNotBlank(pixels, 'pial surfaces');
    expect(viewer.surfaceData).to.have.length(2);
    expect(viewer.overlayData.map((o) => o.length)).to.deep.equal([10242, 10242]);
    // The curvature shading changes the picture.
    viewer.setAttribute('overlays', '');
    viewer.overlayData = [];
    const plain = await viewerPixels(viewer);
    expect(difference(pixels, plain).meanAbs).to.be.greaterThan(1);
  });

  it('an overlay whose length does not match its surface fires error and keeps the scene', async () => {
    const viewer = mountViewer({ surfaces: '/shared-data/surfaces/lh.pial' });
    const before = await viewerPixels(viewer);
    const failed = new Promise<CustomEvent>((resolve) => viewer.addEventListener('error', (e) => resolve(e as CustomEvent), { once: true }));
    viewer.overlayData = [new Float32Array(5)];
    const { detail } = await failed;
    expect(detail.layer).to.equal('overlays');
    expect(detail.code).to.equal('too-large');
    expect(difference(before, await viewerPixels(viewer)).maxAbs).to.equal(0);
  });
});

function midpoint(a: P, b: P): P {
  return [(a[0] + b[0]) / 2, (a[1] + b[1]) / 2, (a[2] + b[2]) / 2];
}

/** Pixel (x, y from the top) of a point, with the camera the element frames a lone network with: the nodes' box. */
function project(p: P, nodes: P[]): [number, number] {
  const min = [0, 1, 2].map((a) => Math.min(...nodes.map((n) => n[a]!)));
  const max = [0, 1, 2].map((a) => Math.max(...nodes.map((n) => n[a]!)));
  const { worldToClip } = cameraMatrices({ azimuthDeg: 0, elevationDeg: 0, zoom: 1 }, boundsOfBox(min, max), 1);
  const c = vec4.transformMat4(vec4.create(), [...p, 1], worldToClip);
  return [Math.floor(((c[0]! / c[3]! + 1) / 2) * TEST_SIZE_PX), Math.floor(((1 - c[1]! / c[3]!) / 2) * TEST_SIZE_PX)];
}
