import { mat3, mat4, vec3 } from 'gl-matrix';
import { fromRowMajor, type SceneBounds } from './camera.js';

/** Room left around the scene's largest edge at zoom 1. */
const FIT_MARGIN = 1.08;

/** How a volume's unit texture cube sits in world (RAS+ mm) space. */
export interface VolumeSpace {
  /** Texture coordinate (0..1 per axis, voxel centres at (i + 0.5) / n) -> RAS+ mm. */
  textureToWorld: mat4;
  /** Linear part of textureToWorld: turns a texture-space direction into mm. */
  textureToWorldLinear: mat3;
  /** Length in mm of the cube's longest edge: `steps` samples span it. */
  longestEdgeMm: number;
  bounds: SceneBounds;
}

/** The world placement of a volume of `dims` voxels whose voxel index -> RAS+ mm affine is `affineRowMajor`. */
export function volumeSpace(dims: readonly number[], affineRowMajor: ArrayLike<number>): VolumeSpace {
  const [nx, ny, nz] = [dims[0] ?? 1, dims[1] ?? 1, dims[2] ?? 1];
  const voxelToWorld = fromRowMajor(affineRowMajor);
  const textureToVoxel = mat4.create();
  mat4.translate(textureToVoxel, textureToVoxel, [-0.5, -0.5, -0.5]);
  mat4.scale(textureToVoxel, textureToVoxel, [nx, ny, nz]);
  const textureToWorld = mat4.multiply(mat4.create(), voxelToWorld, textureToVoxel);
  const textureToWorldLinear = mat3.fromMat4(mat3.create(), textureToWorld);

  const edge = (axis: number) =>
    Math.hypot(textureToWorld[axis * 4]!, textureToWorld[axis * 4 + 1]!, textureToWorld[axis * 4 + 2]!);
  const longestEdgeMm = Math.max(edge(0), edge(1), edge(2));
  return { textureToWorld, textureToWorldLinear, longestEdgeMm, bounds: cubeBounds(textureToWorld) };
}

/** The axis-aligned box (world mm) around the unit cube mapped by `m` (a volume's textureToWorld). */
export function cubeBox(m: mat4): { min: vec3; max: vec3 } {
  return mappedBox([0, 0, 0], [1, 1, 1], m);
}

/** The axis-aligned box around the box `lo`..`hi` mapped by `m` (column-major): the bounds of its 8 corners. */
export function mappedBox(lo: ArrayLike<number>, hi: ArrayLike<number>, m: mat4): { min: vec3; max: vec3 } {
  const min = vec3.fromValues(Infinity, Infinity, Infinity);
  const max = vec3.fromValues(-Infinity, -Infinity, -Infinity);
  const corner = vec3.create();
  for (let c = 0; c < 8; c++) {
    const p = [0, 1, 2].map((a) => ((c >> a) & 1 ? hi[a]! : lo[a]!));
    vec3.transformMat4(corner, p as [number, number, number], m);
    vec3.min(min, min, corner);
    vec3.max(max, max, corner);
  }
  return { min, max };
}

/** Bounding sphere of the unit cube mapped by `m`. */
function cubeBounds(m: mat4): SceneBounds {
  const { min, max } = cubeBox(m);
  return boundsOfBox(min, max);
}

/** Sphere around an axis-aligned box. */
export function boundsOfBox(min: ArrayLike<number>, max: ArrayLike<number>): SceneBounds {
  const center: [number, number, number] = [0, 1, 2].map((a) => (min[a]! + max[a]!) / 2) as [number, number, number];
  const size = [0, 1, 2].map((a) => max[a]! - min[a]!);
  const radius = Math.hypot(size[0]!, size[1]!, size[2]!) / 2;
  return { center, radius, fitRadius: (FIT_MARGIN * Math.max(...size)) / 2 };
}
