// Tracts as docs/api.md ("Fibres", `min-tract-length`, `tract-offset`, `tract-color`, `tract-groups`)
// states them: which are drawn, where, and in which colour.
import type { Tractogram } from '../../../../src/loaders/types.js';
import { boxOfPoints, type Box } from './camera.js';
import { fromRowMajor, transformPoint, type V3 } from './matrix.js';

/** docs/api.md: the colour of a tract whose start and end coincide, and of a NaN scalar. */
const GREY = 128;
/** docs/api.md: the `blue-white-red` colour map (`red-blue` for surface overlays), the one the tract tests use. */
export const RED_BLUE: [V3, V3, V3] = [
  [0.15, 0.3, 0.9],
  [0.95, 0.95, 0.95],
  [0.9, 0.15, 0.1],
];

/** `blue-white-red` at t in 0..1, linear between its stops. */
export function redBlue(t: number): V3 {
  const [from, to, f] = t < 0.5 ? [RED_BLUE[0], RED_BLUE[1], t * 2] : [RED_BLUE[1], RED_BLUE[2], t * 2 - 1];
  return [0, 1, 2].map((c) => from[c]! + (to[c]! - from[c]!) * f) as V3;
}

export interface ReferenceTracts {
  data: Tractogram;
  minLengthMm: number;
  offsetMm: [number, number, number];
  /**
   * `tract-color`: 'direction' (default) or a TRX array given by values and kind, drawn through
   * `blue-white-red` from `range[0]` to `range[1]` (`tract-range`; the tests set it).
   */
  colour?: { kind: 'dps' | 'dpv'; values: Float32Array; components: number; range: [number, number] };
  /** `tract-groups`: streamline indices to draw (all when absent). */
  include?: ReadonlySet<number>;
  /** `tracts-transform`, row-major. */
  transform?: number[];
  /** `tract-opacity` (1 when absent): below 1 the lines are peeled with translucent surfaces (docs/api.md). */
  opacity?: number;
}

/** A polyline to rasterise: world points and an 8-bit colour per point. */
export interface TractLine {
  points: V3[];
  colours: V3[];
}

function finitePoint(points: Float32Array, p: number): boolean {
  return Number.isFinite(points[3 * p]!) && Number.isFinite(points[3 * p + 1]!) && Number.isFinite(points[3 * p + 2]!);
}

/** The framing box of docs/api.md: finite points of the tracts tract-groups keeps, before transform and offset. */
export function tractsBox(tracts: ReferenceTracts): Box | null {
  const { offsets } = tracts.data;
  const include = tracts.include;
  if (!include) return boxOfPoints(tracts.data.points);
  const keep = new Uint8Array(tracts.data.points.length / 3);
  for (const s of include) for (let p = offsets[s]!; p < offsets[s + 1]!; p++) keep[p] = 1;
  return boxOfPoints(tracts.data.points, (p) => keep[p] === 1);
}

/** docs/api.md: a colour map is looked up at the nearest of this many colours, t = k / (count − 1). */
const COLORMAP_COLOURS = 256;

/**
 * The polylines drawn: tracts of at least `minLengthMm` (arc length over finite points), non-finite
 * points dropped, moved by the transform then the offset (and `extraShiftMm`, a defect), coloured.
 */
export function tractLines(tracts: ReferenceTracts, extraShiftMm: V3 = [0, 0, 0]): TractLine[] {
  const { points, offsets } = tracts.data;
  const transform = tracts.transform ? fromRowMajor(tracts.transform) : null;
  const colour = tracts.colour;
  const range = colour ? colour.range : [0, 1];
  const scalarColour = (value: number): V3 => {
    if (!Number.isFinite(value)) return [GREY, GREY, GREY];
    const t = Math.min(1, Math.max(0, (value - range[0]!) / (range[1]! - range[0]!)));
    const nearest = Math.round(t * (COLORMAP_COLOURS - 1)) / (COLORMAP_COLOURS - 1);
    return redBlue(nearest).map((c) => Math.round(c * 255)) as V3;
  };
  const lines: TractLine[] = [];
  for (let s = 0; s + 1 < offsets.length; s++) {
    if (tracts.include && !tracts.include.has(s)) continue;
    const kept: number[] = [];
    for (let p = offsets[s]!; p < offsets[s + 1]!; p++) if (finitePoint(points, p)) kept.push(p);
    if (kept.length < 2) continue;
    let lengthMm = 0;
    for (let i = 1; i < kept.length; i++) {
      const a = kept[i - 1]!;
      const b = kept[i]!;
      lengthMm += Math.hypot(points[3 * b]! - points[3 * a]!, points[3 * b + 1]! - points[3 * a + 1]!, points[3 * b + 2]! - points[3 * a + 2]!);
    }
    if (lengthMm < tracts.minLengthMm) continue;
    const first = kept[0]!;
    const last = kept[kept.length - 1]!;
    let tractColour: V3;
    if (colour?.kind === 'dps') tractColour = scalarColour(colour.values[s * colour.components]!);
    else {
      const d = [0, 1, 2].map((a) => Math.abs(points[3 * last + a]! - points[3 * first + a]!));
      const norm = Math.hypot(d[0]!, d[1]!, d[2]!);
      tractColour = norm > 0 ? (d.map((v) => Math.round((v / norm) * 255)) as V3) : [GREY, GREY, GREY];
    }
    const line: TractLine = { points: [], colours: [] };
    for (const p of kept) {
      let world: V3 = [points[3 * p]!, points[3 * p + 1]!, points[3 * p + 2]!];
      if (transform) world = transformPoint(transform, ...world);
      line.points.push([0, 1, 2].map((a) => world[a]! + tracts.offsetMm[a]! + extraShiftMm[a]!) as V3);
      line.colours.push(colour?.kind === 'dpv' ? scalarColour(colour.values[p * colour.components]!) : tractColour);
    }
    lines.push(line);
  }
  return lines;
}
