// A tract layer within a GPU memory budget (src/tracts/gpu-budget.ts): the bytes its buffers take, the
// most tracts that fit, and the packed prefix uploaded instead of the whole, on the fornix with its
// per-point scalars (packed with a scalar colouring).
import assert from 'node:assert/strict';
import { test } from 'node:test';
import { parseTrk } from '../../../src/loaders/trk.js';
import { FIBRE_VERTEX_BYTES, PADDING_VERTICES, vertexSelection, type FibreGeometry } from '../../../src/tracts/fibre-geometry.js';
import { DEFAULT_GPU_BUDGET_MB, cutToBudget, fibreGpuBytes, geometryPrefix, gpuBudgetBytes, tractsWithinBudget } from '../../../src/tracts/gpu-budget.js';
import { DEFAULT_TRACT_STYLE, applyTractAttributes, packingOf } from '../../../src/tracts/tract-layer-style.js';
import { packTracts } from '../../../src/tracts/tract-style.js';
import { readShared } from '../../helpers/shared-data.js';

const tracts = parseTrk(readShared('tracts/fornix_scalars.trk'));
const scalarName = Object.keys(tracts.dataPerPoint ?? {})[0]!;
const style = applyTractAttributes(DEFAULT_TRACT_STYLE, { color: `dpv:${scalarName}` }).style;
const packed: FibreGeometry = packTracts(tracts, packingOf(style)).geometry;

test('the whole layer\'s bytes: both vertex buffers at 12 B + a 4 B scalar + a selection byte a vertex, both index buffers, the pulled copy', () => {
  assert.ok(packed.scalars && packed.tractCount > 100);
  const vertices = packed.vertices.byteLength / FIBRE_VERTEX_BYTES + packed.simplifiedVertices.byteLength / FIBRE_VERTEX_BYTES;
  const indices = 4 * (packed.lineIndices.length + packed.simplifiedLines.length);
  assert.equal(fibreGpuBytes(packed), vertices * 17 + indices);
  assert.equal(fibreGpuBytes(packed, packed.tractCount, true), vertices * 33 + indices);
  assert.equal(fibreGpuBytes(packed, 0), 4 * PADDING_VERTICES * 17);
});

test('tractsWithinBudget: the most tracts whose bytes fit, for budgets across the range', () => {
  const whole = fibreGpuBytes(packed);
  assert.equal(tractsWithinBudget(packed, whole), packed.tractCount);
  for (const share of [0.9, 0.5, 0.1, 0.01]) {
    const budget = Math.floor(whole * share);
    const k = tractsWithinBudget(packed, budget);
    assert.ok(fibreGpuBytes(packed, k) <= budget, `${share}`);
    assert.ok(k === packed.tractCount || fibreGpuBytes(packed, k + 1) > budget, `${share}: one more would fit`);
  }
  // The pulled copy costs more: fewer tracts.
  assert.ok(tractsWithinBudget(packed, whole, true) < packed.tractCount);
  assert.equal(tractsWithinBudget(packed, 0), 0);
});

test('geometryPrefix: the first k tracts\' buffers, padded as packed; its bytes are those counted; selection bytes follow it', () => {
  const k = 57;
  const prefix = geometryPrefix(packed, k);
  assert.equal(prefix.tractCount, k);
  const full = packed.vertexStarts[k]!;
  assert.equal(prefix.vertexCount, full + 2 * PADDING_VERTICES);
  assert.deepStrictEqual(prefix.vertices.subarray(0, (full + PADDING_VERTICES) * FIBRE_VERTEX_BYTES), packed.vertices.subarray(0, (full + PADDING_VERTICES) * FIBRE_VERTEX_BYTES));
  assert.deepStrictEqual(prefix.vertices.subarray(-FIBRE_VERTEX_BYTES), packed.vertices.subarray(-FIBRE_VERTEX_BYTES));
  assert.equal(prefix.vertices.length, prefix.vertexCount * FIBRE_VERTEX_BYTES);
  assert.ok(Number.isNaN(prefix.scalars!.at(-1)!) === Number.isNaN(packed.scalars!.at(-1)!));
  assert.deepStrictEqual(prefix.lineIndices, packed.lineIndices.slice(0, packed.lineStarts[k]));
  assert.deepStrictEqual(prefix.simplifiedLines, packed.simplifiedLines.slice(0, packed.simplifiedStarts[k]));
  assert.equal(Math.max(...prefix.lineIndices) < full, true);
  assert.deepStrictEqual(prefix.sourceStreamline, packed.sourceStreamline.slice(0, k));
  assert.deepStrictEqual(prefix.tractHashes, packed.tractHashes.slice(0, k));
  assert.equal(prefix.simplifiedVertices.length, (packed.simplifiedVertexStarts[k]! + 2 * PADDING_VERTICES) * FIBRE_VERTEX_BYTES);
  assert.equal(fibreGpuBytes(prefix), fibreGpuBytes(packed, k));
  const everything = new Uint8Array(tracts.offsets.length - 1).fill(1);
  assert.equal(vertexSelection(prefix, prefix.vertexStarts, everything).length, prefix.vertexCount);
  assert.equal(geometryPrefix(packed, packed.tractCount), packed);
});

test('cutToBudget (packing with a budget, as the parse worker does): the prefix that fits, saying what it was cut from', () => {
  const whole = fibreGpuBytes(packed);
  const budget = { bytes: Math.floor(whole * 0.3), pulled: false };
  const kept = tractsWithinBudget(packed, budget.bytes);
  const cut = packTracts(tracts, { ...packingOf(style), budget }).geometry;
  assert.deepEqual(cut.budgetCut, { of: packed.tractCount, budget });
  assert.equal(cut.tractCount, kept);
  const prefix = geometryPrefix(packed, kept);
  for (const key of ['vertices', 'lineIndices', 'simplifiedLines', 'simplifiedVertices', 'scalars', 'tractHashes', 'vertexStarts', 'sourceStreamline'] as const) {
    assert.deepEqual(cut[key], prefix[key], key);
  }
  assert.ok(fibreGpuBytes(cut) <= budget.bytes);
  // The pulled copy counts: fewer kept for the same bytes.
  assert.ok(cutToBudget(packed, { ...budget, pulled: true }).tractCount < kept);
  // All of it fits: the packed layer itself, no cut said.
  assert.equal(cutToBudget(packed, { bytes: whole, pulled: false }), packed);
});

test('gpuBudgetBytes: MB as given; 0 is 1024 MB, or a quarter of the device memory when smaller', () => {
  assert.equal(gpuBudgetBytes(300), 300 * 2 ** 20);
  assert.equal(gpuBudgetBytes(0), DEFAULT_GPU_BUDGET_MB * 2 ** 20);
  assert.equal(gpuBudgetBytes(0, 8), 1024 * 2 ** 20);
  assert.equal(gpuBudgetBytes(0, 2), 512 * 2 ** 20);
});
