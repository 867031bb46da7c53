import { property } from 'lit/decorators.js';
import type { LabelColourTable, Volume } from '../loaders/types.js';
import type { LayerSource } from '../types.js';
import { BvvLayerElement } from './layer-element.js';

/** What the viewer tells an overlay about what it shows. */
export interface VolumeLayerSummary {
  /** Frames of the file (1 for a 3D volume). */
  frames: number;
  /** The frame on show. */
  frame: number;
  /** The magnitudes at the ends of the colour maps (null for a label volume). */
  range: [number, number] | null;
  /** Labels of the colour table drawn (null without a table). */
  labels: number | null;
}

/**
 * A volume drawn over the viewer's own (`src`) volume: a statistical map through colour maps, or a
 * label volume through a FreeSurfer colour table.
 *
 *     <brain-volume-viewer src="t1.nii.gz">
 *       <bvv-volume src="zstat1.nii.gz" colormap="hot" negative-colormap="cool" threshold="3.1"></bvv-volume>
 *     </brain-volume-viewer>
 *
 * The viewer resamples it on the GPU into the base volume's grid, in its own affine (docs/api.md,
 * "Overlay volumes"); its load, progress and error events fire on the viewer with `detail.target` =
 * this element.
 */
export class BvvVolume extends BvvLayerElement {
  readonly layerKind = 'volume';

  /** Colour map of the values at or above `threshold`. */
  @property() colormap = 'hot';
  /** Colour map of the values at or below `-threshold`; empty: negative values are not drawn. */
  @property({ attribute: 'negative-colormap' }) negativeColormap = '';
  /** "lo hi": magnitudes at the two ends of the colour maps; empty: `threshold` to the largest magnitude. */
  @property() range = '';
  /** Magnitude below which nothing is drawn. */
  @property() threshold = '';
  /** 0-1: how much of the base colour the overlay's colour replaces. */
  @property({ type: Number }) opacity = 1;
  /** 0-based frame of a 4D file. */
  @property({ type: Number }) frame = 0;
  /** URL of a FreeSurfer colour table: the volume holds labels, drawn in the table's colours (nearest voxel). */
  @property() lut = '';
  /** With `lut`: the labels shown, space separated; empty shows every label of the table. */
  @property() labels = '';
  /** Hides the overlay (it stays loaded). */
  @property({ type: Boolean, reflect: true }) override hidden = false;

  private data: LayerSource<Volume> | null = null;
  private lutData: LayerSource<LabelColourTable> | null = null;
  private shownVolume: Volume | null = null;
  private layerSummary: VolumeLayerSummary | null = null;

  /** The volume on show (null before it loaded); assign a parsed Volume, a File/Blob or a file's bytes to load those instead of `src`. */
  get volume(): Volume | null {
    return this.shownVolume;
  }
  set volume(source: LayerSource<Volume> | null) {
    this.data = source;
    this.announceData();
  }

  /** A parsed colour table (or a table file's bytes) instead of `lut`. */
  set colourTable(source: LayerSource<LabelColourTable> | null) {
    this.lutData = source;
    this.announceData();
  }

  /** Frames of the loaded file (0 before it loaded). */
  get frames(): number {
    return this.layerSummary?.frames ?? 0;
  }

  /** What the viewer shows of this overlay (null before it loaded). */
  get summary(): VolumeLayerSummary | null {
    return this.layerSummary;
  }

  /** @internal Data assigned through `volume` and `colourTable`, for the parent to load. */
  takeAssignedData(): { volume: LayerSource<Volume> | null; lut: LayerSource<LabelColourTable> | null } {
    const taken = { volume: this.data, lut: this.lutData };
    this.data = null;
    this.lutData = null;
    return taken;
  }

  /** @internal The parent reports what it shows. */
  showing(volume: Volume | null, summary: VolumeLayerSummary | null): void {
    this.shownVolume = volume;
    this.layerSummary = summary;
  }
}

/** The tag name of overlay volumes. */
export const VOLUME_TAG = 'bvv-volume';

declare global {
  interface HTMLElementTagNameMap {
    'bvv-volume': BvvVolume;
  }
}
