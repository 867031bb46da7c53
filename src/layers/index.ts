// The viewer's layer children. Defined before the viewer itself (src/brain-volume-viewer.ts), so a
// viewer upgraded by the same script finds its children upgraded already.
import { BvvTracts, TRACTS_TAG } from './bvv-tracts.js';
import { BvvVolume, VOLUME_TAG } from './bvv-volume.js';
import { BvvRoi, ROI_TAG } from './bvv-roi.js';

export { BvvTracts, TRACTS_TAG, type TractLayerSummary } from './bvv-tracts.js';
export { BvvVolume, VOLUME_TAG, type VolumeLayerSummary } from './bvv-volume.js';
export { BvvRoi, ROI_TAG } from './bvv-roi.js';
export { BvvLayerElement, LAYER_CHANGE_EVENT, type LayerChangeDetail, type LayerStatus } from './layer-element.js';

// Guarded as the viewer is: loading the script twice, or importing it in Node, does nothing.
if (typeof customElements !== 'undefined') {
  if (!customElements.get(TRACTS_TAG)) customElements.define(TRACTS_TAG, BvvTracts);
  if (!customElements.get(VOLUME_TAG)) customElements.define(VOLUME_TAG, BvvVolume);
  if (!customElements.get(ROI_TAG)) customElements.define(ROI_TAG, BvvRoi);
}
