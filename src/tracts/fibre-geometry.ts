import type { GpuBudget } from './tract-layer-style.js';
import type { Tractogram } from '../loaders/types.js';
import { fractionHash, randomTractColour } from './tract-hash.js';

/** Bytes per fibre vertex: uint16 x, y, z, length (normalised) + uint8 r, g, b, flags. */
export const FIBRE_VERTEX_BYTES = 12;
/** Flags in a vertex's fourth colour byte: the first and the last point of its tract. */
export const VERTEX_FIRST = 1;
export const VERTEX_LAST = 2;
/**
 * Padding vertices before the first and after the last tract: the shaders read each vertex's
 * neighbours through attributes offset by one vertex (an attribute cannot start before the buffer),
 * so the buffer's first and last vertex are never drawn. Indices count from the first real vertex:
 * index i is buffer vertex i + PADDING_VERTICES.
 */
export const PADDING_VERTICES = 1;
/** A vertex's selection byte: its tract is selected (drawn as usual), or not (hidden or dimmed). */
export const VERTEX_SELECTED = 255;
/** Largest value of a normalised uint16. */
const UINT16_MAX = 65535;
/**
 * Segments a viewer's first interactive draft (while the user drags) draws: the fibre pass costs per
 * segment (about 1 µs on SwiftShader here), so a draft draws the first tracts of the simplified buffer (a
 * uniform random subset: tracts are stored in fraction-hash order) within a budget of segments, which
 * later drafts fit to their time (src/element/drafts.ts, DraftPolicy).
 */
export const DRAFT_SEGMENT_BUDGET = 50_000;
/**
 * Most a simplified tract strays from the full one, in mm (Douglas-Peucker on the tract's points): the
 * simplified index buffer is drawn only where a pixel spans at least 2 × this, so it moves no line by
 * more than half a pixel.
 */
export const FIBRE_SIMPLIFY_MM = 0.1;
/** Quantiles of the default range of a scalar colouring (the 2nd to the 98th percentile). */
const DEFAULT_RANGE_QUANTILES = [0.02, 0.98] as const;
/** Values sampled for those quantiles at most (evenly spaced over the array). */
const QUANTILE_SAMPLES = 200_000;

/**
 * Tracts packed for the GPU: one interleaved vertex buffer (12 bytes a vertex), positions quantised
 * to 16 bits inside the tracts' bounding box, the tract's length per vertex (16 bits of `maxLengthMm`)
 * so the minimum-length filter runs in the vertex shader, a baked colour (the paper's |end - start|,
 * or a random one per streamline), and first/last flags.
 *
 * Tracts are stored in the order of their fraction hash (tract-hash.ts): every subset `fraction` and
 * `max-tracts` ask for, and the interactive draft, is a prefix of the buffers, so those settings pick
 * a draw count and upload nothing.
 */
export interface FibreGeometry {
  vertices: Uint8Array;
  /** Vertices in the buffer, the two padding vertices included. */
  vertexCount: number;
  /** LINES indices, two per segment, counted from the first real vertex (LINE_STRIP with primitive restart drew 20 % slower here). */
  lineIndices: Uint32Array;
  /** LINES indices of the tracts simplified to FIBRE_SIMPLIFY_MM, over the same vertices. */
  simplifiedLines: Uint32Array;
  /** Per drawn tract, in buffer order: its fraction hash in [0, 1), ascending. */
  tractHashes: Float32Array;
  /** Where each drawn tract's indices start in lineIndices and simplifiedLines, and its first vertex as an index (tractCount + 1 entries each). */
  lineStarts: Uint32Array;
  simplifiedStarts: Uint32Array;
  vertexStarts: Uint32Array;
  /**
   * The simplified tracts' kept vertices one after another (padded like `vertices`), for the shapes
   * drawn per segment from consecutive vertices (wide lines, tubes): with `simplifiedVertexStarts`
   * (tractCount + 1 entries, index space) and their scalars.
   */
  simplifiedVertices: Uint8Array;
  simplifiedVertexStarts: Uint32Array;
  simplifiedScalars: Float32Array | null;
  /** Per vertex (padding included): the raw value of a scalar colouring, or null. */
  scalars: Float32Array | null;
  /** What the scalars are, for the colour bar and the default range. */
  scalarInfo: ScalarInfo | null;
  /** RAS+ mm corner and size of the quantisation box. */
  boxMin: [number, number, number];
  boxSize: [number, number, number];
  maxLengthMm: number;
  /** Tracts drawn (those with at least two finite points), their lengths in mm and source streamlines, in buffer order. */
  tractCount: number;
  lengthsMm: Float32Array;
  sourceStreamline: Uint32Array;
  /** Set when these are the first tracts of a packing cut to a GPU memory budget (src/tracts/gpu-budget.ts, cutToBudget). */
  budgetCut?: BudgetCut;
}

/** What a packing cut to a GPU memory budget kept: `tractCount` of the `of` tracts it packed, for `budget`. */
export interface BudgetCut {
  of: number;
  budget: GpuBudget;
}

/** A scalar colouring's values, summarised. */
export interface ScalarInfo {
  /** The array's name as the colour bar shows it, e.g. "dps:sift2_weight". */
  name: string;
  perPoint: boolean;
  min: number;
  max: number;
  /** The default colour range: the 2nd and the 98th percentile. */
  low: number;
  high: number;
}

/**
 * How tracts are coloured in the packed buffers: the paper's |end - start| per tract (`direction`;
 * also what CSS-colour and local modes pack, the shader colours those itself), a fixed random colour
 * per streamline, or a scalar per streamline or per point (its first component) that the shader maps
 * through a colour map.
 */
export type TractColouring =
  | { kind: 'direction' }
  | { kind: 'random' }
  | { kind: 'scalar'; name: string; values: Float32Array; components: number; perPoint: boolean };

export interface FibreGeometryOptions {
  colouring?: TractColouring;
  /** Streamlines to draw (1) or leave out (0), by index; all when absent (TRX groups). */
  include?: Uint8Array | null;
}

/** Packs a tractogram; non-finite points are dropped and tracts left with fewer than two points are skipped. */
export function buildFibreGeometry(tracts: Tractogram, options: FibreGeometryOptions = {}): FibreGeometry {
  const { points, offsets } = tracts;
  const streamlines = Math.max(0, offsets.length - 1);
  const include = options.include ?? null;
  const colouring = options.colouring ?? { kind: 'direction' };
  // A selection read alone (a TRX's groups) hashes by the file's indices: it draws as from the whole file.
  const fileIndices = tracts.fileIndices;
  const hashOf = fileIndices ? (s: number) => fractionHash(fileIndices[s]!) : fractionHash;
  const finite = (p: number) =>
    Number.isFinite(points[3 * p]!) && Number.isFinite(points[3 * p + 1]!) && Number.isFinite(points[3 * p + 2]!);

  // Pass 1: bounding box, counts and lengths.
  const min = [Infinity, Infinity, Infinity];
  const max = [-Infinity, -Infinity, -Infinity];
  const lengths = new Float32Array(streamlines);
  const finiteCount = new Uint32Array(streamlines);
  let drawnPoints = 0;
  let tractCount = 0;
  let maxLength = 0;
  for (let s = 0; s < streamlines; s++) {
    if (include && !include[s]) continue;
    let previous = -1;
    let length = 0;
    let count = 0;
    for (let p = offsets[s]!; p < offsets[s + 1]!; p++) {
      if (!finite(p)) continue;
      for (let a = 0; a < 3; a++) {
        const v = points[3 * p + a]!;
        if (v < min[a]!) min[a] = v;
        if (v > max[a]!) max[a] = v;
      }
      if (previous >= 0) {
        // NOTE: Math.hypot is several times slower than sqrt in V8; this loop runs once per point.
        const dx = points[3 * p]! - points[3 * previous]!;
        const dy = points[3 * p + 1]! - points[3 * previous + 1]!;
        const dz = points[3 * p + 2]! - points[3 * previous + 2]!;
        length += Math.sqrt(dx * dx + dy * dy + dz * dz);
      }
      previous = p;
      count++;
    }
    finiteCount[s] = count;
    lengths[s] = length;
    if (count >= 2) {
      drawnPoints += count;
      tractCount++;
      if (length > maxLength) maxLength = length;
    }
  }
  if (tractCount === 0) {
    min.fill(0);
    max.fill(0);
  }
  const boxMin = min as [number, number, number];
  const boxSize = [0, 1, 2].map((a) => Math.max(max[a]! - min[a]!, 1e-6)) as [number, number, number];
  const maxLengthMm = Math.max(maxLength, 1e-6);
  const order = fractionOrder(finiteCount, tractCount, hashOf);

  // Pass 2: interleaved vertices (tracts in hash order) and line indices.
  const vertexCount = drawnPoints + 2 * PADDING_VERTICES;
  const vertices = new Uint8Array(vertexCount * FIBRE_VERTEX_BYTES);
  const words = new Uint16Array(vertices.buffer);
  const lineIndices = new Uint32Array(2 * (drawnPoints - tractCount));
  const lengthsMm = new Float32Array(tractCount);
  const sourceStreamline = new Uint32Array(tractCount);
  const tractHashes = new Float32Array(tractCount);
  const lineStarts = new Uint32Array(tractCount + 1);
  const simplifiedStarts = new Uint32Array(tractCount + 1);
  const vertexStarts = new Uint32Array(tractCount + 1);
  const scalars = colouring.kind === 'scalar' ? new Float32Array(vertexCount).fill(Number.NaN) : null;
  let v = PADDING_VERTICES;
  let index = 0;
  const simplifier = new PolylineSimplifier(points, FIBRE_SIMPLIFY_MM);
  const scale = boxSize.map((size) => UINT16_MAX / size);
  for (let tract = 0; tract < tractCount; tract++) {
    const s = order[tract]!;
    const firstVertex = v;
    lineStarts[tract] = index;
    simplifiedStarts[tract] = simplifier.length;
    vertexStarts[tract] = firstVertex - PADDING_VERTICES;
    let first = -1;
    let last = -1;
    for (let p = offsets[s]!; p < offsets[s + 1]!; p++) {
      if (!finite(p)) continue;
      if (first < 0) first = p;
      last = p;
    }
    const colour = colouring.kind === 'random' ? randomTractColour(fileIndices ? fileIndices[s]! : s) : tractColour(points, first, last);
    const lengthWord = Math.round((lengths[s]! / maxLengthMm) * UINT16_MAX);
    const streamlineValue = colouring.kind === 'scalar' && !colouring.perPoint ? colouring.values[s * colouring.components]! : Number.NaN;
    for (let p = offsets[s]!; p < offsets[s + 1]!; p++) {
      if (!finite(p)) continue;
      const w = v * (FIBRE_VERTEX_BYTES / 2);
      // Values are in 0..65535: adding 0.5 and truncating is Math.round, faster.
      words[w] = ((points[3 * p]! - boxMin[0]) * scale[0]! + 0.5) | 0;
      words[w + 1] = ((points[3 * p + 1]! - boxMin[1]) * scale[1]! + 0.5) | 0;
      words[w + 2] = ((points[3 * p + 2]! - boxMin[2]) * scale[2]! + 0.5) | 0;
      words[w + 3] = lengthWord;
      const b = v * FIBRE_VERTEX_BYTES + 8;
      vertices[b] = colour[0];
      vertices[b + 1] = colour[1];
      vertices[b + 2] = colour[2];
      vertices[b + 3] = (p === first ? VERTEX_FIRST : 0) | (p === last ? VERTEX_LAST : 0);
      if (scalars && colouring.kind === 'scalar') scalars[v] = colouring.perPoint ? colouring.values[p * colouring.components]! : streamlineValue;
      simplifier.add(p);
      if (v > firstVertex) {
        lineIndices[index++] = v - 1 - PADDING_VERTICES;
        lineIndices[index++] = v - PADDING_VERTICES;
      }
      v++;
    }
    simplifier.endTract(firstVertex - PADDING_VERTICES);
    lengthsMm[tract] = lengths[s]!;
    sourceStreamline[tract] = s;
    tractHashes[tract] = hashOf(s);
  }
  lineStarts[tractCount] = index;
  simplifiedStarts[tractCount] = simplifier.length;
  vertexStarts[tractCount] = v - PADDING_VERTICES;
  const simplifiedLines = simplifier.lines();
  const consecutive = consecutiveVertices(vertices, scalars, simplifiedLines, simplifiedStarts, tractCount);
  return {
    vertices,
    vertexCount,
    lineIndices,
    simplifiedLines,
    simplifiedVertices: consecutive.vertices,
    simplifiedVertexStarts: consecutive.starts,
    simplifiedScalars: consecutive.scalars,
    tractHashes,
    lineStarts,
    simplifiedStarts,
    vertexStarts,
    scalars,
    scalarInfo: colouring.kind === 'scalar' ? scalarSummary(colouring, scalars!) : null,
    boxMin,
    boxSize,
    maxLengthMm,
    tractCount,
    lengthsMm,
    sourceStreamline,
  };
}

/**
 * The vertices that simplified LINES indices use, tract after tract, one after another (and padded
 * by a vertex at each end): a tract's kept vertices are its first segment's start, then every
 * segment's end (the simplified segments of a tract chain up).
 */
function consecutiveVertices(
  vertices: Uint8Array,
  scalars: Float32Array | null,
  lines: Uint32Array,
  lineStarts: Uint32Array,
  tractCount: number,
): { vertices: Uint8Array; starts: Uint32Array; scalars: Float32Array | null } {
  const kept = lines.length / 2 + tractCount;
  const out = new Uint8Array((kept + 2 * PADDING_VERTICES) * FIBRE_VERTEX_BYTES);
  const outScalars = scalars ? new Float32Array(kept + 2 * PADDING_VERTICES).fill(Number.NaN) : null;
  const starts = new Uint32Array(tractCount + 1);
  let k = 0;
  const copy = (index: number) => {
    const from = (index + PADDING_VERTICES) * FIBRE_VERTEX_BYTES;
    out.set(vertices.subarray(from, from + FIBRE_VERTEX_BYTES), (k + PADDING_VERTICES) * FIBRE_VERTEX_BYTES);
    if (outScalars && scalars) outScalars[k + PADDING_VERTICES] = scalars[index + PADDING_VERTICES]!;
    k++;
  };
  for (let t = 0; t < tractCount; t++) {
    starts[t] = k;
    const first = lineStarts[t]!;
    const end = lineStarts[t + 1]!;
    if (end > first) copy(lines[first]!);
    for (let i = first; i < end; i += 2) copy(lines[i + 1]!);
  }
  starts[tractCount] = k;
  return { vertices: out, starts, scalars: outScalars };
}

/**
 * The drawn streamlines (those with at least two finite points) in ascending fraction hash (ties by
 * index). NOTE: sorting numbers without a comparator is several times faster in V8, so each key
 * packs a 24-bit hash above a 24-bit index (exact in float64); past 2^24 streamlines the hash breaks
 * the ties of a comparator sort instead.
 */
function fractionOrder(finiteCount: Uint32Array, tractCount: number, hashOf: (s: number) => number): Uint32Array {
  const order = new Uint32Array(tractCount);
  const streamlines = finiteCount.length;
  if (streamlines <= 1 << 24) {
    const keys = new Float64Array(tractCount);
    let k = 0;
    for (let s = 0; s < streamlines; s++) if (finiteCount[s]! >= 2) keys[k++] = Math.floor(hashOf(s) * (1 << 24)) * (1 << 24) + s;
    keys.sort();
    for (let i = 0; i < tractCount; i++) order[i] = keys[i]! % (1 << 24);
    return order;
  }
  let k = 0;
  for (let s = 0; s < streamlines; s++) if (finiteCount[s]! >= 2) order[k++] = s;
  return order.sort((a, b) => hashOf(a) - hashOf(b) || a - b);
}

/** The range and default range of a scalar colouring's values (NaN ignored). */
function scalarSummary(colouring: Extract<TractColouring, { kind: 'scalar' }>, scalars: Float32Array): ScalarInfo {
  const { values, components } = colouring;
  const rows = Math.floor(values.length / components);
  let min = Infinity;
  let max = -Infinity;
  for (let r = 0; r < rows; r++) {
    const value = values[r * components]!;
    if (value < min) min = value;
    if (value > max) max = value;
  }
  // Quantiles of the values as drawn (per vertex), from an even sample.
  const stride = Math.max(1, Math.floor(scalars.length / QUANTILE_SAMPLES));
  const sample: number[] = [];
  for (let i = 0; i < scalars.length; i += stride) if (Number.isFinite(scalars[i]!)) sample.push(scalars[i]!);
  const sorted = Float64Array.from(sample).sort();
  const quantile = (q: number) => (sorted.length ? sorted[Math.min(sorted.length - 1, Math.round(q * (sorted.length - 1)))]! : Number.NaN);
  if (!(min <= max)) {
    min = 0;
    max = 1;
  }
  let low = quantile(DEFAULT_RANGE_QUANTILES[0]);
  let high = quantile(DEFAULT_RANGE_QUANTILES[1]);
  if (!(low < high)) {
    low = min;
    high = max > min ? max : min + 1;
  }
  return { name: colouring.name, perPoint: colouring.perPoint, min, max, low, high };
}

/** The paper's tract colour: |end - start| / ‖end - start‖ as 8-bit RGB; grey for a closed loop. */
export function tractColour(points: Float32Array, first: number, last: number): [number, number, number] {
  const d = [0, 1, 2].map((a) => Math.abs(points[3 * last + a]! - points[3 * first + a]!));
  const norm = Math.hypot(d[0]!, d[1]!, d[2]!);
  if (!(norm > 0)) return [128, 128, 128];
  return [Math.round((d[0]! / norm) * 255), Math.round((d[1]! / norm) * 255), Math.round((d[2]! / norm) * 255)];
}

/**
 * One byte per vertex of a vertex buffer (its padding included, which stays 0): VERTEX_SELECTED where
 * `selected[sourceStreamline[tract]]` is nonzero for the vertex's tract, else 0. `vertexStarts` is the
 * buffer's (tractCount + 1 entries, index space: the full or the simplified vertices).
 */
export function vertexSelection(
  geometry: Pick<FibreGeometry, 'sourceStreamline' | 'tractCount'>,
  vertexStarts: Uint32Array,
  selected: Uint8Array,
): Uint8Array {
  const { sourceStreamline, tractCount } = geometry;
  const bytes = new Uint8Array(vertexStarts[tractCount]! + 2 * PADDING_VERTICES);
  for (let tract = 0; tract < tractCount; tract++) {
    if (selected[sourceStreamline[tract]!]) bytes.fill(VERTEX_SELECTED, vertexStarts[tract]! + PADDING_VERTICES, vertexStarts[tract + 1]! + PADDING_VERTICES);
  }
  return bytes;
}

/**
 * Tracts shown of a packed set for `fraction` (0-1) and `maxTracts`: the tracts are in ascending
 * fraction hash, so the subset is the first ones, those with hash < fraction, at most maxTracts.
 */
export function tractsShown(geometry: Pick<FibreGeometry, 'tractHashes' | 'tractCount'>, fraction: number, maxTracts: number): number {
  const hashes = geometry.tractHashes;
  let lo = 0;
  let hi = geometry.tractCount;
  const f = Math.min(1, Math.max(0, fraction));
  if (f < 1) {
    while (lo < hi) {
      const mid = (lo + hi) >>> 1;
      if (hashes[mid]! < f) lo = mid + 1;
      else hi = mid;
    }
  } else {
    lo = geometry.tractCount;
  }
  return Math.min(lo, Math.max(0, Math.floor(maxTracts)));
}

/** Tracts a frame draws of a layer: those shown, in an interactive draft those that fit its segments (draftTracts). */
export function tractsInFrame(state: { tractsShown: number; draft: boolean; draftTracts: number }): number {
  return state.draft ? Math.min(state.tractsShown, state.draftTracts) : state.tractsShown;
}

/**
 * A refined frame with `tract-detail="auto"` draws at most the first tracts (in fraction-hash order: a
 * uniform random subset, so the density of every bundle keeps its proportions) whose summed length,
 * projected, covers the tracts' area on screen this many times over. Beyond that the pixels are
 * saturated: each is covered by hundreds of lines, the nearest of which it shows.
 */
export const SATURATION_OVERDRAW = 256;

/** Running sums of the tracts' lengths (tractCount + 1 entries, mm): what saturatedTracts searches. */
export function lengthSums(lengthsMm: Float32Array): Float64Array {
  const sums = new Float64Array(lengthsMm.length + 1);
  for (let i = 0; i < lengthsMm.length; i++) sums[i + 1] = sums[i]! + lengthsMm[i]!;
  return sums;
}

/** Most of the first `shown` tracts whose summed length (from lengthSums) is at most `budgetMm`; at least one. */
export function saturatedTracts(sums: Float64Array, shown: number, budgetMm: number): number {
  if (!(sums[shown]! > budgetMm)) return shown;
  let lo = 1;
  let hi = shown;
  while (lo < hi) {
    const mid = (lo + hi + 1) >>> 1;
    if (sums[mid]! <= budgetMm) lo = mid;
    else hi = mid - 1;
  }
  return lo;
}

/** Tracts of the simplified buffer an interactive draft draws: as many as fit `segments` segments. */
export function draftTracts(geometry: Pick<FibreGeometry, 'simplifiedStarts' | 'tractCount'>, segments = DRAFT_SEGMENT_BUDGET): number {
  const starts = geometry.simplifiedStarts;
  let lo = 0;
  let hi = geometry.tractCount;
  while (lo < hi) {
    const mid = (lo + hi + 1) >>> 1;
    if (starts[mid]! / 2 <= segments) lo = mid;
    else hi = mid - 1;
  }
  return lo;
}

/** A run of 16-bit line indices relative to `baseVertex`. */
export interface IndexChunk {
  baseVertex: number;
  /** First index of the chunk in the shared index array. */
  firstIndex: number;
  count: number;
}

/**
 * LINES indices as 16-bit values in chunks of at most 65536 vertices each, for WebGL1 devices
 * without OES_element_index_uint: each chunk is drawn with the attributes offset to its base vertex.
 */
export function lineChunks16(lines: Uint32Array): { indices: Uint16Array; chunks: IndexChunk[] } {
  const indices = new Uint16Array(lines.length);
  const chunks: IndexChunk[] = [];
  let current: IndexChunk | null = null;
  for (let i = 0; i < lines.length; i += 2) {
    const a = lines[i]!;
    const b = lines[i + 1]!;
    if (!current || Math.max(a, b) - current.baseVertex > 0xffff) {
      current = { baseVertex: Math.min(a, b), firstIndex: i, count: 0 };
      chunks.push(current);
    }
    indices[i] = a - current.baseVertex;
    indices[i + 1] = b - current.baseVertex;
    current.count += 2;
  }
  return { indices, chunks };
}

/**
 * Douglas-Peucker simplification of each tract in turn (points in mm), collecting LINES indices
 * between the kept vertices. A tract's vertices are consecutive in the vertex buffer, so kept point
 * k of a tract is vertex firstVertex + k.
 */
class PolylineSimplifier {
  private tract: Uint32Array = new Uint32Array(256);
  private count = 0;
  private out: Uint32Array = new Uint32Array(1024);
  /** Indices collected so far. */
  length = 0;

  constructor(
    private readonly points: Float32Array,
    private readonly toleranceMm: number,
  ) {}

  /** Adds source point `p` to the current tract. */
  add(p: number): void {
    this.tract = roomFor(this.tract, this.count + 1);
    this.tract[this.count++] = p;
  }

  /** Simplifies the current tract (its first vertex is `firstVertex`) and starts the next one. */
  endTract(firstVertex: number): void {
    const n = this.count;
    const kept = keptPoints(this.points, this.tract.subarray(0, n), this.toleranceMm * this.toleranceMm);
    let previous = -1;
    for (let k = 0; k < n; k++) {
      if (!kept[k]) continue;
      if (previous >= 0) this.push(firstVertex + previous, firstVertex + k);
      previous = k;
    }
    this.count = 0;
  }

  lines(): Uint32Array {
    return this.out.slice(0, this.length);
  }

  private push(a: number, b: number): void {
    this.out = roomFor(this.out, this.length + 2);
    this.out[this.length++] = a;
    this.out[this.length++] = b;
  }
}

/** `array`, or a copy twice as long (or more) when it has fewer than `needed` entries. */
function roomFor(array: Uint32Array, needed: number): Uint32Array {
  if (needed <= array.length) return array;
  const grown = new Uint32Array(Math.max(needed, array.length * 2));
  grown.set(array);
  return grown;
}

/** Which points of a polyline (indices into `points`, x y z per point) Douglas-Peucker keeps at a squared tolerance. */
export function keptPoints(points: Float32Array, tract: ArrayLike<number>, toleranceSq: number): Uint8Array {
  const n = tract.length;
  const kept = new Uint8Array(n);
  if (n === 0) return kept;
  kept[0] = 1;
  kept[n - 1] = 1;
  const stack: number[] = [0, n - 1];
  while (stack.length) {
    const last = stack.pop()!;
    const first = stack.pop()!;
    if (last - first < 2) continue;
    const a = 3 * tract[first]!;
    const b = 3 * tract[last]!;
    const ax = points[a]!;
    const ay = points[a + 1]!;
    const az = points[a + 2]!;
    const dx = points[b]! - ax;
    const dy = points[b + 1]! - ay;
    const dz = points[b + 2]! - az;
    const lengthSq = dx * dx + dy * dy + dz * dz;
    let worst = -1;
    let worstSq = toleranceSq;
    for (let k = first + 1; k < last; k++) {
      const c = 3 * tract[k]!;
      const px = points[c]! - ax;
      const py = points[c + 1]! - ay;
      const pz = points[c + 2]! - az;
      // Distance to the segment (not the infinite line): a tract that doubles back keeps its turn.
      const t = lengthSq > 0 ? Math.min(1, Math.max(0, (px * dx + py * dy + pz * dz) / lengthSq)) : 0;
      const ex = px - t * dx;
      const ey = py - t * dy;
      const ez = pz - t * dz;
      const distanceSq = ex * ex + ey * ey + ez * ez;
      if (distanceSq > worstSq) {
        worstSq = distanceSq;
        worst = k;
      }
    }
    if (worst < 0) continue;
    kept[worst] = 1;
    stack.push(first, worst, worst, last);
  }
  return kept;
}
