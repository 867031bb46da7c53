import type { BrainVolumeViewer } from '../../src/brain-volume-viewer.js';

/** One displayed view of a widget: its element, and when everything asked of it is drawn. */
export interface ViewEntry {
  element: BrainVolumeViewer;
  /** Resolves once the layers the widget parses itself are handed over and the element's renderComplete resolved. */
  ready(): Promise<void>;
}

/**
 * The views showing one widget model. The same widget can be displayed in several places (two
 * output cells, a sidecar); the first one still on the page is the primary: it alone forwards events
 * and answers snapshots, so that Python hears each event once.
 */
export class ModelViews {
  private readonly entries: ViewEntry[] = [];

  add(entry: ViewEntry): void {
    this.entries.push(entry);
  }

  remove(entry: ViewEntry): void {
    const index = this.entries.indexOf(entry);
    if (index >= 0) this.entries.splice(index, 1);
  }

  get primary(): ViewEntry | null {
    return this.entries[0] ?? null;
  }

  isPrimary(entry: ViewEntry): boolean {
    return this.entries[0] === entry;
  }
}
