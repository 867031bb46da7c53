import type { mat4 } from 'gl-matrix';
import type { ColormapName } from '../colour/colormaps.js';
import type { TractLayerStyle } from '../tracts/tract-layer-style.js';
import type { CameraMatrices } from '../scene/camera.js';
import type { VolumeSpace } from '../scene/volume-space.js';
import type { IntensityWindow } from '../volume/intensity-window.js';
import type { SceneCuts } from '../scene/scene-cuts.js';

/** Everything one frame depends on; the pipeline draws exactly this and keeps no other scene state. */
export interface FrameState {
  widthPx: number;
  heightPx: number;
  /** Device pixels per CSS pixel in this frame (the drawing buffer's ratio times a draft's scale). */
  pixelRatio: number;
  camera: CameraMatrices;
  /** Linear RGB 0..1 shown where nothing is. */
  background: [number, number, number];
  volume: VolumeFrameState | null;
  /** The volume the slices sample: as `volume`, but also when the volume itself is hidden. */
  sliceSource: VolumeFrameState | null;
  /** The tract layers drawn, in order (the root's implicit layers first, then the children). */
  tracts: TractFrameState[];
  /** Surfaces and the network, keyed to the viewer's mesh buffers by `key`. */
  meshes: MeshFrameState[];
  /** Slices, the tract slab and the clip planes. */
  cuts: SceneCuts;
  /** Overlay volumes shown (`<bvv-volume>` children), in document order (the last on top); only with a base volume. */
  overlays: OverlayFrameState[];
}

/** How one overlay volume is drawn this frame. */
export interface OverlayFrameState {
  /** Its data in the viewer's slot. */
  key: string;
  /** Base volume texture space -> the overlay's texture space (through both affines). */
  baseToOverlay: mat4;
  /** The overlay's smallest voxel edge, mm: the grid it is resampled into is at least this fine. */
  voxelMm: number;
  style: {
    /** Magnitude below which nothing is drawn. */
    threshold: number;
    /** Magnitudes at the ends of the colour maps. */
    range: [number, number];
    /** Colour-map rows of the lookup texture; -1: that sign is not drawn. */
    positiveRow: number;
    negativeRow: number;
    opacity: number;
  };
}

/** How one mesh layer (a surface, the network) is drawn this frame. */
export interface MeshFrameState {
  key: string;
  /** Which `clip-layers` name covers it. */
  kind: 'surfaces' | 'network' | 'regions';
  /** Surfaces: the surface's place in the viewer's list (0 for the network). */
  index: number;
  /** 1 = opaque (drawn with the fibres); below 1 = translucent (depth-peeled). */
  opacity: number;
  /** Layer mm -> world RAS+ mm (e.g. FreeSurfer tkr-RAS -> scanner RAS); identity when absent. */
  transform?: mat4;
  /** Overlay colour map on the per-vertex scalar, or null for the base colour. */
  overlay: { min: number; max: number; threshold: number; colormap: ColormapName } | null;
  /** Vertices whose scalar is below this are hidden (minimum edge weight); -Infinity shows all. */
  minScalar: number;
}

export interface VolumeFrameState {
  /** Where the GPU's volume texture sits (a detail region's cube while one is on show). */
  space: VolumeSpace;
  /** The edge `steps` samples span, mm: the volume's longest (also while a detail region of it is drawn). */
  stepEdgeMm: number;
  window: IntensityWindow;
  /** Of, Lf and s of the paper's equations. */
  opacity: number;
  light: number;
  steps: number;
  /** The paper's compositing, or a maximum / minimum intensity projection. */
  renderMode: RenderMode;
  /** Vrgb: `grey` (the windowed value itself) or a colour map of src/colour/colormaps.ts. */
  colormap: ColormapName;
}

/** `render-mode`: the paper's compositing (equations 1-4), maximum or minimum intensity projection. */
export type RenderMode = 'composite' | 'mip' | 'minip';

/** How one tract layer is drawn this frame. */
export interface TractFrameState {
  /** Its buffers in the viewer's slot. */
  key: string;
  style: TractLayerStyle;
  /** Tracts drawn: the first this many of the buffers (fraction and max-tracts, and the saturation cap). */
  tractsShown: number;
  /** The saturation cap drew fewer than fraction and max-tracts ask for (fibre-geometry.ts, SATURATION_OVERDRAW). */
  saturated: boolean;
  /** The colour range of a scalar colouring, else null. */
  scalarRange: [number, number] | null;
  /** `tract-detail="full"`: never the simplified tracts. */
  fullDetail: boolean;
  /** An interactive draft: the first tracts of the simplified buffer only, `draftTracts` of them at most. */
  draft: boolean;
  /** In a draft, the tracts of the simplified buffer that fit the draft's share of segments (draftTracts); else tractsShown. */
  draftTracts: number;
}
