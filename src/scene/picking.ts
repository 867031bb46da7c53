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

/** Fibres: the drawn segments whose screen distance to the pixel is within their half width (or PICK_TOLERANCE_PX). */
function pickTracts(layer: PickTracts, frame: FrameState, ray: PickRay, px: number, py: number): GeometryHit | null {
  const { geometry, state, tracts } = layer;
  const style = state.style;
  const cuts = frame.cuts;
  const clipTracts = cuts.clipLayers.has('tracts') ? cuts.clipPlanes : [];
  const { worldToClip, view, projection, near } = frame.camera;
  const tractsToWorld = style.transform ?? mat4.create();
  const { points, offsets } = tracts;
  const colouring = style.threshold && layer.colouring?.kind === 'scalar' ? layer.colouring : null;
  const tubes = style.shape === 'tubes';
  const halfWidthPx = (style.widthPx * frame.pixelRatio) / 2;
  const pxPerMmAtUnitDepth = projection[5]! * 0.5 * frame.heightPx;
  const world = vec3.create();
  const clip = vec4.create();
  let best: GeometryHit | null = null;
  for (let tract = 0; tract < state.tractsShown; tract++) {
    if (geometry.lengthsMm[tract]! < style.minLengthMm) continue;
    const s = geometry.sourceStreamline[tract]!;
    // The previous finite point: screen position (device px, y down), view depth (mm), world point, scalar.
    let prev: ScreenPoint | null = null;
    for (let p = offsets[s]!; p < offsets[s + 1]!; p++) {
      const [x, y, z] = [points[3 * p]!, points[3 * p + 1]!, points[3 * p + 2]!];
      if (!Number.isFinite(x) || !Number.isFinite(y) || !Number.isFinite(z)) continue;
      vec3.transformMat4(world, [x, y, z], tractsToWorld);
      vec3.add(world, world, style.offsetMm as unknown as vec3);
      vec4.transformMat4(clip, [world[0], world[1], world[2], 1], worldToClip);
      const here: ScreenPoint = {
        x: ((clip[0] / clip[3] + 1) / 2) * frame.widthPx,
        y: ((1 - clip[1] / clip[3]) / 2) * frame.heightPx,
        depth: -(view[2]! * world[0] + view[6]! * world[1] + view[10]! * world[2] + view[14]!),
        world: vec3.clone(world),
        scalar: colouring ? colouring.values[(colouring.perPoint ? p : s) * colouring.components]! : 0,
      };
      if (prev && prev.depth > near && here.depth > near) {
        const hit = segmentHit(prev, here, px, py);
        if (hit) {
          const depthAt = 1 / ((1 - hit.t3) / prev.depth + hit.t3 / here.depth);
          const reachPx = tubes ? (style.radiusMm * pxPerMmAtUnitDepth) / depthAt : halfWidthPx;
          const point = vec3.lerp(vec3.create(), prev.world, here.world, hit.t3);
          const scalar = prev.scalar + (here.scalar - prev.scalar) * hit.t3;
          const threshold = colouring ? style.threshold : null;
          const kept =
            hit.distancePx <= Math.max(reachPx, PICK_TOLERANCE_PX) &&
            !clippedAway(clipTracts, point) &&
            !outsideSlab(cuts, point) &&
            !(threshold && (!Number.isFinite(scalar) || scalar < threshold[0] || scalar > threshold[1]));
          const distanceMm = rayDistance(ray, point, depthAt) - (tubes ? style.radiusMm : 0);
          if (kept && (!best || distanceMm < best.distanceMm)) {
            best = { distanceMm, point, result: { layer: 'tracts', target: layer.target, streamline: s } };
          }
        }
      }
      prev = here;
    }
  }
  return best;
}

/** A tract point projected for picking. */
interface ScreenPoint {
  x: number;
  y: number;
  depth: number;
  world: vec3;
  scalar: number;
}

/** The ray's length from its origin to `point` (nearly the view depth; exact for picking order). */
function rayDistance(ray: PickRay, point: vec3, fallback: number): number {
  const d = vec3.dot(vec3.sub(vec3.create(), point, ray.origin), ray.direction);
  return Number.isFinite(d) ? d : fallback;
}

/** Screen distance from (px, py) to segment a-b and the perspective-correct 3D parameter of the nearest point. */
function segmentHit(a: { x: number; y: number; depth: number }, b: { x: number; y: number; depth: number }, px: number, py: number): { distancePx: number; t3: number } | null {
  const dx = b.x - a.x;
  const dy = b.y - a.y;
  const length2 = dx * dx + dy * dy;
  const t = length2 > 1e-12 ? Math.max(0, Math.min(1, ((px - a.x) * dx + (py - a.y) * dy) / length2)) : 0;
  const distancePx = Math.hypot(px - (a.x + t * dx), py - (a.y + t * dy));
  if (!Number.isFinite(distancePx)) return null;
  // Screen-linear t to the segment's own parameter (1/depth is linear on screen).
  const t3 = (t / b.depth) / ((1 - t) / a.depth + t / b.depth);
  return { distancePx, t3 };
}

/** Möller-Trumbore: the ray parameter where it meets triangle (a, b, c), or -1. */
function rayTriangle(ray: PickRay, a: vec3, b: vec3, c: vec3): number {
  const e1 = vec3.sub(vec3.create(), b, a);
  const e2 = vec3.sub(vec3.create(), c, a);
  const p = vec3.cross(vec3.create(), ray.direction, e2);
  const det = vec3.dot(e1, p);
  if (Math.abs(det) < 1e-12) return -1;
  const inv = 1 / det;
  const s = vec3.sub(vec3.create(), ray.origin, a);
  const u = vec3.dot(s, p) * inv;
  if (u < 0 || u > 1) return -1;
  const q = vec3.cross(vec3.create(), s, e1);
  const v = vec3.dot(ray.direction, q) * inv;
  if (v < 0 || u + v > 1) return -1;
  const t = vec3.dot(e2, q) * inv;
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
    vec3.transformMat4(p, [positions[i]!, positions[i + 1]!, positions[i + 2]!], transform);
    world.set(p, i);
  }
  const corner = (i: number) => vec3.fromValues(world[3 * i]!, world[3 * i + 1]!, world[3 * i + 2]!);
  let best: GeometryHit | null = null;
  const indices = surface.indices;
  for (let f = 0; f < indices.length; f += 3) {
    const [i, j, k] = [indices[f]!, indices[f + 1]!, indices[f + 2]!];
    const [a, b, c] = [corner(i), corner(j), corner(k)];
    const t = rayTriangle(ray, a, b, c);
    if (t < 0 || (best && t >= best.distanceMm)) continue;
    const point = vec3.scaleAndAdd(vec3.create(), ray.origin, ray.direction, t);
    if (clippedAway(planes, point)) continue;
    const vertex = [i, j, k].reduce((nearest, v) => (vec3.distance(corner(v), point) < vec3.distance(corner(nearest), point) ? v : nearest));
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
