import { mat4 } from 'gl-matrix';
import type { ErrorEventDetail, LayerName, SelectionEventDetail } from '../events.js';
import { parseFreeSurferCurv, parseFreeSurferSurface, parseNetworkJson, parsePaperNetwork } from '../loaders/index.js';
import { LoaderError } from '../loaders/errors.js';
import type { BvvTracts } from '../layers/bvv-tracts.js';
import type { BvvVolume } from '../layers/bvv-volume.js';
import { OverlayLayer, type OverlayLayersHost } from './overlay-layers.js';
import { RegionLayer, type RegionLayersHost } from './region-layers.js';
import type { GrabbableRegion } from './region-drag.js';
import type { BvvRoi } from '../layers/bvv-roi.js';
import { countSelected, placedPoints, regionSelection, selectedIndices, type Region } from '../tracts/selection.js';
import { selectOffPage } from '../parse/client.js';
import { testHooks } from '../test-hooks.js';
import type { Network, Surface, Tractogram, Volume } from '../loaders/types.js';
import type { FrameState, MeshFrameState, OverlayFrameState, TractFrameState } from '../render/frame-state.js';
import type { OverlayPick, PickScene, PickTracts } from '../scene/picking.js';
import type { ViewerSlot } from '../render/viewer-slot.js';
import type { SceneBounds } from '../scene/camera.js';
import { composeAffine, parseTransform } from '../scene/layer-transforms.js';
import { volumeSpace, type VolumeSpace } from '../scene/volume-space.js';
import { intensityStats, volumeFrame, volumeFrames, type IntensityStats } from '../volume/intensity-window.js';
import { asColourVolume, colourIntensity } from '../volume/colour-volume.js';
import { gpuBudgetBytes } from '../tracts/gpu-budget.js';
import { draftTracts, tractsInFrame } from '../tracts/fibre-geometry.js';
import { deviceMemoryGiB } from './device-memory.js';
import { LayerLoader, errorCode, isVolume, layerError, parseEach, splitUrls, type LayerLoaderHost, type LayerSource, type LoadStep, type LoadTracker } from './layer-loader.js';
import { isOmeZarrUrl, loadOmeZarrLayer, omeZarrFrameTask, type OmeZarrVolumeSource } from './ome-zarr-volume.js';
import { DetailRegion, type ShownDetail } from './detail-region.js';
import { MeshLayers, type MeshLayerSettings } from './mesh-layers.js';
import { DEFAULT_TRACT_STYLE, applyTractAttributes, type TractLayerStyle } from '../tracts/tract-layer-style.js';
import { TractLayer, tractLayersBounds, tractProblemDetail, type TractLayerProblem, type TractLayersHost } from './tract-layers.js';

/** Layers that take a `*-transform` attribute (the tracts' is part of their style). */
export type TransformedLayer = 'volume' | 'surfaces' | 'network';

/** What the layers need from the element. */
export interface ViewerLayersHost extends LayerLoaderHost {
  /** The viewer element (the `target` of its own tract layers' events). */
  readonly viewer: Element;
  /** The GPU slot, when there is one: data is uploaded as it arrives. */
  readonly slot: ViewerSlot | null;
  /** The picture is out of date. */
  requestFrame(): void;
  /** The first streamlines of a tract file still downloading came: a quick draft of them now, the full frame after it; settles once the next frame is finished. */
  requestPreview(): Promise<void>;
  /** Volume bytes to a Volume (NIfTI/MGH by content, or a mosaic image cut by the element's attributes). */
  parseVolumeBytes(bytes: Uint8Array, owned: boolean): Promise<Volume>;
  /** Most bytes of one frame's voxels an OME-Zarr `src` may bring (`max-volume-mb`), read when its load starts; absent: the default. */
  readonly maxVolumeBytes?: number;
}

/**
 * Every layer's data of one viewer, with its loader: what arrives is parsed, derived (window,
 * placement, fibre packing, meshes) and uploaded to the viewer's GPU slot; a failure leaves the
 * previous data in place. The element only hands sources and transforms to it.
 */
export class ViewerLayers {
  /** The volume file (every frame). */
  volume: Volume | null = null;
  /** The frame on show (on the GPU, framed, picked, under the overlays): `volume` itself when 3D. */
  shownVolume: Volume | null = null;
  /** The frame on show as one value per voxel (a colour volume's largest channel): what picking reads. */
  private intensityVolume: Volume | null = null;
  /** The `frame` asked for, and the one on show. */
  private requestedFrame = 0;
  shownFrame = 0;
  /** Where each volume read from an OME-Zarr image came from (to read another frame of it). */
  private readonly omeZarrSources = new WeakMap<Volume, OmeZarrVolumeSource>();
  /** The OME-Zarr image of the volume on show (null for any other volume). */
  private omeZarr: OmeZarrVolumeSource | null = null;
  /** The read of another frame of the OME-Zarr image that runs (not a new `src`), if any. */
  private frameRead: object | null = null;
  volumeStats: IntensityStats | null = null;
  /** The volume's cube in the world, after `volume-transform`. */
  volumePlacement: VolumeSpace | null = null;
  /** The detail region's cube in the world when one is on show (the GPU then holds it, not the volume). */
  private detailPlacement: VolumeSpace | null = null;
  /** A box of a finer OME-Zarr level around what a zoomed-in view shows (detail-region.ts). */
  private readonly detail: DetailRegion;
  readonly meshes = new MeshLayers();
  /** Parsed layer transforms (the last valid value of each attribute). */
  readonly transforms: Record<TransformedLayer, mat4 | null> = { volume: null, surfaces: null, network: null };
  private surfaceMeshCount = 0;
  /** The root's implicit tract layers: one per URL of `tracts`, or the `tractogram` property's data. */
  private rootTracts: TractLayer[] = [];
  /** The root's `tract-*` attributes, parsed: the style of every implicit layer. */
  private rootTractStyle: TractLayerStyle = DEFAULT_TRACT_STYLE;
  /** The `<bvv-tracts>` children's layers, in document order. */
  private childTracts: TractLayer[] = [];
  private nextTractKey = 0;
  /** The `<bvv-volume>` children's overlays, in document order. */
  private overlays: OverlayLayer[] = [];
  private nextOverlayKey = 0;
  readonly loaders: {
    volume: LayerLoader<Volume>;
    surfaces: LayerLoader<Surface[]>;
    overlays: LayerLoader<Float32Array[]>;
    network: LayerLoader<Network>;
  };

  /** What the tract, overlay and region layers read from the viewer (its fetch settings and GPU slot when they load). */
  private readonly childHost: TractLayersHost & OverlayLayersHost & RegionLayersHost;
  /** The `<bvv-roi>` children's regions, in document order. */
  private regions: RegionLayer[] = [];
  /** Each tract layer's last selection, and the regions' ids and versions and the placement it was computed for. */
  private readonly selections = new WeakMap<TractLayer, { tracts: Tractogram; key: string; mask: Uint8Array | null }>();
  /** The `target` each region last reported as naming no layer (reported once). */
  private readonly reportedTargets = new WeakMap<RegionLayer, string>();

  constructor(
    private readonly host: ViewerLayersHost,
    private readonly loads: LoadTracker,
  ) {
    const layers = this;
    this.childHost = {
      get slot() {
        return host.slot;
      },
      get requestInit() {
        return host.requestInit;
      },
      get crossorigin() {
        return host.crossorigin;
      },
      get fetchBytes() {
        return host.fetchBytes;
      },
      get baseVolume() {
        return layers.shownVolume;
      },
      get maxVolumeBytes() {
        return host.maxVolumeBytes;
      },
      dispatchEvent: (event: Event) => host.dispatchEvent(event),
      requestFrame: () => host.requestFrame(),
      requestPreview: () => host.requestPreview(),
      parseVolumeBytes: (bytes: Uint8Array, owned: boolean) => host.parseVolumeBytes(bytes, owned),
      ownsBytes: (urls: string[]) => this.ownsBytes(urls),
      selectionFor: (layer: TractLayer, tracts: Tractogram) => this.selectionFor(layer, tracts),
      get gpuBudgetBytes() {
        return layers.gpuBudgetBytes;
      },
      get volumeTransform() {
        return layers.transforms.volume;
      },
      tractBoxes: (target: string) =>
        this.tractLayers.flatMap((layer) => {
          const box = !target || target === (layer.element?.id ?? '') ? layer.worldBox() : null;
          return box ? [box] : [];
        }),
    };
    this.detail = new DetailRegion(this.childHost, loads, (region) => this.showDetail(region));
    this.loaders = {
      volume: new LayerLoader<Volume>(host, loads, {
        layer: 'volume',
        inflatesItself: true,
        isParsed: isVolume,
        parse: ([bytes], urls) => host.parseVolumeBytes(bytes!, this.ownsBytes(urls)),
        apply: (volume) => this.setVolume(volume),
        loadsItself: (url) => (isOmeZarrUrl(url) ? (step) => this.loadOmeZarr(url, step) : null),
      }),
      surfaces: new LayerLoader<Surface[]>(host, loads, {
        layer: 'surfaces',
        isParsed: (v): v is Surface[] => Array.isArray(v) && v.every((s) => typeof s === 'object' && s !== null && 'positions' in s),
        parse: (files, urls) => parseEach(files, urls, parseFreeSurferSurface),
        apply: (surfaces) => this.setSurfaces(surfaces, this.meshes.overlays),
      }),
      overlays: new LayerLoader<Float32Array[]>(host, loads, {
        layer: 'overlays',
        isParsed: (v): v is Float32Array[] => Array.isArray(v) && v.every((o) => o instanceof Float32Array),
        parse: (files, urls) => parseEach(files, urls, parseFreeSurferCurv),
        apply: (overlays) => this.setSurfaces(this.meshes.surfaces, overlays),
      }),
      network: new LayerLoader<Network>(host, loads, {
        layer: 'network',
        isParsed: (v): v is Network => typeof v === 'object' && v !== null && 'nodes' in v && 'edges' in v,
        parse: (files) => {
          const text = (bytes: Uint8Array) => new TextDecoder().decode(bytes);
          return files.length === 2 ? parsePaperNetwork(text(files[0]!), text(files[1]!)) : parseNetworkJson(files[0]!);
        },
        apply: (network) => this.setNetwork(network),
      }),
    };
  }

  /** Starts loading a layer from a source (URLs or data), or with null removes its data. */
  load<K extends keyof ViewerLayers['loaders']>(layer: K, source: LayerSource<unknown> | null): void {
    // A new volume replaces a running read of another frame (that read is not the one to wait for) and
    // the detail region of the old one (its level is drawn until the new volume is in).
    if (layer === 'volume') {
      this.frameRead = null;
      this.detail.drop();
    }
    if (source !== null) {
      void (this.loaders[layer] as LayerLoader<unknown>).load(source);
      return;
    }
    this.loaders[layer].abort();
    if (layer === 'volume') this.setVolume(null);
    else if (layer === 'network') this.setNetwork(null);
    else if (layer === 'surfaces') this.setSurfaces([], this.meshes.overlays);
    else this.setSurfaces(this.meshes.surfaces, []);
  }

  setVolume(volume: Volume | null): void {
    // RGB24 and vector volumes are drawn in their colours: three components per voxel.
    const drawn = volume ? (asColourVolume(volume) ?? volume) : null;
    if (drawn && (drawn.components ?? 1) !== 1 && drawn.components !== 3) {
      throw new LoaderError('unsupported', `This ${drawn.datatype} volume has ${drawn.components} values per voxel; the viewer shows one value or a colour per voxel.`);
    }
    const source = volume ? (this.omeZarrSources.get(volume) ?? null) : null;
    if (source) {
      // One frame of the image, read at the `frame` asked for (loadOmeZarr reported one past the last).
      this.showFrame(volume, drawn, 0);
      this.omeZarr = source;
      this.shownFrame = source.frame;
      // `frame` changed while this level was read: read that frame once this load has finished.
      if (this.requestedFrame !== source.frame && this.requestedFrame < source.frames) queueMicrotask(() => this.readOmeZarrFrame());
      return;
    }
    let frame = this.requestedFrame;
    if (drawn && frame >= volumeFrames(drawn)) {
      this.reportFrame(frame, volumeFrames(drawn), 'frame 0 is shown');
      frame = 0;
    }
    this.showFrame(volume, drawn, frame);
    this.omeZarr = null;
  }

  /**
   * An OME-Zarr `src`: the coarsest level shown first, then the finest that fits `max-volume-mb` and
   * the renderer (ome-zarr-volume.ts); progress counts chunks over both levels.
   */
  private loadOmeZarr(url: string, step: LoadStep<Volume>): Promise<Volume> {
    return loadOmeZarrLayer(url, this.host, step, {
      frameOf: (frames) => {
        if (this.requestedFrame < frames) return this.requestedFrame;
        this.reportFrame(this.requestedFrame, frames, 'frame 0 is shown');
        return 0;
      },
      sources: this.omeZarrSources,
    });
  }

  /**
   * `frame` of an OME-Zarr volume: reads that frame of the level on show, with the volume's
   * `progress`, `load` and `abort` events (a newer frame replaces a running read). While a new
   * `src` loads, nothing: that load reads the frame asked for, or reads it after (setVolume).
   */
  private readOmeZarrFrame(): void {
    const source = this.omeZarr;
    const loader = this.loaders.volume;
    if (!source || (loader.running && !this.frameRead)) return;
    const frame = this.requestedFrame;
    if (frame === source.frame && !this.frameRead) return;
    if (frame >= source.frames) {
      this.reportFrame(frame, source.frames, `frame ${this.shownFrame} stays`);
      return;
    }
    const token = {};
    this.frameRead = token;
    void loader
      .run(source.url, omeZarrFrameTask(source, frame, this.omeZarrSources), 'frame')
      .finally(() => {
        if (this.frameRead === token) this.frameRead = null;
      });
  }

  /** The volume as drawn (colour volumes as three components per voxel), every frame. */
  private drawnVolume: Volume | null = null;

  /** Frames of the volume (0 without one); of an OME-Zarr image, its `t` axis (one frame is read at a time). */
  get frames(): number {
    if (this.omeZarr) return this.omeZarr.frames;
    return this.drawnVolume ? volumeFrames(this.drawnVolume) : 0;
  }

  /** Streamlines a frame of these tract states draws: those shown, or in a draft the draft's cap (the fibre pass's rule). */
  tractsDrawn(states: readonly TractFrameState[]): number {
    return states.reduce((drawn, state) => drawn + tractsInFrame(state), 0);
  }

  /**
   * What a draft's tracts took of its segments: the simplified segments drawn over every layer, and
   * whether the draft's share left out tracts of some layer (`cut`).
   */
  draftSegmentsDrawn(states: readonly TractFrameState[]): { segments: number; cut: boolean } {
    let segments = 0;
    let cut = false;
    for (const state of states) {
      const fibres = this.tractLayers.find((layer) => layer.key === state.key)?.fibres;
      if (!state.draft || !fibres) continue;
      segments += fibres.simplifiedStarts[tractsInFrame(state)]! / 2;
      cut ||= state.draftTracts < state.tractsShown;
    }
    return { segments, cut };
  }

  /** Most bytes of GPU buffers one tract layer may take (`gpu-memory-budget`; 0 MB: automatic). */
  private gpuBudgetBytes = gpuBudgetBytes(0, deviceMemoryGiB());

  /** Sets `gpu-memory-budget` (MB, 0: automatic); a value that is not a size keeps the budget and fires `error`. */
  setGpuMemoryBudget(mb: number): void {
    if (!Number.isFinite(mb) || mb < 0) {
      this.host.dispatchEvent(layerError('tracts', { code: 'bad-attribute', message: `gpu-memory-budget: "${mb}" is not a size in MB (0 for the automatic budget); the budget stays ${(this.gpuBudgetBytes / 2 ** 20).toFixed(0)} MB.` }, { attribute: 'gpu-memory-budget' }));
      return;
    }
    const bytes = gpuBudgetBytes(mb, deviceMemoryGiB());
    if (bytes === this.gpuBudgetBytes) return;
    this.gpuBudgetBytes = bytes;
    for (const layer of this.tractLayers) layer.refit();
  }

  setFrame(frame: number): void {
    if (!Number.isInteger(frame) || frame < 0) {
      this.host.dispatchEvent(new CustomEvent('error', { detail: { layer: 'volume', url: '', code: 'bad-attribute', attribute: 'frame', message: `frame: "${frame}" is not a frame number (0, 1, 2, ...); the frame on show stays.` } }));
      return;
    }
    this.requestedFrame = frame;
    if (this.omeZarr) {
      this.readOmeZarrFrame();
      return;
    }
    const drawn = this.drawnVolume;
    if (!drawn || frame === this.shownFrame) return;
    if (frame >= volumeFrames(drawn)) {
      this.reportFrame(frame, volumeFrames(drawn), `frame ${this.shownFrame} stays`);
      return;
    }
    try {
      this.showFrame(this.volume, drawn, frame);
    } catch (error) {
      this.host.dispatchEvent(layerError('volume', error));
    }
  }

  private reportFrame(frame: number, frames: number, outcome: string): void {
    const detail: ErrorEventDetail = {
      layer: 'volume',
      url: '',
      code: 'bad-attribute',
      attribute: 'frame',
      message: `frame: ${frame} is past the last frame of this ${frames}-frame volume (${frames - 1}); ${outcome}.`,
    };
    this.host.dispatchEvent(new CustomEvent('error', { detail }));
  }

  /** Puts one frame of `volume` on the GPU and on show; if the GPU refuses it, what was on show stays. */
  private showFrame(volume: Volume | null, drawn: Volume | null, frame: number): void {
    const shown = drawn ? volumeFrame(drawn, frame) : null;
    const intensity = shown && shown.components === 3 ? colourIntensity(shown) : shown;
    const stats = intensity ? intensityStats(intensity) : null;
    // Upload first: if the GPU refuses it, the previous volume stays on screen.
    this.host.slot?.setVolume(shown);
    this.detail.clear();
    this.volume = volume;
    this.drawnVolume = drawn;
    this.shownVolume = shown;
    this.intensityVolume = intensity;
    this.shownFrame = volume ? frame : 0;
    this.volumeStats = stats;
    this.placeVolume();
    for (const overlay of this.overlays) overlay.baseChanged(shown);
    this.host.requestFrame();
  }

  /**
   * The `<bvv-volume>` children, in document order: new ones get an overlay (their attributes
   * applied, their file loaded), removed ones lose theirs (GPU data freed), moved ones are laid in their new order.
   */
  syncVolumeChildren(children: BvvVolume[]): void {
    const previous = new Map(this.overlays.map((overlay) => [overlay.element, overlay]));
    const next: OverlayLayer[] = [];
    for (const child of children) {
      let overlay = previous.get(child);
      if (overlay) previous.delete(child);
      else overlay = this.newOverlay(child);
      next.push(overlay);
    }
    for (const removed of previous.values()) removed.dispose();
    const same = sameItems(this.overlays, next);
    this.overlays = next;
    // Overlays are resampled into the volume's own grid: no detail region under them.
    if (next.length > 0) this.detail.drop();
    // Other children changed (a tract layer appended): the picture did not.
    if (!same) this.host.requestFrame();
  }

  /** A `<bvv-volume>` child's properties changed. */
  volumeChildChanged(child: BvvVolume, changed: string[]): void {
    this.overlays.find((overlay) => overlay.element === child)?.changed(changed);
    this.host.requestFrame();
  }

  /** This frame's overlays (none without a base volume). */
  overlayFrameStates(): OverlayFrameState[] {
    return this.overlays.map((overlay) => overlay.frameState(this.shownVolume)).filter((s): s is OverlayFrameState => s !== null);
  }

  /** The `<bvv-roi>` children, in document order: new ones get a region, removed ones lose theirs; the tract layers are selected anew. */
  syncRoiChildren(children: BvvRoi[]): void {
    const previous = new Map(this.regions.map((region) => [region.element, region]));
    const next: RegionLayer[] = [];
    // One selection for the whole change, not one per new region.
    this.syncingRegions = true;
    for (const child of children) {
      let region = previous.get(child);
      if (region) previous.delete(child);
      else region = new RegionLayer(this.childHost, this.loads, child, () => this.regionsChanged());
      next.push(region);
    }
    this.syncingRegions = false;
    for (const removed of previous.values()) removed.dispose();
    const changed = next.length !== this.regions.length || next.some((r, i) => r !== this.regions[i]);
    this.regions = next;
    if (changed) this.regionsChanged();
  }

  /** The regions whose shapes are drawn (spheres and boxes not hidden), for dragging by pointer. */
  grabbableRegions(): GrabbableRegion[] {
    return this.regions.flatMap((region) => {
      const shape = region.element.hidden ? null : region.meshShape();
      return shape ? [{ element: region.element, shape }] : [];
    });
  }

  /** The regions' shapes drawn this frame. */
  regionFrameStates(): MeshFrameState[] {
    return this.regions.map((region) => region.meshState()).filter((s): s is MeshFrameState => s !== null);
  }

  /** A `<bvv-roi>` child's properties changed. */
  roiChildChanged(child: BvvRoi, changed: string[]): void {
    this.regions.find((region) => region.element === child)?.changed(changed);
  }

  /** The streamlines of a tract layer (its `<bvv-tracts>` element, or null for the root's first) the regions select, ascending; null without that layer. */
  selectedStreamlines(element: Element | null): Uint32Array | null {
    const layer = this.tractLayerOf(element);
    if (!layer?.tracts) return null;
    const total = Math.max(0, layer.tracts.offsets.length - 1);
    const selection = this.currentSelection(layer);
    return selection ? selectedIndices(selection) : Uint32Array.from({ length: total }, (_, i) => i);
  }

  /** The regions' selection over every tract layer: streamlines selected and in all. */
  selectionCounts(): { selected: number; total: number } {
    let selected = 0;
    let total = 0;
    for (const layer of this.tractLayers) {
      if (!layer.tracts) continue;
      const count = Math.max(0, layer.tracts.offsets.length - 1);
      total += count;
      const mask = this.keptSelection(layer);
      selected += mask ? countSelected(mask) : count;
    }
    return { selected, total };
  }

  /** The name of an exported selection: the include regions' labels joined by "+", else "selection". */
  selectionName(layer: TractLayer): string {
    const id = layer.element?.id ?? '';
    const names = this.regions
      .filter((r) => r.spec.mode === 'include' && (!r.spec.target || r.spec.target === id))
      .map((r) => r.element.label.trim())
      .filter(Boolean);
    return names.length > 0 ? names.join('+') : 'selection';
  }

  /** The tract layer of a `<bvv-tracts>` element (null: the root's first). */
  tractLayerOf(element: Element | null): TractLayer | null {
    return this.tractLayers.find((l) => (element ? l.element === element : l.element === null)) ?? null;
  }

  private syncingRegions = false;

  private regionsChanged(): void {
    if (this.syncingRegions) return;
    const ids = new Set(this.childTracts.map((layer) => layer.element?.id).filter(Boolean));
    for (const region of this.regions) {
      const target = region.spec.target;
      if (target && !ids.has(target) && this.reportedTargets.get(region) !== target) {
        this.reportedTargets.set(region, target);
        region.report('bad-attribute', `target: no <bvv-tracts id="${target}"> in this viewer; the region applies to no layer.`, 'target');
      }
    }
    for (const layer of this.tractLayers) layer.reselect();
    // A selection now computed in the parse worker draws the frame when it arrives (in a tenth of the
    // time of a large frame): drawing now would show the old selection, then draw it all again.
    if (this.pendingSelections.size === 0) this.host.requestFrame();
  }

  /** The regions that apply to a tract layer now, and the key of what a selection of them is computed from. */
  private selectionInputs(layer: TractLayer): { regions: Region[]; key: string } {
    const id = layer.element?.id ?? '';
    const applying = this.regions.filter((r) => !r.spec.target || r.spec.target === id);
    const regions = applying.map((r) => r.region()).filter((r): r is Region => r !== null);
    return { regions, key: `${applying.map((r) => `${r.id}.${r.version}`).join(' ')}|${placementKey(layer.style)}` };
  }

  /**
   * The regions' selection of a tract layer's tracts, computed again only when a region that applies
   * to the layer, the tracts or their placement change (the same array otherwise); fires `selection` when computed.
   * On the GPU it is there at once; on the CPU it is computed in the parse worker and this returns what
   * is on show until it arrives (the last selection of the same tracts, else none selected), and the
   * layer takes the new one then (reselect). renderComplete waits for it.
   */
  private selectionFor(layer: TractLayer, tracts: Tractogram): Uint8Array | null {
    const { regions, key } = this.selectionInputs(layer);
    const cached = this.selections.get(layer);
    if (cached && cached.tracts === tracts && cached.key === key) return cached.mask;
    if (regions.length === 0) return this.settleSelection(layer, tracts, key, null);
    const device = testHooks.gpuSelection;
    const gpu = device === 'cpu' ? null : this.host.slot?.selectStreamlines(layer.key, { points: this.worldPointsOf(layer, tracts), offsets: tracts.offsets }, regions, device === 'gpu');
    if (gpu) return this.settleSelection(layer, tracts, key, gpu);
    return this.selectOffPage(layer, tracts, key, regions, cached?.tracts === tracts ? cached.mask : null);
  }

  /** Keeps a selection just computed and fires `selection` (not when it stays "every streamline"). */
  private settleSelection(layer: TractLayer, tracts: Tractogram, key: string, mask: Uint8Array | null): Uint8Array | null {
    const cached = this.selections.get(layer);
    this.selections.set(layer, { tracts, key, mask });
    if (mask || cached?.mask) {
      const total = Math.max(0, tracts.offsets.length - 1);
      const selected = mask ? countSelected(mask) : total;
      const detail: SelectionEventDetail = { target: layer.element ?? this.host.viewer, selected, total };
      this.host.dispatchEvent(new CustomEvent('selection', { detail }));
    }
    return mask;
  }

  /** Each tract layer's selection being computed off the page: what for, and what is on show meanwhile. */
  private readonly pendingSelections = new Map<TractLayer, PendingSelection>();

  /**
   * Starts the selection in the parse worker (one at a time a layer: a change while one runs is
   * evaluated after it, the result in between dropped) and returns what shows meanwhile: `previous`
   * (the same tracts' last selection), or none selected for tracts not yet selected.
   */
  private selectOffPage(layer: TractLayer, tracts: Tractogram, key: string, regions: Region[], previous: Uint8Array | null): Uint8Array | null {
    const running = this.pendingSelections.get(layer);
    if (running) {
      if (running.tracts !== tracts || running.key !== key) running.stale = true;
      return running.tracts === tracts ? running.showing : previous ?? new Uint8Array(Math.max(0, tracts.offsets.length - 1));
    }
    const showing = previous ?? new Uint8Array(Math.max(0, tracts.offsets.length - 1));
    const pending: PendingSelection = { tracts, key, regions, showing, stale: false, settled: false };
    this.pendingSelections.set(layer, pending);
    this.loads.beginLoad();
    void selectOffPage(layer, tracts, layer.style, regions)
      .then((mask) => {
        if (pending.stale || pending.settled) return;
        // Settled before the event, so a listener reading the selection gets this one, not a second evaluation.
        pending.settled = true;
        this.settleSelection(layer, tracts, key, mask);
      })
      .catch((error: unknown) => {
        // The page's own evaluation threw: nothing a region can mend; the selection stays as shown.
        console.error('brain-volume-viewer: the regions\' selection failed', error);
      })
      .finally(() => {
        this.pendingSelections.delete(layer);
        // The layer takes the selection now kept, or starts one for what changed meanwhile (before the load ends, so renderComplete keeps waiting).
        if (this.tractLayers.includes(layer)) layer.reselect();
        // The frame regionsChanged left to this (also when the selection failed or stayed the same).
        this.host.requestFrame();
        this.loads.endLoad();
      });
    return showing;
  }

  /** A tract layer's selection now: one being computed off the page is computed here at once (`selectedStreamlines` must not read a stale one). */
  private currentSelection(layer: TractLayer): Uint8Array | null {
    const pending = this.pendingSelections.get(layer);
    if (pending && layer.tracts && !pending.settled) {
      const { regions, key } = this.selectionInputs(layer);
      const tracts = layer.tracts;
      pending.settled = true;
      this.settleSelection(layer, tracts, key, regions.length > 0 ? regionSelection({ points: placedPoints(tracts.points, layer.style), offsets: tracts.offsets }, regions) : null);
      layer.reselect();
      return this.keptSelection(layer, key);
    }
    return this.keptSelection(layer);
  }

  /**
   * The selection last computed for the layer's tracts and regions as they are now (it reaches the layer
   * at its next reselect), else what the layer shows.
   */
  private keptSelection(layer: TractLayer, key = this.selectionInputs(layer).key): Uint8Array | null {
    const kept = this.selections.get(layer);
    return kept && kept.tracts === layer.tracts && kept.key === key ? kept.mask : layer.selection;
  }

  /** Each tract layer's points in world mm as last computed, with the placement they were for (the GPU keeps its copy while they stay the same array). */
  private readonly worldPointCache = new WeakMap<TractLayer, { tracts: Tractogram; placement: string; points: Float32Array }>();

  private worldPointsOf(layer: TractLayer, tracts: Tractogram): Float32Array {
    const placement = placementKey(layer.style);
    const cached = this.worldPointCache.get(layer);
    if (cached?.tracts === tracts && cached.placement === placement) return cached.points;
    const points = placedPoints(tracts.points, layer.style);
    this.worldPointCache.set(layer, { tracts, placement, points });
    return points;
  }

  /** The overlays shown at a world point (for pickAt). */
  overlaysAt(rasMm: readonly number[]): OverlayPick[] {
    if (!this.shownVolume) return [];
    return this.overlays.map((overlay) => overlay.pickAt(rasMm, this.transforms.volume)).filter((p): p is OverlayPick => p !== null);
  }

  private newOverlay(element: BvvVolume): OverlayLayer {
    return new OverlayLayer(this.childHost, this.loads, `overlay:${this.nextOverlayKey++}`, element);
  }

  /** Every tract layer, in drawing order: the root's implicit ones, then the children's. */
  get tractLayers(): TractLayer[] {
    return [...this.rootTracts, ...this.childTracts];
  }

  /** The tracts of the root's first implicit layer (the `tractogram` property). */
  get tracts(): Tractogram | null {
    return this.rootTracts[0]?.tracts ?? null;
  }

  private newTractLayer(element: BvvTracts | null): TractLayer {
    const key = element ? `tracts:child:${this.nextTractKey++}` : `tracts:root:${this.nextTractKey++}`;
    return new TractLayer(this.childHost, this.loads, key, element, (layer, problem) => this.reportTractProblem(layer, problem));
  }

  private reportTractProblem(layer: TractLayer, problem: TractLayerProblem): void {
    // The root's layers take their style from `tract-*` attributes: name those in the event.
    const named = layer.element ? problem : { ...problem, attribute: rootTractAttributeName(problem.attribute) };
    this.host.dispatchEvent(new CustomEvent('error', { detail: tractProblemDetail(layer, named) }));
  }

  /**
   * The root's `tracts` attribute (one implicit layer per URL) or `tractogram` property (one layer
   * of that data, or one per element of an array); null removes them all.
   */
  setRootTracts(source: LayerSource<Tractogram> | readonly LayerSource<Tractogram>[] | null): void {
    const sources = typeof source === 'string' ? splitUrls(source) : source === null ? [] : isSourceList(source) ? [...source] : [source];
    while (this.rootTracts.length > sources.length) this.rootTracts.pop()!.dispose();
    while (this.rootTracts.length < sources.length) {
      const layer = this.newTractLayer(null);
      layer.setStyle(this.rootTractStyle);
      this.rootTracts.push(layer);
    }
    sources.forEach((s, i) => this.rootTracts[i]!.load(s));
    this.host.requestFrame();
  }

  /** Stops the root tract layers' running loads (the attribute was removed); what is on show stays. */
  abortRootTracts(): void {
    for (const layer of this.rootTracts) layer.abort();
  }

  /** The root's `tract-*` attributes changed (by their `<bvv-tracts>` names): every implicit layer takes them; a bad value is reported once. */
  setRootTractAttributes(values: Record<string, unknown>): void {
    const { style, problems } = applyTractAttributes(this.rootTractStyle, values);
    for (const problem of problems) {
      const detail: ErrorEventDetail = {
        layer: 'tracts',
        url: '',
        code: 'bad-attribute',
        attribute: rootTractAttributeName(problem.attribute),
        message: `${problem.message.replace(/^[\w-]+/, rootTractAttributeName(problem.attribute))}; the previous value stays.`,
      };
      this.host.dispatchEvent(new CustomEvent('error', { detail }));
    }
    this.rootTractStyle = style;
    for (const layer of this.rootTracts) layer.setStyle(style);
    this.host.requestFrame();
  }

  /**
   * The `<bvv-tracts>` children, in document order: new ones get a layer (their attributes applied,
   * their file or data loaded), removed ones lose theirs (GPU buffers freed), moved ones are redrawn
   * in their new order.
   */
  syncTractChildren(children: BvvTracts[]): void {
    const previous = new Map(this.childTracts.map((layer) => [layer.element!, layer]));
    const next: TractLayer[] = [];
    for (const child of children) {
      let layer = previous.get(child);
      if (layer) previous.delete(child);
      else {
        layer = this.newTractLayer(child);
        layer.applyAttributes(childTractAttributes(child));
        const data = child.takeAssignedData();
        if (data !== null) layer.load(data);
        else if (child.src) layer.loadUrl(child.src);
      }
      next.push(layer);
    }
    const drawnBefore = this.childTracts.filter((layer) => layer.fibres);
    for (const removed of previous.values()) {
      removed.dispose();
      removed.element!.showing(null, null);
    }
    this.childTracts = next;
    // Layers that show nothing yet (still loading) change nothing on screen when they come.
    if (!sameItems(drawnBefore, next.filter((layer) => layer.fibres))) this.host.requestFrame();
  }

  /** A `<bvv-tracts>` child's properties changed (camelCase names; 'data' for assigned data). */
  tractChildChanged(child: BvvTracts, changed: string[]): void {
    const layer = this.childTracts.find((l) => l.element === child);
    if (!layer) return;
    const values = childTractAttributes(child);
    const styled: Record<string, unknown> = {};
    for (const property of changed) {
      const attribute = TRACT_CHILD_PROPERTIES[property];
      if (attribute) styled[attribute] = values[attribute];
    }
    if (Object.keys(styled).length > 0) layer.applyAttributes(styled);
    if (changed.includes('data')) {
      const data = child.takeAssignedData();
      if (data !== null) layer.load(data);
    } else if (changed.includes('src')) {
      if (child.src) layer.loadUrl(child.src);
      else layer.abort();
    }
    // NOTE: no frame asked here: a style change asks for one in TractLayer.setStyle, new tracts in setTracts.
  }

  /**
   * This frame's tract layers (`saturation`: see TractLayer.frameState). In a draft of `draftSegments`
   * segments (null: not a draft), each layer drawn gets an equal share of them.
   */
  tractFrameStates(hideTracts: boolean, fullDetail: boolean, draftSegments: number | null, saturation: ((box: { min: number[]; max: number[] }) => number) | null = null): TractFrameState[] {
    const drawn = this.tractLayers
      .map((layer) => ({ layer, state: layer.frameState(hideTracts, fullDetail, draftSegments !== null, saturation) }))
      .filter((d): d is { layer: TractLayer; state: TractFrameState } => d.state !== null);
    if (draftSegments !== null) {
      const share = draftSegments / drawn.length;
      for (const { layer, state } of drawn) state.draftTracts = draftTracts(layer.fibres!, share);
    }
    return drawn.map((d) => d.state);
  }

  setSurfaces(surfaces: Surface[], overlays: Float32Array[]): void {
    const meshes = this.meshes;
    const previous = { surfaces: meshes.surfaces, overlays: meshes.overlays };
    meshes.surfaces = surfaces;
    meshes.overlays = overlays;
    try {
      for (const [key, geometry] of meshes.surfaceMeshes(this.surfaceMeshCount)) this.host.slot?.setMesh(key, geometry);
      this.surfaceMeshCount = surfaces.length;
    } catch (error) {
      // An overlay that does not fit its surface: keep what was there.
      meshes.surfaces = previous.surfaces;
      meshes.overlays = previous.overlays;
      throw error;
    }
    this.host.requestFrame();
  }

  setNetwork(network: Network | null): void {
    this.meshes.network = network;
    this.host.slot?.setMesh(MeshLayers.networkKey, this.meshes.networkMesh());
    this.host.requestFrame();
  }

  /**
   * Bytes this element fetched itself are its own and may be handed to the parse worker outright;
   * bytes from the page (data properties) or from its `fetchBytes` hook (which may keep them) are not.
   */
  private ownsBytes(urls: string[]): boolean {
    return urls[0] !== '' && !this.host.fetchBytes;
  }

  /**
   * Parses a `*-transform` attribute; a malformed or singular one fires `error` (code
   * `bad-attribute`) and keeps the last good one.
   */
  setTransform(layer: TransformedLayer, text: string): void {
    try {
      this.transforms[layer] = parseTransform(text);
    } catch (error) {
      const detail: ErrorEventDetail = {
        layer: layer as LayerName,
        url: '',
        code: 'bad-attribute',
        attribute: `${layer}-transform`,
        message: `${layer}-transform: ${(error as Error).message}; the previous transform stays.`,
      };
      this.host.dispatchEvent(new CustomEvent('error', { detail }));
    }
    if (layer === 'volume') {
      this.placeVolume();
      for (const region of this.regions) region.placementChanged();
    }
    this.host.requestFrame();
  }

  /**
   * Puts every layer's data on a new GPU slot (a new renderer, or after the element came back). A
   * layer the new slot cannot hold (a volume larger than a lowered `max-mosaic-size`) fires `error`
   * on its layer and is left off the GPU; the data stays, and the rest of the scene is drawn.
   */
  uploadAll(slot: ViewerSlot): void {
    this.uploadOrReport('volume', () => slot.setVolume(this.detail.shown?.volume ?? this.shownVolume));
    this.uploadOrReport('tracts', () => {
      for (const layer of this.tractLayers) layer.upload(slot);
    });
    this.uploadOrReport('surfaces', () => {
      for (const [key, geometry] of this.meshes.surfaceMeshes(0)) slot.setMesh(key, geometry);
    });
    this.uploadOrReport('regions', () => {
      for (const region of this.regions) region.uploadShape(slot);
    });
    this.uploadOrReport('network', () => slot.setMesh(MeshLayers.networkKey, this.meshes.networkMesh()));
    for (const overlay of this.overlays) this.uploadOrReport('volume', () => overlay.upload(slot), overlay.element);
  }

  private uploadOrReport(layer: LayerName, upload: () => void, target?: Element): void {
    try {
      upload();
    } catch (error) {
      const detail: ErrorEventDetail = { layer, url: '', code: errorCode(error), message: error instanceof Error ? error.message : String(error) };
      if (target) detail.target = target;
      this.host.dispatchEvent(new CustomEvent('error', { detail }));
    }
  }

  /** The scene of `frame` as the picker reads it (src/scene/picking.ts); root tract layers' target is `viewer`. */
  pickScene(frame: FrameState, viewer: Element): PickScene {
    const layers = new Map(this.tractLayers.map((layer) => [layer.key, layer]));
    const tracts: PickTracts[] = [];
    for (const state of frame.tracts) {
      const layer = layers.get(state.key);
      if (layer?.fibres && layer.tracts) {
        const selected = state.style.unselected === 'hide' ? layer.selection : null;
        tracts.push({ state, tracts: layer.tracts, geometry: layer.fibres, colouring: state.style.threshold ? layer.scalarColouring() : null, target: layer.element ?? viewer, selected });
      }
    }
    const meshes = this.meshes;
    const surfaces: PickScene['surfaces'] = [];
    let network: PickScene['network'] = null;
    for (const state of frame.meshes) {
      if (state.opacity <= 0 || state.kind === 'regions') continue;
      if (state.kind === 'network') {
        if (meshes.network) network = { state, network: meshes.network };
        continue;
      }
      const surface = meshes.surfaces[state.index];
      if (surface) surfaces.push({ state, surface, overlay: meshes.overlays[state.index] ?? null, index: state.index });
    }
    return {
      frame,
      // The volume's own data where it sits (a detail region on show is the GPU's alone).
      volume: this.intensityVolume && frame.sliceSource && this.volumePlacement ? { data: this.intensityVolume, frame: { ...frame.sliceSource, space: this.volumePlacement } } : null,
      volumeShown: frame.volume !== null,
      tracts,
      surfaces,
      network,
      viewer,
    };
  }

  /** What the camera frames: the volume, else the tracts, else the surfaces and network, else `empty`. */
  bounds(meshSettings: MeshLayerSettings, empty: SceneBounds): SceneBounds {
    if (this.volumePlacement) return this.volumePlacement.bounds;
    return tractLayersBounds(this.tractLayers) ?? this.meshes.bounds(meshSettings) ?? empty;
  }

  private placeVolume(): void {
    const volume = this.shownVolume;
    this.volumePlacement = volume ? volumeSpace(volume.dims, composeAffine(this.transforms.volume, volume.affine)) : null;
    const region = this.detail.shown?.volume;
    this.detailPlacement = region && volume ? volumeSpace(region.dims, composeAffine(this.transforms.volume, region.affine)) : null;
  }

  /** Where the GPU's volume texture sits: the detail region's cube while one is on show, else the volume's. */
  get drawnPlacement(): VolumeSpace | null {
    return this.detailPlacement ?? this.volumePlacement;
  }

  /** The detail region on show: the level and voxel box of the OME-Zarr image read, or null. */
  get detailRegion(): { level: number; box: { min: number[]; max: number[] } } | null {
    const shown = this.detail.shown;
    return shown ? { level: shown.levelIndex, box: { min: [...shown.box.min], max: [...shown.box.max] } } : null;
  }

  /**
   * A full frame was drawn with `worldToClip`: for an OME-Zarr volume whose finest level does not fit
   * whole, the detail region that view needs is read (or the one on show kept, or dropped when the view
   * left it). Not with overlays (they are resampled into the volume's own grid).
   */
  viewSettled(worldToClip: mat4, nearMm: number): void {
    const placement = this.volumePlacement;
    const base = this.shownVolume;
    // Not while the volume loads (a coarse level on show, the final one coming) or a frame is read.
    if (!this.omeZarr || !placement || !base || this.overlays.length > 0 || this.loaders.volume.running) {
      if (this.detail.shown && this.overlays.length > 0) this.detail.drop();
      return;
    }
    this.detail.viewSettled(this.omeZarr, base, mat4.multiply(mat4.create(), worldToClip, placement.textureToWorld), nearMm);
  }

  /** Puts a detail region on the GPU (null: the volume again); if the GPU refuses a region, the volume stays. */
  private showDetail(region: ShownDetail | null): void {
    this.host.slot?.setVolume(region ? region.volume : this.shownVolume);
    const volume = region?.volume;
    this.detailPlacement = volume ? volumeSpace(volume.dims, composeAffine(this.transforms.volume, volume.affine)) : null;
    this.host.requestFrame();
  }
}

/** The `<bvv-tracts>` attribute names of the root's `tract-*` attributes, and back. */
const ROOT_TRACT_ATTRIBUTES: Readonly<Record<string, string>> = {
  color: 'tract-color',
  colormap: 'tract-colormap',
  range: 'tract-range',
  threshold: 'tract-threshold',
  opacity: 'tract-opacity',
  shape: 'tract-shape',
  width: 'tract-width',
  radius: 'tract-radius',
  lighting: 'tract-lighting',
  endpoints: 'tract-endpoints',
  fraction: 'tract-fraction',
  'max-tracts': 'max-tracts',
  'min-length': 'min-tract-length',
  offset: 'tract-offset',
  transform: 'tracts-transform',
  groups: 'tract-groups',
};

/** The root attribute that sets a `<bvv-tracts>` attribute of the implicit layers. */
function rootTractAttributeName(attribute: string): string {
  return ROOT_TRACT_ATTRIBUTES[attribute] ?? attribute;
}

/** `<bvv-tracts>` properties and the attributes (the style's names) they carry. */
const TRACT_CHILD_PROPERTIES: Readonly<Record<string, string>> = {
  color: 'color',
  colormap: 'colormap',
  range: 'range',
  threshold: 'threshold',
  opacity: 'opacity',
  shape: 'shape',
  width: 'width',
  radius: 'radius',
  lighting: 'lighting',
  endpoints: 'endpoints',
  fraction: 'fraction',
  maxTracts: 'max-tracts',
  minLength: 'min-length',
  offset: 'offset',
  transform: 'transform',
  groups: 'groups',
  hidden: 'hidden',
  unselected: 'unselected',
};

/** Every style attribute of a `<bvv-tracts>` child, by attribute name. */
function childTractAttributes(child: BvvTracts): Record<string, unknown> {
  const values: Record<string, unknown> = {};
  for (const [property, attribute] of Object.entries(TRACT_CHILD_PROPERTIES)) {
    const value = (child as unknown as Record<string, unknown>)[property];
    values[attribute] = property === 'maxTracts' && value === 0 ? '' : value;
  }
  return values;
}

/** An array of tract sources (a parsed Tractogram, a typed array or a Blob is one source). */
function isSourceList(source: LayerSource<Tractogram> | readonly LayerSource<Tractogram>[]): source is readonly LayerSource<Tractogram>[] {
  return Array.isArray(source);
}

/** A selection being computed off the page for a tract layer. */
interface PendingSelection {
  tracts: Tractogram;
  key: string;
  regions: Region[];
  /** What the layer shows until it arrives. */
  showing: Uint8Array | null;
  /** The regions, tracts or placement changed since it started: its answer is dropped. */
  stale: boolean;
  /** Computed on the page meanwhile (`currentSelection`): its answer is dropped. */
  settled: boolean;
}

/** A tract layer's placement (transform and offset) as a cache key. */
function placementKey(style: TractLayerStyle): string {
  return `${style.transform ? Array.from(style.transform).join(',') : ''}|${style.offsetMm.join(',')}`;
}

/** The same items in the same order. */
function sameItems<T>(a: readonly T[], b: readonly T[]): boolean {
  return a.length === b.length && a.every((item, i) => item === b[i]);
}
