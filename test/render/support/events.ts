// Waiting for the viewer's events in render tests (no timing: the promise settles on the event).
import type { BrainVolumeViewer } from '../../../src/brain-volume-viewer.js';

/** The detail of the next `type` event on the viewer that `accept` takes. */
export function nextEvent<T>(viewer: BrainVolumeViewer, type: string, accept: (detail: T) => boolean = () => true): Promise<T> {
  return new Promise((resolve) => {
    const listener = (event: Event) => {
      const detail = (event as CustomEvent<T>).detail;
      if (!accept(detail)) return;
      viewer.removeEventListener(type, listener);
      resolve(detail);
    };
    viewer.addEventListener(type, listener);
  });
}
