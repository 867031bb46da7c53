import { mat4, vec3 } from 'gl-matrix';
import { fromRowMajor } from '../scene/camera.js';
import { composeAffine } from '../scene/layer-transforms.js';
import type { OverlayPick } from '../scene/picking.js';
import { colormapRow } from '../colour/colormaps.js';
import type { ErrorEventDetail } from '../events.js';
import type { BvvVolume, VolumeLayerSummary } from '../layers/bvv-volume.js';
import { LoaderError } from '../loaders/errors.js';
import { findLabel, labelColourTexture, parseFreeSurferLut } from '../loaders/index.js';
import type { LabelColourTable, Volume } from '../loaders/types.js';
import type { OverlayFrameState } from '../render/frame-state.js';
import type { ViewerSlot } from '../render/viewer-slot.js';
import { cubeBox, volumeSpace } from '../scene/volume-space.js';
import type { LayerSource } from '../types.js';
import { frameVoxelCount, volumeFrames } from '../volume/intensity-window.js';
import { asColourVolume } from '../volume/colour-volume.js';
import { DEFAULT_OVERLAY_STYLE, applyOverlayAttributes, overlayRange, type OverlayStyle } from '../volume/overlay-style.js';
import { LayerLoader, isVolume, layerError, type LayerLoaderHost, type LoadStep, type LoadTracker } from './layer-loader.js';
import { isOmeZarrUrl, loadOmeZarrLayer, omeZarrFrameTask, type OmeZarrVolumeSource } from './ome-zarr-volume.js';

/** What overlay layers need from the viewer. */
export interface OverlayLayersHost extends LayerLoaderHost {
  readonly slot: ViewerSlot | null;
  requestFrame(): void;
  /** Volume bytes to a Volume (NIfTI/MGH by content), as for the viewer's own volume. */
  parseVolumeBytes(bytes: Uint8Array, owned: boolean): Promise<Volume>;
  ownsBytes(urls: string[]): boolean;
  /** The base volume the overlay is drawn over (null before it loaded). */
  readonly baseVolume: Volume | null;
  /** Most bytes of one frame's voxels an OME-Zarr `src` may bring (`max-volume-mb`); absent: the default. */
  readonly maxVolumeBytes?: number | undefined;
}

/** `<bvv-volume>` properties and the attributes they carry. */
const OVERLAY_PROPERTIES: Readonly<Record<string, string>> = {
  colormap: 'colormap',
  negativeColormap: 'negative-colormap',
  range: 'range',
  threshold: 'threshold',
  opacity: 'opacity',
  hidden: 'hidden',
  frame: 'frame',
  labels: 'labels',
};

/**
 * One `<bvv-volume>` child: loads its volume (in the parse worker, as the viewer's own) and its
 * colour table, keeps the style its attributes ask for, and puts the shown frame on the GPU under
 * `key`. The GPU resamples it into the base volume's grid (src/render/overlay-pass.ts).
 */
export class OverlayLayer {
  style: OverlayStyle = DEFAULT_OVERLAY_STYLE;
  volume: Volume | null = null;
  table: LabelColourTable | null = null;
  /** The largest finite magnitude of each frame looked at (the default range's hi). */
  private readonly largest = new Map<number, number>();
  private readonly loader: LayerLoader<Volume>;
  private readonly lutLoader: LayerLoader<LabelColourTable>;
  private requestedUrl = '';
  private requestedLut = '';

  constructor(
    private readonly host: OverlayLayersHost,
    loads: LoadTracker,
    readonly key: string,
    readonly element: BvvVolume,
  ) {
    this.loader = new LayerLoader<Volume>(host, loads, {
      layer: 'volume',
      target: element,
      inflatesItself: true,
      isParsed: isVolume,
      parse: ([bytes], urls) => host.parseVolumeBytes(bytes!, host.ownsBytes(urls)),
      apply: (volume, final) => this.setVolume(volume, final),
      loadsItself: (url) => (isOmeZarrUrl(url) ? (step) => this.loadOmeZarr(url, step) : null),
    });
    this.lutLoader = new LayerLoader<LabelColourTable>(host, loads, {
      layer: 'volume',
      target: element,
      isParsed: (v): v is LabelColourTable => typeof v === 'object' && v !== null && 'labels' in v && 'rgba' in v,
      parse: ([bytes]) => parseFreeSurferLut(bytes!),
      apply: (table) => this.setTable(table),
    });
    this.applyAttributes(overlayAttributes(element));
    const { volume, lut } = element.takeAssignedData();
    if (lut) void this.lutLoader.load(lut);
    else this.loadLut(element.lut);
    if (volume) this.load(volume);
    else if (element.src) this.loadUrl(element.src);
  }

  /** The element's properties changed (camelCase names; 'data' for assigned data). */
  changed(changed: string[]): void {
    const values = overlayAttributes(this.element);
    const styled: Record<string, unknown> = {};
    for (const property of changed) {
      const attribute = OVERLAY_PROPERTIES[property];
      if (attribute) styled[attribute] = values[attribute];
    }
    if (Object.keys(styled).length > 0) this.applyAttributes(styled);
    if (changed.includes('data')) {
      const { volume, lut } = this.element.takeAssignedData();
      if (volume) this.load(volume);
      if (lut) void this.lutLoader.load(lut);
    }
    if (changed.includes('src')) {
      if (this.element.src) this.loadUrl(this.element.src);
      else this.loader.abort();
    }
    if (changed.includes('lut')) this.loadLut(this.element.lut);
  }

  /** Applies attribute values (by attribute name); bad ones, and a frame past the file's, are reported and keep their previous value. */
  private applyAttributes(values: Record<string, unknown>): void {
    const { style, problems } = applyOverlayAttributes(this.style, values);
    for (const problem of problems) this.report('bad-attribute', `${problem.message}; the previous value stays.`, problem.attribute);
    let next = style;
    if (this.volume && next.frame !== this.style.frame) {
      const frames = this.frameCount(this.volume);
      if (next.frame >= frames) {
        this.report('bad-attribute', `frame: ${next.frame} is past the last frame of this ${frames}-frame volume (${frames - 1}); the previous frame stays.`, 'frame');
        next = { ...next, frame: this.style.frame };
      }
    }
    const frameChanged = next.frame !== this.style.frame;
    const uploadChanged = frameChanged || next.labels !== this.style.labels;
    this.style = next;
    // An OME-Zarr overlay holds the frame on show only: another is read (the one on show stays meanwhile);
    // while its `src` loads, that load's setVolume reads it.
    if (frameChanged && this.omeZarr) {
      if (this.loader.runningKind !== 'load') this.readOmeZarrFrame(this.omeZarr, next.frame);
    } else if (uploadChanged) this.uploadOrReport();
    this.updateElement();
    this.host.requestFrame();
  }

  private load(source: LayerSource<Volume>): void {
    this.requestedUrl = typeof source === 'string' ? source : '';
    void this.loader.load(source);
  }

  private loadUrl(url: string): void {
    if (url === this.requestedUrl && this.volume) return;
    this.load(url);
  }

  private loadLut(url: string): void {
    if (url === this.requestedLut) return;
    this.requestedLut = url;
    if (url) {
      void this.lutLoader.load(url);
      return;
    }
    this.lutLoader.abort();
    this.setTable(null);
  }

  /**
   * A new volume (`final` false: a coarse level, the final one follows): refused (the previous one stays)
   * when it has several values per voxel, misses the base or the GPU cannot hold it.
   */
  private setVolume(file: Volume, final: boolean): void {
    // RGB24 and vector overlays are drawn in their own colours (three components per voxel).
    const volume = asColourVolume(file) ?? file;
    if ((volume.components ?? 1) !== 1 && volume.components !== 3) {
      throw new LoaderError('unsupported', `This ${volume.datatype} overlay has ${volume.components} values per voxel; overlays hold one value or a colour per voxel.`);
    }
    const base = this.host.baseVolume;
    if (base && !overlaps(base, volume)) throw new LoaderError('mismatch', noOverlapMessage());
    const omeZarr = this.omeZarrSources.get(file) ?? null;
    let style = this.style;
    const frames = omeZarr ? omeZarr.frames : volumeFrames(volume);
    if (style.frame >= frames) {
      this.report('bad-attribute', `frame: ${style.frame} is past the last frame of this ${frames}-frame volume (${frames - 1}); frame 0 is shown.`, 'frame');
      style = { ...style, frame: 0 };
    }
    this.host.slot?.setOverlay(this.key, this.uploadData(volume, style, this.table, omeZarr));
    this.volume = volume;
    this.omeZarr = omeZarr;
    this.style = style;
    this.largest.clear();
    // The final level read with a frame that `frame` left meanwhile: the frame asked for is read now.
    if (omeZarr && final && omeZarr.frame !== style.frame) queueMicrotask(() => this.readOmeZarrFrame(omeZarr, this.style.frame));
    this.updateElement();
    this.host.requestFrame();
  }

  private setTable(table: LabelColourTable | null): void {
    if (this.volume) this.host.slot?.setOverlay(this.key, this.uploadData(this.volume, this.style, table, this.omeZarr));
    this.table = table;
    this.updateElement();
    this.host.requestFrame();
  }

  /** What goes to the GPU: the shown frame (an OME-Zarr overlay's only one), and the table's colours with the labels not shown made transparent. */
  private uploadData(volume: Volume, style: OverlayStyle, table: LabelColourTable | null, omeZarr: OmeZarrVolumeSource | null): { volume: Volume; frame: number; labelColours: Uint8Array | null } {
    let labelColours: Uint8Array | null = null;
    if (table) {
      labelColours = labelColourTexture(table).rgba;
      if (style.labels) {
        const shown = new Set(style.labels);
        for (let label = 0; label < labelColours.length / 4; label++) if (!shown.has(label)) labelColours[label * 4 + 3] = 0;
      }
    }
    return { volume, frame: omeZarr ? 0 : style.frame, labelColours };
  }

  /** Uploads the current frame and table again (a frame or labels change); an upload the GPU refuses is reported. */
  private uploadOrReport(): void {
    if (!this.volume) return;
    try {
      this.host.slot?.setOverlay(this.key, this.uploadData(this.volume, this.style, this.table, this.omeZarr));
    } catch (error) {
      this.host.dispatchEvent(layerError('volume', error, { target: this.element }));
    }
  }

  /** Puts the overlay on a new GPU slot. */
  upload(slot: ViewerSlot): void {
    if (this.volume) slot.setOverlay(this.key, this.uploadData(this.volume, this.style, this.table, this.omeZarr));
  }

  /** The base volume changed: one that the overlay misses is reported (the overlay then shows nowhere). */
  baseChanged(base: Volume | null): void {
    if (base && this.volume && !overlaps(base, this.volume)) this.report('mismatch', noOverlapMessage());
  }

  /** This frame's state of the overlay over `base`, or null when it draws nothing. */
  frameState(base: Volume | null): OverlayFrameState | null {
    const volume = this.volume;
    const style = this.style;
    if (!base || !volume || style.hidden || style.opacity <= 0) return null;
    // A label volume waits for its table; without `lut` it is a scalar overlay.
    if (this.element.lut && !this.table) return null;
    const placement = this.placement(base, volume);
    if (!placement) return null;
    return {
      key: this.key,
      baseToOverlay: placement.baseToOverlay,
      voxelMm: placement.voxelMm,
      style: {
        threshold: style.threshold,
        range: this.range(),
        positiveRow: colormapRow(style.colormap),
        negativeRow: style.negativeColormap ? colormapRow(style.negativeColormap) : -1,
        opacity: style.opacity,
      },
    };
  }

  /** The last placement computed: the base and the overlay it was for. */
  private placed: { base: Volume; volume: Volume; baseToOverlay: mat4; voxelMm: number } | null = null;

  /**
   * The base's texture coordinates to the overlay's (both placed without `volume-transform`, which
   * moves the overlays with the base and so cancels here) and the overlay's finest voxel edge, in mm;
   * computed again only when the base or the overlay changes. Null for a singular affine.
   */
  private placement(base: Volume, volume: Volume): { baseToOverlay: mat4; voxelMm: number } | null {
    const placed = this.placed;
    if (placed?.base === base && placed.volume === volume) return placed;
    const worldToOverlay = mat4.invert(mat4.create(), volumeSpace(volume.dims, volume.affine).textureToWorld);
    if (!worldToOverlay) return null;
    const baseToOverlay = mat4.multiply(worldToOverlay, worldToOverlay, volumeSpace(base.dims, base.affine).textureToWorld);
    const a = volume.affine;
    const voxelMm = Math.min(...[0, 1, 2].map((c) => Math.hypot(a[c]!, a[4 + c]!, a[8 + c]!)));
    this.placed = { base, volume, baseToOverlay, voxelMm };
    return this.placed;
  }

  /** The magnitudes at the ends of the colour maps for the shown frame. */
  range(): [number, number] {
    return overlayRange(this.style, this.largestMagnitude());
  }

  private largestMagnitude(): number {
    const volume = this.volume;
    if (!volume || volume.components === 3) return 0;
    const frame = this.dataFrame();
    let largest = this.largest.get(frame);
    if (largest === undefined) {
      largest = 0;
      const n = frameVoxelCount(volume);
      const { data, slope, inter } = volume;
      for (let i = frame * n; i < (frame + 1) * n; i++) {
        const m = Math.abs(data[i]! * slope + inter);
        if (m > largest && Number.isFinite(m)) largest = m;
      }
      this.largest.set(frame, largest);
    }
    return largest;
  }

  /**
   * The overlay at a world point (RAS+ mm; `transform` is `volume-transform`, which moves the
   * overlays with the base): its nearest voxel and value, and a label's name; null outside its grid,
   * hidden, or not loaded.
   */
  pickAt(rasMm: readonly number[], transform: mat4 | null): OverlayPick | null {
    const volume = this.volume;
    if (!volume || this.style.hidden) return null;
    const voxelToWorld = fromRowMajor(composeAffine(transform, volume.affine));
    const worldToVoxel = mat4.invert(mat4.create(), voxelToWorld);
    if (!worldToVoxel) return null;
    const p = vec3.transformMat4(vec3.create(), [rasMm[0]!, rasMm[1]!, rasMm[2]!], worldToVoxel);
    const dims = [volume.dims[0] ?? 1, volume.dims[1] ?? 1, volume.dims[2] ?? 1];
    const voxel = [0, 1, 2].map((a) => Math.round(p[a]!)) as [number, number, number];
    if (voxel.some((v, a) => v < 0 || v >= dims[a]!)) return null;
    const n = dims[0]! * dims[1]! * dims[2]!;
    const at = voxel[0] + dims[0]! * (voxel[1] + dims[1]! * voxel[2]);
    const c = volume.components ?? 1;
    const base = this.dataFrame() * n * c + at * c;
    let value = 0;
    for (let k = 0; k < c; k++) value = Math.max(value, c === 1 ? volume.data[base]! * volume.slope + volume.inter : Math.abs(volume.data[base + k]!));
    const pick: OverlayPick = { target: this.element, voxel, value };
    if (this.table) {
      const i = findLabel(this.table, Math.round(value));
      if (i >= 0) pick.label = this.table.names[i]!;
    }
    return pick;
  }

  /** The OME-Zarr image and level the volume on show was read from (null: a file), and those of every volume read. */
  private omeZarr: OmeZarrVolumeSource | null = null;
  private readonly omeZarrSources = new WeakMap<Volume, OmeZarrVolumeSource>();

  /** The frames of the overlay's file or image. */
  private frameCount(volume: Volume): number {
    return this.omeZarr ? this.omeZarr.frames : volumeFrames(volume);
  }

  /** The shown frame's index in `volume`'s data (an OME-Zarr overlay holds that frame alone). */
  private dataFrame(): number {
    return this.omeZarr ? 0 : this.style.frame;
  }

  /** An OME-Zarr `src`: the coarsest level first, then the finest that fits `max-volume-mb` and the renderer, at `frame`. */
  private loadOmeZarr(url: string, step: LoadStep<Volume>): Promise<Volume> {
    return loadOmeZarrLayer(url, this.host, step, {
      // A frame past the image's last reads frame 0; setVolume reports it.
      frameOf: (frames) => (this.style.frame < frames ? this.style.frame : 0),
      sources: this.omeZarrSources,
    });
  }

  /** Reads another frame of the OME-Zarr level on show, with the overlay's `progress`, `load` and `abort` events. */
  private readOmeZarrFrame(source: OmeZarrVolumeSource, frame: number): void {
    void this.loader.run(source.url, omeZarrFrameTask(source, frame, this.omeZarrSources), 'frame');
  }

  /** Stops loads and frees the GPU data (the child left the viewer). */
  dispose(): void {
    this.loader.abort();
    this.lutLoader.abort();
    this.host.slot?.setOverlay(this.key, null);
    this.element.showing(null, null);
  }

  private updateElement(): void {
    const volume = this.volume;
    const summary: VolumeLayerSummary | null = volume
      ? { frames: this.frameCount(volume), frame: this.style.frame, range: this.table || volume.components === 3 ? null : this.range(), labels: this.table ? this.table.labels.length : null }
      : null;
    this.element.showing(volume, summary);
  }

  private report(code: ErrorEventDetail['code'], message: string, attribute?: string): void {
    this.host.dispatchEvent(layerError('volume', { code, message }, { target: this.element, attribute }));
  }
}

/** Every overlay attribute of a `<bvv-volume>` child, by attribute name. */
function overlayAttributes(child: BvvVolume): Record<string, unknown> {
  const values: Record<string, unknown> = {};
  for (const [property, attribute] of Object.entries(OVERLAY_PROPERTIES)) values[attribute] = (child as unknown as Record<string, unknown>)[property];
  return values;
}

/** Whether the world boxes of two volumes' grids share any volume. */
export function overlaps(a: Volume, b: Volume): boolean {
  const boxA = cubeBox(volumeSpace(a.dims, a.affine).textureToWorld);
  const boxB = cubeBox(volumeSpace(b.dims, b.affine).textureToWorld);
  return [0, 1, 2].every((axis) => boxA.min[axis]! < boxB.max[axis]! && boxB.min[axis]! < boxA.max[axis]!);
}

function noOverlapMessage(): string {
  return "This overlay's grid does not overlap the volume's (their affines place them apart): it would show nowhere.";
}
