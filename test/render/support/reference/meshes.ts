// Surfaces and the network as triangle meshes, built from docs/api.md ("Surfaces and the network")
// and the tessellation docs/architecture.md states; no code of src/render/mesh-geometry.ts.
import type { Network, Surface } from '../../../../src/loaders/types.js';
import { boxOfPoints, type Box } from './camera.js';
import { cross, fromRowMajor, multiply, normalize, transformNormal, transformPoint, translation, type M4, type V3 } from './matrix.js';

/** docs/api.md: surface base colour, 8 bits. */
export const SURFACE_BASE_RGB8: V3 = [209, 204, 199];
/** docs/api.md: network sizes and colours. */
const NODE_RADIUS_MM = 3;
const NODE_SCALE_RANGE: [number, number] = [0.4, 3];
const SINGLE_GROUP_RGB8: V3 = [250, 200, 60];
const EDGE_RADIUS_MM = 1.2;
/** docs/architecture.md: tessellation. */
const SPHERE_RINGS = 8;
const SPHERE_SEGMENTS = 12;
const TUBE_SIDES = 8;
/** docs/api.md: the default overlay range's quantile. */
const OVERLAY_QUANTILE = 0.98;
/** A node sphere's scalar: no minimum weight hides it. */
const NEVER_HIDDEN = 3e38;

export type Colormap = 'grey' | 'red-blue' | 'hot' | 'cool';

export interface ReferenceSurface {
  data: Surface;
  overlay?: Float32Array | null;
}

export interface SurfaceSettings {
  opacity: number;
  /** `overlay-range` "a b"; null = the documented default from the overlays. */
  overlayRange?: [number, number] | null;
  overlayThreshold?: number;
  overlayColormap?: Colormap;
  /** `surfaces-transform`, row-major. */
  transform?: number[];
}

export interface ReferenceNetwork {
  data: Network;
  minWeight?: number;
  /** `network-transform`, row-major. */
  transform?: number[];
}

/** A vertex in world mm with what the mesh shader interpolates. */
export interface MeshVertex {
  position: V3;
  normal: V3;
  /** 0..1 per channel (8-bit values / 255). */
  colour: V3;
  scalar: number;
}

/** Triangles (three vertices each) of one mesh layer, with how its colour is found. */
export interface MeshLayer {
  triangles: MeshVertex[][];
  opacity: number;
  overlay: { range: [number, number]; threshold: number; colormap: Colormap } | null;
}

/** docs/api.md: a colour map is looked up at the nearest of 256 colours, position k / 255. */
const COLORMAP_COLOURS = 256;

/** The nearest of the map's 256 positions to `position` (0..1). */
function nearestColour(position: number): number {
  return Math.round(position * (COLORMAP_COLOURS - 1)) / (COLORMAP_COLOURS - 1);
}

/** docs/api.md's colour maps at t (clamped to 0..1), at the nearest of their 256 colours. */
export function colormap(name: Colormap, t: number): V3 {
  t = Math.min(1, Math.max(0, t));
  if (name === 'grey') {
    // The curvature grey uses the grey map from 25 % to 90 %.
    const g = nearestColour(0.25 + 0.65 * t);
    return [g, g, g];
  }
  t = nearestColour(t);
  if (name === 'cool') return [t, 1 - t, 1];
  if (name === 'red-blue') {
    const [from, to, f]: [V3, V3, number] =
      t < 0.5 ? [[0.15, 0.3, 0.9], [0.95, 0.95, 0.95], t * 2] : [[0.95, 0.95, 0.95], [0.9, 0.15, 0.1], t * 2 - 1];
    return [0, 1, 2].map((c) => from[c]! + (to[c]! - from[c]!) * f) as V3;
  }
  return [t * 3, t * 3 - 1, t * 3 - 2].map((c) => Math.min(1, Math.max(0, c))) as V3;
}

/** docs/api.md: (m, −m), m the ⌊0.98 n⌋-th smallest |value| of all overlays' finite values (1 if 0). */
export function defaultOverlayRange(overlays: (Float32Array | null | undefined)[]): [number, number] {
  const magnitudes: number[] = [];
  for (const overlay of overlays) for (const v of overlay ?? []) if (Number.isFinite(v)) magnitudes.push(Math.abs(v));
  if (magnitudes.length === 0) return [1, -1];
  magnitudes.sort((a, b) => a - b);
  const m = magnitudes[Math.min(magnitudes.length - 1, Math.floor(magnitudes.length * OVERLAY_QUANTILE))]! || 1;
  return [m, -m];
}

/** docs/api.md: the footer's c_ras moves a surface from tkr-RAS into scanner RAS, then surfaces-transform. */
function surfaceToWorld(surface: Surface, transform: number[] | undefined): M4 | null {
  const cras = surface.header.volumeInfo?.cras;
  const shift = cras && cras.every(Number.isFinite) && cras.some((c) => c !== 0) ? translation(cras[0]!, cras[1]!, cras[2]!) : null;
  const user = transform ? fromRowMajor(transform) : null;
  if (shift && user) return multiply(user, shift);
  return shift ?? user;
}

/** docs/architecture.md: a vertex normal is stored as a unit vector, 8 signed bits per component. */
function storedNormal(n: V3): V3 {
  const unit = normalize(n);
  return [Math.round(unit[0] * 127) / 127, Math.round(unit[1] * 127) / 127, Math.round(unit[2] * 127) / 127];
}

/** Area-weighted vertex normals (the sum of the adjacent faces' cross products). */
function vertexNormals(positions: Float32Array, indices: Uint32Array): Float64Array {
  const normals = new Float64Array(positions.length);
  for (let t = 0; t < indices.length; t += 3) {
    const [a, b, c] = [indices[t]! * 3, indices[t + 1]! * 3, indices[t + 2]! * 3];
    const u: V3 = [positions[b]! - positions[a]!, positions[b + 1]! - positions[a + 1]!, positions[b + 2]! - positions[a + 2]!];
    const v: V3 = [positions[c]! - positions[a]!, positions[c + 1]! - positions[a + 1]!, positions[c + 2]! - positions[a + 2]!];
    const n = cross(u, v);
    for (const i of [a, b, c]) for (let k = 0; k < 3; k++) normals[i + k]! += n[k]!;
  }
  return normals;
}

export function surfaceLayers(surfaces: ReferenceSurface[], settings: SurfaceSettings): MeshLayer[] {
  const range = settings.overlayRange ?? defaultOverlayRange(surfaces.map((s) => s.overlay));
  return surfaces.map(({ data, overlay }) => {
    const toWorld = surfaceToWorld(data, settings.transform);
    const normals = vertexNormals(data.positions, data.indices);
    const vertices: MeshVertex[] = [];
    for (let v = 0; v < data.positions.length / 3; v++) {
      const p: V3 = [data.positions[3 * v]!, data.positions[3 * v + 1]!, data.positions[3 * v + 2]!];
      const n = storedNormal([normals[3 * v]!, normals[3 * v + 1]!, normals[3 * v + 2]!]);
      const value = overlay ? overlay[v]! : 0;
      vertices.push({
        position: toWorld ? transformPoint(toWorld, ...p) : p,
        normal: toWorld ? transformNormal(toWorld, ...n) : n,
        colour: SURFACE_BASE_RGB8.map((c) => c / 255) as V3,
        scalar: Number.isFinite(value) ? value : 0,
      });
    }
    const triangles: MeshVertex[][] = [];
    for (let t = 0; t < data.indices.length; t += 3) triangles.push([vertices[data.indices[t]!]!, vertices[data.indices[t + 1]!]!, vertices[data.indices[t + 2]!]!]);
    return {
      triangles,
      opacity: Math.min(1, Math.max(0, settings.opacity)),
      overlay: overlay ? { range, threshold: Math.max(0, settings.overlayThreshold ?? 0), colormap: settings.overlayColormap ?? 'grey' } : null,
    };
  });
}

/** HSL (degrees, 0..1, 0..1) to 8-bit RGB. */
function hslRgb8(h: number, s: number, l: number): V3 {
  const c = (1 - Math.abs(2 * l - 1)) * s;
  const hp = h / 60;
  const x = c * (1 - Math.abs((hp % 2) - 1));
  const sector = Math.floor(hp) % 6;
  const rgb: V3 = [
    [c, x, 0],
    [x, c, 0],
    [0, c, x],
    [0, x, c],
    [x, 0, c],
    [c, 0, x],
  ][sector] as V3;
  const m = l - c / 2;
  return rgb.map((v) => Math.round((v + m) * 255)) as V3;
}

/** The network as one opaque layer: node spheres and edge tubes. */
export function networkLayer(network: ReferenceNetwork): MeshLayer {
  const { nodes, edges } = network.data;
  const toWorld = network.transform ? fromRowMajor(network.transform) : null;
  const place = (p: V3): V3 => (toWorld ? transformPoint(toWorld, ...p) : p);
  const turn = (n: V3): V3 => (toWorld ? transformNormal(toWorld, ...n) : n);
  const positive = nodes.map((n) => n.value).filter((v): v is number => v !== undefined && Number.isFinite(v) && v > 0).sort((a, b) => a - b);
  const median = positive.length > 0 ? positive[positive.length >> 1]! : 1;
  const groups: string[] = [];
  for (const node of nodes) if (!groups.includes(node.group ?? '')) groups.push(node.group ?? '');
  const triangles: MeshVertex[][] = [];

  for (const node of nodes) {
    const scale = node.value !== undefined && node.value > 0 ? Math.cbrt(node.value / median) : 1;
    const r = NODE_RADIUS_MM * Math.min(NODE_SCALE_RANGE[1], Math.max(NODE_SCALE_RANGE[0], scale));
    const g = groups.indexOf(node.group ?? '');
    const rgb = groups.length <= 1 ? SINGLE_GROUP_RGB8 : hslRgb8((g / groups.length) * 360, 0.7, 0.55);
    const colour = rgb.map((c) => c / 255) as V3;
    const vertex = (ring: number, seg: number): MeshVertex => {
      const theta = (ring / SPHERE_RINGS) * Math.PI;
      const phi = (seg / SPHERE_SEGMENTS) * 2 * Math.PI;
      const n: V3 = [Math.sin(theta) * Math.cos(phi), Math.sin(theta) * Math.sin(phi), Math.cos(theta)];
      const p = node.position;
      return { position: place([p[0] + r * n[0], p[1] + r * n[1], p[2] + r * n[2]]), normal: turn(storedNormal(n)), colour, scalar: NEVER_HIDDEN };
    };
    for (let ring = 0; ring < SPHERE_RINGS; ring++) {
      for (let seg = 0; seg < SPHERE_SEGMENTS; seg++) {
        const a = vertex(ring, seg);
        const a1 = vertex(ring, seg + 1);
        const b = vertex(ring + 1, seg);
        const b1 = vertex(ring + 1, seg + 1);
        triangles.push([a, b, a1], [a1, b, b1]);
      }
    }
  }

  const drawn = edges.filter((e) => e.source !== e.target && Number.isFinite(e.weight));
  const maxWeight = Math.max(1e-9, ...drawn.map((e) => Math.abs(e.weight)));
  const minWeight = network.minWeight ?? 0;
  for (const edge of drawn) {
    if (edge.weight < minWeight) continue;
    const p = nodes[edge.source]!.position;
    const q = nodes[edge.target]!.position;
    const w = Math.abs(edge.weight) / maxWeight;
    const r = EDGE_RADIUS_MM * (0.25 + 0.75 * Math.sqrt(w));
    const colour = [255 - 40 * w, 230 - 200 * w, 120 - 100 * w].map((c) => Math.round(c) / 255) as V3;
    const d = normalize([q[0] - p[0], q[1] - p[1], q[2] - p[2]]);
    const helper: V3 = Math.abs(d[0]) < 0.9 ? [1, 0, 0] : [0, 1, 0];
    const u = normalize(cross(d, helper));
    const v = cross(d, u);
    const vertex = (end: V3, side: number): MeshVertex => {
      const angle = (side / TUBE_SIDES) * 2 * Math.PI;
      const n = [0, 1, 2].map((a) => Math.cos(angle) * u[a]! + Math.sin(angle) * v[a]!) as V3;
      return { position: place([end[0] + r * n[0], end[1] + r * n[1], end[2] + r * n[2]]), normal: turn(storedNormal(n)), colour, scalar: edge.weight };
    };
    for (let side = 0; side < TUBE_SIDES; side++) {
      const a = vertex(p, side);
      const b = vertex(p, (side + 1) % TUBE_SIDES);
      const a2 = vertex(q, side);
      const b2 = vertex(q, (side + 1) % TUBE_SIDES);
      triangles.push([a, b, a2], [b, b2, a2]);
    }
  }
  return { triangles, opacity: 1, overlay: null };
}

/** docs/api.md: the surfaces' vertices and the network's node centres, after their transforms. */
export function meshesBox(surfaces: ReferenceSurface[], settings: SurfaceSettings | undefined, network: ReferenceNetwork | undefined): Box | null {
  const points: number[] = [];
  for (const { data } of surfaces) {
    const toWorld = surfaceToWorld(data, settings?.transform);
    for (let v = 0; v < data.positions.length / 3; v++) {
      const p: V3 = [data.positions[3 * v]!, data.positions[3 * v + 1]!, data.positions[3 * v + 2]!];
      points.push(...(toWorld ? transformPoint(toWorld, ...p) : p));
    }
  }
  if (network) {
    const toWorld = network.transform ? fromRowMajor(network.transform) : null;
    for (const node of network.data.nodes) points.push(...(toWorld ? transformPoint(toWorld, ...node.position) : node.position));
  }
  return boxOfPoints(points);
}
