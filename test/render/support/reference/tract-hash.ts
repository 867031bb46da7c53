// The per-streamline hashes as docs/api.md ("Tract layers": `fraction`, `color="random"`) states
// them, written from the document: MurmurHash3's 32-bit finaliser of the index xor a seed, over 2³².
import type { V3 } from './matrix.js';

/** docs/api.md: the seed of the `fraction` hash and the one of the `random` colours. */
const SEEDS = { fraction: 0x9e3779b9, colour: 0x85ebca6b } as const;

/** fmix32 of MurmurHash3 (Appleby): xor-shift 16, × 0x85ebca6b, xor-shift 13, × 0xc2b2ae35, xor-shift 16. */
function finalise(key: number): number {
  let h = key >>> 0;
  for (const [shift, multiplier] of [
    [16, 0x85ebca6b],
    [13, 0xc2b2ae35],
  ] as const) {
    h = Math.imul(h ^ (h >>> shift), multiplier) >>> 0;
  }
  return (h ^ (h >>> 16)) >>> 0;
}

/** Streamline i's place in [0, 1): shown at `fraction` f when below f. */
export function referenceFractionHash(streamline: number): number {
  return finalise(streamline ^ SEEDS.fraction) / 4294967296;
}

/** The `random` colour of streamline i: hue from its colour hash, saturation 0.75, value 1, 8-bit RGB. */
export function referenceRandomColour(streamline: number): V3 {
  const hue = finalise(streamline ^ SEEDS.colour) / 4294967296;
  const saturation = 0.75;
  // HSV to RGB (value 1): each channel 1 − s · clamp(2 − |(6h − offset) mod 6 − 3|... written as the
  // distance of the hue from the channel's own hue on the colour wheel.
  const channel = (n: number) => {
    const k = (n + hue * 6) % 6;
    return 1 - saturation * Math.max(0, Math.min(k, 4 - k, 1));
  };
  return [channel(5), channel(3), channel(1)].map((c) => Math.round(c * 255)) as V3;
}
