/** Numeric arrays a volume's voxels may be stored in. */
export type VoxelArray =
  | Uint8Array
  | Int8Array
  | Uint16Array
  | Int16Array
  | Uint32Array
  | Int32Array
  | Float32Array
  | Float64Array;

/** Voxel storage types the loaders return (`datatype`). */
export type VoxelType = 'uint8' | 'int8' | 'uint16' | 'int16' | 'uint32' | 'int32' | 'float32' | 'float64';

/** A parsed scalar volume: voxel (i, j, k[, t]) with i fastest in `data`. */
export interface Volume {
  /** Shape as nibabel reports it: [nx, ny, nz] or [nx, ny, nz, nt, ...]. */
  dims: number[];
  /** Voxel size in mm along i, j, k (and the further axes' step, e.g. TR, when present). */
  voxelSize: number[];
  datatype: VoxelType;
  /** Raw stored values in host byte order; value = raw * slope + inter. */
  data: VoxelArray;
  slope: number;
  inter: number;
  /** Voxel index -> RAS+ mm, 16 numbers, row-major (as nibabel's img.affine). */
  affine: number[];
  /** Format-specific header fields, for display and debugging. */
  header: Record<string, unknown>;
}

/** Streamlines: `points` x,y,z RAS+ mm; streamline s spans points offsets[s] .. offsets[s+1]-1. */
export interface Tractogram {
  points: Float32Array;
  /** n + 1 entries, in points (not floats). */
  offsets: Uint32Array;
  header: Record<string, unknown>;
  /** Per-point values by name, `components` floats per point. */
  dataPerPoint?: Record<string, { components: number; values: Float32Array }>;
  /** Per-streamline values by name, `components` floats per streamline. */
  dataPerStreamline?: Record<string, { components: number; values: Float32Array }>;
}
