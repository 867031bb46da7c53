import type { Tractogram, TrxTractogram } from '../loaders/types.js';
import { buildFibreGeometry, type FibreGeometry, type FibreGeometryOptions, type TractColouring } from './fibre-geometry.js';

/** What `tract-color` and `tract-groups` ask for, resolved against the tracts on show. */
export interface TractStyle {
  options: FibreGeometryOptions;
  /** Why part of the request could not be honoured (unknown names); empty when all went well. */
  problems: string[];
}

/** The tracts' groups (TRX; other formats have none). */
function groupsOf(tracts: Tractogram): Record<string, Uint32Array> {
  return (tracts as Partial<TrxTractogram>).groups ?? {};
}

/** Names of the tracts' groups (TRX), for the controls panel's toggles. */
export function tractGroupNames(tracts: Tractogram | null): string[] {
  return tracts ? Object.keys(groupsOf(tracts)) : [];
}

/** The names in a `tract-groups` value (space separated; empty = every group). */
export function parseGroupList(text: string): string[] {
  return text.split(/\s+/).filter(Boolean);
}

/**
 * Geometry options for `tract-color` ("direction", "dps:NAME", "dpv:NAME": a per-streamline or
 * per-point array of any format, TRX dps/dpv or TRK properties/scalars) and `tract-groups` (names of
 * TRX groups to show; empty shows every tract). Unknown names fall back to the direction colour and
 * to every tract, and are reported.
 */
export function resolveTractStyle(tracts: Tractogram, colour: string, groups: string): TractStyle {
  const dps = tracts.dataPerStreamline ?? {};
  const dpv = tracts.dataPerPoint ?? {};
  const known = groupsOf(tracts);
  const problems: string[] = [];
  let colouring: TractColouring = { kind: 'direction' };
  const request = colour.trim();
  if (request && request !== 'direction') {
    const match = /^(dps|dpv):(.+)$/.exec(request);
    const arrays = match ? (match[1] === 'dps' ? dps : dpv) : null;
    const array = match && arrays && Object.prototype.hasOwnProperty.call(arrays, match[2]!) ? arrays[match[2]!] : undefined;
    if (array) {
      colouring = { kind: 'scalar', values: array.values, components: array.components, perPoint: match![1] === 'dpv', ...firstComponentRange(array) };
    } else {
      const offered = [...Object.keys(dps).map((n) => `dps:${n}`), ...Object.keys(dpv).map((n) => `dpv:${n}`)];
      problems.push(
        `tract-color="${request}": expected "direction"${offered.length ? ` or one of ${offered.map((o) => `"${o}"`).join(', ')}` : ' (these tracts carry no per-streamline or per-point values)'}`,
      );
    }
  }
  let include: Uint8Array | null = null;
  const wanted = parseGroupList(groups);
  if (wanted.length) {
    const unknown = wanted.filter((name) => !(name in known));
    if (unknown.length) {
      problems.push(`tract-groups: no group ${unknown.map((n) => `"${n}"`).join(', ')} in these tracts${Object.keys(known).length ? ` (groups: ${Object.keys(known).join(', ')})` : ''}`);
    } else {
      include = new Uint8Array(Math.max(0, tracts.offsets.length - 1));
      for (const name of wanted) {
        for (const index of known[name]!) if (index < include.length) include[index] = 1;
      }
    }
  }
  return { options: { colouring, include }, problems };
}

/** The tracts packed for the GPU in the style `tract-color` and `tract-groups` ask for, and what could not be honoured. */
export function packTracts(tracts: Tractogram, colour: string, groups: string): { geometry: FibreGeometry; problems: string[] } {
  const style = resolveTractStyle(tracts, colour, groups);
  return { geometry: buildFibreGeometry(tracts, style.options), problems: style.problems };
}

function firstComponentRange(array: { components: number; values: Float32Array }): { min: number; max: number } {
  let min = Infinity;
  let max = -Infinity;
  for (let i = 0; i < array.values.length; i += array.components) {
    const v = array.values[i]!;
    if (v < min) min = v;
    if (v > max) max = v;
  }
  return min <= max ? { min, max } : { min: 0, max: 1 };
}
