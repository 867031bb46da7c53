// The camera as docs/api.md ("Camera and framing") states it: what is framed, the 30° pin-hole, the
// distance that fits the box, the near and far planes. Written from the document, not from
// src/scene/camera.ts; test/render/reference-independence checks that no value comes from src/.
import { invert, lookAt, multiply, perspective, type M4, type V3 } from './matrix.js';

/** docs/api.md: vertical field of view. */
const FIELD_OF_VIEW_DEG = 30;
/** docs/api.md: fit radius = FIT_MARGIN × half the box's longest edge. */
const FIT_MARGIN = 1.08;
/** docs/api.md: near = max(d − CLIP_MARGIN r, MIN_NEAR r), far = d + CLIP_MARGIN r. */
const CLIP_MARGIN = 1.02;
const MIN_NEAR = 0.01;
/** docs/api.md: with nothing to frame, a sphere of this radius (mm) around the origin. */
const EMPTY_RADIUS_MM = 100;

export interface Pose {
  azimuthDeg: number;
  elevationDeg: number;
  zoom: number;
}

/** An axis-aligned box in world mm, or null for "nothing to frame". */
export interface Box {
  min: V3;
  max: V3;
}

export interface ReferenceCamera {
  worldToClip: M4;
  clipToWorld: M4;
  eye: V3;
  near: number;
  far: number;
}

/** The box around points given as flat x, y, z triplets (non-finite points skipped); null when there are none. */
export function boxOfPoints(points: ArrayLike<number>, include?: (pointIndex: number) => boolean): Box | null {
  const min: V3 = [Infinity, Infinity, Infinity];
  const max: V3 = [-Infinity, -Infinity, -Infinity];
  for (let p = 0; 3 * p + 2 < points.length; p++) {
    const x = points[3 * p]!;
    const y = points[3 * p + 1]!;
    const z = points[3 * p + 2]!;
    if (!Number.isFinite(x) || !Number.isFinite(y) || !Number.isFinite(z)) continue;
    if (include && !include(p)) continue;
    min[0] = Math.min(min[0], x);
    min[1] = Math.min(min[1], y);
    min[2] = Math.min(min[2], z);
    max[0] = Math.max(max[0], x);
    max[1] = Math.max(max[1], y);
    max[2] = Math.max(max[2], z);
  }
  return min[0] <= max[0] ? { min, max } : null;
}

/** The camera of a `widthPx` × `heightPx` view framing `box` (null: the empty scene's sphere). */
export function referenceCamera(pose: Pose, box: Box | null, widthPx: number, heightPx: number): ReferenceCamera {
  let centre: V3 = [0, 0, 0];
  let radius = EMPTY_RADIUS_MM;
  let fitRadius = EMPTY_RADIUS_MM;
  if (box) {
    const size = [0, 1, 2].map((a) => box.max[a]! - box.min[a]!);
    centre = [0, 1, 2].map((a) => (box.min[a]! + box.max[a]!) / 2) as V3;
    radius = Math.hypot(size[0]!, size[1]!, size[2]!) / 2;
    fitRadius = (FIT_MARGIN * Math.max(...size)) / 2;
  }
  const aspect = widthPx / heightPx;
  const fovY = (FIELD_OF_VIEW_DEG * Math.PI) / 180;
  const half = aspect >= 1 ? fovY / 2 : Math.atan(Math.tan(fovY / 2) * aspect);
  const distance = fitRadius / Math.sin(half) / pose.zoom;
  const az = (pose.azimuthDeg * Math.PI) / 180;
  const el = (pose.elevationDeg * Math.PI) / 180;
  const toEye: V3 = [Math.sin(az) * Math.cos(el), Math.cos(az) * Math.cos(el), Math.sin(el)];
  const up: V3 = [-Math.sin(az) * Math.sin(el), -Math.cos(az) * Math.sin(el), Math.cos(el)];
  const eye: V3 = [centre[0] + distance * toEye[0], centre[1] + distance * toEye[1], centre[2] + distance * toEye[2]];
  const near = Math.max(distance - CLIP_MARGIN * radius, MIN_NEAR * radius);
  const far = distance + CLIP_MARGIN * radius;
  const worldToClip = multiply(perspective(fovY, aspect, near, far), lookAt(eye, centre, up));
  return { worldToClip, clipToWorld: invert(worldToClip), eye, near, far };
}

/** Normalised device coordinates of the centre of pixel (x, y), y counted from the top. */
export function pixelNdc(x: number, y: number, widthPx: number, heightPx: number): [number, number] {
  return [((x + 0.5) / widthPx) * 2 - 1, 1 - ((y + 0.5) / heightPx) * 2];
}
