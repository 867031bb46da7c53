// The DOM around the canvas that tract layers bring: their colour bars and their rows in the
// controls panel.
import type { ColourBar } from './colour-bar.js';
import type { TractLayerRow } from './controls-panel.js';
import type { TractLayer } from './tract-layers.js';

/** The colour bar of every shown layer coloured by a scalar. */
export function tractColourBars(layers: readonly TractLayer[]): ColourBar[] {
  const bars: ColourBar[] = [];
  for (const layer of layers) {
    const info = layer.fibres?.scalarInfo;
    const range = layer.scalarRange();
    if (!info || !range || layer.style.hidden || layer.style.colour.mode !== 'scalar') continue;
    bars.push({ label: layer.element ? layer.label : '', name: info.name, colormap: layer.style.colormap, range });
  }
  return bars;
}

/** What the root's tract attributes look like to the panel (it sets them for the implicit layers). */
interface RootTractHost {
  tractOpacity: number;
  tractFraction: number;
}

/** One tract layer's row in the controls panel: a child's own attributes, or the root's `tract-*` ones. */
export function tractLayerRow(viewer: RootTractHost, layer: TractLayer): TractLayerRow {
  const style = layer.style;
  const colour = style.colour;
  const element = layer.element;
  return {
    label: element ? layer.label || 'Tracts' : 'Tracts (root)',
    colour:
      colour.mode === 'uniform'
        ? { swatch: `rgb(${colour.rgb.map((c) => Math.round(c * 255)).join(',')})` }
        : { mode: colour.mode === 'scalar' ? `${colour.source}:${colour.name}` : colour.mode },
    hidden: element ? style.hidden : null,
    opacity: style.opacity,
    fraction: style.fraction,
    note: budgetNote(layer),
    set(change) {
      if (element) {
        if (change.hidden !== undefined) element.hidden = change.hidden;
        if (change.opacity !== undefined) element.opacity = change.opacity;
        if (change.fraction !== undefined) element.fraction = change.fraction;
        return;
      }
      if (change.opacity !== undefined) viewer.tractOpacity = change.opacity;
      if (change.fraction !== undefined) viewer.tractFraction = change.fraction;
    },
  };
}

/** "GPU budget: 41 % of the tracts (412 000 of 1 000 000)", for a layer the budget cut. */
function budgetNote(layer: TractLayer): string | null {
  const fit = layer.fit;
  if (!fit || fit.kept >= fit.of) return null;
  return `GPU budget: ${Math.floor((100 * fit.kept) / fit.of)} % of the tracts (${fit.kept.toLocaleString('en')} of ${fit.of.toLocaleString('en')})`;
}
