import { colormapRgb, type ColormapName } from '../colour/colormaps.js';
import { concatChunks } from '../loaders/concat.js';
import type { Tractogram } from '../loaders/types.js';

/** Scalar tract colours: blue (min) through white to red (max), as the surfaces' red-blue scale. */
const TRACT_SCALAR_COLORMAP: ColormapName = 'red-blue';
/** Bytes per fibre vertex: uint16 x, y, z, length (normalised) + uint8 r, g, b, pad. */
export const FIBRE_VERTEX_BYTES = 12;
/** Largest value of a normalised uint16. */
const UINT16_MAX = 65535;
/**
 * Segments drawn in an interactive draft (while the user drags): the fibre pass costs per segment
 * (about 0.5 µs on SwiftShader), so a draft shows every n-th tract, simplified, within this budget.
 */
export const DRAFT_SEGMENT_BUDGET = 50_000;
/**
 * Most a simplified tract strays from the full one, in mm (Douglas-Peucker on the tract's points): the
 * simplified index buffer is drawn only where a pixel spans at least 2 × this, so it moves no line by
 * more than half a pixel.
 */
export const FIBRE_SIMPLIFY_MM = 0.1;

/**
 * Tracts packed for the GPU: one interleaved vertex buffer (12 bytes a vertex), positions quantised
 * to 16 bits inside the tracts' bounding box, the tract's length per vertex (16 bits of `maxLengthMm`)
 * so the minimum-length filter runs in the vertex shader, and the paper's colour |end - start|
 * normalised per tract.
 */
export interface FibreGeometry {
  vertices: Uint8Array;
  vertexCount: number;
  /** LINES indices, two per segment (LINE_STRIP with primitive restart drew 20 % slower here). */
  lineIndices: Uint32Array;
  /** LINES indices of the tracts simplified to FIBRE_SIMPLIFY_MM, over the same vertices. */
  simplifiedLines: Uint32Array;
  /** Interactive drafts: the simplified segments of every n-th tract, at most DRAFT_SEGMENT_BUDGET of them. */
  draftLines: Uint32Array;
  /** RAS+ mm corner and size of the quantisation box. */
  boxMin: [number, number, number];
  boxSize: [number, number, number];
  maxLengthMm: number;
  /** Tracts drawn (those with at least two finite points) and their lengths in mm. */
  tractCount: number;
  lengthsMm: Float32Array;
  /** Index of the source streamline of each drawn tract. */
  sourceStreamline: Uint32Array;
}

/**
 * How tracts are coloured: the paper's |end - start| per tract, or a scalar per streamline (TRX dps)
 * or per point (dpv), its first component, from blue (min) through white to red (max).
 */
export type TractColouring =
  | { kind: 'direction' }
  | { kind: 'scalar'; values: Float32Array; components: number; perPoint: boolean; min: number; max: number };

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
  const finite = (p: number) =>
    Number.isFinite(points[3 * p]!) && Number.isFinite(points[3 * p + 1]!) && Number.isFinite(points[3 * p + 2]!);

  // Pass 1: bounding box, counts and lengths.
  const min = [Infinity, Infinity, Infinity];
  const max = [-Infinity, -Infinity, -Infinity];
  const lengths = new Float32Array(streamlines);
  const finiteCount = new Uint32Array(streamlines);
  let vertexCount = 0;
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
      vertexCount += count;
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

  // Pass 2: interleaved vertices and line indices.
  const vertices = new Uint8Array(vertexCount * FIBRE_VERTEX_BYTES);
  const words = new Uint16Array(vertices.buffer);
  const lineIndices = new Uint32Array(2 * (vertexCount - tractCount));
  const lengthsMm = new Float32Array(tractCount);
  const sourceStreamline = new Uint32Array(tractCount);
  let v = 0;
  let index = 0;
  let tract = 0;
  const simplifier = new PolylineSimplifier(points, FIBRE_SIMPLIFY_MM);
  const scale = boxSize.map((size) => UINT16_MAX / size);
  for (let s = 0; s < streamlines; s++) {
    if (finiteCount[s]! < 2) continue;
    const firstVertex = v;
    let first = -1;
    let last = -1;
    for (let p = offsets[s]!; p < offsets[s + 1]!; p++) {
      if (!finite(p)) continue;
      if (first < 0) first = p;
      last = p;
    }
    const colour = tractColour(points, first, last);
    if (colouring.kind === 'scalar' && !colouring.perPoint) scalarColour(colouring, s, colour);
    const lengthWord = Math.round((lengths[s]! / maxLengthMm) * UINT16_MAX);
    for (let p = offsets[s]!; p < offsets[s + 1]!; p++) {
      if (!finite(p)) continue;
      const w = v * (FIBRE_VERTEX_BYTES / 2);
      // Values are in 0..65535: adding 0.5 and truncating is Math.round, faster.
      words[w] = ((points[3 * p]! - boxMin[0]) * scale[0]! + 0.5) | 0;
      words[w + 1] = ((points[3 * p + 1]! - boxMin[1]) * scale[1]! + 0.5) | 0;
      words[w + 2] = ((points[3 * p + 2]! - boxMin[2]) * scale[2]! + 0.5) | 0;
      words[w + 3] = lengthWord;
      if (colouring.kind === 'scalar' && colouring.perPoint) scalarColour(colouring, p, colour);
      const b = v * FIBRE_VERTEX_BYTES + 8;
      vertices[b] = colour[0];
      vertices[b + 1] = colour[1];
      vertices[b + 2] = colour[2];
      vertices[b + 3] = 255;
      simplifier.add(p);
      if (v > firstVertex) {
        lineIndices[index++] = v - 1;
        lineIndices[index++] = v;
      }
      v++;
    }
    simplifier.endTract(firstVertex);
    lengthsMm[tract] = lengths[s]!;
    sourceStreamline[tract++] = s;
  }
  return {
    vertices,
    vertexCount,
    lineIndices,
    simplifiedLines: simplifier.lines(),
    draftLines: simplifier.draftLines(DRAFT_SEGMENT_BUDGET),
    boxMin,
    boxSize,
    maxLengthMm,
    tractCount,
    lengthsMm,
    sourceStreamline,
  };
}

/** Writes into `rgb` the colour of row `row` of a scalar colouring: blue - white - red over min..max, grey for NaN. */
function scalarColour(colouring: Extract<TractColouring, { kind: 'scalar' }>, row: number, rgb: [number, number, number]): void {
  const value = colouring.values[row * colouring.components]!;
  if (!Number.isFinite(value)) {
    rgb[0] = rgb[1] = rgb[2] = 128;
    return;
  }
  const span = colouring.max - colouring.min;
  const t = span > 0 ? (value - colouring.min) / span : 0.5;
  const mapped = colormapRgb(TRACT_SCALAR_COLORMAP, t);
  for (let c = 0; c < 3; c++) rgb[c] = Math.round(mapped[c]! * 255);
}

/** The paper's tract colour: |end - start| / ‖end - start‖ as 8-bit RGB; grey for a closed loop. */
export function tractColour(points: Float32Array, first: number, last: number): [number, number, number] {
  const d = [0, 1, 2].map((a) => Math.abs(points[3 * last + a]! - points[3 * first + a]!));
  const norm = Math.hypot(d[0]!, d[1]!, d[2]!);
  if (!(norm > 0)) return [128, 128, 128];
  return [Math.round((d[0]! / norm) * 255), Math.round((d[1]! / norm) * 255), Math.round((d[2]! / norm) * 255)];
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
  private length = 0;
  /** Where each tract's segments start in `out` (in indices), and the end. */
  private starts: number[] = [0];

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
    this.starts.push(this.length);
  }

  lines(): Uint32Array {
    return this.out.slice(0, this.length);
  }

  /** The simplified segments of every stride-th tract, the stride keeping them within `budget` segments. */
  draftLines(budget: number): Uint32Array {
    const stride = Math.max(1, Math.ceil(this.length / 2 / budget));
    if (stride === 1) return this.lines();
    const parts: Uint32Array[] = [];
    for (let t = 0; t + 1 < this.starts.length; t += stride) parts.push(this.out.subarray(this.starts[t]!, this.starts[t + 1]!));
    return parts.length > 0 ? concatChunks(parts) : new Uint32Array(0);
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
