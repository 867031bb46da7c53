import { vec4, type mat4 } from 'gl-matrix';
import type { Network, Surface } from '../loaders/types.js';
import type { MeshFrameState } from '../render/frame-state.js';
import { buildNetworkMesh, buildSurfaceMesh, type MeshGeometry } from '../render/mesh-geometry.js';
import type { ColormapName } from '../colour/colormaps.js';
import { surfaceTransform } from '../scene/layer-transforms.js';
import { boundsOfBox } from '../scene/volume-space.js';
import type { SceneBounds } from '../scene/camera.js';

/** Share of overlay values inside the default colour range (the rest saturate). */
const OVERLAY_RANGE_QUANTILE = 0.98;
/** Label text: CSS px font and offset from the node's centre. */
const LABEL_FONT = '11px system-ui, sans-serif';
const LABEL_OFFSET_PX = 6;

/** The settings of the mesh layers that frames read from attributes. */
export interface MeshLayerSettings {
  surfaceOpacity: number;
  overlayRange: [number, number] | null;
  overlayThreshold: number;
  overlayColormap: ColormapName;
  surfacesTransform: mat4 | null;
  networkTransform: mat4 | null;
  networkMinWeight: number;
}

/** Mesh keys in the viewer slot. */
const surfaceKey = (i: number) => `surface:${i}`;
const NETWORK_KEY = 'network';

/**
 * The surfaces (with their overlays) and the network of one viewer: builds their meshes when data
 * arrives, and turns the attributes into the per-frame mesh states.
 */
export class MeshLayers {
  surfaces: Surface[] = [];
  overlays: Float32Array[] = [];
  network: Network | null = null;
  /** Default overlay range: the 98th percentile of |value|, reversed so positive (sulcal) values are dark. */
  private overlayDefault: [number, number] = [1, -1];

  /** Mesh geometries to upload for the current data, by key (null = remove). */
  surfaceMeshes(previousCount: number): Map<string, MeshGeometry | null> {
    const meshes = new Map<string, MeshGeometry | null>();
    this.surfaces.forEach((surface, i) => meshes.set(surfaceKey(i), buildSurfaceMesh(surface, this.overlays[i] ?? null)));
    for (let i = this.surfaces.length; i < previousCount; i++) meshes.set(surfaceKey(i), null);
    this.overlayDefault = defaultOverlayRange(this.overlays);
    return meshes;
  }

  networkMesh(): MeshGeometry | null {
    return this.network ? buildNetworkMesh(this.network) : null;
  }

  static readonly networkKey = NETWORK_KEY;

  /** This frame's mesh states. */
  frameStates(settings: MeshLayerSettings): MeshFrameState[] {
    const states: MeshFrameState[] = [];
    const range = settings.overlayRange ?? this.overlayDefault;
    this.surfaces.forEach((surface, i) => {
      const transform = surfaceTransform(settings.surfacesTransform, surface.header.volumeInfo);
      states.push({
        key: surfaceKey(i),
        kind: 'surfaces',
        index: i,
        opacity: Math.min(1, Math.max(0, settings.surfaceOpacity)),
        ...(transform ? { transform } : {}),
        overlay: this.overlays[i]
          ? { min: range[0], max: range[1], threshold: Math.max(0, settings.overlayThreshold), colormap: settings.overlayColormap }
          : null,
        minScalar: -Infinity,
      });
    });
    if (this.network) {
      states.push({
        key: NETWORK_KEY,
        kind: 'network',
        index: 0,
        opacity: 1,
        ...(settings.networkTransform ? { transform: settings.networkTransform } : {}),
        overlay: null,
        minScalar: settings.networkMinWeight,
      });
    }
    return states;
  }

  /** The surfaces' and network's box in world mm, for framing the camera when there is no volume or tracts. */
  bounds(settings: MeshLayerSettings): SceneBounds | null {
    const min = [Infinity, Infinity, Infinity];
    const max = [-Infinity, -Infinity, -Infinity];
    const add = (x: number, y: number, z: number, transform: mat4 | null | undefined) => {
      const p = transform ? vec4.transformMat4(vec4.create(), [x, y, z, 1], transform) : [x, y, z];
      for (let a = 0; a < 3; a++) {
        min[a] = Math.min(min[a]!, p[a]!);
        max[a] = Math.max(max[a]!, p[a]!);
      }
    };
    for (const surface of this.surfaces) {
      const transform = surfaceTransform(settings.surfacesTransform, surface.header.volumeInfo);
      const p = surface.positions;
      for (let i = 0; i < p.length; i += 3) add(p[i]!, p[i + 1]!, p[i + 2]!, transform);
    }
    for (const node of this.network?.nodes ?? []) add(...node.position, settings.networkTransform);
    return min[0]! <= max[0]! ? boundsOfBox(min, max) : null;
  }

  /**
   * Draws the node names as text (never as markup) next to their projected centres, on the
   * viewer's own 2D canvas after the frame was copied there.
   */
  drawLabels(output: CanvasRenderingContext2D, worldToClip: mat4, transform: mat4 | null, pixelRatio: number): void {
    const network = this.network;
    if (!network) return;
    const { width, height } = output.canvas;
    output.save();
    output.font = LABEL_FONT.replace(/^(\d+)px/, (_m, px: string) => `${Number(px) * pixelRatio}px`);
    output.textBaseline = 'middle';
    output.fillStyle = '#fff';
    output.strokeStyle = 'rgba(0, 0, 0, 0.8)';
    output.lineWidth = 3 * pixelRatio;
    const point = vec4.create();
    for (const node of network.nodes) {
      vec4.set(point, node.position[0], node.position[1], node.position[2], 1);
      if (transform) vec4.transformMat4(point, point, transform);
      vec4.transformMat4(point, point, worldToClip);
      if (point[3]! <= 0) continue;
      const x = ((point[0]! / point[3]! + 1) / 2) * width + LABEL_OFFSET_PX * pixelRatio;
      const y = ((1 - point[1]! / point[3]!) / 2) * height;
      output.strokeText(node.name, x, y);
      output.fillText(node.name, x, y);
    }
    output.restore();
  }
}

/** ±(98th percentile of |value|) over every overlay, positive end first (dark). */
function defaultOverlayRange(overlays: Float32Array[]): [number, number] {
  const magnitudes: number[] = [];
  for (const overlay of overlays) for (const v of overlay) if (Number.isFinite(v)) magnitudes.push(Math.abs(v));
  if (magnitudes.length === 0) return [1, -1];
  magnitudes.sort((a, b) => a - b);
  const m = magnitudes[Math.min(magnitudes.length - 1, Math.floor(magnitudes.length * OVERLAY_RANGE_QUANTILE))]! || 1;
  return [m, -m];
}
