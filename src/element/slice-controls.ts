import type { ReactiveController, ReactiveControllerHost } from 'lit';
import { vec4, type mat4 } from 'gl-matrix';
import { slicePlanes, type WorldRectangle } from '../render/slice-pass.js';
import { capturePointer } from '../scene/orbit-controls.js';
import { SLICE_PLANES, type SlicePlane } from '../scene/scene-cuts.js';

/** A pointer this close (CSS px) to a shown plane's edge drags the plane instead of turning the camera. */
export const EDGE_GRAB_PX = 6;
/** A press and release this close together (CSS px) is a click (a pick), not a drag. */
export const CLICK_SLOP_PX = 4;

/** What the slice controls read of the viewer's current picture. */
export interface SliceView {
  worldToClip: mat4;
  /** The volume's cube (texture space 0..1) -> RAS+ mm. */
  textureToWorld: mat4;
  point: [number, number, number];
  shown: [boolean, boolean, boolean];
}

/** What the slice controls ask of the viewer. */
export interface SliceControlsCallbacks {
  /** The slices as drawn now, or null when none are shown (or there is no volume). */
  view(): SliceView | null;
  /** Moves plane `axis` (0 sagittal x, 1 coronal y, 2 axial z) by `steps` voxels. */
  step(axis: number, steps: number): void;
  /** Moves plane `axis` to `mm`. */
  moveTo(axis: number, mm: number): void;
  /** A click (not a drag) at these client coordinates. */
  click(clientX: number, clientY: number): void;
}

/**
 * Slice planes by keyboard and pointer: Page Up / Page Down (or ] / [) move the active plane by one
 * voxel; dragging a shown plane's edge moves that plane along its axis; a press and release without
 * a drag is a click, handed on for picking. Registered before the orbit controls, so a drag that
 * grabs an edge never turns the camera.
 */
export class SliceControls implements ReactiveController {
  /** The plane the keys move: the last one dragged or moved, else the first shown (axial, coronal, sagittal). */
  private active: number | null = null;
  private drag: { pointerId: number; axis: number; startMm: number; start: [number, number]; pxPerMm: [number, number] } | null = null;
  private press: { pointerId: number; x: number; y: number; moved: boolean } | null = null;
  private pointersDown = 0;

  constructor(
    private readonly host: ReactiveControllerHost & HTMLElement,
    private readonly callbacks: SliceControlsCallbacks,
  ) {
    host.addController(this);
  }

  hostConnected(): void {
    this.host.addEventListener('pointerdown', this.onPointerDown);
    this.host.addEventListener('pointermove', this.onPointerMove);
    this.host.addEventListener('pointerup', this.onPointerUp);
    this.host.addEventListener('pointercancel', this.onPointerCancel);
    this.host.addEventListener('keydown', this.onKeyDown);
  }

  hostDisconnected(): void {
    this.host.removeEventListener('pointerdown', this.onPointerDown);
    this.host.removeEventListener('pointermove', this.onPointerMove);
    this.host.removeEventListener('pointerup', this.onPointerUp);
    this.host.removeEventListener('pointercancel', this.onPointerCancel);
    this.host.removeEventListener('keydown', this.onKeyDown);
    this.drag = null;
    this.press = null;
    this.pointersDown = 0;
  }

  /** The plane the keys move now (0 x, 1 y, 2 z), or null when none is shown. */
  activeAxis(shown: readonly boolean[]): number | null {
    if (this.active !== null && shown[this.active]) return this.active;
    return [2, 1, 0].find((axis) => shown[axis]) ?? null;
  }

  /** Makes `axis` the plane the keys move. */
  activate(axis: number): void {
    this.active = axis;
  }

  private readonly onKeyDown = (event: KeyboardEvent) => {
    if (event.altKey || event.ctrlKey || event.metaKey) return;
    const origin = event.composedPath()[0];
    if (origin instanceof HTMLElement && origin !== this.host && origin.closest('input, select, textarea, button, [contenteditable]')) return;
    const steps = { PageUp: 1, ']': 1, PageDown: -1, '[': -1 }[event.key];
    if (steps === undefined) return;
    const view = this.callbacks.view();
    const axis = view ? this.activeAxis(view.shown) : null;
    if (axis === null) return;
    event.preventDefault();
    this.active = axis;
    this.callbacks.step(axis, steps);
  };

  private readonly onPointerDown = (event: PointerEvent) => {
    if (event.button !== 0 && event.pointerType === 'mouse') return;
    if (!(event.composedPath()[0] instanceof HTMLCanvasElement)) return;
    this.pointersDown++;
    this.press = this.pointersDown === 1 ? { pointerId: event.pointerId, x: event.clientX, y: event.clientY, moved: false } : null;
    const grab = this.pointersDown === 1 ? this.grabEdge(event.clientX, event.clientY) : null;
    if (!grab) return;
    // The orbit controls listen after this: they never see a press that grabbed a plane.
    event.stopImmediatePropagation();
    capturePointer(event);
    this.active = grab.axis;
    this.drag = { pointerId: event.pointerId, ...grab, start: [event.clientX, event.clientY] };
  };

  private readonly onPointerMove = (event: PointerEvent) => {
    const press = this.press;
    if (press && press.pointerId === event.pointerId && Math.hypot(event.clientX - press.x, event.clientY - press.y) > CLICK_SLOP_PX) press.moved = true;
    const drag = this.drag;
    if (!drag || drag.pointerId !== event.pointerId) return;
    event.stopImmediatePropagation();
    const [px, py] = drag.pxPerMm;
    const moved = ((event.clientX - drag.start[0]) * px + (event.clientY - drag.start[1]) * py) / (px * px + py * py);
    this.callbacks.moveTo(drag.axis, drag.startMm + moved);
  };

  private readonly onPointerUp = (event: PointerEvent) => {
    this.pointersDown = Math.max(0, this.pointersDown - 1);
    const press = this.press;
    const dragged = this.drag?.pointerId === event.pointerId;
    if (dragged) {
      this.drag = null;
      event.stopImmediatePropagation();
    }
    // A press that did not move is a click, also on a plane's edge.
    if (press && press.pointerId === event.pointerId) {
      this.press = null;
      if (!press.moved) this.callbacks.click(event.clientX, event.clientY);
    }
  };

  private readonly onPointerCancel = (event: PointerEvent) => {
    this.pointersDown = Math.max(0, this.pointersDown - 1);
    if (this.press?.pointerId === event.pointerId) this.press = null;
    if (this.drag?.pointerId === event.pointerId) this.drag = null;
  };

  /** The shown plane whose edge lies within EDGE_GRAB_PX of the pointer, and how its axis runs on screen. */
  private grabEdge(clientX: number, clientY: number): { axis: number; startMm: number; pxPerMm: [number, number] } | null {
    const view = this.callbacks.view();
    if (!view) return null;
    const rect = this.host.getBoundingClientRect();
    if (rect.width === 0 || rect.height === 0) return null;
    const toScreen = (p: ArrayLike<number>): [number, number] | null => {
      const clip = vec4.transformMat4(vec4.create(), [p[0]!, p[1]!, p[2]!, 1], view.worldToClip);
      if (clip[3] <= 1e-6) return null;
      return [rect.left + ((clip[0] / clip[3] + 1) / 2) * rect.width, rect.top + ((1 - clip[1] / clip[3]) / 2) * rect.height];
    };
    let best: { axis: number; distance: number; along: [number, number] } | null = null;
    for (const plane of slicePlanes(view.textureToWorld, view.point, view.shown)) {
      const { origin, u, v } = plane;
      const corners = [
        [origin[0], origin[1], origin[2]],
        [origin[0] + u[0], origin[1] + u[1], origin[2] + u[2]],
        [origin[0] + u[0] + v[0], origin[1] + u[1] + v[1], origin[2] + u[2] + v[2]],
        [origin[0] + v[0], origin[1] + v[1], origin[2] + v[2]],
      ].map(toScreen);
      for (let i = 0; i < 4; i++) {
        const a = corners[i];
        const b = corners[(i + 1) % 4];
        if (!a || !b) continue;
        const distance = segmentDistance([clientX, clientY], a, b);
        if (distance <= EDGE_GRAB_PX && (!best || distance < best.distance)) {
          best = { axis: plane.axis, distance, along: screenAlongAxis(toScreen, plane, i) };
        }
      }
    }
    if (!best) return null;
    const [px, py] = best.along;
    if (Math.hypot(px, py) < 1e-3) return null;
    return { axis: best.axis, startMm: view.point[best.axis]!, pxPerMm: best.along };
  }

}

/** Screen pixels (x, y) that one mm along the plane's axis moves the middle of its edge `edge` (0..3 around the rectangle). */
function screenAlongAxis(toScreen: (p: ArrayLike<number>) => [number, number] | null, plane: WorldRectangle, edge: number): [number, number] {
  const [fu, fv] = ([[0.5, 0], [1, 0.5], [0.5, 1], [0, 0.5]] as const)[edge]!;
  const { origin, u, v, axis } = plane;
  const middle = [0, 1, 2].map((k) => origin[k]! + fu * u[k]! + fv * v[k]!);
  const moved = [...middle];
  moved[axis] = moved[axis]! + 1;
  const a = toScreen(middle);
  const b = toScreen(moved);
  return a && b ? [b[0] - a[0], b[1] - a[1]] : [0, 0];
}

/** Pixels from `p` to the segment a-b. */
function segmentDistance(p: [number, number], a: [number, number], b: [number, number]): number {
  const [dx, dy] = [b[0] - a[0], b[1] - a[1]];
  const length2 = dx * dx + dy * dy;
  const t = length2 > 0 ? Math.max(0, Math.min(1, ((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / length2)) : 0;
  return Math.hypot(p[0] - (a[0] + t * dx), p[1] - (a[1] + t * dy));
}

/** The plane's name for events. */
export function planeName(axis: number): SlicePlane {
  return SLICE_PLANES[axis]!;
}
