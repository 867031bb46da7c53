// The CPU reference the render tests compare the element with: the paper's ray caster (equations
// 1-4, trilinear clamp-to-edge sampling, samples `longest edge / steps` mm apart from the entry,
// early termination, a stop at the geometry's depth), the geometry it stops at (one-pixel fibres,
// lit surfaces and network meshes with a depth buffer, translucent surfaces peeled into layers) and
// the camera that frames it all. Every rule comes from docs/api.md ("What the picture is") and
// docs/architecture.md, in float64, in files of its own: nothing here, nor in reference/, imports a
// value from src/ (test/unit/render-reference-imports.test.ts checks that), so a change of the code's
// camera, placement, step length or geometry moves the GPU image and not the reference.
import type { Volume } from '../../../src/loaders/types.js';
import { pixelNdc, referenceCamera, type Box, type Pose, type ReferenceCamera } from './reference/camera.js';
import { transformDirection, transformPoint, multiply, invert, type M4, type V3 } from './reference/matrix.js';
import { colormap, meshesBox, networkLayer, surfaceLayers, type ReferenceNetwork, type ReferenceSurface, type SurfaceSettings } from './reference/meshes.js';
import { drawLine, drawMeshLayer, GeometryTarget, quantise, type LayerFragment, type LineRule } from './reference/raster.js';
import { tractLines, tractsBox, type ReferenceTracts } from './reference/tracts.js';
import { colourChannels, overlaySampler, type ReferenceOverlay } from './reference/overlays.js';
import { mosaicStorage, placeVolume, scaledValues, trilinearSampler, type SamplingDefects } from './reference/volume.js';

export type { Pose } from './reference/camera.js';
export type { LineRule } from './reference/raster.js';
export { defaultWindow } from './reference/volume.js';
export type { ReferenceTracts } from './reference/tracts.js';
export type { ReferenceOverlay } from './reference/overlays.js';
export type { ReferenceNetwork, ReferenceSurface, SurfaceSettings } from './reference/meshes.js';

/** docs/api.md: translucent layers the GPU peels, and the depth step that makes a new one. */
const MAX_LAYERS = 4;
const PEEL_EPSILON = 2e-7;
/** A ray takes at most this many samples per `steps` (the longest ray of a box is its diagonal). */
const DIAGONAL_FACTOR = Math.sqrt(3);

/** Deliberate mistakes, to show that the tolerance catches each kind of defect. */
export interface ReferenceDefects extends SamplingDefects {
  /** Ignore the geometry's depth: rays run through fibres and opaque meshes to the exit. */
  ignoreGeometryDepth?: boolean;
  /** Multiply the opacity factor Of (1.05: a 5 % opacity error). */
  opacityFactor?: number;
  /** Move every fibre by this many mm (half a voxel: the TRK reader's classic mistake). */
  fibreShiftMm?: V3;
}

export interface ReferenceVolume {
  data: Volume;
  window: { min: number; max: number };
  opacity: number;
  light: number;
  steps: number;
  /** `volume-transform`, row-major. */
  transform?: number[];
  /**
   * The WebGL1 path's storage (docs/api.md): 8 bits of the widened window, box-filtered by these
   * factors (mosaicLayout.downsample). Absent: the stored values as they are (WebGL2).
   */
  mosaic?: { factors: [number, number, number] };
  /**
   * `render-mode` mip / minip (docs/api.md): the extreme windowed value e of the same samples in front
   * of the geometry, drawn as grey e · Lf with opacity e over what is behind; absent: equations 1-4.
   */
  projection?: 'mip' | 'minip';
  /**
   * The volume's `colormap` (docs/api.md): Vrgb at the nearest of the map's 256 colours; absent: grey,
   * the value itself. The reference knows `hot` (the surfaces' grey is another map).
   */
  colormap?: 'hot';
  /** `<bvv-volume>` overlays (docs/api.md): their colour replaces its alpha's share of Vrgb (not in the projections). */
  overlays?: ReferenceOverlay[];
}

export interface ReferenceScene {
  widthPx: number;
  heightPx: number;
  pose: Pose;
  /** 0..1 per channel; the `background` attribute holds 8 bits. */
  background: [number, number, number];
  volume?: ReferenceVolume;
  tracts?: ReferenceTracts;
  surfaces?: { layers: ReferenceSurface[]; settings: SurfaceSettings };
  network?: ReferenceNetwork;
  defects?: ReferenceDefects;
  /**
   * Render only pixels whose x and y are multiples of this (others are left with alpha 0, which
   * `difference` skips): every pixel's ray is independent, so a sparse grid is exact and large
   * canvases stay cheap. Line pixels that are the implementation's choice (reference/raster.ts
   * AMBIGUOUS_PX) have alpha 0 too.
   */
  pixelStep?: number;
  /** The sub-pixel precision of the rasteriser the picture is compared with (default: setEngineRasterisation). */
  subpixelBits?: number;
  /** Its line rule (default: setEngineRasterisation). */
  lineRule?: LineRule;
}

/** What OpenGL ES leaves to the implementation, as the engine under test does it (images.ts measures it). */
const engine: { subpixelBits?: number; lineRule: LineRule } = { lineRule: 'diamond' };

/**
 * The engine's rasterisation where OpenGL ES lets implementations differ: the sub-pixel grid triangle
 * vertices snap to, and the line rule. Both are measured by drawing probes (images.ts), so the
 * reference models the engine's choice within the spec rather than one engine's picture.
 */
export function setEngineRasterisation(settings: { subpixelBits?: number; lineRule: LineRule }): void {
  engine.subpixelBits = settings.subpixelBits;
  engine.lineRule = settings.lineRule;
}

/** What the camera frames (docs/api.md): the volume, else the tracts, else the meshes, else nothing. */
export function sceneBox(scene: ReferenceScene): Box | null {
  if (scene.volume) return placeVolume(scene.volume.data, scene.volume.transform).box;
  if (scene.tracts) {
    const box = tractsBox(scene.tracts);
    if (box) return box;
  }
  return meshesBox(scene.surfaces?.layers ?? [], scene.surfaces?.settings, scene.network);
}

/** The scene's camera. */
export function sceneCamera(scene: ReferenceScene): ReferenceCamera {
  return referenceCamera(scene.pose, sceneBox(scene), scene.widthPx, scene.heightPx);
}

/** Pixel (x, y from the top left; fractional) of a world point in this scene's view, or null behind the eye. */
export function projectToPixel(scene: ReferenceScene, p: V3): [number, number] | null {
  const { worldToClip } = sceneCamera(scene);
  const c = [0, 1, 2, 3].map((r) => worldToClip[r]! * p[0] + worldToClip[4 + r]! * p[1] + worldToClip[8 + r]! * p[2] + worldToClip[12 + r]!);
  if (!(c[3]! > 0)) return null;
  return [((c[0]! / c[3]! + 1) / 2) * scene.widthPx, ((1 - c[1]! / c[3]!) / 2) * scene.heightPx];
}

/**
 * The last geometry pass, reused while only the volume changes: the defect sweeps render a scene
 * again with a denser or shifted volume, and the surfaces' thousands of triangles need not be
 * rasterised again for that.
 */
let lastGeometry: { inputs: unknown[]; target: GeometryTarget } | null = null;

function geometryOf(scene: ReferenceScene, camera: ReferenceCamera): GeometryTarget {
  const inputs = [
    scene.tracts,
    scene.surfaces,
    scene.network,
    scene.widthPx,
    scene.heightPx,
    ...camera.worldToClip,
    ...camera.eye,
    ...(scene.defects?.fibreShiftMm ?? [0, 0, 0]),
    scene.subpixelBits ?? engine.subpixelBits,
    scene.lineRule ?? engine.lineRule,
  ];
  if (lastGeometry && lastGeometry.inputs.length === inputs.length && lastGeometry.inputs.every((v, i) => v === inputs[i])) return lastGeometry.target;
  const target = drawGeometry(scene, camera);
  lastGeometry = { inputs, target };
  return target;
}

/** The geometry pass: fibres, then opaque meshes into colour + depth; translucent fragments kept. */
function drawGeometry(scene: ReferenceScene, camera: ReferenceCamera): GeometryTarget {
  const target = new GeometryTarget(scene.widthPx, scene.heightPx, scene.subpixelBits ?? engine.subpixelBits, scene.lineRule ?? engine.lineRule);
  if (scene.tracts) {
    for (const line of tractLines(scene.tracts, scene.defects?.fibreShiftMm)) {
      for (let i = 1; i < line.points.length; i++) {
        drawLine(target, camera.worldToClip, line.points[i - 1]!, line.points[i]!, line.colours[i - 1]!, line.colours[i]!, scene.tracts.opacity ?? 1);
      }
    }
  }
  const layers = scene.surfaces ? surfaceLayers(scene.surfaces.layers, scene.surfaces.settings) : [];
  if (scene.network) layers.push(networkLayer(scene.network));
  // Opaque layers first: the translucent fragments behind them are dropped afterwards anyway.
  for (const layer of layers.filter((l) => l.opacity >= 1)) drawMeshLayer(target, camera.worldToClip, camera.eye, layer);
  for (const layer of layers.filter((l) => l.opacity < 1)) drawMeshLayer(target, camera.worldToClip, camera.eye, layer);
  return target;
}

/** The peeled layers of a pixel: nearest first, in front of the opaque depth, at most MAX_LAYERS. */
function peel(fragments: LayerFragment[] | undefined, opaqueDepth: number): LayerFragment[] {
  if (!fragments) return [];
  const sorted = fragments.filter((f) => f.depth < opaqueDepth).sort((a, b) => a.depth - b.depth);
  const layers: LayerFragment[] = [];
  for (const f of sorted) {
    if (layers.length === MAX_LAYERS) break;
    if (layers.length > 0 && f.depth <= layers[layers.length - 1]!.depth + PEEL_EPSILON) continue;
    layers.push(f);
  }
  return layers;
}

/** Front-to-back "over" of a premultiplied layer. */
function composeLayer(acc: number[], rgba: readonly number[]): void {
  const alpha = Math.min(acc[3]!, 1);
  for (let c = 0; c < 3; c++) acc[c]! += (1 - alpha) * rgba[c]!;
  acc[3] = alpha + (1 - alpha) * rgba[3]!;
}

/** Renders the scene on the CPU: RGBA bytes, top row first (as a PNG / ImageData). */
export function referenceRender(scene: ReferenceScene): Uint8ClampedArray {
  const { widthPx: w, heightPx: h } = scene;
  const defects = scene.defects ?? {};
  const step = Math.max(1, Math.floor(scene.pixelStep ?? 1));
  const background = scene.background.map(quantise);
  const camera = sceneCamera(scene);
  const geometry = geometryOf(scene, camera);
  const out = new Uint8ClampedArray(w * h * 4);

  const vol = scene.volume;
  let clipToTexture: M4 | null = null;
  let textureToWorld: M4 = [];
  let stepMm = 0;
  let sample: ((x: number, y: number, z: number) => number) | null = null;
  let hueAt: ((x: number, y: number, z: number) => V3) | null = null;
  let maxSamples = 0;
  if (vol) {
    const placement = placeVolume(vol.data, vol.transform);
    textureToWorld = placement.textureToWorld;
    clipToTexture = invert(multiply(camera.worldToClip, textureToWorld));
    stepMm = placement.longestEdgeMm / vol.steps;
    if (vol.data.components === 3) {
      // docs/api.md: a colour volume in 8 bits per channel, its largest channel the intensity.
      const channels = colourChannels(vol.data);
      sample = trilinearSampler(channels[3]!, defects);
      const rgb = channels.slice(0, 3).map((g) => trilinearSampler(g, defects));
      hueAt = (x, y, z) => {
        const c = rgb.map((s) => s(x, y, z));
        const m = Math.max(...c);
        return (m > 0 ? c.map((v) => v / m) : [0, 0, 0]) as V3;
      };
    } else {
      const grid = vol.mosaic ? mosaicStorage(vol.data, vol.window, vol.mosaic.factors) : scaledValues(vol.data);
      sample = trilinearSampler(grid, defects);
    }
    maxSamples = Math.ceil(vol.steps * DIAGONAL_FACTOR) + 1;
  }
  const baseColour = (v: number): V3 => (vol?.colormap ? colormap(vol.colormap, v) : [v, v, v]);
  const overlay = vol?.overlays?.length ? overlaySampler(vol.data, vol.overlays) : null;
  const volumeColour = (v: number): V3 => baseColour(v);
  const sampleColour = (v: number, x: number, y: number, z: number): V3 => {
    const rgb = hueAt ? (hueAt(x, y, z).map((c) => c * v) as V3) : baseColour(v);
    if (!overlay) return rgb;
    const o = overlay(x, y, z);
    return [0, 1, 2].map((c) => rgb[c]! * (1 - o[3]) + o[c]!) as V3;
  };

  for (let y = 0; y < h; y += step) {
    for (let x = 0; x < w; x += step) {
      const [ndcX, ndcY] = pixelNdc(x, y, w, h);
      const gi = (h - 1 - y) * w + x; // geometry rows are bottom-up
      const depth = geometry.depth[gi]!;
      const covered = depth < 1 ? 1 : 0;
      const behind = [0, 1, 2].map((c) => geometry.colour[gi * 3 + c]! + (1 - covered) * background[c]!);
      const layers = peel(geometry.fragments[gi], depth);
      const acc = [0, 0, 0, 0];
      let marched = false;
      if (vol && clipToTexture && sample) {
        const n = transformPoint(clipToTexture, ndcX, ndcY, -1);
        const f = transformPoint(clipToTexture, ndcX, ndcY, 1);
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
          marched = true;
          // The ray runs from the near point n to the exit q: s = t / tExit.
          const d = [tExit * dir[0]!, tExit * dir[1]!, tExit * dir[2]!];
          const dd = d[0]! * d[0]! + d[1]! * d[1]! + d[2]! * d[2]!;
          const parameterAt = (windowDepth: number) => {
            const hit = transformPoint(clipToTexture!, ndcX, ndcY, windowDepth * 2 - 1);
            return Math.min(1, ((hit[0] - n[0]) * d[0]! + (hit[1] - n[1]) * d[1]! + (hit[2] - n[2]) * d[2]!) / dd);
          };
          const sEnter = tEnter / tExit;
          const sEnd = depth < 1 && !defects.ignoreGeometryDepth ? parameterAt(depth) : 1;
          const rayMm = Math.hypot(...transformDirection(textureToWorld, d[0]!, d[1]!, d[2]!));
          const ds = stepMm / Math.max(rayMm, 1e-6);
          const sampleAlpha = (vol.opacity * (defects.opacityFactor ?? 1)) / vol.steps;
          const width = vol.window.max - vol.window.min;
          const layerS = layers.map((layer) => (layer.depth >= 1 ? 2 : parameterAt(layer.depth)));
          let next = 0;
          const projection = vol.projection;
          let extreme = projection === 'mip' ? 0 : 1;
          let sampled = false;
          for (let k = 0; k < maxSamples; k++) {
            const s = sEnter + k * ds;
            if (s >= sEnd || acc[3]! >= 1) break;
            // Layers the march has passed are composed before the sample.
            while (next < layers.length && layerS[next]! <= s && acc[3]! < 1) composeLayer(acc, layers[next++]!.rgba);
            if (acc[3]! >= 1) break;
            const [px, py, pz] = [n[0] + s * d[0]!, n[1] + s * d[1]!, n[2] + s * d[2]!];
            const value = sample(px, py, pz);
            const v = Math.min(1, Math.max(0, (value - vol.window.min) / width));
            if (projection) {
              extreme = projection === 'mip' ? Math.max(extreme, v) : Math.min(extreme, v);
              sampled = true;
              continue;
            }
            const sa = v * sampleAlpha; // (1)
            const vrgb = sampleColour(v, px, py, pz);
            for (let c = 0; c < 3; c++) acc[c]! += (1 - acc[3]!) * vrgb[c]! * sa * vol.light; // (2), (3)
            acc[3]! += sa; // (4)
          }
          while (next < layers.length && acc[3]! < 1) composeLayer(acc, layers[next++]!.rgba);
          if (projection) {
            const e = sampled ? extreme : 0;
            const rgb = volumeColour(e);
            composeLayer(acc, [rgb[0] * vol.light, rgb[1] * vol.light, rgb[2] * vol.light, e]);
          }
        }
      }
      // No volume on this pixel: the translucent layers in depth order over the opaque geometry.
      if (!marched) for (const layer of layers) composeLayer(acc, layer.rgba);
      const alpha = Math.min(acc[3]!, 1);
      const o = (y * w + x) * 4;
      for (let c = 0; c < 3; c++) out[o + c] = Math.round(Math.min(1, acc[c]! + (1 - alpha) * behind[c]!) * 255);
      // Alpha 0: the implementation chooses whether a line covers this pixel (AMBIGUOUS_PX); `difference` skips it.
      out[o + 3] = geometry.isAmbiguous(gi) ? 0 : 255;
    }
  }
  return out;
}
