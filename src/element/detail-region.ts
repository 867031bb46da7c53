// The viewer's detail region: zoomed in on an OME-Zarr `src` whose finest level does not fit
// `max-volume-mb` whole, the box of a finer level around what the view shows, read once the view
// settles (docs/large-data.md, "Detail where you zoom"). The level that fits whole stays the volume:
// its window, its placement (the camera's framing, picking, slices' positions) and its data for
// picking; only the GPU's texture, and where the ray caster and slices place it, are the region's.
import { fromRowMajor } from '../scene/camera.js';
import { mappedBox } from '../scene/volume-space.js';
import type { Volume } from '../loaders/types.js';
import { ChunkCache, defaultMaxVolumeBytes, readOmeZarrLevel, type VoxelBox } from '../volume/ome-zarr.js';
import { detailLevelFor, finerLevels, visibleTextureBox } from '../volume/view-region.js';
import type { mat4 } from 'gl-matrix';
import type { VolumeTextureLimit } from '../render/pipeline.js';
import { LayerLoader, type LayerLoaderHost, type LoadTracker } from './layer-loader.js';
import { fitsVolumeTexture, type OmeZarrVolumeSource } from './ome-zarr-volume.js';

/**
 * Decoded chunks kept for detail regions, as a multiple of `max-volume-mb` (a zoom or pan back reads
 * them from memory): a region's chunks reach past it, so one region's take more than its voxels.
 */
const CACHE_BUDGETS = 2;

/** What a detail region needs from its viewer. */
export interface DetailRegionHost extends LayerLoaderHost {
  readonly maxVolumeBytes?: number | undefined;
  readonly slot: { readonly volumeTextureLimit: VolumeTextureLimit | null } | null;
}

/** A box of a finer level on show instead of the base level. */
export interface ShownDetail {
  /** Image, frame, level and box: one region is read once. */
  key: string;
  volume: Volume;
  levelIndex: number;
  box: VoxelBox;
  /** The world box (mm, before `volume-transform`) the region covers, its padding voxel left out. */
  world: { min: number[]; max: number[] };
}

export class DetailRegion {
  shown: ShownDetail | null = null;
  private readonly loader: LayerLoader<ShownDetail>;
  /** The key of the region being read ('' when none is). */
  private reading = '';
  private cache: ChunkCache | null = null;
  private cacheFor = '';

  constructor(
    private readonly host: DetailRegionHost,
    loads: LoadTracker,
    /** Puts a region on the GPU (null: the base volume again); throws when the GPU refuses it. */
    private readonly show: (region: ShownDetail | null) => void,
  ) {
    this.loader = new LayerLoader<ShownDetail>(host, loads, {
      layer: 'volume',
      isParsed: (_value): _value is ShownDetail => false,
      parse: () => {
        throw new Error('internal: a detail region is read by its task');
      },
      apply: (region) => {
        this.show(region);
        this.shown = region;
      },
    });
  }

  /**
   * The view settled on `textureToClip` (the base volume's texture cube to clip space): the region
   * that shows it at the finest level within the budget is read when it is not on show; a region on
   * show that no longer covers the view goes at once (the base level is drawn until the new one is in).
   */
  viewSettled(source: OmeZarrVolumeSource, base: Volume, textureToClip: mat4, nearMm: number): void {
    // The level on show is the finest: no region to read (the usual case, so every frame asks nothing more).
    if (finerLevels(source.image, source.levelIndex).length === 0) return;
    const visible = visibleTextureBox(textureToClip, nearMm);
    if (!visible) return;
    const dims = base.dims;
    const toVoxel = (t: number[]) => t.map((v, a) => v * (dims[a] ?? 1) - 0.5);
    const seen = mappedBox(toVoxel(visible.min), toVoxel(visible.max), fromRowMajor(base.affine));
    const world = { min: [...seen.min], max: [...seen.max] };
    const maxBytes = this.host.maxVolumeBytes ?? defaultMaxVolumeBytes();
    const target = detailLevelFor(source.image, source.levelIndex, world, maxBytes, fitsVolumeTexture(this.host.slot?.volumeTextureLimit ?? null));
    const shown = this.shown;
    const covers = shown !== null && [0, 1, 2].every((a) => shown.world.min[a]! <= world.min[a]! + 1e-6 && shown.world.max[a]! >= world.max[a]! - 1e-6);
    if (shown && !covers) this.drop();
    if (!target) {
      if (!this.shown) this.abort();
      return;
    }
    const levels = source.image.levels;
    if (this.shown && levels[target.levelIndex]!.voxelSize[0] >= levels[this.shown.levelIndex]!.voxelSize[0]) return;
    const key = `${source.url}|${source.frame}|${target.levelIndex}|${target.box.min.join(',')}|${target.box.max.join(',')}`;
    if (key === this.reading || key === this.shown?.key) return;
    this.reading = key;
    const cacheFor = `${source.url}|${maxBytes}`;
    if (cacheFor !== this.cacheFor || !this.cache) {
      this.cache = new ChunkCache(maxBytes * CACHE_BUDGETS);
      this.cacheFor = cacheFor;
    }
    const cache = this.cache;
    void this.loader.run(
      source.url,
      async (step) => {
        const volume = await readOmeZarrLevel(source.image, target.levelIndex, {
          frame: source.frame,
          box: target.box,
          cache,
          signal: step.signal,
          maxVolumeBytes: maxBytes,
          onProgress: (done, total) => step.progress(done, total, 'chunks'),
        });
        return { key, volume, levelIndex: target.levelIndex, box: target.box, world: coveredWorld(volume, target.box, levels[target.levelIndex]!.dims) };
      },
      'region',
    ).then(() => {
      if (this.reading === key) this.reading = '';
    });
  }

  /** The base volume changed (a new `src`, frame or placement): the region goes, no upload (the caller shows the base). */
  clear(): void {
    this.abort();
    this.shown = null;
  }

  /** The region on show goes, and the base level is drawn again. */
  drop(): void {
    this.abort();
    if (!this.shown) return;
    this.shown = null;
    this.show(null);
  }

  private abort(): void {
    this.loader.abort();
    this.reading = '';
  }
}

/**
 * The world box a region read covers: its voxels less the padding voxel on each side; unbounded on a
 * side where it reaches the level's edge (nothing lies past it to read).
 */
function coveredWorld(volume: Volume, box: VoxelBox, levelDims: readonly number[]): { min: number[]; max: number[] } {
  const lo = [0, 1, 2].map(() => 0.5);
  const hi = [0, 1, 2].map((a) => (volume.dims[a] ?? 1) - 1.5);
  const world = mappedBox(lo, hi, fromRowMajor(volume.affine));
  const min = [0, 1, 2].map((a) => (box.min[a]! > 0 ? world.min[a]! : -Infinity));
  const max = [0, 1, 2].map((a) => (box.max[a]! < levelDims[a]! ? world.max[a]! : Infinity));
  return { min, max };
}
