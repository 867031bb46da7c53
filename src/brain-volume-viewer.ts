import { LitElement, css, html, type PropertyValues } from 'lit';
import './layers/index.js';
import { property, state } from 'lit/decorators.js';
import type { ColormapName } from './colour/colormaps.js';
import { controlsPanel, controlsStyles } from './element/controls-panel.js';
import { DraftPolicy } from './element/drafts.js';
import { DrawingSize } from './element/drawing-size.js';
import { deviceMemoryGiB } from './element/device-memory.js';
import { buildFrameState } from './element/frame-builder.js';
import { CUT_ATTRIBUTES, CUT_PROPERTIES, CutSettings, type CutProperty } from './element/cut-settings.js';
import { SliceControls, planeName, type SliceView } from './element/slice-controls.js';
import type { SliceControlsRow } from './element/controls-panel.js';
import { pickScene, type PickResult } from './scene/picking.js';
import { CutAttributeError, SLICE_PLANES } from './scene/scene-cuts.js';
import { cubeBox } from './scene/volume-space.js';
import { DEFAULT_OPACITY, DEFAULT_STEPS } from './limits.js';
import { FrameScheduler, type FrameOutcome } from './element/frame-scheduler.js';
import { colourBarStyles, colourBars, paintColourBars } from './element/colour-bar.js';
import { LayerChildren } from './element/layer-children.js';
import { BvvLayerElement } from './layers/layer-element.js';
import { tractColourBars, tractLayerRow } from './element/tract-layer-ui.js';
import { regionControls } from './element/region-ui.js';
import { RegionDrag } from './element/region-drag.js';
import { canvasPng } from './element/snapshot.js';
import { LoadStatus, statusOverlay, statusStyles } from './element/status-overlay.js';
import { parseVolumeBytes } from './element/volume-bytes.js';
import { defaultMaxVolumeBytes } from './volume/ome-zarr.js';
import { ViewerLayers, type TransformedLayer } from './element/viewer-layers.js';
import { selectStreamlines } from './loaders/select.js';
import { writeTck } from './loaders/write-tck.js';
import { writeTrk } from './loaders/write-trk.js';
import { writeTrx } from './loaders/write-trx.js';
import type { TrxTractogram } from './loaders/types.js';
import type { BrainVolumeViewerEventMap, ErrorEventDetail, LayerName, RenderEventDetail, SliceChangeEventDetail } from './events.js';
import { RendererUnavailableError } from './render/gpu-context.js';
import { pageGpuResources } from './render/gpu-resources.js';
import { ViewerSlot } from './render/viewer-slot.js';
import { AutoRotate } from './scene/auto-rotate.js';
import { OrbitControls } from './scene/orbit-controls.js';
import { tractGroupNames } from './tracts/tract-style.js';
import type {
  FetchBytesHook,
  GpuResourceCounts,
  LayerSource,
  MosaicLayout,
  Network,
  RendererKind,
  RendererRequest,
  Surface,
  Tractogram,
  Volume,
} from './types.js';

export type * from './types.js';
export { DEFAULT_OPACITY, DEFAULT_STEPS, MAX_STEPS } from './limits.js';
export { IDLE_REFINE_DELAY_MS, MIN_INTERACTION_SCALE } from './element/drafts.js';
export { MAX_DRAWING_BUFFER_PIXELS, MAX_PIXEL_RATIO } from './element/drawing-size.js';
export { SnapshotError, type SnapshotErrorCode } from './element/snapshot.js';
export { MAX_ZOOM, MIN_ZOOM } from './scene/camera.js';
export { BvvTracts, TRACTS_TAG, type TractLayerSummary } from './layers/index.js';

/** Mosaic side when `renderer="auto"` falls back to WebGL1 on a touch device: the paper's mobile size. */
export const MOBILE_MOSAIC_SIZE = 1024;
/** Properties that change only the shadow DOM around the canvas, never the picture. */
const DOM_ONLY_PROPERTIES: ReadonlySet<PropertyKey> = new Set([
  'notice',
  'statusVersion',
  'controlsCollapsed',
  'controls',
  'hideProgress',
  'hideErrors',
  'alt',
  'autoRotate',
  'crossorigin',
  'requestInit',
  'fetchBytes',
  'interactionScale',
  'hideColorbar',
  'pickMovesSlices',
  'maxVolumeMb',
]);
/** URL attributes, by the layer they load (`tracts` has implicit tract layers of its own). */
const URL_ATTRIBUTES = { src: 'volume', surfaces: 'surfaces', overlays: 'overlays', network: 'network' } as const;
/** Layer transform attributes, by their layer (the tracts' is part of their style). */
const TRANSFORM_ATTRIBUTES = {
  volumeTransform: 'volume',
  surfacesTransform: 'surfaces',
  networkTransform: 'network',
} as const satisfies Record<string, TransformedLayer>;
/** The root's tract attributes (properties), by the `<bvv-tracts>` attribute they set on its implicit layers. */
const ROOT_TRACT_PROPERTIES = {
  tractColor: 'color',
  tractColormap: 'colormap',
  tractRange: 'range',
  tractThreshold: 'threshold',
  tractOpacity: 'opacity',
  tractShape: 'shape',
  tractWidth: 'width',
  tractRadius: 'radius',
  tractLighting: 'lighting',
  tractEndpoints: 'endpoints',
  tractFraction: 'fraction',
  maxTracts: 'max-tracts',
  minTractLength: 'min-length',
  tractOffset: 'offset',
  tractsTransform: 'transform',
  tractGroups: 'groups',
  unselected: 'unselected',
} as const;
/** Reloads whenever set, even to the same value: setting a failed layer's attribute again retries it. */
const alwaysChanged = () => true;

export class BrainVolumeViewer extends LitElement {
  private static readonly baseStyles = css`
    :host {
      display: block;
      position: relative;
      width: 100%;
      height: 480px;
      overflow: hidden;
      contain: content;
      outline: none;
      touch-action: none;
    }
    :host(:focus-visible) {
      outline: 2px solid var(--bvv-focus-color, #4c9ffe);
      outline-offset: -2px;
    }
    .stage,
    .stage > canvas {
      position: absolute;
      inset: 0;
      width: 100%;
      height: 100%;
      display: block;
    }
    .notice {
      position: absolute;
      left: 0.5em;
      top: 0.5em;
      padding: 0.3em 0.6em;
      font: var(--bvv-notice-font, 12px system-ui, sans-serif);
      color: var(--bvv-notice-color, #fff);
      background: var(--bvv-notice-background, rgba(0, 0, 0, 0.7));
      border-radius: 4px;
    }
  `;
  static override styles = [BrainVolumeViewer.baseStyles, controlsStyles, statusStyles, colourBarStyles];

  /**
   * Volume URL: NIfTI-1/2 (`.nii`, `.nii.gz`), MGH/MGZ or a mosaic image, detected by content; or an
   * OME-Zarr image, a URL whose path ends in `.zarr` or `.zarr/` (coarsest level first, then the
   * finest that fits `max-volume-mb` and the device). Setting it again retries.
   */
  @property({ hasChanged: alwaysChanged }) src = '';
  /** Tractogram URL: TrackVis `.trk`, MRtrix `.tck` or TRX `.trx`, gzip allowed. */
  @property({ hasChanged: alwaysChanged }) tracts = '';
  /** Of, the volume opacity factor of the paper's equation 1. */
  @property({ type: Number }) opacity = DEFAULT_OPACITY;
  /** Lf, the light factor of equation 2. */
  @property({ type: Number }) light = 1;
  /** Samples along the volume's longest edge (s of equation 1). */
  @property({ type: Number }) steps = DEFAULT_STEPS;
  /** Tracts shorter than this (mm) are hidden, in the vertex shader. */
  @property({ type: Number, attribute: 'min-tract-length' }) minTractLength = 0;
  /** "x y z" mm added to every tract point. */
  @property({ attribute: 'tract-offset' }) tractOffset = '0 0 0';
  /** Degrees around the superior axis; 0 looks at the face, 90 at the right hemisphere. */
  @property({ type: Number }) azimuth = 0;
  /** Degrees above the axial plane. */
  @property({ type: Number }) elevation = 0;
  /** 1 fits the scene; larger moves the camera closer (into the volume if need be). */
  @property({ type: Number }) zoom = 1;
  /** Intensity window "min max" in the volume's scaled units; empty = cal_min..cal_max or the 0.5 %..99.5 % range. */
  @property() window = '';
  /** `auto` (WebGL2, else the WebGL1 mosaic path), `webgl2` or `webgl1`. */
  @property() renderer: RendererRequest = 'auto';
  /** Largest mosaic texture side on the WebGL1 path; 0 = the device limit capped at 4096. */
  @property({ type: Number, attribute: 'max-mosaic-size' }) maxMosaicSize = 0;
  /**
   * Most MB of GPU buffers one tract layer may take; a larger tractogram keeps the first tracts in
   * fraction-hash order that fit (a uniform random subset) and fires `gpu-budget`. 0 = automatic:
   * 1024 MB, or a quarter of `navigator.deviceMemory` when smaller.
   */
  @property({ type: Number, attribute: 'gpu-memory-budget' }) gpuMemoryBudget = 0;
  /**
   * Most MiB of voxels (one frame) an OME-Zarr `src` may bring: the finest level within it (and the
   * device's texture limit) is shown. 0 = 256 MiB, or a quarter of `navigator.deviceMemory` when that
   * is less. Read when a load starts.
   */
  @property({ type: Number, attribute: 'max-volume-mb' }) maxVolumeMb = 0;
  /** Slices in a mosaic image given as `src` (PNG or JPEG, the paper's input format). */
  @property({ type: Number, attribute: 'mosaic-slices' }) mosaicSlices = 0;
  /** Tiles per row of a mosaic image given as `src`. */
  @property({ type: Number, attribute: 'mosaic-columns' }) mosaicColumns = 0;
  /** FreeSurfer surfaces (space-separated URLs), e.g. "lh.pial rh.pial". */
  @property({ hasChanged: alwaysChanged }) surfaces = '';
  /** Per-vertex values (curv "new" or old format), one URL per surface, in the same order. */
  @property({ hasChanged: alwaysChanged }) overlays = '';
  /** 1 = opaque surfaces; below 1 they are translucent and what is inside shows through. */
  @property({ type: Number, attribute: 'surface-opacity' }) surfaceOpacity = 1;
  /** Overlay value at the start and end of the colour map, "a b" (may be reversed); empty = ±98th percentile. */
  @property({ attribute: 'overlay-range' }) overlayRange = '';
  /** Overlay values with |v| below this keep the surface's base colour. */
  @property({ type: Number, attribute: 'overlay-threshold' }) overlayThreshold = 0;
  /** `grey`, `red-blue` or `hot`. */
  @property({ attribute: 'overlay-colormap' }) overlayColormap: ColormapName = 'grey';
  /** Connectome network: one JSON URL, or the paper's nodes.json and edges.json (two URLs). */
  @property({ hasChanged: alwaysChanged }) network = '';
  /** Edges lighter than this weight are hidden (in the vertex shader). */
  @property({ type: Number, attribute: 'network-min-weight' }) networkMinWeight = 0;
  /** Shows node names (as text) next to the nodes. */
  @property({ type: Boolean, attribute: 'network-labels' }) networkLabels = false;
  /** 16 numbers, row-major, RAS+ mm: moves the volume into the scene's space. */
  @property({ attribute: 'volume-transform' }) volumeTransform = '';
  /** 16 numbers, row-major, RAS+ mm, applied to every tract point; tract-offset is added after it. */
  @property({ attribute: 'tracts-transform' }) tractsTransform = '';
  /** 16 numbers, row-major, RAS+ mm, applied to the surfaces after their tkr-RAS -> scanner RAS step. */
  @property({ attribute: 'surfaces-transform' }) surfacesTransform = '';
  /** 16 numbers, row-major, RAS+ mm, applied to the network's node positions. */
  @property({ attribute: 'network-transform' }) networkTransform = '';
  /** Background colour, #rgb or #rrggbb. */
  @property() background = '#000000';
  /** Hides the volume (the fibres stay). */
  @property({ type: Boolean, attribute: 'hide-volume' }) hideVolume = false;
  /** Hides the tracts. */
  @property({ type: Boolean, attribute: 'hide-tracts' }) hideTracts = false;
  /** Hides the surfaces. */
  @property({ type: Boolean, attribute: 'hide-surfaces' }) hideSurfaces = false;
  /** Hides the network. */
  @property({ type: Boolean, attribute: 'hide-network' }) hideNetwork = false;
  /** Shows the built-in slider panel (opacity, steps, minimum tract length, offsets, window, layers). */
  @property({ type: Boolean, reflect: true }) controls = false;
  /** Hides the progress bars shown while layers load. */
  @property({ type: Boolean, attribute: 'hide-progress' }) hideProgress = false;
  /** Hides the messages shown when a load fails (the `error` event still fires). */
  @property({ type: Boolean, attribute: 'hide-errors' }) hideErrors = false;
  /** Text alternative of the picture (becomes the aria-label unless one is set). */
  @property() alt = '';
  /** Degrees per second the camera turns by itself; 0 = off, and off whenever prefers-reduced-motion asks. */
  @property({ type: Number, attribute: 'auto-rotate' }) autoRotate = 0;
  /**
   * Resolution (fraction of width and height, 0.25..1) of the frames drawn while the user drags,
   * pinches or turns the camera with keys; the full picture follows IDLE_REFINE_DELAY_MS after the
   * last input. 1 draws every frame at full resolution.
   */
  @property({ type: Number, attribute: 'interaction-scale' }) interactionScale = 0.5;
  /**
   * `auto`: where a pixel spans at least 0.2 mm of the tracts, draw them simplified to 0.1 mm
   * (Douglas-Peucker, about a fifth of the segments of smooth tracts); `full`: always every point.
   */
  @property({ attribute: 'tract-detail' }) tractDetail: 'auto' | 'full' = 'auto';
  /**
   * Colour of the root's tract layers (`tracts`): `direction` (the paper's |end - start|), `local`,
   * `random`, a CSS colour, `dps:NAME`, `dpv:NAME`, `weights:URL` or `tsf:URL` (as `<bvv-tracts color>`).
   */
  @property({ attribute: 'tract-color' }) tractColor = 'direction';
  /** Colour map of the root's tract layers' scalar colours. */
  @property({ attribute: 'tract-colormap' }) tractColormap = 'viridis';
  /** "lo hi": scalar values at the ends of the colour map; empty = the 2nd to 98th percentile. */
  @property({ attribute: 'tract-range' }) tractRange = '';
  /** "lo hi": streamlines (or points) whose scalar lies outside are hidden. */
  @property({ attribute: 'tract-threshold' }) tractThreshold = '';
  /** 0-1: below 1 the root's tracts are translucent, composited in depth order. */
  @property({ type: Number, attribute: 'tract-opacity' }) tractOpacity = 1;
  /** `lines` or `tubes`. */
  @property({ attribute: 'tract-shape' }) tractShape = 'lines';
  /** Line width of the root's tracts, CSS px. */
  @property({ type: Number, attribute: 'tract-width' }) tractWidth = 1;
  /** Tube radius of the root's tracts, mm. */
  @property({ type: Number, attribute: 'tract-radius' }) tractRadius = 0.5;
  /** Lights the root's tracts with the headlight. */
  @property({ type: Boolean, attribute: 'tract-lighting' }) tractLighting = false;
  /** Dots at both ends of the root's streamlines. */
  @property({ type: Boolean, attribute: 'tract-endpoints' }) tractEndpoints = false;
  /** 0-1: a deterministic subset of the root's streamlines. */
  @property({ type: Number, attribute: 'tract-fraction' }) tractFraction = 1;
  /** At most this many of the root's streamlines (0: no cap). */
  @property({ type: Number, attribute: 'max-tracts' }) maxTracts = 0;
  /** TRX groups to show, space separated; empty shows every tract. */
  @property({ attribute: 'tract-groups' }) tractGroups = '';
  /** Streamlines the `<bvv-roi>` regions do not select, in the root's tract layers: `hide` or `dim`. */
  @property() unselected = 'hide';
  /** Hides the colour bars of scalar tract colours. */
  @property({ type: Boolean, attribute: 'hide-colorbar' }) hideColorbar = false;
  /** Vrgb of the volume: `grey` (the windowed value), `hot`, `viridis`, `cool`, `blue-white-red` or `cool-warm`; also on the slices. */
  @property() colormap: ColormapName = 'grey';
  /** 0-based frame of a 4D volume on show (only that frame is on the GPU); one past the last fires `error` and the frame on show stays. */
  @property({ type: Number }) frame = 0;
  /** `composite` (the paper's equations 1-4), `mip` or `minip`: maximum or minimum intensity projection of the volume. */
  @property({ attribute: 'render-mode' }) renderMode: 'composite' | 'mip' | 'minip' = 'composite';
  /** "x y z" RAS+ mm: where the three slice planes cross; empty = the volume's centre. */
  @property() slices = '';
  /** The slice planes drawn: any of `axial coronal sagittal` (space-separated); empty draws none. */
  @property({ attribute: 'show-slices' }) showSlices = '';
  /** 1: opaque slices, a surface the raymarch stops at; below 1 they are composited in depth order. */
  @property({ type: Number, attribute: 'slice-opacity' }) sliceOpacity = 1;
  /** Three lines through the slices' crossing point, drawn with depth. */
  @property({ type: Boolean }) crosshair = false;
  /** mm: with slices shown, only tract points this close to a shown plane are drawn; 0 = off. */
  @property({ type: Number, attribute: 'tract-slab' }) tractSlab = 0;
  /** "a b c d, ...": up to 6 half-spaces cut away, the points with a*x + b*y + c*z > d (RAS+ mm). */
  @property({ attribute: 'clip-planes' }) clipPlanes = '';
  /** "x0 y0 z0 x1 y1 z1" RAS+ mm: everything outside the box is cut away (six of the clip planes). */
  @property({ attribute: 'clip-box' }) clipBox = '';
  /** What the clip planes cut: any of `volume tracts surfaces network slices`; empty = `volume`. */
  @property({ attribute: 'clip-layers' }) clipLayers = 'volume';
  /** With slices shown, a click (pick) moves their crossing point to the picked position; `pick-moves-slices="false"` turns it off. */
  @property({ attribute: 'pick-moves-slices', converter: { fromAttribute: (value: string | null) => value === null || value !== 'false' } })
  pickMovesSlices = true;
  /** `anonymous` or `use-credentials`: the credentials mode of every fetch. */
  @property() crossorigin: 'anonymous' | 'use-credentials' | null = null;
  /** Merged into every fetch (headers such as an authorization token). */
  @property({ attribute: false }) requestInit: RequestInit | undefined;
  /** A portal's own loader: when set, it is asked for the bytes of every URL instead of fetch(). */
  @property({ attribute: false }) fetchBytes: FetchBytesHook | undefined;

  @state() private notice = '';
  /** Bumped when load status changes, so the overlay re-renders. */
  @state() private statusVersion = 0;

  /** Whether the controls panel is folded away (its toggle button stays); kept while the viewer lives. */
  @state() private controlsCollapsed = false;

  private readonly status = new LoadStatus();
  /** The last valid `max-volume-mb` (0: the device default). */
  private volumeBudgetMb = 0;
  private gpu: ViewerSlot | null = null;
  private stage: HTMLElement | null = null;
  private readonly scheduler = new FrameScheduler(this, { drawFrame: () => this.drawFrame() });
  private readonly size = new DrawingSize(this, () => this.scheduler.requestFrame());
  private readonly drafts = new DraftPolicy();
  private readonly layers = this.createLayers();
  private readonly cutSettings = new CutSettings();
  private readonly sliceControls: SliceControls;

  constructor() {
    super();
    // First: a Shift-press on a region's shape drags the region (not a slice, not the camera).
    new RegionDrag(this, {
      worldToClip: () => buildFrameState(this, this.layers, this.size.sizePx, this.size.ratio, null, this.cutSettings)?.camera.worldToClip ?? null,
      regions: () => this.layers.grabbableRegions(),
    });
    // Before the orbit controls: a press on a slice plane's edge drags the plane, not the camera.
    this.sliceControls = new SliceControls(this, {
      view: () => this.sliceView(),
      step: (axis, steps) => this.stepSlice(axis, steps),
      moveTo: (axis, mm) => this.moveSlice(axis, mm),
      click: (x, y) => void this.pickAndReport(x, y),
    });
    new LayerChildren(this, {
      tractChildren: (children) => this.layers.syncTractChildren(children),
      tractChanged: (child, changed) => {
        this.layers.tractChildChanged(child, changed);
        this.statusVersion++;
      },
      volumeChildren: (children) => this.layers.syncVolumeChildren(children),
      volumeChanged: (child, changed) => {
        this.layers.volumeChildChanged(child, changed);
        this.statusVersion++;
      },
      roiChildren: (children) => {
        this.layers.syncRoiChildren(children);
        this.statusVersion++;
      },
      roiChanged: (child, changed) => {
        this.layers.roiChildChanged(child, changed);
        this.statusVersion++;
      },
    });
    // The controllers register themselves with the element (addController) and live as long as it.
    new OrbitControls(this, () => this.drafts.interacted());
    new AutoRotate(this);
    // The element's own events feed the progress and error display.
    this.addEventListener('progress', (e) => this.onStatus(() => this.status.progress(e.detail)));
    this.addEventListener('load', (e) => this.onStatus(() => this.status.loaded(e.detail)));
    this.addEventListener('error', (e) => this.onStatus(() => this.status.failed(e.detail)));
    this.addEventListener('abort', (e) => this.onStatus(() => this.status.cancelled(e.detail)));
  }

  /** The layers, reading the fetch settings and the GPU slot from this element when they load. */
  private createLayers(): ViewerLayers {
    const viewer = this;
    return new ViewerLayers(
      {
        get requestInit() {
          return viewer.requestInit;
        },
        get crossorigin() {
          return viewer.crossorigin;
        },
        get fetchBytes() {
          return viewer.fetchBytes;
        },
        get slot() {
          return viewer.gpu;
        },
        viewer: this,
        dispatchEvent: (event) => {
          // A new selection changes the panel's count; a budget cut its tract layer's note.
          if (event.type === 'selection' || event.type === 'gpu-budget') this.statusVersion++;
          return this.dispatchEvent(event);
        },
        requestFrame: () => this.scheduler.requestFrame(),
        requestPreview: () => {
          this.drafts.preview();
          this.scheduler.requestFrame();
          return this.scheduler.nextFrameDone();
        },
        parseVolumeBytes: (bytes, owned) => parseVolumeBytes(bytes, owned, { slices: this.mosaicSlices, columns: this.mosaicColumns }),
        get maxVolumeBytes() {
          return viewer.volumeBudgetMb > 0 ? viewer.volumeBudgetMb * 2 ** 20 : defaultMaxVolumeBytes(deviceMemoryGiB());
        },
      },
      this.scheduler,
    );
  }

  private onStatus(change: () => void): void {
    change();
    this.statusVersion++;
  }

  /** The parsed volume on show; set it to a parsed Volume, a File/Blob or the bytes of a file (null removes it). */
  get volume(): Volume | null {
    return this.layers.volume;
  }
  set volume(source: LayerSource<Volume> | null) {
    this.layers.load('volume', source);
  }

  /**
   * The parsed tractogram on show (the root's first tract layer); set it to a parsed Tractogram, a
   * File/Blob or the bytes of a file, or to an array of those (and URLs) for one root layer each.
   */
  get tractogram(): Tractogram | null {
    return this.layers.tracts;
  }
  set tractogram(source: LayerSource<Tractogram> | readonly LayerSource<Tractogram>[] | null) {
    this.layers.setRootTracts(source);
  }

  /** The surfaces on show; set them to parsed Surfaces (overlays keep their order). */
  get surfaceData(): Surface[] {
    return this.layers.meshes.surfaces;
  }
  set surfaceData(surfaces: Surface[]) {
    this.layers.load('surfaces', surfaces.length > 0 ? surfaces : null);
  }

  /** The per-vertex overlays on show, one per surface. */
  get overlayData(): Float32Array[] {
    return this.layers.meshes.overlays;
  }
  set overlayData(overlays: Float32Array[]) {
    this.layers.load('overlays', overlays.length > 0 ? overlays : null);
  }

  /** The network on show; set it to a parsed Network (from `brain-volume-viewer/loaders`). */
  get networkData(): Network | null {
    return this.layers.meshes.network;
  }
  set networkData(network: Network | null) {
    this.layers.load('network', network);
  }

  /** The rendering path in use, or null when there is no live context. */
  get activeRenderer(): RendererKind | null {
    return this.gpu?.kind ?? null;
  }

  /**
   * The mosaic the WebGL1 path packed the volume into: grid, tile size, slices, and the box-filter
   * factors (`downsample`) it needed to fit `max-mosaic-size`. Null on WebGL2 or without a volume.
   */
  get mosaicLayout(): MosaicLayout | null {
    return this.gpu?.mosaicLayout ?? null;
  }

  /**
   * Resolves once every requested load has finished or failed and a full frame showing the state
   * at the time of the call (or later) is drawn and finished on the GPU; at once when nothing can be
   * drawn (no size, no WebGL). Under `auto-rotate` that is the first finished frame of a camera at
   * least as recent as the call.
   */
  get renderComplete(): Promise<void> {
    return this.childrenSettled().then(() => {
      this.size.measureNow();
      return this.scheduler.whenComplete();
    });
  }

  /** Resolves once this element and its layer children have applied every property set so far. */
  private async childrenSettled(): Promise<void> {
    const children = [...this.children].filter((child): child is BvvLayerElement => child instanceof BvvLayerElement);
    await Promise.all([this.updateComplete, ...children.map((child) => child.updateComplete)]);
    // A child's change may have asked this element for an update.
    await this.updateComplete;
  }

  /** Full frames this viewer has drawn and finished (for tests that count work rather than time). */
  get framesDrawn(): number {
    return this.scheduler.framesDrawn;
  }

  /**
   * The detail region on show, zoomed in on an OME-Zarr `src` whose finest level does not fit
   * `max-volume-mb` whole: the level index and its voxel box ([min, max) along i, j, k); null when the
   * level that fits whole is drawn.
   */
  get detailRegion(): { level: number; box: { min: number[]; max: number[] } } | null {
    return this.layers.detailRegion;
  }

  /** Frames of the volume (1 for 3D, the fourth dimension and beyond for 4D; 0 before it loaded). */
  get frames(): number {
    return this.layers.frames;
  }

  /**
   * Live GPU objects holding this viewer's data (zero once it left the page). The programs and
   * targets of the context all viewers share are counted in `pageGpuResources` only.
   */
  get gpuResources(): GpuResourceCounts {
    return this.gpu?.counts() ?? { textures: 0, buffers: 0, framebuffers: 0, renderbuffers: 0, programs: 0, vertexArrays: 0, bytes: 0 };
  }

  /** Live GPU objects of every viewer on the page. */
  static get pageGpuResources(): GpuResourceCounts {
    return pageGpuResources();
  }

  /**
   * A PNG of the current view at the drawing buffer's size (device pixels), once renderComplete
   * resolved. Rejects with a SnapshotError (`code` 'no-size', 'no-renderer' or 'encoding-failed')
   * when there is nothing to encode.
   */
  async snapshot(): Promise<Blob> {
    await this.renderComplete;
    return canvasPng(this.gpu?.canvas ?? null, this.gpu?.kind != null, this.size.sizePx);
  }

  override addEventListener<K extends keyof BrainVolumeViewerEventMap>(
    type: K,
    listener: (this: BrainVolumeViewer, event: BrainVolumeViewerEventMap[K]) => unknown,
    options?: boolean | AddEventListenerOptions,
  ): void;
  override addEventListener<K extends keyof HTMLElementEventMap>(
    type: K,
    listener: (this: BrainVolumeViewer, event: HTMLElementEventMap[K]) => unknown,
    options?: boolean | AddEventListenerOptions,
  ): void;
  override addEventListener(type: string, listener: EventListenerOrEventListenerObject, options?: boolean | AddEventListenerOptions): void;
  override addEventListener(type: string, listener: EventListenerOrEventListenerObject, options?: boolean | AddEventListenerOptions): void {
    super.addEventListener(type, listener, options);
  }

  override removeEventListener<K extends keyof BrainVolumeViewerEventMap>(
    type: K,
    listener: (this: BrainVolumeViewer, event: BrainVolumeViewerEventMap[K]) => unknown,
    options?: boolean | EventListenerOptions,
  ): void;
  override removeEventListener<K extends keyof HTMLElementEventMap>(
    type: K,
    listener: (this: BrainVolumeViewer, event: HTMLElementEventMap[K]) => unknown,
    options?: boolean | EventListenerOptions,
  ): void;
  override removeEventListener(type: string, listener: EventListenerOrEventListenerObject, options?: boolean | EventListenerOptions): void;
  override removeEventListener(type: string, listener: EventListenerOrEventListenerObject, options?: boolean | EventListenerOptions): void {
    super.removeEventListener(type, listener, options);
  }

  override connectedCallback(): void {
    super.connectedCallback();
    this.upgradeDataProperties();
    if (!this.hasAttribute('tabindex')) this.tabIndex = 0;
    // role="img" with a label while the picture is only looked at; "application" while the keyboard
    // drives the camera, so screen readers pass the arrow keys through. A role set by the page wins.
    if (!this.hasAttribute('role')) {
      this.setAttribute('role', 'img');
      this.addEventListener('focus', this.onFocusRole);
      this.addEventListener('blur', this.onFocusRole);
    }
    if (this.stage) this.createRenderer();
  }

  private readonly onFocusRole = (event: FocusEvent) => {
    this.setAttribute('role', event.type === 'focus' ? 'application' : 'img');
  };

  override disconnectedCallback(): void {
    super.disconnectedCallback();
    this.removeEventListener('focus', this.onFocusRole);
    this.removeEventListener('blur', this.onFocusRole);
    this.gpu?.dispose();
    this.gpu = null;
  }

  /**
   * Data set on the element before it was defined (a framework rendering ahead of the script) sits
   * in own properties that shadow the class's accessors: move it through the accessors.
   */
  private upgradeDataProperties(): void {
    for (const name of ['volume', 'tractogram', 'surfaceData', 'overlayData', 'networkData'] as const) {
      if (!Object.prototype.hasOwnProperty.call(this, name)) continue;
      const value = (this as Record<string, unknown>)[name];
      delete (this as Record<string, unknown>)[name];
      (this as Record<string, unknown>)[name] = value;
    }
  }

  /**
   * What the pointer at (clientX, clientY) points at, as drawn: the first fibre, surface, network
   * node or opaque slice its ray meets, or the volume (or a translucent slice) where the composited
   * opacity first passes 0.5 in front of them; `layer: null` on the background or outside the viewer.
   * Computed on the CPU from the data on show: no extra draw, the same answer on WebGL2 and WebGL1.
   */
  async pickAt(clientX: number, clientY: number): Promise<PickResult> {
    await this.childrenSettled();
    this.size.measureNow();
    const rect = this.getBoundingClientRect();
    const x = clientX - rect.left;
    const y = clientY - rect.top;
    const none: PickResult = { x, y, rasMm: null, voxel: null, value: null, layer: null, target: null };
    const sizePx = this.size.sizePx;
    if (rect.width === 0 || rect.height === 0 || x < 0 || y < 0 || x > rect.width || y > rect.height) return none;
    const frame = buildFrameState(this, this.layers, sizePx, this.size.ratio, null, this.cutSettings);
    if (!frame) return none;
    const found = pickScene(this.layers.pickScene(frame, this), (x / rect.width) * sizePx[0], (y / rect.height) * sizePx[1]);
    const overlays = found.rasMm ? this.layers.overlaysAt(found.rasMm) : [];
    return overlays.length > 0 ? { x, y, ...found, overlayVolumes: overlays } : { x, y, ...found };
  }

  /**
   * The streamlines of a tract layer the regions (`<bvv-roi>`) select, as indices into its file,
   * ascending: `layer` is a `<bvv-tracts>` child, or absent for the viewer's own first tract layer.
   * Every streamline without a region; an empty array before the tracts loaded.
   */
  selectedStreamlines(layer?: Element): Uint32Array {
    return this.layers.selectedStreamlines(layer ?? null) ?? new Uint32Array(0);
  }

  /**
   * A tract layer's streamlines as a file: `format` `trx`, `tck` or `trk` (RAS+ mm; TRK on the
   * volume's grid when there is a volume, as nibabel writes it); `selection` (default true) keeps
   * only what the regions select (TRX: also as a group named after the include regions' labels,
   * joined by "+", else `selection`, keeping the kept streamlines' dps / dpv rows and groups). Rejects when the layer has no tracts.
   */
  async exportTracts(options: { format: 'trx' | 'tck' | 'trk'; layer?: Element; selection?: boolean }): Promise<Blob> {
    await this.childrenSettled();
    const layer = this.layers.tractLayerOf(options.layer ?? null);
    if (!layer?.tracts) throw new Error('exportTracts: that layer has no tracts');
    const indices = options.selection === false ? null : this.layers.selectedStreamlines(options.layer ?? null);
    const tracts = indices ? selectStreamlines(layer.tracts, indices) : layer.tracts;
    const volume = this.layers.shownVolume;
    let bytes: Uint8Array;
    if (options.format === 'tck') bytes = writeTck(tracts);
    else if (options.format === 'trk') bytes = writeTrk(tracts, volume ? { affine: volume.affine, dims: volume.dims, voxelSize: volume.voxelSize } : {});
    else if (options.format === 'trx') {
      const all = Uint32Array.from({ length: Math.max(0, tracts.offsets.length - 1) }, (_, i) => i);
      const groups = indices ? { ...((tracts as Partial<TrxTractogram>).groups ?? {}), [this.layers.selectionName(layer)]: all } : undefined;
      bytes = writeTrx(tracts, { ...(groups ? { groups } : {}), ...(volume ? { affine: volume.affine, dims: volume.dims.slice(0, 3) } : {}) });
    } else throw new Error(`exportTracts: format "${String(options.format)}" is not trx, tck or trk`);
    return new Blob([bytes as BlobPart], { type: options.format === 'trx' ? 'application/zip' : 'application/octet-stream' });
  }

  /** A click's pick: the `pick` event, and with slices shown (and pick-moves-slices) the crossing point moved there. */
  private async pickAndReport(clientX: number, clientY: number): Promise<void> {
    const result = await this.pickAt(clientX, clientY);
    this.dispatchEvent(new CustomEvent('pick', { detail: result }));
    if (result.rasMm && this.pickMovesSlices && this.cutSettings.shown.some(Boolean)) {
      const plane = result.plane ? SLICE_PLANES.indexOf(result.plane) : null;
      this.setSlicePoint(result.rasMm, plane ?? this.sliceControls.activeAxis(this.cutSettings.shown) ?? 2);
    }
  }

  /** The slices as drawn now, for the slice controls; null without a volume or with no plane shown. */
  private sliceView(): SliceView | null {
    const placement = this.layers.volumePlacement;
    if (!placement || !this.cutSettings.shown.some(Boolean)) return null;
    const frame = buildFrameState(this, this.layers, this.size.sizePx, this.size.ratio, null, this.cutSettings);
    if (!frame) return null;
    return { worldToClip: frame.camera.worldToClip, textureToWorld: placement.textureToWorld, point: frame.cuts.slices.point, shown: this.cutSettings.shown };
  }

  /** @internal Where the panel's "Add sphere" puts a region: the slices' crossing point, else the scene's centre. */
  regionPlacementPoint(): [number, number, number] {
    return this.slicePoint();
  }

  /** @internal The name of an exported selection of the first tract layer (the panel's download). */
  get selectionFileName(): string {
    const layer = this.layers.tractLayerOf(null);
    return layer ? this.layers.selectionName(layer) : 'selection';
  }

  /** The slices' crossing point now (RAS+ mm): the attribute's, else the scene's centre. */
  private slicePoint(): [number, number, number] {
    const frame = buildFrameState(this, this.layers, [1, 1], 1, null, this.cutSettings);
    return frame ? frame.cuts.slices.point : [0, 0, 0];
  }

  private stepSlice(axis: number, steps: number): void {
    const placement = this.layers.volumePlacement;
    const dims = this.layers.volume?.dims;
    if (!placement || !dims) return;
    // One voxel along this world axis: the length of the voxel -> world row for it (volume-transform
    // included; textureToWorld's columns are the voxel axes times the dimensions).
    const t = placement.textureToWorld;
    const voxelMm = Math.hypot(t[axis]! / (dims[0] ?? 1), t[4 + axis]! / (dims[1] ?? 1), t[8 + axis]! / (dims[2] ?? 1)) || 1;
    this.moveSlice(axis, this.slicePoint()[axis]! + steps * voxelMm);
  }

  /** Moves plane `axis` to `mm`, kept inside the volume's box. */
  private moveSlice(axis: number, mm: number): void {
    const placement = this.layers.volumePlacement;
    const point = this.slicePoint();
    if (placement) {
      const box = cubeBox(placement.textureToWorld);
      point[axis] = Math.min(box.max[axis]!, Math.max(box.min[axis]!, mm));
    } else point[axis] = mm;
    this.setSlicePoint(point, axis);
  }

  /** Sets the crossing point from the user's input and fires `slice-change`. */
  private setSlicePoint(point: readonly number[], axis: number): void {
    const rounded = point.map((v) => Math.round(v * 1000) / 1000 || 0) as [number, number, number];
    this.sliceControls.activate(axis);
    this.slices = rounded.join(' ');
    const detail: SliceChangeEventDetail = { slices: rounded, plane: planeName(axis) };
    this.dispatchEvent(new CustomEvent('slice-change', { detail }));
  }

  protected override render() {
    const layers = this.layers;
    const tractLayers = layers.tractLayers.filter((l) => l.fibres && l.fibres.tractCount > 0);
    const root = layers.tractLayers.find((l) => !l.element && l.fibres);
    return html`<div class="stage"></div>
      ${this.notice ? html`<div class="notice" part="notice" role="status">${this.notice}</div>` : null}
      ${this.hideColorbar ? null : colourBars(tractColourBars(tractLayers))}
      ${this.controls
        ? controlsPanel(
            this,
            {
              volume: layers.volume !== null,
              frames: layers.frames,
              tracts: tractLayers.length > 0,
              surfaces: layers.meshes.surfaces.length > 0,
              network: layers.meshes.network !== null,
              range: layers.volumeStats ? { min: layers.volumeStats.min, max: layers.volumeStats.max } : null,
              window: layers.volumeStats?.robust ?? null,
              longestTractMm: root?.fibres?.maxLengthMm ?? 0,
              tractGroups: tractGroupNames(layers.tracts),
              tractLayers: tractLayers.map((layer) => tractLayerRow(this, layer)),
              slices: this.sliceControlsRow(),
              regions: tractLayers.length > 0 ? regionControls(this, layers.selectionCounts()) : null,
            },
            { collapsed: this.controlsCollapsed, setCollapsed: (collapsed) => (this.controlsCollapsed = collapsed) },
          )
        : null}
      ${statusOverlay(this.status, {
        showProgress: !this.hideProgress,
        showErrors: !this.hideErrors,
        onDismiss: (layer) => this.onStatus(() => this.status.dismiss(layer)),
      })}`;
  }

  /** The panel's slice row: a slider and a toggle per plane (with a volume). */
  private sliceControlsRow(): SliceControlsRow | null {
    const placement = this.layers.volumePlacement;
    if (!placement) return null;
    const box = cubeBox(placement.textureToWorld);
    const shown = this.cutSettings.shown;
    return {
      point: this.slicePoint(),
      min: [box.min[0]!, box.min[1]!, box.min[2]!],
      max: [box.max[0]!, box.max[1]!, box.max[2]!],
      shown,
      setPosition: (axis, mm) => this.moveSlice(axis, mm),
      setShown: (axis, on) => {
        const next = shown.map((s, a) => (a === axis ? on : s));
        this.showSlices = SLICE_PLANES.filter((_, a) => next[a]).join(' ');
      },
    };
  }

  protected override willUpdate(changed: PropertyValues<this>): void {
    super.willUpdate(changed);
    if (changed.has('alt') && this.alt && !this.hasAttribute('aria-label')) this.setAttribute('aria-label', this.alt);
  }

  protected override firstUpdated(changed: PropertyValues<this>): void {
    super.firstUpdated(changed);
    this.stage = this.renderRoot.querySelector('.stage');
    if (this.isConnected) this.createRenderer();
  }

  protected override updated(changed: PropertyValues<this>): void {
    super.updated(changed);
    paintColourBars(this.renderRoot);
    const rendererChanged = (['renderer', 'maxMosaicSize'] as const).some((p) => changed.has(p) && changed.get(p) !== undefined);
    if (rendererChanged) this.createRenderer();
    // Before `src`: a load started in this update reads the budget.
    if (changed.has('maxVolumeMb')) this.applyVolumeBudget();
    for (const [property, layer] of Object.entries(URL_ATTRIBUTES) as [keyof typeof URL_ATTRIBUTES, LayerName][]) {
      if (!changed.has(property)) continue;
      // Removing (or emptying) the attribute stops its running load (its progress bar goes: `abort`)
      // and keeps what is on screen; data set through a property is not the attribute's to stop.
      if (this[property]) this.layers.load(layer as keyof ViewerLayers['loaders'], this[property]);
      else if (changed.get(property)) this.layers.loaders[layer as keyof ViewerLayers['loaders']].abort();
    }
    // Before a new volume arrives, so that it comes up at this frame.
    if (changed.has('frame')) this.layers.setFrame(this.frame);
    // Before new tracts arrive, so that they are packed within it.
    if (changed.has('gpuMemoryBudget')) this.layers.setGpuMemoryBudget(this.gpuMemoryBudget);
    // Root tract styles first, so the layers `tracts` makes now start with them.
    const tractStyle: Record<string, unknown> = {};
    for (const [property, attribute] of Object.entries(ROOT_TRACT_PROPERTIES) as [keyof typeof ROOT_TRACT_PROPERTIES, string][]) {
      if (changed.has(property)) tractStyle[attribute] = property === 'maxTracts' && this.maxTracts === 0 ? '' : this[property];
    }
    if (Object.keys(tractStyle).length > 0) this.layers.setRootTractAttributes(tractStyle);
    if (changed.has('tracts')) {
      // One implicit tract layer per URL; removing the attribute stops their loads and keeps what is on show.
      if (this.tracts) this.layers.setRootTracts(this.tracts);
      else if (changed.get('tracts')) this.layers.abortRootTracts();
    }
    for (const property of CUT_PROPERTIES) {
      if (changed.has(property)) this.applyCutAttribute(property);
    }
    for (const [property, layer] of Object.entries(TRANSFORM_ATTRIBUTES) as [keyof typeof TRANSFORM_ATTRIBUTES, TransformedLayer][]) {
      if (changed.has(property)) this.layers.setTransform(layer, this[property]);
    }
    // Progress, notices and the panel are DOM: redrawing the brain for each progress event of a
    // large download cost a whole frame each (8 frames while the 100k tracts loaded).
    if ([...changed.keys()].some((key) => !DOM_ONLY_PROPERTIES.has(key))) this.scheduler.requestFrame();
  }

  /** `max-volume-mb`: a number of MiB, 0 for the device default; anything else fires `error` (code `bad-attribute`) and the previous value stays. */
  private applyVolumeBudget(): void {
    const mb = this.maxVolumeMb;
    if (Number.isFinite(mb) && mb >= 0) {
      this.volumeBudgetMb = mb;
      return;
    }
    const message = `max-volume-mb: "${String(mb)}" is not a number of MiB (0 or more; 0 = the device default); the previous value stays.`;
    const detail: ErrorEventDetail = { layer: 'volume', url: '', code: 'bad-attribute', attribute: 'max-volume-mb', message };
    this.dispatchEvent(new CustomEvent('error', { detail }));
  }

  /** Parses a slice or clip attribute; a refused value fires `error` (code `bad-attribute`) and the previous one stays. */
  private applyCutAttribute(property: CutProperty): void {
    try {
      this.cutSettings.apply(property, this[property] ?? '');
    } catch (error) {
      if (!(error instanceof CutAttributeError)) throw error;
      const attribute = CUT_ATTRIBUTES[property];
      const detail: ErrorEventDetail = { layer: 'view', url: '', code: 'bad-attribute', attribute, message: `${error.message}; the previous value stays.` };
      this.dispatchEvent(new CustomEvent('error', { detail }));
    }
  }

  private createRenderer(): void {
    this.gpu?.dispose();
    this.gpu = null;
    if (!this.stage) return;
    try {
      this.gpu = new ViewerSlot(
        this.stage,
        this.renderer,
        {
          onContextLost: () => {
            this.notice = 'The graphics context was lost; it is being restored…';
          },
          onContextRestored: () => {
            this.notice = '';
            this.scheduler.requestFrame();
          },
        },
        this.maxMosaicSize > 0 ? this.maxMosaicSize : this.fallbackMosaicSize(),
      );
      this.layers.uploadAll(this.gpu);
      this.notice = '';
    } catch (error) {
      this.gpu?.dispose();
      this.gpu = null;
      const message = error instanceof RendererUnavailableError ? error.message : `renderer failed: ${String(error)}`;
      this.notice = `Cannot show the brain: ${message}.`;
      const detail: ErrorEventDetail = { layer: 'renderer', url: '', code: 'webgl-unavailable', message };
      this.dispatchEvent(new CustomEvent('error', { detail }));
    }
    this.scheduler.requestFrame();
  }

  /**
   * The mosaic side `renderer="auto"` uses when it falls back to WebGL1: the paper's mobile size on
   * touch devices (the ones most likely to lack WebGL2, with the least memory), else the device limit.
   */
  private fallbackMosaicSize(): number | null {
    const touch = typeof navigator !== 'undefined' && navigator.maxTouchPoints > 0;
    return this.renderer === 'auto' && touch ? MOBILE_MOSAIC_SIZE : null;
  }

  private async drawFrame(): Promise<FrameOutcome> {
    const gpu = this.gpu;
    if (!gpu) return 'unavailable';
    const size = this.size;
    // Before the first measurement a zero size means "not known yet", after it "no size".
    if (size.sizePx[0] === 0 || size.sizePx[1] === 0) return size.measured ? 'empty' : 'deferred';
    const { scale, quality } = this.drafts.nextFrame(this.interactionScale);
    const sizePx = size.sizePx.map((n) => Math.max(1, Math.round(n * scale))) as [number, number];
    const frame = buildFrameState(this, this.layers, sizePx, size.ratio * scale, scale < 1 ? this.drafts.segments : null, this.cutSettings);
    if (!frame || gpu.contextLost) return 'deferred';
    gpu.resize(size.sizePx[0], size.sizePx[1]);
    const start = performance.now();
    const meshes = this.layers.meshes;
    const labels = this.networkLabels && !this.hideNetwork && meshes.network;
    const ratio = size.ratio;
    const drawn = await gpu.draw(
      frame,
      labels ? (output) => meshes.drawLabels(output, frame.camera.worldToClip, this.layers.transforms.network, ratio) : undefined,
    );
    if (!drawn || !gpu.kind) return 'deferred';
    const detail: RenderEventDetail = { ms: performance.now() - start, renderer: gpu.kind, quality, scale, tracts: this.layers.tractsDrawn(frame.tracts), saturated: frame.tracts.some((state) => state.saturated) };
    // A draft is followed by the full picture once the user stops (renderComplete waits for it).
    if (scale < 1) {
      const { segments, cut } = this.layers.draftSegmentsDrawn(frame.tracts);
      this.drafts.drawn(detail.ms, segments, cut);
      this.scheduler.requestFrameAfter(this.drafts.refineDelayMs());
    }
    // A settled view of an OME-Zarr `src` too large to show whole: the detail region it needs (renderComplete waits for it).
    else this.layers.viewSettled(frame.camera.worldToClip, frame.camera.near);
    this.dispatchEvent(new CustomEvent('render', { detail }));
    return scale < 1 ? 'draft' : 'drawn';
  }

}

/** The tag name. */
export const TAG_NAME = 'brain-volume-viewer';

// Guarded so that loading the script twice (two bundles on one CMS page) does not throw, and so
// that importing in Node (SSR, tests) touches no browser API.
if (typeof customElements !== 'undefined' && !customElements.get(TAG_NAME)) {
  customElements.define(TAG_NAME, BrainVolumeViewer);
}

declare global {
  interface HTMLElementTagNameMap {
    'brain-volume-viewer': BrainVolumeViewer;
  }
}
