// What a `<bvv-volume>` overlay's attributes ask for, parsed one attribute at a time (a bad value is
// reported and the attribute's previous value stays), and the colour rule the GPU applies at each
// voxel of the base volume's grid (glsl/overlay-resample.frag), written once more here for the CPU.
import { colormapByName, colormapChoices, colormapTexel, type ColormapName } from '../colour/colormaps.js';
import { applyAttributeParsers, type AttributeProblem } from '../element/attributes.js';

/** Everything an overlay's attributes set, parsed. */
export interface OverlayStyle {
  /** Colour map of the values at or above `threshold`. */
  colormap: ColormapName;
  /** Colour map of the values at or below `-threshold`; null: negative values are not drawn. */
  negativeColormap: ColormapName | null;
  /** Magnitudes at the two ends of both colour maps; null: `threshold` to the largest magnitude. */
  range: [number, number] | null;
  /** Magnitude below which nothing is drawn (0: every non-zero value is). */
  threshold: number;
  /** 0..1: how much of the base colour the overlay's colour replaces. */
  opacity: number;
  hidden: boolean;
  /** 0-based frame of a 4D file. */
  frame: number;
  /** With a colour table: the labels shown (null: every label of the table). */
  labels: number[] | null;
}

export const DEFAULT_OVERLAY_STYLE: OverlayStyle = {
  colormap: 'hot',
  negativeColormap: null,
  range: null,
  threshold: 0,
  opacity: 1,
  hidden: false,
  frame: 0,
  labels: null,
};

/** A refused attribute value. */
export type OverlayStyleProblem = AttributeProblem;

type Parser = (text: string) => Partial<OverlayStyle> | string;

const numbers = (text: string): number[] => text.trim().split(/[\s,]+/).filter(Boolean).map(Number);

const PARSERS: Readonly<Record<string, Parser>> = {
  colormap: (text) => {
    const name = colormapByName(text);
    return name ? { colormap: name } : `colormap: "${text}" is not a colour map (${colormapChoices()})`;
  },
  'negative-colormap': (text) => {
    if (text.trim() === '') return { negativeColormap: null };
    const name = colormapByName(text);
    return name ? { negativeColormap: name } : `negative-colormap: "${text}" is not a colour map (${colormapChoices()})`;
  },
  range: (text) => {
    if (text.trim() === '') return { range: null };
    const parts = numbers(text);
    if (parts.length !== 2 || !parts.every(Number.isFinite) || parts[0]! < 0 || parts[1]! <= parts[0]!) {
      return `range: "${text}" is not two magnitudes "lo hi" with 0 <= lo < hi`;
    }
    return { range: [parts[0]!, parts[1]!] };
  },
  threshold: (text) => {
    if (text.trim() === '') return { threshold: 0 };
    const value = Number(text);
    return Number.isFinite(value) && value >= 0 ? { threshold: value } : `threshold: "${text}" is not a magnitude >= 0`;
  },
  opacity: (text) => {
    const value = Number(text);
    return Number.isFinite(value) && value >= 0 && value <= 1 ? { opacity: value } : `opacity: "${text}" is not a number from 0 to 1`;
  },
  hidden: (text) => ({ hidden: text !== 'false' }),
  frame: (text) => {
    const value = Number(text);
    return Number.isInteger(value) && value >= 0 ? { frame: value } : `frame: "${text}" is not a frame number (0, 1, 2, ...)`;
  },
  labels: (text) => {
    if (text.trim() === '') return { labels: null };
    const parts = numbers(text);
    return parts.every((v) => Number.isInteger(v) && v >= 0) ? { labels: [...new Set(parts)].sort((a, b) => a - b) } : `labels: "${text}" is not a list of label numbers`;
  },
};

/** The overlay attributes by name (as `<bvv-volume>` spells them). */
export const OVERLAY_ATTRIBUTES = Object.keys(PARSERS);

/** Applies attribute values (by attribute name) to `style`; a value that does not parse is reported and leaves its attribute as it was. */
export function applyOverlayAttributes(style: OverlayStyle, values: Readonly<Record<string, unknown>>): { style: OverlayStyle; problems: OverlayStyleProblem[] } {
  const { spec, problems } = applyAttributeParsers(PARSERS, style, values);
  return { style: spec, problems };
}

/** The magnitudes at the ends of the colour maps: `range`, else `threshold` to the largest magnitude of the data. */
export function overlayRange(style: OverlayStyle, largestMagnitude: number): [number, number] {
  if (style.range) return style.range;
  const lo = style.threshold;
  return [lo, Math.max(largestMagnitude, lo)];
}

/**
 * The colour a scalar overlay gives a value, or null where it draws nothing: values at or above the
 * threshold (and above 0) through `colormap`, values at or below minus the threshold (and below 0)
 * through `negativeColormap` when there is one; the magnitude runs along the map from range lo to
 * hi (8-bit colours of the lookup texture, as the GPU reads them).
 */
export function overlayValueColour(style: OverlayStyle, range: [number, number], value: number): [number, number, number] | null {
  if (!Number.isFinite(value) || value === 0) return null;
  const magnitude = Math.abs(value);
  if (magnitude < style.threshold) return null;
  const map = value > 0 ? style.colormap : style.negativeColormap;
  if (!map) return null;
  const span = range[1] - range[0];
  const t = span > 0 ? (magnitude - range[0]) / span : 1;
  return colormapTexel(map, t).map((c) => c / 255) as [number, number, number];
}

/** Most voxels of the grid the overlays are resampled into (RGBA8: 64 MiB). */
export const MAX_OVERLAY_GRID_VOXELS = 2 ** 24;

/**
 * The grid the overlays are resampled into: the base volume's texture cube, with the base's voxels
 * or, where an overlay's voxels are finer, as many as the finest overlay needs along each edge
 * (so a small overlay voxel is not lost between the base's), scaled down to MAX_OVERLAY_GRID_VOXELS.
 * `edgesMm`: the length of the base cube's three edges.
 */
export function overlayGridDims(baseDims: readonly number[], edgesMm: readonly number[], overlays: readonly { voxelMm: number }[]): [number, number, number] {
  const finest = Math.min(...overlays.map((o) => o.voxelMm).filter((v) => v > 0 && Number.isFinite(v)));
  let dims = [0, 1, 2].map((a) => Math.max(baseDims[a]!, Number.isFinite(finest) ? Math.ceil(edgesMm[a]! / finest - 1e-6) : 0));
  const total = dims[0]! * dims[1]! * dims[2]!;
  if (total > MAX_OVERLAY_GRID_VOXELS) {
    const shrink = Math.cbrt(MAX_OVERLAY_GRID_VOXELS / total);
    dims = dims.map((d) => Math.max(1, Math.floor(d * shrink)));
  }
  return dims as [number, number, number];
}
