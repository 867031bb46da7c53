/**
 * A subset of a tractogram's streamlines (what "export the selection" writes): the chosen
 * streamlines in the order given, with the matching rows of every per-point and per-streamline
 * array, and, for a TRX tractogram, its dps / dpv rows and its groups renumbered to the new
 * streamline indices (data per group is kept as it is).
 */
import { LoaderError } from './errors.js';
import { setField } from './fields.js';
import { checkRows, checkTractogramInput } from './tractogram-input.js';
import type { Tractogram, TrxArray, TrxTractogram } from './types.js';

type Named<T> = Record<string, T>;

/** True when `tractogram` carries TRX's dps / dpv / groups / dpg (as parseTrx returns it). */
function isTrx(tractogram: Tractogram): tractogram is TrxTractogram {
  const t = tractogram as Partial<TrxTractogram>;
  return typeof t.dps === 'object' && typeof t.dpv === 'object' && typeof t.groups === 'object' && typeof t.dpg === 'object';
}

/** Copies `count` rows from row `from` of the source to row `to` of the result. */
type RowCopy = (from: number, to: number, count: number) => void;

/** A per-row array with the rows that `take` copies, `total` rows in all. */
function pickRows<A extends { components: number; values: Float32Array }>(array: A, take: (copy: RowCopy) => void, total: number): A {
  const c = array.components;
  const values = new Float32Array(total * c);
  take((from, to, count) => values.set(array.values.subarray(from * c, (from + count) * c), to * c));
  return { ...array, values };
}

/**
 * A new tractogram holding streamlines `indices` of `tractogram` (in that order; an index may repeat),
 * with their rows of dataPerPoint / dataPerStreamline (and TRX dps / dpv / groups). Throws
 * 'mismatch' for an index that is not a streamline of `tractogram`.
 */
export function selectStreamlines<T extends Tractogram>(tractogram: T, indices: Uint32Array | readonly number[]): T {
  const counts = checkTractogramInput(tractogram, 'selectStreamlines');
  const n = counts.streamlines;
  const { offsets: from, points: source } = tractogram;
  let total = 0;
  for (let k = 0; k < indices.length; k++) {
    const s = indices[k]!;
    if (!Number.isInteger(s) || s < 0 || s >= n) {
      throw new LoaderError('mismatch', `selectStreamlines: index ${k} is ${s}, but the tractogram has ${n} streamlines (valid indices 0 to ${n - 1}).`);
    }
    total += from[s + 1]! - from[s]!;
  }
  const offsets = new Uint32Array(indices.length + 1);
  const points = new Float32Array(total * 3);
  for (let k = 0, p = 0; k < indices.length; k++) {
    const s = indices[k]!;
    const count = from[s + 1]! - from[s]!;
    points.set(source.subarray(3 * from[s]!, 3 * (from[s]! + count)), 3 * p);
    p += count;
    offsets[k + 1] = p;
  }
  const perPoint = (copy: RowCopy) => {
    for (let k = 0; k < indices.length; k++) {
      const s = indices[k]!;
      copy(from[s]!, offsets[k]!, from[s + 1]! - from[s]!);
    }
  };
  const perStreamline = (copy: RowCopy) => {
    for (let k = 0; k < indices.length; k++) copy(indices[k]!, k, 1);
  };

  const header: Record<string, unknown> = {};
  for (const [key, value] of Object.entries(tractogram.header)) setField(header, key, value);
  setField(header, 'nb_streamlines', indices.length);
  if ('NB_STREAMLINES' in header) setField(header, 'NB_STREAMLINES', indices.length);
  if ('NB_VERTICES' in header) setField(header, 'NB_VERTICES', total);
  setField(header, 'selectedFrom', { streamlines: n, points: counts.points });

  const out: Tractogram = { points, offsets, header };
  const mapNamed = <A extends { components: number; values: Float32Array }>(arrays: Named<A>, take: typeof perPoint, count: number) => {
    const result: Named<A> = {};
    for (const [name, array] of Object.entries(arrays)) setField(result, name, pickRows(array, take, count));
    return result;
  };
  if (isTrx(tractogram)) {
    for (const [name, array] of Object.entries(tractogram.dps)) checkRows(array, n, `selectStreamlines: dps "${name}"`, 'streamline');
    for (const [name, array] of Object.entries(tractogram.dpv)) checkRows(array, counts.points, `selectStreamlines: dpv "${name}"`, 'point');
    const dps = mapNamed<TrxArray>(tractogram.dps, perStreamline, indices.length);
    const dpv = mapNamed<TrxArray>(tractogram.dpv, perPoint, total);
    const groups: Named<Uint32Array> = {};
    const member = new Uint8Array(n);
    for (const [name, list] of Object.entries(tractogram.groups)) {
      member.fill(0);
      for (const s of list) {
        if (s >= n) throw new LoaderError('mismatch', `selectStreamlines: group "${name}" lists streamline ${s}, but the tractogram has ${n} streamlines.`);
        member[s] = 1;
      }
      const kept: number[] = [];
      for (let k = 0; k < indices.length; k++) if (member[indices[k]!]) kept.push(k);
      setField(groups, name, Uint32Array.from(kept));
    }
    const trx: TrxTractogram = { ...out, dps, dpv, groups, dpg: tractogram.dpg };
    if (Object.keys(dpv).length > 0) trx.dataPerPoint = dpv;
    if (Object.keys(dps).length > 0) trx.dataPerStreamline = dps;
    return trx as unknown as T;
  }
  if (tractogram.dataPerPoint) out.dataPerPoint = mapNamed(tractogram.dataPerPoint, perPoint, total);
  if (tractogram.dataPerStreamline) out.dataPerStreamline = mapNamed(tractogram.dataPerStreamline, perStreamline, indices.length);
  return out as T;
}
