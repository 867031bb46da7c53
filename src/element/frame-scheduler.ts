import type { ReactiveController, ReactiveControllerHost } from 'lit';

/** What became of a frame the scheduler asked for. */
export type FrameOutcome = 'drawn' | 'deferred' | 'unavailable';

/** What the scheduler asks its host to do once per animation frame with changes. */
export interface FrameSource {
  /**
   * Draws the current state and resolves once the GPU finished it: 'drawn'; 'deferred' when it cannot
   * draw yet (zero size, context lost: the caller requests a frame again when that changes);
   * 'unavailable' when it never will (no WebGL), which renderComplete does not wait for.
   */
  drawFrame(): Promise<FrameOutcome>;
}

/**
 * Render on demand: a dirty flag and one coalesced requestAnimationFrame; nothing is drawn while
 * nothing changed or while the element is off screen. Also answers `renderComplete`: resolved once
 * no load is pending and the latest state is drawn and finished on the GPU.
 */
export class FrameScheduler implements ReactiveController {
  private dirty = true;
  private frameRequest = 0;
  private drawing = false;
  private visible = false;
  private connected = false;
  private pendingLoads = 0;
  private waiters: (() => void)[] = [];
  private observer: IntersectionObserver | null = null;
  /** A refinement waits for this timer (requestFrameAfter); requestFrame draws at once instead. */
  private refineTimer: ReturnType<typeof setTimeout> | 0 = 0;

  constructor(
    private readonly host: ReactiveControllerHost & HTMLElement,
    private readonly source: FrameSource,
  ) {
    host.addController(this);
  }

  hostConnected(): void {
    this.connected = true;
    this.dirty = true;
    // NOTE: IntersectionObserver reports once right after observe(), so off-screen viewers never draw.
    this.observer = new IntersectionObserver((entries) => {
      const entry = entries[entries.length - 1];
      this.visible = entry ? entry.isIntersecting : this.visible;
      this.schedule();
    });
    this.observer.observe(this.host);
  }

  hostDisconnected(): void {
    this.connected = false;
    this.observer?.disconnect();
    this.observer = null;
    if (this.frameRequest) cancelAnimationFrame(this.frameRequest);
    this.frameRequest = 0;
    this.cancelRefine();
  }

  /** Marks the picture out of date; one frame is drawn at the next animation frame. */
  requestFrame(): void {
    this.cancelRefine();
    this.dirty = true;
    this.schedule();
  }

  /**
   * The picture on screen is a draft (drawn while the user interacts): draw the state again after
   * `delayMs` unless something asks for a frame sooner. renderComplete waits for that frame.
   */
  requestFrameAfter(delayMs: number): void {
    this.cancelRefine();
    this.dirty = true;
    this.refineTimer = setTimeout(() => {
      this.refineTimer = 0;
      this.schedule();
    }, delayMs);
  }

  private cancelRefine(): void {
    if (this.refineTimer) clearTimeout(this.refineTimer);
    this.refineTimer = 0;
  }

  /** A layer started loading: renderComplete waits for it. */
  beginLoad(): void {
    this.pendingLoads++;
  }

  /** A layer finished or failed loading. */
  endLoad(): void {
    this.pendingLoads = Math.max(0, this.pendingLoads - 1);
    this.settle();
  }

  /** Resolves once nothing is loading and the current state is on screen, finished on the GPU. */
  whenComplete(): Promise<void> {
    return new Promise((resolve) => {
      this.waiters.push(resolve);
      this.settle();
    });
  }

  private schedule(): void {
    if (!this.dirty || this.frameRequest || this.refineTimer || this.drawing || !this.connected || !this.visible) return;
    this.frameRequest = requestAnimationFrame(() => void this.tick());
  }

  private async tick(): Promise<void> {
    this.frameRequest = 0;
    if (!this.dirty) return;
    this.dirty = false;
    this.drawing = true;
    let outcome: FrameOutcome = 'deferred';
    try {
      outcome = await this.source.drawFrame();
    } finally {
      this.drawing = false;
    }
    if (outcome === 'deferred') {
      this.dirty = true;
      return;
    }
    if (this.dirty) this.schedule();
    else this.settle();
  }

  private settle(): void {
    if (this.dirty || this.drawing || this.frameRequest || this.refineTimer || this.pendingLoads > 0) return;
    const waiters = this.waiters;
    this.waiters = [];
    for (const resolve of waiters) resolve();
  }
}
