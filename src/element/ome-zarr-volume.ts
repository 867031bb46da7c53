// An OME-Zarr image as the element's base volume (`src`): which URLs are one, which level fits the
// budget (`max-volume-mb`) and the renderer's texture limit, and the coarse-to-fine read itself
// (src/volume/ome-zarr.ts does the fetching and decoding). No DOM, no GL: the element passes in what
// it knows about the device.
import type { Volume } from '../loaders/types.js';
import type { VolumeTextureLimit } from '../render/pipeline.js';
import { mosaicGrid } from '../volume/mosaic.js';
import {
  WEBGL2_MIN_3D_TEXTURE_SIZE,
  chooseLevel,
  defaultMaxVolumeBytes,
  coarsestLevel,
  openOmeZarr,
  readOmeZarrLevel,
  type OmeZarrImage,
} from '../volume/ome-zarr.js';
import { LoaderError } from '../loaders/errors.js';
import { requestInitOf, type LoadTask } from './layer-loader.js';
import type { FetchBytesHook } from '../types.js';

/**
 * Whether a `src` names an OME-Zarr image: its path (query and fragment left out) ends in `.zarr`
 * or `.zarr/` (so also `.ome.zarr`), any case. A Zarr image is a folder of many files, not one
 * byte stream whose magic could be read, so the name is all there is to go by.
 */
export function isOmeZarrUrl(url: string): boolean {
  const path = url.trim().split(/[?#]/, 1)[0]!;
  return /\.zarr\/?$/i.test(path);
}

/**
 * The level to show last: the finest whose one-frame voxels fit `maxVolumeBytes` and the renderer.
 * WebGL2: at most `maxSide` voxels a side (MAX_3D_TEXTURE_SIZE). WebGL1: the finest whose slices fit
 * the mosaic without box filtering (planMosaic's own test, mosaicGrid); if none does, the coarsest
 * within the bytes, which the mosaic then box-filters as it does any volume. Without a context, the
 * side WebGL2 guarantees. 'too-large' when not even the coarsest level fits the bytes.
 */
export function chooseVolumeLevel(image: OmeZarrImage, maxVolumeBytes: number, limit: VolumeTextureLimit | null): number {
  if (limit?.kind !== 'mosaic') {
    return chooseLevel(image, { maxVolumeBytes, max3dTextureSize: limit?.maxSide ?? WEBGL2_MIN_3D_TEXTURE_SIZE });
  }
  const withinBytes = image.levels.map((level, index) => ({ level, index })).filter(({ level }) => level.bytes <= maxVolumeBytes);
  if (withinBytes.length === 0) return chooseLevel(image, { maxVolumeBytes, max3dTextureSize: Infinity });
  const fits = fitsVolumeTexture(limit);
  const unfiltered = withinBytes.filter(({ level }) => fits(level.dims));
  const pick = (list: typeof withinBytes, finest: boolean) =>
    list.reduce((a, b) => ((finest ? b.level.bytes > a.level.bytes : b.level.bytes < a.level.bytes) ? b : a)).index;
  return unfiltered.length > 0 ? pick(unfiltered, true) : pick(withinBytes, false);
}

/**
 * Whether the renderer holds a volume of `dims` as it is: WebGL2's 3D texture side (without a context,
 * the side WebGL2 guarantees), or WebGL1's mosaic without box filtering.
 */
export function fitsVolumeTexture(limit: VolumeTextureLimit | null): (dims: readonly number[]) => boolean {
  if (limit?.kind === 'mosaic') return (dims) => mosaicGrid(dims[0]!, dims[1]!, dims[2]!, limit.maxSize) !== null;
  const side = limit?.maxSide ?? WEBGL2_MIN_3D_TEXTURE_SIZE;
  return (dims) => Math.max(dims[0]!, dims[1]!, dims[2]!) <= side;
}

/** Chunks a whole level of one frame and channel is read in (what `progress` counts). */
export function levelChunkCount(image: OmeZarrImage, levelIndex: number): number {
  const level = image.levels[levelIndex]!;
  const { x, y, z } = image.axisIndex;
  return [x, y, z].reduce((n, axis, k) => n * Math.ceil(level.dims[k]! / level.chunks[axis]!), 1);
}

/** Frames (the `t` axis) of an image; 1 without one. */
export function omeZarrFrames(image: OmeZarrImage): number {
  const t = image.axisIndex.t;
  return t === undefined ? 1 : image.levels[0]!.shape[t]!;
}

/** Where a volume read from an OME-Zarr image came from: enough to read another frame of it. */
export interface OmeZarrVolumeSource {
  url: string;
  image: OmeZarrImage;
  levelIndex: number;
  /** The `t` index read. */
  frame: number;
  /** Frames of the image. */
  frames: number;
}

export interface OmeZarrVolumeOptions {
  signal: AbortSignal;
  requestInit?: RequestInit | undefined;
  /** Most bytes of one frame's voxels (`max-volume-mb`). */
  maxVolumeBytes: number;
  /** The renderer's texture limit, read once the metadata is in (the renderer may change meanwhile). */
  limit: () => VolumeTextureLimit | null;
  /** The frame to read, given how many the image has (the caller reports a frame past the last). */
  frameOf: (frames: number) => number;
  /** Chunks read and in all, over both levels. */
  onProgress: (loaded: number, total: number) => void;
  /** The coarsest level, read first (not called when it is also the level chosen). */
  onCoarse: (volume: Volume, source: OmeZarrVolumeSource) => void;
}

/** Opens `url` and reads the coarsest level (handed to onCoarse), then the level that fits; resolves with that one. */
export async function loadOmeZarrVolume(url: string, options: OmeZarrVolumeOptions): Promise<{ volume: Volume; source: OmeZarrVolumeSource }> {
  const image = await openOmeZarr(url, options.requestInit ? { requestInit: options.requestInit } : {});
  options.signal.throwIfAborted();
  const chosen = chooseVolumeLevel(image, options.maxVolumeBytes, options.limit());
  const coarse = coarsestLevel(image);
  const frames = omeZarrFrames(image);
  const frame = options.frameOf(frames);
  const levels = coarse === chosen ? [chosen] : [coarse, chosen];
  const total = levels.reduce((n, index) => n + levelChunkCount(image, index), 0);
  let before = 0;
  let result: { volume: Volume; source: OmeZarrVolumeSource } | null = null;
  for (const levelIndex of levels) {
    const volume = await readOmeZarrLevel(image, levelIndex, {
      frame,
      signal: options.signal,
      maxVolumeBytes: options.maxVolumeBytes,
      onProgress: (done) => options.onProgress(before + done, total),
    });
    before += levelChunkCount(image, levelIndex);
    const source: OmeZarrVolumeSource = { url, image, levelIndex, frame, frames };
    if (levelIndex !== chosen) options.onCoarse(volume, source);
    else result = { volume, source };
  }
  return result!;
}

/** Reads frame `frame` of the level already on show (the `frame` attribute changed). */
export async function readOmeZarrFrame(
  source: OmeZarrVolumeSource,
  frame: number,
  options: { signal: AbortSignal; onProgress: (loaded: number, total: number) => void },
): Promise<{ volume: Volume; source: OmeZarrVolumeSource }> {
  if (!(Number.isInteger(frame) && frame >= 0 && frame < source.frames)) {
    throw new LoaderError('unsupported', `${source.url} has ${source.frames} frames; frame ${frame} is not one of them.`);
  }
  const volume = await readOmeZarrLevel(source.image, source.levelIndex, { frame, signal: options.signal, onProgress: options.onProgress });
  return { volume, source: { ...source, frame } };
}

/**
 * Another frame of the OME-Zarr level on show as a layer loader's task (`progress` per chunk); the
 * volume read is recorded in `sources`.
 */
export function omeZarrFrameTask(source: OmeZarrVolumeSource, frame: number, sources: WeakMap<Volume, OmeZarrVolumeSource>): LoadTask<Volume> {
  return async (step) => {
    const read = await readOmeZarrFrame(source, frame, { signal: step.signal, onProgress: (loaded, total) => step.progress(loaded, total, 'chunks') });
    sources.set(read.volume, read.source);
    return read.volume;
  };
}

/** What a layer's OME-Zarr read takes from its element: the request options, or a hook that cannot serve one. */
export interface OmeZarrRequestHost {
  requestInit?: RequestInit | undefined;
  crossorigin?: string | null | undefined;
  fetchBytes?: FetchBytesHook | undefined;
}

/**
 * The request options of a layer's OME-Zarr read (`crossorigin` as credentials). A `fetchBytes` hook
 * hands over one file per URL, and an OME-Zarr image is read in many requests: `unsupported`.
 */
export function omeZarrRequestInit(host: OmeZarrRequestHost, url: string): RequestInit | undefined {
  if (host.fetchBytes) {
    throw new LoaderError('unsupported', `${url} is an OME-Zarr image, read in many requests; a fetchBytes hook hands over one file per URL. Pass the credentials in requestInit instead.`);
  }
  return requestInitOf(host);
}

/** What a layer reading an OME-Zarr `src` gives: its request options, budget and GPU slot. */
export interface OmeZarrLayerHost extends OmeZarrRequestHost {
  readonly maxVolumeBytes?: number | undefined;
  readonly slot: { readonly volumeTextureLimit: VolumeTextureLimit | null } | null;
}

/**
 * A layer's OME-Zarr `src` as its loader's task: the coarsest level put on show first (`step.show`), then the finest that
 * fits `max-volume-mb` and the renderer, at `frameOf(frames)`; progress counts chunks over both levels.
 * Each level read is recorded in `sources` (its image, level and frame).
 */
export async function loadOmeZarrLayer(
  url: string,
  host: OmeZarrLayerHost,
  step: { signal: AbortSignal; progress(loaded: number, total: number, unit: 'chunks'): void; show(coarse: Volume): void },
  read: { frameOf: (frames: number) => number; sources: WeakMap<Volume, OmeZarrVolumeSource> },
): Promise<Volume> {
  const { volume, source } = await loadOmeZarrVolume(url, {
    signal: step.signal,
    requestInit: omeZarrRequestInit(host, url),
    maxVolumeBytes: host.maxVolumeBytes ?? defaultMaxVolumeBytes(),
    limit: () => host.slot?.volumeTextureLimit ?? null,
    frameOf: read.frameOf,
    onProgress: (loaded, total) => step.progress(loaded, total, 'chunks'),
    onCoarse: (coarse, coarseSource) => {
      read.sources.set(coarse, coarseSource);
      step.show(coarse);
    },
  });
  read.sources.set(volume, source);
  return volume;
}
