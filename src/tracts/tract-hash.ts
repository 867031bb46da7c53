// Fixed hashes of a streamline's index: the same numbers on every run, machine and engine, so a
// subset (`fraction`, `max-tracts`) and the `random` colours never change between pictures.

/** Seeds that make the fraction hash and the colour hash independent of each other. */
const FRACTION_SEED = 0x9e3779b9;
const COLOUR_SEED = 0x85ebca6b;

/** The 32-bit finaliser of MurmurHash3: every input bit reaches every output bit. */
function mix32(x: number): number {
  x ^= x >>> 16;
  x = Math.imul(x, 0x85ebca6b);
  x ^= x >>> 13;
  x = Math.imul(x, 0xc2b2ae35);
  x ^= x >>> 16;
  return x >>> 0;
}

/**
 * The streamline's place in [0, 1) for `fraction`: a streamline is shown at fraction f when its
 * hash is below f, so the subset of 0.1 lies inside that of 0.2.
 */
export function fractionHash(streamline: number): number {
  return mix32((streamline ^ FRACTION_SEED) >>> 0) / 2 ** 32;
}

/** Saturation and value of the `random` colours (hue from the hash): bright, never grey. */
const RANDOM_SATURATION = 0.75;
const RANDOM_VALUE = 1;

/** The `random` colour of a streamline: a hue from a fixed hash of its index, as 8-bit RGB. */
export function randomTractColour(streamline: number): [number, number, number] {
  const hue = mix32((streamline ^ COLOUR_SEED) >>> 0) / 2 ** 32;
  return hsvToRgb8(hue, RANDOM_SATURATION, RANDOM_VALUE);
}

/** HSV (each 0..1) to 8-bit RGB. */
export function hsvToRgb8(h: number, s: number, v: number): [number, number, number] {
  const sector = Math.floor(h * 6) % 6;
  const f = h * 6 - Math.floor(h * 6);
  const p = v * (1 - s);
  const q = v * (1 - f * s);
  const t = v * (1 - (1 - f) * s);
  const rgb = [
    [v, t, p],
    [q, v, p],
    [p, v, t],
    [p, q, v],
    [t, p, v],
    [v, p, q],
  ][sector]!;
  return [Math.round(rgb[0]! * 255), Math.round(rgb[1]! * 255), Math.round(rgb[2]! * 255)];
}
