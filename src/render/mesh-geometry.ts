import { vec3 } from 'gl-matrix';
import type { Network, Surface, Volume } from '../loaders/types.js';
import { labelMask, type LabelMask } from '../tracts/selection.js';

/** Bytes per mesh vertex: position float32 x3, normal snorm8 x4, colour unorm8 x4, scalar float32. */
export const MESH_VERTEX_BYTES = 24;
/** Scalar of vertices that no threshold hides (surfaces, nodes). */
export const ALWAYS_SHOWN = 3.0e38;
/** Light grey of a surface without an overlay. */
export const SURFACE_BASE_COLOUR: [number, number, number] = [0.82, 0.8, 0.78];

/**
 * A triangle mesh packed for the GPU: one interleaved vertex buffer (position in mm, normal, colour,
 * and a scalar: the overlay value of a surface vertex, the weight of an edge-tube vertex) and 32-bit
 * triangle indices.
 */
export interface MeshGeometry {
  vertices: Uint8Array;
  vertexCount: number;
  indices: Uint32Array;
  boxMin: [number, number, number];
  boxMax: [number, number, number];
}

/** Builds the interleaved buffer from plain arrays (normals are normalised here). */
export function packMesh(
  positions: Float32Array,
  normals: Float32Array,
  colours: Uint8Array,
  scalars: Float32Array,
  indices: Uint32Array,
): MeshGeometry {
  const n = positions.length / 3;
  const vertices = new Uint8Array(n * MESH_VERTEX_BYTES);
  const view = new DataView(vertices.buffer);
  const min: [number, number, number] = [Infinity, Infinity, Infinity];
  const max: [number, number, number] = [-Infinity, -Infinity, -Infinity];
  for (let v = 0; v < n; v++) {
    const o = v * MESH_VERTEX_BYTES;
    for (let a = 0; a < 3; a++) {
      const p = positions[3 * v + a]!;
      view.setFloat32(o + 4 * a, p, true);
      if (p < min[a]!) min[a] = p;
      if (p > max[a]!) max[a] = p;
    }
    const nx = normals[3 * v]!;
    const ny = normals[3 * v + 1]!;
    const nz = normals[3 * v + 2]!;
    const length = Math.hypot(nx, ny, nz) || 1;
    view.setInt8(o + 12, Math.round((nx / length) * 127));
    view.setInt8(o + 13, Math.round((ny / length) * 127));
    view.setInt8(o + 14, Math.round((nz / length) * 127));
    vertices.set(colours.subarray(4 * v, 4 * v + 4), o + 16);
    view.setFloat32(o + 20, scalars[v]!, true);
  }
  if (n === 0) {
    min.fill(0);
    max.fill(0);
  }
  return { vertices, vertexCount: n, indices, boxMin: min, boxMax: max };
}

/** Area-weighted vertex normals of a triangle mesh. */
export function vertexNormals(positions: Float32Array, indices: Uint32Array): Float32Array {
  const normals = new Float32Array(positions.length);
  for (let t = 0; t < indices.length; t += 3) {
    const a = indices[t]! * 3;
    const b = indices[t + 1]! * 3;
    const c = indices[t + 2]! * 3;
    const ux = positions[b]! - positions[a]!;
    const uy = positions[b + 1]! - positions[a + 1]!;
    const uz = positions[b + 2]! - positions[a + 2]!;
    const vx = positions[c]! - positions[a]!;
    const vy = positions[c + 1]! - positions[a + 1]!;
    const vz = positions[c + 2]! - positions[a + 2]!;
    // The cross product's length is twice the area: larger faces weigh more.
    const nx = uy * vz - uz * vy;
    const ny = uz * vx - ux * vz;
    const nz = ux * vy - uy * vx;
    for (const i of [a, b, c]) {
      normals[i] += nx;
      normals[i + 1] += ny;
      normals[i + 2] += nz;
    }
  }
  return normals;
}

/**
 * A cortical surface with its overlay (per-vertex values, e.g. curvature) as the scalar; the
 * colour map is applied in the shader, so the range and threshold are uniforms.
 */
export function buildSurfaceMesh(surface: Surface, overlay: Float32Array | null): MeshGeometry {
  const n = surface.positions.length / 3;
  if (overlay && overlay.length !== n) {
    throw new RangeError(`the overlay has ${overlay.length} values but the surface has ${n} vertices`);
  }
  const colours = new Uint8Array(n * 4);
  const base = SURFACE_BASE_COLOUR.map((c) => Math.round(c * 255));
  for (let v = 0; v < n; v++) colours.set([base[0]!, base[1]!, base[2]!, 255], 4 * v);
  const scalars = overlay ? Float32Array.from(overlay, (x) => (Number.isFinite(x) ? x : 0)) : new Float32Array(n);
  return packMesh(surface.positions, vertexNormals(surface.positions, surface.indices), colours, scalars, surface.indices);
}

/** How a network is drawn. */
export interface NetworkStyle {
  /** Radius of a node sphere with the median value (mm). */
  nodeRadiusMm: number;
  /** Radius of the heaviest edge's tube (mm); lighter edges are thinner, down to a quarter of it. */
  edgeRadiusMm: number;
}

export const DEFAULT_NETWORK_STYLE: NetworkStyle = { nodeRadiusMm: 3, edgeRadiusMm: 1.2 };

/** Sphere tessellation: rings and segments. */
const SPHERE_RINGS = 8;
const SPHERE_SEGMENTS = 12;
/** Sides of an edge tube. */
const TUBE_SIDES = 8;

/** Each node's sphere radius in mm: the style's radius scaled by the cube root of its value over the median value (0.4 to 3 times). */
export function networkNodeRadii(network: Network, style: NetworkStyle = DEFAULT_NETWORK_STYLE): number[] {
  const values = network.nodes.map((n) => n.value).filter((v): v is number => v !== undefined && Number.isFinite(v) && v > 0);
  const medianValue = values.length > 0 ? [...values].sort((a, b) => a - b)[values.length >> 1]! : 1;
  return network.nodes.map((node) => {
    const scale = node.value !== undefined && node.value > 0 ? Math.cbrt(node.value / medianValue) : 1;
    return style.nodeRadiusMm * Math.min(3, Math.max(0.4, scale));
  });
}

/**
 * Nodes as spheres (radius by value, colour by group) and edges as tubes (radius and colour by
 * weight, the weight as the scalar so a minimum-weight threshold hides them in the vertex shader).
 */
export function buildNetworkMesh(network: Network, style: NetworkStyle = DEFAULT_NETWORK_STYLE): MeshGeometry {
  const nodes = network.nodes;
  const edges = network.edges.filter((e) => e.source !== e.target && Number.isFinite(e.weight));
  const radii = networkNodeRadii(network, style);
  const maxWeight = Math.max(1e-9, ...edges.map((e) => Math.abs(e.weight)));
  const groups = [...new Set(nodes.map((n) => n.group ?? ''))];

  const sphereVertices = (SPHERE_RINGS + 1) * (SPHERE_SEGMENTS + 1);
  const sphereTriangles = SPHERE_RINGS * SPHERE_SEGMENTS * 2;
  const tubeVertices = 2 * TUBE_SIDES;
  const tubeTriangles = 2 * TUBE_SIDES;
  const vertexCount = nodes.length * sphereVertices + edges.length * tubeVertices;
  const positions = new Float32Array(vertexCount * 3);
  const normals = new Float32Array(vertexCount * 3);
  const colours = new Uint8Array(vertexCount * 4);
  const scalars = new Float32Array(vertexCount);
  const indices = new Uint32Array((nodes.length * sphereTriangles + edges.length * tubeTriangles) * 3);
  let v = 0;
  let t = 0;
  const put = (p: number[], nrm: number[], colour: number[], scalar: number) => {
    positions.set(p, 3 * v);
    normals.set(nrm, 3 * v);
    colours.set(colour, 4 * v);
    scalars[v] = scalar;
    return v++;
  };

  for (const [index, node] of nodes.entries()) {
    const r = radii[index]!;
    const colour = groupColour(groups.indexOf(node.group ?? ''), groups.length);
    const first = v;
    forSphereVertex((n) => put([node.position[0] + r * n[0]!, node.position[1] + r * n[1]!, node.position[2] + r * n[2]!], n, colour, ALWAYS_SHOWN));
    indices.set(sphereIndices(first), t);
    t += sphereTriangles * 3;
  }

  for (const edge of edges) {
    const p = nodes[edge.source]!.position;
    const q = nodes[edge.target]!.position;
    const weight = Math.abs(edge.weight) / maxWeight;
    const r = style.edgeRadiusMm * (0.25 + 0.75 * Math.sqrt(weight));
    const colour = weightColour(weight);
    const axis = [q[0] - p[0], q[1] - p[1], q[2] - p[2]];
    const [u, w] = perpendicularBasis(axis);
    const first = v;
    for (let end = 0; end < 2; end++) {
      const c = end === 0 ? p : q;
      for (let side = 0; side < TUBE_SIDES; side++) {
        const angle = (side / TUBE_SIDES) * 2 * Math.PI;
        const n = [0, 1, 2].map((a) => Math.cos(angle) * u[a]! + Math.sin(angle) * w[a]!);
        put([c[0] + r * n[0]!, c[1] + r * n[1]!, c[2] + r * n[2]!], n, colour, edge.weight);
      }
    }
    for (let side = 0; side < TUBE_SIDES; side++) {
      const a = first + side;
      const b = first + ((side + 1) % TUBE_SIDES);
      indices.set([a, b, a + TUBE_SIDES, b, b + TUBE_SIDES, a + TUBE_SIDES], t);
      t += 6;
    }
  }
  return packMesh(positions, normals, colours, scalars, indices);
}

/** Rings and segments of a region's sphere (larger on screen than a node's). */
const REGION_SPHERE = { rings: 16, segments: 24 };

/** Calls `put` with the unit normal of each vertex of a UV sphere, ring by ring. */
function forSphereVertex(put: (normal: number[]) => void, rings = SPHERE_RINGS, segments = SPHERE_SEGMENTS): void {
  for (let ring = 0; ring <= rings; ring++) {
    const theta = (ring / rings) * Math.PI;
    for (let seg = 0; seg <= segments; seg++) {
      const phi = (seg / segments) * 2 * Math.PI;
      put([Math.sin(theta) * Math.cos(phi), Math.sin(theta) * Math.sin(phi), Math.cos(theta)]);
    }
  }
}

/** The triangles of the sphere forSphereVertex lays out, its first vertex at `first`. */
function sphereIndices(first: number, rings = SPHERE_RINGS, segments = SPHERE_SEGMENTS): Uint32Array {
  const indices = new Uint32Array(rings * segments * 6);
  let t = 0;
  for (let ring = 0; ring < rings; ring++) {
    for (let seg = 0; seg < segments; seg++) {
      const a = first + ring * (segments + 1) + seg;
      const b = a + segments + 1;
      indices.set([a, b, a + 1, a + 1, b, b + 1], t);
      t += 6;
    }
  }
  return indices;
}

/** A region's shape to draw: a sphere or an axis-aligned box, RAS+ mm. */
export type RegionMeshShape =
  | { kind: 'sphere'; center: readonly number[]; radius: number }
  | { kind: 'box'; min: readonly number[]; max: readonly number[] };

/**
 * A `<bvv-roi>` sphere or box as a mesh of one colour (rgb 0-1): a UV sphere, or a box of six faces
 * with their own vertices (flat normals), in world RAS+ mm.
 */
export function buildRegionMesh(shape: RegionMeshShape, colour: readonly number[]): MeshGeometry {
  const rgba = [...colour.map((c) => Math.round(Math.min(1, Math.max(0, c)) * 255)), 255];
  const positions: number[] = [];
  const normals: number[] = [];
  let indices: Uint32Array;
  if (shape.kind === 'sphere') {
    forSphereVertex((n) => {
      positions.push(...n.map((c, a) => shape.center[a]! + shape.radius * c));
      normals.push(...n);
    }, REGION_SPHERE.rings, REGION_SPHERE.segments);
    indices = sphereIndices(0, REGION_SPHERE.rings, REGION_SPHERE.segments);
  } else {
    const faces: number[] = [];
    for (let axis = 0; axis < 3; axis++) {
      for (const side of [0, 1]) {
        const [u, w] = [(axis + 1) % 3, (axis + 2) % 3];
        const first = positions.length / 3;
        for (const [i, j] of [[0, 0], [1, 0], [1, 1], [0, 1]] as const) {
          const p = [0, 0, 0];
          p[axis] = side ? shape.max[axis]! : shape.min[axis]!;
          p[u] = i ? shape.max[u]! : shape.min[u]!;
          p[w] = j ? shape.max[w]! : shape.min[w]!;
          positions.push(...p);
          normals.push(...[0, 1, 2].map((a) => (a === axis ? (side ? 1 : -1) : 0)));
        }
        faces.push(first, first + 1, first + 2, first, first + 2, first + 3);
      }
    }
    indices = Uint32Array.from(faces);
  }
  const count = positions.length / 3;
  const colours = new Uint8Array(count * 4);
  for (let v = 0; v < count; v++) colours.set(rgba, 4 * v);
  return packMesh(Float32Array.from(positions), Float32Array.from(normals), colours, new Float32Array(count).fill(ALWAYS_SHOWN), indices);
}

/** Two unit vectors perpendicular to `axis` and to each other. */
function perpendicularBasis(axis: number[]): [number[], number[]] {
  const length = Math.hypot(axis[0]!, axis[1]!, axis[2]!) || 1;
  const d = axis.map((x) => x / length);
  const helper = Math.abs(d[0]!) < 0.9 ? [1, 0, 0] : [0, 1, 0];
  const cross = (a: number[], b: number[]) => [a[1]! * b[2]! - a[2]! * b[1]!, a[2]! * b[0]! - a[0]! * b[2]!, a[0]! * b[1]! - a[1]! * b[0]!];
  const u = cross(d, helper);
  const ul = Math.hypot(u[0]!, u[1]!, u[2]!);
  const un = u.map((x) => x / ul);
  return [un, cross(d, un)];
}

/** Distinct hues for node groups (e.g. hemispheres or functional networks). */
function groupColour(index: number, count: number): number[] {
  if (count <= 1) return [250, 200, 60, 255];
  const hue = (index / count) * 360;
  return [...hslToRgb(hue, 0.7, 0.55), 255];
}

/** Edge colour from light yellow (weak) to deep red (strong). */
function weightColour(weight: number): number[] {
  const w = Math.min(1, Math.max(0, weight));
  return [Math.round(255 - 40 * w), Math.round(230 - 200 * w), Math.round(120 - 100 * w), 255];
}

function hslToRgb(h: number, s: number, l: number): number[] {
  const c = (1 - Math.abs(2 * l - 1)) * s;
  const x = c * (1 - Math.abs(((h / 60) % 2) - 1));
  const m = l - c / 2;
  const [r, g, b] = h < 60 ? [c, x, 0] : h < 120 ? [x, c, 0] : h < 180 ? [0, c, x] : h < 240 ? [0, x, c] : h < 300 ? [x, 0, c] : [c, 0, x];
  return [r, g, b].map((v) => Math.round((v + m) * 255));
}

/** A label-volume region as drawn: its voxels holding `labels` (null: any nonzero value) in frame 0, placed by `voxelToWorld` (row-major 4x4). */
export interface LabelRegionMeshShape {
  volume: Volume;
  labels: ReadonlySet<number> | null;
  voxelToWorld: readonly number[];
}

/**
 * A label-volume region as a mesh of one colour: the faces between its voxels and the rest (voxel i
 * spans i - 1/2 to i + 1/2, as the selection reads it), neighbouring faces of a slice merged into
 * rectangles (greedy meshing), so a region is drawn with as many quads as its outline needs, not one a
 * voxel face. Null when no voxel holds the labels.
 */
export function buildLabelRegionMesh(
  shape: LabelRegionMeshShape,
  colour: readonly number[],
  mask: LabelMask | null = labelMask(shape.volume, shape.labels),
): MeshGeometry | null {
  const { volume, voxelToWorld: m } = shape;
  const dims = [volume.dims[0] ?? 1, volume.dims[1] ?? 1, volume.dims[2] ?? 1];
  if (!mask) return null;
  const { inside, lo, hi } = mask;
  const stride = [1, dims[0]!, dims[0]! * dims[1]!];
  // Voxel-space directions placed in the world: the linear part's columns; a mirroring affine turns faces inside out.
  const column = (a: number) => vec3.fromValues(m[a]!, m[4 + a]!, m[8 + a]!);
  const toWorld = (p: number[]) => [0, 1, 2].map((r) => m[4 * r]! * p[0]! + m[4 * r + 1]! * p[1]! + m[4 * r + 2]! * p[2]! + m[4 * r + 3]!);
  const columns = [column(0), column(1), column(2)];
  const mirrored = vec3.dot(columns[0]!, vec3.cross(vec3.create(), columns[1]!, columns[2]!)) < 0;
  const positions: number[] = [];
  const normals: number[] = [];
  const faces: number[] = [];
  for (let d = 0; d < 3; d++) {
    const [u, w] = [(d + 1) % 3, (d + 2) % 3];
    const [nu, nw] = [hi[u]! - lo[u]! + 1, hi[w]! - lo[w]! + 1];
    const [sd, su, sw] = [stride[d]!, stride[u]!, stride[w]!];
    // Per side: the slice's open faces (a voxel inside, its neighbour that way not) and which rows hold any.
    const sides = [-1, 1].map((side) => ({
      side,
      open: new Uint8Array(nu * nw),
      rows: new Uint8Array(nw),
      // e_u x e_w = e_d in voxel space: the outward normal is side * e_d, placed (and flipped when mirrored).
      normal: [...vec3.scale(vec3.create(), vec3.cross(vec3.create(), columns[u]!, columns[w]!), side * (mirrored ? -1 : 1))],
      // Counter-clockwise about the outward normal: (0,0) (1,0) (1,1) (0,1) in (u, w) for +e_d.
      order: (side > 0) !== mirrored ? CORNERS : CORNERS_REVERSED,
    }));
    const [{ open: openBelow, rows: rowsBelow }, { open: openAbove, rows: rowsAbove }] = sides as [(typeof sides)[0], (typeof sides)[0]];
    for (let slice = lo[d]!; slice <= hi[d]!; slice++) {
      // A neighbour beyond the grid is outside.
      const [lowEdge, highEdge] = [slice === 0, slice === dims[d]! - 1];
      for (const array of [openBelow, openAbove, rowsBelow, rowsAbove]) array.fill(0);
      const first = slice * sd + lo[u]! * su + lo[w]! * sw;
      // The inner loop walks the axis of the smaller stride (the grid's memory order): u, or w.
      const innerU = su <= sw;
      const [innerCount, outerCount] = innerU ? [nu, nw] : [nw, nu];
      const [innerStride, outerStride] = innerU ? [su, sw] : [sw, su];
      const [innerCell, outerCell] = innerU ? [1, nu] : [nu, 1];
      for (let o = 0; o < outerCount; o++) {
        for (let x = 0, v = first + o * outerStride, cell = o * outerCell; x < innerCount; x++, v += innerStride, cell += innerCell) {
          if (inside[v] !== 1) continue;
          const row = innerU ? o : x;
          if (lowEdge || inside[v - sd] !== 1) (openBelow[cell] = 1), (rowsBelow[row] = 1);
          if (highEdge || inside[v + sd] !== 1) (openAbove[cell] = 1), (rowsAbove[row] = 1);
        }
      }
      for (const { side, open, rows, normal, order } of sides) {
        mergeOpenCells(open, rows, nu, nw, (a, b, width, height) => {
          const vertex = positions.length / 3;
          const corner = [0, 0, 0];
          corner[d] = slice + side / 2;
          for (const [i, j] of order) {
            corner[u] = lo[u]! + a - 0.5 + i * width;
            corner[w] = lo[w]! + b - 0.5 + j * height;
            positions.push(...toWorld(corner));
            normals.push(...normal);
          }
          faces.push(vertex, vertex + 1, vertex + 2, vertex, vertex + 2, vertex + 3);
        });
      }
    }
  }
  const count = positions.length / 3;
  const rgba = [...colour.map((c) => Math.round(Math.min(1, Math.max(0, c)) * 255)), 255];
  const colours = new Uint8Array(count * 4);
  for (let v = 0; v < count; v++) colours.set(rgba, 4 * v);
  return packMesh(Float32Array.from(positions), Float32Array.from(normals), colours, new Float32Array(count).fill(ALWAYS_SHOWN), Uint32Array.from(faces));
}

const CORNERS = [[0, 0], [1, 0], [1, 1], [0, 1]] as const;
const CORNERS_REVERSED = [[0, 0], [0, 1], [1, 1], [1, 0]] as const;

/**
 * Greedy meshing of one slice: each open cell (rows flags the rows holding any) joins the widest run
 * along its row, then as many following rows as hold the whole run; each rectangle is handed to `emit`
 * (first cell, width, height) and its cells closed.
 */
function mergeOpenCells(open: Uint8Array, rows: Uint8Array, nu: number, nw: number, emit: (a: number, b: number, width: number, height: number) => void): void {
  for (let b = 0; b < nw; b++) {
    if (!rows[b]) continue;
    for (let a = 0; a < nu; a++) {
      if (!open[a + nu * b]) continue;
      let width = 1;
      while (a + width < nu && open[a + width + nu * b]) width++;
      let height = 1;
      while (b + height < nw && rows[b + height] && rowOpen(open, nu, a, width, b + height)) height++;
      for (let y = b; y < b + height; y++) open.fill(0, a + nu * y, a + width + nu * y);
      emit(a, b, width, height);
    }
  }
}

/** Whether cells a .. a + width - 1 of row `row` are all open. */
function rowOpen(open: Uint8Array, nu: number, a: number, width: number, row: number): boolean {
  for (let x = a; x < a + width; x++) if (!open[x + nu * row]) return false;
  return true;
}
