import assert from 'node:assert/strict';
import { test } from 'node:test';
import { DRAFT_SEGMENT_BUDGET, FIBRE_SIMPLIFY_MM, FIBRE_VERTEX_BYTES, buildFibreGeometry, keptPoints, lineChunks16 } from '../../../src/tracts/fibre-geometry.js';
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
  assert.deepEqual(Array.from(g.lineIndices), [0, 1, 1, 2, 3, 4]);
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

test('the 10k synthetic tractogram: one interleaved buffer of 12 bytes a vertex, quantised to < 0.005 mm', () => {
  const t = parseTrk(readShared('tracts/synthetic_10k.trk'));
  const g = buildFibreGeometry(t);
  assert.equal(g.vertexCount, 715034);
  assert.equal(g.vertices.byteLength / g.vertexCount, 12);
  // Plus the index buffers: 8 bytes a segment (LINES) and the simplified ones.
  const total = (g.vertices.byteLength + g.lineIndices.byteLength + g.simplifiedLines.byteLength) / g.vertexCount;
  assert.ok(total < 22, `GPU bytes a vertex: ${total.toFixed(2)}`);
  const step = Math.max(...g.boxSize) / 65535;
  assert.ok(step < 0.005, `quantisation step ${step} mm`);
});

test('16-bit line chunks: every chunk spans at most 65536 vertices and rebased indices address the same vertices', () => {
  // Three long tracts of 40 000 points each: 120 000 vertices need at least two chunks.
  const lines = new Uint32Array(3 * 39999 * 2);
  let at = 0;
  for (let t = 0; t < 3; t++) {
    for (let v = 1; v < 40000; v++) {
      lines[at++] = t * 40000 + v - 1;
      lines[at++] = t * 40000 + v;
    }
  }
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

/** Distance from point p to segment a-b (3-vectors). */
function segmentDistance(p: number[], a: number[], b: number[]): number {
  const d = [0, 1, 2].map((i) => b[i]! - a[i]!);
  const q = [0, 1, 2].map((i) => p[i]! - a[i]!);
  const lengthSq = d[0]! ** 2 + d[1]! ** 2 + d[2]! ** 2;
  const t = lengthSq > 0 ? Math.min(1, Math.max(0, (q[0]! * d[0]! + q[1]! * d[1]! + q[2]! * d[2]!) / lengthSq)) : 0;
  return Math.hypot(q[0]! - t * d[0]!, q[1]! - t * d[1]!, q[2]! - t * d[2]!);
}

test('simplification: a straight tract becomes one segment, a turn back is kept, end points always stay', () => {
  const straight = Array.from({ length: 20 }, (_, i) => [i * 1.25, 0, 0]);
  const hairpin = [[0, 0, 0], [5, 0, 0], [10, 0, 0], [5, 0.05, 0], [0, 0.05, 0]];
  const g = buildFibreGeometry(tracts([straight, hairpin]));
  assert.deepEqual([...g.simplifiedLines.subarray(0, 2)], [0, 19]);
  // The hairpin's turn at x = 10 is 10 mm from the chord between its ends (0.05 mm apart).
  const hairpinKept = keptPoints(new Float32Array(hairpin.flat()), [0, 1, 2, 3, 4], FIBRE_SIMPLIFY_MM ** 2);
  assert.deepEqual([...hairpinKept], [1, 0, 1, 0, 1]);
  assert.deepEqual([...g.simplifiedLines.subarray(2)], [20, 22, 22, 24]);
});

test('simplification of the 10k tracts: no dropped point strays more than FIBRE_SIMPLIFY_MM from the kept polyline, and far fewer segments', () => {
  const t = parseTrk(readShared('tracts/synthetic_10k.trk'));
  const g = buildFibreGeometry(t);
  const segments = g.lineIndices.length / 2;
  const kept = g.simplifiedLines.length / 2;
  assert.ok(kept < segments / 2, `kept ${kept} of ${segments} segments`);
  // Every original vertex lies within the tolerance of the simplified segment that spans it.
  const points = t.points;
  const vertexPoint = (v: number) => [0, 1, 2].map((a) => points[3 * v + a]!);
  let worst = 0;
  for (let i = 0; i < g.simplifiedLines.length; i += 2) {
    const a = g.simplifiedLines[i]!;
    const b = g.simplifiedLines[i + 1]!;
    for (let v = a + 1; v < b; v++) worst = Math.max(worst, segmentDistance(vertexPoint(v), vertexPoint(a), vertexPoint(b)));
  }
  assert.ok(worst <= FIBRE_SIMPLIFY_MM + 1e-5, `worst deviation ${worst} mm`);
  console.log(`10k tracts: ${segments} segments, ${kept} after simplification (${((100 * kept) / segments).toFixed(1)} %), worst deviation ${worst.toFixed(4)} mm`);
});

test('TRX styling: dps colours from blue (shortest) to red (longest), groups select streamlines, unknown names are reported', async () => {
  const { parseTrx } = await import('../../../src/loaders/trx.js');
  const { resolveTractStyle } = await import('../../../src/tracts/tract-style.js');
  const trx = parseTrx(readShared('tracts/synthetic_10k.trx'));
  const byLength = resolveTractStyle(trx, 'dps:length_mm', '');
  assert.deepEqual(byLength.problems, []);
  const g = buildFibreGeometry(trx, byLength.options);
  const lengths = trx.dps.length_mm!.values;
  const shortest = lengths.indexOf(Math.min(...lengths));
  const longest = lengths.indexOf(Math.max(...lengths));
  // A tract starts where a segment does not continue the one before it.
  const firstVertex: number[] = [];
  for (let i = 0; i < g.lineIndices.length; i += 2) {
    if (i === 0 || g.lineIndices[i] !== g.lineIndices[i - 1]) firstVertex.push(g.lineIndices[i]!);
  }
  const colourOf = (streamline: number) => {
    const vertex = firstVertex[Array.from(g.sourceStreamline).indexOf(streamline)]!;
    return Array.from(g.vertices.subarray(vertex * FIBRE_VERTEX_BYTES + 8, vertex * FIBRE_VERTEX_BYTES + 11));
  };
  assert.deepEqual(colourOf(shortest), [38, 77, 230], 'the shortest tract is blue');
  assert.deepEqual(colourOf(longest), [230, 38, 25], 'the longest tract is red');

  const long = resolveTractStyle(trx, 'direction', 'long');
  assert.deepEqual(long.problems, []);
  const longOnly = buildFibreGeometry(trx, long.options);
  assert.equal(longOnly.tractCount, trx.groups.long!.length);
  assert.deepEqual(Array.from(longOnly.sourceStreamline), Array.from(trx.groups.long!).sort((a, b) => a - b));

  const wrong = resolveTractStyle(trx, 'dps:nope', 'medium');
  assert.equal(wrong.problems.length, 2);
  assert.match(wrong.problems[0]!, /dps:length_mm/);
  assert.match(wrong.problems[1]!, /long, short/);
  assert.equal(wrong.options.include, null);
  assert.deepEqual(wrong.options.colouring, { kind: 'direction' });
  // TRK has none of these: a dps request is reported, nothing breaks.
  const trk = parseTrk(readShared('tracts/synthetic_10k.trk'));
  assert.match(resolveTractStyle(trk, 'dpv:arc_mm', '').problems[0]!, /no per-streamline or per-point values/);
});

test('drafts: the simplified segments of every n-th tract, within the segment budget', () => {
  const t = parseTrk(readShared('tracts/synthetic_10k.trk'));
  const g = buildFibreGeometry(t);
  const segments = g.draftLines.length / 2;
  assert.ok(segments <= DRAFT_SEGMENT_BUDGET * 1.01, `${segments} draft segments`);
  const stride = Math.ceil(g.simplifiedLines.length / 2 / DRAFT_SEGMENT_BUDGET);
  assert.ok(stride > 1 && segments > DRAFT_SEGMENT_BUDGET / 2, `stride ${stride}`);
  // Group the simplified segments by tract (a tract starts where a segment does not continue the last).
  const tracts: number[][] = [];
  for (let i = 0; i < g.simplifiedLines.length; i += 2) {
    if (i === 0 || g.simplifiedLines[i] !== g.simplifiedLines[i - 1]) tracts.push([]);
    tracts[tracts.length - 1]!.push(g.simplifiedLines[i]!, g.simplifiedLines[i + 1]!);
  }
  const expected = tracts.filter((_, i) => i % stride === 0).flat();
  assert.deepEqual(Array.from(g.draftLines), expected);
  // A small tractogram is drawn whole in drafts.
  const small = buildFibreGeometry(parseTrk(readShared('tracts/tracks300.trk')));
  assert.deepEqual(Array.from(small.draftLines), Array.from(small.simplifiedLines));
});
