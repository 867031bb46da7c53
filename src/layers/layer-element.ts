import { ReactiveElement, type PropertyValues } from 'lit';
import { property } from 'lit/decorators.js';

/** Fired (bubbling) by a layer child whenever one of its properties changes: the parent viewer listens. */
export const LAYER_CHANGE_EVENT = 'bvv-layer-change';

export interface LayerChangeDetail {
  /** The properties that changed (camelCase names), or 'data' when data was assigned. */
  changed: string[];
}

/** What the parent tells a child about its load: shown to scripts as the child's `status`. */
export type LayerStatus = 'empty' | 'loading' | 'loaded' | 'error';

/**
 * The base of the viewer's layer children (`<bvv-tracts>`, and later `<bvv-volume>`, `<bvv-roi>`):
 * like `<source>` and `<track>` under `<video>`, a child describes and the parent renders. A child
 * holds its attributes (as reactive properties) and data assigned to it, and announces every change
 * with a bubbling `bvv-layer-change` event; the viewer it is a child of loads, owns every GPU object
 * and decides when to draw. It renders nothing itself (no shadow root, no content).
 */
export abstract class BvvLayerElement extends ReactiveElement {
  /** The layer kind the parent files this child under. */
  abstract readonly layerKind: string;

  /** URL of the layer's file; setting it again (even to the same value) reloads. */
  @property({ hasChanged: () => true }) src = '';
  /** A name for the layer in the controls panel, the progress display and messages. */
  @property() label = '';

  private loadStatus: LayerStatus = 'empty';

  /** Where the child's load stands (the parent sets it). */
  get status(): LayerStatus {
    return this.loadStatus;
  }

  /** @internal The parent viewer reports the load's state. */
  setStatus(status: LayerStatus): void {
    this.loadStatus = status;
  }

  protected override createRenderRoot(): HTMLElement {
    return this;
  }

  /** Announces data assigned through a property (not an attribute). */
  protected announceData(): void {
    this.dispatchEvent(new CustomEvent<LayerChangeDetail>(LAYER_CHANGE_EVENT, { bubbles: true, detail: { changed: ['data'] } }));
  }

  private announcedFirst = false;

  protected override updated(changed: PropertyValues<this>): void {
    super.updated(changed);
    // The first update lists every property set at construction: an empty `src` then is no change (it
    // would stop data assigned meanwhile from loading).
    const first = !this.announcedFirst;
    this.announcedFirst = true;
    const names = [...changed.keys()].map(String).filter((name) => !(first && name === 'src' && this.src === ''));
    this.dispatchEvent(new CustomEvent<LayerChangeDetail>(LAYER_CHANGE_EVENT, { bubbles: true, detail: { changed: names } }));
  }
}
