// The colour maps, in one table for tracts, surface overlays and volumes: their names (what the
// attributes accept), their colour stops, and the lookup texture every shader samples (one row of
// COLORMAP_TEXELS texels per map, built from the stops here, so the CPU and the GPU read the same
// colours).

/** RGB 0..1 at a position 0..1 along the map. */
export type ColourStop = readonly [position: number, red: number, green: number, blue: number];

/** Evenly spaced stops from a list of RGB triplets. */
function even(colours: readonly (readonly [number, number, number])[]): ColourStop[] {
  return colours.map(([r, g, b], i) => [i / (colours.length - 1), r, g, b] as const);
}

/**
 * The maps. `viridis` and `cool-warm` are 17 samples (every 1/16) of matplotlib's `viridis` and
 * `coolwarm` (Moreland's diverging map); `cool` runs from cyan to magenta as matplotlib's; `hot` from
 * black through red and yellow to white; `blue-white-red` from blue (low) through white to red
 * (high); `grey` from black to white.
 */
const STOPS = {
  grey: even([
    [0, 0, 0],
    [1, 1, 1],
  ]),
  hot: [
    [0, 0, 0, 0],
    [1 / 3, 1, 0, 0],
    [2 / 3, 1, 1, 0],
    [1, 1, 1, 1],
  ],
  viridis: even([
    [0.267, 0.0049, 0.3294],
    [0.2823, 0.095, 0.4173],
    [0.2788, 0.1755, 0.4834],
    [0.259, 0.2515, 0.5247],
    [0.2297, 0.3224, 0.5457],
    [0.1994, 0.3876, 0.5546],
    [0.1727, 0.4488, 0.5579],
    [0.149, 0.5081, 0.5572],
    [0.1276, 0.5669, 0.5506],
    [0.1206, 0.6258, 0.5335],
    [0.1579, 0.6838, 0.5017],
    [0.2461, 0.7389, 0.452],
    [0.3692, 0.7889, 0.3829],
    [0.516, 0.8312, 0.2943],
    [0.6785, 0.8637, 0.1895],
    [0.8456, 0.8873, 0.0997],
    [0.9932, 0.9062, 0.1439],
  ]),
  cool: even([
    [0, 1, 1],
    [1, 0, 1],
  ]),
  'blue-white-red': even([
    [0.15, 0.3, 0.9],
    [0.95, 0.95, 0.95],
    [0.9, 0.15, 0.1],
  ]),
  'cool-warm': even([
    [0.2298, 0.2987, 0.7537],
    [0.3042, 0.4069, 0.8453],
    [0.3837, 0.5102, 0.9178],
    [0.4677, 0.6056, 0.9685],
    [0.5543, 0.6901, 0.9955],
    [0.6408, 0.7608, 0.9978],
    [0.724, 0.8149, 0.9757],
    [0.8006, 0.8504, 0.93],
    [0.8674, 0.8644, 0.8626],
    [0.9256, 0.8255, 0.7711],
    [0.9595, 0.767, 0.6741],
    [0.9697, 0.6905, 0.5751],
    [0.9567, 0.598, 0.4773],
    [0.9214, 0.4914, 0.3834],
    [0.8654, 0.3711, 0.2958],
    [0.7906, 0.2314, 0.2162],
    [0.7057, 0.0156, 0.1502],
  ]),
} as const satisfies Record<string, readonly ColourStop[]>;

/** A colour map's name. */
export type ColormapName = keyof typeof STOPS;

/** Every map, in the order of their rows in the lookup texture. */
export const COLORMAP_NAMES = Object.keys(STOPS) as ColormapName[];

/** Older names still accepted: `red-blue` (the surface overlays' first name for blue-white-red). */
const ALIASES: Readonly<Record<string, ColormapName>> = { 'red-blue': 'blue-white-red' };

/** Texels per map in the lookup texture. */
export const COLORMAP_TEXELS = 256;

/** The map a name (or an older alias) stands for, else null. */
export function colormapByName(name: string | null | undefined): ColormapName | null {
  if (!name) return null;
  const key = name.trim();
  if (Object.prototype.hasOwnProperty.call(STOPS, key)) return key as ColormapName;
  return Object.prototype.hasOwnProperty.call(ALIASES, key) ? ALIASES[key]! : null;
}

/** The names a colour-map attribute accepts, for messages. */
export function colormapChoices(): string {
  return COLORMAP_NAMES.map((n) => `"${n}"`).join(', ');
}

/** The map's row in the lookup texture. */
export function colormapRow(name: ColormapName): number {
  return COLORMAP_NAMES.indexOf(name);
}

/** The map's colour at `t` (clamped to 0..1), linear between its stops, as 0..1 RGB. */
export function colormapRgb(name: ColormapName, t: number): [number, number, number] {
  const stops: readonly ColourStop[] = STOPS[name];
  const x = Math.min(1, Math.max(0, Number.isNaN(t) ? 0 : t));
  let i = 1;
  while (i < stops.length - 1 && stops[i]![0] < x) i++;
  const [p0, ...from] = stops[i - 1]!;
  const [p1, ...to] = stops[i]!;
  const f = p1 > p0 ? (x - p0) / (p1 - p0) : 0;
  return [0, 1, 2].map((c) => from[c]! + (to[c]! - from[c]!) * f) as [number, number, number];
}

/**
 * The lookup texture's texels: COLORMAP_TEXELS RGBA8 texels per map, one row per map in
 * COLORMAP_NAMES order; texel k holds the colour at t = k / (COLORMAP_TEXELS - 1).
 */
export function colormapTexels(): Uint8Array {
  const out = new Uint8Array(COLORMAP_NAMES.length * COLORMAP_TEXELS * 4);
  COLORMAP_NAMES.forEach((name, row) => {
    for (let k = 0; k < COLORMAP_TEXELS; k++) {
      const rgb = colormapRgb(name, k / (COLORMAP_TEXELS - 1));
      const at = (row * COLORMAP_TEXELS + k) * 4;
      for (let c = 0; c < 3; c++) out[at + c] = Math.round(rgb[c]! * 255);
      out[at + 3] = 255;
    }
  });
  return out;
}

/** The map's colour at `t` as the lookup texture holds it (8 bits, nearest texel): what the GPU shows. */
export function colormapTexel(name: ColormapName, t: number): [number, number, number] {
  const k = Math.round(Math.min(1, Math.max(0, Number.isNaN(t) ? 0 : t)) * (COLORMAP_TEXELS - 1));
  return colormapRgb(name, k / (COLORMAP_TEXELS - 1)).map((v) => Math.round(v * 255)) as [number, number, number];
}

/**
 * The part of a map the surfaces' overlays use: the curvature grey runs from 25 % to 90 % grey, so
 * curvature never turns the cortex black or white; other maps use all of it.
 */
export function surfaceColormapSpan(name: ColormapName): [number, number] {
  return name === 'grey' ? [0.25, 0.9] : [0, 1];
}
