// What a tract layer's attributes ask for (a `<bvv-tracts>` child, or the root's `tract-*`
// attributes for its implicit layers), parsed and checked one attribute at a time: a bad value is
// reported and the attribute's previous value stays.
import type { mat4 } from 'gl-matrix';
import { colormapByName, colormapChoices, type ColormapName } from '../colour/colormaps.js';
import { parseCssColour, type Rgb } from '../colour/css-colour.js';
import { parseTransform } from '../scene/layer-transforms.js';

/** Where a scalar colouring's values come from. */
export type ScalarSource = 'dps' | 'dpv' | 'weights' | 'tsf';

/**
 * How a layer's tracts are coloured: the paper's |end - start| per tract (`direction`), the local
 * direction of each segment (`local`, computed on the GPU), a fixed random colour per streamline,
 * one CSS colour, or a scalar (per streamline or per point) through a colour map.
 */
export type TractColourMode =
  | { mode: 'direction' }
  | { mode: 'local' }
  | { mode: 'random' }
  | { mode: 'uniform'; rgb: Rgb }
  | { mode: 'scalar'; source: ScalarSource; name: string };

export type TractShape = 'lines' | 'tubes';

/** Everything a tract layer's attributes set, parsed. */
export interface TractLayerStyle {
  colour: TractColourMode;
  colormap: ColormapName;
  /** Scalar value at the two ends of the colour map; null: the 2nd to the 98th percentile. */
  range: [number, number] | null;
  /** Streamlines (per-streamline scalars) or points (per-point ones) outside lo..hi are hidden; null: none. */
  threshold: [number, number] | null;
  opacity: number;
  shape: TractShape;
  /** Line width, CSS px. */
  widthPx: number;
  /** Tube radius, mm. */
  radiusMm: number;
  lighting: boolean;
  endpoints: boolean;
  fraction: number;
  maxTracts: number;
  minLengthMm: number;
  offsetMm: [number, number, number];
  transform: mat4 | null;
  groups: string;
  hidden: boolean;
  /** Streamlines the regions do not select: not drawn (`hide`) or drawn in dark grey (`dim`). */
  unselected: 'hide' | 'dim';
}

export const DEFAULT_TRACT_STYLE: TractLayerStyle = {
  colour: { mode: 'direction' },
  colormap: 'viridis',
  range: null,
  threshold: null,
  opacity: 1,
  shape: 'lines',
  widthPx: 1,
  radiusMm: 0.5,
  lighting: false,
  endpoints: false,
  fraction: 1,
  maxTracts: Infinity,
  minLengthMm: 0,
  offsetMm: [0, 0, 0],
  transform: null,
  groups: '',
  hidden: false,
  unselected: 'hide',
};

/** Widest line and largest tube radius accepted (CSS px, mm): beyond these a value is a typo. */
export const MAX_LINE_WIDTH_PX = 64;
export const MAX_TUBE_RADIUS_MM = 20;

/** A parsed value, or why the text is not one. */
type Parsed<T> = { value: T } | { error: string };

const ok = <T>(value: T): Parsed<T> => ({ value });
const bad = (error: string): Parsed<never> => ({ error });

/** "lo hi" (spaces or commas), two finite numbers with lo < hi. */
function parseInterval(text: string, what: string): Parsed<[number, number] | null> {
  if (!text.trim()) return ok(null);
  const parts = text.trim().split(/[\s,]+/).map(Number);
  if (parts.length !== 2 || !parts.every(Number.isFinite) || !(parts[0]! < parts[1]!)) {
    return bad(`${what} needs two numbers "lo hi" with lo < hi, got "${text.slice(0, 60)}"`);
  }
  return ok(parts as [number, number]);
}

function parseNumber(value: unknown, what: string, min: number, max: number): Parsed<number> {
  const n = typeof value === 'number' ? value : Number(value);
  if (!Number.isFinite(n) || n < min || n > max) return bad(`${what} must be a number from ${min} to ${max}, got "${String(value).slice(0, 40)}"`);
  return ok(n);
}

/** `color`: direction, local, random, a CSS colour, dps:NAME, dpv:NAME, weights:URL or tsf:URL. */
export function parseTractColour(text: string): Parsed<TractColourMode> {
  const value = text.trim();
  if (value === '' || value === 'direction') return ok({ mode: 'direction' });
  if (value === 'local' || value === 'random') return ok({ mode: value });
  const prefixed = /^(dps|dpv|weights|tsf):(.+)$/.exec(value);
  if (prefixed) return ok({ mode: 'scalar', source: prefixed[1] as ScalarSource, name: prefixed[2]!.trim() });
  const rgb = parseCssColour(value);
  if (rgb) return ok({ mode: 'uniform', rgb });
  return bad(`color="${value.slice(0, 60)}": expected direction, local, random, a CSS colour, dps:NAME, dpv:NAME, weights:URL or tsf:URL`);
}

/**
 * The parsers of a tract layer's attributes, by attribute name (the `<bvv-tracts>` names; the root's
 * `tract-*` attributes map onto them). Each returns the style with that attribute applied, or why not.
 */
export const TRACT_ATTRIBUTE_PARSERS: Record<string, (style: TractLayerStyle, value: unknown) => Parsed<TractLayerStyle>> = {
  color: (style, value) => apply(parseTractColour(String(value ?? '')), (colour) => ({ ...style, colour })),
  colormap: (style, value) => {
    const name = colormapByName(String(value ?? '')) ?? (String(value ?? '').trim() === '' ? DEFAULT_TRACT_STYLE.colormap : null);
    return name ? ok({ ...style, colormap: name }) : bad(`colormap="${String(value).slice(0, 40)}": expected one of ${colormapChoices()}`);
  },
  range: (style, value) => apply(parseInterval(String(value ?? ''), 'range'), (range) => ({ ...style, range })),
  threshold: (style, value) => apply(parseInterval(String(value ?? ''), 'threshold'), (threshold) => ({ ...style, threshold })),
  opacity: (style, value) => apply(parseNumber(value, 'opacity', 0, 1), (opacity) => ({ ...style, opacity })),
  shape: (style, value) => {
    const shape = String(value ?? '').trim() || 'lines';
    return shape === 'lines' || shape === 'tubes' ? ok({ ...style, shape }) : bad(`shape="${shape.slice(0, 40)}": expected "lines" or "tubes"`);
  },
  width: (style, value) => apply(parseNumber(value, 'width', 0.5, MAX_LINE_WIDTH_PX), (widthPx) => ({ ...style, widthPx })),
  radius: (style, value) => apply(parseNumber(value, 'radius', 0.01, MAX_TUBE_RADIUS_MM), (radiusMm) => ({ ...style, radiusMm })),
  lighting: (style, value) => ok({ ...style, lighting: Boolean(value) }),
  endpoints: (style, value) => ok({ ...style, endpoints: Boolean(value) }),
  unselected: (style, value) => {
    const unselected = String(value ?? '').trim() || 'hide';
    return unselected === 'hide' || unselected === 'dim' ? ok({ ...style, unselected }) : bad(`unselected="${unselected.slice(0, 40)}": expected "hide" or "dim"`);
  },
  fraction: (style, value) => apply(parseNumber(value, 'fraction', 0, 1), (fraction) => ({ ...style, fraction })),
  'max-tracts': (style, value) => {
    if (value === null || value === undefined || value === '' || (typeof value === 'number' && !Number.isFinite(value) && value > 0)) {
      return ok({ ...style, maxTracts: Infinity });
    }
    return apply(parseNumber(value, 'max-tracts', 0, Number.MAX_SAFE_INTEGER), (n) => ({ ...style, maxTracts: Math.floor(n) }));
  },
  'min-length': (style, value) => apply(parseNumber(value, 'min-length', 0, Infinity), (minLengthMm) => ({ ...style, minLengthMm })),
  offset: (style, value) => {
    const text = String(value ?? '').trim();
    if (!text) return ok({ ...style, offsetMm: [0, 0, 0] });
    const parts = text.split(/[\s,]+/).map(Number);
    return parts.length === 3 && parts.every(Number.isFinite)
      ? ok({ ...style, offsetMm: parts as [number, number, number] })
      : bad(`offset needs three numbers "x y z" (mm), got "${text.slice(0, 60)}"`);
  },
  transform: (style, value) => {
    try {
      return ok({ ...style, transform: parseTransform(String(value ?? '')) });
    } catch (error) {
      return bad(`transform: ${(error as Error).message}`);
    }
  },
  groups: (style, value) => ok({ ...style, groups: String(value ?? '') }),
  hidden: (style, value) => ok({ ...style, hidden: Boolean(value) }),
};

function apply<T>(parsed: Parsed<T>, use: (value: T) => TractLayerStyle): Parsed<TractLayerStyle> {
  return 'error' in parsed ? parsed : ok(use(parsed.value));
}

/** A refused attribute value: the attribute and why. */
export interface StyleProblem {
  attribute: string;
  message: string;
}

/**
 * The style with `values` (attribute name -> value) applied in turn; a value that does not parse
 * leaves that attribute as it was in `previous` and is reported.
 */
export function applyTractAttributes(previous: TractLayerStyle, values: Record<string, unknown>): { style: TractLayerStyle; problems: StyleProblem[] } {
  let style = previous;
  const problems: StyleProblem[] = [];
  for (const [attribute, value] of Object.entries(values)) {
    const parse = TRACT_ATTRIBUTE_PARSERS[attribute];
    if (!parse) continue;
    const parsed = parse(style, value);
    if ('error' in parsed) problems.push({ attribute, message: parsed.error });
    else style = parsed.value;
  }
  return { style, problems };
}

/** What the packed buffers depend on: a change of these packs the tracts again (CPU); anything else is a uniform. */
export interface TractPacking {
  /** Baked vertex colours: direction (also for local and CSS colours) or random; or the scalar source. */
  bake: 'direction' | 'random' | `scalar:${ScalarSource}:${string}`;
  groups: string;
  /**
   * Cut the packed tracts to this GPU memory budget where they are packed (the parse worker), so that
   * only what the GPU keeps comes to the page (src/tracts/gpu-budget.ts, cutToBudget). Not part of
   * samePacking: a cut geometry says which budget it was cut to.
   */
  budget?: GpuBudget;
}

/** A GPU memory budget for a tract layer: its bytes, and whether the style draws pulled segments (their texture copy counts). */
export interface GpuBudget {
  bytes: number;
  pulled: boolean;
}

/** The packing a style needs. */
export function packingOf(style: TractLayerStyle): TractPacking {
  const c = style.colour;
  const bake = c.mode === 'random' ? 'random' : c.mode === 'scalar' ? (`scalar:${c.source}:${c.name}` as const) : 'direction';
  return { bake, groups: style.groups.trim().split(/\s+/).filter(Boolean).join(' ') };
}

/** True when two packings give the same buffers. */
export function samePacking(a: TractPacking, b: TractPacking): boolean {
  return a.bake === b.bake && a.groups === b.groups;
}
