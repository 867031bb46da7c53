import assert from 'node:assert/strict';
import { test } from 'node:test';
import { FIBRE_VERTEX_BYTES, STRIP_RESTART_INDEX, buildFibreGeometry, lineChunks16, lineIndicesFromStrips } from '../../../src/render/fibre-geometry.js';
import { parseTrk } from '../../../src/loaders/trk.js';
import type { Tractogram } from '../../../src/loaders/types.js';
import { readShared } from '../../helpers/shared-data.js';

function tracts(lines: number[][][]): Tractogram {
  const flat = lines.flat();
  const offsets = new Uint32Array(lines.length + 1);
  lines.forEach((l, i) => (offsets[i + 1] = offsets[i]! + l.length));
  return { points: new Float32Array(flat.flat()), offsets, header: {} };
}

test('packs 12 bytes a vertex: quantised position, length and the paper colour |end - start| normalised', () => {
  const g = buildFibreGeometry(tracts([
    [[0, 0, 0], [3, 0, 0], [3, 4, 0]], // length 7, end - start = (3, 4, 0)
    [[10, 10, 10], [10, 10, 20]], // length 10, along z
  ]));
  assert.equal(FIBRE_VERTEX_BYTES, 12);
  assert.equal(g.vertexCount, 5);
  assert.equal(g.vertices.byteLength, 5 * 12);
  assert.equal(g.tractCount, 2);
  assert.deepEqual(Array.from(g.lengthsMm), [7, 10]);
  assert.equal(g.maxLengthMm, 10);
  assert.deepEqual(g.boxMin, [0, 0, 0]);
  assert.deepEqual(g.boxSize, [10, 10, 20]);
  const words = new Uint16Array(g.vertices.buffer);
  // Vertex 2 = (3, 4, 0): 0.3, 0.4, 0 of the box; length 7 of 10.
  assert.deepEqual(Array.from(words.subarray(12, 16)), [Math.round(0.3 * 65535), Math.round(0.4 * 65535), 0, Math.round(0.7 * 65535)]);
  assert.deepEqual(Array.from(g.vertices.subarray(8, 12)), [153, 204, 0, 255]);
  assert.deepEqual(Array.from(g.vertices.subarray(3 * 12 + 8, 3 * 12 + 12)), [0, 0, 255, 255]);
  assert.deepEqual(Array.from(g.stripIndices), [0, 1, 2, STRIP_RESTART_INDEX, 3, 4]);
  assert.deepEqual(Array.from(lineIndicesFromStrips(g.stripIndices)), [0, 1, 1, 2, 3, 4]);
});

test('drops non-finite points and tracts left with fewer than two points', () => {
  const g = buildFibreGeometry(tracts([
    [[0, 0, 0], [NaN, 0, 0], [0, 0, 5]],
    [[1, 1, 1]],
    [[Infinity, 0, 0], [2, 2, 2]],
  ]));
  assert.equal(g.tractCount, 1);
  assert.equal(g.vertexCount, 2);
  assert.deepEqual(Array.from(g.sourceStreamline), [0]);
  assert.deepEqual(Array.from(g.lengthsMm), [5]);
});

test('an empty tractogram packs to nothing', () => {
  const g = buildFibreGeometry({ points: new Float32Array(0), offsets: new Uint32Array([0]), header: {} });
  assert.equal(g.tractCount, 0);
  assert.equal(g.vertices.byteLength, 0);
});

test('the 10k synthetic tractogram packs within 16 bytes a vertex (vertex + index) and quantises to < 0.005 mm', () => {
  const t = parseTrk(readShared('tracts/synthetic_10k.trk'));
  const g = buildFibreGeometry(t);
  assert.equal(g.vertexCount, 715034);
  assert.ok((g.vertices.byteLength + g.stripIndices.byteLength) / g.vertexCount <= 16.1);
  const step = Math.max(...g.boxSize) / 65535;
  assert.ok(step < 0.005, `quantisation step ${step} mm`);
});

test('16-bit line chunks: every chunk spans at most 65536 vertices and rebased indices address the same vertices', () => {
  // Three long tracts of 40 000 points each: 120 000 vertices need at least two chunks.
  const strip = new Uint32Array(120000 + 2);
  let at = 0;
  for (let t = 0; t < 3; t++) {
    if (t > 0) strip[at++] = STRIP_RESTART_INDEX;
    for (let v = 0; v < 40000; v++) strip[at++] = t * 40000 + v;
  }
  const lines = lineIndicesFromStrips(strip);
  const { indices, chunks } = lineChunks16(lines);
  assert.ok(chunks.length >= 2);
  let covered = 0;
  for (const chunk of chunks) {
    for (let i = chunk.firstIndex; i < chunk.firstIndex + chunk.count; i++) {
      assert.equal(indices[i]! + chunk.baseVertex, lines[i]);
      assert.ok(indices[i]! <= 0xffff);
    }
    covered += chunk.count;
  }
  assert.equal(covered, lines.length);
});
