import { property } from 'lit/decorators.js';
import type { Tractogram } from '../loaders/types.js';
import type { LayerSource } from '../types.js';
import { BvvLayerElement } from './layer-element.js';

/** What the viewer tells a tract layer about the tracts it shows. */
export interface TractLayerSummary {
  /** Streamlines in the file, and those drawn (at least two finite points, in the groups asked for). */
  streamlines: number;
  drawn: number;
  /** Drawn now: after `fraction`, `max-tracts`. */
  shown: number;
  points: number;
  /** Longest drawn streamline, mm. */
  maxLengthMm: number;
  /** The scalar colouring in use: its name and the colour range drawn (null for the other colour modes). */
  scalar: { name: string; range: [number, number] } | null;
  /** MB of GPU buffers the layer takes (vertices, indices, scalars, selection bytes, WebGL2's texture copy for wide lines and tubes). */
  gpuMb: number;
  /** When the viewer's `gpu-memory-budget` cut the layer: the tracts kept (then `drawn` = kept) of those packed; else null. */
  budget: { kept: number; of: number } | null;
  /**
   * A TRX read for its `groups` alone (by HTTP range requests, or one download when the server cannot
   * serve ranges): how, the bytes and requests it took, and the file's size and streamline count
   * (`streamlines` above counts those read); null for a file read whole.
   */
  groupRead: { via: 'ranges' | 'download'; bytesFetched: number; requests: number; fileBytes: number; fileStreamlines: number } | null;
}

/**
 * One tractogram as a layer of the viewer it is a child of:
 *
 *     <brain-volume-viewer src="t1.nii.gz">
 *       <bvv-tracts src="af_left.trk" color="#e41a1c" label="AF left"></bvv-tracts>
 *     </brain-volume-viewer>
 *
 * The attributes style this layer only (docs/api.md, "Tract layers"); its load, progress and error
 * events fire on the viewer with `detail.target` = this element.
 */
export class BvvTracts extends BvvLayerElement {
  readonly layerKind = 'tracts';

  /** `direction`, `local`, `random`, a CSS colour, `dps:NAME`, `dpv:NAME`, `weights:URL` or `tsf:URL`. */
  @property() color = 'direction';
  /** Colour map of the scalar modes. */
  @property() colormap = 'viridis';
  /** "lo hi": scalar values at the two ends of the colour map; empty = the 2nd to 98th percentile. */
  @property() range = '';
  /** "lo hi": streamlines (or points) whose scalar lies outside are hidden, on the GPU. */
  @property() threshold = '';
  /** 0-1: below 1 the fibres are translucent and composited in depth order with the volume and surfaces. */
  @property({ type: Number }) opacity = 1;
  /** `lines` or `tubes`. */
  @property() shape = 'lines';
  /** Line width, CSS px. */
  @property({ type: Number }) width = 1;
  /** Tube radius, mm. */
  @property({ type: Number }) radius = 0.5;
  /** Lights lines and tubes with the headlight. */
  @property({ type: Boolean }) lighting = false;
  /** Dots at both ends of every shown streamline. */
  @property({ type: Boolean }) endpoints = false;
  /** Streamlines the `<bvv-roi>` regions do not select: `hide` (not drawn) or `dim` (drawn in dark grey). */
  @property() unselected = 'hide';
  /** 0-1: a deterministic subset (a streamline's fixed hash against it; 0.1's subset lies inside 0.2's). */
  @property({ type: Number }) fraction = 1;
  /** At most this many streamlines, the same way (0 or absent: no cap). */
  @property({ type: Number, attribute: 'max-tracts' }) maxTracts = 0;
  /** Streamlines shorter than this (mm) are hidden. */
  @property({ type: Number, attribute: 'min-length' }) minLength = 0;
  /** "x y z" mm added to every point. */
  @property() offset = '0 0 0';
  /** 16 numbers, row-major: tract mm -> world RAS+ mm (before `offset`). */
  @property() transform = '';
  /** TRX groups to show, space separated; empty shows every streamline. */
  @property() groups = '';
  /** Hides the layer (it stays loaded). */
  @property({ type: Boolean, reflect: true }) override hidden = false;

  private data: LayerSource<Tractogram> | null = null;
  private shownTracts: Tractogram | null = null;
  private layerSummary: TractLayerSummary | null = null;

  /** The tracts on show (null before they loaded); assign parsed tracts, a File/Blob or a file's bytes to load those instead of `src`. */
  get tractogram(): Tractogram | null {
    return this.shownTracts;
  }
  set tractogram(source: LayerSource<Tractogram> | null) {
    this.data = source;
    this.announceData();
  }

  /** What the viewer shows of this layer (null before it loaded). */
  get summary(): TractLayerSummary | null {
    return this.layerSummary;
  }

  /** @internal Data assigned through `tractogram`, for the parent to load. */
  takeAssignedData(): LayerSource<Tractogram> | null {
    const data = this.data;
    this.data = null;
    return data;
  }

  /** @internal The parent reports what it shows. */
  showing(tracts: Tractogram | null, summary: TractLayerSummary | null): void {
    this.shownTracts = tracts;
    this.layerSummary = summary;
  }
}

/** The tag name of tract layers. */
export const TRACTS_TAG = 'bvv-tracts';

declare global {
  interface HTMLElementTagNameMap {
    'bvv-tracts': BvvTracts;
  }
}
