import { css, html, nothing, type TemplateResult } from 'lit';
import { COLORMAP_TEXELS, colormapTexels, colormapRow, type ColormapName } from '../colour/colormaps.js';

/** One colour bar: the map, the range drawn and the name of the values. */
export interface ColourBar {
  /** Which layer it belongs to (its label), may be empty. */
  label: string;
  name: string;
  colormap: ColormapName;
  range: [number, number];
}

/** Canvas size of a bar's gradient, CSS px. */
const BAR_WIDTH_PX = 120;
const BAR_HEIGHT_PX = 8;

/** A number for a bar's end: 3 significant digits. */
function formatValue(value: number): string {
  return Number.isInteger(value) ? String(value) : Number(value.toPrecision(3)).toString();
}

/**
 * The colour bars of the layers coloured by a scalar (`hide-colorbar` hides them): text for the name
 * and the range, the gradient drawn into a canvas by paintColourBars (no inline styles, so a strict
 * Content-Security-Policy holds).
 */
export function colourBars(bars: ColourBar[]): TemplateResult | typeof nothing {
  if (bars.length === 0) return nothing;
  return html`<div class="colorbars" part="colorbars">
    ${bars.map(
      (bar) => html`<div class="colorbar" part="colorbar" role="img" aria-label="${bar.label ? `${bar.label}: ` : ''}${bar.name} from ${formatValue(bar.range[0])} to ${formatValue(bar.range[1])}">
        <span class="name">${bar.label ? `${bar.label}: ` : ''}${bar.name}</span>
        <canvas width=${BAR_WIDTH_PX} height=${BAR_HEIGHT_PX} data-colormap=${bar.colormap}></canvas>
        <span class="ends"><span>${formatValue(bar.range[0])}</span><span>${formatValue(bar.range[1])}</span></span>
      </div>`,
    )}
  </div>`;
}

let texels: Uint8Array | null = null;

/** Draws each colour bar canvas in `root` with its map (once its colour map is known from data-colormap). */
export function paintColourBars(root: ParentNode): void {
  texels ??= colormapTexels();
  for (const canvas of root.querySelectorAll<HTMLCanvasElement>('.colorbar canvas')) {
    const name = canvas.dataset.colormap as ColormapName;
    if (canvas.dataset.painted === name) continue;
    const context = canvas.getContext('2d');
    if (!context) continue;
    const image = context.createImageData(canvas.width, canvas.height);
    const row = colormapRow(name);
    for (let x = 0; x < canvas.width; x++) {
      const k = Math.round((x / Math.max(1, canvas.width - 1)) * (COLORMAP_TEXELS - 1));
      const at = (row * COLORMAP_TEXELS + k) * 4;
      for (let y = 0; y < canvas.height; y++) image.data.set(texels.subarray(at, at + 4), (y * canvas.width + x) * 4);
    }
    context.putImageData(image, 0, 0);
    canvas.dataset.painted = name;
  }
}

export const colourBarStyles = css`
  .colorbars {
    position: absolute;
    left: 0.5em;
    top: 0.5em;
    display: flex;
    flex-direction: column;
    gap: 0.3em;
    pointer-events: none;
    font: var(--bvv-colorbar-font, 11px system-ui, sans-serif);
    color: var(--bvv-colorbar-color, #eee);
  }
  .colorbar {
    display: flex;
    flex-direction: column;
    padding: 0.25em 0.4em;
    border-radius: 4px;
    background: var(--bvv-colorbar-background, rgba(0, 0, 0, 0.55));
  }
  .colorbar canvas {
    display: block;
    width: ${BAR_WIDTH_PX}px;
    height: ${BAR_HEIGHT_PX}px;
    margin: 0.15em 0;
  }
  .colorbar .ends {
    display: flex;
    width: ${BAR_WIDTH_PX}px;
    justify-content: space-between;
    font-variant-numeric: tabular-nums;
  }
`;
