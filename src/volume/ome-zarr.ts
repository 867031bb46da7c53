// OME-Zarr multiscale images (NGFF 0.4 on Zarr v2, 0.5 on Zarr v3) as Volumes, through zarrita
// (metadata, codecs, chunk decoding); this module picks the level, fetches the chunks of a level or
// of a box with bounded concurrency, retries with back-off, de-duplication, an optional bounded
// chunk cache, abort and progress, and builds the voxel -> RAS+ mm affine.
//
// Axis convention (docs/large-data.md; OME-Zarr itself names no anatomical directions): the spatial
// axes x, y, z are the RAS+ axes (x: towards the right, y: anterior, z: superior) and their unit is
// converted to mm (no unit: mm). Voxel (i, j, k) is element [.., k, j, i] (NGFF orders axes
// t, c, z, y, x, so x is fastest, as i is in a NIfTI volume), and world = scale * index +
// translation with the level's scale and translation (then the multiscale's own, if any).
// Missing chunks (404) are the fill value, as the Zarr spec says; they are counted.
import * as zarr from 'zarrita';
import { LoaderError } from '../loaders/errors.js';
import type { Volume, VoxelArray, VoxelType } from '../loaders/types.js';

/** Proposed default of `max-volume-mb`: 256 MiB of voxels, a quarter of what a 1 GiB-GPU desktop may give one texture; phones should pass less (see defaultMaxVolumeBytes). */
export const DEFAULT_MAX_VOLUME_MB = 256;
/** WebGL2's guaranteed MAX_3D_TEXTURE_SIZE (most desktops have 2048). */
export const WEBGL2_MIN_3D_TEXTURE_SIZE = 256;
/** Chunk requests in flight at once. */
export const DEFAULT_CHUNK_CONCURRENCY = 6;
/** Attempts per chunk after the first, and the first back-off (doubled each time), ms. */
export const DEFAULT_RETRIES = 3;
export const DEFAULT_BACKOFF_MS = 250;

const UNIT_TO_MM: Record<string, number> = {
  millimeter: 1, micrometer: 1e-3, nanometer: 1e-6, centimeter: 10, decimeter: 100, meter: 1000, angstrom: 1e-7,
};
const DTYPES: Record<string, VoxelType> = {
  uint8: 'uint8', int8: 'int8', uint16: 'uint16', int16: 'int16', uint32: 'uint32', int32: 'int32', float32: 'float32', float64: 'float64',
};
const ARRAYS: Record<string, new (n: number) => VoxelArray> = {
  uint8: Uint8Array, int8: Int8Array, uint16: Uint16Array, int16: Int16Array, uint32: Uint32Array, int32: Int32Array, float32: Float32Array, float64: Float64Array,
};

/**
 * `max-volume-mb` sized to the device: a quarter of `navigator.deviceMemory` (GiB, which browsers
 * cap at 8) or DEFAULT_MAX_VOLUME_MB when unknown, whichever is smaller, in bytes.
 */
export function defaultMaxVolumeBytes(deviceMemoryGiB?: number): number {
  const mb = deviceMemoryGiB && deviceMemoryGiB > 0 ? Math.min(DEFAULT_MAX_VOLUME_MB, (deviceMemoryGiB * 1024) / 4) : DEFAULT_MAX_VOLUME_MB;
  return mb * 2 ** 20;
}

export interface OmeZarrAxis {
  name: string;
  type?: string;
  unit?: string;
}

/** One resolution level. */
export interface OmeZarrLevel {
  path: string;
  /** The array's shape, all axes. */
  shape: number[];
  chunks: number[];
  dtype: VoxelType;
  /** [nx, ny, nz] voxels. */
  dims: [number, number, number];
  /** mm along x, y, z. */
  voxelSize: [number, number, number];
  /** Voxel (i, j, k) -> RAS+ mm, 16 numbers row-major. */
  affine: number[];
  /** Bytes of one 3D frame of this level. */
  bytes: number;
  array: zarr.Array<zarr.DataType, zarr.Readable>;
}

export interface OmeZarrImage {
  url: string;
  /** NGFF version of the metadata ('0.4', '0.5', ...). */
  version: string;
  zarrFormat: 2 | 3;
  axes: OmeZarrAxis[];
  /** Finest first, as the metadata lists them. */
  levels: OmeZarrLevel[];
  /** Index of each axis: x, y, z, and t / c when present. */
  axisIndex: { x: number; y: number; z: number; t?: number; c?: number };
  attributes: Record<string, unknown>;
  /** Requests made, bytes received, and keys not found (404), over every read of this image. */
  counters: { requests: number; bytes: number; missing: number };
}

export interface OpenOmeZarrOptions {
  /** Headers, credentials (a portal's token) for every request. */
  requestInit?: RequestInit;
}

function fail(code: 'bad-magic' | 'unsupported' | 'corrupt' | 'too-large' | 'truncated', message: string): never {
  throw new LoaderError(code, message);
}

function isObject(value: unknown): value is Record<string, unknown> {
  return value !== null && typeof value === 'object' && !Array.isArray(value);
}

function numbers(value: unknown, length: number, what: string): number[] {
  if (!Array.isArray(value) || value.length !== length || !value.every((v) => typeof v === 'number' && Number.isFinite(v))) {
    fail('corrupt', `${what} must be ${length} finite numbers, not ${JSON.stringify(value)}.`);
  }
  return value as number[];
}

/** scale and translation of a coordinateTransformations list (identity parts when absent). */
function transformOf(list: unknown, n: number, what: string): { scale: number[]; translation: number[] } {
  const scale = new Array<number>(n).fill(1);
  const translation = new Array<number>(n).fill(0);
  if (list === undefined) return { scale, translation };
  if (!Array.isArray(list)) fail('corrupt', `${what} coordinateTransformations is not a list.`);
  for (const t of list) {
    if (!isObject(t)) fail('corrupt', `${what} has a coordinate transformation that is not an object.`);
    if (t.type === 'scale') numbers(t.scale, n, `${what} scale`).forEach((v, i) => (scale[i] = v));
    else if (t.type === 'translation') numbers(t.translation, n, `${what} translation`).forEach((v, i) => (translation[i] = v));
    else if (t.type !== 'identity') fail('unsupported', `${what} has a coordinate transformation of type "${String(t.type)}"; only scale and translation are read.`);
  }
  return { scale, translation };
}

/** Opens the OME-Zarr image at `url` (its root: .zattrs / zarr.json with "multiscales") and describes every level. */
export async function openOmeZarr(url: string, options: OpenOmeZarrOptions = {}): Promise<OmeZarrImage> {
  // zarrita's store needs an absolute URL: a relative one is taken against the page (or worker).
  const base = (globalThis as { location?: { href: string } }).location?.href;
  const absolute = base ? new URL(url, base).href : url;
  const fetchStore = new zarr.FetchStore(absolute, options.requestInit ? { overrides: options.requestInit } : {});
  const counters = { requests: 0, bytes: 0, missing: 0 };
  // The fetch store, counted: bytes received, and keys answered 404 (a missing chunk is the fill value).
  const store: zarr.AsyncReadable = {
    async get(key: zarr.AbsolutePath, init?: RequestInit) {
      counters.requests++;
      const bytes = await fetchStore.get(key, init);
      if (bytes === undefined) counters.missing++;
      else counters.bytes += bytes.length;
      return bytes;
    },
  };
  const root = zarr.root(store);
  let group: zarr.Group<zarr.Readable>;
  let zarrFormat: 2 | 3;
  try {
    group = await zarr.open.v3(root, { kind: 'group' });
    zarrFormat = 3;
  } catch {
    try {
      group = await zarr.open.v2(root, { kind: 'group' });
      zarrFormat = 2;
    } catch (error) {
      fail('bad-magic', `${url} is not a Zarr group (no zarr.json or .zgroup/.zattrs): ${error instanceof Error ? error.message : String(error)}.`);
    }
  }
  const attributes = group.attrs as Record<string, unknown>;
  const ome = isObject(attributes.ome) ? attributes.ome : attributes;
  const multiscales = ome.multiscales;
  if (!Array.isArray(multiscales) || !isObject(multiscales[0])) fail('bad-magic', `${url} is a Zarr group without OME-Zarr "multiscales" metadata.`);
  const ms = multiscales[0] as Record<string, unknown>;
  const version = String(ome.version ?? ms.version ?? '');
  const rawAxes = ms.axes;
  if (!Array.isArray(rawAxes)) fail('corrupt', `${url}: the multiscales entry has no axes list.`);
  const axes: OmeZarrAxis[] = rawAxes.map((a) => (typeof a === 'string' ? { name: a } : isObject(a) ? (a as unknown as OmeZarrAxis) : fail('corrupt', `${url}: an axis is ${JSON.stringify(a)}.`)));
  const find = (name: string) => axes.findIndex((a) => a.name === name);
  const x = find('x');
  const y = find('y');
  const z = find('z');
  if (x < 0 || y < 0 || z < 0) fail('unsupported', `${url} has the axes ${axes.map((a) => a.name).join(', ')}; a volume needs x, y and z.`);
  if (!(z < y && y < x && x === axes.length - 1)) fail('unsupported', `${url} orders its spatial axes ${axes.map((a) => a.name).join(', ')}; NGFF's z, y, x (x last) is read.`);
  const n = axes.length;
  const mm = [x, y, z].map((i) => {
    const unit = axes[i]!.unit;
    if (unit === undefined) return 1;
    const factor = UNIT_TO_MM[unit];
    if (factor === undefined) fail('unsupported', `${url}: the unit "${unit}" of axis ${axes[i]!.name} is not a length this viewer converts.`);
    return factor;
  });
  const global = transformOf(ms.coordinateTransformations, n, `${url} multiscales`);
  const datasets = ms.datasets;
  if (!Array.isArray(datasets) || datasets.length === 0) fail('corrupt', `${url}: the multiscales entry lists no datasets.`);
  const levels: OmeZarrLevel[] = [];
  for (const dataset of datasets) {
    if (!isObject(dataset) || typeof dataset.path !== 'string') fail('corrupt', `${url}: a dataset without a path.`);
    const path = dataset.path;
    let array: zarr.Array<zarr.DataType, zarr.Readable>;
    try {
      array = await (zarrFormat === 3 ? zarr.open.v3(root.resolve(path), { kind: 'array' }) : zarr.open.v2(root.resolve(path), { kind: 'array' }));
    } catch (error) {
      fail('corrupt', `${url}: level "${path}" cannot be opened: ${error instanceof Error ? error.message : String(error)}.`);
    }
    const shape = array.shape;
    if (shape.length !== n || !shape.every((s) => Number.isSafeInteger(s) && s >= 1)) {
      fail('corrupt', `${url}: level "${path}" has the shape [${shape.join(', ')}] for the ${n} axes ${axes.map((a) => a.name).join(', ')}.`);
    }
    const chunks = array.chunks;
    if (chunks.length !== n || !chunks.every((c) => Number.isSafeInteger(c) && c >= 1)) fail('corrupt', `${url}: level "${path}" has the chunk shape [${chunks.join(', ')}].`);
    const dtype = DTYPES[array.dtype];
    if (!dtype) fail('unsupported', `${url}: level "${path}" holds ${array.dtype} values; uint8/16/32, int8/16/32, float32 and float64 are read.`);
    const local = transformOf(dataset.coordinateTransformations, n, `${url} level "${path}"`);
    const axis = (i: number) => ({ scale: local.scale[i]! * global.scale[i]!, translation: local.translation[i]! * global.scale[i]! + global.translation[i]! });
    const [sx, sy, sz] = [x, y, z].map((i, k) => axis(i).scale * mm[k]!) as [number, number, number];
    const [tx, ty, tz] = [x, y, z].map((i, k) => axis(i).translation * mm[k]!) as [number, number, number];
    if (sx <= 0 || sy <= 0 || sz <= 0) fail('corrupt', `${url}: level "${path}" has a scale of zero or below along a spatial axis.`);
    const dims: [number, number, number] = [shape[x]!, shape[y]!, shape[z]!];
    levels.push({
      path,
      shape,
      chunks,
      dtype,
      dims,
      voxelSize: [sx, sy, sz],
      affine: [sx, 0, 0, tx, 0, sy, 0, ty, 0, 0, sz, tz, 0, 0, 0, 1],
      bytes: dims[0] * dims[1] * dims[2] * bytesOf(dtype),
      array,
    });
  }
  const axisIndex: OmeZarrImage['axisIndex'] = { x, y, z };
  const t = find('t');
  const c = find('c');
  if (t >= 0) axisIndex.t = t;
  if (c >= 0) axisIndex.c = c;
  return { url, version, zarrFormat, axes, levels, axisIndex, attributes, counters };
}

function bytesOf(dtype: VoxelType): number {
  return { uint8: 1, int8: 1, uint16: 2, int16: 2, uint32: 4, int32: 4, float32: 4, float64: 8, rgb24: 3 }[dtype];
}

export interface LevelBudget {
  /** Most bytes of voxels (one 3D frame). */
  maxVolumeBytes: number;
  /** Largest 3D texture side (MAX_3D_TEXTURE_SIZE). */
  max3dTextureSize: number;
}

/** Index of the finest level within the budget; 'too-large' when not even the coarsest fits. */
export function chooseLevel(image: OmeZarrImage, budget: LevelBudget): number {
  let best = -1;
  image.levels.forEach((level, i) => {
    const fits = level.bytes <= budget.maxVolumeBytes && Math.max(...level.dims) <= budget.max3dTextureSize;
    if (fits && (best < 0 || level.bytes > image.levels[best]!.bytes)) best = i;
  });
  if (best < 0) {
    const coarsest = image.levels.reduce((a, b) => (b.bytes < a.bytes ? b : a));
    fail(
      'too-large',
      `${image.url}: even its coarsest level (${coarsest.dims.join('×')}, ${coarsest.bytes} bytes) is more than the budget ` +
        `(${budget.maxVolumeBytes} bytes, ${budget.max3dTextureSize} voxels a side).`,
    );
  }
  return best;
}

/** Index of the coarsest level (fewest voxels). */
export function coarsestLevel(image: OmeZarrImage): number {
  let best = 0;
  image.levels.forEach((level, i) => {
    if (level.bytes < image.levels[best]!.bytes) best = i;
  });
  return best;
}

/** A box of voxels, [min, max) along i, j, k. */
export interface VoxelBox {
  min: [number, number, number];
  max: [number, number, number];
}

/** Decoded chunks kept for reuse, least recently used dropped past `maxBytes`; also joins concurrent requests for one chunk. */
export class ChunkCache {
  private readonly done = new Map<string, { data: VoxelArray; bytes: number }>();
  private readonly pending = new Map<string, Promise<zarr.Chunk<zarr.DataType>>>();
  bytes = 0;
  hits = 0;
  joined = 0;
  constructor(readonly maxBytes = 0) {}

  get(key: string): VoxelArray | undefined {
    const entry = this.done.get(key);
    if (!entry) return undefined;
    this.done.delete(key);
    this.done.set(key, entry);
    this.hits++;
    return entry.data;
  }

  put(key: string, data: VoxelArray): void {
    if (this.maxBytes <= 0 || data.byteLength > this.maxBytes) return;
    this.done.set(key, { data, bytes: data.byteLength });
    this.bytes += data.byteLength;
    for (const [k, v] of this.done) {
      if (this.bytes <= this.maxBytes) break;
      this.done.delete(k);
      this.bytes -= v.bytes;
    }
  }

  /** The one request in flight for `key`, or a new one from `start`. */
  join(key: string, start: () => Promise<zarr.Chunk<zarr.DataType>>): Promise<zarr.Chunk<zarr.DataType>> {
    const running = this.pending.get(key);
    if (running) {
      this.joined++;
      return running;
    }
    const promise = start().finally(() => this.pending.delete(key));
    this.pending.set(key, promise);
    return promise;
  }
}

export interface ReadLevelOptions {
  /** Frame (t) and channel (c) to read; 0 by default. */
  frame?: number;
  channel?: number;
  /** Only these voxels of the level (default: all). */
  box?: VoxelBox;
  concurrency?: number;
  retries?: number;
  backoffMs?: number;
  /** Waits `ms` (the back-off); tests pass a fake clock. */
  sleep?: (ms: number) => Promise<void>;
  signal?: AbortSignal;
  /** After each chunk: chunks done and in all, and bytes of voxels decoded. */
  onProgress?: (done: number, total: number) => void;
  cache?: ChunkCache;
  /** Refuse a level (or box) of more voxel bytes than this ('too-large'), before any chunk is fetched. */
  maxVolumeBytes?: number;
}

export interface ReadStats {
  chunks: number;
  missingChunks: number;
  retries: number;
  cacheHits: number;
}

const realSleep = (ms: number) => new Promise<void>((resolve) => setTimeout(resolve, ms));

/** Reads one level (or a box of it) of one frame and channel into a Volume (RAS+ mm affine, slope 1, inter 0). */
export async function readOmeZarrLevel(image: OmeZarrImage, levelIndex: number, options: ReadLevelOptions = {}): Promise<Volume & { stats: ReadStats }> {
  const level = image.levels[levelIndex];
  if (!level) throw new RangeError(`level ${levelIndex} does not exist (${image.levels.length} levels)`);
  const { x, y, z, t, c } = image.axisIndex;
  const box = options.box ?? { min: [0, 0, 0], max: level.dims };
  for (let a = 0; a < 3; a++) {
    if (!(Number.isInteger(box.min[a]) && Number.isInteger(box.max[a]) && box.min[a]! >= 0 && box.max[a]! <= level.dims[a]! && box.min[a]! < box.max[a]!)) {
      throw new RangeError(`the box [${box.min}]..[${box.max}] is not inside the level's ${level.dims.join('×')} voxels`);
    }
  }
  const [nx, ny, nz] = [box.max[0] - box.min[0], box.max[1] - box.min[1], box.max[2] - box.min[2]];
  const voxelBytes = nx * ny * nz * bytesOf(level.dtype);
  if (options.maxVolumeBytes !== undefined && voxelBytes > options.maxVolumeBytes) {
    fail('too-large', `${image.url} level "${level.path}": ${nx}×${ny}×${nz} voxels need ${voxelBytes} bytes, more than the ${options.maxVolumeBytes} allowed.`);
  }
  const fixed = new Map<number, number>();
  if (t !== undefined) fixed.set(t, options.frame ?? 0);
  if (c !== undefined) fixed.set(c, options.channel ?? 0);
  level.shape.forEach((size, axis) => {
    if (axis === x || axis === y || axis === z) return;
    const index = fixed.get(axis) ?? 0;
    if (!(Number.isInteger(index) && index >= 0 && index < size)) {
      throw new RangeError(`${image.axes[axis]!.name} = ${index} is not in 0..${size - 1}`);
    }
    fixed.set(axis, index);
  });
  const out = new ARRAYS[level.dtype]!(nx * ny * nz);
  const chunks = level.chunks;
  const chunkRange = (axis: number, lo: number, hi: number) => [Math.floor(lo / chunks[axis]!), Math.floor((hi - 1) / chunks[axis]!)] as const;
  const [x0, x1] = chunkRange(x, box.min[0], box.max[0]);
  const [y0, y1] = chunkRange(y, box.min[1], box.max[1]);
  const [z0, z1] = chunkRange(z, box.min[2], box.max[2]);
  const coords: number[][] = [];
  for (let cz = z0; cz <= z1; cz++) {
    for (let cy = y0; cy <= y1; cy++) {
      for (let cx = x0; cx <= x1; cx++) {
        const coord = level.shape.map((_, axis) => (axis === x ? cx : axis === y ? cy : axis === z ? cz : Math.floor(fixed.get(axis)! / chunks[axis]!)));
        coords.push(coord);
      }
    }
  }
  const stats: ReadStats = { chunks: coords.length, missingChunks: 0, retries: 0, cacheHits: 0 };
  const cache = options.cache ?? new ChunkCache(0);
  const sleep = options.sleep ?? realSleep;
  const retries = options.retries ?? DEFAULT_RETRIES;
  const backoff = options.backoffMs ?? DEFAULT_BACKOFF_MS;
  const chunkElements = chunks.reduce((a, b) => a * b, 1);
  let done = 0;
  const missingBefore = image.counters.missing;

  const fetchChunk = async (coord: number[]): Promise<zarr.Chunk<zarr.DataType>> => {
    for (let attempt = 0; ; attempt++) {
      options.signal?.throwIfAborted();
      try {
        const chunk = await level.array.getChunk(coord, options.signal ? { signal: options.signal } : undefined);
        return chunk;
      } catch (error) {
        if (options.signal?.aborted) throw options.signal.reason;
        if (attempt >= retries || isPermanent(error)) {
          fail('corrupt', `${image.url} level "${level.path}" chunk ${coord.join('.')} could not be read: ${error instanceof Error ? error.message : String(error)}.`);
        }
        stats.retries++;
        await sleep(backoff * 2 ** attempt);
      }
    }
  };

  const place = (coord: number[], data: VoxelArray) => {
    // The chunk's voxels that fall in the box, copied x-run by x-run (C order: x fastest).
    const cxs = chunks[x]!;
    const cys = chunks[y]!;
    const czs = chunks[z]!;
    const strideY = cxs;
    const strideZ = cxs * cys;
    // Offset of the fixed (t, c) position inside the chunk.
    let base = 0;
    let stride = 1;
    for (let axis = level.shape.length - 1; axis >= 0; axis--) {
      if (axis !== x && axis !== y && axis !== z) base += (fixed.get(axis)! % chunks[axis]!) * stride;
      stride *= chunks[axis]!;
    }
    const gx0 = coord[x]! * cxs;
    const gy0 = coord[y]! * cys;
    const gz0 = coord[z]! * czs;
    const ix0 = Math.max(box.min[0], gx0);
    const ix1 = Math.min(box.max[0], gx0 + cxs);
    const iy0 = Math.max(box.min[1], gy0);
    const iy1 = Math.min(box.max[1], gy0 + cys);
    const iz0 = Math.max(box.min[2], gz0);
    const iz1 = Math.min(box.max[2], gz0 + czs);
    for (let k = iz0; k < iz1; k++) {
      for (let j = iy0; j < iy1; j++) {
        const from = base + (k - gz0) * strideZ + (j - gy0) * strideY + (ix0 - gx0);
        const to = ((k - box.min[2]) * ny + (j - box.min[1])) * nx + (ix0 - box.min[0]);
        (out as Uint8Array).set((data as Uint8Array).subarray(from, from + (ix1 - ix0)), to);
      }
    }
  };

  let next = 0;
  const worker = async () => {
    while (next < coords.length) {
      const coord = coords[next++]!;
      const key = `${level.path}/${coord.join('.')}`;
      let data = cache.get(key);
      if (data) stats.cacheHits++;
      else {
        const chunk = await cache.join(key, () => fetchChunk(coord));
        if (chunk.data.length !== chunkElements || !(chunk.data instanceof ARRAYS[level.dtype]!)) {
          fail('corrupt', `${image.url} level "${level.path}" chunk ${coord.join('.')} decodes to ${chunk.data.length} values; its chunk shape [${chunks.join(', ')}] needs ${chunkElements}.`);
        }
        if (!isCOrder(chunk.stride, chunks)) fail('unsupported', `${image.url} level "${level.path}" is stored in Fortran order; C order is read.`);
        data = chunk.data as VoxelArray;
        cache.put(key, data);
      }
      place(coord, data);
      options.onProgress?.(++done, coords.length);
    }
  };
  await Promise.all(Array.from({ length: Math.max(1, Math.min(options.concurrency ?? DEFAULT_CHUNK_CONCURRENCY, coords.length)) }, worker));
  stats.missingChunks = image.counters.missing - missingBefore;
  const affine = level.affine.slice();
  // The box's origin: voxel min of the level.
  for (let r = 0; r < 3; r++) affine[4 * r + 3] = level.affine[4 * r + 3]! + level.affine[4 * r + r]! * box.min[r]!;
  return {
    dims: [nx, ny, nz],
    voxelSize: level.voxelSize.slice(),
    datatype: level.dtype,
    data: out,
    slope: 1,
    inter: 0,
    affine,
    header: {
      format: 'ome-zarr',
      url: image.url,
      ngffVersion: image.version,
      zarrFormat: image.zarrFormat,
      level: level.path,
      levelIndex,
      levels: image.levels.map((l) => ({ path: l.path, dims: l.dims, voxelSize: l.voxelSize })),
      box,
      frame: options.frame ?? 0,
      channel: options.channel ?? 0,
      axes: image.axes,
    },
    stats,
  };
}

function isCOrder(stride: number[], chunks: number[]): boolean {
  let expected = 1;
  for (let axis = chunks.length - 1; axis >= 0; axis--) {
    if (chunks[axis]! > 1 && stride[axis] !== expected) return false;
    expected *= chunks[axis]!;
  }
  return true;
}

/** Errors a retry cannot fix (bad metadata or data, not the network). */
function isPermanent(error: unknown): boolean {
  return error instanceof LoaderError || (error instanceof Error && /codec|decode|invalid|unknown/i.test(error.message) && !/fetch|network|status 5/i.test(error.message));
}

export interface CoarseToFineOptions extends Omit<ReadLevelOptions, 'box' | 'maxVolumeBytes'> {
  budget: LevelBudget;
  /** Each volume as it is ready: the coarsest level first, then the finest that fits (final). */
  onVolume?: (volume: Volume, levelIndex: number, final: boolean) => void;
  requestInit?: RequestInit;
}

/** Opens `url`, reads the coarsest level (shown at once), then the finest level within the budget. */
export async function loadOmeZarrCoarseToFine(url: string, options: CoarseToFineOptions): Promise<Volume> {
  const image = await openOmeZarr(url, options.requestInit ? { requestInit: options.requestInit } : {});
  const finest = chooseLevel(image, options.budget);
  const coarsest = coarsestLevel(image);
  const read = (index: number) => readOmeZarrLevel(image, index, { ...options, maxVolumeBytes: options.budget.maxVolumeBytes });
  if (coarsest !== finest) {
    const first = await read(coarsest);
    options.onVolume?.(first, coarsest, false);
  }
  const last = await read(finest);
  options.onVolume?.(last, finest, true);
  return last;
}
