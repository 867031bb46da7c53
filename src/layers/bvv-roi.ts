import { property } from 'lit/decorators.js';
import type { Volume } from '../loaders/types.js';
import type { LayerSource } from '../types.js';
import { BvvLayerElement } from './layer-element.js';

/**
 * A region of a virtual dissection: the tract layers keep the streamlines that pass through every
 * `include` region, end in every `endpoint` region and avoid every `exclude` region.
 *
 *     <brain-volume-viewer src="t1.nii.gz" tracts="wb.trx">
 *       <bvv-roi shape="sphere" center="-38 -20 28" radius="8" mode="include" label="AF"></bvv-roi>
 *     </brain-volume-viewer>
 *
 * A sphere (`center`, `radius`), a box (`center`, `size`, axis-aligned in RAS+), or with `src` a label
 * volume's voxels (`labels`), in its own affine (docs/api.md, "Regions").
 */
export class BvvRoi extends BvvLayerElement {
  readonly layerKind = 'roi';

  /** `sphere` or `box` (ignored with `src`). */
  @property() shape = 'sphere';
  /** "x y z": RAS+ mm. */
  @property() center = '0 0 0';
  /** Sphere radius, mm. */
  @property({ type: Number }) radius = 5;
  /** "x y z": box edge lengths, mm. */
  @property() size = '10 10 10';
  /** `include`, `exclude` or `endpoint`. */
  @property() mode = 'include';
  /** With `src`: the label values that form the region, space separated; empty: every nonzero voxel. */
  @property() labels = '';
  /** The id of the `<bvv-tracts>` layer it applies to; empty: every tract layer. */
  @property() target = '';
  /** Hides the region's shape in the view (it still selects). */
  @property({ type: Boolean, reflect: true }) override hidden = false;

  private data: LayerSource<Volume> | null = null;

  /** A label volume (parsed, a File/Blob or a file's bytes) instead of `src`. */
  set volume(source: LayerSource<Volume> | null) {
    this.data = source;
    this.announceData();
  }

  /** @internal Data assigned through `volume`, for the parent to load. */
  takeAssignedData(): LayerSource<Volume> | null {
    const data = this.data;
    this.data = null;
    return data;
  }
}

/** The tag name of regions. */
export const ROI_TAG = 'bvv-roi';

declare global {
  interface HTMLElementTagNameMap {
    'bvv-roi': BvvRoi;
  }
}
