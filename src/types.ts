// The types the element's public API names, in one module that imports nothing but other public
// types: the published `.d.ts` of the element then never reaches internal render modules (and
// through them twgl's declarations, which newer TypeScript versions reject).
export type * from './events.js';
export type { Network, Surface, Tractogram, Volume } from './loaders/types.js';
export type { ColormapName } from './colour/colormaps.js';

/** Which rendering path a viewer uses. */
export type RendererKind = 'webgl2' | 'webgl1';
/** What the `renderer` attribute asks for. */
export type RendererRequest = 'auto' | RendererKind;

/** Live GPU objects and the bytes they hold, for tests and the benchmark. */
export interface GpuResourceCounts {
  textures: number;
  buffers: number;
  framebuffers: number;
  renderbuffers: number;
  programs: number;
  vertexArrays: number;
  /** Bytes of texture and buffer storage allocated (as requested, not as the driver pads it). */
  bytes: number;
}

/**
 * Where a layer's data comes from: a URL (or several, space separated, for layers made of several
 * files), the bytes of a file, a File/Blob, or data already parsed.
 */
export type LayerSource<T> = string | ArrayBuffer | ArrayBufferView | Blob | T;

/** A portal's own loader: gets the URL and an abort signal, returns the bytes. */
export type FetchBytesHook = (url: string, init: { signal: AbortSignal }) => Promise<ArrayBuffer | ArrayBufferView | Blob>;

/**
 * Where each slice sits in a mosaic and how a shader finds it. Slice k is the tile at row
 * floor(k / columns), column k mod columns, counted from texel (0, 0); inside a tile, voxel (i, j)
 * is texel (i, j). Tiles have no gutter: the shader clamps samples to half a texel inside the
 * tile, which is exactly what CLAMP_TO_EDGE does for a 3D texture, so filtering never bleeds.
 */
export interface MosaicLayout {
  columns: number;
  rows: number;
  /** Tile size in texels = the (downsampled) volume's nx, ny. */
  tileWidth: number;
  tileHeight: number;
  /** Slices = the (downsampled) volume's nz. */
  slices: number;
  textureWidth: number;
  textureHeight: number;
  /** Texels between tiles (0: samples are clamped instead). */
  padding: number;
  /** Box-filter factors applied per axis (1 = none). */
  downsample: [number, number, number];
  /** Source volume dims (x, y, z). */
  sourceDims: [number, number, number];
  /**
   * Texture coordinate p of the source cube (0..1) maps to p * scale of the downsampled grid: a
   * partial last block makes the downsampled grid cover slightly more than the source.
   */
  scale: [number, number, number];
}
