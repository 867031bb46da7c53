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

/**
 * Voxel storage types the loaders return (`datatype`). 'rgb24' (NIfTI datatype 128) is a colour
 * volume: `data` is a Uint8Array of R, G, B bytes per voxel (`components` 3).
 */
export type VoxelType = 'uint8' | 'int8' | 'uint16' | 'int16' | 'uint32' | 'int32' | 'float32' | 'float64' | 'rgb24';

/** A parsed scalar volume: voxel (i, j, k[, t]) with i fastest in `data`. */
export interface Volume {
  /** Shape as nibabel reports it: [nx, ny, nz] or [nx, ny, nz, nt, ...]. */
  dims: number[];
  /** Voxel size in mm along i, j, k (and the further axes' step, e.g. TR, when present). */
  voxelSize: number[];
  datatype: VoxelType;
  /**
   * Raw stored values in host byte order; value = raw * slope + inter. With `components` > 1 the
   * values of one voxel are next to each other (voxel v's component c at v * components + c).
   */
  data: VoxelArray;
  /** Values per voxel: 3 for 'rgb24' (R, G, B); absent means 1. */
  components?: number;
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
  /**
   * When these streamlines are a selection read alone from a file (a TRX's groups): each one's index
   * in the file, ascending. `fraction` and `random` colours hash these, so the selection draws as it
   * would from the whole file.
   */
  fileIndices?: Uint32Array;
}

/** Per-point values of an MRtrix track scalar file: streamline s has values offsets[s] .. offsets[s+1]-1. */
export interface TrackScalars {
  values: Float32Array;
  /** n + 1 entries, in values. */
  offsets: Uint32Array;
  /** The header's "key: value" fields (strings) plus format, datatype, dataOffset, nb_streamlines, endMarker. */
  header: Record<string, unknown>;
}

/**
 * A label colour table (FreeSurferColorLUT.txt format), sorted by label: entry i is label
 * labels[i], named names[i], with colour rgba[4i .. 4i+3].
 */
export interface LabelColourTable {
  /** Label values, ascending, each at most 2^24 - 1. */
  labels: Uint32Array;
  names: string[];
  /** R, G, B, A bytes per entry; A = 255 - the file's transparency column (FreeSurfer's rule), so 0 in the file is opaque. */
  rgba: Uint8Array;
  /** The optional 7th column (FreeSurfer's tissue type) per entry, -1 where a line has none; absent when no line has one. */
  tissueTypes?: Int32Array;
}

/** The optional volume-info footer of a FreeSurfer surface, as nibabel's read_geometry(read_metadata=True) returns it. */
export interface FreeSurferVolumeInfo {
  /** The footer code: [20] or [2, 0, 20]. */
  head: number[];
  /** The text after "valid =", e.g. "1  # volume info valid". */
  valid: string;
  filename: string;
  /** Volume size in voxels. */
  volume: number[];
  /** Voxel size in mm. */
  voxelsize: number[];
  xras: number[];
  yras: number[];
  zras: number[];
  /** Centre of the volume in scanner RAS, mm (the surface is in tkr RAS, centred on it). */
  cras: number[];
}

/** Header of a FreeSurfer surface. */
export interface SurfaceHeader {
  /** The create-stamp line, e.g. "created by user on date". */
  createStamp: string;
  /** The volume-info footer, or null when the file has none (or one that cannot be parsed). */
  volumeInfo: FreeSurferVolumeInfo | null;
  /** Why bytes after the faces were not read as volume info, when there were any. */
  volumeInfoWarning?: string;
}

/** A triangle mesh: `positions` x,y,z per vertex (mm, as stored), `indices` three vertex indices per triangle. */
export interface Surface {
  positions: Float32Array;
  indices: Uint32Array;
  header: SurfaceHeader;
}

/** One named TRX array (dps, dpv or dpg): `components` values per row, widened or rounded to float32. */
export interface TrxArray {
  components: number;
  values: Float32Array;
  /** The dtype stored in the file (its member name's extension; "bit" is reported as "bool"). */
  dtype: string;
}

/** A TRX tractogram: the streamlines plus its named per-streamline, per-vertex and per-group arrays and its groups. */
export interface TrxTractogram extends Tractogram {
  /** data_per_streamline (also in dataPerStreamline). */
  dps: Record<string, TrxArray>;
  /** data_per_vertex (also in dataPerPoint). */
  dpv: Record<string, TrxArray>;
  /** Streamline indices of each group. */
  groups: Record<string, Uint32Array>;
  /** data_per_group: group name -> array name -> values. */
  dpg: Record<string, Record<string, TrxArray>>;
}

/** A node of a connectome network. */
export interface NetworkNode {
  /** Display text only: never interpreted as markup. */
  name: string;
  /** Centre in mm (RAS+ / MNI for the formats read here). */
  position: [number, number, number];
  /** Size value (NiiVue's sizeValue), when the file has one. */
  value?: number;
  /** Colour value for a colour map (NiiVue's colorValue), when the file has one. */
  colour?: number;
  /** Group, e.g. hemisphere or functional network, when the file has one. */
  group?: string;
}

/** An undirected weighted edge between two nodes (0-based indices into Network.nodes). */
export interface NetworkEdge {
  source: number;
  target: number;
  weight: number;
}

/** A connectome network in one shape whatever file it came from. */
export interface Network {
  nodes: NetworkNode[];
  edges: NetworkEdge[];
  /** The file's own extra fields plus `format` (which layout was read). */
  meta?: Record<string, unknown>;
}
