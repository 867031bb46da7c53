import { UNBOUNDED } from '../loaders/size-guard.js';
import type { ErrorEventDetail } from '../events.js';
import type { BvvTracts, TractLayerSummary } from '../layers/bvv-tracts.js';
import { parseStreamlineWeights, parseTsf } from '../loaders/index.js';
import type { Tractogram } from '../loaders/types.js';
import { dropSelectionSet, parseTractsOffPage, streamTractsOffPage } from '../parse/client.js';
import type { PackedTracts } from '../parse/protocol.js';
import type { TractFrameState } from '../render/frame-state.js';
import type { StagedFibres, ViewerSlot } from '../render/viewer-slot.js';
import { mat4 } from 'gl-matrix';
import { boundsOfBox, mappedBox } from '../scene/volume-space.js';
import type { SceneBounds } from '../scene/camera.js';
import { lengthSums, saturatedTracts, tractsShown, type FibreGeometry, type TractColouring } from '../tracts/fibre-geometry.js';
import {
  DEFAULT_TRACT_STYLE,
  applyTractAttributes,
  packingOf,
  samePacking,
  type StyleProblem,
  type TractLayerStyle,
  type TractPacking,
} from '../tracts/tract-layer-style.js';
import { packTracts, parseGroupList, resolveTractStyle, type ScalarFiles, type StyleIssue } from '../tracts/tract-style.js';
import { fibreGpuBytes, geometryPrefix, tractsWithinBudget } from '../tracts/gpu-budget.js';
import { LayerLoader, requestInitOf, type LayerLoaderHost, type LoadTask, type LoadTracker, type StreamContext } from './layer-loader.js';
import { readTrxUrl } from '../net/trx-range.js';
import type { LayerSource } from '../types.js';

/** What tract layers need from the viewer. */
export interface TractLayersHost extends LayerLoaderHost {
  readonly slot: ViewerSlot | null;
  requestFrame(): void;
  /**
   * The first streamlines of a file still downloading came: a quick draft of them now, the full frame
   * after it. Settles once the next frame is finished (or the viewer left the page).
   */
  requestPreview(): Promise<void>;
  /** The element owns these bytes (it fetched them): they may be handed to the parse worker outright. */
  ownsBytes(urls: string[]): boolean;
  /** The regions' selection of this layer's tracts (1 = shown), or null when no region applies. */
  selectionFor(layer: TractLayer, tracts: Tractogram): Uint8Array | null;
  /** Most bytes of GPU buffers a tract layer may take (`gpu-memory-budget`). */
  readonly gpuBudgetBytes: number;
}

/** What the GPU memory budget did to a layer: the tracts kept of those packed, and the bytes they take. */
export interface BudgetFit {
  kept: number;
  of: number;
  gpuBytes: number;
  /** The budget counted WebGL2's texture copy for pulled segments (wide lines, tubes). */
  pulled: boolean;
  /** The budget it was cut to, bytes. */
  budget: number;
}

/** A `bad-attribute` or packing problem, reported on the layer's element (or the viewer for the root layers). */
export interface TractLayerProblem extends StyleProblem {
  code: 'bad-attribute' | StyleIssue['code'];
}

/**
 * One tractogram on show: the root's implicit layers (one per URL of `tracts`, or the `tractogram`
 * property) and each `<bvv-tracts>` child. It loads its file (parsed and packed in the parse worker),
 * the weights or TSF file its colour names, keeps the tracts and the style its attributes ask for,
 * packs again when the packed part of the style changes, and puts the buffers on the GPU under `key`.
 */
export class TractLayer {
  style: TractLayerStyle = DEFAULT_TRACT_STYLE;
  tracts: Tractogram | null = null;
  /** The packed summary (box, counts, lengths, hashes); the packed arrays live on the GPU. */
  fibres: FibreGeometry | null = null;
  /** The regions' selection on the GPU as a byte per vertex (null: every streamline). */
  selection: Uint8Array | null = null;
  /** What the buffers on the GPU were packed with. */
  private packed: TractPacking | null = null;
  /** How the packed tracts fitted the GPU memory budget (null: no tracts). */
  fit: BudgetFit | null = null;
  private files: ScalarFiles = {};
  /** The weights or TSF URL loaded (or loading) for the colour. */
  private scalarUrl = '';
  readonly loader: LayerLoader<Tractogram>;
  private readonly scalarLoader: LayerLoader<ScalarFiles>;
  /** Tracts packed together with parsing (in the parse worker), with the packing they got. */
  private readonly prepacked = new WeakMap<Tractogram, { geometry: FibreGeometry; problems: StyleIssue[]; packing: TractPacking; staged?: StagedFibres }>();
  /** The whole file's packed tracts, uploaded ahead of its tractogram (their arrays gone), until setTracts shows them. */
  private staged: StagedFibres | null = null;

  constructor(
    private readonly host: TractLayersHost,
    loads: LoadTracker,
    /** GPU slot key. */
    readonly key: string,
    /** The `<bvv-tracts>` element, or null for the root's implicit layers. */
    readonly element: BvvTracts | null,
    /** Reports problems (bad attribute values, unknown names, mismatched files). */
    private readonly report: (layer: TractLayer, problem: TractLayerProblem) => void,
  ) {
    const target = element ?? undefined;
    this.loader = new LayerLoader<Tractogram>(host, loads, {
      layer: 'tracts',
      target,
      inflatesItself: true,
      isParsed: isTractogram,
      parse: async ([bytes], urls) => {
        const packing = this.packing();
        let staged: StagedFibres | null = null;
        try {
          const packed = await parseTractsOffPage(bytes!, packing, host.ownsBytes(urls), (ahead) => (staged = this.stage(ahead, packing)));
          return this.keepPacked(packed, packing, staged);
        } catch (error) {
          this.dropStaged(staged);
          throw error;
        }
      },
      streamParse: (chunks, context) => this.streamTracts(chunks, context),
      loadsItself: (url) => this.groupReadTask(url),
      apply: (tracts) => this.setTracts(tracts),
    });
    this.scalarLoader = new LayerLoader<ScalarFiles>(host, loads, {
      layer: 'tracts',
      target,
      isParsed: (_value): _value is ScalarFiles => false,
      // Weights and TSF files declare no byte size: a gzip stream of one is bounded by the cap alone.
      sizeGuard: () => UNBOUNDED,
      parse: ([bytes]) => (this.style.colour.mode === 'scalar' && this.style.colour.source === 'tsf' ? { tsf: parseTsf(bytes!) } : { weights: parseStreamlineWeights(bytes!) }),
      apply: (files) => {
        this.files = files;
        this.repackIfNeeded(true);
      },
    });
  }

  /** A label for messages and the controls: the element's `label`, else its file name. */
  get label(): string {
    const named = this.element?.label?.trim();
    if (named) return named;
    const src = this.element?.src ?? '';
    return src ? (src.split(/[/?#]/).filter(Boolean).pop() ?? src) : '';
  }

  /**
   * Applies attribute values (the `<bvv-tracts>` names) to the style: bad ones are reported and
   * leave their attribute as it was. Packs again when colours or groups change, and loads the
   * weights or TSF file a new colour names.
   */
  applyAttributes(values: Record<string, unknown>): void {
    const { style, problems } = applyTractAttributes(this.style, values);
    for (const problem of problems) this.report(this, { code: 'bad-attribute', attribute: problem.attribute, message: problem.message });
    this.setStyle(style);
  }

  /** Takes a style (parsed already): packs again when colours or groups change, loads a weights or TSF file a new colour names. */
  setStyle(style: TractLayerStyle): void {
    this.style = style;
    const colour = style.colour;
    const scalarUrl = colour.mode === 'scalar' && (colour.source === 'weights' || colour.source === 'tsf') ? `${colour.source}:${colour.name}` : '';
    if (scalarUrl !== this.scalarUrl) {
      this.scalarUrl = scalarUrl;
      this.files = {};
      this.scalarLoader.abort();
      if (scalarUrl && colour.mode === 'scalar') void this.scalarLoader.load(colour.name);
    }
    // Tracts read for their groups alone hold no others: other groups (or a dpv colour) read the file again.
    const wanted = this.requestedUrl ? this.groupReadOf(this.requestedUrl) : null;
    if (this.groupRead && this.requestedUrl && this.groupsRead !== (wanted ? wanted.join(' ') : null)) {
      this.load(this.requestedUrl);
      return;
    }
    this.repackIfNeeded(false);
    this.refit();
    // A new placement (transform, offset) moves the tracts against the regions.
    this.reselect();
    // A layer with nothing on show yet (its file still loading) looks the same in any style.
    if (this.fibres) this.host.requestFrame();
  }

  /**
   * Parses and packs a download as it arrives (in the parse worker), showing the streamlines received
   * so far now and then. Packed while the style stays as it was; a file that fails after a partial
   * picture brings the tracts shown before it back.
   */
  private async streamTracts(chunks: AsyncIterable<Uint8Array>, context: StreamContext): Promise<Tractogram> {
    const packing = this.packing();
    const before = this.tracts;
    let partial = false;
    let staged: StagedFibres | null = null;
    try {
      const packed = await streamTractsOffPage(
        chunks,
        packing,
        {
          onPartial: ({ tracts, geometry }) => {
            if (context.signal.aborted || !samePacking(packing, packingOf(this.style))) return;
            const first = !partial;
            partial = true;
            // NOTE: no problems are reported for a partial picture: a colour naming TRX values that
            // only the end of the file holds is checked on the whole file.
            this.prepacked.set(tracts, { geometry, problems: [], packing });
            // The first picture holds the download and its parsing until it is drawn.
            return this.setTracts(tracts, first);
          },
          onProgress: (count) => context.streamlines(count),
          expectedBytes: () => context.expectedBytes(),
          onGeometry: (geometry) => (staged = this.stage(geometry, packing, context.signal)),
        },
        context.signal,
      );
      return this.keepPacked(packed, packing, staged);
    } catch (error) {
      this.dropStaged(staged);
      if (partial && !context.signal.aborted) this.setTracts(before);
      throw error;
    }
  }

  /**
   * The whole file's packed tracts came ahead of their tractogram: when they will be shown as they
   * are (the style packs the same, they fit the budget uncut), they go on the GPU now and their arrays
   * are freed, so the page never holds them and the tractogram at once.
   */
  private stage(geometry: FibreGeometry, packing: TractPacking, signal?: AbortSignal): StagedFibres | null {
    this.discardStaged();
    const slot = this.host.slot;
    if (signal?.aborted || !slot || !samePacking(packing, packingOf(this.style)) || !this.showsAsPacked(geometry)) return null;
    this.staged = slot.stageFibres(geometry);
    if (this.staged) {
      releasePackedArrays(geometry);
      arraysReleased.add(geometry);
      tractStaging.staged++;
    }
    return this.staged;
  }

  private discardStaged(): void {
    this.staged?.discard();
    this.staged = null;
  }

  /** The staging of a load that failed, if it is still the layer's. */
  private dropStaged(staged: StagedFibres | null): void {
    if (staged && staged === this.staged) this.discardStaged();
  }

  /** Keeps a load's packed tracts (and their staging, if it is still the layer's) for setTracts; the tracts. */
  private keepPacked({ tracts, geometry, problems }: PackedTracts, packing: TractPacking, staged: StagedFibres | null): Tractogram {
    this.prepacked.set(tracts, { geometry, problems, packing, ...(staged && staged === this.staged ? { staged } : {}) });
    return tracts;
  }

  /** Packed tracts the budget keeps whole, as they are: withinBudget gives them back without reading their arrays. */
  private showsAsPacked(geometry: FibreGeometry): boolean {
    return !this.cutToOtherBudget(geometry) && tractsWithinBudget(geometry, this.host.gpuBudgetBytes, pullsSegments(this.style)) >= geometry.tractCount;
  }

  /** Tracts cut where they were packed to another budget (or shape) than the layer's now: packed again to be shown. */
  private cutToOtherBudget(geometry: FibreGeometry): boolean {
    const cut = geometry.budgetCut;
    return cut !== undefined && (cut.budget.bytes !== this.host.gpuBudgetBytes || cut.budget.pulled !== pullsSegments(this.style));
  }

  /** How the tracts on show were read when only their `groups` were (null: the whole file, or tracts handed over). */
  private groupRead: NonNullable<TractLayerSummary['groupRead']> | null = null;
  /** How each tractogram read for its groups alone was read. */
  private readonly groupReads = new WeakMap<Tractogram, NonNullable<TractLayerSummary['groupRead']>>();
  /** The groups the last load started reads alone: null for a whole file. */
  private groupsRead: string | null = null;

  /**
   * The groups a load of `url` reads alone, or null for the whole file: a TRX URL with `groups` set.
   * Not with a `fetchBytes` hook (it hands over whole files) or a `dpv:` colour (per-point arrays are
   * not read by ranges).
   */
  private groupReadOf(url: string): string[] | null {
    const groups = parseGroupList(this.style.groups);
    const colour = this.style.colour;
    if (groups.length === 0 || !/\.trx$/i.test(url.split(/[?#]/)[0]!) || this.host.fetchBytes || (colour.mode === 'scalar' && colour.source === 'dpv')) return null;
    return groups;
  }

  /**
   * A TRX URL with `groups`: only those groups' streamlines are read, by HTTP range requests where the
   * server serves them (readTrxUrl: the directory, header, offsets, dps and groups first, then those
   * streamlines' positions), else from one streamed download.
   */
  private groupReadTask(url: string): LoadTask<Tractogram> | null {
    const groups = this.groupReadOf(url);
    this.groupsRead = groups ? groups.join(' ') : null;
    if (!groups) return null;
    return async (step) => {
      const requestInit = requestInitOf(this.host);
      const result = await readTrxUrl(url, {
        selection: { groups },
        signal: step.signal,
        ...(requestInit ? { requestInit } : {}),
        onProgress: (bytes, streamlines) => step.progress(bytes, 0, undefined, streamlines),
      });
      const { via, bytesFetched, requests, fileBytes, fileStreamlines } = result;
      const tracts: Tractogram = result.selection ? { ...result.tractogram, fileIndices: result.selection } : result.tractogram;
      this.groupReads.set(tracts, { via, bytesFetched, requests, fileBytes, fileStreamlines });
      return tracts;
    };
  }

  /** The URL last asked for, and whether its load failed (setting the same URL again retries only then). */
  private requestedUrl = '';
  private lastLoadFailed = false;

  /** Starts loading a source (URL, bytes, parsed tracts), or with null removes the tracts. */
  load(source: LayerSource<Tractogram> | null): void {
    if (source === null) {
      this.loader.abort();
      this.requestedUrl = '';
      this.setTracts(null);
      return;
    }
    this.requestedUrl = typeof source === 'string' ? source : '';
    this.lastLoadFailed = false;
    void this.loader.load(source).then((outcome) => {
      if (outcome === 'failed') this.lastLoadFailed = true;
    });
  }

  /** Loads `url` unless it is what is already loading or on show (a failed load is tried again). */
  loadUrl(url: string): void {
    if (url === this.requestedUrl && !this.lastLoadFailed) return;
    this.load(url);
  }

  /** Stops running loads. */
  abort(): void {
    this.loader.abort();
    this.scalarLoader.abort();
  }

  /** What the style packs, cut to the GPU memory budget where it is packed. */
  private packing(): TractPacking {
    return { ...packingOf(this.style), budget: { bytes: this.host.gpuBudgetBytes, pulled: pullsSegments(this.style) } };
  }

  /**
   * Shows `tracts` (null: none). `preview`: the first streamlines of a file still downloading, shown
   * first in a quick draft; the promise settles once that frame is finished (see requestPreview).
   */
  setTracts(tracts: Tractogram | null, preview = false): Promise<void> | undefined {
    let geometry: FibreGeometry | null = null;
    const packing = this.packing();
    const selection = tracts ? this.host.selectionFor(this, tracts) : null;
    /** Tracts uploaded ahead (their arrays gone): shown only as they were staged, else packed again. */
    let staged: StagedFibres | null = null;
    if (tracts) {
      const early = this.prepacked.get(tracts);
      this.prepacked.delete(tracts);
      if (early?.staged) {
        if (early.staged === this.staged) this.staged = null;
        if (samePacking(early.packing, packing) && this.showsAsPacked(early.geometry)) staged = early.staged;
        else early.staged.discard();
      }
      // Packed tracts whose arrays went with a staging discarded since (a style change) are packed again.
      const result = early && samePacking(early.packing, packing) && (staged || !arraysReleased.has(early.geometry)) ? early : packTracts(tracts, packing, this.files);
      geometry = this.withinBudget(result.geometry, tracts, true);
      for (const problem of result.problems) this.report(this, { code: problem.code, attribute: 'color', message: problem.message });
    } else {
      this.fit = null;
    }
    this.discardStaged();
    const slot = this.host.slot;
    if (staged && !(slot && slot.adoptFibres(this.key, staged, geometry!, () => this.repack(), selection))) {
      // A lost context (or another slot) since: packed again from the tracts.
      if (!slot) staged.discard();
      geometry = this.repack(tracts);
      staged = null;
    }
    if (staged) tractStaging.shown++;
    else slot?.setFibres(this.key, geometry, () => this.repack(), selection);
    // Uploaded (or packed again from the tracts when a context comes): the packed arrays go now.
    if (geometry) releasePackedArrays(geometry);
    // Tracts of a group read carry that read; any other tracts (a partial picture, a whole file) none.
    if (tracts !== this.tracts) this.groupRead = tracts ? (this.groupReads.get(tracts) ?? null) : null;
    this.tracts = tracts;
    this.selection = selection;
    this.packed = tracts ? packing : null;
    this.fibres = geometry ? withoutPackedArrays(geometry) : null;
    this.lengthSums = geometry ? lengthSums(geometry.lengthsMm) : null;
    this.updateElement();
    if (preview && this.fibres) return this.host.requestPreview();
    this.host.requestFrame();
    return undefined;
  }

  /** Packs the tracts again when what the buffers hold no longer matches the style (or `force`: a scalar file arrived). */
  private repackIfNeeded(force: boolean): void {
    if (!this.tracts || !this.packed) return;
    if (!force && samePacking(this.packed, packingOf(this.style))) {
      this.updateElement();
      return;
    }
    this.setTracts(this.tracts);
  }

  /** The values of the layer's scalar colouring as packed (dps, dpv, a weights or TSF file), or null; for picking under a threshold. */
  scalarColouring(): TractColouring | null {
    if (!this.tracts || !this.packed) return null;
    return resolveTractStyle(this.tracts, this.packed, this.files).options.colouring ?? null;
  }

  /** The tracts (the layer's, or `tracts` about to be) packed again with the current style (no events: they fired when first packed). */
  private repack(tracts = this.tracts): FibreGeometry | null {
    return tracts ? this.withinBudget(packTracts(tracts, this.packing(), this.files).geometry, tracts, false) : null;
  }

  /**
   * The packed tracts cut to the GPU memory budget: the first tracts in fraction-hash order (a uniform
   * random subset; a larger budget keeps a superset) whose buffers fit. Tracts already cut where they
   * were packed (the parse worker) keep their cut if it was to this budget, else `tracts` are packed
   * again. With `announce`, a cut that differs from the last one fires `gpu-budget`.
   */
  private withinBudget(packed: FibreGeometry, tracts: Tractogram, announce: boolean): FibreGeometry {
    const pulled = pullsSegments(this.style);
    const budget = this.host.gpuBudgetBytes;
    const geometry = this.cutToOtherBudget(packed) ? packTracts(tracts, this.packing(), this.files).geometry : packed;
    const of = geometry.budgetCut?.of ?? geometry.tractCount;
    const kept = tractsWithinBudget(geometry, budget, pulled);
    const previous = this.fit;
    this.fit = { kept, of, gpuBytes: fibreGpuBytes(geometry, kept, pulled), pulled, budget };
    if (announce && kept < of && (previous?.kept !== kept || previous.of !== of)) {
      const detail = { layer: 'tracts', kept, of, gpuMb: this.fit.gpuBytes / 2 ** 20, budgetMb: budget / 2 ** 20, ...(this.element ? { target: this.element } : {}) };
      this.host.dispatchEvent(new CustomEvent('gpu-budget', { detail }));
    }
    return geometryPrefix(geometry, kept);
  }

  /** The budget changed, or the style now draws pulled segments (or no longer): packs again only when the cut changes. */
  refit(): void {
    const { fibres, fit } = this;
    if (!this.tracts || !fibres || !fit) return;
    const pulled = pullsSegments(this.style);
    const budget = this.host.gpuBudgetBytes;
    if (fit.pulled === pulled && fit.budget === budget) return;
    // All of it is on the GPU: the packed summary (its starts) says whether all of it still fits.
    if (fit.kept === fit.of && tractsWithinBudget(fibres, budget, pulled) === fit.of) {
      this.fit = { ...fit, pulled, budget, gpuBytes: fibreGpuBytes(fibres, fit.of, pulled) };
      this.updateElement();
      return;
    }
    this.setTracts(this.tracts);
  }

  /** The regions changed: uploads the new selection's bytes (the packed tracts stay) when it differs. */
  reselect(): void {
    if (!this.tracts) return;
    const selection = this.host.selectionFor(this, this.tracts);
    if (selection === this.selection) return;
    this.selection = selection;
    this.host.slot?.setFibreSelection(this.key, selection);
    this.updateElement();
    this.host.requestFrame();
  }

  /** Puts the tracts on a new GPU slot. */
  upload(slot: ViewerSlot): void {
    slot.setFibres(this.key, this.repack(), () => this.repack(), this.selection);
  }

  /** Frees the layer's GPU buffers (the layer left the viewer). */
  dispose(): void {
    this.abort();
    this.discardStaged();
    this.host.slot?.setFibres(this.key, null);
    dropSelectionSet(this);
  }

  /** The range a scalar colouring is drawn with: the style's, else the 2nd to 98th percentile. */
  scalarRange(): [number, number] | null {
    const info = this.fibres?.scalarInfo;
    if (!info) return null;
    return this.style.range ?? [info.low, info.high];
  }

  /** Running sums of the drawn tracts' lengths, for the saturation cap. */
  private lengthSums: Float64Array | null = null;

  /**
   * This frame's state of the layer, or null when nothing of it is drawn. `saturation`: in a refined
   * frame with `tract-detail="auto"`, the summed length (mm) that saturates a box's pixels
   * (saturationBudgetMm): the tracts shown are cut to it (SATURATION_OVERDRAW), unless regions, a
   * threshold or a minimum length hide some of them (the density they leave is not known here).
   */
  frameState(globallyHidden: boolean, fullDetail: boolean, draft: boolean, saturation: ((box: { min: number[]; max: number[] }) => number) | null = null): TractFrameState | null {
    const fibres = this.fibres;
    if (!fibres || fibres.tractCount === 0 || this.style.hidden || globallyHidden || this.style.opacity <= 0) return null;
    const asked = tractsShown(fibres, this.style.fraction, this.style.maxTracts);
    if (asked === 0) return null;
    const style = this.style;
    const box = saturation && this.lengthSums && this.selection === null && style.threshold === null && style.minLengthMm <= 0 ? this.worldBox() : null;
    const shown = box ? saturatedTracts(this.lengthSums!, asked, saturation!(box)) : asked;
    const range = this.scalarRange();
    return { key: this.key, style, tractsShown: shown, saturated: shown < asked, scalarRange: range, fullDetail, draft, draftTracts: shown };
  }

  /** The box of the tracts in the world (transform and offset applied), or null. */
  worldBox(): { min: number[]; max: number[] } | null {
    const fibres = this.fibres;
    if (!fibres || fibres.tractCount === 0) return null;
    const hi = [0, 1, 2].map((a) => fibres.boxMin[a]! + fibres.boxSize[a]!);
    const box = mappedBox(fibres.boxMin, hi, this.style.transform ?? mat4.create());
    const offset = this.style.offsetMm;
    return { min: [0, 1, 2].map((a) => box.min[a]! + offset[a]!), max: [0, 1, 2].map((a) => box.max[a]! + offset[a]!) };
  }

  /** Tells the element what it shows. */
  private updateElement(): void {
    const element = this.element;
    if (!element) return;
    const fibres = this.fibres;
    const tracts = this.tracts;
    const range = this.scalarRange();
    const summary: TractLayerSummary | null =
      fibres && tracts
        ? {
            streamlines: Math.max(0, tracts.offsets.length - 1),
            drawn: fibres.tractCount,
            shown: tractsShown(fibres, this.style.fraction, this.style.maxTracts),
            points: tracts.points.length / 3,
            maxLengthMm: fibres.tractCount > 0 ? fibres.maxLengthMm : 0,
            scalar: fibres.scalarInfo && range ? { name: fibres.scalarInfo.name, range } : null,
            gpuMb: (this.fit?.gpuBytes ?? 0) / 2 ** 20,
            budget: this.fit && this.fit.kept < this.fit.of ? { kept: this.fit.kept, of: this.fit.of } : null,
            groupRead: this.groupRead,
          }
        : null;
    element.showing(tracts, summary);
  }
}

/** Whether a style draws pulled segments (WebGL2's wide lines and tubes read a texture copy of the vertices). */
function pullsSegments(style: TractLayerStyle): boolean {
  return style.shape === 'tubes' || style.widthPx > 1;
}

/** The world box of several tract layers together, as scene bounds; null when none has tracts. */
export function tractLayersBounds(layers: readonly TractLayer[]): SceneBounds | null {
  const min = [Infinity, Infinity, Infinity];
  const max = [-Infinity, -Infinity, -Infinity];
  for (const layer of layers) {
    const box = layer.worldBox();
    if (!box) continue;
    for (let a = 0; a < 3; a++) {
      min[a] = Math.min(min[a]!, box.min[a]!);
      max[a] = Math.max(max[a]!, box.max[a]!);
    }
  }
  return Number.isFinite(min[0]) ? boundsOfBox(min, max) : null;
}

/** An `error` event detail for a tract layer's problem. */
export function tractProblemDetail(layer: TractLayer, problem: TractLayerProblem): ErrorEventDetail {
  const detail: ErrorEventDetail = {
    layer: 'tracts',
    url: '',
    code: problem.code,
    attribute: problem.attribute,
    message: problem.code === 'bad-attribute' ? `${problem.message}; the previous value stays.` : problem.message,
  };
  if (layer.element) detail.target = layer.element;
  return detail;
}

function isTractogram(value: unknown): value is Tractogram {
  return typeof value === 'object' && value !== null && 'points' in value && 'offsets' in value;
}

/**
 * Frees the memory of the packed arrays that went to the GPU at once (ArrayBuffer.prototype.transfer
 * to a length of 0, where the browser has it) instead of when a garbage collection runs: their bytes
 * are outside the JS heap, and a page that allocates little else may keep a million streamlines'
 * (about 1 GB) for seconds after the upload. Only arrays that are the whole of their buffer; the
 * arrays are unusable afterwards, so nothing may hold them (the layer keeps withoutPackedArrays').
 */
export function releasePackedArrays(geometry: FibreGeometry): void {
  for (const name of UPLOADED_ARRAYS) {
    const array = geometry[name];
    const buffer = array?.buffer as (ArrayBuffer & { transfer?: (length: number) => ArrayBuffer; detached?: boolean }) | undefined;
    if (!array || !buffer || typeof buffer.transfer !== 'function' || buffer.detached || array.byteOffset !== 0 || array.byteLength !== buffer.byteLength) continue;
    buffer.transfer(0);
  }
}

/** Streamed files whose packed tracts went on the GPU ahead of their tractogram (`staged`), and were shown from there (`shown`): for tests. */
export const tractStaging = { staged: 0, shown: 0 };

/** Packed tracts whose arrays were freed when they were staged (ViewerSlot.stageFibres): shown only by their staged buffers. */
const arraysReleased = new WeakSet<FibreGeometry>();

/** The packed arrays that go to the GPU and nowhere else (the per-tract tables stay with the layer). */
const UPLOADED_ARRAYS = ['vertices', 'lineIndices', 'simplifiedLines', 'simplifiedVertices', 'simplifiedScalars', 'scalars'] as const satisfies readonly (keyof FibreGeometry)[];

/** The summary of packed tracts (box, counts, lengths, hashes) without the arrays that went to the GPU (UPLOADED_ARRAYS). */
function withoutPackedArrays(geometry: FibreGeometry): FibreGeometry {
  const none = new Uint32Array(0);
  return { ...geometry, vertices: new Uint8Array(0), lineIndices: none, simplifiedLines: none, simplifiedVertices: new Uint8Array(0), simplifiedScalars: null, scalars: null };
}
