/**
 * Connectome network readers: several JSON layouts into one Network (0-based node indices).
 *
 * parseNetworkJson detects (by structure, never by file name):
 *  - 'simple': {nodes: [{name, x, y, z, (value, colour|color, group)}], edges: [{source, target,
 *    weight}], meta?} (shared/data/connectome/*.json). meta is kept; meta.node_info[i].network,
 *    when it is text, becomes node i's group.
 *  - 'niivue' (NiiVue's current .jcon / Connectome): {nodes: [{name, x, y, z, colorValue,
 *    sizeValue}], edges: [{first, second, colorValue}], plus display options (name,
 *    nodeColormap, nodeColormapNegative, nodeMinColor, nodeMaxColor, nodeScale, edgeColormap,
 *    edgeColormapNegative, edgeMin, edgeMax, edgeScale, legendLineThickness, showLegend)}.
 *    colorValue -> colour, sizeValue -> value, edge colorValue -> weight; options go to meta.
 *  - 'niivue-legacy' (NiiVue's LegacyConnectome, converted by its convertLegacyConnectome):
 *    {nodes: {names, X, Y, Z, Color, Size, prefilled?}, edges: [n*n numbers, row-major]} plus
 *    the same options. As NiiVue, only the upper triangle (i < j) is read; pairs whose weight is
 *    0 are not edges here (NiiVue creates them but never draws a zero-radius edge).
 * parsePaperNetwork reads the original viewer's pair: nodes {"1": {pial_x, pial_y, pial_z (text
 * mm), dn_fsname, dn_hemisphere, dn_region}, ...}, edges {i: {j: {number_of_fibers, ...}}}
 * (1-based keys, symmetric): each undirected pair once, source <= target, weight =
 * number_of_fibers; name = dn_fsname, group = dn_hemisphere.
 *
 * Rules:
 *  - Node names are kept verbatim as plain strings (markup stays text: the renderer shows them
 *    with textContent). A missing name is ''; a numeric name is turned into text; anything else
 *    is 'corrupt'.
 *  - Coordinates and weights must be finite numbers (numeric strings are accepted, as the paper
 *    stores them): NaN, null, Infinity, '' -> 'corrupt'. A missing weight is 1.
 *  - Edge endpoints must be integers indexing the nodes ('corrupt' otherwise). Self-loops and
 *    repeated pairs are kept as the file gives them (the paper pair has 50 self-loops:
 *    meta.selfLoops counts them so a renderer can skip them).
 *  - Text not starting with '{' (after whitespace): 'bad-magic'. Invalid JSON: 'corrupt' ('truncated'
 *    when it ends early). An object of none of the layouts: 'bad-magic'.
 *  - More than MAX_NETWORK_NODES nodes, MAX_NETWORK_EDGES edges or legacy matrix entries, or
 *    text over maxBytes: 'too-large' (checked before the JSON is parsed or the matrix walked).
 *  - Keys named "__proto__" etc. are copied as plain data, never as prototypes.
 */
import { LoaderError, checkSize, type LoaderOptions } from './errors.js';
import { asBytes } from './gzip.js';
import { setField } from './fields.js';
import type { Network, NetworkEdge, NetworkNode } from './types.js';

/** Most nodes accepted (a whole-brain voxel-wise network is larger than any renderer shows). */
export const MAX_NETWORK_NODES = 100_000;
/** Most edges (or legacy dense-matrix entries) accepted. */
export const MAX_NETWORK_EDGES = 10_000_000;
/** NiiVue's Connectome display options, copied to meta when present. */
const NIIVUE_OPTION_KEYS = [
  'name',
  'nodeColormap',
  'nodeColormapNegative',
  'nodeMinColor',
  'nodeMaxColor',
  'nodeScale',
  'edgeColormap',
  'edgeColormapNegative',
  'edgeMin',
  'edgeMax',
  'edgeScale',
  'legendLineThickness',
  'showLegend',
] as const;
/** Characters of a value quoted back in an error message. */
const MAX_QUOTED_CHARS = 60;

type NetworkErrorCode = 'bad-magic' | 'truncated' | 'corrupt' | 'too-large';

function fail(code: NetworkErrorCode, message: string): never {
  throw new LoaderError(code, message);
}

function quote(value: unknown): string {
  let text: string;
  try {
    text = value === undefined ? 'undefined' : typeof value === 'number' ? String(value) : JSON.stringify(value);
  } catch {
    text = String(value);
  }
  return text.length > MAX_QUOTED_CHARS ? `${text.slice(0, MAX_QUOTED_CHARS)}…` : text;
}

function isObject(value: unknown): value is Record<string, unknown> {
  return value !== null && typeof value === 'object' && !Array.isArray(value);
}

/** Text of `input` (UTF-8 bytes or a string), size-checked. */
function textOf(input: string | ArrayBuffer | ArrayBufferView, options: LoaderOptions | undefined, what: string): string {
  if (typeof input === 'string') {
    checkSize(input.length, options, what);
    return input;
  }
  const bytes = asBytes(input);
  checkSize(bytes.length, options, what);
  return new TextDecoder('utf-8').decode(bytes);
}

/** JSON.parse with coded errors: 'bad-magic' for non-objects, 'truncated' when the text stops early, else 'corrupt'. */
function parseJson(input: string, what: string): unknown {
  const text = (input.charCodeAt(0) === 0xfeff ? input.slice(1) : input).trimEnd();
  const start = text.search(/\S/);
  if (start < 0) fail('truncated', `${what} is empty.`);
  if (text[start] !== '{') fail('bad-magic', `${what} is not a JSON object (it starts with ${quote(text.slice(start, start + 20))}).`);
  try {
    return JSON.parse(text);
  } catch (error) {
    const message = error instanceof Error ? error.message : String(error);
    const position = /position (\d+)/.exec(message);
    if (/end of (JSON )?(input|data)|\bEOF\b/i.test(message) || (position !== null && Number(position[1]) >= text.length)) {
      fail('truncated', `${what} ends in the middle of the JSON (${message}): the file is truncated.`);
    }
    fail('corrupt', `${what} is not valid JSON (${message}).`);
  }
}

/** A finite coordinate or weight from a number or numeric string; throws 'corrupt' naming `what`. */
function finite(value: unknown, what: string): number {
  const n = typeof value === 'number' ? value : typeof value === 'string' && value.trim() !== '' ? Number(value) : NaN;
  if (!Number.isFinite(n)) fail('corrupt', `${what} is ${quote(value)}; it must be a finite number.`);
  return n;
}

function nodeName(value: unknown, what: string): string {
  if (value === undefined || value === null) return '';
  if (typeof value === 'string') return value;
  if (typeof value === 'number') return String(value);
  return fail('corrupt', `${what} is ${quote(value)}; a node name must be text.`);
}

function nodeIndex(value: unknown, count: number, what: string): number {
  if (typeof value !== 'number' || !Number.isInteger(value) || value < 0 || value >= count) {
    fail('corrupt', `${what} is ${quote(value)}, but the network has ${count} nodes (valid indices 0 to ${count - 1}).`);
  }
  return value;
}

function checkCount(count: number, limit: number, what: string): void {
  if (count > limit) fail('too-large', `The network has ${count} ${what}, more than the ${limit} this viewer accepts.`);
}

/** A shallow copy of `source` with its own data fields only (safe for keys like "__proto__"). */
function plainCopy(source: Record<string, unknown>, keys?: readonly string[]): Record<string, unknown> {
  const out: Record<string, unknown> = {};
  for (const key of keys ?? Object.keys(source)) {
    if (Object.prototype.hasOwnProperty.call(source, key)) setField(out, key, source[key]);
  }
  return out;
}

function selfLoops(edges: NetworkEdge[]): number {
  return edges.reduce((n, e) => n + (e.source === e.target ? 1 : 0), 0);
}

/** Parses a connectome JSON (the simple form, NiiVue's .jcon or NiiVue's legacy form, detected by structure) into a Network. */
export function parseNetworkJson(input: string | ArrayBuffer | ArrayBufferView, options?: LoaderOptions): Network {
  const json = parseJson(textOf(input, options, 'The network JSON'), 'The network JSON');
  if (!isObject(json)) fail('bad-magic', 'The network JSON must be an object with "nodes" and "edges".');
  const nodes = json.nodes;
  if (Array.isArray(nodes)) return readNodeList(json, nodes);
  if (isObject(nodes) && Array.isArray(nodes.names) && Array.isArray(nodes.X) && Array.isArray(nodes.Y) && Array.isArray(nodes.Z)) {
    return readLegacy(json, nodes);
  }
  return fail(
    'bad-magic',
    'This JSON is not a network this viewer reads: expected "nodes" as a list of {name, x, y, z} (simple form or NiiVue .jcon) ' +
      'or as {names, X, Y, Z, Color, Size} (NiiVue legacy connectome).',
  );
}

/** The simple form and NiiVue's current layout: a node list and an edge list. */
function readNodeList(json: Record<string, unknown>, list: unknown[]): Network {
  checkCount(list.length, MAX_NETWORK_NODES, 'nodes');
  const edgeList = json.edges ?? [];
  if (!Array.isArray(edgeList)) fail('corrupt', `The network's "edges" is ${quote(edgeList)}; it must be a list of edges.`);
  checkCount(edgeList.length, MAX_NETWORK_EDGES, 'edges');
  const niivue =
    NIIVUE_OPTION_KEYS.some((key) => key !== 'name' && key in json) ||
    list.some((n) => isObject(n) && ('colorValue' in n || 'sizeValue' in n)) ||
    edgeList.some((e) => isObject(e) && ('first' in e || 'second' in e || 'colorValue' in e));
  const fileMeta = isObject(json.meta) ? json.meta : null;
  const nodeInfo = fileMeta && Array.isArray(fileMeta.node_info) ? fileMeta.node_info : null;

  const nodes: NetworkNode[] = list.map((raw, i) => {
    if (!isObject(raw)) fail('corrupt', `Network node ${i} is ${quote(raw)}; it must be an object with name, x, y and z.`);
    const node: NetworkNode = {
      name: nodeName(raw.name, `The name of network node ${i}`),
      position: [finite(raw.x, `Network node ${i}'s x`), finite(raw.y, `Network node ${i}'s y`), finite(raw.z, `Network node ${i}'s z`)],
    };
    const size = raw.sizeValue ?? raw.value;
    if (size !== undefined) node.value = finite(size, `Network node ${i}'s ${'sizeValue' in raw ? 'sizeValue' : 'value'}`);
    const colour = raw.colorValue ?? raw.colour ?? raw.color;
    if (colour !== undefined) node.colour = finite(colour, `Network node ${i}'s colour value`);
    const info = nodeInfo?.[i];
    const group = raw.group ?? (isObject(info) ? info.network : undefined);
    if (typeof group === 'string') node.group = group;
    return node;
  });

  const edges: NetworkEdge[] = edgeList.map((raw, k) => {
    if (!isObject(raw)) fail('corrupt', `Network edge ${k} is ${quote(raw)}; it must be an object with source and target.`);
    const a = 'source' in raw ? 'source' : 'first';
    const b = 'target' in raw ? 'target' : 'second';
    const w = 'weight' in raw ? 'weight' : 'colorValue';
    return {
      source: nodeIndex(raw[a], nodes.length, `Network edge ${k}'s ${a}`),
      target: nodeIndex(raw[b], nodes.length, `Network edge ${k}'s ${b}`),
      weight: raw[w] === undefined ? 1 : finite(raw[w], `Network edge ${k}'s ${w}`),
    };
  });

  const meta = niivue ? plainCopy(json, NIIVUE_OPTION_KEYS) : fileMeta ? plainCopy(fileMeta) : {};
  setField(meta, 'format', niivue ? 'niivue' : 'simple');
  setField(meta, 'selfLoops', selfLoops(edges));
  return { nodes, edges, meta };
}

/** NiiVue's legacy layout: parallel node arrays and a dense row-major n x n edge matrix. */
function readLegacy(json: Record<string, unknown>, columns: Record<string, unknown>): Network {
  const names = columns.names as unknown[];
  const n = names.length;
  checkCount(n, MAX_NETWORK_NODES, 'nodes');
  checkCount(n * n, MAX_NETWORK_EDGES, 'entries in its dense edge matrix (nodes²)');
  for (const key of ['X', 'Y', 'Z', 'Color', 'Size']) {
    const column = columns[key];
    if (column === undefined && (key === 'Color' || key === 'Size')) continue;
    if (!Array.isArray(column) || column.length !== n) {
      fail('corrupt', `The legacy network's nodes.${key} has ${Array.isArray(column) ? column.length : 'no'} entries, but nodes.names has ${n}; they must match.`);
    }
  }
  const column = (key: string) => columns[key] as unknown[] | undefined;
  const nodes: NetworkNode[] = names.map((name, i) => {
    const node: NetworkNode = {
      name: nodeName(name, `nodes.names[${i}]`),
      position: [finite(column('X')![i], `nodes.X[${i}]`), finite(column('Y')![i], `nodes.Y[${i}]`), finite(column('Z')![i], `nodes.Z[${i}]`)],
    };
    if (column('Size')) node.value = finite(column('Size')![i], `nodes.Size[${i}]`);
    if (column('Color')) node.colour = finite(column('Color')![i], `nodes.Color[${i}]`);
    return node;
  });
  const matrix = json.edges ?? [];
  if (!Array.isArray(matrix) || matrix.length !== n * n) {
    fail(
      'corrupt',
      `The legacy network's "edges" must be the ${n}×${n} matrix as ${n * n} numbers (row-major), but it has ${Array.isArray(matrix) ? `${matrix.length} entries` : quote(matrix)}.`,
    );
  }
  const edges: NetworkEdge[] = [];
  for (let i = 0; i < n - 1; i++) {
    for (let j = i + 1; j < n; j++) {
      const weight = finite(matrix[i * n + j], `edges[${i * n + j}] (row ${i}, column ${j})`);
      if (weight !== 0) edges.push({ source: i, target: j, weight });
    }
  }
  const meta = plainCopy(json, NIIVUE_OPTION_KEYS);
  setField(meta, 'format', 'niivue-legacy');
  setField(meta, 'selfLoops', 0);
  return { nodes, edges, meta };
}

/** Parses the original brain viewer's nodes.json + edges.json pair (1-based, symmetric) into a Network. */
export function parsePaperNetwork(
  nodesInput: string | ArrayBuffer | ArrayBufferView,
  edgesInput: string | ArrayBuffer | ArrayBufferView,
  options?: LoaderOptions,
): Network {
  const nodesJson = parseJson(textOf(nodesInput, options, 'The nodes JSON'), 'The nodes JSON');
  const edgesJson = parseJson(textOf(edgesInput, options, 'The edges JSON'), 'The edges JSON');
  if (!isObject(nodesJson)) fail('bad-magic', 'The nodes JSON must be an object keyed by node number ("1", "2", ...).');
  if (!isObject(edgesJson)) fail('bad-magic', 'The edges JSON must be an object {i: {j: {number_of_fibers, ...}}}.');
  const keys = Object.keys(nodesJson);
  checkCount(keys.length, MAX_NETWORK_NODES, 'nodes');
  for (const key of keys) {
    if (!/^[1-9]\d*$/.test(key)) fail('bad-magic', `The nodes JSON has the key ${quote(key)}; expected node numbers "1", "2", ... (the original viewer's nodes.json).`);
  }
  keys.sort((a, b) => Number(a) - Number(b));
  const indexOf = new Map(keys.map((key, i) => [key, i]));
  const regions: (string | null)[] = [];
  const nodes: NetworkNode[] = keys.map((key) => {
    const raw = nodesJson[key];
    if (!isObject(raw)) fail('corrupt', `Node "${key}" of the nodes JSON is ${quote(raw)}; expected {pial_x, pial_y, pial_z, dn_fsname, ...}.`);
    const node: NetworkNode = {
      name: raw.dn_fsname === undefined ? key : nodeName(raw.dn_fsname, `Node "${key}"'s dn_fsname`),
      position: [finite(raw.pial_x, `Node "${key}"'s pial_x`), finite(raw.pial_y, `Node "${key}"'s pial_y`), finite(raw.pial_z, `Node "${key}"'s pial_z`)],
    };
    if (typeof raw.dn_hemisphere === 'string') node.group = raw.dn_hemisphere;
    regions.push(typeof raw.dn_region === 'string' ? raw.dn_region : null);
    return node;
  });

  // Collect each unordered pair once; (i, j) and (j, i) are the same fibres.
  const pairs = new Map<number, { source: number; target: number; weight: number; mean: number | null; std: number | null }>();
  let asymmetric = 0;
  let entries = 0;
  const index = (key: string, what: string) => {
    const i = indexOf.get(key);
    if (i === undefined) fail('corrupt', `${what} refers to node ${quote(key)}, which the nodes JSON does not have (it has ${keys.length} nodes).`);
    return i;
  };
  for (const [from, row] of Object.entries(edgesJson)) {
    const i = index(from, `Row ${quote(from)} of the edges JSON`);
    if (!isObject(row)) fail('corrupt', `Row "${from}" of the edges JSON is ${quote(row)}; expected {j: {number_of_fibers, ...}}.`);
    for (const [to, info] of Object.entries(row)) {
      entries++;
      checkCount(entries, MAX_NETWORK_EDGES, 'edge entries');
      const j = index(to, `Edge "${from}"→"${to}"`);
      if (!isObject(info)) fail('corrupt', `Edge "${from}"→"${to}" is ${quote(info)}; expected {number_of_fibers, ...}.`);
      const weight = finite(info.number_of_fibers, `Edge "${from}"→"${to}"'s number_of_fibers`);
      const source = Math.min(i, j);
      const target = Math.max(i, j);
      const key = source * keys.length + target;
      const known = pairs.get(key);
      if (known) {
        if (known.weight !== weight) asymmetric++;
        continue;
      }
      const optional = (v: unknown) => (typeof v === 'number' && Number.isFinite(v) ? v : null);
      pairs.set(key, { source, target, weight, mean: optional(info.fiber_length_mean), std: optional(info.fiber_length_std) });
    }
  }
  const sorted = [...pairs.values()].sort((a, b) => a.source - b.source || a.target - b.target);
  const edges = sorted.map(({ source, target, weight }) => ({ source, target, weight }));
  const meta: Record<string, unknown> = {
    format: 'paper',
    nodeIds: keys,
    nodeRegions: regions,
    fiberLengthMean: sorted.map((e) => e.mean),
    fiberLengthStd: sorted.map((e) => e.std),
    selfLoops: selfLoops(edges),
    asymmetricPairs: asymmetric,
  };
  return { nodes, edges, meta };
}
