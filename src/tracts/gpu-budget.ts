// A tract layer kept within a GPU memory budget: the packed tracts are in fraction-hash order
// (fibre-geometry.ts), so the first k of them are a uniform random subset that does not depend on the
// budget's size (a larger budget keeps a superset), and their buffers are prefixes of the packed ones.
import { FIBRE_VERTEX_BYTES, PADDING_VERTICES, type FibreGeometry } from './fibre-geometry.js';
import type { GpuBudget } from './tract-layer-style.js';

/** What the byte count reads of a packed layer (its starts survive when the packed arrays are dropped). */
type BudgetGeometry = Pick<FibreGeometry, 'vertexStarts' | 'simplifiedVertexStarts' | 'lineStarts' | 'simplifiedStarts' | 'scalarInfo' | 'tractCount'>;

/** Bytes a vertex takes in WebGL2's texture copy for pulled segments (wide lines, tubes): fibre-pass.ts. */
const PULLED_TEXTURE_BYTES_PER_VERTEX = 16;
/** The automatic budget: 1 GiB, or a quarter of the device's memory (navigator.deviceMemory) when smaller. */
export const DEFAULT_GPU_BUDGET_MB = 1024;

/** The budget `gpu-memory-budget` = `mb` means (0: automatic), in bytes. */
export function gpuBudgetBytes(mb: number, deviceMemoryGiB?: number): number {
  if (mb > 0) return mb * 2 ** 20;
  const device = deviceMemoryGiB && deviceMemoryGiB > 0 ? (deviceMemoryGiB * 1024) / 4 : Infinity;
  return Math.min(DEFAULT_GPU_BUDGET_MB, device) * 2 ** 20;
}

/**
 * GPU bytes of the first `tracts` tracts of a packed layer: the full and simplified vertex buffers
 * (12 B a vertex, with their padding), their scalars, both index buffers, a selection byte per vertex
 * and, when `pulled` (WebGL2 wide lines and tubes), the texture copy of the vertices those draw.
 */
export function fibreGpuBytes(g: BudgetGeometry, tracts = g.tractCount, pulled = false): number {
  const full = g.vertexStarts[tracts]! + 2 * PADDING_VERTICES;
  const simplified = g.simplifiedVertexStarts[tracts]! + 2 * PADDING_VERTICES;
  // NOTE: scalars are packed exactly when there is a scalar colouring (scalarInfo), which a packed
  // summary without its arrays still says.
  const perVertex = FIBRE_VERTEX_BYTES + (g.scalarInfo ? 4 : 0) + 1;
  const indices = 4 * (g.lineStarts[tracts]! + g.simplifiedStarts[tracts]!);
  return (full + simplified) * perVertex + indices + (pulled ? (full + simplified) * PULLED_TEXTURE_BYTES_PER_VERTEX : 0);
}

/** Most tracts (a prefix in fraction-hash order) whose buffers fit `budgetBytes`. */
export function tractsWithinBudget(g: BudgetGeometry, budgetBytes: number, pulled = false): number {
  if (fibreGpuBytes(g, g.tractCount, pulled) <= budgetBytes) return g.tractCount;
  let lo = 0;
  let hi = g.tractCount;
  while (lo < hi) {
    const mid = (lo + hi + 1) >>> 1;
    if (fibreGpuBytes(g, mid, pulled) <= budgetBytes) lo = mid;
    else hi = mid - 1;
  }
  return lo;
}

/** The first `tracts` tracts of a packed layer as a packed layer of their own (the arrays are copies or views of the prefix). */
export function geometryPrefix(g: FibreGeometry, tracts: number): FibreGeometry {
  if (tracts >= g.tractCount) return g;
  const full = g.vertexStarts[tracts]!;
  const simplified = g.simplifiedVertexStarts[tracts]!;
  return {
    ...g,
    vertices: paddedPrefix(g.vertices, full, FIBRE_VERTEX_BYTES),
    vertexCount: full + 2 * PADDING_VERTICES,
    lineIndices: g.lineIndices.slice(0, g.lineStarts[tracts]),
    simplifiedLines: g.simplifiedLines.slice(0, g.simplifiedStarts[tracts]),
    tractHashes: g.tractHashes.slice(0, tracts),
    lineStarts: g.lineStarts.slice(0, tracts + 1),
    simplifiedStarts: g.simplifiedStarts.slice(0, tracts + 1),
    vertexStarts: g.vertexStarts.slice(0, tracts + 1),
    simplifiedVertices: paddedPrefix(g.simplifiedVertices, simplified, FIBRE_VERTEX_BYTES),
    simplifiedVertexStarts: g.simplifiedVertexStarts.slice(0, tracts + 1),
    simplifiedScalars: g.simplifiedScalars ? paddedPrefix(g.simplifiedScalars, simplified, 1) : null,
    scalars: g.scalars ? paddedPrefix(g.scalars, full, 1) : null,
    tractCount: tracts,
    lengthsMm: g.lengthsMm.slice(0, tracts),
    sourceStreamline: g.sourceStreamline.slice(0, tracts),
  };
}

/**
 * The first tracts of a packed layer that fit `budget`, as a packed layer of their own that says what
 * it was cut from (`budgetCut`); the layer itself when all of it fits. Cutting where the tracts are
 * packed (the parse worker) keeps the rest from ever reaching the page.
 */
export function cutToBudget(g: FibreGeometry, budget: GpuBudget): FibreGeometry {
  const kept = tractsWithinBudget(g, budget.bytes, budget.pulled);
  return kept < g.tractCount ? { ...geometryPrefix(g, kept), budgetCut: { of: g.tractCount, budget } } : g;
}

/** The padding, `vertices` vertices of `stride` elements, and the end padding as the packer writes it. */
function paddedPrefix<T extends Uint8Array | Float32Array>(array: T, vertices: number, stride: number): T {
  const head = (PADDING_VERTICES + vertices) * stride;
  const out = array.slice(0, head + PADDING_VERTICES * stride) as T;
  // The end padding: the packed buffer's own last vertex (its padding).
  out.set(array.subarray(array.length - PADDING_VERTICES * stride) as never, head);
  return out;
}
