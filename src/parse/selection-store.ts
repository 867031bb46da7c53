// What the parse worker keeps to evaluate the regions' selection off the page: each tract layer's
// streamlines, placed in the world, and the label volumes of label regions, between requests (a
// region moved sends the regions alone). No DOM: the worker runs it, and the unit tests in Node.
import type { Volume } from '../loaders/types.js';
import { placedPoints, regionSelection, type Region, type SelectionTracts } from '../tracts/selection.js';
import type { SelectRequest, WireRegion } from './protocol.js';

export class SelectionStore {
  private readonly sets = new Map<number, SelectionTracts>();
  private readonly volumes = new Map<number, Volume>();

  /** Applies a request: a `select` answers its selection (1 per selected streamline); a `select-drop` nothing. */
  handle(request: SelectRequest): Uint8Array | null {
    if (request.kind === 'select-drop') {
      for (const set of request.sets) this.sets.delete(set);
      for (const volume of request.volumes) this.volumes.delete(volume);
      return null;
    }
    if (request.tracts) {
      const { points, offsets, placement } = request.tracts;
      this.sets.set(request.set, { points: placedPoints(points, placement), offsets });
    }
    for (const { id, volume } of request.volumes ?? []) this.volumes.set(id, volume);
    const tracts = this.sets.get(request.set);
    if (!tracts) throw new Error(`the parse worker holds no streamlines for selection set ${request.set}`);
    return regionSelection(tracts, request.regions.map((region) => this.region(region)));
  }

  /** How many sets and volumes it holds (for tests). */
  get held(): { sets: number; volumes: number } {
    return { sets: this.sets.size, volumes: this.volumes.size };
  }

  private region({ mode, shape }: WireRegion): Region {
    if (shape.kind !== 'labels') return { mode, shape };
    const volume = this.volumes.get(shape.volume);
    if (!volume) throw new Error(`the parse worker holds no label volume ${shape.volume}`);
    return { mode, shape: { ...shape, volume, labels: shape.labels ? new Set(shape.labels) : null } };
  }
}
