import { mat3, mat4, vec3 } from 'gl-matrix';

/** Most half-spaces `clip-planes` and `clip-box` cut away together (uniform arrays of glsl/cut.glsl and the ray caster). */
export const MAX_CLIP_PLANES = 6;

/** What clip planes may cut (`clip-layers`). */
export type ClipLayer = 'volume' | 'tracts' | 'surfaces' | 'network' | 'slices';
export const CLIP_LAYERS: readonly ClipLayer[] = ['volume', 'tracts', 'surfaces', 'network', 'slices'];

/** The slice planes by name, in axis order: sagittal is x = const, coronal y = const, axial z = const (RAS+ mm). */
export const SLICE_PLANES = ['sagittal', 'coronal', 'axial'] as const;
export type SlicePlane = (typeof SLICE_PLANES)[number];

/** A half-space cut away: the points with a*x + b*y + c*z > d (RAS+ mm), (a, b, c) a unit normal. */
export type ClipPlane = [number, number, number, number];

/** The three orthogonal slice planes through one point. */
export interface SliceState {
  /** The crossing point, RAS+ mm. */
  point: [number, number, number];
  /** Which planes are drawn: sagittal, coronal, axial. */
  shown: [boolean, boolean, boolean];
  /** 1 opaque (a surface the raymarch stops at); below 1 composited in depth order. */
  opacity: number;
  /** Three lines through the crossing point. */
  crosshair: boolean;
}

/** Slices, the tract slab and the clip planes of one frame. */
export interface SceneCuts {
  slices: SliceState;
  /** Tract points farther than this (mm) from every shown plane are not drawn; 0 = off. */
  tractSlabMm: number;
  clipPlanes: ClipPlane[];
  clipLayers: ReadonlySet<ClipLayer>;
}

/** Cuts that change nothing: no plane shown, no slab, no clip planes. */
export const NO_CUTS: SceneCuts = {
  slices: { point: [0, 0, 0], shown: [false, false, false], opacity: 1, crosshair: false },
  tractSlabMm: 0,
  clipPlanes: [],
  clipLayers: new Set<ClipLayer>(['volume']),
};

/** A refused attribute value (the element reports it as `bad-attribute` and keeps the previous one). */
export class CutAttributeError extends Error {}

function numbers(text: string): number[] {
  const trimmed = text.trim();
  return trimmed === '' ? [] : trimmed.split(/[\s,]+/).map(Number);
}

/** `slices="x y z"` (RAS+ mm); empty: null, the volume's centre. */
export function parseSlicePoint(text: string): [number, number, number] | null {
  const values = numbers(text);
  if (values.length === 0) return null;
  if (values.length !== 3 || !values.every(Number.isFinite)) throw new CutAttributeError(`slices takes three numbers "x y z" (RAS+ mm), not "${text}"`);
  return values as [number, number, number];
}

/** `show-slices="axial coronal sagittal"`: any subset, space-separated; empty shows none. */
export function parseShownSlices(text: string): [boolean, boolean, boolean] {
  const shown: [boolean, boolean, boolean] = [false, false, false];
  for (const name of text.trim().split(/[\s,]+/).filter(Boolean)) {
    const index = SLICE_PLANES.indexOf(name.toLowerCase() as SlicePlane);
    if (index < 0) throw new CutAttributeError(`show-slices takes "axial", "coronal" and "sagittal", not "${name}"`);
    shown[index] = true;
  }
  return shown;
}

/** A plane a x + b y + c z > d with its normal made unit length; throws on a zero normal or a non-finite value. */
function clipPlane(values: number[], attribute: string): ClipPlane {
  if (values.length !== 4 || !values.every(Number.isFinite)) throw new CutAttributeError(`${attribute}: each plane is four numbers "a b c d"`);
  const [a, b, c, d] = values as [number, number, number, number];
  const length = Math.hypot(a, b, c);
  if (length < 1e-12) throw new CutAttributeError(`${attribute}: a plane's normal (a, b, c) must not be zero`);
  return [a / length, b / length, c / length, d / length];
}

/** `clip-planes="a b c d, ..."`: up to MAX_CLIP_PLANES half-spaces cut away. */
export function parseClipPlanes(text: string): ClipPlane[] {
  const groups = text.split(/[,;]/).map(numbers).filter((g) => g.length > 0);
  // Commas may also separate numbers: regroup the whole list by fours then.
  const flat = groups.flat();
  const planes = groups.every((g) => g.length === 4) ? groups : flat.length % 4 === 0 ? chunks(flat, 4) : null;
  if (!planes) throw new CutAttributeError(`clip-planes takes groups of four numbers "a b c d, ...", not "${text}"`);
  if (planes.length > MAX_CLIP_PLANES) throw new CutAttributeError(`clip-planes takes at most ${MAX_CLIP_PLANES} planes, not ${planes.length}`);
  return planes.map((plane) => clipPlane(plane, 'clip-planes'));
}

/** `clip-box="x0 y0 z0 x1 y1 z1"` (RAS+ mm): everything outside the box is cut, as six planes; empty: none. */
export function parseClipBox(text: string): ClipPlane[] {
  const values = numbers(text);
  if (values.length === 0) return [];
  if (values.length !== 6 || !values.every(Number.isFinite)) throw new CutAttributeError(`clip-box takes six numbers "x0 y0 z0 x1 y1 z1" (RAS+ mm), not "${text}"`);
  const planes: ClipPlane[] = [];
  for (let axis = 0; axis < 3; axis++) {
    const lo = Math.min(values[axis]!, values[axis + 3]!);
    const hi = Math.max(values[axis]!, values[axis + 3]!);
    const normal = [0, 0, 0];
    normal[axis] = 1;
    planes.push([normal[0]!, normal[1]!, normal[2]!, hi]);
    planes.push([-normal[0]!, -normal[1]!, -normal[2]!, -lo]);
  }
  return planes;
}

/** `clip-layers="volume tracts surfaces network slices"`: what the clip planes cut; empty: the volume only. */
export function parseClipLayers(text: string): Set<ClipLayer> {
  const names = text.trim().split(/[\s,]+/).filter(Boolean);
  if (names.length === 0) return new Set(['volume']);
  const layers = new Set<ClipLayer>();
  for (const name of names) {
    if (!CLIP_LAYERS.includes(name as ClipLayer)) throw new CutAttributeError(`clip-layers takes ${CLIP_LAYERS.join(', ')}, not "${name}"`);
    layers.add(name as ClipLayer);
  }
  return layers;
}

function chunks(values: number[], size: number): number[][] {
  const out: number[][] = [];
  for (let i = 0; i < values.length; i += size) out.push(values.slice(i, i + size));
  return out;
}

/** Whether a world point (RAS+ mm) is cut away by the planes. */
export function clippedAway(planes: readonly ClipPlane[], point: ArrayLike<number>): boolean {
  return planes.some(([a, b, c, d]) => a * point[0]! + b * point[1]! + c * point[2]! > d);
}

/** Whether a tract point (RAS+ mm) is outside the slab: farther than `tractSlabMm` from every shown plane. */
export function outsideSlab(cuts: SceneCuts, point: ArrayLike<number>): boolean {
  if (cuts.tractSlabMm <= 0 || !cuts.slices.shown.some(Boolean)) return false;
  return !cuts.slices.shown.some((shown, axis) => shown && Math.abs(point[axis]! - cuts.slices.point[axis]!) <= cuts.tractSlabMm);
}

/** The uniforms of glsl/cut.glsl for one kind of layer: its clip planes (if clip-layers names it) and, for tracts, the slab. */
export function cutUniforms(cuts: SceneCuts, layer: Exclude<ClipLayer, 'volume'> | 'regions'): Record<string, unknown> {
  // Regions' shapes are never cut: a region is where it is, whatever is cut away around it.
  const planes = layer !== 'regions' && cuts.clipLayers.has(layer) ? cuts.clipPlanes : [];
  const slab = layer === 'tracts' && cuts.slices.shown.some(Boolean) ? cuts.tractSlabMm : 0;
  return {
    u_clipCount: planes.length,
    u_clipPlanes: planeArray(planes),
    u_slabMm: slab,
    u_slabCentre: cuts.slices.point,
    u_slabAxes: cuts.slices.shown.map((s) => (s ? 1 : 0)),
  };
}

/** Planes as the vec4 array uniform (unused entries zero). */
export function planeArray(planes: readonly ClipPlane[]): Float32Array {
  const out = new Float32Array(4 * MAX_CLIP_PLANES);
  planes.slice(0, MAX_CLIP_PLANES).forEach((plane, i) => out.set(plane, 4 * i));
  return out;
}

/**
 * The clip planes in a volume's texture space (t -> textureToWorld t): world n . x > d becomes
 * (Mᵀ n) . t > d - n . o for x = M t + o, so the ray caster can clip its rays' parameter interval.
 */
export function textureSpacePlanes(planes: readonly ClipPlane[], textureToWorld: mat4): ClipPlane[] {
  const linear = mat3.fromMat4(mat3.create(), textureToWorld);
  const transposed = mat3.transpose(mat3.create(), linear);
  const origin = vec3.transformMat4(vec3.create(), [0, 0, 0], textureToWorld);
  return planes.map(([a, b, c, d]) => {
    const n = vec3.transformMat3(vec3.create(), [a, b, c], transposed);
    return [n[0], n[1], n[2], d - (a * origin[0] + b * origin[1] + c * origin[2])];
  });
}
