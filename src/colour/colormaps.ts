// The colour maps, in one table: their names (what the attributes accept), the index the mesh
// shader's `u_colormap` switches on (glsl/mesh-frag-main.glsl), and their colour stops, which the
// CPU uses (tract scalars) and the shader spells out for the same stops.

/** RGB 0..1 at a position 0..1 along the map. */
export type ColourStop = readonly [position: number, red: number, green: number, blue: number];

interface ColormapEntry {
  /** `u_colormap` in glsl/mesh-frag-main.glsl. */
  shaderIndex: number;
  stops: readonly ColourStop[];
}

/**
 * `grey` is the surfaces' curvature grey (dark to light, never black or white); `red-blue` runs from
 * blue (low) through white to red (high); `hot` from black through red and yellow to white.
 */
const COLORMAPS = {
  grey: { shaderIndex: 0, stops: [[0, 0.25, 0.25, 0.25], [1, 0.9, 0.9, 0.9]] },
  'red-blue': { shaderIndex: 1, stops: [[0, 0.15, 0.3, 0.9], [0.5, 0.95, 0.95, 0.95], [1, 0.9, 0.15, 0.1]] },
  hot: { shaderIndex: 2, stops: [[0, 0, 0, 0], [1 / 3, 1, 0, 0], [2 / 3, 1, 1, 0], [1, 1, 1, 1]] },
} as const satisfies Record<string, ColormapEntry>;

/** The names a colour-map attribute accepts. */
export type ColormapName = keyof typeof COLORMAPS;

export const COLORMAP_NAMES = Object.keys(COLORMAPS) as ColormapName[];

/** `name` when it is a colour map's name, else null. */
export function colormapByName(name: string | null | undefined): ColormapName | null {
  return name && Object.prototype.hasOwnProperty.call(COLORMAPS, name) ? (name as ColormapName) : null;
}

/** The index of a map in the mesh shader. */
export function colormapShaderIndex(name: ColormapName): number {
  return COLORMAPS[name].shaderIndex;
}

/** The map's colour at `t` (clamped to 0..1), linear between its stops, as 0..1 RGB. */
export function colormapRgb(name: ColormapName, t: number): [number, number, number] {
  const stops: readonly ColourStop[] = COLORMAPS[name].stops;
  const x = Math.min(1, Math.max(0, t));
  let i = 1;
  while (i < stops.length - 1 && stops[i]![0] < x) i++;
  const [p0, ...from] = stops[i - 1]!;
  const [p1, ...to] = stops[i]!;
  const f = p1 > p0 ? (x - p0) / (p1 - p0) : 0;
  return [0, 1, 2].map((c) => from[c]! + (to[c]! - from[c]!) * f) as [number, number, number];
}
