// A CPU ray caster that follows the paper's equations 1-4 independently of the GPU code: the same
// camera, trilinear sampling with clamp-to-edge, sample spacing longest-edge / steps, early
// termination, and a stop at the depth of CPU-rasterised fibres. Render tests compare against it.
import { cameraMatrices, type CameraPose, type SceneBounds } from '../../../src/scene/camera.js';
import { boundsOfBox, volumeSpace } from '../../../src/scene/volume-space.js';
import type { Tractogram, Volume } from '../../../src/loaders/types.js';
import { planMosaic } from '../../../src/volume/mosaic.js';
import { SURFACE_BASE_COLOUR } from '../../../src/render/mesh-geometry.js';

/** Deliberate mistakes, to show that the image tolerance catches each kind of defect. */
export interface ReferenceDefects {
  /** Sample half a voxel off along every axis. */
  halfTexelShift?: boolean;
  /** Read slice k from slice n-1-k. */
  reversedSlices?: boolean;
  /** Ignore the fibres' depth: rays run through them to the exit. */
  ignoreGeometryDepth?: boolean;
  /** Read slice k from slice k+1 (an off-by-one tile in a mosaic). */
  sliceOffByOne?: boolean;
  /** Sample a mosaic of the volume without clamping inside the tile: filtering bleeds across tiles. */
  tileBleed?: boolean;
}

export interface ReferenceScene {
  widthPx: number;
  heightPx: number;
  pose: CameraPose;
  background: [number, number, number];
  volume?: {
    data: Volume;
    window: { min: number; max: number };
    opacity: number;
    light: number;
    steps: number;
  };
  tracts?: { data: Tractogram; minLengthMm: number; offsetMm: [number, number, number] };
  /** Planar quads (a surface of two triangles 0-1-2, 0-2-3) with the surface base colour and headlight. */
  quads?: { corners: [number, number, number][]; opacity: number }[];
  defects?: ReferenceDefects;
}

/** The mesh shader's headlight: ambient share (glsl/mesh-frag-main.glsl). */
const MESH_AMBIENT = 0.3;
/** Translucent layers the GPU peels. */
const MAX_LAYERS = 4;

type M4 = number[]; // column-major, float64

function toArray(m: ArrayLike<number>): M4 {
  return Array.from(m);
}

function multiply(a: M4, b: M4): M4 {
  const out = new Array<number>(16).fill(0);
  for (let c = 0; c < 4; c++) for (let r = 0; r < 4; r++) for (let k = 0; k < 4; k++) out[c * 4 + r]! += a[k * 4 + r]! * b[c * 4 + k]!;
  return out;
}

function invert(m: M4): M4 {
  // Gauss-Jordan on a row-major copy, float64.
  const a = [0, 1, 2, 3].map((r) => [0, 1, 2, 3].map((c) => m[c * 4 + r]!).concat([0, 1, 2, 3].map((c) => (c === r ? 1 : 0))));
  for (let col = 0; col < 4; col++) {
    let pivot = col;
    for (let r = col + 1; r < 4; r++) if (Math.abs(a[r]![col]!) > Math.abs(a[pivot]![col]!)) pivot = r;
    [a[col], a[pivot]] = [a[pivot]!, a[col]!];
    const p = a[col]![col]!;
    for (let c = 0; c < 8; c++) a[col]![c]! /= p;
    for (let r = 0; r < 4; r++) {
      if (r === col) continue;
      const f = a[r]![col]!;
      for (let c = 0; c < 8; c++) a[r]![c]! -= f * a[col]![c]!;
    }
  }
  const out = new Array<number>(16);
  for (let r = 0; r < 4; r++) for (let c = 0; c < 4; c++) out[c * 4 + r] = a[r]![c + 4]!;
  return out;
}

function transform(m: M4, x: number, y: number, z: number): [number, number, number, number] {
  return [
    m[0]! * x + m[4]! * y + m[8]! * z + m[12]!,
    m[1]! * x + m[5]! * y + m[9]! * z + m[13]!,
    m[2]! * x + m[6]! * y + m[10]! * z + m[14]!,
    m[3]! * x + m[7]! * y + m[11]! * z + m[15]!,
  ];
}

function unproject(m: M4, x: number, y: number, z: number): [number, number, number] {
  const p = transform(m, x, y, z);
  return [p[0] / p[3], p[1] / p[3], p[2] / p[3]];
}

/** Bounds the element frames: the volume's, else the tracts' box. */
export function sceneBounds(scene: ReferenceScene): SceneBounds {
  if (scene.volume) return volumeSpace(scene.volume.data.dims, scene.volume.data.affine).bounds;
  if (scene.tracts) {
    const p = scene.tracts.data.points;
    const min = [Infinity, Infinity, Infinity];
    const max = [-Infinity, -Infinity, -Infinity];
    for (let i = 0; i < p.length; i++) {
      const v = p[i]!;
      if (!Number.isFinite(v)) continue;
      min[i % 3] = Math.min(min[i % 3]!, v);
      max[i % 3] = Math.max(max[i % 3]!, v);
    }
    return boundsOfBox(min, max);
  }
  return { center: [0, 0, 0], radius: 100, fitRadius: 100 };
}

/** World -> clip matrix the element uses for this scene (column-major, float64 copy). */
export function sceneWorldToClip(scene: ReferenceScene): M4 {
  return toArray(cameraMatrices(scene.pose, sceneBounds(scene), scene.widthPx / scene.heightPx).worldToClip);
}

/** A quad seen on one pixel: window depth, lit premultiplied colour, opacity. */
interface QuadHit {
  depth: number;
  colour: number[];
  opacity: number;
}

/** Every quad the pixel ray hits, with the mesh shader's two-sided headlight. */
function quadHits(scene: ReferenceScene, worldToClip: M4, clipToWorld: M4, eye: ArrayLike<number>, ndcX: number, ndcY: number): QuadHit[] {
  const hits: QuadHit[] = [];
  if (!scene.quads) return hits;
  const a = unproject(clipToWorld, ndcX, ndcY, -1);
  const b = unproject(clipToWorld, ndcX, ndcY, 1);
  const dir = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
  const sub = (p: number[], q: number[]) => [p[0]! - q[0]!, p[1]! - q[1]!, p[2]! - q[2]!];
  const cross = (p: number[], q: number[]) => [p[1]! * q[2]! - p[2]! * q[1]!, p[2]! * q[0]! - p[0]! * q[2]!, p[0]! * q[1]! - p[1]! * q[0]!];
  const dot = (p: number[], q: number[]) => p[0]! * q[0]! + p[1]! * q[1]! + p[2]! * q[2]!;
  const base = SURFACE_BASE_COLOUR.map((c) => Math.round(c * 255) / 255);
  for (const quad of scene.quads) {
    const [p0, p1, p2, p3] = quad.corners as number[][];
    const normal = cross(sub(p1!, p0!), sub(p2!, p0!));
    const denominator = dot(normal, dir);
    if (Math.abs(denominator) < 1e-12) continue;
    const t = dot(normal, sub(p0!, a)) / denominator;
    if (t < 0 || t > 1) continue;
    const hit = [a[0] + t * dir[0]!, a[1] + t * dir[1]!, a[2] + t * dir[2]!];
    // Inside one of the two triangles (same-side tests against the normal).
    const inside = (u: number[], v: number[], w: number[]) =>
      dot(cross(sub(v, u), sub(hit, u)), normal) >= 0 && dot(cross(sub(w, v), sub(hit, v)), normal) >= 0 && dot(cross(sub(u, w), sub(hit, w)), normal) >= 0;
    if (!inside(p0!, p1!, p2!) && !inside(p0!, p2!, p3!)) continue;
    const clip = transform(worldToClip, hit[0]!, hit[1]!, hit[2]!);
    const toEye = sub([eye[0]!, eye[1]!, eye[2]!], hit);
    const facing = Math.abs(dot(normal, toEye)) / (Math.hypot(normal[0]!, normal[1]!, normal[2]!) * Math.hypot(toEye[0]!, toEye[1]!, toEye[2]!));
    const light = MESH_AMBIENT + (1 - MESH_AMBIENT) * facing;
    const opacity = Math.min(1, quad.opacity);
    hits.push({ depth: (clip[2] / clip[3] + 1) / 2, colour: base.map((c) => c * light * opacity), opacity });
  }
  return hits.sort((x, y) => x.depth - y.depth);
}

/** Front-to-back "over" of a premultiplied layer (the shader's composeLayer). */
function composeLayer(acc: number[], layer: QuadHit): void {
  const alpha = Math.min(acc[3]!, 1);
  for (let c = 0; c < 3; c++) acc[c]! += (1 - alpha) * layer.colour[c]!;
  acc[3] = alpha + (1 - alpha) * layer.opacity;
}

interface GeometryBuffer {
  colour: Float64Array; // rgb per pixel, 0..1
  depth: Float64Array; // window depth, 1 = none
}

/** Lengths (mm) of every streamline, over finite points. */
function streamlineLengths(t: Tractogram): Float64Array {
  const lengths = new Float64Array(t.offsets.length - 1);
  for (let s = 0; s + 1 < t.offsets.length; s++) {
    let prev = -1;
    for (let p = t.offsets[s]!; p < t.offsets[s + 1]!; p++) {
      if (![0, 1, 2].every((a) => Number.isFinite(t.points[3 * p + a]!))) continue;
      if (prev >= 0) lengths[s]! += Math.hypot(...[0, 1, 2].map((a) => t.points[3 * p + a]! - t.points[3 * prev + a]!));
      prev = p;
    }
  }
  return lengths;
}

/** Rasterises the tracts as 1-pixel lines (one pixel per major-axis step at pixel centres), depth test LESS. */
function rasteriseTracts(scene: ReferenceScene, worldToClip: M4): GeometryBuffer {
  const { widthPx: w, heightPx: h } = scene;
  const colour = new Float64Array(w * h * 3);
  const depth = new Float64Array(w * h).fill(1);
  const tracts = scene.tracts;
  if (!tracts) return { colour, depth };
  const { points, offsets } = tracts.data;
  const lengths = streamlineLengths(tracts.data);
  const off = tracts.offsetMm;
  const toWindow = (p: number): [number, number, number] | null => {
    const c = transform(worldToClip, points[3 * p]! + off[0], points[3 * p + 1]! + off[1], points[3 * p + 2]! + off[2]);
    if (!(c[3] > 0)) return null;
    return [((c[0] / c[3] + 1) / 2) * w, ((c[1] / c[3] + 1) / 2) * h, (c[2] / c[3] + 1) / 2];
  };
  const plot = (x: number, y: number, z: number, rgb: number[]) => {
    if (x < 0 || y < 0 || x >= w || y >= h || z < 0 || z > 1) return;
    const i = y * w + x;
    if (z >= depth[i]!) return;
    depth[i] = z;
    colour.set(rgb, i * 3);
  };
  for (let s = 0; s + 1 < offsets.length; s++) {
    if (lengths[s]! < tracts.minLengthMm) continue;
    const first = offsets[s]!;
    const last = offsets[s + 1]! - 1;
    if (last <= first) continue;
    const d = [0, 1, 2].map((a) => Math.abs(points[3 * last + a]! - points[3 * first + a]!));
    const n = Math.hypot(d[0]!, d[1]!, d[2]!);
    // The GPU stores the colour in 8 bits.
    const rgb = n > 0 ? d.map((v) => Math.round((v / n) * 255) / 255) : [128 / 255, 128 / 255, 128 / 255];
    for (let p = first; p < last; p++) {
      const a = toWindow(p);
      const b = toWindow(p + 1);
      if (!a || !b) continue;
      const dx = b[0] - a[0];
      const dy = b[1] - a[1];
      const major = Math.abs(dx) >= Math.abs(dy) ? 0 : 1;
      const from = Math.min(a[major], b[major]);
      const to = Math.max(a[major], b[major]);
      for (let c = Math.ceil(from - 0.5); c + 0.5 < to; c++) {
        const t = (c + 0.5 - a[major]) / (b[major] - a[major]);
        const other = a[1 - major]! + t * (b[1 - major]! - a[1 - major]!);
        const z = a[2] + t * (b[2] - a[2]);
        if (major === 0) plot(c, Math.floor(other), z, rgb);
        else plot(Math.floor(other), c, z, rgb);
      }
    }
  }
  return { colour, depth };
}

/** Trilinear sample of frame 0 at texture coordinate p, clamp-to-edge, as texels (r8: raw/255). */
function sampler(volume: Volume, defects: ReferenceDefects) {
  const [nx, ny, nz] = [volume.dims[0]!, volume.dims[1]!, volume.dims[2]!];
  const texelScale = volume.datatype === 'uint8' ? 1 / 255 : 1;
  const data = volume.data;
  const at = (i: number, j: number, k: number) => {
    i = Math.min(nx - 1, Math.max(0, i));
    j = Math.min(ny - 1, Math.max(0, j));
    k = Math.min(nz - 1, Math.max(0, k));
    if (defects.reversedSlices) k = nz - 1 - k;
    if (defects.sliceOffByOne) k = Math.min(nz - 1, k + 1);
    const v = data[i + nx * (j + ny * k)]!;
    return Number.isFinite(v) ? v * texelScale : 0;
  };
  const shift = defects.halfTexelShift ? 0.5 : 0;
  if (defects.tileBleed) return bleedingMosaicSampler(volume, at);
  return (x: number, y: number, z: number) => {
    const u = x * nx - 0.5 + shift;
    const v = y * ny - 0.5 + shift;
    const w = z * nz - 0.5 + shift;
    const i = Math.floor(u);
    const j = Math.floor(v);
    const k = Math.floor(w);
    const fu = u - i;
    const fv = v - j;
    const fw = w - k;
    const lerp = (a: number, b: number, t: number) => a + (b - a) * t;
    const c00 = lerp(at(i, j, k), at(i + 1, j, k), fu);
    const c10 = lerp(at(i, j + 1, k), at(i + 1, j + 1, k), fu);
    const c01 = lerp(at(i, j, k + 1), at(i + 1, j, k + 1), fu);
    const c11 = lerp(at(i, j + 1, k + 1), at(i + 1, j + 1, k + 1), fu);
    return lerp(lerp(c00, c10, fv), lerp(c01, c11, fv), fw);
  };
}

/**
 * A deliberately wrong mosaic sampler: bilinear over the whole mosaic image, clamped only at the
 * texture's edge, so samples near a tile's border mix in the neighbouring tile.
 */
function bleedingMosaicSampler(volume: Volume, voxel: (i: number, j: number, k: number) => number) {
  const layout = planMosaic(volume.dims, 4096);
  const { tileWidth: nx, tileHeight: ny, slices: nz, columns, textureWidth, textureHeight } = layout;
  const texel = (x: number, y: number) => {
    x = Math.min(textureWidth - 1, Math.max(0, x));
    y = Math.min(textureHeight - 1, Math.max(0, y));
    const column = Math.floor(x / nx);
    const row = Math.floor(y / ny);
    const k = row * columns + column;
    return k < nz ? voxel(x - column * nx, y - row * ny, k) : 0;
  };
  const slice = (u: number, v: number, k: number) => {
    const x = (k % columns) * nx + u - 0.5;
    const y = Math.floor(k / columns) * ny + v - 0.5;
    const x0 = Math.floor(x);
    const y0 = Math.floor(y);
    const fx = x - x0;
    const fy = y - y0;
    const top = texel(x0, y0) * (1 - fx) + texel(x0 + 1, y0) * fx;
    const bottom = texel(x0, y0 + 1) * (1 - fx) + texel(x0 + 1, y0 + 1) * fx;
    return top * (1 - fy) + bottom * fy;
  };
  return (x: number, y: number, z: number) => {
    const w = Math.min(nz - 1, Math.max(0, z * nz - 0.5));
    const k0 = Math.floor(w);
    const k1 = Math.min(k0 + 1, nz - 1);
    const f = w - k0;
    return slice(x * nx, y * ny, k0) * (1 - f) + slice(x * nx, y * ny, k1) * f;
  };
}

/** Renders the scene on the CPU: RGBA bytes, top row first (as a PNG / ImageData). */
export function referenceRender(scene: ReferenceScene): Uint8ClampedArray {
  const { widthPx: w, heightPx: h, background } = scene;
  const defects = scene.defects ?? {};
  const camera = cameraMatrices(scene.pose, sceneBounds(scene), scene.widthPx / scene.heightPx);
  const worldToClip = toArray(camera.worldToClip);
  const clipToWorld = invert(worldToClip);
  const geometry = rasteriseTracts(scene, worldToClip);
  const out = new Uint8ClampedArray(w * h * 4);

  const vol = scene.volume;
  let clipToTexture: M4 | null = null;
  let linear: M4 = [];
  let stepMm = 0;
  let sample: ((x: number, y: number, z: number) => number) | null = null;
  let texelToIntensity: [number, number] = [1, 0];
  let maxSamples = 0;
  if (vol) {
    const space = volumeSpace(vol.data.dims, vol.data.affine);
    const textureToWorld = toArray(space.textureToWorld);
    clipToTexture = invert(multiply(worldToClip, textureToWorld));
    linear = textureToWorld;
    stepMm = space.longestEdgeMm / vol.steps;
    sample = sampler(vol.data, defects);
    const rawPerTexel = vol.data.datatype === 'uint8' ? 255 : 1;
    const width = vol.window.max - vol.window.min;
    texelToIntensity = [(rawPerTexel * vol.data.slope) / width, (vol.data.inter - vol.window.min) / width];
    maxSamples = Math.ceil(vol.steps * Math.sqrt(3)) + 1;
  }

  for (let py = 0; py < h; py++) {
    for (let px = 0; px < w; px++) {
      const gi = py * w + px;
      const ndcX = ((px + 0.5) / w) * 2 - 1;
      const ndcY = ((py + 0.5) / h) * 2 - 1;
      // Opaque quads join the fibres' colour + depth; translucent ones in front of them are layers.
      const hits = quadHits(scene, worldToClip, clipToWorld, camera.eye, ndcX, ndcY);
      for (const hit of hits) {
        if (hit.opacity >= 1 && hit.depth < geometry.depth[gi]!) {
          geometry.depth[gi] = hit.depth;
          geometry.colour.set(hit.colour, gi * 3);
        }
      }
      const layers = hits.filter((hit) => hit.opacity < 1 && hit.depth < geometry.depth[gi]!).slice(0, MAX_LAYERS);
      const ga = geometry.depth[gi]! < 1 ? 1 : 0;
      const behind = [0, 1, 2].map((c) => geometry.colour[gi * 3 + c]! + (1 - ga) * background[c]!);
      const overLayers = [0, 0, 0, 0];
      for (const layer of layers) composeLayer(overLayers, layer);
      let rgb = [0, 1, 2].map((c) => Math.min(1, overLayers[c]! + (1 - Math.min(overLayers[3]!, 1)) * behind[c]!));
      if (vol && clipToTexture && sample) {
        const n = unproject(clipToTexture, ndcX, ndcY, -1);
        const f = unproject(clipToTexture, ndcX, ndcY, 1);
        const dir = [f[0] - n[0], f[1] - n[1], f[2] - n[2]];
        let tEnter = 0;
        let tExit = 1;
        for (let a = 0; a < 3; a++) {
          const d = dir[a]!;
          if (Math.abs(d) < 1e-12) {
            if (n[a]! < 0 || n[a]! > 1) tExit = -1;
            continue;
          }
          const t0 = (0 - n[a]!) / d;
          const t1 = (1 - n[a]!) / d;
          tEnter = Math.max(tEnter, Math.min(t0, t1));
          tExit = Math.min(tExit, Math.max(t0, t1));
        }
        if (tExit > tEnter && tExit > 0) {
          // The GPU's ray runs from the near point to the exit: s = t / tExit.
          const q = [n[0] + tExit * dir[0]!, n[1] + tExit * dir[1]!, n[2] + tExit * dir[2]!];
          const d = [q[0]! - n[0], q[1]! - n[1], q[2]! - n[2]];
          const sEnter = tEnter / tExit;
          let sEnd = 1;
          const gd = geometry.depth[gi]!;
          if (gd < 1 && !defects.ignoreGeometryDepth) {
            const hit = unproject(clipToTexture, ndcX, ndcY, gd * 2 - 1);
            const dd = d[0]! * d[0]! + d[1]! * d[1]! + d[2]! * d[2]!;
            sEnd = Math.min(1, ((hit[0] - n[0]) * d[0]! + (hit[1] - n[1]) * d[1]! + (hit[2] - n[2]) * d[2]!) / dd);
          }
          const mm = Math.hypot(
            linear[0]! * d[0]! + linear[4]! * d[1]! + linear[8]! * d[2]!,
            linear[1]! * d[0]! + linear[5]! * d[1]! + linear[9]! * d[2]!,
            linear[2]! * d[0]! + linear[6]! * d[1]! + linear[10]! * d[2]!,
          );
          const ds = stepMm / Math.max(mm, 1e-6);
          const sampleAlpha = vol.opacity / vol.steps;
          const acc = [0, 0, 0, 0];
          const dd = d[0]! * d[0]! + d[1]! * d[1]! + d[2]! * d[2]!;
          const layerS = layers.map((layer) => {
            const hit = unproject(clipToTexture!, ndcX, ndcY, layer.depth * 2 - 1);
            return Math.min(1, ((hit[0] - n[0]) * d[0]! + (hit[1] - n[1]) * d[1]! + (hit[2] - n[2]) * d[2]!) / dd);
          });
          let next = 0;
          for (let k = 0; k < maxSamples; k++) {
            const s = sEnter + k * ds;
            if (s >= sEnd || acc[3]! >= 1) break;
            // Layers the march has passed are composed before the sample.
            while (next < layers.length && layerS[next]! <= s && acc[3]! < 1) composeLayer(acc, layers[next++]!);
            if (acc[3]! >= 1) break;
            const texel = sample(n[0] + s * d[0]!, n[1] + s * d[1]!, n[2] + s * d[2]!);
            const v = Math.min(1, Math.max(0, texel * texelToIntensity[0] + texelToIntensity[1]));
            const sa = v * sampleAlpha;
            const srgb = v * sa * vol.light;
            for (let c = 0; c < 3; c++) acc[c]! += (1 - acc[3]!) * srgb;
            acc[3]! += sa;
          }
          while (next < layers.length && acc[3]! < 1) composeLayer(acc, layers[next++]!);
          const covered = Math.min(acc[3]!, 1);
          rgb = [0, 1, 2].map((c) => Math.min(1, acc[c]! + (1 - covered) * behind[c]!));
        }
      }
      const o = ((h - 1 - py) * w + px) * 4;
      out[o] = Math.round(rgb[0]! * 255);
      out[o + 1] = Math.round(rgb[1]! * 255);
      out[o + 2] = Math.round(rgb[2]! * 255);
      out[o + 3] = 255;
    }
  }
  return out;
}
