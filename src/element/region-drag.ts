// Regions placed by pointer: with Shift held (or the `<bvv-roi>` focused), a press on a sphere's or a
// box's shape drags it along the view plane (its centre stays at its depth), and the wheel over a
// sphere changes its radius, over a box its size (all three edges by the same factor). Registered before the slice and orbit controls, so such a press or wheel
// neither moves a slice nor turns or zooms the camera; without Shift they do as before.
import type { ReactiveController, ReactiveControllerHost } from 'lit';
import { mat4, vec4 } from 'gl-matrix';
import type { BvvRoi } from '../layers/bvv-roi.js';
import type { RegionMeshShape } from '../render/mesh-geometry.js';
import { capturePointer } from '../scene/orbit-controls.js';

/** Radius (or box edge) change per 100 px of wheel delta (the camera's zoom step). */
const RADIUS_STEP = 1.1;
/** Smallest radius the wheel gives, mm. */
const MIN_RADIUS_MM = 0.5;
/** Centres and radii are written with this many decimals (0.01 mm). */
const DECIMALS = 2;

/** A region that can be grabbed: its element and its shape as drawn. */
export interface GrabbableRegion {
  element: BvvRoi;
  shape: RegionMeshShape;
}

export interface RegionDragCallbacks {
  /** World RAS+ mm -> clip of the picture now, or null before there is one. */
  worldToClip(): mat4 | null;
  /** The regions drawn now (spheres and boxes; label volumes are not grabbed). */
  regions(): GrabbableRegion[];
}

/** A region's centre in the world. */
function centreOf(shape: RegionMeshShape): [number, number, number] {
  if (shape.kind === 'sphere') return [shape.center[0]!, shape.center[1]!, shape.center[2]!];
  return [0, 1, 2].map((a) => (shape.min[a]! + shape.max[a]!) / 2) as [number, number, number];
}

export class RegionDrag implements ReactiveController {
  private drag: { pointerId: number; element: BvvRoi; canvas: Element; depth: number; offset: [number, number]; inverse: mat4 } | null = null;
  private pendingCentre: string | null = null;
  private frameRequest = 0;

  constructor(
    private readonly host: ReactiveControllerHost & HTMLElement,
    private readonly callbacks: RegionDragCallbacks,
  ) {
    host.addController(this);
  }

  hostConnected(): void {
    this.host.addEventListener('pointerdown', this.onPointerDown);
    this.host.addEventListener('pointermove', this.onPointerMove);
    this.host.addEventListener('pointerup', this.onPointerUp);
    this.host.addEventListener('pointercancel', this.onPointerUp);
    this.host.addEventListener('wheel', this.onWheel, { passive: false });
  }

  hostDisconnected(): void {
    this.host.removeEventListener('pointerdown', this.onPointerDown);
    this.host.removeEventListener('pointermove', this.onPointerMove);
    this.host.removeEventListener('pointerup', this.onPointerUp);
    this.host.removeEventListener('pointercancel', this.onPointerUp);
    this.host.removeEventListener('wheel', this.onWheel);
    this.drag = null;
    cancelAnimationFrame(this.frameRequest);
  }

  /** The pointer in normalised device coordinates of the canvas. */
  private ndc(event: MouseEvent, canvas: Element): [number, number] {
    const rect = canvas.getBoundingClientRect();
    return [((event.clientX - rect.left) / rect.width) * 2 - 1, 1 - ((event.clientY - rect.top) / rect.height) * 2];
  }

  /** The nearest region under the pointer whose grab the event allows (Shift, or the region focused), and its centre's clip position. */
  private regionAt(event: MouseEvent, canvas: Element, m: mat4): { region: GrabbableRegion; clip: vec4 } | null {
    const [x, y] = this.ndc(event, canvas);
    let best: { region: GrabbableRegion; clip: vec4 } | null = null;
    for (const region of this.callbacks.regions()) {
      if (!event.shiftKey && !region.element.matches(':focus')) continue;
      const clip = vec4.transformMat4(vec4.create(), [...centreOf(region.shape), 1], m);
      if (clip[3]! <= 0) continue;
      if (!covers(region.shape, m, x, y)) continue;
      if (!best || clip[3]! < best.clip[3]!) best = { region, clip };
    }
    return best;
  }

  private readonly onPointerDown = (event: PointerEvent) => {
    if (event.button !== 0 && event.pointerType === 'mouse') return;
    const canvas = event.composedPath()[0];
    if (!(canvas instanceof HTMLCanvasElement)) return;
    const m = this.callbacks.worldToClip();
    const inverse = m && mat4.invert(mat4.create(), m);
    if (!m || !inverse) return;
    const hit = this.regionAt(event, canvas, m);
    if (!hit) return;
    // The slice and orbit controls listen after this: they never see a press that grabbed a region.
    event.stopImmediatePropagation();
    event.preventDefault();
    capturePointer(event);
    const [x, y] = this.ndc(event, canvas);
    const { clip } = hit;
    // Where the centre sits against the pointer on screen, kept through the drag.
    this.drag = { pointerId: event.pointerId, element: hit.region.element, canvas, depth: clip[2]! / clip[3]!, offset: [clip[0]! / clip[3]! - x, clip[1]! / clip[3]! - y], inverse };
  };

  private readonly onPointerMove = (event: PointerEvent) => {
    const drag = this.drag;
    if (!drag || drag.pointerId !== event.pointerId) return;
    event.stopImmediatePropagation();
    const [x, y] = this.ndc(event, drag.canvas);
    const world = vec4.transformMat4(vec4.create(), [x + drag.offset[0], y + drag.offset[1], drag.depth, 1], drag.inverse);
    const centre = [0, 1, 2].map((a) => world[a]! / world[3]!);
    this.moveTo(drag.element, centre.map((v) => Number(v.toFixed(DECIMALS))).join(' '));
  };

  private readonly onPointerUp = (event: PointerEvent) => {
    if (this.drag?.pointerId !== event.pointerId) return;
    event.stopImmediatePropagation();
    this.drag = null;
  };

  private readonly onWheel = (event: WheelEvent) => {
    const canvas = event.composedPath()[0];
    if (!(canvas instanceof HTMLCanvasElement)) return;
    const m = this.callbacks.worldToClip();
    const hit = m ? this.regionAt(event, canvas, m) : null;
    if (!hit) return;
    event.preventDefault();
    event.stopImmediatePropagation();
    // Shift turns a vertical wheel into a horizontal one in some browsers.
    const delta = event.deltaY || event.deltaX;
    const pixels = event.deltaMode === WheelEvent.DOM_DELTA_LINE ? delta * 16 : delta;
    const factor = RADIUS_STEP ** (-pixels / 100);
    const { shape, element } = hit.region;
    // NOTE: from the element's own value, not the shape as drawn: several wheel events can come
    // before the next frame draws the last change.
    if (shape.kind === 'sphere') {
      const radius = element.radius > 0 ? element.radius : shape.radius;
      element.radius = Number(Math.max(MIN_RADIUS_MM, radius * factor).toFixed(DECIMALS));
      return;
    }
    // A box keeps its centre and its proportions (each edge at least a sphere's smallest diameter).
    const given = element.size.trim().split(/\s+/).map(Number);
    const edges = given.length === 3 && given.every((v) => v > 0) ? given : [0, 1, 2].map((a) => shape.max[a]! - shape.min[a]!);
    element.size = edges.map((edge) => Number(Math.max(2 * MIN_RADIUS_MM, edge * factor).toFixed(DECIMALS))).join(' ');
  };

  /** Moves the region at most once an animation frame (each move selects again). */
  private moveTo(element: BvvRoi, centre: string): void {
    this.pendingCentre = centre;
    if (this.frameRequest) return;
    this.frameRequest = requestAnimationFrame(() => {
      this.frameRequest = 0;
      if (this.pendingCentre !== null) element.center = this.pendingCentre;
      this.pendingCentre = null;
    });
  }
}

/** Whether a region's shape covers the point (x, y) of normalised device coordinates: a sphere's outline, a box's corners' screen rectangle. */
function covers(shape: RegionMeshShape, m: mat4, x: number, y: number): boolean {
  const project = (p: readonly number[]) => {
    const clip = vec4.transformMat4(vec4.create(), [p[0]!, p[1]!, p[2]!, 1], m);
    return clip[3]! > 0 ? [clip[0]! / clip[3]!, clip[1]! / clip[3]!] : null;
  };
  if (shape.kind === 'sphere') {
    const c = project(shape.center);
    if (!c) return false;
    // The outline's reach on screen, at least: the farthest of the six axis points.
    let reach = 0;
    for (let a = 0; a < 3; a++) {
      for (const sign of [-1, 1]) {
        const p = [...shape.center];
        p[a] = p[a]! + sign * shape.radius;
        const q = project(p);
        if (q) reach = Math.max(reach, Math.hypot(q[0]! - c[0]!, q[1]! - c[1]!));
      }
    }
    return Math.hypot(x - c[0]!, y - c[1]!) <= reach;
  }
  let [x0, y0, x1, y1] = [Infinity, Infinity, -Infinity, -Infinity];
  for (let corner = 0; corner < 8; corner++) {
    const q = project([0, 1, 2].map((a) => ((corner >> a) & 1 ? shape.max[a]! : shape.min[a]!)));
    if (!q) return false;
    [x0, y0, x1, y1] = [Math.min(x0, q[0]!), Math.min(y0, q[1]!), Math.max(x1, q[0]!), Math.max(y1, q[1]!)];
  }
  return x >= x0 && x <= x1 && y >= y0 && y <= y1;
}
