// A CPU rasteriser for the geometry the ray caster stops at: one-pixel lines (OpenGL's diamond-exit
// rule, or the one-pixel rectangle some implementations use) and triangles (pixel centres inside,
// vertices on the implementation's sub-pixel grid, perspective-correct interpolation), into a colour
// + depth target with the depth test LESS; translucent triangles keep every fragment per pixel so
// that the nearest layers can be peeled afterwards.
import { dot, normalize, transform, type M4, type V3 } from './matrix.js';
import { colormap, type MeshLayer, type MeshVertex } from './meshes.js';

/** docs/api.md: ambient share of the headlight. */
const AMBIENT = 0.3;
/**
 * Line pixels whose choice a sub-pixel move of this much (window px) would flip are left out of the
 * comparison. OpenGL ES requires 4 bits of sub-pixel precision (GL_SUBPIXEL_BITS ≥ 4), so line ends
 * may move by up to 1/32 px, and engines implement the diamond-exit rule differently (ANGLE, under
 * Chromium, emulates it in a fragment shader on unsnapped positions; Mesa snaps them): near such a
 * tie, which of two pixels a fibre covers is the implementation's choice.
 */
export const AMBIGUOUS_PX = 1 / 32;

/**
 * How the engine draws a one-pixel line, of the two rules OpenGL ES allows (a fragment more or less
 * at each end): 'diamond', the spec's diamond-exit rule (Mesa llvmpipe), or 'rectangle', the pixel
 * centres inside the segment's one-pixel-wide rectangle (ANGLE's emulation over Vulkan, SwiftShader).
 */
export type LineRule = 'diamond' | 'rectangle';

/** A translucent fragment: window depth and premultiplied colour with its opacity, 8 bits each. */
export interface LayerFragment {
  depth: number;
  rgba: [number, number, number, number];
}

/** The geometry pass's targets, rows bottom-up (window coordinates), colours 0..1. */
export class GeometryTarget {
  readonly colour: Float64Array;
  readonly depth: Float64Array;
  readonly fragments: (LayerFragment[] | undefined)[];
  /**
   * Nearest window depth of a line pixel that is the implementation's choice (see AMBIGUOUS_PX), 1 where
   * there is none: the pixel is undecided only where that fragment would be in front (isAmbiguous).
   */
  readonly ambiguousDepth: Float64Array;

  constructor(
    readonly width: number,
    readonly height: number,
    /** The implementation's sub-pixel precision: triangle vertices snap to 2^-bits px (not at all when undefined). */
    readonly subpixelBits?: number,
    readonly lineRule: LineRule = 'diamond',
  ) {
    this.colour = new Float64Array(width * height * 3);
    this.depth = new Float64Array(width * height).fill(1);
    this.fragments = new Array(width * height);
    this.ambiguousDepth = new Float64Array(width * height).fill(1);
  }

  markAmbiguous(x: number, y: number, z: number): void {
    if (x < 0 || y < 0 || x >= this.width || y >= this.height || !(z >= 0 && z <= 1)) return;
    const i = y * this.width + x;
    if (z < this.ambiguousDepth[i]!) this.ambiguousDepth[i] = z;
  }

  /**
   * Whether pixel i (bottom-up rows) depends on a tie: an undecided line fragment at or in front of
   * what the pixel shows. Behind the nearest drawn fragment, whether the GPU drew it changes nothing.
   */
  isAmbiguous(i: number): boolean {
    return this.ambiguousDepth[i]! < 1 && this.ambiguousDepth[i]! <= this.depth[i]!;
  }

  /** An opaque fragment through the depth test LESS; the target stores 8 bits per channel. */
  plot(x: number, y: number, z: number, rgb: ArrayLike<number>): void {
    if (x < 0 || y < 0 || x >= this.width || y >= this.height || !(z >= 0 && z <= 1)) return;
    const i = y * this.width + x;
    if (!(z < this.depth[i]!)) return;
    this.depth[i] = z;
    for (let c = 0; c < 3; c++) this.colour[3 * i + c] = quantise(rgb[c]!);
  }

  addFragment(x: number, y: number, z: number, rgba: [number, number, number, number]): void {
    if (x < 0 || y < 0 || x >= this.width || y >= this.height || !(z >= 0 && z <= 1)) return;
    const i = y * this.width + x;
    (this.fragments[i] ??= []).push({ depth: z, rgba: rgba.map(quantise) as [number, number, number, number] });
  }
}

/** A value 0..1 stored in an 8-bit channel. */
export function quantise(v: number): number {
  return Math.round(Math.min(1, Math.max(0, v)) * 255) / 255;
}

interface WindowPoint {
  x: number;
  y: number;
  z: number;
  w: number;
}

/**
 * Window coordinates of a world point; with `subpixelBits`, x and y snapped to the nearest point of
 * the implementation's sub-pixel grid (2^-bits px), as triangle set-up does.
 */
function toWindow(worldToClip: M4, p: ArrayLike<number>, target: GeometryTarget, subpixelBits?: number): WindowPoint | null {
  const c = transform(worldToClip, p[0]!, p[1]!, p[2]!);
  if (!(c[3] > 0)) return null;
  let x = ((c[0] / c[3] + 1) / 2) * target.width;
  let y = ((c[1] / c[3] + 1) / 2) * target.height;
  if (subpixelBits !== undefined) {
    const grid = 2 ** subpixelBits;
    x = Math.round(x * grid) / grid;
    y = Math.round(y * grid) / grid;
  }
  return { x, y, z: (c[2] / c[3] + 1) / 2, w: c[3] };
}

/** Smallest L1 distance from the centre (cx, cy) to the segment a-b. */
function l1Distance(a: WindowPoint, b: WindowPoint, cx: number, cy: number): number {
  const dx = b.x - a.x;
  const dy = b.y - a.y;
  const at = (t: number) => Math.abs(a.x + t * dx - cx) + Math.abs(a.y + t * dy - cy);
  const clamp = (t: number) => Math.min(1, Math.max(0, t));
  let best = Math.min(at(0), at(1));
  if (dx !== 0) best = Math.min(best, at(clamp((cx - a.x) / dx)));
  if (dy !== 0) best = Math.min(best, at(clamp((cy - a.y) / dy)));
  return best;
}

/**
 * A one-pixel line from a to b (world mm) with per-end 8-bit colours, by the target's line rule:
 * OpenGL's diamond-exit rule (a fragment for each pixel whose diamond |x − xc| + |y − yc| < ½ the
 * segment leaves, none where b lies inside it) or the rectangle rule. Depth is linear in window
 * space, colour perspective-correct, both at the fragment centre's projection onto the segment.
 * With `opacity` below 1 each fragment is a translucent one (premultiplied), peeled like a surface's.
 */
export function drawLine(target: GeometryTarget, worldToClip: M4, a: V3, b: V3, colourA: V3, colourB: V3, opacity = 1): void {
  const pa = toWindow(worldToClip, a, target);
  const pb = toWindow(worldToClip, b, target);
  if (!pa || !pb) return;
  const dx = pb.x - pa.x;
  const dy = pb.y - pa.y;
  const length2 = dx * dx + dy * dy;
  if (length2 === 0) return;
  const xMajor = Math.abs(dx) >= Math.abs(dy);
  const [from, to] = xMajor ? [Math.min(pa.x, pb.x), Math.max(pa.x, pb.x)] : [Math.min(pa.y, pb.y), Math.max(pa.y, pb.y)];
  for (let major = Math.floor(from) - 1; major <= Math.floor(to) + 1; major++) {
    const centre = major + 0.5;
    // Where the line crosses this column (row) centre, clamped to the segment.
    const t = Math.min(1, Math.max(0, xMajor ? (centre - pa.x) / dx : (centre - pa.y) / dy));
    const minor = xMajor ? pa.y + t * dy : pa.x + t * dx;
    for (let m = Math.floor(minor) - 1; m <= Math.floor(minor) + 1; m++) {
      const [px, py] = xMajor ? [major, m] : [m, major];
      const cx = px + 0.5;
      const cy = py + 0.5;
      // Depth where the fragment would be: linear in window space at the centre's projection.
      const s = Math.min(1, Math.max(0, ((cx - pa.x) * dx + (cy - pa.y) * dy) / length2));
      const z = pa.z + s * (pb.z - pa.z);
      if (target.lineRule === 'rectangle') {
        // The pixel centres inside the segment's one-pixel-wide rectangle whose minor-axis distance
        // to the line is at most ½ (ANGLE's emulation of the diamond-exit rule, as SwiftShader draws).
        const along = ((cx - pa.x) * dx + (cy - pa.y) * dy) / length2;
        const at = xMajor ? (cx - pa.x) / dx : (cy - pa.y) / dy;
        const off = Math.abs(xMajor ? pa.y + at * dy - cy : pa.x + at * dx - cx);
        const tieAlong = AMBIGUOUS_PX / Math.sqrt(length2);
        if (Math.abs(off - 0.5) < AMBIGUOUS_PX || (off <= 0.5 && (Math.abs(along) < tieAlong || Math.abs(along - 1) < tieAlong))) target.markAmbiguous(px, py, z);
        if (!(along >= 0 && along <= 1 && off <= 0.5)) continue;
      } else {
        const reach = l1Distance(pa, pb, cx, cy);
        const endInside = Math.abs(pb.x - cx) + Math.abs(pb.y - cy);
        if (Math.abs(reach - 0.5) < AMBIGUOUS_PX || (reach < 0.5 && Math.abs(endInside - 0.5) < AMBIGUOUS_PX)) target.markAmbiguous(px, py, z);
        if (reach >= 0.5 || endInside < 0.5) continue;
      }
      const wa = (1 - s) / pa.w;
      const wb = s / pb.w;
      const rgb = [0, 1, 2].map((c) => (wa * colourA[c]! + wb * colourB[c]!) / (wa + wb) / 255);
      if (opacity >= 1) target.plot(px, py, z, rgb);
      else target.addFragment(px, py, z, [rgb[0]! * opacity, rgb[1]! * opacity, rgb[2]! * opacity, opacity]);
    }
  }
}

/**
 * The mesh shader's colour of a fragment: overlay or vertex colour, then the two-sided headlight.
 * `n` is the interpolated normal, `toEye` the interpolated eye - position, `colour` and `scalar` the
 * interpolated vertex colour and overlay value.
 */
function shade(layer: MeshLayer, n: V3, toEye: V3, colour: V3, scalar: number): V3 {
  let base = colour;
  const overlay = layer.overlay;
  if (overlay && Math.abs(scalar) >= overlay.threshold) {
    const span = overlay.range[1] - overlay.range[0];
    base = colormap(overlay.colormap, (scalar - overlay.range[0]) / (Math.abs(span) > 1e-9 ? span : 1e-9));
  }
  const facing = Math.abs(dot(normalize(n), normalize(toEye)));
  const light = AMBIENT + (1 - AMBIENT) * facing;
  return [base[0] * light, base[1] * light, base[2] * light];
}

/** A pixel centre on an edge belongs to the triangle on its top or left side, so shared edges draw once. */
function topLeft(ax: number, ay: number, bx: number, by: number): boolean {
  return ay === by ? bx < ax : by > ay;
}

/**
 * Rasterises a mesh layer: opaque layers into colour + depth, translucent ones as fragment lists.
 * Vertices snap to the implementation's sub-pixel grid first: at 128 px the network's tubes are a
 * pixel or two wide, and which pixel centres they cover depends on it (SwiftShader snaps to 1/16 px,
 * Mesa llvmpipe to 1/256).
 */
export function drawMeshLayer(target: GeometryTarget, worldToClip: M4, eye: V3, layer: MeshLayer): void {
  const { width, height } = target;
  const opaque = layer.opacity >= 1;
  for (const triangle of layer.triangles) {
    const p = triangle.map((v) => toWindow(worldToClip, v.position, target, target.subpixelBits));
    if (!p[0] || !p[1] || !p[2]) continue;
    let [p0, p1, p2] = p as [WindowPoint, WindowPoint, WindowPoint];
    let [v0, v1, v2] = triangle as [MeshVertex, MeshVertex, MeshVertex];
    let area = (p1.x - p0.x) * (p2.y - p0.y) - (p2.x - p0.x) * (p1.y - p0.y);
    if (area === 0) continue;
    if (area < 0) {
      // Counter-clockwise in window space, so every edge function is positive inside.
      [p1, p2] = [p2, p1];
      [v1, v2] = [v2, v1];
      area = -area;
    }
    const minX = Math.max(0, Math.floor(Math.min(p0.x, p1.x, p2.x)));
    const maxX = Math.min(width - 1, Math.ceil(Math.max(p0.x, p1.x, p2.x)));
    const minY = Math.max(0, Math.floor(Math.min(p0.y, p1.y, p2.y)));
    const maxY = Math.min(height - 1, Math.ceil(Math.max(p0.y, p1.y, p2.y)));
    const edge = (a: WindowPoint, b: WindowPoint, x: number, y: number) => (b.x - a.x) * (y - a.y) - (b.y - a.y) * (x - a.x);
    const tl = [topLeft(p1.x, p1.y, p2.x, p2.y), topLeft(p2.x, p2.y, p0.x, p0.y), topLeft(p0.x, p0.y, p1.x, p1.y)];
    for (let y = minY; y <= maxY; y++) {
      for (let x = minX; x <= maxX; x++) {
        const cx = x + 0.5;
        const cy = y + 0.5;
        const e = [edge(p1, p2, cx, cy), edge(p2, p0, cx, cy), edge(p0, p1, cx, cy)];
        if (!e.every((value, i) => value > 0 || (value === 0 && tl[i]))) continue;
        const l0 = e[0]! / area;
        const l1 = e[1]! / area;
        const l2 = e[2]! / area;
        const z = l0 * p0.z + l1 * p1.z + l2 * p2.z;
        const q0 = l0 / p0.w;
        const q1 = l1 / p1.w;
        const q2 = l2 / p2.w;
        const sum = q0 + q1 + q2;
        const m0 = q0 / sum;
        const m1 = q1 / sum;
        const m2 = q2 / sum;
        const mix3 = (a: V3, b: V3, c: V3): V3 => [m0 * a[0] + m1 * b[0] + m2 * c[0], m0 * a[1] + m1 * b[1] + m2 * c[1], m0 * a[2] + m1 * b[2] + m2 * c[2]];
        const position = mix3(v0.position, v1.position, v2.position);
        const toEye: V3 = [eye[0] - position[0], eye[1] - position[1], eye[2] - position[2]];
        const lit = shade(layer, mix3(v0.normal, v1.normal, v2.normal), toEye, mix3(v0.colour, v1.colour, v2.colour), m0 * v0.scalar + m1 * v1.scalar + m2 * v2.scalar);
        if (opaque) target.plot(x, y, z, lit);
        else target.addFragment(x, y, z, [lit[0] * layer.opacity, lit[1] * layer.opacity, lit[2] * layer.opacity, layer.opacity]);
      }
    }
  }
}
