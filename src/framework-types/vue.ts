// Template typing of <brain-volume-viewer> for Vue 3 (Volar / vue-tsc), types only. Use it with
//   import type {} from 'brain-volume-viewer/types/vue';
// (or /// <reference types="brain-volume-viewer/types/vue" /> in env.d.ts). At run time Vue must
// also be told the tag is a custom element: compilerOptions.isCustomElement (docs/embedding.md).
import type { DefineComponent } from 'vue';
import type { BrainVolumeViewerProps, BvvTractsProps } from './attributes.js';

export type * from './attributes.js';
import type { LoadEventDetail, ErrorEventDetail, ProgressEventDetail, RenderEventDetail } from '../events.js';

/** `@load`, `@error`, `@progress`, `@render` listeners in Vue templates. */
export interface BrainVolumeViewerVueEmits {
  onLoad?: (event: CustomEvent<LoadEventDetail>) => void;
  onError?: (event: CustomEvent<ErrorEventDetail>) => void;
  onProgress?: (event: CustomEvent<ProgressEventDetail>) => void;
  onRender?: (event: CustomEvent<RenderEventDetail>) => void;
}

declare module 'vue' {
  interface GlobalComponents {
    'brain-volume-viewer': DefineComponent<BrainVolumeViewerProps & BrainVolumeViewerVueEmits>;
    'bvv-tracts': DefineComponent<BvvTractsProps>;
  }
}
