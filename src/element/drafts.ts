import { testHooks } from '../test-hooks.js';

/** Frames stay drafts (at `interaction-scale`) until the user has not moved the camera for this long. */
export const IDLE_REFINE_DELAY_MS = 150;
/** Smallest `interaction-scale` honoured. */
export const MIN_INTERACTION_SCALE = 0.25;

/**
 * When frames are drafts: from each camera input by the user (drag, pinch, wheel, keys) until
 * IDLE_REFINE_DELAY_MS after the last one, frames are drawn at `interaction-scale`; the full picture
 * follows when the user stops.
 */
export class DraftPolicy {
  private interactionEndsAt = 0;

  /** The user moved the camera now. */
  interacted(): void {
    this.interactionEndsAt = testHooks.now() + IDLE_REFINE_DELAY_MS;
  }

  /** Resolution scale of the next frame: `interactionScale` (at least MIN_INTERACTION_SCALE) while the user interacts, else 1. */
  scale(interactionScale: number): number {
    if (!(interactionScale > 0 && interactionScale < 1) || testHooks.now() >= this.interactionEndsAt) return 1;
    return Math.max(MIN_INTERACTION_SCALE, interactionScale);
  }

  /** Milliseconds until the interaction counts as over (0 when it is). */
  refineDelayMs(): number {
    return Math.max(0, this.interactionEndsAt - testHooks.now());
  }
}
