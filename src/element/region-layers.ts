import type { ViewerErrorCode } from '../events.js';
import type { BvvRoi } from '../layers/bvv-roi.js';
import type { Volume } from '../loaders/types.js';
import { composeAffine } from '../scene/layer-transforms.js';
import { fromRowMajor } from '../scene/camera.js';
import { mappedBox } from '../scene/volume-space.js';
import type { mat4 } from 'gl-matrix';
import { DEFAULT_REGION, applyRegionAttributes, type RegionSpec } from '../tracts/region-attributes.js';
import { invertRowMajor, labelMask, type LabelMask, type Region, type RegionMode, type RegionShape } from '../tracts/selection.js';
import type { MeshFrameState } from '../render/frame-state.js';
import { buildLabelRegionMesh, buildRegionMesh, type MeshGeometry, type RegionMeshShape } from '../render/mesh-geometry.js';
import type { ViewerSlot } from '../render/viewer-slot.js';
import type { LayerSource } from '../types.js';
import { LayerLoader, isVolume, layerError, type LayerLoaderHost, type LoadTracker } from './layer-loader.js';

/** What regions need from the viewer. */
export interface RegionLayersHost extends LayerLoaderHost {
  /** The GPU slot, when there is one: the region's shape is uploaded to it. */
  readonly slot: ViewerSlot | null;
  /** Volume bytes to a Volume (NIfTI/MGH by content), as for the viewer's own volume. */
  parseVolumeBytes(bytes: Uint8Array, owned: boolean): Promise<Volume>;
  ownsBytes(urls: string[]): boolean;
  /** `volume-transform`: label volumes are placed by their affine and it, as the volume is. */
  readonly volumeTransform: mat4 | null;
  /** The world boxes of the loaded tract layers a region with this `target` applies to (empty: every layer). */
  tractBoxes(target: string): { min: number[]; max: number[] }[];
}

/** `<bvv-roi>` properties and the attributes they carry. */
const REGION_PROPERTIES: Readonly<Record<string, string>> = {
  shape: 'shape',
  center: 'center',
  radius: 'radius',
  size: 'size',
  mode: 'mode',
  labels: 'labels',
  target: 'target',
};

/** The colour of a region's shape by its mode (rgb 0-1): include green, exclude red, endpoint blue. */
export const REGION_COLOURS: Readonly<Record<RegionMode, readonly number[]>> = {
  include: [0.25, 0.85, 0.35],
  exclude: [0.95, 0.25, 0.2],
  endpoint: [0.3, 0.55, 1],
};
/** Regions' shapes are translucent (depth-peeled with the other translucent layers). */
export const REGION_OPACITY = 0.3;

/** Numbers the regions for the selection cache's keys. */
let nextRegionId = 0;

/**
 * One `<bvv-roi>` child: its attributes parsed (a bad value is reported and the previous one stays),
 * and with `src` its label volume loaded. `region` is what the selection applies; `changed` is called
 * whenever it changes.
 */
export class RegionLayer {
  spec: RegionSpec = DEFAULT_REGION;
  private labelVolume: Volume | null = null;
  private readonly loader: LayerLoader<Volume>;
  private requestedUrl = '';

  constructor(
    private readonly host: RegionLayersHost,
    loads: LoadTracker,
    readonly element: BvvRoi,
    private readonly onChange: () => void,
  ) {
    this.loader = new LayerLoader<Volume>(host, loads, {
      layer: 'regions',
      target: element,
      inflatesItself: true,
      isParsed: isVolume,
      parse: ([bytes], urls) => host.parseVolumeBytes(bytes!, host.ownsBytes(urls)),
      apply: (volume) => this.setLabelVolume(volume, this.spec),
    });
    this.applyAttributes(regionAttributes(element));
    const data = element.takeAssignedData();
    if (data) this.load(data);
    else if (element.src) this.load(element.src);
  }

  /** The element's properties changed (camelCase names; 'data' for an assigned label volume). */
  changed(changed: string[]): void {
    const values = regionAttributes(this.element);
    const styled: Record<string, unknown> = {};
    for (const property of changed) {
      const attribute = REGION_PROPERTIES[property];
      if (attribute) styled[attribute] = values[attribute];
    }
    if (Object.keys(styled).length > 0) this.applyAttributes(styled);
    // Showing or hiding the shape changes the picture, not the selection.
    if (changed.includes('hidden')) this.onChange();
    if (changed.includes('data')) {
      const data = this.element.takeAssignedData();
      if (data) this.load(data);
    }
    if (changed.includes('src')) {
      if (this.element.src) this.load(this.element.src);
      else {
        this.loader.abort();
        this.requestedUrl = '';
        this.labelVolume = null;
        this.changedRegion();
      }
    }
  }

  /** Bumped whenever the region changes; with `id`, what a cached selection was computed from. */
  version = 0;
  readonly id = nextRegionId++;

  private changedRegion(): void {
    this.version++;
    this.uploadShape(this.host.slot);
    this.onChange();
  }

  /** The key of the region's shape among the viewer's meshes. */
  get meshKey(): string {
    return `roi:${this.id}`;
  }

  /** A sphere's or box's shape (the shapes a pointer drags), or null (a label volume's region, drawn as its voxels). */
  meshShape(): RegionMeshShape | null {
    if (this.element.src || this.labelVolume) return null;
    const shape = this.region()?.shape;
    return shape && shape.kind !== 'labels' ? shape : null;
  }

  /** Uploads the shape's mesh (in the mode's colour) to a slot, or removes it when there is none. */
  uploadShape(slot: ViewerSlot | null): void {
    const shape = this.meshShape();
    const mesh = shape ? buildRegionMesh(shape, REGION_COLOURS[this.spec.mode]) : this.labelMesh();
    // A label region's cached outline already on this slot (an attribute it does not read changed) is not uploaded again.
    if (mesh === this.drawn && slot === this.drawnOn) return;
    this.drawn = mesh;
    this.drawnOn = slot;
    slot?.setMesh(this.meshKey, mesh);
  }

  /** The mesh on the GPU (null: nothing drawn, e.g. while the label volume loads), and the slot it went to. */
  private drawn: MeshGeometry | null = null;
  private drawnOn: ViewerSlot | null = null;
  /** The label region's voxel outline, kept while the volume, labels, placement and mode stay the same (it walks the whole grid). */
  private labelMeshCache: { key: string; volume: Volume; mesh: MeshGeometry | null } | null = null;

  /** The label volume's voxels holding `labels`, kept for the volume and labels last asked (the check on load and the outline walk the grid once). */
  private maskCache: { volume: Volume; labels: string; mask: LabelMask | null } | null = null;

  private labelMaskOf(volume: Volume, labels: number[] | null): LabelMask | null {
    const key = labels ? labels.join(' ') : '*';
    const cached = this.maskCache;
    if (cached && cached.volume === volume && cached.labels === key) return cached.mask;
    const mask = labelMask(volume, labels ? new Set(labels) : null);
    this.maskCache = { volume, labels: key, mask };
    return mask;
  }

  private labelMesh(): MeshGeometry | null {
    const region = this.region();
    if (!region || region.shape.kind !== 'labels') return null;
    const voxelToWorld = this.labelVoxelToWorld(region.shape.volume);
    const { volume, labels } = region.shape;
    const key = `${this.spec.mode}|${labels ? [...labels].join(' ') : '*'}|${voxelToWorld.join(' ')}`;
    const cached = this.labelMeshCache;
    if (cached && cached.volume === volume && cached.key === key) return cached.mesh;
    const mesh = buildLabelRegionMesh({ volume, labels, voxelToWorld }, REGION_COLOURS[this.spec.mode], this.labelMaskOf(volume, this.spec.labels));
    this.labelMeshCache = { key, volume, mesh };
    return mesh;
  }

  /** `volume-transform` changed: a label region moves with the volume (its selection and its outline). */
  placementChanged(): void {
    if (this.labelVolume) this.changedRegion();
  }

  /** This frame's state of the shape, or null when it is not drawn. */
  meshState(): MeshFrameState | null {
    if (this.element.hidden || !this.drawn) return null;
    return { key: this.meshKey, kind: 'regions', index: -1, opacity: REGION_OPACITY, overlay: null, minScalar: -Infinity };
  }

  /** The region the selection applies, or null while its label volume has not arrived. */
  region(): Region | null {
    const { spec } = this;
    if (this.element.src || this.labelVolume) {
      if (!this.labelVolume) return null;
      return { shape: this.labelShape(this.labelVolume, spec), mode: spec.mode };
    }
    if (spec.shape === 'sphere') return { shape: { kind: 'sphere', center: spec.center, radius: spec.radiusMm }, mode: spec.mode };
    const half = spec.sizeMm.map((s) => s / 2);
    const min = spec.center.map((c, a) => c - half[a]!) as [number, number, number];
    const max = spec.center.map((c, a) => c + half[a]!) as [number, number, number];
    return { shape: { kind: 'box', min, max }, mode: spec.mode };
  }

  /** Stops a running load and removes the shape (the child left the viewer). */
  dispose(): void {
    this.loader.abort();
    this.drawn = null;
    this.drawnOn = null;
    this.labelMeshCache = null;
    this.host.slot?.setMesh(this.meshKey, null);
  }

  /** Reports a problem on this region's element. */
  report(code: ViewerErrorCode, message: string, attribute?: string): void {
    this.host.dispatchEvent(layerError('regions', { code, message }, { target: this.element, attribute }));
  }

  private applyAttributes(values: Record<string, unknown>): void {
    const { spec, problems } = applyRegionAttributes(this.spec, values);
    for (const problem of problems) this.report('bad-attribute', `${problem.message}; the previous value stays.`, problem.attribute);
    // Labels that no voxel of the label volume holds, or only voxels away from the tracts, select nothing: refused, the previous labels stay.
    const problem = this.labelVolume && spec.labels !== this.spec.labels ? this.emptyLabelRegion(this.labelVolume, spec) : null;
    if (problem) {
      this.report('empty-region', `labels: ${problem}; the previous labels stay.`, 'labels');
      this.spec = { ...spec, labels: this.spec.labels };
    } else this.spec = spec;
    this.changedRegion();
  }

  private load(source: LayerSource<Volume>): void {
    if (typeof source === 'string' && source === this.requestedUrl && this.labelVolume) return;
    this.requestedUrl = typeof source === 'string' ? source : '';
    void this.loader.load(source);
  }

  /** A label volume arrived: refused (an error, the previous region stays) when none of its voxels holds the labels, or none near the tracts. */
  private setLabelVolume(volume: Volume, spec: RegionSpec): void {
    const problem = this.emptyLabelRegion(volume, spec);
    if (problem) {
      const message = `This label volume's region is empty: ${problem}; the previous region stays.`;
      this.host.dispatchEvent(layerError('regions', { code: 'empty-region', message }, { url: this.requestedUrl, target: this.element }));
      return;
    }
    this.labelVolume = volume;
    this.changedRegion();
  }

  /**
   * Why a label region would select nothing, or null: no voxel holds the labels, or the box of those that
   * do lies apart from the box of every loaded tract layer it applies to (with none loaded yet, not judged).
   */
  private emptyLabelRegion(volume: Volume, spec: RegionSpec): string | null {
    const mask = this.labelMaskOf(volume, spec.labels);
    if (!mask) return `no voxel holds ${describeLabels(spec.labels)}`;
    const tracts = this.host.tractBoxes(spec.target);
    if (tracts.length === 0) return null;
    const box = worldBoxOfVoxels(mask.lo, mask.hi, this.labelVoxelToWorld(volume));
    const apart = (other: { min: number[]; max: number[] }) => [0, 1, 2].some((a) => box.min[a]! > other.max[a]! || box.max[a]! < other.min[a]!);
    if (!tracts.every(apart)) return null;
    const mm = (p: number[]) => p.map((c) => c.toFixed(1)).join(' ');
    return `its voxels holding ${describeLabels(spec.labels)} (${mm(box.min)} to ${mm(box.max)} mm) lie outside the tracts it applies to`;
  }

  private labelVoxelToWorld(volume: Volume): number[] {
    return composeAffine(this.host.volumeTransform, volume.affine);
  }

  private labelShape(volume: Volume, spec: RegionSpec): RegionShape {
    const voxelToWorld = this.labelVoxelToWorld(volume);
    return { kind: 'labels', volume, labels: spec.labels ? new Set(spec.labels) : null, worldToVoxel: invertRowMajor(voxelToWorld) };
  }
}

/** Every region attribute of a `<bvv-roi>` child, by attribute name. */
function regionAttributes(child: BvvRoi): Record<string, unknown> {
  const values: Record<string, unknown> = {};
  for (const [property, attribute] of Object.entries(REGION_PROPERTIES)) values[attribute] = (child as unknown as Record<string, unknown>)[property];
  return values;
}

/** The world box of voxels lo..hi (inclusive, each spanning its index ± 1/2) placed by `voxelToWorld` (row-major). */
function worldBoxOfVoxels(lo: number[], hi: number[], voxelToWorld: number[]): { min: number[]; max: number[] } {
  const box = mappedBox(lo.map((v) => v - 0.5), hi.map((v) => v + 0.5), fromRowMajor(voxelToWorld));
  return { min: [...box.min], max: [...box.max] };
}

function describeLabels(labels: number[] | null): string {
  return labels ? `label${labels.length > 1 ? 's' : ''} ${labels.join(', ')}` : 'a nonzero value';
}
