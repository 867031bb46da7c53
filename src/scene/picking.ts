import { mat4, vec3, vec4 } from 'gl-matrix';
import type { Network, Surface, Tractogram, Volume } from '../loaders/types.js';
import type { FrameState, MeshFrameState, TractFrameState, VolumeFrameState } from '../render/frame-state.js';
import { networkNodeRadii } from '../render/mesh-geometry.js';
import type { FibreGeometry, TractColouring } from '../tracts/fibre-geometry.js';
import { clippedAway, outsideSlab, SLICE_PLANES, type SceneCuts, type SlicePlane } from './scene-cuts.js';

/** A fibre within this many device pixels of the pointer (or its drawn half width, if wider) is hit. */
export const PICK_TOLERANCE_PX = 3;
/** The volume is picked where its accumulated opacity first passes this (the "as drawn"). */
export const PICK_OPACITY = 0.5;

/** What a pick found: the first thing the pointer's ray meets, as drawn. */
export interface PickResult {
  /** CSS px from the viewer's top-left corner. */
  x: number;
  y: number;
  /** The picked point, RAS+ mm; null on the background. */
  rasMm: [number, number, number] | null;
  /** The volume's voxel at that point (i, j, k) and its value (raw * slope + inter), when the point is inside the volume. */
  voxel: [number, number, number] | null;
  value: number | null;
  layer: 'volume' | 'slice' | 'tracts' | 'surface' | 'network' | null;
  /** The tract layer's `<bvv-tracts>` element (the viewer for its own tract layers), else the viewer; null on the background. */
  target: Element | null;
  /** Tracts: the streamline's index in its file. */
  streamline?: number;
  /** Surfaces: the vertex nearest the hit (of the triangle hit), and its overlay value when there is an overlay. */
  vertex?: number;
  surface?: number;
  overlayValue?: number | null;
  /** Network: the node's index and name. */
  node?: number;
  nodeName?: string;
  /** Slices: which plane. */
  plane?: SlicePlane;
  /**
   * The overlay volumes (`<bvv-volume>`) shown at the picked point, in document order: each one's
   * value at its nearest voxel (a colour overlay's largest channel), and a label's name from its table.
   */
  overlayVolumes?: OverlayPick[];
}

/** One overlay volume's value at a picked point. */
export interface OverlayPick {
  /** The `<bvv-volume>` element. */
  target: Element;
  /** Its voxel (i, j, k) nearest the point, and the value there (raw * slope + inter). */
  voxel: [number, number, number];
  value: number;
  /** A label volume: the label's name in its colour table (absent when the table does not list it). */
  label?: string;
}

/** A tract layer as drawn this frame, with its data. */
export interface PickTracts {
  state: TractFrameState;
  tracts: Tractogram;
  /** The packed layer's summary: which streamlines are drawn, in which order, and their lengths. */
  geometry: Pick<FibreGeometry, 'sourceStreamline' | 'lengthsMm'>;
  /** The scalar colouring's values, when a threshold hides some (else null). */
  colouring: TractColouring | null;
  target: Element;
  /** The regions' selection (a byte per streamline, 0: not selected) when the unselected are not drawn, else null. */
  selected: Uint8Array | null;
}

/** The scene as the picker sees it. */
export interface PickScene {
  frame: FrameState;
  /** The volume's data and how it is shown (also when hidden: slices sample it). */
  volume: { data: Volume; frame: VolumeFrameState } | null;
  /** The volume is drawn by the ray caster (not hidden). */
  volumeShown: boolean;
  tracts: PickTracts[];
  surfaces: { state: MeshFrameState; surface: Surface; overlay: Float32Array | null; index: number }[];
  network: { state: MeshFrameState; network: Network } | null;
  viewer: Element;
}

/** A hit on geometry: its distance along the ray (mm from the eye) and what it was. */
interface GeometryHit {
  distanceMm: number;
  point: vec3;
  result: Partial<PickResult>;
}

/** The pixel's ray in world mm: from the eye (or near plane) through the pixel. */
interface PickRay {
  origin: vec3;
  direction: vec3;
}

/**
 * The first thing the ray through device pixel (px, py) of the frame meets (py down from the top):
 * fibres, surfaces, network nodes and opaque slices by their drawn geometry; the volume (and
 * translucent slices) where the composited opacity first passes PICK_OPACITY before that geometry.
 * On the CPU from the data in memory, so it costs no draw and answers on every rendering path.
 */
export function pickScene(scene: PickScene, px: number, py: number): Omit<PickResult, 'x' | 'y'> {
  const { frame } = scene;
  const ray = pixelRay(frame, px, py);
  const hits: GeometryHit[] = [];
  for (const layer of scene.tracts) {
    const hit = pickTracts(layer, frame, ray, px, py);
    if (hit) hits.push(hit);
  }
  for (const surface of scene.surfaces) {
    const hit = pickSurface(surface, frame.cuts, ray);
    if (hit) hits.push(hit);
  }
  if (scene.network) {
    const hit = pickNetwork(scene.network, frame.cuts, ray);
    if (hit) hits.push(hit);
  }
  const slices = scene.volume ? sliceCrossings(scene.volume, frame.cuts, ray) : [];
  if (frame.cuts.slices.opacity >= 1) {
    for (const crossing of slices) hits.push({ distanceMm: crossing.distanceMm, point: crossing.point, result: { layer: 'slice', plane: crossing.plane } });
  }
  hits.sort((a, b) => a.distanceMm - b.distanceMm);
  const nearest = hits[0] ?? null;
  const stopMm = nearest?.distanceMm ?? Infinity;
  const translucentSlices = frame.cuts.slices.opacity < 1 ? slices.filter((s) => s.distanceMm < stopMm) : [];
  const crossing = scene.volume ? opacityCrossing(scene, ray, stopMm, translucentSlices) : null;
  const chosen: GeometryHit | null = crossing ?? nearest;
  if (!chosen) return { rasMm: null, voxel: null, value: null, layer: null, target: null };
  const rasMm: [number, number, number] = [chosen.point[0]!, chosen.point[1]!, chosen.point[2]!];
  const voxel = scene.volume ? voxelAt(scene.volume.data, scene.volume.frame, rasMm) : null;
  return {
    rasMm,
    voxel: voxel?.index ?? null,
    value: voxel?.value ?? null,
    layer: null,
    target: scene.viewer,
    ...chosen.result,
  } as Omit<PickResult, 'x' | 'y'>;
}

function pixelRay(frame: FrameState, px: number, py: number): PickRay {
  const clipToWorld = mat4.invert(mat4.create(), frame.camera.worldToClip)!;
  const ndcX = (2 * px) / frame.widthPx - 1;
  const ndcY = 1 - (2 * py) / frame.heightPx;
  const near = vec4.transformMat4(vec4.create(), [ndcX, ndcY, -1, 1], clipToWorld);
  const far = vec4.transformMat4(vec4.create(), [ndcX, ndcY, 1, 1], clipToWorld);
  const origin = vec3.fromValues(near[0] / near[3], near[1] / near[3], near[2] / near[3]);
  const direction = vec3.normalize(vec3.create(), vec3.sub(vec3.create(), [far[0] / far[3], far[1] / far[3], far[2] / far[3]], origin));
  return { origin, direction };
}

/**
 * Fibres: the drawn segments whose screen distance to the pixel is within their half width (or
 * PICK_TOLERANCE_PX). Each point is projected with scalar arithmetic and nothing is allocated per
 * point: 715k points take a few ms.
 */
function pickTracts(layer: PickTracts, frame: FrameState, ray: PickRay, px: number, py: number): GeometryHit | null {
  const { geometry, state, tracts } = layer;
  const style = state.style;
  const cuts = frame.cuts;
  const clipTracts = cuts.clipLayers.has('tracts') ? cuts.clipPlanes : [];
  const { view, projection, near } = frame.camera;
  // Tract mm -> world (transform, then offset) -> clip, as one matrix; and the view depth row.
  const tractsToWorld = mat4.clone(style.transform ?? mat4.create());
  const [ox, oy, oz] = style.offsetMm;
  tractsToWorld[12] += ox;
  tractsToWorld[13] += oy;
  tractsToWorld[14] += oz;
  const m = mat4.multiply(mat4.create(), frame.camera.worldToClip, tractsToWorld);
  const d = mat4.multiply(mat4.create(), view, tractsToWorld);
  const { points, offsets } = tracts;
  const colouring = style.threshold && layer.colouring?.kind === 'scalar' ? layer.colouring : null;
  const tubes = style.shape === 'tubes';
  const halfWidthPx = (style.widthPx * frame.pixelRatio) / 2;
  const pxPerMmAtUnitDepth = projection[5]! * 0.5 * frame.heightPx;
  const halfW = frame.widthPx / 2;
  const halfH = frame.heightPx / 2;
  // Farthest a drawn fibre reaches from its axis on screen: segments (and whole streamlines, by their
  // boxes) whose screen box misses the pixel by more are skipped without the distance computation.
  const lineReach = Math.max(halfWidthPx, PICK_TOLERANCE_PX);
  const boxes = streamlineBoxes(tracts);
  const corner = vec4.create();
  let best: GeometryHit | null = null;
  for (let tract = 0; tract < state.tractsShown; tract++) {
    if (geometry.lengthsMm[tract]! < style.minLengthMm) continue;
    const s = geometry.sourceStreamline[tract]!;
    if (layer.selected && !layer.selected[s]) continue;
    if (boxMisses(boxes, s, m, d, near, halfW, halfH, px, py, tubes ? style.radiusMm * pxPerMmAtUnitDepth : 0, lineReach, corner)) continue;
    let havePrev = false;
    let ax = 0, ay = 0, ad = 0, ap = 0;
    for (let p = offsets[s]!; p < offsets[s + 1]!; p++) {
      const x = points[3 * p]!;
      const y = points[3 * p + 1]!;
      const z = points[3 * p + 2]!;
      if (!Number.isFinite(x) || !Number.isFinite(y) || !Number.isFinite(z)) continue;
      const w = m[3]! * x + m[7]! * y + m[11]! * z + m[15]!;
      const bx = halfW * (1 + (m[0]! * x + m[4]! * y + m[8]! * z + m[12]!) / w);
      const by = halfH * (1 - (m[1]! * x + m[5]! * y + m[9]! * z + m[13]!) / w);
      const bd = -(d[2]! * x + d[6]! * y + d[10]! * z + d[14]!);
      if (havePrev && ad > near && bd > near) {
        const reach = tubes ? Math.max((style.radiusMm * pxPerMmAtUnitDepth) / Math.min(ad, bd), PICK_TOLERANCE_PX) : lineReach;
        const inBox = px >= Math.min(ax, bx) - reach && px <= Math.max(ax, bx) + reach && py >= Math.min(ay, by) - reach && py <= Math.max(ay, by) + reach;
        if (inBox) {
          const hit = segmentHit(ax, ay, ad, bx, by, bd, px, py);
          const depthAt = 1 / ((1 - hit.t3) / ad + hit.t3 / bd);
          const reachPx = tubes ? (style.radiusMm * pxPerMmAtUnitDepth) / depthAt : halfWidthPx;
          if (hit.distancePx <= Math.max(reachPx, PICK_TOLERANCE_PX)) {
            const point = tractPoint(points, ap, p, hit.t3, tractsToWorld);
            const scalar = colouring ? scalarAt(colouring, s, ap, p, hit.t3) : 0;
            const threshold = colouring ? style.threshold : null;
            const kept =
              !clippedAway(clipTracts, point) && !outsideSlab(cuts, point) && !(threshold && (!Number.isFinite(scalar) || scalar < threshold[0] || scalar > threshold[1]));
            const distanceMm = rayDistance(ray, point, depthAt) - (tubes ? style.radiusMm : 0);
            if (kept && (!best || distanceMm < best.distanceMm)) {
              best = { distanceMm, point, result: { layer: 'tracts', target: layer.target, streamline: tracts.fileIndices ? tracts.fileIndices[s]! : s } };
            }
          }
        }
      }
      havePrev = true;
      ax = bx;
      ay = by;
      ad = bd;
      ap = p;
    }
  }
  return best;
}

/** Each streamline's box in its own mm (min x, y, z, max x, y, z; empty boxes inverted), made once per tractogram. */
const boxCache = new WeakMap<Tractogram, Float32Array>();

function streamlineBoxes(tracts: Tractogram): Float32Array {
  let boxes = boxCache.get(tracts);
  if (boxes) return boxes;
  const { points, offsets } = tracts;
  const count = Math.max(0, offsets.length - 1);
  boxes = new Float32Array(6 * count);
  for (let s = 0; s < count; s++) {
    let [x0, y0, z0, x1, y1, z1] = [Infinity, Infinity, Infinity, -Infinity, -Infinity, -Infinity];
    for (let p = offsets[s]!; p < offsets[s + 1]!; p++) {
      const x = points[3 * p]!;
      const y = points[3 * p + 1]!;
      const z = points[3 * p + 2]!;
      if (!Number.isFinite(x) || !Number.isFinite(y) || !Number.isFinite(z)) continue;
      x0 = Math.min(x0, x);
      y0 = Math.min(y0, y);
      z0 = Math.min(z0, z);
      x1 = Math.max(x1, x);
      y1 = Math.max(y1, y);
      z1 = Math.max(z1, z);
    }
    boxes.set([x0, y0, z0, x1, y1, z1], 6 * s);
  }
  boxCache.set(tracts, boxes);
  return boxes;
}

/**
 * True when streamline s cannot be under pixel (px, py): its box's eight corners, projected through
 * `m` (tract mm -> clip), cover a screen box that misses the pixel by more than the fibre's reach. A
 * box reaching behind the near plane is never skipped.
 */
function boxMisses(
  boxes: Float32Array,
  s: number,
  m: mat4,
  d: mat4,
  near: number,
  halfW: number,
  halfH: number,
  px: number,
  py: number,
  tubeReachAtUnitDepth: number,
  lineReach: number,
  corner: vec4,
): boolean {
  const o = 6 * s;
  if (!(boxes[o]! <= boxes[o + 3]!)) return true;
  let [sx0, sy0, sx1, sy1, depth] = [Infinity, Infinity, -Infinity, -Infinity, Infinity];
  for (let c = 0; c < 8; c++) {
    const x = boxes[o + (c & 1 ? 3 : 0)]!;
    const y = boxes[o + (c & 2 ? 4 : 1)]!;
    const z = boxes[o + (c & 4 ? 5 : 2)]!;
    const cornerDepth = -(d[2]! * x + d[6]! * y + d[10]! * z + d[14]!);
    if (cornerDepth <= near) return false;
    vec4.transformMat4(corner, [x, y, z, 1], m);
    const cx = halfW * (1 + corner[0] / corner[3]);
    const cy = halfH * (1 - corner[1] / corner[3]);
    sx0 = Math.min(sx0, cx);
    sx1 = Math.max(sx1, cx);
    sy0 = Math.min(sy0, cy);
    sy1 = Math.max(sy1, cy);
    depth = Math.min(depth, cornerDepth);
  }
  const reach = Math.max(lineReach, tubeReachAtUnitDepth / depth);
  return px < sx0 - reach || px > sx1 + reach || py < sy0 - reach || py > sy1 + reach;
}

/** The world point at parameter t between tract points a and b (RAS+ mm, through the layer's transform and offset). */
function tractPoint(points: Float32Array, a: number, b: number, t: number, tractsToWorld: mat4): vec3 {
  const local = vec3.fromValues(
    points[3 * a]! + t * (points[3 * b]! - points[3 * a]!),
    points[3 * a + 1]! + t * (points[3 * b + 1]! - points[3 * a + 1]!),
    points[3 * a + 2]! + t * (points[3 * b + 2]! - points[3 * a + 2]!),
  );
  return vec3.transformMat4(local, local, tractsToWorld);
}

/** A scalar colouring's value between points a and b of streamline s (per point: interpolated; per streamline: its value). */
function scalarAt(colouring: Extract<TractColouring, { kind: 'scalar' }>, s: number, a: number, b: number, t: number): number {
  const { values, components, perPoint } = colouring;
  if (!perPoint) return values[s * components]!;
  return values[a * components]! + t * (values[b * components]! - values[a * components]!);
}

/** The ray's length from its origin to `point` (nearly the view depth; exact for picking order). */
function rayDistance(ray: PickRay, point: vec3, fallback: number): number {
  const d = vec3.dot(vec3.sub(vec3.create(), point, ray.origin), ray.direction);
  return Number.isFinite(d) ? d : fallback;
}

/** Screen distance from (px, py) to segment a-b (device px, with view depths) and the perspective-correct 3D parameter of the nearest point. */
function segmentHit(ax: number, ay: number, ad: number, bx: number, by: number, bd: number, px: number, py: number): { distancePx: number; t3: number } {
  const dx = bx - ax;
  const dy = by - ay;
  const length2 = dx * dx + dy * dy;
  const t = length2 > 1e-12 ? Math.max(0, Math.min(1, ((px - ax) * dx + (py - ay) * dy) / length2)) : 0;
  const distancePx = Math.hypot(px - (ax + t * dx), py - (ay + t * dy));
  // Screen-linear t to the segment's own parameter (1/depth is linear on screen).
  const t3 = t / bd / ((1 - t) / ad + t / bd);
  return { distancePx, t3 };
}

/** Möller-Trumbore: the ray parameter where it meets triangle (i, j, k) of flat positions `p`, or -1; nothing allocated. */
function rayTriangle(ray: PickRay, p: Float32Array, i: number, j: number, k: number): number {
  const [ox, oy, oz] = ray.origin as unknown as [number, number, number];
  const [dx, dy, dz] = ray.direction as unknown as [number, number, number];
  const ax = p[3 * i]!, ay = p[3 * i + 1]!, az = p[3 * i + 2]!;
  const e1x = p[3 * j]! - ax, e1y = p[3 * j + 1]! - ay, e1z = p[3 * j + 2]! - az;
  const e2x = p[3 * k]! - ax, e2y = p[3 * k + 1]! - ay, e2z = p[3 * k + 2]! - az;
  const qx = dy * e2z - dz * e2y, qy = dz * e2x - dx * e2z, qz = dx * e2y - dy * e2x;
  const det = e1x * qx + e1y * qy + e1z * qz;
  if (Math.abs(det) < 1e-12) return -1;
  const inv = 1 / det;
  const sx = ox - ax, sy = oy - ay, sz = oz - az;
  const u = (sx * qx + sy * qy + sz * qz) * inv;
  if (u < 0 || u > 1) return -1;
  const rx = sy * e1z - sz * e1y, ry = sz * e1x - sx * e1z, rz = sx * e1y - sy * e1x;
  const v = (dx * rx + dy * ry + dz * rz) * inv;
  if (v < 0 || u + v > 1) return -1;
  const t = (e2x * rx + e2y * ry + e2z * rz) * inv;
  return t > 0 ? t : -1;
}

function pickSurface(entry: PickScene['surfaces'][number], cuts: SceneCuts, ray: PickRay): GeometryHit | null {
  const { surface, state, overlay } = entry;
  const planes = cuts.clipLayers.has('surfaces') ? cuts.clipPlanes : [];
  const transform = state.transform ?? mat4.create();
  const positions = surface.positions;
  const world = new Float32Array(positions.length);
  const p = vec3.create();
  for (let i = 0; i < positions.length; i += 3) {
    vec3.set(p, positions[i]!, positions[i + 1]!, positions[i + 2]!);
    vec3.transformMat4(p, p, transform);
    world.set(p, i);
  }
  const distance2 = (v: number, point: vec3) => (world[3 * v]! - point[0]!) ** 2 + (world[3 * v + 1]! - point[1]!) ** 2 + (world[3 * v + 2]! - point[2]!) ** 2;
  let best: GeometryHit | null = null;
  const indices = surface.indices;
  for (let f = 0; f < indices.length; f += 3) {
    const [i, j, k] = [indices[f]!, indices[f + 1]!, indices[f + 2]!];
    const t = rayTriangle(ray, world, i, j, k);
    if (t < 0 || (best && t >= best.distanceMm)) continue;
    const point = vec3.scaleAndAdd(vec3.create(), ray.origin, ray.direction, t);
    if (clippedAway(planes, point)) continue;
    const vertex = [i, j, k].reduce((nearest, v) => (distance2(v, point) < distance2(nearest, point) ? v : nearest));
    best = { distanceMm: t, point, result: { layer: 'surface', surface: entry.index, vertex, overlayValue: overlay ? (overlay[vertex] ?? null) : null } };
  }
  return best;
}

function pickNetwork(entry: NonNullable<PickScene['network']>, cuts: SceneCuts, ray: PickRay): GeometryHit | null {
  const { network, state } = entry;
  const planes = cuts.clipLayers.has('network') ? cuts.clipPlanes : [];
  const transform = state.transform ?? mat4.create();
  const radii = networkNodeRadii(network);
  let best: GeometryHit | null = null;
  network.nodes.forEach((node, index) => {
    const centre = vec3.transformMat4(vec3.create(), node.position, transform);
    const r = radii[index]!;
    const toCentre = vec3.sub(vec3.create(), centre, ray.origin);
    const along = vec3.dot(toCentre, ray.direction);
    const miss2 = vec3.squaredLength(toCentre) - along * along;
    if (miss2 > r * r) return;
    const t = along - Math.sqrt(r * r - miss2);
    if (t <= 0 || (best && t >= best.distanceMm)) return;
    const point = vec3.scaleAndAdd(vec3.create(), ray.origin, ray.direction, t);
    if (clippedAway(planes, point)) return;
    best = { distanceMm: t, point, result: { layer: 'network', node: index, nodeName: node.name } };
  });
  return best;
}

/** Where the ray crosses each shown slice plane inside the volume's cube (and not clipped away), nearest first. */
function sliceCrossings(volume: NonNullable<PickScene['volume']>, cuts: SceneCuts, ray: PickRay): { distanceMm: number; point: vec3; plane: SlicePlane }[] {
  const planes = cuts.clipLayers.has('slices') ? cuts.clipPlanes : [];
  const worldToTexture = mat4.invert(mat4.create(), volume.frame.space.textureToWorld)!;
  const crossings: { distanceMm: number; point: vec3; plane: SlicePlane }[] = [];
  cuts.slices.shown.forEach((shown, axis) => {
    const rate = ray.direction[axis]!;
    if (!shown || Math.abs(rate) < 1e-12) return;
    const t = (cuts.slices.point[axis]! - ray.origin[axis]!) / rate;
    if (t <= 0) return;
    const point = vec3.scaleAndAdd(vec3.create(), ray.origin, ray.direction, t);
    const texture = vec3.transformMat4(vec3.create(), point, worldToTexture);
    if ([0, 1, 2].some((a) => texture[a]! < 0 || texture[a]! > 1) || clippedAway(planes, point)) return;
    crossings.push({ distanceMm: t, point, plane: SLICE_PLANES[axis]! });
  });
  return crossings.sort((a, b) => a.distanceMm - b.distanceMm);
}

/**
 * Marches the ray through the volume as the ray caster does (the paper's equations 1 and 4: each
 * sample adds v * Of / s), translucent slices composed where the ray crosses them, and returns
 * where the opacity first reaches PICK_OPACITY before `stopMm`, or null.
 */
function opacityCrossing(scene: PickScene, ray: PickRay, stopMm: number, slices: { distanceMm: number; point: vec3; plane: SlicePlane }[]): GeometryHit | null {
  const { data, frame: volumeFrame } = scene.volume!;
  const cuts = scene.frame.cuts;
  const sliceOpacity = cuts.slices.opacity;
  const space = volumeFrame.space;
  const worldToTexture = mat4.invert(mat4.create(), space.textureToWorld)!;
  const originT = vec3.transformMat4(vec3.create(), ray.origin, worldToTexture);
  const endT = vec3.transformMat4(vec3.create(), vec3.scaleAndAdd(vec3.create(), ray.origin, ray.direction, 1), worldToTexture);
  const directionT = vec3.sub(vec3.create(), endT, originT);
  const [enter, exit] = unitCubeSpan(originT, directionT);
  let accumulated = 0;
  let sliceIndex = 0;
  const composeSlicesBefore = (distanceMm: number): GeometryHit | null => {
    while (sliceIndex < slices.length && slices[sliceIndex]!.distanceMm <= distanceMm) {
      const slice = slices[sliceIndex++]!;
      accumulated += (1 - Math.min(accumulated, 1)) * sliceOpacity;
      if (accumulated >= PICK_OPACITY) return { distanceMm: slice.distanceMm, point: slice.point, result: { layer: 'slice', plane: slice.plane } };
    }
    return null;
  };
  if (scene.volumeShown && exit > enter) {
    const clip = cuts.clipLayers.has('volume') ? cuts.clipPlanes : [];
    const steps = volumeFrame.steps;
    const stepMm = space.longestEdgeMm / steps;
    const sampleAlpha = volumeFrame.opacity / steps;
    const window = volumeFrame.window;
    const width = window.max - window.min || 1;
    const p = vec3.create();
    for (let s = Math.max(enter, 0); s <= Math.min(exit, stopMm); s += stepMm) {
      const sliceHit = composeSlicesBefore(s);
      if (sliceHit) return sliceHit;
      vec3.scaleAndAdd(p, ray.origin, ray.direction, s);
      if (clippedAway(clip, p)) continue;
      const t = vec3.scaleAndAdd(vec3.create(), originT, directionT, s);
      const v = Math.min(1, Math.max(0, (sampleTrilinear(data, t) - window.min) / width));
      accumulated += v * sampleAlpha;
      if (accumulated >= PICK_OPACITY) return { distanceMm: s, point: vec3.clone(p), result: { layer: 'volume' } };
    }
  }
  return composeSlicesBefore(stopMm);
}

/** Entry and exit (in units of `direction`) of origin + t direction through the unit cube. */
function unitCubeSpan(origin: vec3, direction: vec3): [number, number] {
  let enter = -Infinity;
  let exit = Infinity;
  for (let a = 0; a < 3; a++) {
    const d = direction[a]!;
    if (Math.abs(d) < 1e-12) {
      if (origin[a]! < 0 || origin[a]! > 1) return [1, 0];
      continue;
    }
    const t0 = (0 - origin[a]!) / d;
    const t1 = (1 - origin[a]!) / d;
    enter = Math.max(enter, Math.min(t0, t1));
    exit = Math.min(exit, Math.max(t0, t1));
  }
  return [enter, exit];
}

/** The scaled value (raw * slope + inter) of frame 0 at texture point t (0..1, voxel centres at (i + 0.5) / n), trilinear with clamp-to-edge. */
export function sampleTrilinear(volume: Volume, t: ArrayLike<number>): number {
  const [nx, ny, nz] = [volume.dims[0] ?? 1, volume.dims[1] ?? 1, volume.dims[2] ?? 1];
  const c = [t[0]! * nx - 0.5, t[1]! * ny - 0.5, t[2]! * nz - 0.5].map((v, a) => Math.min(Math.max(v, 0), [nx, ny, nz][a]! - 1));
  const i0 = c.map(Math.floor);
  const f = c.map((v, a) => v - i0[a]!);
  const i1 = i0.map((v, a) => Math.min(v + 1, [nx, ny, nz][a]! - 1));
  const at = (i: number, j: number, k: number) => volume.data[i + nx * (j + ny * k)]! * volume.slope + volume.inter;
  let sum = 0;
  for (let corner = 0; corner < 8; corner++) {
    const pick = [corner & 1, (corner >> 1) & 1, (corner >> 2) & 1];
    const weight = pick.reduce((w, bit, a) => w * (bit ? f[a]! : 1 - f[a]!), 1);
    if (weight === 0) continue;
    sum += weight * at(pick[0] ? i1[0]! : i0[0]!, pick[1] ? i1[1]! : i0[1]!, pick[2] ? i1[2]! : i0[2]!);
  }
  return sum;
}

/** The voxel (nearest centre) at a world point and its value, or null outside the volume. */
function voxelAt(volume: Volume, frame: VolumeFrameState, rasMm: [number, number, number]): { index: [number, number, number]; value: number } | null {
  const worldToTexture = mat4.invert(mat4.create(), frame.space.textureToWorld)!;
  const t = vec3.transformMat4(vec3.create(), rasMm, worldToTexture);
  const dims = [volume.dims[0] ?? 1, volume.dims[1] ?? 1, volume.dims[2] ?? 1];
  const index = [0, 1, 2].map((a) => Math.round(t[a]! * dims[a]! - 0.5)) as [number, number, number];
  if (index.some((v, a) => v < 0 || v >= dims[a]!)) return null;
  const raw = volume.data[index[0] + dims[0]! * (index[1] + dims[1]! * index[2])]!;
  return { index, value: raw * volume.slope + volume.inter };
}
