import { DEFAULT_OPACITY, DEFAULT_STEPS, MAX_STEPS } from '../limits.js';
import type { FrameState, RenderMode } from '../render/frame-state.js';
import { colormapByName, type ColormapName } from '../colour/colormaps.js';
import { vec4 } from 'gl-matrix';
import { cameraMatrices, type CameraMatrices, type SceneBounds } from '../scene/camera.js';
import { SATURATION_OVERDRAW } from '../tracts/fibre-geometry.js';
import { parseWindow } from '../volume/intensity-window.js';
import { finiteOr, parseHexColour, parsePair } from './attributes.js';
import { CutSettings } from './cut-settings.js';
import { MeshLayers, type MeshLayerSettings } from './mesh-layers.js';
import type { ViewerLayers } from './viewer-layers.js';

/** The values of `render-mode`; anything else draws the paper's compositing. */
const RENDER_MODES: readonly RenderMode[] = ['composite', 'mip', 'minip'];

/** Scene shown before any data arrives: a 200 mm sphere around the origin. */
const EMPTY_SCENE: SceneBounds = { center: [0, 0, 0], radius: 100, fitRadius: 100 };
const BLACK: [number, number, number] = [0, 0, 0];

/** The element's attributes a frame reads (as the element's properties hold them). */
export interface ViewSettings {
  opacity: number;
  light: number;
  steps: number;
  tractDetail: string;
  azimuth: number;
  elevation: number;
  zoom: number;
  window: string;
  background: string;
  hideVolume: boolean;
  hideTracts: boolean;
  hideSurfaces: boolean;
  hideNetwork: boolean;
  surfaceOpacity: number;
  overlayRange: string;
  overlayThreshold: number;
  overlayColormap: ColormapName;
  networkMinWeight: number;
  renderMode: string;
  colormap: string;
  sliceOpacity: number;
  crosshair: boolean;
  tractSlab: number;
}

/** How the mesh layers are drawn, from the attributes (malformed values fall back to the defaults). */
export function meshSettings(view: ViewSettings, layers: ViewerLayers): MeshLayerSettings {
  return {
    surfaceOpacity: finiteOr(view.surfaceOpacity, 1),
    overlayRange: parsePair(view.overlayRange),
    overlayThreshold: finiteOr(view.overlayThreshold, 0),
    overlayColormap: colormapByName(view.overlayColormap) ?? 'grey',
    surfacesTransform: layers.transforms.surfaces,
    networkTransform: layers.transforms.network,
    networkMinWeight: finiteOr(view.networkMinWeight, 0),
  };
}

/**
 * The whole state of the next frame at `sizePx` (device pixels, `pixelRatio` of them per CSS pixel;
 * `draftSegments`: an interactive draft of at most that many tract segments, DraftPolicy), or null when
 * there is nothing to draw into.
 */
export function buildFrameState(
  view: ViewSettings,
  layers: ViewerLayers,
  sizePx: [number, number],
  pixelRatio = 1,
  draftSegments: number | null = null,
  cutSettings: CutSettings = new CutSettings(),
): FrameState | null {
  const [widthPx, heightPx] = sizePx;
  if (widthPx === 0 || heightPx === 0) return null;
  const meshes = meshSettings(view, layers);
  const bounds = layers.bounds(meshes, EMPTY_SCENE);
  const camera = cameraMatrices(
    { azimuthDeg: finiteOr(view.azimuth, 0), elevationDeg: finiteOr(view.elevation, 0), zoom: finiteOr(view.zoom, 1) },
    bounds,
    widthPx / heightPx,
  );
  const window = parseWindow(view.window) ?? layers.volumeStats?.robust ?? { min: 0, max: 1 };
  const volume = layers.volumePlacement
    ? {
        space: layers.drawnPlacement!,
        stepEdgeMm: layers.volumePlacement.longestEdgeMm,
        window,
        opacity: Math.max(0, finiteOr(view.opacity, DEFAULT_OPACITY)),
        light: Math.max(0, finiteOr(view.light, 1)),
        steps: Math.min(MAX_STEPS, Math.max(1, Math.round(finiteOr(view.steps, DEFAULT_STEPS)))),
        colormap: colormapByName(view.colormap) ?? 'grey',
        renderMode: RENDER_MODES.includes(view.renderMode as RenderMode) ? (view.renderMode as RenderMode) : 'composite',
      }
    : null;
  return {
    widthPx,
    heightPx,
    pixelRatio,
    camera,
    background: parseHexColour(view.background, BLACK),
    volume: view.hideVolume ? null : volume,
    sliceSource: volume,
    tracts: layers.tractFrameStates(
      view.hideTracts,
      view.tractDetail === 'full',
      draftSegments,
      draftSegments !== null || view.tractDetail === 'full' ? null : (box) => saturationBudgetMm(box, camera, sizePx),
    ),
    meshes: [
      ...layers.meshes.frameStates(meshes).filter((state) => !(state.key === MeshLayers.networkKey ? view.hideNetwork : view.hideSurfaces)),
      ...layers.regionFrameStates(),
    ],
    cuts: cutSettings.cuts(view, bounds.center),
    overlays: layers.overlayFrameStates(),
  };
}

/**
 * The summed tract length (mm) whose lines cover a box's area on screen SATURATION_OVERDRAW times: the
 * pixels of the box's projected corners' bounding rectangle (clipped to the viewport) over the pixels a
 * millimetre spans at the box's centre. Infinity when a corner is at or behind the eye's plane (the
 * camera is inside or at the box): no cap.
 */
export function saturationBudgetMm(box: { min: readonly number[]; max: readonly number[] }, camera: CameraMatrices, [widthPx, heightPx]: readonly [number, number]): number {
  const corner = vec4.create();
  let [x0, y0, x1, y1] = [Infinity, Infinity, -Infinity, -Infinity];
  for (let c = 0; c < 8; c++) {
    vec4.set(corner, c & 1 ? box.max[0]! : box.min[0]!, c & 2 ? box.max[1]! : box.min[1]!, c & 4 ? box.max[2]! : box.min[2]!, 1);
    vec4.transformMat4(corner, corner, camera.worldToClip);
    if (!(corner[3] > 0)) return Infinity;
    x0 = Math.min(x0, corner[0] / corner[3]);
    x1 = Math.max(x1, corner[0] / corner[3]);
    y0 = Math.min(y0, corner[1] / corner[3]);
    y1 = Math.max(y1, corner[1] / corner[3]);
  }
  const areaPx = Math.max(0, Math.min(1, x1) - Math.max(-1, x0)) * Math.max(0, Math.min(1, y1) - Math.max(-1, y0)) * (widthPx / 2) * (heightPx / 2);
  const centre = vec4.fromValues((box.min[0]! + box.max[0]!) / 2, (box.min[1]! + box.max[1]!) / 2, (box.min[2]! + box.max[2]!) / 2, 1);
  vec4.transformMat4(centre, centre, camera.view);
  if (!(centre[2] < 0)) return Infinity;
  const pxPerMm = (camera.projection[5]! * heightPx) / 2 / -centre[2];
  return (SATURATION_OVERDRAW * areaPx) / pxPerMm;
}
