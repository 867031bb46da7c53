import type { ReactiveController, ReactiveControllerHost } from 'lit';
import { clampZoom } from './camera.js';

/** Degrees of orbit per CSS pixel of drag. */
const DRAG_DEG_PER_PX = 0.4;
/** Degrees of orbit per arrow-key press. */
const KEY_ORBIT_DEG = 5;
/** Zoom factor per +/- key press and per 100 px of wheel delta. */
const ZOOM_STEP = 1.1;
/** Elevation stops short of the poles, where azimuth loses meaning. */
const MAX_ELEVATION_DEG = 89;

/** The camera properties the controls change. */
export interface OrbitHost extends ReactiveControllerHost, HTMLElement {
  azimuth: number;
  elevation: number;
  zoom: number;
}

/**
 * Orbit by mouse or one-finger drag and arrow keys; zoom by pinch, +/- keys, and the wheel only
 * while the element has focus, so page scrolling is never hijacked.
 */
export class OrbitControls implements ReactiveController {
  private readonly pointers = new Map<number, { x: number; y: number }>();
  private pinchDistance = 0;

  constructor(
    private readonly host: OrbitHost,
    /** Called on every camera change made by the user (drag, pinch, wheel, keys), before it applies. */
    private readonly onInput: () => void = () => {},
  ) {
    host.addController(this);
  }

  hostConnected(): void {
    const host = this.host;
    host.addEventListener('pointerdown', this.onPointerDown);
    host.addEventListener('pointermove', this.onPointerMove);
    host.addEventListener('pointerup', this.onPointerUp);
    host.addEventListener('pointercancel', this.onPointerUp);
    host.addEventListener('wheel', this.onWheel, { passive: false });
    host.addEventListener('keydown', this.onKeyDown);
  }

  hostDisconnected(): void {
    const host = this.host;
    host.removeEventListener('pointerdown', this.onPointerDown);
    host.removeEventListener('pointermove', this.onPointerMove);
    host.removeEventListener('pointerup', this.onPointerUp);
    host.removeEventListener('pointercancel', this.onPointerUp);
    host.removeEventListener('wheel', this.onWheel);
    host.removeEventListener('keydown', this.onKeyDown);
    this.pointers.clear();
  }

  /** Moves the camera so the brain follows the pointer: a drag to the right turns it to the right. */
  orbit(dxDeg: number, dyDeg: number): void {
    this.onInput();
    const host = this.host;
    host.azimuth = wrapDegrees(host.azimuth + dxDeg);
    host.elevation = Math.max(-MAX_ELEVATION_DEG, Math.min(MAX_ELEVATION_DEG, host.elevation + dyDeg));
  }

  zoomBy(factor: number): void {
    this.onInput();
    this.host.zoom = clampZoom(this.host.zoom * factor);
  }

  private readonly onPointerDown = (event: PointerEvent) => {
    if (event.button !== 0 && event.pointerType === 'mouse') return;
    if (!(event.composedPath()[0] instanceof HTMLCanvasElement)) return;
    this.pointers.set(event.pointerId, { x: event.clientX, y: event.clientY });
    capturePointer(event);
    this.pinchDistance = this.currentPinchDistance();
  };

  private readonly onPointerMove = (event: PointerEvent) => {
    const last = this.pointers.get(event.pointerId);
    if (!last) return;
    const dx = event.clientX - last.x;
    const dy = event.clientY - last.y;
    this.pointers.set(event.pointerId, { x: event.clientX, y: event.clientY });
    if (this.pointers.size === 1) {
      this.orbit(dx * DRAG_DEG_PER_PX, dy * DRAG_DEG_PER_PX);
    } else if (this.pointers.size === 2) {
      const distance = this.currentPinchDistance();
      if (this.pinchDistance > 0 && distance > 0) this.zoomBy(distance / this.pinchDistance);
      this.pinchDistance = distance;
    }
  };

  private readonly onPointerUp = (event: PointerEvent) => {
    this.pointers.delete(event.pointerId);
    this.pinchDistance = this.currentPinchDistance();
  };

  private readonly onWheel = (event: WheelEvent) => {
    if (!this.host.matches(':focus, :focus-within')) return;
    event.preventDefault();
    const pixels = event.deltaMode === WheelEvent.DOM_DELTA_LINE ? event.deltaY * 16 : event.deltaY;
    this.zoomBy(ZOOM_STEP ** (-pixels / 100));
  };

  private readonly onKeyDown = (event: KeyboardEvent) => {
    // Keys typed into the built-in controls (a slider's arrows) belong to them, not to the camera.
    const origin = event.composedPath()[0];
    if (origin instanceof HTMLElement && origin !== this.host && origin.closest('input, select, textarea, button, [contenteditable]')) return;
    const actions: Record<string, () => void> = {
      ArrowLeft: () => this.orbit(-KEY_ORBIT_DEG, 0),
      ArrowRight: () => this.orbit(KEY_ORBIT_DEG, 0),
      ArrowUp: () => this.orbit(0, KEY_ORBIT_DEG),
      ArrowDown: () => this.orbit(0, -KEY_ORBIT_DEG),
      '+': () => this.zoomBy(ZOOM_STEP),
      '=': () => this.zoomBy(ZOOM_STEP),
      '-': () => this.zoomBy(1 / ZOOM_STEP),
    };
    const action = actions[event.key];
    if (!action || event.altKey || event.ctrlKey || event.metaKey) return;
    event.preventDefault();
    action();
  };

  private currentPinchDistance(): number {
    if (this.pointers.size !== 2) return 0;
    const [a, b] = [...this.pointers.values()];
    return Math.hypot(a!.x - b!.x, a!.y - b!.y);
  }
}

/**
 * Keeps a drag's moves coming to the element when the pointer leaves it. NOTE: setPointerCapture
 * throws NotFoundError for a pointer that is no longer active (released before the handler ran, or
 * a synthetic event of a portal's own gesture code); the drag then works without capture.
 */
export function capturePointer(event: PointerEvent): void {
  try {
    (event.target as Element).setPointerCapture?.(event.pointerId);
  } catch {
    // Not an active pointer: nothing to capture.
  }
}

/** Degrees folded into (-180, 180]. */
function wrapDegrees(deg: number): number {
  const wrapped = ((((deg + 180) % 360) + 360) % 360) - 180;
  return wrapped === -180 ? 180 : wrapped;
}
