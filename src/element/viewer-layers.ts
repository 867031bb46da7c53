import type { mat4 } from 'gl-matrix';
import type { ErrorEventDetail, LayerName } from '../events.js';
import { parseFreeSurferCurv, parseFreeSurferSurface, parseNetworkJson, parsePaperNetwork } from '../loaders/index.js';
import { LoaderError } from '../loaders/errors.js';
import type { Network, Surface, Tractogram, Volume } from '../loaders/types.js';
import { parseTractsOffPage } from '../parse/client.js';
import type { FibreGeometry } from '../tracts/fibre-geometry.js';
import type { ViewerSlot } from '../render/viewer-slot.js';
import type { SceneBounds } from '../scene/camera.js';
import { composeAffine, parseTransform } from '../scene/layer-transforms.js';
import { boundsOfBox, volumeSpace, type VolumeSpace } from '../scene/volume-space.js';
import { intensityStats, type IntensityStats } from '../volume/intensity-window.js';
import { LayerLoader, errorCode, parseEach, type LayerLoaderHost, type LayerSource, type LoadTracker } from './layer-loader.js';
import { MeshLayers, type MeshLayerSettings } from './mesh-layers.js';
import { packTracts } from '../tracts/tract-style.js';

/** Layers that take a `*-transform` attribute. */
export type TransformedLayer = 'volume' | 'tracts' | 'surfaces' | 'network';

/** What the layers need from the element. */
export interface ViewerLayersHost extends LayerLoaderHost {
  /** The GPU slot, when there is one: data is uploaded as it arrives. */
  readonly slot: ViewerSlot | null;
  /** The picture is out of date. */
  requestFrame(): void;
  /** Volume bytes to a Volume (NIfTI/MGH by content, or a mosaic image cut by the element's attributes). */
  parseVolumeBytes(bytes: Uint8Array, owned: boolean): Promise<Volume>;
  /** The `tract-color` and `tract-groups` attributes. */
  readonly tractColor: string;
  readonly tractGroups: string;
}

/**
 * Every layer's data of one viewer, with its loader: what arrives is parsed, derived (window,
 * placement, fibre packing, meshes) and uploaded to the viewer's GPU slot; a failure leaves the
 * previous data in place. The element only hands sources and transforms to it.
 */
export class ViewerLayers {
  volume: Volume | null = null;
  volumeStats: IntensityStats | null = null;
  /** The volume's cube in the world, after `volume-transform`. */
  volumePlacement: VolumeSpace | null = null;
  tracts: Tractogram | null = null;
  fibres: FibreGeometry | null = null;
  readonly meshes = new MeshLayers();
  /** Parsed layer transforms (the last valid value of each attribute). */
  readonly transforms: Record<TransformedLayer, mat4 | null> = { volume: null, tracts: null, surfaces: null, network: null };
  private surfaceMeshCount = 0;
  /** Tracts packed together with parsing (in the parse worker), for the style they were packed with. */
  private readonly prepacked = new WeakMap<Tractogram, { geometry: FibreGeometry; problems: string[]; colour: string; groups: string }>();
  readonly loaders: {
    volume: LayerLoader<Volume>;
    tracts: LayerLoader<Tractogram>;
    surfaces: LayerLoader<Surface[]>;
    overlays: LayerLoader<Float32Array[]>;
    network: LayerLoader<Network>;
  };

  constructor(
    private readonly host: ViewerLayersHost,
    loads: LoadTracker,
  ) {
    this.loaders = {
      volume: new LayerLoader<Volume>(host, loads, {
        layer: 'volume',
        inflatesItself: true,
        isParsed: isVolume,
        parse: ([bytes], urls) => host.parseVolumeBytes(bytes!, this.ownsBytes(urls)),
        apply: (volume) => this.setVolume(volume),
      }),
      tracts: new LayerLoader<Tractogram>(host, loads, {
        layer: 'tracts',
        inflatesItself: true,
        isParsed: isTractogram,
        parse: async ([bytes], urls) => {
          const colour = host.tractColor;
          const groups = host.tractGroups;
          const { tracts, geometry, problems } = await parseTractsOffPage(bytes!, colour, groups, this.ownsBytes(urls));
          this.prepacked.set(tracts, { geometry, problems, colour, groups });
          return tracts;
        },
        apply: (tracts) => this.setTracts(tracts),
      }),
      surfaces: new LayerLoader<Surface[]>(host, loads, {
        layer: 'surfaces',
        isParsed: (v): v is Surface[] => Array.isArray(v) && v.every((s) => typeof s === 'object' && s !== null && 'positions' in s),
        parse: (files, urls) => parseEach(files, urls, parseFreeSurferSurface),
        apply: (surfaces) => this.setSurfaces(surfaces, this.meshes.overlays),
      }),
      overlays: new LayerLoader<Float32Array[]>(host, loads, {
        layer: 'overlays',
        isParsed: (v): v is Float32Array[] => Array.isArray(v) && v.every((o) => o instanceof Float32Array),
        parse: (files, urls) => parseEach(files, urls, parseFreeSurferCurv),
        apply: (overlays) => this.setSurfaces(this.meshes.surfaces, overlays),
      }),
      network: new LayerLoader<Network>(host, loads, {
        layer: 'network',
        isParsed: (v): v is Network => typeof v === 'object' && v !== null && 'nodes' in v && 'edges' in v,
        parse: (files) => {
          const text = (bytes: Uint8Array) => new TextDecoder().decode(bytes);
          return files.length === 2 ? parsePaperNetwork(text(files[0]!), text(files[1]!)) : parseNetworkJson(files[0]!);
        },
        apply: (network) => this.setNetwork(network),
      }),
    };
  }

  /** Starts loading a layer from a source (URLs or data), or with null removes its data. */
  load<K extends keyof ViewerLayers['loaders']>(layer: K, source: LayerSource<unknown> | null): void {
    if (source !== null) {
      void (this.loaders[layer] as LayerLoader<unknown>).load(source);
      return;
    }
    this.loaders[layer].abort();
    if (layer === 'volume') this.setVolume(null);
    else if (layer === 'tracts') this.setTracts(null);
    else if (layer === 'network') this.setNetwork(null);
    else if (layer === 'surfaces') this.setSurfaces([], this.meshes.overlays);
    else this.setSurfaces(this.meshes.surfaces, []);
  }

  setVolume(volume: Volume | null): void {
    // The loaders read RGB24 colour volumes; the raymarcher draws one value per voxel. Until it
    // draws colour, such a volume is refused here (an 'error' event; the previous volume stays).
    if (volume && (volume.components ?? 1) !== 1) {
      throw new LoaderError(
        'unsupported',
        `This ${volume.datatype} volume has ${volume.components} values per voxel (a colour volume); the viewer shows only single-value volumes so far.`,
      );
    }
    const stats = volume ? intensityStats(volume) : null;
    // Upload first: if the GPU refuses it, the previous volume stays on screen.
    this.host.slot?.setVolume(volume);
    this.volume = volume;
    this.volumeStats = stats;
    this.placeVolume();
    this.host.requestFrame();
  }

  setTracts(tracts: Tractogram | null): void {
    let geometry: FibreGeometry | null = null;
    if (tracts) {
      const colour = this.host.tractColor;
      const groups = this.host.tractGroups;
      const packed = this.prepacked.get(tracts);
      this.prepacked.delete(tracts);
      const packing = packed && packed.colour === colour && packed.groups === groups ? packed : packTracts(tracts, colour, groups);
      geometry = packing.geometry;
      for (const message of packing.problems) {
        const detail: ErrorEventDetail = { layer: 'tracts', url: '', code: 'unsupported', message };
        this.host.dispatchEvent(new CustomEvent('error', { detail }));
      }
    }
    this.host.slot?.setFibres(geometry, () => this.repackFibres());
    this.tracts = tracts;
    // The packed arrays live on the GPU; the CPU keeps the tracts and only the summary (box, lengths),
    // and packs again when a new context or renderer needs them (155 MB less for 7M points).
    this.fibres = geometry ? withoutPackedArrays(geometry) : null;
    this.host.requestFrame();
  }

  /** The tracts on show packed again with the current style (no events: they fired when first packed). */
  private repackFibres(): FibreGeometry | null {
    const tracts = this.tracts;
    if (!tracts) return null;
    return packTracts(tracts, this.host.tractColor, this.host.tractGroups).geometry;
  }

  setSurfaces(surfaces: Surface[], overlays: Float32Array[]): void {
    const meshes = this.meshes;
    const previous = { surfaces: meshes.surfaces, overlays: meshes.overlays };
    meshes.surfaces = surfaces;
    meshes.overlays = overlays;
    try {
      for (const [key, geometry] of meshes.surfaceMeshes(this.surfaceMeshCount)) this.host.slot?.setMesh(key, geometry);
      this.surfaceMeshCount = surfaces.length;
    } catch (error) {
      // An overlay that does not fit its surface: keep what was there.
      meshes.surfaces = previous.surfaces;
      meshes.overlays = previous.overlays;
      throw error;
    }
    this.host.requestFrame();
  }

  setNetwork(network: Network | null): void {
    this.meshes.network = network;
    this.host.slot?.setMesh(MeshLayers.networkKey, this.meshes.networkMesh());
    this.host.requestFrame();
  }

  /**
   * Bytes this element fetched itself are its own and may be handed to the parse worker outright;
   * bytes from the page (data properties) or from its `fetchBytes` hook (which may keep them) are not.
   */
  private ownsBytes(urls: string[]): boolean {
    return urls[0] !== '' && !this.host.fetchBytes;
  }

  /** `tract-color` or `tract-groups` changed: the tracts on show are packed again. */
  restyleTracts(): void {
    if (this.tracts) this.setTracts(this.tracts);
  }

  /**
   * Parses a `*-transform` attribute; a malformed or singular one fires `error` (code
   * `bad-attribute`) and keeps the last good one.
   */
  setTransform(layer: TransformedLayer, text: string): void {
    try {
      this.transforms[layer] = parseTransform(text);
    } catch (error) {
      const detail: ErrorEventDetail = {
        layer: layer as LayerName,
        url: '',
        code: 'bad-attribute',
        attribute: `${layer}-transform`,
        message: `${layer}-transform: ${(error as Error).message}; the previous transform stays.`,
      };
      this.host.dispatchEvent(new CustomEvent('error', { detail }));
    }
    if (layer === 'volume') this.placeVolume();
    this.host.requestFrame();
  }

  /**
   * Puts every layer's data on a new GPU slot (a new renderer, or after the element came back). A
   * layer the new slot cannot hold (a volume larger than a lowered `max-mosaic-size`) fires `error`
   * on its layer and is left off the GPU; the data stays, and the rest of the scene is drawn.
   */
  uploadAll(slot: ViewerSlot): void {
    this.uploadOrReport('volume', () => slot.setVolume(this.volume));
    this.uploadOrReport('tracts', () => slot.setFibres(this.repackFibres(), () => this.repackFibres()));
    this.uploadOrReport('surfaces', () => {
      for (const [key, geometry] of this.meshes.surfaceMeshes(0)) slot.setMesh(key, geometry);
    });
    this.uploadOrReport('network', () => slot.setMesh(MeshLayers.networkKey, this.meshes.networkMesh()));
  }

  private uploadOrReport(layer: LayerName, upload: () => void): void {
    try {
      upload();
    } catch (error) {
      const detail: ErrorEventDetail = { layer, url: '', code: errorCode(error), message: error instanceof Error ? error.message : String(error) };
      this.host.dispatchEvent(new CustomEvent('error', { detail }));
    }
  }

  /** What the camera frames: the volume, else the tracts, else the surfaces and network, else `empty`. */
  bounds(meshSettings: MeshLayerSettings, empty: SceneBounds): SceneBounds {
    if (this.volumePlacement) return this.volumePlacement.bounds;
    const fibres = this.fibres;
    if (fibres && fibres.tractCount > 0) return boundsOfBox(fibres.boxMin, fibres.boxMin.map((m, a) => m + fibres.boxSize[a]!));
    return this.meshes.bounds(meshSettings) ?? empty;
  }

  private placeVolume(): void {
    const volume = this.volume;
    this.volumePlacement = volume ? volumeSpace(volume.dims, composeAffine(this.transforms.volume, volume.affine)) : null;
  }
}

function isVolume(value: unknown): value is Volume {
  return typeof value === 'object' && value !== null && 'dims' in value && 'data' in value && 'affine' in value;
}

function isTractogram(value: unknown): value is Tractogram {
  return typeof value === 'object' && value !== null && 'points' in value && 'offsets' in value;
}

/** The summary of packed tracts (box, counts, lengths) without the arrays that went to the GPU. */
function withoutPackedArrays(geometry: FibreGeometry): FibreGeometry {
  const none = new Uint32Array(0);
  return { ...geometry, vertices: new Uint8Array(0), lineIndices: none, simplifiedLines: none, draftLines: none };
}
