import { describe, test } from 'node:test';
import assert from 'node:assert/strict';
import { expectLoaderError } from '../../helpers/loader-errors.js';
import { MAX_NETWORK_NODES, parseNetworkJson, parsePaperNetwork } from '../../../src/loaders/network.js';
import type { Network } from '../../../src/loaders/types.js';
import { readShared } from '../../helpers/shared-data.js';

const SIMPLE_10K = 'connectome/synthetic_10k_dosenbach68.json';
const SIMPLE_100K = 'connectome/synthetic_100k_dosenbach68.json';
const PAPER_NODES = 'paper/connectome/nodes.json';
const PAPER_EDGES = 'paper/connectome/edges.json';

/** NiiVue's display options, as in its demos/images/connectome*.jcon. */
const NIIVUE_OPTIONS = {
  name: 'simpleConnectome',
  nodeColormap: 'warm',
  nodeColormapNegative: 'winter',
  nodeMinColor: 2,
  nodeMaxColor: 4,
  nodeScale: 3,
  edgeColormap: 'warm',
  edgeColormapNegative: 'winter',
  edgeMin: 2,
  edgeMax: 6,
  edgeScale: 1,
};

/** NiiVue's current (sparse) layout: its type Connectome = ConnectomeOptions & {nodes: NVConnectomeNode[], edges: NVConnectomeEdge[]}. */
const NIIVUE_CURRENT = {
  ...NIIVUE_OPTIONS,
  nodes: [
    { name: 'RF', x: 40, y: 40, z: 30, colorValue: 2, sizeValue: 2 },
    { name: 'LF', x: -40, y: 40, z: 20, colorValue: 2, sizeValue: 2 },
    { name: 'RP', x: 40, y: -40, z: 50, colorValue: 3, sizeValue: 3 },
    { name: 'LP', x: -40, y: -40, z: 50, colorValue: 4, sizeValue: 4 },
  ],
  edges: [
    { first: 0, second: 1, colorValue: 2 },
    { first: 0, second: 2, colorValue: -3 },
    { first: 0, second: 3, colorValue: 4 },
    { first: 1, second: 3, colorValue: 6 },
  ],
};

/** NiiVue's legacy (dense) layout: LegacyConnectome = {nodes: {names, X, Y, Z, Color, Size, prefilled}, edges: number[n*n]}. */
const NIIVUE_LEGACY = {
  ...NIIVUE_OPTIONS,
  nodes: {
    names: ['RF', 'LF', 'RP', 'LP'],
    prefilled: [],
    X: [40, -40, 40, -40],
    Y: [40, 40, -40, -40],
    Z: [30, 20, 50, 50],
    Color: [2, 2, 3, 4],
    Size: [2, 2, 3, 4],
  },
  // Row-major 4x4; NiiVue reads only the upper triangle (i < j).
  edges: [1, 2, -3, 4, 0, 1, 0, 6, 0, 0, 1, 0, 0, 0, 0, 1],
};


function text(path: string): string {
  return new TextDecoder().decode(readShared(path));
}

function totalWeight(network: Network): number {
  return network.edges.reduce((sum, e) => sum + e.weight, 0);
}

const simple = (nodes: unknown[], edges: unknown[] = [], extra: Record<string, unknown> = {}) => JSON.stringify({ nodes, edges, ...extra });

// ------------------------------------------------------------------ the stored files

describe('stored networks', () => {
  for (const [path, edges, weight] of [[SIMPLE_10K, 488, 648], [SIMPLE_100K, 1442, 6285]] as const) {
    test(`${path}: 68 nodes, ${edges} edges, total weight ${weight}, everything as in the file`, () => {
      const raw = JSON.parse(text(path));
      const network = parseNetworkJson(readShared(path));
      assert.equal(network.meta?.format, 'simple');
      assert.equal(network.nodes.length, 68);
      assert.equal(network.edges.length, edges);
      assert.equal(totalWeight(network), weight);
      assert.equal(network.meta?.n_edges, edges);
      assert.equal(network.meta?.total_weight, weight);
      assert.equal(network.meta?.selfLoops, 0);
      raw.nodes.forEach((n: any, i: number) => {
        assert.deepEqual(network.nodes[i], { name: n.name, position: [n.x, n.y, n.z], group: raw.meta.node_info[i].network });
      });
      assert.deepEqual(network.edges, raw.edges);
      // Same result from the text as from the bytes.
      assert.deepEqual(parseNetworkJson(text(path)), network);
    });
  }

  test('the paper pair: 83 nodes, one edge per distinct undirected pair, weight = number_of_fibers', () => {
    const nodesRaw = JSON.parse(text(PAPER_NODES));
    const edgesRaw = JSON.parse(text(PAPER_EDGES));
    const network = parsePaperNetwork(text(PAPER_NODES), readShared(PAPER_EDGES));
    assert.equal(network.meta?.format, 'paper');
    assert.equal(network.nodes.length, 83);
    // Independent count: distinct {i, j} (a self-loop is the pair {i, i}).
    const pairs = new Map<string, number>();
    for (const [i, row] of Object.entries<any>(edgesRaw)) {
      for (const [j, info] of Object.entries<any>(row)) {
        const [a, b] = [Number(i), Number(j)].sort((x, y) => x - y);
        pairs.set(`${a}-${b}`, info.number_of_fibers);
      }
    }
    assert.equal(pairs.size, 437);
    assert.equal(network.edges.length, pairs.size);
    assert.equal(totalWeight(network), [...pairs.values()].reduce((a, b) => a + b, 0));
    assert.equal(network.meta?.selfLoops, 50);
    assert.equal(network.meta?.asymmetricPairs, 0);
    for (const e of network.edges) {
      assert.ok(e.source <= e.target);
      // 0-based here, 1-based in the file; both directions hold the same count.
      const i = String(e.source + 1);
      const j = String(e.target + 1);
      assert.equal(e.weight, edgesRaw[i][j].number_of_fibers);
      assert.equal(e.weight, edgesRaw[j][i].number_of_fibers);
    }
    const sorted = [...network.edges].sort((a, b) => a.source - b.source || a.target - b.target);
    assert.deepEqual(network.edges, sorted);
    const first = nodesRaw['1'];
    assert.deepEqual(network.nodes[0], {
      name: first.dn_fsname,
      position: [Number(first.pial_x), Number(first.pial_y), Number(first.pial_z)],
      group: first.dn_hemisphere,
    });
    assert.equal(network.nodes[82]!.name, nodesRaw['83'].dn_fsname);
    assert.equal((network.meta?.nodeRegions as string[])[0], 'cortical');
    assert.equal((network.meta?.fiberLengthMean as number[]).length, network.edges.length);
  });
});

// ------------------------------------------------------------------ NiiVue layouts

describe('NiiVue connectome layouts', () => {
  const expectedNodes = [
    { name: 'RF', position: [40, 40, 30], colour: 2, value: 2 },
    { name: 'LF', position: [-40, 40, 20], colour: 2, value: 2 },
    { name: 'RP', position: [40, -40, 50], colour: 3, value: 3 },
    { name: 'LP', position: [-40, -40, 50], colour: 4, value: 4 },
  ];
  const expectedEdges = [
    { source: 0, target: 1, weight: 2 },
    { source: 0, target: 2, weight: -3 },
    { source: 0, target: 3, weight: 4 },
    { source: 1, target: 3, weight: 6 },
  ];

  test('current .jcon: nodes {name, x, y, z, colorValue, sizeValue}, edges {first, second, colorValue}, options in meta', () => {
    const network = parseNetworkJson(JSON.stringify(NIIVUE_CURRENT));
    assert.deepEqual(network.nodes, expectedNodes);
    assert.deepEqual(network.edges, expectedEdges);
    assert.deepEqual(network.meta, { ...NIIVUE_OPTIONS, format: 'niivue', selfLoops: 0 });
  });

  test('legacy: parallel node arrays and a dense matrix; upper triangle only, zero weights are not edges', () => {
    const network = parseNetworkJson(JSON.stringify(NIIVUE_LEGACY));
    assert.deepEqual(network.nodes, expectedNodes);
    assert.deepEqual(network.edges, expectedEdges);
    assert.deepEqual(network.meta, { ...NIIVUE_OPTIONS, format: 'niivue-legacy', selfLoops: 0 });
    // Both layouts of NiiVue's demo describe the same network.
    assert.deepEqual(network.edges, parseNetworkJson(JSON.stringify(NIIVUE_CURRENT)).edges);
    // Without Color/Size (and without prefilled) the nodes simply have no colour/value.
    const { Color: _c, Size: _s, prefilled: _p, ...bare } = NIIVUE_LEGACY.nodes;
    const plain = parseNetworkJson(JSON.stringify({ nodes: bare, edges: NIIVUE_LEGACY.edges }));
    assert.deepEqual(plain.nodes[0], { name: 'RF', position: [40, 40, 30] });
  });
});

// ------------------------------------------------------------------ names, coordinates, indices

describe('validation', () => {
  test('markup in a node name is kept verbatim as plain text', () => {
    const evil = '<script>alert("x")</script><img src=x onerror=alert(1)>';
    for (const json of [
      simple([{ name: evil, x: 1, y: 2, z: 3 }]),
      JSON.stringify({ ...NIIVUE_CURRENT, nodes: [{ ...NIIVUE_CURRENT.nodes[0], name: evil }], edges: [] }),
      JSON.stringify({ ...NIIVUE_LEGACY, nodes: { ...NIIVUE_LEGACY.nodes, names: [evil, 'b', 'c', 'd'] } }),
    ]) {
      const network = parseNetworkJson(json);
      assert.equal(network.nodes[0]!.name, evil);
      assert.equal(typeof network.nodes[0]!.name, 'string');
    }
    const paper = parsePaperNetwork(JSON.stringify({ 1: { pial_x: '1', pial_y: '2', pial_z: '3', dn_fsname: evil } }), '{}');
    assert.equal(paper.nodes[0]!.name, evil);
    // Numbers become text, a missing name is empty; objects are refused.
    assert.deepEqual(parseNetworkJson(simple([{ name: 7, x: 0, y: 0, z: 0 }, { x: 0, y: 0, z: 0 }])).nodes.map((n) => n.name), ['7', '']);
    expectLoaderError(() => parseNetworkJson(simple([{ name: { html: '<b>' }, x: 0, y: 0, z: 0 }])), 'corrupt', /must be text/);
  });

  test('NaN, null, infinite, empty or non-numeric coordinates are corrupt (numeric strings are read)', () => {
    for (const bad of [null, 'NaN', 'abc', '', '1e999', [1], true]) {
      expectLoaderError(() => parseNetworkJson(simple([{ name: 'a', x: 1, y: bad, z: 3 }])), 'corrupt', /node 0's y .* finite number/);
    }
    expectLoaderError(() => parseNetworkJson(simple([{ name: 'a', y: 1, z: 3 }])), 'corrupt', /x is undefined/);
    assert.deepEqual(parseNetworkJson(simple([{ name: 'a', x: '1.5', y: ' -2 ', z: 3 }])).nodes[0]!.position, [1.5, -2, 3]);
    const legacy = { ...NIIVUE_LEGACY, nodes: { ...NIIVUE_LEGACY.nodes, Z: [30, null, 50, 50] } };
    expectLoaderError(() => parseNetworkJson(JSON.stringify(legacy)), 'corrupt', /nodes\.Z\[1\]/);
    expectLoaderError(
      () => parsePaperNetwork(JSON.stringify({ 1: { pial_x: 'nan', pial_y: '2', pial_z: '3' } }), '{}'),
      'corrupt',
      /"1"'s pial_x is "nan"/,
    );
    expectLoaderError(() => parseNetworkJson(JSON.stringify({ ...NIIVUE_LEGACY, edges: [1, null, ...NIIVUE_LEGACY.edges.slice(2)] })), 'corrupt', /row 0, column 1/);
    expectLoaderError(() => parseNetworkJson(simple([{ x: 0, y: 0, z: 0 }, { x: 1, y: 1, z: 1 }], [{ source: 0, target: 1, weight: 'lots' }])), 'corrupt', /weight/);
  });

  test('edge indices out of range, negative or fractional are corrupt', () => {
    const nodes = [{ name: 'a', x: 0, y: 0, z: 0 }, { name: 'b', x: 1, y: 1, z: 1 }];
    for (const [edge, what] of [
      [{ source: 0, target: 2, weight: 1 }, /target is 2, but the network has 2 nodes/],
      [{ source: -1, target: 1, weight: 1 }, /source is -1/],
      [{ source: 0.5, target: 1, weight: 1 }, /source is 0\.5/],
      [{ source: '0', target: 1, weight: 1 }, /source is "0"/],
    ] as const) {
      expectLoaderError(() => parseNetworkJson(simple(nodes, [edge])), 'corrupt', what);
    }
    const niivue = { ...NIIVUE_CURRENT, edges: [...NIIVUE_CURRENT.edges, { first: 3, second: 4, colorValue: 1 }] };
    expectLoaderError(() => parseNetworkJson(JSON.stringify(niivue)), 'corrupt', /edge 4's second is 4/);
    const paperNodes = JSON.stringify({ 1: { pial_x: 0, pial_y: 0, pial_z: 0 }, 2: { pial_x: 1, pial_y: 1, pial_z: 1 } });
    expectLoaderError(() => parsePaperNetwork(paperNodes, JSON.stringify({ 1: { 3: { number_of_fibers: 2 } } })), 'corrupt', /node "3"/);
    expectLoaderError(() => parsePaperNetwork(paperNodes, JSON.stringify({ 0: { 1: { number_of_fibers: 2 } } })), 'corrupt', /node "0"/);
    // A missing weight counts as 1; self-loops are kept and counted.
    const loops = parseNetworkJson(simple(nodes, [{ source: 1, target: 1 }]));
    assert.deepEqual(loops.edges, [{ source: 1, target: 1, weight: 1 }]);
    assert.equal(loops.meta?.selfLoops, 1);
  });

  test('legacy matrices of the wrong size and node columns of different lengths are corrupt', () => {
    expectLoaderError(() => parseNetworkJson(JSON.stringify({ ...NIIVUE_LEGACY, edges: NIIVUE_LEGACY.edges.slice(1) })), 'corrupt', /16 numbers .* 15 entries/);
    const short = { ...NIIVUE_LEGACY, nodes: { ...NIIVUE_LEGACY.nodes, X: [1, 2, 3] } };
    expectLoaderError(() => parseNetworkJson(JSON.stringify(short)), 'corrupt', /nodes\.X has 3 entries, but nodes\.names has 4/);
  });

  test('an asymmetric paper pair keeps the first direction read and counts the disagreement', () => {
    const nodes = JSON.stringify({ 1: { pial_x: 0, pial_y: 0, pial_z: 0 }, 2: { pial_x: 1, pial_y: 1, pial_z: 1 } });
    const network = parsePaperNetwork(nodes, JSON.stringify({ 1: { 2: { number_of_fibers: 5 } }, 2: { 1: { number_of_fibers: 7 } } }));
    assert.deepEqual(network.edges, [{ source: 0, target: 1, weight: 5 }]);
    assert.equal(network.meta?.asymmetricPairs, 1);
  });
});

// ------------------------------------------------------------------ not a network, truncated, too large

describe('bad input', () => {
  test('not JSON objects, or objects of no known layout, are bad-magic', () => {
    for (const input of ['hello', '[1, 2]', '"nodes"', '<html></html>', '{"vertices": []}', '{"nodes": 5}', '{"nodes": {"names": []}}']) {
      expectLoaderError(() => parseNetworkJson(input), 'bad-magic');
    }
    expectLoaderError(() => parsePaperNetwork('{"a": {}}', '{}'), 'bad-magic', /node numbers/);
    expectLoaderError(() => parsePaperNetwork('[]', '{}'), 'bad-magic');
  });

  test('JSON cut short is truncated; broken JSON is corrupt; an empty file is truncated', () => {
    const full = text(SIMPLE_10K);
    for (const cut of [1, 2, 100, full.length >> 1, full.length - 2]) {
      expectLoaderError(() => parseNetworkJson(full.slice(0, cut)), 'truncated', /truncated/);
    }
    expectLoaderError(() => parseNetworkJson('{"nodes": [}'), 'corrupt', /not valid JSON/);
    expectLoaderError(() => parseNetworkJson('  \n'), 'truncated', /empty/);
    expectLoaderError(() => parsePaperNetwork(text(PAPER_NODES), text(PAPER_EDGES).slice(0, 5000)), 'truncated');
  });

  test('a byte-order mark is skipped; UTF-8 names survive', () => {
    const bytes = new TextEncoder().encode('\ufeff' + simple([{ name: 'Hippocampus — é', x: 1, y: 2, z: 3 }]));
    assert.equal(parseNetworkJson(bytes).nodes[0]!.name, 'Hippocampus — é');
  });

  test('absurd sizes are too-large, refused before the work', () => {
    const names = Array.from({ length: 4000 }, (_, i) => `n${i}`);
    const zeros = new Array(4000).fill(0);
    // 4000 nodes need a 16-million-entry matrix: refused before the matrix is read or walked.
    expectLoaderError(() => parseNetworkJson(JSON.stringify({ nodes: { names, X: zeros, Y: zeros, Z: zeros }, edges: [] })), 'too-large', /16000000 entries/);
    const many = `{"nodes": [${new Array(MAX_NETWORK_NODES + 1).fill('{"x":0,"y":0,"z":0}').join(',')}]}`;
    expectLoaderError(() => parseNetworkJson(many), 'too-large', /100001 nodes/);
    expectLoaderError(() => parseNetworkJson(readShared(SIMPLE_10K), { maxBytes: 1000 }), 'too-large', /maxBytes/);
    expectLoaderError(() => parsePaperNetwork(text(PAPER_NODES), text(PAPER_EDGES), { maxBytes: 20_000 }), 'too-large');
  });

  test('"__proto__" keys in the file stay plain data', () => {
    const network = parseNetworkJson('{"nodes": [], "edges": [], "meta": {"__proto__": {"polluted": true}, "note": 1}}');
    assert.equal(Object.getPrototypeOf(network.meta), Object.prototype);
    assert.ok(Object.prototype.hasOwnProperty.call(network.meta, '__proto__'));
    assert.equal(({} as any).polluted, undefined);
    assert.equal(network.meta?.note, 1);
  });
});
