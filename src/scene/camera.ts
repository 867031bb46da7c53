import { mat4, vec3 } from 'gl-matrix';

/** Vertical field of view of the pin-hole camera. */
export const FIELD_OF_VIEW_DEG = 30;
/** Smallest near-plane distance, as a fraction of the scene radius (keeps depth precision when inside the volume). */
const MIN_NEAR_FRACTION = 0.01;
/** Margin around the bounding sphere so nothing touches the near or far plane. */
const CLIP_MARGIN = 1.02;
/** The zoom range: `zoom` outside it (0, negative, tiny, huge) is clamped to it; a non-number is 1. */
export const MIN_ZOOM = 0.2;
export const MAX_ZOOM = 20;

/** `zoom` within MIN_ZOOM..MAX_ZOOM (1 for NaN). */
export function clampZoom(zoom: number): number {
  return Number.isNaN(zoom) ? 1 : Math.min(MAX_ZOOM, Math.max(MIN_ZOOM, zoom));
}

/** Where the user looks from: degrees around the superior axis and above the axial plane, and a zoom factor. */
export interface CameraPose {
  azimuthDeg: number;
  elevationDeg: number;
  zoom: number;
}

/** What the camera looks at, in world (RAS+ mm) space. */
export interface SceneBounds {
  center: [number, number, number];
  /** Bounding sphere: nothing of the scene lies outside it (sets the near and far planes). */
  radius: number;
  /** Half the largest edge of the scene's box: zoom 1 fits a sphere of this radius in the view. */
  fitRadius: number;
}

/** Matrices of one frame, all column-major (gl-matrix), world = RAS+ mm. */
export interface CameraMatrices {
  view: mat4;
  projection: mat4;
  worldToClip: mat4;
  eye: vec3;
  near: number;
  far: number;
}

/**
 * A perspective camera orbiting `bounds.center`. Azimuth 0, elevation 0 is the front view: the eye on
 * the anterior (+y) side looking posterior, superior (+z) up, so the patient's right is on the left.
 * Azimuth 90 looks at the right hemisphere from the right.
 */
export function cameraMatrices(pose: CameraPose, bounds: SceneBounds, aspect: number): CameraMatrices {
  const az = (pose.azimuthDeg * Math.PI) / 180;
  const el = (pose.elevationDeg * Math.PI) / 180;
  const radius = Math.max(bounds.radius, 1e-6);
  const fovY = (FIELD_OF_VIEW_DEG * Math.PI) / 180;
  // Fit the bounding sphere in the narrower of the two directions.
  const halfFov = aspect >= 1 ? fovY / 2 : Math.atan(Math.tan(fovY / 2) * aspect);
  const fitRadius = Math.max(bounds.fitRadius, 1e-6);
  const distance = fitRadius / Math.sin(halfFov) / clampZoom(pose.zoom);

  const toEye = vec3.fromValues(Math.sin(az) * Math.cos(el), Math.cos(az) * Math.cos(el), Math.sin(el));
  const up = vec3.fromValues(-Math.sin(az) * Math.sin(el), -Math.cos(az) * Math.sin(el), Math.cos(el));
  const center = vec3.fromValues(...bounds.center);
  const eye = vec3.scaleAndAdd(vec3.create(), center, toEye, distance);

  const near = Math.max(distance - radius * CLIP_MARGIN, radius * MIN_NEAR_FRACTION);
  const far = distance + radius * CLIP_MARGIN;
  const view = mat4.lookAt(mat4.create(), eye, center, up);
  const projection = mat4.perspective(mat4.create(), fovY, aspect, near, far);
  const worldToClip = mat4.multiply(mat4.create(), projection, view);
  return { view, projection, worldToClip, eye, near, far };
}

/** gl-matrix (column-major) matrix from 16 row-major numbers, as the loaders give affines. */
export function fromRowMajor(values: ArrayLike<number>): mat4 {
  const m = mat4.create();
  for (let row = 0; row < 4; row++) {
    for (let col = 0; col < 4; col++) m[col * 4 + row] = values[row * 4 + col]!;
  }
  return m;
}
