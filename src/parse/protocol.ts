import type { LoaderErrorCode } from '../loaders/errors.js';
import type { Tractogram, Volume } from '../loaders/types.js';
import type { FibreGeometry } from '../tracts/fibre-geometry.js';
import type { Placement, RegionMode, RegionShape } from '../tracts/selection.js';
import type { TractPacking } from '../tracts/tract-layer-style.js';
import type { StyleIssue } from '../tracts/tract-style.js';

/** How a mosaic image given as `src` is cut into slices (`mosaic-slices`, `mosaic-columns`). */
export interface MosaicCut {
  slices: number;
  columns: number;
}

/** What the page asks the parse worker (src/parse/parse-worker.ts): the bytes of a file, gzip or not. */
export type ParseRequest =
  | { id: number; kind: 'volume'; bytes: Uint8Array; cut: MosaicCut }
  | { id: number; kind: 'tracts'; bytes: Uint8Array; packing: TractPacking }
  | SelectRequest
  | StreamRequest;

/**
 * The regions' selection of a tract layer's streamlines (src/tracts/selection.ts), evaluated in the
 * worker. The worker keeps each layer's streamlines (`set`, placed in the world) and each label volume
 * (by number) between requests: `tracts` and `volumes` come only when the worker does not hold them
 * (yet, or any more as they are now); `select-drop` lets go of sets and volumes the page no longer has.
 */
export type SelectRequest =
  | {
      id: number;
      kind: 'select';
      set: number;
      tracts?: { points: Float32Array; offsets: Uint32Array; placement: Placement };
      volumes?: { id: number; volume: Volume }[];
      regions: WireRegion[];
    }
  | { id: number; kind: 'select-drop'; sets: number[]; volumes: number[] };

/** A region as sent to the worker: a label volume by its number. */
export interface WireRegion {
  mode: RegionMode;
  shape: Exclude<RegionShape, { kind: 'labels' }> | { kind: 'labels'; volume: number; labels: number[] | null; worldToVoxel: readonly number[] };
}

/**
 * A tractogram sent as it downloads: `tracts-stream` opens stream `id`, `chunk`s follow in order,
 * then `end` (the worker answers with the whole file) or `cancel` (the worker stops, answers nothing).
 * After each `partial` reply the worker parses no further until `shown` (the page drew it, or will
 * not wait for that) or PICTURE_HOLD_MAX_MS.
 */
export type StreamRequest =
  | { id: number; kind: 'tracts-stream'; packing: TractPacking }
  | { id: number; kind: 'chunk'; bytes: Uint8Array; expectedBytes: number }
  | { id: number; kind: 'shown' }
  | { id: number; kind: 'end' }
  | { id: number; kind: 'cancel' };

/** Tracts parsed and packed for the GPU in one go, with what the packing could not honour. */
export interface PackedTracts {
  tracts: Tractogram;
  geometry: FibreGeometry;
  problems: StyleIssue[];
}

/**
 * What the worker answers: `{ready: true}` once after it started, then one reply per request (per
 * stream: any number of `partial` and `streamlines` replies before the last one).
 */
export type ParseReply =
  | { ready: true }
  | { id: number; partial: PackedTracts }
  | { id: number; streamlines: number }
  | { id: number; ok: true; volume: Volume }
  /** Packed tracts in two replies, so that the page can upload the packed arrays and let them go before the tractogram comes. */
  | { id: number; geometry: FibreGeometry }
  | { id: number; ok: true; afterGeometry: Omit<PackedTracts, 'geometry'> }
  | { id: number; ok: true; selection: Uint8Array }
  | { id: number; ok: false; code: LoaderErrorCode | 'internal'; message: string; inflatedBytes?: number };

/** The ArrayBuffers under typed arrays, once each (a transfer list must not repeat one). */
export function buffersOf(...views: (ArrayBufferView | null | undefined)[]): ArrayBuffer[] {
  const buffers = new Set<ArrayBuffer>();
  for (const view of views) if (view && view.buffer instanceof ArrayBuffer) buffers.add(view.buffer);
  return [...buffers];
}

/** The buffers a packed tractogram's arrays hold, to transfer them. */
export function packedBuffers({ tracts, geometry }: PackedTracts): ArrayBuffer[] {
  return [...new Set([...buffersOf(tracts.points, tracts.offsets), ...geometryBuffers(geometry)])];
}

/** The buffers of packed tracts' arrays, to transfer them. */
export function geometryBuffers(geometry: FibreGeometry): ArrayBuffer[] {
  return buffersOf(
    geometry.vertices,
    geometry.lineIndices,
    geometry.simplifiedLines,
    geometry.simplifiedVertices,
    geometry.simplifiedVertexStarts,
    geometry.simplifiedScalars,
    geometry.scalars,
    geometry.tractHashes,
    geometry.lineStarts,
    geometry.simplifiedStarts,
    geometry.vertexStarts,
    geometry.lengthsMm,
    geometry.sourceStreamline,
  );
}
