// The one place that maps the widget's layer lists onto the element. Python sends, per layer kind, a
// list of sources, each a URL or the bytes of a file. Tracts: one root tract layer per source (the
// element's `tracts` URLs or its `tractogram` array), all styled by the `tract_*` traits. Surfaces
// and overlays are lists on the element already; the volume takes one source.
import type { BrainVolumeViewer } from '../../src/brain-volume-viewer.js';
import type { ErrorEventDetail, LayerName, ViewerErrorCode } from '../../src/events.js';
import {
  LoaderError,
  parseFreeSurferCurv,
  parseFreeSurferSurface,
  parseNetworkJson,
  parsePaperNetwork,
} from '../../src/loaders/index.js';

export const LAYER_KINDS = ['volume', 'tracts', 'surfaces', 'overlays', 'network'] as const;
export type LayerKind = (typeof LAYER_KINDS)[number];

/** One source as it arrives in the widget state (ipywidgets restores `bytes` as a DataView). */
export interface LayerSpec {
  url?: string;
  bytes?: DataView | ArrayBuffer | ArrayBufferView;
  name?: string;
  serial?: number;
}

/** The URL attribute of each kind. */
const URL_PROPERTY = { volume: 'src', tracts: 'tracts', surfaces: 'surfaces', overlays: 'overlays', network: 'network' } as const;

/** Thrown by fetchSpec: the element's HTTP / network codes. */
class SourceError extends Error {
  constructor(
    readonly code: ViewerErrorCode,
    readonly url: string,
    message: string,
  ) {
    super(message);
  }
}

function bytesOf(data: NonNullable<LayerSpec['bytes']>): Uint8Array {
  if (data instanceof ArrayBuffer) return new Uint8Array(data);
  return new Uint8Array(data.buffer, data.byteOffset, data.byteLength);
}

function isUrl(spec: LayerSpec): spec is LayerSpec & { url: string } {
  return typeof spec.url === 'string';
}

/** The bytes of a source: its own, or fetched (with the element's credentials mode) when it is a URL. */
async function fetchSpec(element: BrainVolumeViewer, spec: LayerSpec): Promise<Uint8Array> {
  if (!isUrl(spec)) return bytesOf(spec.bytes ?? new Uint8Array(0));
  const credentials: RequestCredentials = element.crossorigin === 'use-credentials' ? 'include' : 'same-origin';
  let response: Response;
  try {
    response = await fetch(spec.url, { ...element.requestInit, credentials });
  } catch (error) {
    throw new SourceError('network', spec.url, `Could not fetch ${spec.url}: ${String(error)}`);
  }
  if (!response.ok) throw new SourceError(`http-${response.status}`, spec.url, `${spec.url}: HTTP ${response.status} ${response.statusText}`);
  return new Uint8Array(await response.arrayBuffer());
}

/** Parses every source of a kind (fetching URLs); a failure says which source. */
async function parseAll<T>(element: BrainVolumeViewer, specs: LayerSpec[], parse: (bytes: Uint8Array) => T): Promise<T[]> {
  return Promise.all(
    specs.map(async (spec) => {
      const bytes = await fetchSpec(element, spec);
      try {
        return parse(bytes);
      } catch (error) {
        if (error instanceof LoaderError) throw new SourceError(error.code, spec.url ?? '', `${spec.name || 'bytes'}: ${error.message}`);
        throw error;
      }
    }),
  );
}

/** Applies at once, or parses first and resolves to what applies the result. */
type Step = () => void | Promise<() => void>;

/** What to do to the element for one kind's list of sources. */
function plan(element: BrainVolumeViewer, kind: LayerKind, specs: LayerSpec[]): Step {
  const urlProperty = URL_PROPERTY[kind];
  const allUrls = specs.length > 0 && specs.every(isUrl);
  const clearUrl = () => {
    if (element[urlProperty]) element[urlProperty] = '';
  };
  if (allUrls && (specs.length === 1 || kind !== 'volume')) {
    // The element fetches, with progress bars and its own error events. Several-file attributes are space separated.
    const value = specs.map((s) => s.url).join(' ');
    return () => {
      element[urlProperty] = value;
    };
  }
  switch (kind) {
    case 'volume':
      return () => {
        clearUrl();
        element.volume = specs[0] ? bytesOf(specs[0].bytes ?? new Uint8Array(0)) : null;
      };
    case 'tracts':
      // One root layer per source; the element fetches the URLs among them itself.
      return () => {
        clearUrl();
        element.tractogram = specs.length === 0 ? null : specs.map((s) => (isUrl(s) ? s.url : bytesOf(s.bytes ?? new Uint8Array(0))));
      };
    case 'surfaces':
      return async () => {
        const surfaces = await parseAll(element, specs, parseFreeSurferSurface);
        return () => {
          clearUrl();
          element.surfaceData = surfaces;
        };
      };
    case 'overlays':
      return async () => {
        const overlays = await parseAll(element, specs, parseFreeSurferCurv);
        return () => {
          clearUrl();
          element.overlayData = overlays;
        };
      };
    case 'network':
      return async () => {
        const [first, second] = await parseAll(element, specs, (bytes) => bytes);
        const network = !first ? null : second ? parsePaperNetwork(first, second) : parseNetworkJson(first);
        return () => {
          clearUrl();
          element.networkData = network;
        };
      };
  }
}

/** Applies one kind's sources to an element; steps that parse first apply only if no newer list came meanwhile. */
export class LayerApplier {
  private readonly generation = new Map<LayerKind, number>();
  private readonly running = new Set<Promise<void>>();

  constructor(private readonly element: BrainVolumeViewer) {}

  /** Resolves once every apply started so far has finished (a snapshot waits for it). */
  async idle(): Promise<void> {
    while (this.running.size > 0) await Promise.all(this.running);
  }

  apply(kind: LayerKind, specs: LayerSpec[]): Promise<void> {
    const run = this.run(kind, specs);
    this.running.add(run);
    void run.finally(() => this.running.delete(run));
    return run;
  }

  private async run(kind: LayerKind, specs: LayerSpec[]): Promise<void> {
    const generation = (this.generation.get(kind) ?? 0) + 1;
    this.generation.set(kind, generation);
    try {
      const result = await plan(this.element, kind, specs)();
      if (typeof result === 'function' && this.generation.get(kind) === generation) result();
    } catch (error) {
      if (this.generation.get(kind) !== generation) return;
      this.fail(kind, error);
    }
  }

  /** A source the widget parsed itself failed: the element's own `error` event (its message shows in the element). */
  private fail(kind: LayerKind, error: unknown): void {
    const detail: ErrorEventDetail = {
      layer: kind as LayerName,
      url: error instanceof SourceError ? error.url : '',
      code: error instanceof SourceError ? error.code : error instanceof LoaderError ? (error.code as ViewerErrorCode) : 'internal',
      message: error instanceof Error ? error.message : String(error),
    };
    this.element.dispatchEvent(new CustomEvent('error', { detail }));
  }
}
