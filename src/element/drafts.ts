import type { RenderQuality } from '../events.js';
import { PICTURE_HOLD_MAX_MS } from '../parse/stream-tracts.js';
import { testHooks } from '../test-hooks.js';
import { DRAFT_SEGMENT_BUDGET } from '../tracts/fibre-geometry.js';

/** Frames stay drafts (at `interaction-scale`) until the user has not moved the camera for this long. */
export const IDLE_REFINE_DELAY_MS = 150;
/** Smallest `interaction-scale` honoured. */
export const MIN_INTERACTION_SCALE = 0.25;
/** A draft aims to be finished on the GPU this long after its first draw call (the `render` event's `ms`). */
export const DRAFT_TARGET_MS = 80;
/** The fewest and the most tract segments a draft's budget comes to. */
export const MIN_DRAFT_SEGMENTS = 10_000;
export const MAX_DRAFT_SEGMENTS = 2_000_000;

/**
 * The segment budget of the next draft, after one that took `ms` with a budget of `budget` segments,
 * of which its tracts drew `drawn` (`cut`: the budget left out tracts of some layer). A draft's time
 * is taken to be proportional to its segments: the budget is scaled by DRAFT_TARGET_MS / ms, at most
 * halved or doubled at a time, within MIN_DRAFT_SEGMENTS and MAX_DRAFT_SEGMENTS. A quick draft that
 * drew every tract keeps its budget (a larger one would draw nothing more); a slow one scales what it
 * drew. A draft without tracts changes nothing. Where the volume alone takes longer than the target,
 * the budget comes down to MIN_DRAFT_SEGMENTS.
 */
export function nextDraftSegments(budget: number, drawn: number, cut: boolean, ms: number): number {
  if (!(ms > 0) || !(drawn > 0)) return budget;
  const factor = Math.min(2, Math.max(0.5, DRAFT_TARGET_MS / ms));
  if (factor >= 1 && !cut) return budget;
  return Math.round(Math.min(MAX_DRAFT_SEGMENTS, Math.max(MIN_DRAFT_SEGMENTS, (cut ? budget : drawn) * factor)));
}

/**
 * When frames are drafts: from each camera input by the user (drag, pinch, wheel, keys) until
 * IDLE_REFINE_DELAY_MS after the last one, frames are drawn at `interaction-scale`, with a budget of
 * tract segments fitted to DRAFT_TARGET_MS; the full picture follows when the user stops. A preview
 * (the first streamlines of a download) is one such draft, its full picture drawn right after it.
 */
export class DraftPolicy {
  private interactionEndsAt = 0;
  /** Until then the next frame is a preview: a draft drawn at once, with its full picture right after it. */
  private previewUntil = 0;
  /** Tract segments the next draft may draw (DRAFT_SEGMENT_BUDGET at first, then fitted to DRAFT_TARGET_MS). */
  segments = DRAFT_SEGMENT_BUDGET;

  /** A draft was drawn: `ms` its `render` time, `drawn` the tract segments it drew, `cut` whether its budget left some out. */
  drawn(ms: number, drawn: number, cut: boolean): void {
    this.segments = nextDraftSegments(this.segments, drawn, cut, ms);
  }

  /** The user moved the camera now. */
  interacted(): void {
    this.interactionEndsAt = testHooks.now() + IDLE_REFINE_DELAY_MS;
  }

  /**
   * The first streamlines of a tract file still downloading came: the next frame is a draft, so that
   * they show as soon as a draft can be drawn (the full frame of the same state follows at once). A
   * viewer off screen draws no frame: a preview not drawn within PICTURE_HOLD_MAX_MS (as long as the
   * download waits for it) is dropped, and the viewer draws in full once it shows.
   */
  preview(): void {
    this.previewUntil = testHooks.now() + PICTURE_HOLD_MAX_MS;
  }

  /**
   * The next frame's resolution scale and quality: `interactionScale` (at least MIN_INTERACTION_SCALE)
   * while the user interacts ('interactive') or for a preview asked for since the last frame
   * ('preview'), else 1 ('full'). `interaction-scale="1"` draws every frame in full.
   */
  nextFrame(interactionScale: number): { scale: number; quality: RenderQuality } {
    const now = testHooks.now();
    const preview = now < this.previewUntil;
    this.previewUntil = 0;
    const quality = now < this.interactionEndsAt ? 'interactive' : preview ? 'preview' : 'full';
    if (quality === 'full' || !(interactionScale > 0 && interactionScale < 1)) return { scale: 1, quality: 'full' };
    return { scale: Math.max(MIN_INTERACTION_SCALE, interactionScale), quality };
  }

  /** Milliseconds until the interaction counts as over (0 when it is). */
  refineDelayMs(): number {
    return Math.max(0, this.interactionEndsAt - testHooks.now());
  }
}
