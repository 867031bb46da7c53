import { css, html, nothing, type TemplateResult } from 'lit';
import type { ErrorEventDetail, LayerName, ProgressEventDetail } from '../events.js';

/** What a person sees of one layer's load. */
export interface LayerStatus {
  layer: ErrorEventDetail['layer'];
  /** The layer child's label (or file name), for layers that are children. */
  name?: string;
  state: 'loading' | 'error';
  loaded: number;
  total: number;
  /** 'chunks' when `loaded` and `total` count an OME-Zarr image's chunks, else bytes. */
  unit?: ProgressEventDetail['unit'];
  code?: string;
  message?: string;
}

/** Readable names of the layers. */
const LAYER_LABELS: Record<LayerStatus['layer'], string> = {
  volume: 'Volume',
  tracts: 'Tracts',
  surfaces: 'Surfaces',
  overlays: 'Overlays',
  network: 'Network',
  regions: 'Regions',
  renderer: 'Renderer',
  view: 'View',
};

/**
 * Keeps each layer's load status from the element's own events: progress while it loads, the error
 * when it fails (until that layer loads again or the error is dismissed).
 */
export class LoadStatus {
  /** By layer, and for layer children by child: several `<bvv-tracts>` each show their own. */
  readonly layers = new Map<unknown, LayerStatus>();

  progress({ layer, loaded, total, unit, target }: ProgressEventDetail): void {
    this.layers.set(target ?? layer, { layer, state: 'loading', loaded, total, ...(unit ? { unit } : {}), ...nameOf(target) });
  }

  loaded({ layer, target }: { layer: LayerName; target?: Element }): void {
    this.layers.delete(target ?? layer);
  }

  failed({ layer, code, message, target }: ErrorEventDetail): void {
    this.layers.set(target ?? layer, { layer, state: 'error', loaded: 0, total: 0, code, message, ...nameOf(target) });
  }

  /** The layer's load was cancelled: its progress bar goes (an error shown for it stays). */
  cancelled({ layer, target }: { layer: LayerName; target?: Element }): void {
    if (this.layers.get(target ?? layer)?.state === 'loading') this.layers.delete(target ?? layer);
  }

  dismiss(key: unknown): void {
    this.layers.delete(key);
  }
}

/** A layer child's name for the display: its label, else its src's file name. */
function nameOf(target: Element | undefined): { name?: string } {
  if (!target) return {};
  const label = target.getAttribute('label')?.trim();
  const src = target.getAttribute('src') ?? '';
  const name = label || src.split(/[/?#]/).filter(Boolean).pop() || target.id;
  return name ? { name } : {};
}

/** "3.1 of 8.4 MB", or for an OME-Zarr image "12 of 60 chunks". */
function progressText(item: LayerStatus): string {
  if (item.unit === 'chunks') return `${item.loaded}${item.total ? ` of ${item.total}` : ''} chunks`;
  return `${megabytes(item.loaded)}${item.total ? ` of ${megabytes(item.total)}` : ''} MB`;
}

/** Megabytes with one decimal, for the progress text. */
function megabytes(bytes: number): string {
  return (bytes / 1e6).toFixed(1);
}

/**
 * Progress bars while layers load and the messages of failed loads. Text only: an error message
 * can quote a file's header, so it is never inserted as markup. No inline styles (a strict
 * Content-Security-Policy blocks them): the bar is a native <progress>.
 */
export function statusOverlay(
  status: LoadStatus,
  options: { showProgress: boolean; showErrors: boolean; onDismiss: (key: unknown) => void },
): TemplateResult | typeof nothing {
  const items = [...status.layers.entries()].filter(([, s]) => (s.state === 'loading' ? options.showProgress : options.showErrors));
  if (items.length === 0) return nothing;
  return html`<div class="status">
    ${items.map(([key, item]) => {
      const label = item.name ? `${LAYER_LABELS[item.layer]} (${item.name})` : LAYER_LABELS[item.layer];
      return item.state === 'loading'
        ? html`<div class="progress" part="progress">
            <span class="label">${label}: ${progressText(item)}</span>
            <progress part="progress-bar" aria-label="${label} loading" max=${item.total || nothing}
              .value=${item.total ? Math.min(item.loaded, item.total) : 0}></progress>
          </div>`
        : html`<div class="error" part="error" role="alert">
            <span class="label">${item.code === 'bad-attribute' ? `${label}: ${item.message}` : `${label} could not be loaded (${item.code}): ${item.message}`}</span>
            <button type="button" part="error-dismiss" aria-label="Dismiss" @click=${() => options.onDismiss(key)}>×</button>
          </div>`;
    })}
  </div>`;
}

export const statusStyles = css`
  .status {
    position: absolute;
    left: 0.5em;
    right: 0.5em;
    bottom: 0.5em;
    display: flex;
    flex-direction: column;
    gap: 0.3em;
    pointer-events: none;
    font: var(--bvv-status-font, 12px system-ui, sans-serif);
  }
  .progress,
  .error {
    pointer-events: auto;
    padding: 0.3em 0.6em;
    border-radius: 4px;
  }
  .progress {
    color: var(--bvv-progress-color, #fff);
    background: var(--bvv-progress-background, rgba(0, 0, 0, 0.6));
  }
  progress {
    display: block;
    width: 100%;
    height: 4px;
    margin-top: 0.25em;
    accent-color: var(--bvv-accent-color, #4c9ffe);
  }
  .error {
    display: flex;
    gap: 0.5em;
    align-items: flex-start;
    color: var(--bvv-error-color, #fff);
    background: var(--bvv-error-background, rgba(150, 20, 20, 0.85));
  }
  .error .label {
    flex: 1;
    overflow-wrap: anywhere;
  }
  .error button {
    font: inherit;
    color: inherit;
    background: none;
    border: 0;
    cursor: pointer;
    padding: 0 0.2em;
  }
`;
