// resolveTractStyle / packTracts on their own: which colouring and which streamlines `tract-color`
// and `tract-groups` ask for, for TRX arrays and for TRK properties and scalars (the common names),
// and what is reported when a name is unknown.
import assert from 'node:assert/strict';
import { test } from 'node:test';
import { parseTrk, parseTrx } from '../../../src/loaders/index.js';
import { FIBRE_VERTEX_BYTES } from '../../../src/tracts/fibre-geometry.js';
import { packTracts, parseGroupList, resolveTractStyle, tractGroupNames } from '../../../src/tracts/tract-style.js';
import { readShared } from '../../helpers/shared-data.js';

test('a TRK property colours its streamlines (dps:NAME) and a TRK scalar its points (dpv:NAME)', () => {
  const trk = parseTrk(readShared('tracts/fornix_scalars.trk'));
  const byLength = resolveTractStyle(trk, 'dps:length_mm', '');
  assert.deepEqual(byLength.problems, []);
  const colouring = byLength.options.colouring!;
  assert.equal(colouring.kind, 'scalar');
  if (colouring.kind !== 'scalar') return;
  assert.equal(colouring.perPoint, false);
  assert.equal(colouring.values, trk.dataPerStreamline!.length_mm!.values);
  const lengths = Array.from(trk.dataPerStreamline!.length_mm!.values);
  assert.equal(colouring.min, Math.min(...lengths));
  assert.equal(colouring.max, Math.max(...lengths));
  const perPoint = resolveTractStyle(trk, 'dpv:dist_mm', '').options.colouring!;
  assert.equal(perPoint.kind === 'scalar' && perPoint.perPoint, true);
  // Packed: the shortest streamline's vertices are blue, the longest's red.
  const { geometry } = packTracts(trk, 'dps:length_mm', '');
  const firstVertexOf = (streamline: number) => {
    const tract = Array.from(geometry.sourceStreamline).indexOf(streamline);
    let vertex = 0;
    for (let t = 0; t < tract; t++) vertex += trk.offsets[geometry.sourceStreamline[t]! + 1]! - trk.offsets[geometry.sourceStreamline[t]!]!;
    return Array.from(geometry.vertices.subarray(vertex * FIBRE_VERTEX_BYTES + 8, vertex * FIBRE_VERTEX_BYTES + 11));
  };
  assert.deepEqual(firstVertexOf(lengths.indexOf(Math.min(...lengths))), [38, 77, 230]);
  assert.deepEqual(firstVertexOf(lengths.indexOf(Math.max(...lengths))), [230, 38, 25]);
});

test('unknown names are reported with the arrays the tracts carry; the direction colour and every tract stay', () => {
  const trk = parseTrk(readShared('tracts/fornix_scalars.trk'));
  const style = resolveTractStyle(trk, 'dps:nope', 'g1');
  assert.equal(style.problems.length, 2);
  assert.match(style.problems[0]!, /"dps:length_mm", "dps:n_points", "dpv:dist_mm", "dpv:rgb"/);
  assert.match(style.problems[1]!, /no group "g1"/);
  assert.deepEqual(style.options.colouring, { kind: 'direction' });
  assert.equal(style.options.include, null);
  const plain = parseTrk(readShared('tracts/tracks300.trk'));
  assert.match(resolveTractStyle(plain, 'dpv:x', '').problems[0]!, /carry no per-streamline or per-point values/);
  // A name from the file that is also an Object.prototype key is only a name.
  assert.equal(resolveTractStyle(plain, 'dps:constructor', '').problems.length, 1);
});

test('groups: the union of the named groups; names are space separated; tractGroupNames lists them', () => {
  const trx = parseTrx(readShared('tracts/synthetic_10k.trx'));
  assert.deepEqual(tractGroupNames(trx), ['long', 'short']);
  assert.deepEqual(tractGroupNames(null), []);
  assert.deepEqual(parseGroupList('  long   short '), ['long', 'short']);
  const both = resolveTractStyle(trx, 'direction', 'long short').options.include!;
  assert.equal(both.reduce((n, x) => n + x, 0), 10000);
  const long = resolveTractStyle(trx, 'direction', 'long').options.include!;
  for (const index of trx.groups.long!) assert.equal(long[index], 1);
  assert.equal(long.reduce((n, x) => n + x, 0), trx.groups.long!.length);
});
