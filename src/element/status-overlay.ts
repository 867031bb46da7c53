import { css, html, nothing, type TemplateResult } from 'lit';
import type { ErrorEventDetail, LayerName, ProgressEventDetail } from '../events.js';

/** What a person sees of one layer's load. */
export interface LayerStatus {
  layer: LayerName | 'renderer';
  state: 'loading' | 'error';
  loaded: number;
  total: number;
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
  renderer: 'Renderer',
};

/**
 * Keeps each layer's load status from the element's own events: progress while it loads, the error
 * when it fails (until that layer loads again or the error is dismissed).
 */
export class LoadStatus {
  readonly layers = new Map<LayerStatus['layer'], LayerStatus>();

  progress({ layer, loaded, total }: ProgressEventDetail): void {
    this.layers.set(layer, { layer, state: 'loading', loaded, total });
  }

  loaded(layer: LayerName): void {
    this.layers.delete(layer);
  }

  failed({ layer, code, message }: ErrorEventDetail): void {
    this.layers.set(layer, { layer, state: 'error', loaded: 0, total: 0, code, message });
  }

  /** The layer's load was cancelled: its progress bar goes (an error shown for it stays). */
  cancelled(layer: LayerName): void {
    if (this.layers.get(layer)?.state === 'loading') this.layers.delete(layer);
  }

  dismiss(layer: LayerStatus['layer']): void {
    this.layers.delete(layer);
  }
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
  options: { showProgress: boolean; showErrors: boolean; onDismiss: (layer: LayerStatus['layer']) => void },
): TemplateResult | typeof nothing {
  const items = [...status.layers.values()].filter((s) => (s.state === 'loading' ? options.showProgress : options.showErrors));
  if (items.length === 0) return nothing;
  return html`<div class="status">
    ${items.map((item) =>
      item.state === 'loading'
        ? html`<div class="progress" part="progress">
            <span class="label">${LAYER_LABELS[item.layer]}: ${megabytes(item.loaded)}${item.total ? ` of ${megabytes(item.total)}` : ''} MB</span>
            <progress part="progress-bar" aria-label="${LAYER_LABELS[item.layer]} loading" max=${item.total || nothing}
              .value=${item.total ? Math.min(item.loaded, item.total) : 0}></progress>
          </div>`
        : html`<div class="error" part="error" role="alert">
            <span class="label">${LAYER_LABELS[item.layer]} could not be loaded (${item.code}): ${item.message}</span>
            <button type="button" part="error-dismiss" aria-label="Dismiss" @click=${() => options.onDismiss(item.layer)}>×</button>
          </div>`,
    )}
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
