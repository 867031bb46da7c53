// Which part of a volume a camera shows, and the finest OME-Zarr level that part fits the budget
// at (the viewer's detail region: zoomed in on an image too large to show whole at its finest level).
import { vec4, type mat4 } from 'gl-matrix';
import type { TextureBox } from './brick-grid.js';
import type { OmeZarrImage, VoxelBox } from './ome-zarr.js';

/** Blocks per axis of the grid the visible part of a cube is found on. */
export const VIEW_BLOCKS = 16;

/** The 12 edges of a block, as pairs of its corners (bit 0: +i, bit 1: +j, bit 2: +k). */
const EDGES: readonly (readonly [number, number])[] = [
  [0, 1], [2, 3], [4, 5], [6, 7],
  [0, 2], [1, 3], [4, 6], [5, 7],
  [0, 4], [1, 5], [2, 6], [3, 7],
];

/**
 * The part of a volume's texture cube (0..1 a side) a camera sees: the box of the blocks of a
 * `blocks`³ grid over the cube whose projection by `textureToClip` overlaps the viewport, each block
 * clipped at the near plane (clip w = `nearMm`, the camera's near distance: nothing nearer is drawn).
 * Conservative: what is seen lies inside; null when no block is seen.
 */
export function visibleTextureBox(textureToClip: mat4, nearMm: number, blocks = VIEW_BLOCKS): TextureBox | null {
  const n = blocks + 1;
  // Each grid corner projected once: clip x, y and w.
  const projected = new Float64Array(n * n * n * 3);
  const corner = vec4.create();
  for (let k = 0, o = 0; k < n; k++) {
    for (let j = 0; j < n; j++) {
      for (let i = 0; i < n; i++, o += 3) {
        vec4.transformMat4(corner, [i / blocks, j / blocks, k / blocks, 1], textureToClip);
        projected[o] = corner[0];
        projected[o + 1] = corner[1];
        projected[o + 2] = corner[3];
      }
    }
  }
  const min: [number, number, number] = [blocks, blocks, blocks];
  const max: [number, number, number] = [-1, -1, -1];
  const at = new Array<number>(8);
  for (let k = 0; k < blocks; k++) {
    for (let j = 0; j < blocks; j++) {
      for (let i = 0; i < blocks; i++) {
        let [x0, x1, y0, y1] = [Infinity, -Infinity, Infinity, -Infinity];
        const add = (x: number, y: number, w: number) => {
          x0 = Math.min(x0, x / w);
          x1 = Math.max(x1, x / w);
          y0 = Math.min(y0, y / w);
          y1 = Math.max(y1, y / w);
        };
        for (let c = 0; c < 8; c++) {
          at[c] = 3 * (i + (c & 1) + n * (j + ((c >> 1) & 1) + n * (k + ((c >> 2) & 1))));
          const o = at[c]!;
          if (projected[o + 2]! >= nearMm) add(projected[o]!, projected[o + 1]!, projected[o + 2]!);
        }
        // Where an edge crosses the near plane (clip coordinates are linear along it).
        for (const [a, b] of EDGES) {
          const [oa, ob] = [at[a]!, at[b]!];
          const [wa, wb] = [projected[oa + 2]!, projected[ob + 2]!];
          if (wa >= nearMm === wb >= nearMm) continue;
          const t = (nearMm - wa) / (wb - wa);
          add(projected[oa]! + t * (projected[ob]! - projected[oa]!), projected[oa + 1]! + t * (projected[ob + 1]! - projected[oa + 1]!), nearMm);
        }
        if (x0 > x1 || x1 < -1 || x0 > 1 || y1 < -1 || y0 > 1) continue;
        const cell = [i, j, k];
        for (let a = 0; a < 3; a++) {
          min[a] = Math.min(min[a]!, cell[a]!);
          max[a] = Math.max(max[a]!, cell[a]! + 1);
        }
      }
    }
  }
  if (max[0] < 0) return null;
  return { min: min.map((v) => v / blocks) as [number, number, number], max: max.map((v) => v / blocks) as [number, number, number] };
}

/**
 * The voxels of a level (a diagonal voxel -> mm affine, row-major) covering the world box min..max
 * (each voxel spans its index ± 1/2) and `pad` more on each side (trilinear samples at the box's faces
 * read them), clamped to the level; null when they miss it.
 */
export function levelVoxelBox(level: { dims: readonly number[]; affine: readonly number[] }, min: readonly number[], max: readonly number[], pad = 1): VoxelBox | null {
  const lo: number[] = [];
  const hi: number[] = [];
  for (let a = 0; a < 3; a++) {
    const scale = level.affine[5 * a]!;
    const offset = level.affine[4 * a + 3]!;
    const [u, v] = [(min[a]! - offset) / scale, (max[a]! - offset) / scale];
    lo.push(Math.max(0, Math.floor(Math.min(u, v) + 0.5) - pad));
    hi.push(Math.min(level.dims[a]!, Math.ceil(Math.max(u, v) + 0.5) + pad));
    if (hi[a]! <= lo[a]!) return null;
  }
  return { min: lo as [number, number, number], max: hi as [number, number, number] };
}

/** The levels with smaller voxels than level `baseLevel` along every axis, finest first. */
export function finerLevels(image: OmeZarrImage, baseLevel: number): { level: OmeZarrImage['levels'][number]; index: number }[] {
  const base = image.levels[baseLevel]!;
  return image.levels
    .map((level, index) => ({ level, index }))
    .filter(({ level }) => level.voxelSize.every((mm, a) => mm < base.voxelSize[a]! - 1e-9))
    .sort((a, b) => a.level.voxelSize[0] - b.level.voxelSize[0]);
}

/** Whether a volume of `dims` fits the renderer (its 3D texture side, or a mosaic without box filtering). */
export type FitsRenderer = (dims: [number, number, number]) => boolean;

/**
 * The finest level, finer than `baseLevel`, whose voxels covering the world box fit `maxVolumeBytes`
 * and the renderer, with that box; null when none does. The box is grown by `marginFraction` of its
 * size on each side first when that still fits (small pans then stay inside it). A box of a whole
 * level is no region (that level would be the volume, had it fitted or loaded).
 */
export function detailLevelFor(
  image: OmeZarrImage,
  baseLevel: number,
  world: { min: readonly number[]; max: readonly number[] },
  maxVolumeBytes: number,
  fits: FitsRenderer,
  marginFraction = 0.15,
): { levelIndex: number; box: VoxelBox } | null {
  const finer = finerLevels(image, baseLevel);
  const grown = [0, 1, 2].map((a) => (world.max[a]! - world.min[a]!) * marginFraction);
  for (const { level, index } of finer) {
    for (const margin of [grown, [0, 0, 0]]) {
      const box = levelVoxelBox(level, world.min.map((v, a) => v - margin[a]!), world.max.map((v, a) => v + margin[a]!));
      if (!box) return null;
      const dims = [0, 1, 2].map((a) => box.max[a]! - box.min[a]!) as [number, number, number];
      if (dims.every((n, a) => n === level.dims[a])) continue;
      const bytes = dims[0] * dims[1] * dims[2] * (level.bytes / (level.dims[0] * level.dims[1] * level.dims[2]));
      if (bytes <= maxVolumeBytes && fits(dims)) return { levelIndex: index, box };
    }
  }
  return null;
}
