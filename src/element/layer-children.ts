import type { ReactiveController, ReactiveControllerHost } from 'lit';
import { BvvTracts } from '../layers/bvv-tracts.js';
import { BvvVolume } from '../layers/bvv-volume.js';
import { BvvRoi } from '../layers/bvv-roi.js';
import { LAYER_CHANGE_EVENT, type LayerChangeDetail } from '../layers/layer-element.js';

/** What the viewer does with its layer children. */
export interface LayerChildrenHandlers {
  /** The `<bvv-tracts>` children, in document order, after any was added, removed or moved. */
  tractChildren(children: BvvTracts[]): void;
  /** A `<bvv-tracts>` child's properties changed. */
  tractChanged(child: BvvTracts, changed: string[]): void;
  /** The `<bvv-volume>` children (overlays), in document order, after any was added, removed or moved. */
  volumeChildren(children: BvvVolume[]): void;
  /** A `<bvv-volume>` child's properties changed. */
  volumeChanged(child: BvvVolume, changed: string[]): void;
  /** The `<bvv-roi>` children (regions), in document order. */
  roiChildren(children: BvvRoi[]): void;
  /** A `<bvv-roi>` child's properties changed. */
  roiChanged(child: BvvRoi, changed: string[]): void;
}

/**
 * Notices the viewer's light-DOM layer children: one MutationObserver on the viewer's child list
 * (added, removed, reordered children) and the `bvv-layer-change` events they fire when an
 * attribute or their data changes. Children of a nested element are not this viewer's.
 */
export class LayerChildren implements ReactiveController {
  private observer: MutationObserver | null = null;

  constructor(
    private readonly host: ReactiveControllerHost & HTMLElement,
    private readonly handlers: LayerChildrenHandlers,
  ) {
    host.addController(this);
  }

  hostConnected(): void {
    this.observer = new MutationObserver(() => this.sync());
    this.observer.observe(this.host, { childList: true });
    this.host.addEventListener(LAYER_CHANGE_EVENT, this.onChange);
    this.sync();
  }

  hostDisconnected(): void {
    this.observer?.disconnect();
    this.observer = null;
    this.host.removeEventListener(LAYER_CHANGE_EVENT, this.onChange);
  }

  /** The children as they are now. */
  sync(): void {
    const children = [...this.host.children];
    this.handlers.tractChildren(children.filter((child): child is BvvTracts => child instanceof BvvTracts));
    this.handlers.volumeChildren(children.filter((child): child is BvvVolume => child instanceof BvvVolume));
    this.handlers.roiChildren(children.filter((child): child is BvvRoi => child instanceof BvvRoi));
  }

  private readonly onChange = (event: Event) => {
    const child = event.target;
    if (!(child instanceof BvvTracts || child instanceof BvvVolume || child instanceof BvvRoi) || child.parentElement !== this.host) return;
    event.stopPropagation();
    const changed = (event as CustomEvent<LayerChangeDetail>).detail.changed;
    if (child instanceof BvvTracts) this.handlers.tractChanged(child, changed);
    else if (child instanceof BvvVolume) this.handlers.volumeChanged(child, changed);
    else this.handlers.roiChanged(child, changed);
  };
}
