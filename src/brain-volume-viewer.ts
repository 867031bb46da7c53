import { LitElement, css, html, type PropertyValues } from 'lit';
import { property, state } from 'lit/decorators.js';
import { finiteOr, parseHexColour, parsePair, parseVector3 } from './element/attributes.js';
import { decodeImageGrey, isJpeg } from './element/decode-image.js';
import { FrameScheduler, type FrameOutcome } from './element/frame-scheduler.js';
import { LayerLoader, parseEach, type LayerSource } from './element/layer-loader.js';
import { MeshLayers, type MeshLayerSettings } from './element/mesh-layers.js';
import type { BrainVolumeViewerEventMap, ErrorEventDetail, RenderEventDetail } from './events.js';
import { parseFreeSurferCurv, parseFreeSurferSurface, parseNetworkJson, parsePaperNetwork, parseTractogram, parseVolume } from './loaders/index.js';
import { volumeFromMosaic } from './loaders/mosaic-image.js';
import { decodePngGrey, isPng } from './loaders/png.js';
import type { Network, Surface, Tractogram, Volume } from './loaders/types.js';
import type { FetchBytesHook } from './net/fetch-bytes.js';
import type { RendererKind, RendererRequest } from './render/capabilities.js';
import { buildFibreGeometry, type FibreGeometry } from './render/fibre-geometry.js';
import type { FrameState } from './render/frame-state.js';
import { pageGpuResources, type GpuResourceCounts } from './render/gpu-resources.js';
import { RendererUnavailableError } from './render/gpu-context.js';
import { ViewerSlot } from './render/viewer-slot.js';
import { cameraMatrices, type SceneBounds } from './scene/camera.js';
import type { mat4 } from 'gl-matrix';
import type { Colormap } from './render/mesh-pass.js';
import { composeAffine, parseTransform } from './scene/layer-transforms.js';
import { OrbitControls } from './scene/orbit-controls.js';
import { boundsOfBox, volumeSpace, type VolumeSpace } from './scene/volume-space.js';
import { intensityStats, parseWindow, type IntensityStats } from './volume/intensity-window.js';
import type { MosaicLayout } from './volume/mosaic.js';

export type * from './events.js';
export type { RendererKind, RendererRequest } from './render/capabilities.js';
export type { GpuResourceCounts } from './render/gpu-resources.js';
export type { Network, Surface, Tractogram, Volume } from './loaders/types.js';
export type { FetchBytesHook } from './net/fetch-bytes.js';
export type { MosaicLayout } from './volume/mosaic.js';

/** The paper's original opacity factor Of. */
export const DEFAULT_OPACITY = 6;
/** The paper's 50 samples along the volume's longest edge. */
export const DEFAULT_STEPS = 50;
/** Most samples per longest edge a caller may ask for. */
export const MAX_STEPS = 2048;
/** Largest devicePixelRatio honoured, so a phone at DPR 3 keeps a drawing buffer the GPU can fill. */
export const MAX_PIXEL_RATIO = 2;
/** Scene shown before any data arrives: a 200 mm sphere around the origin. */
const EMPTY_SCENE: SceneBounds = { center: [0, 0, 0], radius: 100, fitRadius: 100 };
const BLACK: [number, number, number] = [0, 0, 0];

/**
 * `<brain-volume-viewer>`: a brain MRI volume by GPU ray casting with tractography fibres composited
 * inside it (Congote et al., WSCG 2012). Attributes are wired to the scene and the pipeline here;
 * the work lives in loaders/, volume/, render/ and scene/.
 *
 * @fires load - a layer finished loading: `{layer, url}`
 * @fires progress - bytes of a layer arrived: `{layer, loaded, total}`
 * @fires error - a layer or the renderer failed: `{layer, url, code, message}`; the previous scene stays
 * @fires render - a frame finished on the GPU: `{ms, renderer}`
 * @csspart canvas - the WebGL canvas
 * @csspart notice - the message shown when the GPU context is lost or WebGL is unavailable
 */
export class BrainVolumeViewer extends LitElement {
  static override styles = css`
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
    canvas {
      position: absolute;
      inset: 0;
      width: 100%;
      height: 100%;
      display: block;
    }
    .notice {
      position: absolute;
      left: 0.5em;
      bottom: 0.5em;
      padding: 0.3em 0.6em;
      font: var(--bvv-notice-font, 12px system-ui, sans-serif);
      color: var(--bvv-notice-color, #fff);
      background: var(--bvv-notice-background, rgba(0, 0, 0, 0.7));
      border-radius: 4px;
    }
  `;

  /** Volume URL: NIfTI-1/2 `.nii` or `.nii.gz` (detected by content). */
  @property() src = '';
  /** Tractogram URL: TrackVis `.trk` or MRtrix `.tck`, gzip allowed. */
  @property() tracts = '';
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
  /** Slices in a mosaic image given as `src` (PNG or JPEG, the paper's input format). */
  @property({ type: Number, attribute: 'mosaic-slices' }) mosaicSlices = 0;
  /** Tiles per row of a mosaic image given as `src`. */
  @property({ type: Number, attribute: 'mosaic-columns' }) mosaicColumns = 0;
  /** FreeSurfer surfaces (space-separated URLs), e.g. "lh.pial rh.pial". */
  @property() surfaces = '';
  /** Per-vertex values (curv "new" or old format), one URL per surface, in the same order. */
  @property() overlays = '';
  /** 1 = opaque surfaces; below 1 they are translucent and what is inside shows through. */
  @property({ type: Number, attribute: 'surface-opacity' }) surfaceOpacity = 1;
  /** Overlay value at the start and end of the colour map, "a b" (may be reversed); empty = ±98th percentile. */
  @property({ attribute: 'overlay-range' }) overlayRange = '';
  /** Overlay values with |v| below this keep the surface's base colour. */
  @property({ type: Number, attribute: 'overlay-threshold' }) overlayThreshold = 0;
  /** `grey`, `red-blue` or `hot`. */
  @property({ attribute: 'overlay-colormap' }) overlayColormap: Colormap = 'grey';
  /** Connectome network: one JSON URL, or the paper's nodes.json and edges.json (two URLs). */
  @property() network = '';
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
  /** `anonymous` or `use-credentials`: the credentials mode of every fetch. */
  @property() crossorigin: 'anonymous' | 'use-credentials' | null = null;
  /** Merged into every fetch (headers such as an authorization token). */
  @property({ attribute: false }) requestInit: RequestInit | undefined;
  /** A portal's own loader: when set, it is asked for the bytes of every URL instead of fetch(). */
  @property({ attribute: false }) fetchBytes: FetchBytesHook | undefined;

  @state() private notice = '';

  private volumeData: Volume | null = null;
  private volumeStats: IntensityStats | null = null;
  private volumePlacement: VolumeSpace | null = null;
  private tractData: Tractogram | null = null;
  private fibreGeometry: FibreGeometry | null = null;
  private readonly meshLayers = new MeshLayers();
  private surfaceMeshCount = 0;
  /** Parsed layer transforms (valid ones only; a malformed attribute fires `error` and keeps the last). */
  private transforms: Record<'volume' | 'tracts' | 'surfaces' | 'network', mat4 | null> = {
    volume: null,
    tracts: null,
    surfaces: null,
    network: null,
  };
  private gpu: ViewerSlot | null = null;
  private stage: HTMLElement | null = null;
  private sizePx: [number, number] = [0, 0];
  private resizeObserver: ResizeObserver | null = null;
  private readonly scheduler = new FrameScheduler(this, { drawFrame: () => this.drawFrame() });
  private readonly volumeLoader = new LayerLoader<Volume>(this, this.scheduler, {
    layer: 'volume',
    isParsed: isVolume,
    parse: ([bytes]) => this.parseVolumeBytes(bytes!),
    apply: (volume) => this.applyVolume(volume),
  });
  private readonly tractLoader = new LayerLoader<Tractogram>(this, this.scheduler, {
    layer: 'tracts',
    isParsed: isTractogram,
    parse: ([bytes]) => parseTractogram(bytes!),
    apply: (tracts) => this.applyTracts(tracts),
  });
  private readonly surfaceLoader = new LayerLoader<Surface[]>(this, this.scheduler, {
    layer: 'surfaces',
    isParsed: (v): v is Surface[] => Array.isArray(v) && v.every((s) => typeof s === 'object' && s !== null && 'positions' in s),
    parse: (files, urls) => parseEach(files, urls, parseFreeSurferSurface),
    apply: (surfaces) => this.applySurfaces(surfaces, this.meshLayers.overlays),
  });
  private readonly overlayLoader = new LayerLoader<Float32Array[]>(this, this.scheduler, {
    layer: 'overlays',
    isParsed: (v): v is Float32Array[] => Array.isArray(v) && v.every((o) => o instanceof Float32Array),
    parse: (files, urls) => parseEach(files, urls, parseFreeSurferCurv),
    apply: (overlays) => this.applySurfaces(this.meshLayers.surfaces, overlays),
  });
  private readonly networkLoader = new LayerLoader<Network>(this, this.scheduler, {
    layer: 'network',
    isParsed: (v): v is Network => typeof v === 'object' && v !== null && 'nodes' in v && 'edges' in v,
    parse: (files) => {
      const text = (bytes: Uint8Array) => new TextDecoder().decode(bytes);
      return files.length === 2 ? parsePaperNetwork(text(files[0]!), text(files[1]!)) : parseNetworkJson(files[0]!);
    },
    apply: (network) => this.applyNetwork(network),
  });

  constructor() {
    super();
    // The controller registers itself with the element (addController) and lives as long as it.
    new OrbitControls(this);
  }

  /** The parsed volume on show; set it to a parsed Volume, a File/Blob or the bytes of a file. */
  get volume(): Volume | null {
    return this.volumeData;
  }
  set volume(source: LayerSource<Volume> | null) {
    if (source === null) this.applyVolume(null);
    else void this.volumeLoader.load(source);
  }

  /** The parsed tractogram on show; set it to a parsed Tractogram, a File/Blob or the bytes of a file. */
  get tractogram(): Tractogram | null {
    return this.tractData;
  }
  set tractogram(source: LayerSource<Tractogram> | null) {
    if (source === null) this.applyTracts(null);
    else void this.tractLoader.load(source);
  }

  /** The surfaces on show; set them to parsed Surfaces (overlays keep their order). */
  get surfaceData(): Surface[] {
    return this.meshLayers.surfaces;
  }
  set surfaceData(surfaces: Surface[]) {
    void this.surfaceLoader.load(surfaces);
  }

  /** The per-vertex overlays on show, one per surface. */
  get overlayData(): Float32Array[] {
    return this.meshLayers.overlays;
  }
  set overlayData(overlays: Float32Array[]) {
    void this.overlayLoader.load(overlays);
  }

  /** The network on show; set it to a parsed Network (from `brain-volume-viewer/loaders`). */
  get networkData(): Network | null {
    return this.meshLayers.network;
  }
  set networkData(network: Network | null) {
    if (network === null) this.applyNetwork(null);
    else void this.networkLoader.load(network);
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

  /** Resolves once every requested load has finished or failed and the current state is drawn and finished on the GPU. */
  get renderComplete(): Promise<void> {
    return this.updateComplete.then(() => this.scheduler.whenComplete());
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

  /** A PNG of the current view at the drawing buffer's size (device pixels), once renderComplete resolved. */
  async snapshot(): Promise<Blob> {
    await this.renderComplete;
    const canvas = this.gpu?.canvas;
    if (!canvas || !this.gpu?.kind || canvas.width === 0 || canvas.height === 0) {
      throw new Error('snapshot: nothing is drawn (no WebGL context, or the element has no size)');
    }
    return new Promise((resolve, reject) =>
      canvas.toBlob((blob) => (blob ? resolve(blob) : reject(new Error('snapshot: PNG encoding failed'))), 'image/png'),
    );
  }

  override addEventListener<K extends keyof BrainVolumeViewerEventMap>(
    type: K,
    listener: (this: BrainVolumeViewer, event: BrainVolumeViewerEventMap[K]) => unknown,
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
  override removeEventListener(type: string, listener: EventListenerOrEventListenerObject, options?: boolean | EventListenerOptions): void;
  override removeEventListener(type: string, listener: EventListenerOrEventListenerObject, options?: boolean | EventListenerOptions): void {
    super.removeEventListener(type, listener, options);
  }

  override connectedCallback(): void {
    super.connectedCallback();
    this.upgradeDataProperties();
    if (!this.hasAttribute('tabindex')) this.tabIndex = 0;
    if (!this.hasAttribute('role')) this.setAttribute('role', 'img');
    this.resizeObserver = new ResizeObserver((entries) => this.onResize(entries));
    this.resizeObserver.observe(this);
    if (this.stage) this.createRenderer();
  }

  override disconnectedCallback(): void {
    super.disconnectedCallback();
    this.resizeObserver?.disconnect();
    this.resizeObserver = null;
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

  protected override render() {
    return html`<div class="stage"></div>
      ${this.notice ? html`<div class="notice" part="notice" role="status">${this.notice}</div>` : null}`;
  }

  protected override firstUpdated(): void {
    this.stage = this.renderRoot.querySelector('.stage');
    if (this.isConnected) this.createRenderer();
  }

  protected override updated(changed: PropertyValues<this>): void {
    super.updated(changed);
    const rendererChanged = (['renderer', 'maxMosaicSize'] as const).some((p) => changed.has(p) && changed.get(p) !== undefined);
    if (rendererChanged) this.createRenderer();
    if (changed.has('src')) {
      if (this.src) void this.volumeLoader.load(this.src);
      else if (changed.get('src')) this.volumeLoader.abort();
    }
    if (changed.has('tracts')) {
      if (this.tracts) void this.tractLoader.load(this.tracts);
      else if (changed.get('tracts')) this.tractLoader.abort();
    }
    for (const [property, loader] of [
      ['surfaces', this.surfaceLoader],
      ['overlays', this.overlayLoader],
      ['network', this.networkLoader],
    ] as const) {
      if (!changed.has(property)) continue;
      if (this[property]) void loader.load(this[property]);
      else if (changed.get(property)) loader.abort();
    }
    this.updateTransforms(changed);
    this.scheduler.requestFrame();
  }

  /** Parses the `*-transform` attributes that changed; a malformed one fires `error` and keeps the last good one. */
  private updateTransforms(changed: PropertyValues<this>): void {
    const attributes = { volume: 'volumeTransform', tracts: 'tractsTransform', surfaces: 'surfacesTransform', network: 'networkTransform' } as const;
    for (const [layer, property] of Object.entries(attributes) as [keyof typeof attributes, (typeof attributes)[keyof typeof attributes]][]) {
      if (!changed.has(property)) continue;
      try {
        this.transforms[layer] = parseTransform(this[property]);
      } catch (error) {
        const detail: ErrorEventDetail = { layer, url: '', code: 'corrupt', message: (error as Error).message };
        this.dispatchEvent(new CustomEvent('error', { detail }));
      }
      if (layer === 'volume') this.placeVolume();
    }
  }

  /** NIfTI by content, or a mosaic image (PNG, JPEG) cut by mosaic-slices / mosaic-columns. */
  private async parseVolumeBytes(bytes: Uint8Array): Promise<Volume> {
    if (!isPng(bytes) && !isJpeg(bytes)) return parseVolume(bytes);
    const image = isPng(bytes) ? decodePngGrey(bytes) : await decodeImageGrey(bytes, 'image/jpeg');
    return volumeFromMosaic(image, { slices: this.mosaicSlices, columns: this.mosaicColumns });
  }

  private applyVolume(volume: Volume | null): void {
    const stats = volume ? intensityStats(volume) : null;
    // Upload first: if the GPU refuses it, the previous volume stays on screen.
    this.gpu?.setVolume(volume);
    this.volumeData = volume;
    this.volumeStats = stats;
    this.placeVolume();
    this.scheduler.requestFrame();
  }

  /** Where the volume's cube sits in the world: its affine after `volume-transform`. */
  private placeVolume(): void {
    const volume = this.volumeData;
    this.volumePlacement = volume ? volumeSpace(volume.dims, composeAffine(this.transforms.volume, volume.affine)) : null;
  }

  private applySurfaces(surfaces: Surface[], overlays: Float32Array[]): void {
    const layers = this.meshLayers;
    const previous = { surfaces: layers.surfaces, overlays: layers.overlays };
    layers.surfaces = surfaces;
    layers.overlays = overlays;
    try {
      const meshes = layers.surfaceMeshes(this.surfaceMeshCount);
      for (const [key, geometry] of meshes) this.gpu?.setMesh(key, geometry);
      this.surfaceMeshCount = surfaces.length;
    } catch (error) {
      // An overlay that does not fit its surface: keep what was there.
      layers.surfaces = previous.surfaces;
      layers.overlays = previous.overlays;
      throw error;
    }
    this.scheduler.requestFrame();
  }

  private applyNetwork(network: Network | null): void {
    this.meshLayers.network = network;
    this.gpu?.setMesh(MeshLayers.networkKey, this.meshLayers.networkMesh());
    this.scheduler.requestFrame();
  }

  private meshSettings(): MeshLayerSettings {
    return {
      surfaceOpacity: finiteOr(this.surfaceOpacity, 1),
      overlayRange: parsePair(this.overlayRange),
      overlayThreshold: finiteOr(this.overlayThreshold, 0),
      overlayColormap: (['grey', 'red-blue', 'hot'] as const).includes(this.overlayColormap) ? this.overlayColormap : 'grey',
      surfacesTransform: this.transforms.surfaces,
      networkTransform: this.transforms.network,
      networkMinWeight: finiteOr(this.networkMinWeight, 0),
    };
  }

  private applyTracts(tracts: Tractogram | null): void {
    const geometry = tracts ? buildFibreGeometry(tracts) : null;
    this.gpu?.setFibres(geometry);
    this.tractData = tracts;
    this.fibreGeometry = geometry;
    this.scheduler.requestFrame();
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
        this.maxMosaicSize > 0 ? this.maxMosaicSize : null,
      );
      this.gpu.setVolume(this.volumeData);
      this.gpu.setFibres(this.fibreGeometry);
      for (const [key, geometry] of this.meshLayers.surfaceMeshes(0)) this.gpu.setMesh(key, geometry);
      this.gpu.setMesh(MeshLayers.networkKey, this.meshLayers.networkMesh());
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

  private onResize(entries: ResizeObserverEntry[]): void {
    const entry = entries[entries.length - 1];
    if (!entry) return;
    const ratio = Math.min(window.devicePixelRatio || 1, MAX_PIXEL_RATIO);
    const box = entry.contentBoxSize?.[0];
    const width = box ? box.inlineSize : entry.contentRect.width;
    const height = box ? box.blockSize : entry.contentRect.height;
    const size: [number, number] = [Math.max(0, Math.round(width * ratio)), Math.max(0, Math.round(height * ratio))];
    if (size[0] === this.sizePx[0] && size[1] === this.sizePx[1]) return;
    this.sizePx = size;
    this.scheduler.requestFrame();
  }

  /** The whole state of the next frame, or null when there is nothing to draw into. */
  private frameState(): FrameState | null {
    const [widthPx, heightPx] = this.sizePx;
    if (widthPx === 0 || heightPx === 0) return null;
    const meshSettings = this.meshSettings();
    const bounds =
      this.volumePlacement?.bounds ??
      (this.fibreGeometry && this.fibreGeometry.tractCount > 0
        ? boundsOfBox(
            this.fibreGeometry.boxMin,
            this.fibreGeometry.boxMin.map((m, a) => m + this.fibreGeometry!.boxSize[a]!),
          )
        : (this.meshLayers.bounds(meshSettings) ?? EMPTY_SCENE));
    const camera = cameraMatrices(
      { azimuthDeg: finiteOr(this.azimuth, 0), elevationDeg: finiteOr(this.elevation, 0), zoom: finiteOr(this.zoom, 1) },
      bounds,
      widthPx / heightPx,
    );
    const window = parseWindow(this.window) ?? this.volumeStats?.robust ?? { min: 0, max: 1 };
    return {
      widthPx,
      heightPx,
      camera,
      background: parseHexColour(this.background, BLACK),
      volume:
        this.volumePlacement && !this.hideVolume
          ? {
              space: this.volumePlacement,
              window,
              opacity: Math.max(0, finiteOr(this.opacity, DEFAULT_OPACITY)),
              light: Math.max(0, finiteOr(this.light, 1)),
              steps: Math.min(MAX_STEPS, Math.max(1, Math.round(finiteOr(this.steps, DEFAULT_STEPS)))),
            }
          : null,
      tracts:
        this.fibreGeometry && !this.hideTracts
          ? {
              minLengthMm: finiteOr(this.minTractLength, 0),
              offsetMm: parseVector3(this.tractOffset, [0, 0, 0]),
              ...(this.transforms.tracts ? { transform: this.transforms.tracts } : {}),
            }
          : null,
      meshes: this.meshLayers.frameStates(meshSettings),
    };
  }

  private async drawFrame(): Promise<FrameOutcome> {
    const gpu = this.gpu;
    if (!gpu) return 'unavailable';
    const frame = this.frameState();
    if (!frame || gpu.contextLost) return 'deferred';
    gpu.resize(frame.widthPx, frame.heightPx);
    const start = performance.now();
    const labels = this.networkLabels && this.meshLayers.network;
    const ratio = this.sizePx[0] / Math.max(1, this.clientWidth);
    const drawn = await gpu.draw(
      frame,
      labels ? (output) => this.meshLayers.drawLabels(output, frame.camera.worldToClip, this.transforms.network, ratio) : undefined,
    );
    if (!drawn) return 'deferred';
    if (!gpu.kind) return 'deferred';
    const detail: RenderEventDetail = { ms: performance.now() - start, renderer: gpu.kind };
    this.dispatchEvent(new CustomEvent('render', { detail }));
    return 'drawn';
  }
}

function isVolume(value: unknown): value is Volume {
  return typeof value === 'object' && value !== null && 'dims' in value && 'data' in value && 'affine' in value;
}

function isTractogram(value: unknown): value is Tractogram {
  return typeof value === 'object' && value !== null && 'points' in value && 'offsets' in value;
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
