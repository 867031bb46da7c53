import { SelectionInputs } from './selection-pass.js';
import type { Region, SelectionTracts } from '../tracts/selection.js';
import type { Volume } from '../loaders/types.js';
import type { MosaicLayout } from '../volume/mosaic.js';
import type { RendererKind, RendererRequest } from './capabilities.js';
import type { FibreGeometry } from '../tracts/fibre-geometry.js';
import type { FrameState } from './frame-state.js';
import { GpuContext, type ContextClient } from './gpu-context.js';
import { GpuResourceRegistry, type GpuResourceCounts } from './gpu-resources.js';
import type { ViewerResources, VolumeTextureLimit } from './pipeline.js';
import type { FibreBuffers } from './fibre-pass.js';
import type { MeshGeometry } from './mesh-geometry.js';
import { MosaicSampler } from './volume-samplers.js';
import { OverlayComposite, type OverlayData } from './overlay-pass.js';

/** What the element hears from its slot. */
export interface SlotEvents {
  /** The context was lost: stop drawing, show a notice. */
  onContextLost(): void;
  /** The context is back and this viewer's data is on the GPU again: draw. */
  onContextRestored(): void;
}

/**
 * A tract layer's packed tracts put on the GPU ahead of `setFibres` (ViewerSlot.stageFibres), so that
 * their arrays can go before the tractogram they were packed from arrives: shown by adoptFibres, or
 * freed by discard().
 */
export class StagedFibres {
  constructor(
    /** @internal */ readonly buffers: FibreBuffers,
    /** @internal */ readonly slot: ViewerSlot,
    /** @internal */ readonly generation: number,
  ) {}

  discard(): void {
    this.buffers.dispose();
  }
}

/**
 * One viewer's place on a shared GPU context: its own 2D canvas on the page, its data on the GPU (in
 * its own registry), and the CPU data it keeps so that a lost context is rebuilt without reloading.
 */
export class ViewerSlot implements ContextClient {
  readonly canvas: HTMLCanvasElement;
  private readonly output: CanvasRenderingContext2D;
  private readonly context: GpuContext;
  /** Counts the lost contexts: tracts staged in an earlier one are not shown. */
  private contextGeneration = 0;
  private readonly registry: GpuResourceRegistry;
  private readonly resources: ViewerResources;
  /** Per overlay: what it uploads (kept for a restored context). */
  private readonly overlays = new Map<string, OverlayData>();
  private volume: Volume | null = null;
  /** Per tract layer: packs the tracts again for a restored context (the packed arrays are not kept on the CPU). */
  private readonly repackFibres = new Map<string, () => FibreGeometry | null>();
  /** The regions' selection of each tract layer (a byte per streamline), for a restored context. */
  private readonly fibreSelections = new Map<string, Uint8Array>();
  private readonly meshes = new Map<string, MeshGeometry>();
  /** Per tract layer: its points on the GPU for the regions' selection (while it has regions). */
  private readonly selectionInputs = new Map<string, SelectionInputs>();
  private released = false;

  constructor(
    container: HTMLElement,
    request: RendererRequest,
    private readonly events: SlotEvents,
    /** Largest mosaic side for the WebGL1 path (`max-mosaic-size`), null for the device limit. */
    private readonly maxMosaicSize: number | null = null,
  ) {
    this.context = GpuContext.acquire(request, this);
    this.registry = new GpuResourceRegistry(this.context.gl);
    this.resources = { volume: null, fibres: new Map(), meshes: new Map(), overlays: new Map(), composite: new OverlayComposite(this.registry) };
    this.canvas = document.createElement('canvas');
    this.canvas.setAttribute('part', 'canvas');
    this.output = this.canvas.getContext('2d', { alpha: false })!;
    container.append(this.canvas);
  }

  /** 'webgl2' or 'webgl1' while the context is live, else null. */
  get kind(): RendererKind | null {
    return this.released || this.context.isLost ? null : this.context.kind;
  }

  get contextLost(): boolean {
    return this.context.isLost;
  }

  /** The mosaic the WebGL1 path packed the volume into (null on WebGL2). */
  get mosaicLayout(): MosaicLayout | null {
    return this.resources.volume instanceof MosaicSampler ? this.resources.volume.layout : null;
  }

  /** The largest volume texture this slot's context holds (with its `max-mosaic-size`); null without a live context. */
  get volumeTextureLimit(): VolumeTextureLimit | null {
    const pipeline = this.context.pipeline;
    return pipeline && !this.released ? pipeline.volumeTextureLimit(this.maxMosaicSize) : null;
  }

  /** Uploads a volume's first frame (3D texture or mosaic); throws RangeError if the device cannot hold it. */
  setVolume(volume: Volume | null): void {
    const pipeline = this.context.pipeline;
    const next = volume && pipeline ? pipeline.createVolume(volume, this.registry, this.maxMosaicSize) : null;
    this.resources.volume?.dispose();
    this.resources.volume = next;
    this.volume = volume;
  }

  /**
   * Uploads (or with null removes) a tract layer's packed tracts under `key`. `repack` gives them
   * again after a lost context; without it the geometry is kept for that (the element passes one, so
   * the packed arrays, as large as on the GPU, can go). `selected`: the regions' selection of the
   * streamlines (see setFibreSelection); absent, the one set before stays.
   */
  setFibres(key: string, geometry: FibreGeometry | null, repack: (() => FibreGeometry | null) | null = null, selected?: Uint8Array | null): void {
    const pipeline = this.context.pipeline;
    const buffers = geometry && geometry.tractCount > 0 && pipeline ? pipeline.createFibres(geometry, this.registry) : null;
    this.putFibres(key, geometry, buffers, repack ?? (() => geometry), selected);
  }

  /**
   * Uploads packed tracts now, to be shown later under a key by adoptFibres: their arrays may go at
   * once. Null where nothing can be uploaded (no pipeline, a lost context, no tracts).
   */
  stageFibres(geometry: FibreGeometry): StagedFibres | null {
    const pipeline = this.context.pipeline;
    if (!pipeline || this.context.isLost || geometry.tractCount === 0) return null;
    return new StagedFibres(pipeline.createFibres(geometry, this.registry), this, this.contextGeneration);
  }

  /**
   * Shows tracts staged on this slot under `key`, as setFibres(key, geometry, repack, selected) would
   * (`geometry`: what they were staged from, its arrays gone). False, with the staged buffers freed,
   * when they cannot be shown (staged on another slot, or lost with a context since): setFibres then.
   */
  adoptFibres(key: string, staged: StagedFibres, geometry: FibreGeometry, repack: () => FibreGeometry | null, selected?: Uint8Array | null): boolean {
    if (staged.slot !== this || staged.generation !== this.contextGeneration) {
      staged.discard();
      return false;
    }
    this.putFibres(key, geometry, staged.buffers, repack, selected);
    return true;
  }

  private putFibres(key: string, geometry: FibreGeometry | null, buffers: FibreBuffers | null, repack: () => FibreGeometry | null, selected?: Uint8Array | null): void {
    if (selected) this.fibreSelections.set(key, selected);
    else if (selected === null) this.fibreSelections.delete(key);
    this.resources.fibres.get(key)?.dispose();
    this.resources.fibres.delete(key);
    this.repackFibres.delete(key);
    if (!geometry) {
      this.fibreSelections.delete(key);
      this.releaseSelectionInputs(key);
      return;
    }
    if (buffers) {
      // A restored context's buffers take the selection they had.
      buffers.setSelection(this.fibreSelections.get(key) ?? null);
      this.resources.fibres.set(key, buffers);
    }
    this.repackFibres.set(key, repack);
  }

  /**
   * The regions' selection of a tract layer's streamlines (world RAS+ mm) evaluated on the GPU
   * (src/render/selection-pass.ts), or null where it cannot be: WebGL1, no context, a label volume
   * the shader cannot walk, or a software renderer unless `onSoftware` (there the CPU is faster:
   * bench/REGIONS.md). The points go to the GPU once and stay while the layer has regions.
   */
  selectStreamlines(key: string, tracts: SelectionTracts, regions: readonly Region[], onSoftware: boolean): Uint8Array | null {
    const pipeline = this.context.pipeline;
    if (!pipeline || (pipeline.softwareRenderer && !onSoftware)) return null;
    const pass = pipeline.selection();
    if (!pass) return null;
    let inputs = this.selectionInputs.get(key);
    if (inputs && (inputs.tracts.points !== tracts.points || inputs.tracts.offsets !== tracts.offsets)) {
      this.releaseSelectionInputs(key);
      inputs = undefined;
    }
    if (!inputs) {
      inputs = new SelectionInputs(this.context.gl as WebGL2RenderingContext, this.registry, tracts);
      this.selectionInputs.set(key, inputs);
    }
    return pass.select(inputs, regions);
  }

  private releaseSelectionInputs(key: string): void {
    this.selectionInputs.get(key)?.dispose();
    this.selectionInputs.delete(key);
  }

  /**
   * Sets (or with null removes) the regions' selection of a tract layer's streamlines (a byte per
   * streamline of its file, nonzero: selected): a byte per vertex on the GPU, kept across a lost context.
   */
  setFibreSelection(key: string, selected: Uint8Array | null): void {
    if (selected) this.fibreSelections.set(key, selected);
    else {
      this.fibreSelections.delete(key);
      this.releaseSelectionInputs(key);
    }
    this.resources.fibres.get(key)?.setSelection(selected);
  }

  /**
   * Uploads (or with null removes) an overlay volume's shown frame and colour table under `key`;
   * what is already on the GPU is kept (another frame uploads that frame only). Throws RangeError when the device cannot hold it; the previous upload stays then.
   */
  setOverlay(key: string, data: OverlayData | null): void {
    const pipeline = this.context.pipeline;
    if (!data) {
      this.resources.overlays.get(key)?.dispose();
      this.resources.overlays.delete(key);
      this.overlays.delete(key);
      return;
    }
    if (pipeline) {
      const source = this.resources.overlays.get(key) ?? pipeline.createOverlay(this.registry);
      source.update(data);
      this.resources.overlays.set(key, source);
    }
    this.overlays.set(key, data);
  }

  /** Uploads (or with null removes) the mesh drawn for FrameState.meshes entries of this key. */
  setMesh(key: string, geometry: MeshGeometry | null): void {
    const pipeline = this.context.pipeline;
    this.resources.meshes.get(key)?.dispose();
    this.resources.meshes.delete(key);
    this.meshes.delete(key);
    if (!geometry) return;
    if (pipeline) this.resources.meshes.set(key, pipeline.createMesh(geometry, this.registry));
    this.meshes.set(key, geometry);
  }

  /** Sizes this viewer's canvas (device pixels). */
  resize(widthPx: number, heightPx: number): void {
    if (this.canvas.width !== widthPx) this.canvas.width = widthPx;
    if (this.canvas.height !== heightPx) this.canvas.height = heightPx;
  }

  /**
   * Draws a frame, waits until the GPU finished it, then copies it into this viewer's canvas; false if
   * nothing was drawn. NOTE: copying right after the draw calls made drawImage wait for the GPU on the
   * main thread (a whole frame long: 1 s for the 100k tracts here); after the fence the copy is quick
   * and the page handles input while the GPU works. Frames of viewers sharing the context take turns.
   */
  draw(frame: FrameState, decorate?: (output: CanvasRenderingContext2D) => void): Promise<boolean> {
    const { context } = this;
    return context.exclusive(async () => {
      const pipeline = context.pipeline;
      if (this.released || !pipeline || context.isLost) return false;
      context.ensureCanvasSize(frame.widthPx, frame.heightPx);
      pipeline.draw(this.resources, frame);
      if (!(await context.finished()) || this.released || context.isLost) return false;
      context.present(this.output, frame.widthPx, frame.heightPx);
      decorate?.(this.output);
      return true;
    });
  }

  /** This viewer's GPU objects (its data; the shared programs and targets are the context's). */
  counts(): GpuResourceCounts {
    return this.registry.snapshot();
  }

  /** Frees this viewer's GPU data and leaves the shared context. */
  dispose(): void {
    if (this.released) return;
    this.released = true;
    this.registry.releaseAll();
    this.resources.volume = null;
    this.resources.fibres.clear();
    this.resources.meshes.clear();
    this.resources.overlays.clear();
    this.selectionInputs.clear();
    this.context.release(this);
    this.overlays.clear();
    this.canvas.remove();
    this.volume = null;
    this.repackFibres.clear();
    this.meshes.clear();
  }

  onContextLost(): void {
    // Tracts staged before the loss are gone with it (adoptFibres refuses them).
    this.contextGeneration++;
    this.registry.forgetAll();
    this.resources.volume = null;
    this.resources.fibres.clear();
    this.resources.meshes.clear();
    this.resources.overlays.clear();
    this.resources.composite = new OverlayComposite(this.registry);
    this.selectionInputs.clear();
    this.events.onContextLost();
  }

  onContextRestored(): void {
    if (this.released) return;
    this.setVolume(this.volume);
    for (const [key, repack] of [...this.repackFibres]) this.setFibres(key, repack(), repack);
    for (const [key, geometry] of [...this.meshes]) this.setMesh(key, geometry);
    for (const [key, data] of [...this.overlays]) {
      try {
        this.setOverlay(key, data);
      } catch {
        // It fitted before the loss; if the new context refuses it, the overlay is left off.
      }
    }
    this.events.onContextRestored();
  }
}
