// Types only (no runtime code): what `<brain-volume-viewer>` accepts from a template or JSX, shared
// by the framework declarations next to this file (react.ts, vue.ts, svelte.ts). Emitted by tsc to
// dist/types/framework-types/ and published as `brain-volume-viewer/types/<framework>`.
import type { BrainVolumeViewer } from '../brain-volume-viewer.js';
import type { BvvTracts } from '../layers/bvv-tracts.js';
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
  /** MB per tract layer; 0 = automatic. */
  'gpu-memory-budget'?: NumberAttribute;
  /** MiB of voxels an OME-Zarr `src` may bring; 0 = the device default. */
  'max-volume-mb'?: NumberAttribute;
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
  /** The root's tract layers: as the `<bvv-tracts>` attribute of the same name without `tract-`. */
  'tract-color'?: string;
  'tract-colormap'?: TractColormap;
  'tract-range'?: string;
  'tract-threshold'?: string;
  'tract-opacity'?: NumberAttribute;
  'tract-shape'?: 'lines' | 'tubes';
  'tract-width'?: NumberAttribute;
  'tract-radius'?: NumberAttribute;
  /** Boolean attribute, as `hide-volume`. */
  'tract-lighting'?: boolean | '';
  /** Boolean attribute, as `hide-volume`. */
  'tract-endpoints'?: boolean | '';
  'tract-fraction'?: NumberAttribute;
  'max-tracts'?: NumberAttribute;
  'tract-groups'?: string;
  /** Boolean attribute, as `hide-volume`. */
  'hide-colorbar'?: boolean | '';
  'render-mode'?: 'composite' | 'mip' | 'minip';
  colormap?: TractColormap;
  /** "x y z" RAS+ mm: where the slice planes cross. */
  slices?: string;
  /** Any of "axial coronal sagittal". */
  'show-slices'?: string;
  'slice-opacity'?: NumberAttribute;
  /** Boolean attribute, as `hide-volume`. */
  crosshair?: boolean | '';
  /** mm around the shown slice planes. */
  'tract-slab'?: NumberAttribute;
  /** "a b c d, ...": half-spaces a x + b y + c z > d cut away. */
  'clip-planes'?: string;
  /** "x0 y0 z0 x1 y1 z1" RAS+ mm. */
  'clip-box'?: string;
  /** Any of "volume tracts surfaces network slices". */
  'clip-layers'?: string;
  /** On unless "false". */
  'pick-moves-slices'?: 'true' | 'false' | '';
}

/** The colour maps of the scalar colourings. */
export type TractColormap = 'grey' | 'hot' | 'viridis' | 'cool' | 'blue-white-red' | 'cool-warm';

/** The attributes of a `<bvv-tracts>` layer child (docs/api.md, "Tract layers"). */
export interface BvvTractsAttributes {
  src?: string;
  label?: string;
  /** `direction`, `local`, `random`, a CSS colour, `dps:NAME`, `dpv:NAME`, `weights:URL` or `tsf:URL`. */
  color?: string;
  colormap?: TractColormap;
  /** "lo hi". */
  range?: string;
  /** "lo hi". */
  threshold?: string;
  opacity?: NumberAttribute;
  shape?: 'lines' | 'tubes';
  width?: NumberAttribute;
  radius?: NumberAttribute;
  /** Boolean attribute, as `hide-volume`. */
  lighting?: boolean | '';
  /** Boolean attribute, as `hide-volume`. */
  endpoints?: boolean | '';
  fraction?: NumberAttribute;
  'max-tracts'?: NumberAttribute;
  'min-length'?: NumberAttribute;
  /** "x y z" mm. */
  offset?: string;
  /** 16 numbers, row-major. */
  transform?: string;
  groups?: string;
  /** Boolean attribute, as `hide-volume`. */
  hidden?: boolean | '';
}

/** Properties of `<bvv-tracts>` a framework can assign. */
export type BvvTractsProperties = Partial<Pick<BvvTracts, 'maxTracts' | 'minLength'>> & {
  /** Parsed tracts, a File/Blob, an ArrayBuffer or typed array of a file's bytes; null removes them. */
  tractogram?: LayerSource<Tractogram> | null;
};

/** Everything a template may set on `<bvv-tracts>`. */
export type BvvTractsProps = BvvTractsAttributes & BvvTractsProperties;

/** Properties a framework can assign (React 19, Vue `.prop`, Svelte): the camelCase ones and those without an attribute. */
export type BrainVolumeViewerProperties = Partial<
  Pick<
    BrainVolumeViewer,
    | 'minTractLength'
    | 'tractOffset'
    | 'maxMosaicSize'
    | 'gpuMemoryBudget'
    | 'maxVolumeMb'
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
  /** A parsed Tractogram, a File/Blob, an ArrayBuffer or typed array of a file's bytes, or an array of those (one layer each); null removes them. */
  tractogram?: LayerSource<Tractogram> | readonly LayerSource<Tractogram>[] | null;
};

/** Everything a template may set on the element: its attributes and its assignable properties. */
export type BrainVolumeViewerProps = BrainVolumeViewerAttributes & BrainVolumeViewerProperties;

/** The element's event names. */
export type BrainVolumeViewerEventName = keyof BrainVolumeViewerEventMap;

/** `on<event>` handlers (lower case, as Svelte 5 and React 19 take them for custom elements). */
export type BrainVolumeViewerEventHandlers = {
  [K in BrainVolumeViewerEventName as `on${K}`]?: (event: BrainVolumeViewerEventMap[K]) => void;
};
