// JSX typing of <brain-volume-viewer> for React 18 and 19 (`@types/react`), types only. Use it with
//   import type {} from 'brain-volume-viewer/types/react';
// (or /// <reference types="brain-volume-viewer/types/react" />) once in the project.
//
// React 19 assigns a prop as a property when the element has one (`opacity={4}`, `volume={v}`,
// `minTractLength={20}`) and writes the rest as attributes; React 18 writes every prop as an attribute
// string, so there use the kebab-case names and set `volume` / `requestInit` through a ref.
import type { DetailedHTMLProps, HTMLAttributes } from 'react';
import type { BrainVolumeViewer } from '../brain-volume-viewer.js';
import type { BvvTracts } from '../layers/bvv-tracts.js';
import type { BrainVolumeViewerEventHandlers, BrainVolumeViewerProps, BvvTractsProps } from './attributes.js';

export type * from './attributes.js';

/** The props of `<brain-volume-viewer>` in React JSX (`ref` gives the element). */
export type BrainVolumeViewerJsxProps = DetailedHTMLProps<HTMLAttributes<BrainVolumeViewer>, BrainVolumeViewer> &
  BrainVolumeViewerProps &
  BrainVolumeViewerEventHandlers & {
    /** React 19 writes unknown props as attributes: `class` works as well as `className`. */
    class?: string;
  };

/** The props of `<bvv-tracts>` in React JSX. */
export type BvvTractsJsxProps = DetailedHTMLProps<HTMLAttributes<BvvTracts>, BvvTracts> & BvvTractsProps & { class?: string };

declare module 'react' {
  // eslint-disable-next-line @typescript-eslint/no-namespace
  namespace JSX {
    interface IntrinsicElements {
      'brain-volume-viewer': BrainVolumeViewerJsxProps;
      'bvv-tracts': BvvTractsJsxProps;
    }
  }
}

// The global JSX namespace: older @types/react (18) and tools that still read it.
declare global {
  // eslint-disable-next-line @typescript-eslint/no-namespace
  namespace JSX {
    interface IntrinsicElements {
      'brain-volume-viewer': BrainVolumeViewerJsxProps;
      'bvv-tracts': BvvTractsJsxProps;
    }
  }
}
