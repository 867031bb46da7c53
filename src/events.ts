import type { RendererKind } from './types.js';
import type { PickResult } from './scene/picking.js';

export type { PickResult };

/** Layers that load data. */
export type LayerName = 'volume' | 'tracts' | 'surfaces' | 'overlays' | 'network' | 'regions';

/** Why a layer failed: a loader code, an HTTP/network code, or a renderer problem. */
export type ViewerErrorCode =
  | 'bad-magic'
  | 'truncated'
  | 'unsupported'
  | 'too-large'
  | 'corrupt'
  | 'mismatch'
  | 'network'
  | `http-${number}`
  | 'mismatch'
  | 'bad-attribute'
  | 'empty-region'
  | 'webgl-unavailable'
  | 'internal';

/** `selection`: the regions (`<bvv-roi>`) selected anew in a tract layer. */
export interface SelectionEventDetail {
  /** The tract layer's `<bvv-tracts>` element, or the viewer for its own tract layers. */
  target: Element;
  /** Streamlines selected, of `total` in the layer's file. */
  selected: number;
  total: number;
}

/** Events of a layer child (`<bvv-tracts>`) fire on the viewer with `target` = the child; the root's own layers have none. */
interface LayerTarget {
  target?: Element;
}

export interface LoadEventDetail extends LayerTarget {
  layer: LayerName;
  url: string;
  /** Set when a part of the layer's source was read: another `frame` of an OME-Zarr image, or a detail `region` of it. */
  part?: 'frame' | 'region';
}

export interface ProgressEventDetail extends LayerTarget {
  layer: LayerName;
  /** Bytes received so far (chunks read, with `unit: 'chunks'`). */
  loaded: number;
  /** Bytes expected (Content-Length), 0 when the server does not say; chunks in all with `unit: 'chunks'`. */
  total: number;
  /** Tract layers read while they download: streamlines parsed so far. */
  streamlines?: number;
  /** What `loaded` and `total` count: absent for bytes; `chunks` for an OME-Zarr `src` (every level it reads). */
  unit?: ProgressUnit;
}

/** What a `progress` event counts besides bytes. */
export type ProgressUnit = 'chunks';

export interface ErrorEventDetail extends LayerTarget {
  /**
   * The layer that failed (or whose attribute was refused), 'renderer' when no WebGL context could be
   * had, or 'view' for a refused view attribute (slices, clip planes).
   */
  layer: LayerName | 'renderer' | 'view';
  url: string;
  code: ViewerErrorCode;
  message: string;
  /** `bad-attribute`: the attribute whose value was refused (its previous value stays in effect). */
  attribute?: string;
  /** A gzip stream refused while inflating (`too-large`, `corrupt`): the bytes inflated when it was stopped. */
  inflatedBytes?: number;
}

/** A load that was cancelled before it finished: its attribute was removed or emptied, or a newer load replaced it. */
export interface AbortEventDetail extends LayerTarget {
  layer: LayerName;
  url: string;
}

/**
 * 'interactive': a draft at reduced resolution while the user drags; 'preview': a draft of the first
 * streamlines of a tract file still downloading; 'full': the final picture.
 */
export type RenderQuality = 'interactive' | 'preview' | 'full';

export interface RenderEventDetail {
  /** Milliseconds from the start of the frame's draw calls until the GPU finished them. */
  ms: number;
  renderer: RendererKind;
  quality: RenderQuality;
  /** Fraction of the drawing buffer's width and height the frame was drawn at (1 for 'full'). */
  scale: number;
  /**
   * Streamlines the frame drew, over every tract layer: after `fraction`, `max-tracts` and the GPU
   * memory budget, and in an interactive draft its cap (the fibre shaders then hide those shorter
   * than the minimum length, and the regions' unselected ones).
   */
  tracts: number;
  /**
   * A refined frame drew fewer tracts than `fraction` and `max-tracts` ask for because their lines
   * saturate the pixels they cover (`tract-detail="auto"`; `"full"` draws them all).
   */
  saturated: boolean;
}

/** The user moved the slices (keys, a plane's edge, the panel, a pick): the new crossing point and the plane moved. */
export interface SliceChangeEventDetail {
  /** RAS+ mm, as the `slices` attribute now holds it. */
  slices: [number, number, number];
  plane: 'sagittal' | 'coronal' | 'axial';
}

/** The element's events, for typed addEventListener. */
/** `gpu-budget`: a tract layer was cut to the viewer's `gpu-memory-budget`. */
export interface GpuBudgetEventDetail extends LayerTarget {
  layer: 'tracts';
  /** Tracts kept (the first in fraction-hash order: a uniform random subset) of those packed. */
  kept: number;
  of: number;
  /** MB the kept tracts take on the GPU, and the budget. */
  gpuMb: number;
  budgetMb: number;
}

export interface BrainVolumeViewerEventMap {
  pick: CustomEvent<PickResult>;
  selection: CustomEvent<SelectionEventDetail>;
  'slice-change': CustomEvent<SliceChangeEventDetail>;
  load: CustomEvent<LoadEventDetail>;
  progress: CustomEvent<ProgressEventDetail>;
  error: CustomEvent<ErrorEventDetail>;
  abort: CustomEvent<AbortEventDetail>;
  render: CustomEvent<RenderEventDetail>;
  'gpu-budget': CustomEvent<GpuBudgetEventDetail>;
}
