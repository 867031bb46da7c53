// Types only (no runtime code): what `<brain-volume-viewer>` accepts from a template or JSX, shared
// by the framework declarations next to this file (react.ts, vue.ts, svelte.ts). Emitted by tsc to
// dist/types/framework-types/ and published as `brain-volume-viewer/types/<framework>`.
import type { BrainVolumeViewer } from '../brain-volume-viewer.js';
import type { LayerSource } from '../element/layer-loader.js';
import type { BrainVolumeViewerEventMap } from '../events.js';
import type { Tractogram, Volume } from '../loaders/types.js';
import type { RendererRequest } from '../render/capabilities.js';

/** A number attribute: frameworks that write attributes turn numbers into strings. */
type NumberAttribute = number | string;

/**
 * The element's HTML attributes (kebab-case), as any framework can write them with setAttribute.
 * Values are strings in HTML; numbers are accepted because every framework stringifies them.
 */
export interface BrainVolumeViewerAttributes {
  src?: string;
  tracts?: string;
  opacity?: NumberAttribute;
  light?: NumberAttribute;
  steps?: NumberAttribute;
  'min-tract-length'?: NumberAttribute;
  /** "x y z" in mm. */
  'tract-offset'?: string;
  azimuth?: NumberAttribute;
  elevation?: NumberAttribute;
  zoom?: NumberAttribute;
  /** "min max" in the volume's scaled units. */
  window?: string;
  renderer?: RendererRequest;
  'max-mosaic-size'?: NumberAttribute;
  'mosaic-slices'?: NumberAttribute;
  'mosaic-columns'?: NumberAttribute;
  /** #rgb or #rrggbb. */
  background?: string;
  /**
   * Boolean attribute: present = on, whatever its value. Give `true` or leave it out; a framework
   * that writes `false` as the string "false" (React 18) would turn it on.
   */
  'hide-volume'?: boolean | '';
  /** Boolean attribute, as `hide-volume`. */
  'hide-tracts'?: boolean | '';
  crossorigin?: 'anonymous' | 'use-credentials' | '';
}

/** Properties a framework can assign (React 19, Vue `.prop`, Svelte): the camelCase ones and those without an attribute. */
export type BrainVolumeViewerProperties = Partial<
  Pick<
    BrainVolumeViewer,
    | 'minTractLength'
    | 'tractOffset'
    | 'maxMosaicSize'
    | 'mosaicSlices'
    | 'mosaicColumns'
    | 'hideVolume'
    | 'hideTracts'
    | 'requestInit'
    | 'fetchBytes'
  >
> & {
  /** A parsed Volume, a File/Blob, an ArrayBuffer or typed array of a file's bytes; null removes it. */
  volume?: LayerSource<Volume> | null;
  /** A parsed Tractogram, a File/Blob, an ArrayBuffer or typed array of a file's bytes; null removes it. */
  tractogram?: LayerSource<Tractogram> | null;
};

/** Everything a template may set on the element: its attributes and its assignable properties. */
export type BrainVolumeViewerProps = BrainVolumeViewerAttributes & BrainVolumeViewerProperties;

/** The element's event names. */
export type BrainVolumeViewerEventName = keyof BrainVolumeViewerEventMap;

/** `on<event>` handlers (lower case, as Svelte 5 and React 19 take them for custom elements). */
export type BrainVolumeViewerEventHandlers = {
  [K in BrainVolumeViewerEventName as `on${K}`]?: (event: BrainVolumeViewerEventMap[K]) => void;
};
