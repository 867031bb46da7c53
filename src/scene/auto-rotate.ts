import type { ReactiveController, ReactiveControllerHost } from 'lit';

/** Seconds auto-rotation waits after the user last touched the camera. */
const RESUME_AFTER_S = 3;

/** What auto-rotation reads and moves. */
export interface AutoRotateHost extends ReactiveControllerHost, HTMLElement {
  /** Degrees per second; 0 = off. */
  autoRotate: number;
  azimuth: number;
}

/**
 * Turns the camera around the superior axis at `auto-rotate` degrees per second, never when the
 * user asked for reduced motion (prefers-reduced-motion), and not while (or shortly after) the user
 * drags, presses a key or zooms.
 */
export class AutoRotate implements ReactiveController {
  private frame = 0;
  private lastTime = 0;
  private lastInteraction = -Infinity;
  private reducedMotion: MediaQueryList | null = null;

  constructor(private readonly host: AutoRotateHost) {
    host.addController(this);
  }

  hostConnected(): void {
    this.reducedMotion = typeof matchMedia === 'function' ? matchMedia('(prefers-reduced-motion: reduce)') : null;
    for (const type of ['pointerdown', 'keydown', 'wheel'] as const) this.host.addEventListener(type, this.interacted, { passive: true });
  }

  hostDisconnected(): void {
    for (const type of ['pointerdown', 'keydown', 'wheel'] as const) this.host.removeEventListener(type, this.interacted);
    cancelAnimationFrame(this.frame);
    this.frame = 0;
  }

  hostUpdated(): void {
    if (this.active && !this.frame) {
      this.lastTime = performance.now();
      this.frame = requestAnimationFrame(this.tick);
    }
  }

  /** True when the camera should turn by itself now. */
  get active(): boolean {
    return this.host.isConnected && this.host.autoRotate > 0 && !this.reducedMotion?.matches;
  }

  private readonly interacted = () => {
    this.lastInteraction = performance.now();
  };

  private readonly tick = (now: number) => {
    this.frame = 0;
    if (!this.active) return;
    const dt = Math.min(0.1, (now - this.lastTime) / 1000);
    this.lastTime = now;
    if (now - this.lastInteraction > RESUME_AFTER_S * 1000) {
      this.host.azimuth = ((((this.host.azimuth + this.host.autoRotate * dt + 180) % 360) + 360) % 360) - 180;
    }
    this.frame = requestAnimationFrame(this.tick);
  };
}
