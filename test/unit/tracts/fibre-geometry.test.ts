import assert from 'node:assert/strict';
import { test } from 'node:test';
import {
  DRAFT_SEGMENT_BUDGET,
  FIBRE_SIMPLIFY_MM,
  FIBRE_VERTEX_BYTES,
  PADDING_VERTICES,
  VERTEX_FIRST,
  VERTEX_LAST,
  buildFibreGeometry,
  draftTracts,
  keptPoints,
  lengthSums,
  saturatedTracts,
  lineChunks16,
  tractsShown,
  vertexSelection,
  VERTEX_SELECTED,
  type FibreGeometry,
} from '../../../src/tracts/fibre-geometry.js';
import { buildLabelRegionMesh, buildRegionMesh, type MeshGeometry } from '../../../src/render/mesh-geometry.js';
import { fractionHash, randomTractColour } from '../../../src/tracts/tract-hash.js';
import { parseTrk } from '../../../src/loaders/trk.js';
import type { Tractogram, Volume } from '../../../src/loaders/types.js';
import { readShared } from '../../helpers/shared-data.js';

function tracts(lines: number[][][]): Tractogram {
  const flat = lines.flat();
  const offsets = new Uint32Array(lines.length + 1);
  lines.forEach((l, i) => (offsets[i + 1] = offsets[i]! + l.length));
  return { points: new Float32Array(flat.flat()), offsets, header: {} };
}

/** The buffer vertices (index space) of drawn tract `t`. */
function tractIndices(g: FibreGeometry, t: number): number[] {
  return Array.from({ length: g.vertexStarts[t + 1]! - g.vertexStarts[t]! }, (_, k) => g.vertexStarts[t]! + k);
}
const colourOf = (g: FibreGeometry, index: number) => Array.from(g.vertices.subarray((index + PADDING_VERTICES) * FIBRE_VERTEX_BYTES + 8, (index + PADDING_VERTICES) * FIBRE_VERTEX_BYTES + 12));

test('packs 12 bytes a vertex: quantised position, length, the paper colour |end - start| and first/last flags, padded by a vertex each end', () => {
  const g = buildFibreGeometry(tracts([
    [[0, 0, 0], [3, 0, 0], [3, 4, 0]], // length 7, end - start = (3, 4, 0)
    [[10, 10, 10], [10, 10, 20]], // length 10, along z
  ]));
  assert.equal(FIBRE_VERTEX_BYTES, 12);
  assert.equal(g.vertexCount, 5 + 2 * PADDING_VERTICES);
  assert.equal(g.vertices.byteLength, g.vertexCount * 12);
  assert.equal(g.tractCount, 2);
  assert.equal(g.maxLengthMm, 10);
  assert.deepEqual(g.boxMin, [0, 0, 0]);
  assert.deepEqual(g.boxSize, [10, 10, 20]);
  const words = new Uint16Array(g.vertices.buffer);
  const l = Array.from(g.sourceStreamline).indexOf(0);
  const [a, , c] = tractIndices(g, l);
  // Streamline 0's last point (3, 4, 0): 0.3, 0.4, 0 of the box; length 7 of 10.
  const w = (c! + PADDING_VERTICES) * 6;
  assert.deepEqual(Array.from(words.subarray(w, w + 4)), [Math.round(0.3 * 65535), Math.round(0.4 * 65535), 0, Math.round(0.7 * 65535)]);
  assert.deepEqual(colourOf(g, a!), [153, 204, 0, VERTEX_FIRST]);
  assert.deepEqual(colourOf(g, c!), [153, 204, 0, VERTEX_LAST]);
  assert.deepEqual(colourOf(g, tractIndices(g, 1 - l)[0]!), [0, 0, 255, VERTEX_FIRST]);
  assert.equal(g.lengthsMm[l], 7);
  assert.equal(g.lengthsMm[1 - l], 10);
  // LINES indices follow the vertices, tract after tract, in index space.
  const expected: number[] = [];
  for (let t = 0; t < 2; t++) {
    const ix = tractIndices(g, t);
    for (let k = 1; k < ix.length; k++) expected.push(ix[k - 1]!, ix[k]!);
  }
  assert.deepEqual(Array.from(g.lineIndices), expected);
  assert.deepEqual(Array.from(g.lineStarts), [0, 2 * (tractIndices(g, 0).length - 1), g.lineIndices.length]);
});

test('tracts are stored in ascending fraction hash: every fraction is a prefix, and 0.1 lies inside 0.2', () => {
  const g = buildFibreGeometry(parseTrk(readShared('tracts/tracks300.trk')));
  for (let t = 1; t < g.tractCount; t++) assert.ok(g.tractHashes[t - 1]! <= g.tractHashes[t]!);
  for (let t = 0; t < g.tractCount; t++) assert.equal(g.tractHashes[t], Math.fround(fractionHash(g.sourceStreamline[t]!)));
  const shown = (f: number) => new Set(Array.from(g.sourceStreamline.subarray(0, tractsShown(g, f, Infinity))));
  const tenth = shown(0.1);
  const fifth = shown(0.2);
  assert.ok([...tenth].every((s) => fifth.has(s)));
  assert.ok(tenth.size > 10 && tenth.size < 50, `${tenth.size} of 300 at 0.1`);
  assert.equal(tractsShown(g, 1, Infinity), g.tractCount);
  assert.equal(tractsShown(g, 0, Infinity), 0);
  assert.equal(tractsShown(g, 1, 17), 17);
  // The hash is fixed: the same subset on every run and machine.
  assert.equal(fractionHash(0), fractionHash(0));
  assert.notEqual(fractionHash(0), fractionHash(1));
});

test('random colours are a fixed hash of the streamline index; scalar colourings store the raw values per vertex', () => {
  const t = tracts([
    [[0, 0, 0], [1, 0, 0]],
    [[0, 1, 0], [0, 2, 0], [0, 3, 0]],
  ]);
  const random = buildFibreGeometry(t, { colouring: { kind: 'random' } });
  for (let i = 0; i < random.tractCount; i++) {
    assert.deepEqual(colourOf(random, random.vertexStarts[i]!).slice(0, 3), randomTractColour(random.sourceStreamline[i]!));
  }
  const values = new Float32Array([5, 7]);
  const perStreamline = buildFibreGeometry(t, { colouring: { kind: 'scalar', name: 'dps:w', values, components: 1, perPoint: false } });
  for (let i = 0; i < perStreamline.tractCount; i++) {
    for (const index of tractIndices(perStreamline, i)) assert.equal(perStreamline.scalars![index + PADDING_VERTICES], values[perStreamline.sourceStreamline[i]!]);
  }
  assert.ok(Number.isNaN(perStreamline.scalars![0]!), 'padding has no value');
  assert.deepEqual(perStreamline.scalarInfo, { name: 'dps:w', perPoint: false, min: 5, max: 7, low: 5, high: 7 });
  const perPoint = buildFibreGeometry(t, { colouring: { kind: 'scalar', name: 'dpv:a', values: new Float32Array([0, 1, 2, 3, 4]), components: 1, perPoint: true } });
  const second = Array.from(perPoint.sourceStreamline).indexOf(1);
  assert.deepEqual(tractIndices(perPoint, second).map((i) => perPoint.scalars![i + PADDING_VERTICES]), [2, 3, 4]);
});

test('drops non-finite points and tracts left with fewer than two points', () => {
  const g = buildFibreGeometry(tracts([
    [[0, 0, 0], [NaN, 0, 0], [0, 0, 5]],
    [[1, 1, 1]],
    [[Infinity, 0, 0], [2, 2, 2]],
  ]));
  assert.equal(g.tractCount, 1);
  assert.equal(g.vertexCount, 2 + 2 * PADDING_VERTICES);
  assert.deepEqual(Array.from(g.sourceStreamline), [0]);
  assert.deepEqual(Array.from(g.lengthsMm), [5]);
});

test('an empty tractogram packs to nothing but the padding', () => {
  const g = buildFibreGeometry({ points: new Float32Array(0), offsets: new Uint32Array([0]), header: {} });
  assert.equal(g.tractCount, 0);
  assert.equal(g.vertexCount, 2 * PADDING_VERTICES);
});

test('the 10k synthetic tractogram: one interleaved buffer of 12 bytes a vertex, quantised to < 0.005 mm', () => {
  const t = parseTrk(readShared('tracts/synthetic_10k.trk'));
  const g = buildFibreGeometry(t);
  assert.equal(g.vertexCount, 715034 + 2 * PADDING_VERTICES);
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
  const first = (s: number) => g.vertexStarts[Array.from(g.sourceStreamline).indexOf(s)]!;
  const simplifiedOf = (s: number) => {
    const t = Array.from(g.sourceStreamline).indexOf(s);
    return [...g.simplifiedLines.subarray(g.simplifiedStarts[t], g.simplifiedStarts[t + 1])];
  };
  assert.deepEqual(simplifiedOf(0), [first(0), first(0) + 19]);
  // The hairpin's turn at x = 10 is 10 mm from the chord between its ends (0.05 mm apart).
  const hairpinKept = keptPoints(new Float32Array(hairpin.flat()), [0, 1, 2, 3, 4], FIBRE_SIMPLIFY_MM ** 2);
  assert.deepEqual([...hairpinKept], [1, 0, 1, 0, 1]);
  assert.deepEqual(simplifiedOf(1), [first(1), first(1) + 2, first(1) + 2, first(1) + 4]);
});

test('simplification of the 10k tracts: no dropped point strays more than FIBRE_SIMPLIFY_MM from the kept polyline, and far fewer segments', () => {
  const t = parseTrk(readShared('tracts/synthetic_10k.trk'));
  const g = buildFibreGeometry(t);
  const segments = g.lineIndices.length / 2;
  const kept = g.simplifiedLines.length / 2;
  assert.ok(kept < segments / 2, `kept ${kept} of ${segments} segments`);
  // Buffer vertex -> source point: tracts are stored whole, in hash order.
  const sourcePoint = new Uint32Array(g.vertexCount);
  for (let i = 0; i < g.tractCount; i++) {
    const s = g.sourceStreamline[i]!;
    for (let k = 0; k < g.vertexStarts[i + 1]! - g.vertexStarts[i]!; k++) sourcePoint[g.vertexStarts[i]! + k] = t.offsets[s]! + k;
  }
  const vertexPoint = (v: number) => [0, 1, 2].map((a) => t.points[3 * sourcePoint[v]! + a]!);
  let worst = 0;
  for (let i = 0; i < g.simplifiedLines.length; i += 2) {
    const a = g.simplifiedLines[i]!;
    const b = g.simplifiedLines[i + 1]!;
    for (let v = a + 1; v < b; v++) worst = Math.max(worst, segmentDistance(vertexPoint(v), vertexPoint(a), vertexPoint(b)));
  }
  assert.ok(worst <= FIBRE_SIMPLIFY_MM + 1e-5, `worst deviation ${worst} mm`);
  console.log(`10k tracts: ${segments} segments, ${kept} after simplification (${((100 * kept) / segments).toFixed(1)} %), worst deviation ${worst.toFixed(4)} mm`);
});

test('drafts: the first tracts of the simplified buffer, as many as fit the segment budget', () => {
  const g = buildFibreGeometry(parseTrk(readShared('tracts/synthetic_10k.trk')));
  const n = draftTracts(g);
  assert.ok(g.simplifiedStarts[n]! / 2 <= DRAFT_SEGMENT_BUDGET, `${g.simplifiedStarts[n]! / 2} draft segments`);
  assert.ok(g.simplifiedStarts[n + 1]! / 2 > DRAFT_SEGMENT_BUDGET, 'one tract more would not fit');
  assert.ok(n > 1000 && n < g.tractCount, `${n} of ${g.tractCount} tracts`);
  // Another budget: the tracts that fit it.
  const m = draftTracts(g, 10_000);
  assert.ok(g.simplifiedStarts[m]! / 2 <= 10_000 && g.simplifiedStarts[m + 1]! / 2 > 10_000 && m < n, `${m} tracts in 10 000 segments`);
  // A small tractogram is drawn whole in drafts.
  const small = buildFibreGeometry(parseTrk(readShared('tracts/tracks300.trk')));
  assert.equal(draftTracts(small), small.tractCount);
});

test('saturatedTracts: the most first tracts whose summed length fits the budget (at least one); lengthSums are the running sums', () => {
  const g = buildFibreGeometry(parseTrk(readShared('tracts/synthetic_10k.trk')));
  const sums = lengthSums(g.lengthsMm);
  assert.equal(sums.length, g.tractCount + 1);
  assert.equal(sums[0], 0);
  let total = 0;
  for (const length of g.lengthsMm) total += length;
  assert.ok(Math.abs(sums[g.tractCount]! - total) < 1e-6 * total);
  for (const share of [0.9, 0.5, 0.01]) {
    const budget = share * total;
    const n = saturatedTracts(sums, g.tractCount, budget);
    assert.ok(sums[n]! <= budget && sums[n + 1]! > budget, `${share}: ${n}`);
  }
  // Within the budget: every tract shown; of fewer shown, no more than those.
  assert.equal(saturatedTracts(sums, g.tractCount, total * 2), g.tractCount);
  assert.equal(saturatedTracts(sums, 100, total / 2), 100);
  assert.equal(saturatedTracts(sums, g.tractCount, 0), 1);
  assert.equal(saturatedTracts(sums, g.tractCount, Infinity), g.tractCount);
});

test('vertexSelection: 255 on every vertex of a selected tract (in buffer order, through sourceStreamline), 0 elsewhere and on the padding', () => {
  const trk = parseTrk(readShared('tracts/synthetic_10k.trk'));
  const geometry = buildFibreGeometry(trk);
  const selected = new Uint8Array(trk.offsets.length - 1);
  for (let s = 0; s < selected.length; s += 7) selected[s] = 1;
  for (const [starts, vertices] of [
    [geometry.vertexStarts, geometry.vertexCount],
    [geometry.simplifiedVertexStarts, geometry.simplifiedVertices.byteLength / FIBRE_VERTEX_BYTES],
  ] as const) {
    const bytes = vertexSelection(geometry, starts, selected);
    assert.equal(bytes.length, vertices);
    assert.equal(bytes[0], 0);
    assert.equal(bytes[bytes.length - 1], 0);
    let mismatches = 0;
    for (let tract = 0; tract < geometry.tractCount; tract++) {
      const want = selected[geometry.sourceStreamline[tract]!] ? VERTEX_SELECTED : 0;
      for (let v = starts[tract]!; v < starts[tract + 1]!; v++) if (bytes[v + PADDING_VERTICES] !== want) mismatches++;
    }
    assert.equal(mismatches, 0);
  }
});

test('buildRegionMesh: a sphere\'s vertices lie on it, a box\'s on its faces with outward normals; one colour', () => {
  const sphere = buildRegionMesh({ kind: 'sphere', center: [10, -20, 5], radius: 4 }, [0, 1, 0]);
  const view = new DataView(sphere.vertices.buffer);
  for (let v = 0; v < sphere.vertexCount; v++) {
    const p = [0, 1, 2].map((a) => view.getFloat32(v * 24 + 4 * a, true));
    assert.ok(Math.abs(Math.hypot(p[0]! - 10, p[1]! + 20, p[2]! - 5) - 4) < 1e-4);
    assert.deepEqual([...sphere.vertices.subarray(v * 24 + 16, v * 24 + 20)], [0, 255, 0, 255]);
  }
  assert.deepEqual(sphere.boxMin.map((c) => Math.round(c)), [6, -24, 1]);
  const box = buildRegionMesh({ kind: 'box', min: [-1, -2, -3], max: [1, 2, 3] }, [1, 0, 0]);
  assert.equal(box.vertexCount, 24);
  assert.equal(box.indices.length, 36);
  const boxView = new DataView(box.vertices.buffer);
  for (let v = 0; v < box.vertexCount; v++) {
    const p = [0, 1, 2].map((a) => boxView.getFloat32(v * 24 + 4 * a, true));
    const n = [0, 1, 2].map((a) => boxView.getInt8(v * 24 + 12 + a));
    const axis = n.findIndex((c) => c !== 0);
    assert.equal(Math.abs(p[axis]!), [1, 2, 3][axis], `vertex ${v} on the face its normal says`);
    assert.equal(Math.sign(n[axis]!), Math.sign(p[axis]!), 'outward');
  }
  assert.deepEqual([box.boxMin, box.boxMax], [[-1, -2, -3], [1, 2, 3]]);
});

/** A 4 x 3 x 3 label grid: voxels (1,1,1) and (2,1,1) hold 5, voxel (0,0,0) holds 7. */
function labelGrid(affine: number[]): Volume {
  const data = new Uint8Array(36);
  data[1 + 4 * (1 + 3 * 1)] = 5;
  data[2 + 4 * (1 + 3 * 1)] = 5;
  data[0] = 7;
  return { dims: [4, 3, 3], voxelSize: [2, 2, 2], datatype: 'uint8', data, slope: 1, inter: 0, affine, header: {} };
}

/** Each triangle's corners, its winding normal and its stored normal. */
function meshTriangles(mesh: MeshGeometry): { corners: number[][]; winding: number[]; stored: number[] }[] {
  const view = new DataView(mesh.vertices.buffer, mesh.vertices.byteOffset);
  const position = (v: number) => [0, 1, 2].map((a) => view.getFloat32(v * 24 + 4 * a, true));
  return Array.from({ length: mesh.indices.length / 3 }, (_, t) => {
    const corners = [0, 1, 2].map((c) => position(mesh.indices[3 * t + c]!));
    const [a, b, c] = corners as [number[], number[], number[]];
    const e1 = [0, 1, 2].map((k) => b[k]! - a[k]!);
    const e2 = [0, 1, 2].map((k) => c[k]! - a[k]!);
    const winding = [e1[1]! * e2[2]! - e1[2]! * e2[1]!, e1[2]! * e2[0]! - e1[0]! * e2[2]!, e1[0]! * e2[1]! - e1[1]! * e2[0]!];
    const stored = [0, 1, 2].map((k) => view.getInt8(mesh.indices[3 * t]! * 24 + 12 + k));
    return { corners, winding, stored };
  });
}

test('buildLabelRegionMesh: the outline of the voxels holding the labels, merged into rectangles, faces outward (also under a mirroring affine); null when none holds them', () => {
  const shift = [10, -4, 6];
  for (const sx of [2, -2]) {
    const affine = [sx, 0, 0, shift[0]!, 0, 2, 0, shift[1]!, 0, 0, 2, shift[2]!, 0, 0, 0, 1];
    const volume = labelGrid(affine);
    const block = buildLabelRegionMesh({ volume, labels: new Set([5]), voxelToWorld: affine }, [0, 1, 0])!;
    // Two neighbouring voxels: 6 rectangles (the shared face is not drawn, the long sides are one quad each).
    assert.equal(block.indices.length, 36, `x scale ${sx}: 12 triangles`);
    // Voxels 1..2 span 0.5..2.5 along i, 1 along j and k spans 0.5..1.5.
    const ends = [0.5, 2.5].map((i) => sx * i + shift[0]!).sort((a, b) => a - b);
    assert.deepEqual([block.boxMin, block.boxMax], [[ends[0], 1 + shift[1]!, 1 + shift[2]!], [ends[1], 3 + shift[1]!, 3 + shift[2]!]]);
    const centre = [sx * 1.5 + shift[0]!, 2 + shift[1]!, 2 + shift[2]!];
    for (const { corners, winding, stored } of meshTriangles(block)) {
      const out = [0, 1, 2].map((k) => corners.reduce((sum, c) => sum + c[k]!, 0) / 3 - centre[k]!);
      const dot = (v: number[]) => v.reduce((sum, c, k) => sum + c * out[k]!, 0);
      assert.ok(dot(winding) > 0, `x scale ${sx}: counter-clockwise seen from outside`);
      assert.ok(dot(stored) > 0, `x scale ${sx}: normal points outward`);
      assert.equal(stored.filter((c) => c !== 0).length, 1, 'an axis normal');
    }
    assert.deepEqual([...block.vertices.subarray(16, 20)], [0, 255, 0, 255]);
    // Any nonzero value: the pair and the lone corner voxel, 6 quads each.
    assert.equal(buildLabelRegionMesh({ volume, labels: null, voxelToWorld: affine }, [0, 1, 0])!.indices.length, 72);
    assert.equal(buildLabelRegionMesh({ volume, labels: new Set([9]), voxelToWorld: affine }, [0, 1, 0]), null);
  }
});
