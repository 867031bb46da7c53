// What a `<bvv-roi>` region's attributes ask for, parsed one attribute at a time: a bad value is
// reported and the attribute's previous value stays (src/tracts/selection.ts applies the region).
import { applyAttributeParsers, type AttributeProblem } from '../element/attributes.js';
import type { RegionMode } from './selection.js';

/** Everything a region's attributes set, parsed (the label volume itself is loaded from `src`). */
export interface RegionSpec {
  shape: 'sphere' | 'box';
  /** RAS+ mm. */
  center: [number, number, number];
  /** Sphere radius, mm (> 0). */
  radiusMm: number;
  /** Box edge lengths along x, y, z, mm (each > 0). */
  sizeMm: [number, number, number];
  mode: RegionMode;
  /** With `src`: the label values that form the region; null: every nonzero voxel. */
  labels: number[] | null;
  /** The id of the `<bvv-tracts>` layer it applies to; empty: every tract layer. */
  target: string;
}

export const DEFAULT_REGION: RegionSpec = { shape: 'sphere', center: [0, 0, 0], radiusMm: 5, sizeMm: [10, 10, 10], mode: 'include', labels: null, target: '' };

export type RegionProblem = AttributeProblem;

const MODES: readonly RegionMode[] = ['include', 'exclude', 'endpoint'];
const numbers = (text: string) => text.trim().split(/[\s,]+/).filter(Boolean).map(Number);

const PARSERS: Readonly<Record<string, (text: string) => Partial<RegionSpec> | string>> = {
  shape: (text) => (text === 'sphere' || text === 'box' ? { shape: text } : `shape: "${text}" is not "sphere" or "box"`),
  center: (text) => {
    const v = numbers(text);
    return v.length === 3 && v.every(Number.isFinite) ? { center: v as [number, number, number] } : `center: "${text}" is not three numbers "x y z" (mm)`;
  },
  radius: (text) => {
    const v = Number(text);
    return Number.isFinite(v) && v > 0 ? { radiusMm: v } : `radius: "${text}" is not a length > 0 (mm)`;
  },
  size: (text) => {
    const v = numbers(text);
    return v.length === 3 && v.every((x) => Number.isFinite(x) && x > 0) ? { sizeMm: v as [number, number, number] } : `size: "${text}" is not three lengths > 0 "x y z" (mm)`;
  },
  mode: (text) => (MODES.includes(text as RegionMode) ? { mode: text as RegionMode } : `mode: "${text}" is not ${MODES.map((m) => `"${m}"`).join(', ')}`),
  labels: (text) => {
    if (text.trim() === '') return { labels: null };
    const v = numbers(text);
    return v.every((x) => Number.isInteger(x)) ? { labels: [...new Set(v)] } : `labels: "${text}" is not a list of label numbers`;
  },
  target: (text) => ({ target: text.trim() }),
};

/** The region attributes by name (as `<bvv-roi>` spells them). */
export const REGION_ATTRIBUTES = Object.keys(PARSERS);

/** Applies attribute values (by attribute name) to `spec`; a value that does not parse is reported and keeps its previous value. */
export function applyRegionAttributes(spec: RegionSpec, values: Readonly<Record<string, unknown>>): { spec: RegionSpec; problems: RegionProblem[] } {
  return applyAttributeParsers(PARSERS, spec, values);
}
