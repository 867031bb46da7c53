import type { ReactiveController, ReactiveControllerHost } from 'lit';

/**
 * What became of a frame the scheduler asked for:
 * - 'drawn': the current state is on screen, finished on the GPU;
 * - 'draft': an interactive draft is on screen; the host asks for its refinement (requestFrameAfter);
 * - 'empty': there is nothing to draw into (the element has no size): nothing to wait for until it gets one;
 * - 'deferred': it cannot draw yet (the size is not measured yet, the context is lost): the host
 *   requests a frame again when that changes, and renderComplete waits for it;
 * - 'unavailable': it never will (no WebGL): renderComplete does not wait for it.
 */
export type FrameOutcome = 'drawn' | 'draft' | 'empty' | 'deferred' | 'unavailable';

/** What the scheduler asks its host to do once per animation frame with changes. */
export interface FrameSource {
  /** Draws the current state and resolves once the GPU finished it (see FrameOutcome). */
  drawFrame(): Promise<FrameOutcome>;
}

interface Waiter {
  /** The change this waiter must see on screen. */
  generation: number;
  resolve(): void;
}

/**
 * Render on demand: a dirty flag and one coalesced requestAnimationFrame; nothing is drawn while
 * nothing changed, or while the element is off screen unless someone awaits `renderComplete`.
 *
 * Also answers `renderComplete`. Every change has a generation number; a waiter resolves once no
 * load is pending and a full (not draft) frame of its generation or a later one is finished on the
 * GPU (or there is nothing to draw: no size, no WebGL). So a caller waits for the changes made before
 * it asked, not for changes that keep coming after: under `auto-rotate`, renderComplete is the first
 * finished frame of a camera at least as recent as the call.
 */
export class FrameScheduler implements ReactiveController {
  private dirty = true;
  private frameRequest = 0;
  private drawing = false;
  private visible = false;
  private connected = false;
  private pendingLoads = 0;
  private waiters: Waiter[] = [];
  private observer: IntersectionObserver | null = null;
  /** A refinement waits for this timer (requestFrameAfter); requestFrame draws at once instead. */
  private refineTimer: ReturnType<typeof setTimeout> | 0 = 0;
  /** Generation of the latest change. */
  private requested = 0;
  /** Generation the last full frame (or the last "nothing to draw") showed. */
  private completed = -1;
  /** Resolved when the frame being drawn or the next one is over, whatever became of it (nextFrameDone). */
  private frameDone: (() => void)[] = [];
  /** Frames drawn to completion (full quality), for tests that count work instead of time. */
  framesDrawn = 0;

  constructor(
    private readonly host: ReactiveControllerHost & HTMLElement,
    private readonly source: FrameSource,
  ) {
    host.addController(this);
  }

  hostConnected(): void {
    this.connected = true;
    this.requestFrame();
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
    this.takeFrameDone()();
  }

  /**
   * Settles once the next frame to start is over, whatever became of it (drawn, a draft, deferred), or
   * the element left the page. A frame is drawn only on screen or for a waiter: off screen this waits
   * until one is.
   */
  nextFrameDone(): Promise<void> {
    return new Promise((resolve) => this.frameDone.push(resolve));
  }

  /** Settles the nextFrameDone promises asked for so far (when their frame is over: `settle()`). */
  private takeFrameDone(): () => void {
    const done = this.frameDone;
    this.frameDone = [];
    return () => {
      for (const resolve of done) resolve();
    };
  }

  /** Marks the picture out of date; one frame is drawn at the next animation frame. */
  requestFrame(): void {
    this.cancelRefine();
    this.requested++;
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
    // What the load brought (or its failure, which changes nothing) must be on screen for those who
    // waited for it: a frame of the state as it is now.
    for (const waiter of this.waiters) waiter.generation = Math.max(waiter.generation, this.requested);
    this.settle();
  }

  /** Resolves once nothing is loading and the changes made so far are on screen (see the class). */
  whenComplete(): Promise<void> {
    return new Promise((resolve) => {
      this.waiters.push({ generation: this.requested, resolve });
      // An off-screen viewer draws for someone who waits (a snapshot of a viewer below the fold).
      this.schedule();
      this.settle();
    });
  }

  private schedule(): void {
    if (!this.dirty || this.frameRequest || this.refineTimer || this.drawing || !this.connected) return;
    if (!this.visible && this.waiters.length === 0) return;
    this.frameRequest = requestAnimationFrame(() => void this.tick());
  }

  private async tick(): Promise<void> {
    this.frameRequest = 0;
    if (!this.dirty) return;
    this.dirty = false;
    this.drawing = true;
    const generation = this.requested;
    const frameDone = this.takeFrameDone();
    let outcome: FrameOutcome = 'deferred';
    try {
      outcome = await this.source.drawFrame();
    } finally {
      this.drawing = false;
      frameDone();
    }
    if (outcome === 'deferred') {
      // Drawn again when the host asks (resize, restored context); until then renderComplete waits.
      this.dirty = true;
      return;
    }
    if (outcome === 'drawn') this.framesDrawn++;
    if (outcome === 'empty') this.dirty = true; // drawn once the element gets a size (requestFrame)
    if (outcome !== 'draft') this.completed = Math.max(this.completed, generation);
    if (this.dirty && outcome !== 'empty') this.schedule();
    this.settle();
  }

  private settle(): void {
    if (this.pendingLoads > 0) return;
    const done = this.waiters.filter((w) => w.generation <= this.completed);
    if (done.length === 0) return;
    this.waiters = this.waiters.filter((w) => w.generation > this.completed);
    for (const waiter of done) waiter.resolve();
  }
}
