// resolveTractStyle / packTracts on their own: which colouring and which streamlines `tract-color`
// and `tract-groups` ask for, for TRX arrays and for TRK properties and scalars (the common names),
// and what is reported when a name is unknown.
import assert from 'node:assert/strict';
import { test } from 'node:test';
import { parseTrk, parseTrx } from '../../../src/loaders/index.js';
import { PADDING_VERTICES } from '../../../src/tracts/fibre-geometry.js';
import { DEFAULT_TRACT_STYLE, applyTractAttributes, packingOf, type TractPacking } from '../../../src/tracts/tract-layer-style.js';
import { packTracts, parseGroupList, resolveTractStyle, tractGroupNames } from '../../../src/tracts/tract-style.js';

/** The packing `color` and `groups` attributes ask for. */
function packing(color: string, groups: string): TractPacking {
  return packingOf(applyTractAttributes(DEFAULT_TRACT_STYLE, { color, groups }).style);
}
import { readShared } from '../../helpers/shared-data.js';

test('a TRK property colours its streamlines (dps:NAME) and a TRK scalar its points (dpv:NAME)', () => {
  const trk = parseTrk(readShared('tracts/fornix_scalars.trk'));
  const byLength = resolveTractStyle(trk, packing('dps:length_mm', ''));
  assert.deepEqual(byLength.problems, []);
  const colouring = byLength.options.colouring!;
  assert.equal(colouring.kind, 'scalar');
  if (colouring.kind !== 'scalar') return;
  assert.equal(colouring.perPoint, false);
  assert.equal(colouring.values, trk.dataPerStreamline!.length_mm!.values);
  const lengths = Array.from(trk.dataPerStreamline!.length_mm!.values);
  const perPoint = resolveTractStyle(trk, packing('dpv:dist_mm', '')).options.colouring!;
  assert.equal(perPoint.kind === 'scalar' && perPoint.perPoint, true);
  // Packed: every vertex of a streamline holds its raw value; the range is the 2nd to 98th percentile.
  const { geometry } = packTracts(trk, packing('dps:length_mm', ''));
  for (let t = 0; t < geometry.tractCount; t++) {
    const value = lengths[geometry.sourceStreamline[t]!]!;
    for (let v = geometry.vertexStarts[t]!; v < geometry.vertexStarts[t + 1]!; v++) assert.equal(geometry.scalars![v + PADDING_VERTICES], value);
  }
  assert.equal(geometry.scalarInfo!.min, Math.min(...lengths));
  assert.equal(geometry.scalarInfo!.max, Math.max(...lengths));
  assert.ok(geometry.scalarInfo!.low > geometry.scalarInfo!.min && geometry.scalarInfo!.high < geometry.scalarInfo!.max);
});

test('unknown names are reported with the arrays the tracts carry; the direction colour and every tract stay', () => {
  const trk = parseTrk(readShared('tracts/fornix_scalars.trk'));
  const style = resolveTractStyle(trk, packing('dps:nope', 'g1'));
  assert.equal(style.problems.length, 2);
  assert.match(style.problems[0]!.message, /"dps:length_mm", "dps:n_points", "dpv:dist_mm", "dpv:rgb"/);
  assert.equal(style.problems[0]!.code, 'unsupported');
  assert.match(style.problems[1]!.message, /no group "g1"/);
  assert.deepEqual(style.options.colouring, { kind: 'direction' });
  assert.equal(style.options.include, null);
  const plain = parseTrk(readShared('tracts/tracks300.trk'));
  assert.match(resolveTractStyle(plain, packing('dpv:x', '')).problems[0]!.message, /carry no per-streamline or per-point values/);
  // A name from the file that is also an Object.prototype key is only a name.
  assert.equal(resolveTractStyle(plain, packing('dps:constructor', '')).problems.length, 1);
});

test('groups: the union of the named groups; names are space separated; tractGroupNames lists them', () => {
  const trx = parseTrx(readShared('tracts/synthetic_10k.trx'));
  assert.deepEqual(tractGroupNames(trx), ['long', 'short']);
  assert.deepEqual(tractGroupNames(null), []);
  assert.deepEqual(parseGroupList('  long   short '), ['long', 'short']);
  const both = resolveTractStyle(trx, packing('direction', 'long short')).options.include!;
  assert.equal(both.reduce((n, x) => n + x, 0), 10000);
  const long = resolveTractStyle(trx, packing('direction', 'long')).options.include!;
  for (const index of trx.groups.long!) assert.equal(long[index], 1);
  assert.equal(long.reduce((n, x) => n + x, 0), trx.groups.long!.length);
});
