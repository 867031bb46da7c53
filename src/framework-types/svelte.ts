// Template typing of <brain-volume-viewer> for Svelte 5 with TypeScript (svelte-check), types only.
// Use it with
//   import type {} from 'brain-volume-viewer/types/svelte';
// in a .d.ts or <script lang="ts"> of the project. Svelte assigns a property when the (defined)
// element has a setter of that name and writes an attribute otherwise.
import type { HTMLAttributes } from 'svelte/elements';
import type { BrainVolumeViewer } from '../brain-volume-viewer.js';
import type { BrainVolumeViewerEventMap } from '../events.js';
import type { BvvTracts } from '../layers/bvv-tracts.js';
import type { BrainVolumeViewerEventHandlers, BrainVolumeViewerProps, BvvTractsProps } from './attributes.js';

export type * from './attributes.js';

/** Svelte 4 style `on:load` etc. (still accepted by Svelte 5 outside runes mode). */
type LegacyEventDirectives = {
  [K in keyof BrainVolumeViewerEventMap as `on:${K}`]?: (event: BrainVolumeViewerEventMap[K]) => void;
};

type Own = BrainVolumeViewerProps & BrainVolumeViewerEventHandlers & LegacyEventDirectives;

/** The attributes, properties and events of `<brain-volume-viewer>` in a Svelte template. */
export type BrainVolumeViewerSvelteProps = Omit<HTMLAttributes<BrainVolumeViewer>, keyof Own> & Own;

/** The attributes and properties of `<bvv-tracts>` in a Svelte template. */
export type BvvTractsSvelteProps = Omit<HTMLAttributes<BvvTracts>, keyof BvvTractsProps> & BvvTractsProps;

declare module 'svelte/elements' {
  interface SvelteHTMLElements {
    'brain-volume-viewer': BrainVolumeViewerSvelteProps;
    'bvv-tracts': BvvTractsSvelteProps;
  }
}
