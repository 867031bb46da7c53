/** Voxels along each edge of a brick of the empty-space grid. */
export const BRICK_VOXELS = 8;
/**
 * Voxels beyond a brick's own that its range also covers: a trilinear sample inside the brick
 * reads up to one voxel past its edge, and one more absorbs the rounding of the ray's position
 * where the shader steps across brick boundaries.
 */
export const BRICK_APRON_VOXELS = 2;

/** Per-brick texel ranges of a volume, for skipping bricks the window maps to zero. */
export interface BrickGrid {
  /** Bricks along x, y, z: ceil(dims / BRICK_VOXELS). */
  counts: [number, number, number];
  /** Interleaved (min, max) texel value of each brick and its apron, x fastest. */
  ranges: Float32Array;
}

/**
 * Min and max of `texels` (a width x height x depth volume, x fastest, as uploaded) over every
 * brick of BRICK_VOXELS³ voxels grown by BRICK_APRON_VOXELS on each side. Any trilinear sample
 * whose position lies inside a brick interpolates voxels of that range only, so where the window
 * maps the brick's max (and min) to zero, every sample in the brick adds nothing to the ray.
 * Separable: one pass along x over all voxels, then along y and z over the reduced arrays.
 */
export function buildBrickGrid(texels: ArrayLike<number>, dims: [number, number, number]): BrickGrid {
  const [w, h, d] = dims;
  const counts: [number, number, number] = [Math.ceil(w / BRICK_VOXELS), Math.ceil(h / BRICK_VOXELS), Math.ceil(d / BRICK_VOXELS)];
  const [bx, by, bz] = counts;
  // Along x: (bx, h, d) ranges.
  const minX = new Float32Array(bx * h * d);
  const maxX = new Float32Array(bx * h * d);
  for (let row = 0; row < h * d; row++) {
    const base = row * w;
    for (let b = 0; b < bx; b++) {
      const [from, to] = brickSpan(b, w);
      let lo = Infinity;
      let hi = -Infinity;
      for (let x = from; x <= to; x++) {
        const v = texels[base + x]!;
        if (v < lo) lo = v;
        if (v > hi) hi = v;
      }
      minX[row * bx + b] = lo;
      maxX[row * bx + b] = hi;
    }
  }
  // Along y: (bx, by, d).
  const minY = new Float32Array(bx * by * d);
  const maxY = new Float32Array(bx * by * d);
  for (let z = 0; z < d; z++) {
    for (let b = 0; b < by; b++) {
      const [from, to] = brickSpan(b, h);
      for (let i = 0; i < bx; i++) {
        let lo = Infinity;
        let hi = -Infinity;
        for (let y = from; y <= to; y++) {
          const at = (z * h + y) * bx + i;
          if (minX[at]! < lo) lo = minX[at]!;
          if (maxX[at]! > hi) hi = maxX[at]!;
        }
        minY[(z * by + b) * bx + i] = lo;
        maxY[(z * by + b) * bx + i] = hi;
      }
    }
  }
  // Along z: (bx, by, bz), interleaved.
  const ranges = new Float32Array(bx * by * bz * 2);
  const plane = bx * by;
  for (let b = 0; b < bz; b++) {
    const [from, to] = brickSpan(b, d);
    for (let i = 0; i < plane; i++) {
      let lo = Infinity;
      let hi = -Infinity;
      for (let z = from; z <= to; z++) {
        const at = z * plane + i;
        if (minY[at]! < lo) lo = minY[at]!;
        if (maxY[at]! > hi) hi = maxY[at]!;
      }
      ranges[(b * plane + i) * 2] = lo;
      ranges[(b * plane + i) * 2 + 1] = hi;
    }
  }
  return { counts, ranges };
}

/** First and last voxel (inclusive, clamped to the volume) that brick `b` of an axis of `n` voxels covers. */
function brickSpan(b: number, n: number): [number, number] {
  return [Math.max(0, b * BRICK_VOXELS - BRICK_APRON_VOXELS), Math.min(n - 1, (b + 1) * BRICK_VOXELS - 1 + BRICK_APRON_VOXELS)];
}

/** Whether texel -> texel * scale + offset (the window) maps brick `i`'s whole range to zero or below. */
function brickEmpty(grid: BrickGrid, i: number, scale: number, offset: number): boolean {
  return Math.max(grid.ranges[2 * i]! * scale + offset, grid.ranges[2 * i + 1]! * scale + offset) <= 0;
}

/** Fraction of bricks whose whole range maps to zero under texel -> texel * scale + offset (window applied). */
export function emptyBrickFraction(grid: BrickGrid, scale: number, offset: number): number {
  const bricks = grid.ranges.length / 2;
  let empty = 0;
  for (let i = 0; i < bricks; i++) {
    if (brickEmpty(grid, i, scale, offset)) empty++;
  }
  return bricks > 0 ? empty / bricks : 0;
}

/** A box in texture space (0..1 on each axis), `min` > `max` on some axis when it is empty. */
export interface TextureBox {
  min: [number, number, number];
  max: [number, number, number];
}

/**
 * The box of the non-empty bricks (distance 0 in `distances`, brickDistances of the same window) in
 * texture space: each brick's own voxels (not its apron), for a grid of `counts` bricks over a volume
 * of `dims` voxels. A sample outside it lies in an empty brick, whose range covers that sample's
 * voxels, and is 0. Empty (min 1, max 0) when every brick is.
 */
export function occupiedBox(distances: Uint8Array, counts: [number, number, number], dims: [number, number, number]): TextureBox {
  const [bx, by] = counts;
  const lo = [Infinity, Infinity, Infinity];
  const hi = [-Infinity, -Infinity, -Infinity];
  for (let i = 0; i < distances.length; i++) {
    if (distances[i] !== 0) continue;
    const cell = [i % bx, Math.floor(i / bx) % by, Math.floor(i / (bx * by))];
    for (let axis = 0; axis < 3; axis++) {
      lo[axis] = Math.min(lo[axis]!, cell[axis]!);
      hi[axis] = Math.max(hi[axis]!, cell[axis]!);
    }
  }
  if (lo[0] === Infinity) return { min: [1, 1, 1], max: [0, 0, 0] };
  const edge = (c: number, axis: number) => Math.min(1, (c * BRICK_VOXELS) / dims[axis]!);
  return {
    min: [edge(lo[0]!, 0), edge(lo[1]!, 1), edge(lo[2]!, 2)],
    max: [edge(hi[0]! + 1, 0), edge(hi[1]! + 1, 1), edge(hi[2]! + 1, 2)],
  };
}

/**
 * Largest brick distance stored; farther bricks store this. A leap of 16 bricks is 128 voxels, past
 * what a ray inside the occupied box (occupiedBox) usually crosses empty, and the cap keeps the
 * transform linear in the bricks (33 per brick and axis).
 */
export const MAX_BRICK_DISTANCE = 16;

/**
 * For each brick, how many bricks away (Chebyshev: the largest of the three axis offsets) the
 * nearest brick is whose range the window (texel -> texel * scale + offset) does not map wholly to
 * zero: 0 for such a brick, and for an empty one d means every brick within d - 1 of it is empty
 * too, so a ray can leap over that whole cube of bricks. Capped at MAX_BRICK_DISTANCE; no
 * non-empty brick at all stores the cap everywhere. Separable (one pass per axis, min over the line
 * of max(|i - j|, d(j))), x fastest like the grid.
 */
export function brickDistances(grid: BrickGrid, scale: number, offset: number): Uint8Array {
  const [bx, by, bz] = grid.counts;
  const n = bx * by * bz;
  let d = new Float32Array(n);
  for (let i = 0; i < n; i++) {
    d[i] = brickEmpty(grid, i, scale, offset) ? Infinity : 0;
  }
  const strides = [1, bx, bx * by];
  const lengths = [bx, by, bz];
  for (let axis = 0; axis < 3; axis++) {
    const stride = strides[axis]!;
    const length = lengths[axis]!;
    const next = new Float32Array(n);
    for (let start = 0; start < n; start++) {
      // The first brick of each line along this axis.
      if (Math.floor(start / stride) % length !== 0) continue;
      for (let i = 0; i < length; i++) {
        let best = MAX_BRICK_DISTANCE;
        const from = Math.max(0, i - MAX_BRICK_DISTANCE);
        const to = Math.min(length - 1, i + MAX_BRICK_DISTANCE);
        for (let j = from; j <= to; j++) best = Math.min(best, Math.max(Math.abs(i - j), d[start + j * stride]!));
        next[start + i * stride] = best;
      }
    }
    d = next;
  }
  return Uint8Array.from(d, (v) => Math.min(MAX_BRICK_DISTANCE, v));
}
