import { css, html, nothing, type TemplateResult } from 'lit';
import { parseWindow, type IntensityWindow } from '../volume/intensity-window.js';
import { parseVector3 } from './attributes.js';
import { parseGroupList } from '../tracts/tract-style.js';
import { EXPORT_FORMATS, REGION_MODES, type ExportFormat, type RegionControls } from './region-ui.js';

/** The properties the panel moves, and what it needs to know about the data on show. */
export interface ControlsHost {
  opacity: number;
  frame: number;
  steps: number;
  minTractLength: number;
  tractOffset: string;
  window: string;
  surfaceOpacity: number;
  hideVolume: boolean;
  hideTracts: boolean;
  hideSurfaces: boolean;
  hideNetwork: boolean;
  tractGroups: string;
}

/** Which layers have data, and the volume's value range (for the window sliders). */
export interface ControlsData {
  volume: boolean;
  tracts: boolean;
  surfaces: boolean;
  network: boolean;
  /** Frames of the volume (a frame slider when more than one). */
  frames: number;
  /** Range of the volume's scaled values and the window in use. */
  range: IntensityWindow | null;
  window: IntensityWindow | null;
  /** Longest tract in mm (the minimum-length slider's end). */
  longestTractMm: number;
  /** The tracts' TRX groups (a toggle each). */
  tractGroups: string[];
  /** A row per tract layer: visibility, its colour, opacity and fraction. */
  tractLayers: TractLayerRow[];
  /** The slice planes (with a volume): a position slider and a toggle each. */
  slices: SliceControlsRow | null;
  /** The region list and the export button (with tracts). */
  regions: RegionControls | null;
}

/** The slice planes' positions (RAS+ mm) within the volume's box, which are shown, and how to change them. */
export interface SliceControlsRow {
  point: [number, number, number];
  min: [number, number, number];
  max: [number, number, number];
  shown: [boolean, boolean, boolean];
  setPosition(axis: number, mm: number): void;
  setShown(axis: number, shown: boolean): void;
}

/** Slider and toggle names of the planes, in axis order (x, y, z). */
const SLICE_LABELS = [
  ['Sagittal', 'x'],
  ['Coronal', 'y'],
  ['Axial', 'z'],
] as const;
/** Steps of a slice slider across the volume's box. */
const SLICE_SLIDER_STEPS = 500;

/** What the panel shows and moves of one tract layer. */
export interface TractLayerRow {
  label: string;
  /** A CSS colour for the swatch (one-colour layers), or the colour mode's name. */
  colour: { swatch: string } | { mode: string };
  /** Null for the root's layers, whose visibility is the Tracts toggle. */
  hidden: boolean | null;
  opacity: number;
  fraction: number;
  /** A line under the sliders (what the GPU memory budget kept), or null. */
  note: string | null;
  set(change: { hidden?: boolean; opacity?: number; fraction?: number }): void;
}

/** Slider ends of the sliders that do not depend on the data. */
const OPACITY_MAX = 40;
const STEPS_MIN = 10;
const STEPS_MAX = 512;
const OFFSET_MM = 50;
/** Positions of the window sliders across the data range. */
const WINDOW_SLIDER_STEPS = 1000;

/** A labelled range input; `set` receives its numeric value on every input event. */
function slider(label: string, id: string, value: number, min: number, max: number, step: number, set: (v: number) => void): TemplateResult {
  return html`<label part="control" for=${id}
    ><span>${label}</span><output>${Number.isInteger(step) ? Math.round(value) : value.toFixed(2)}</output
    ><input id=${id} type="range" min=${min} max=${max} step=${step} .value=${String(value)}
      @input=${(e: Event) => set(Number((e.target as HTMLInputElement).value))}
  /></label>`;
}

function toggle(label: string, id: string, shown: boolean, set: (shown: boolean) => void): TemplateResult {
  return html`<label part="control toggle" for=${id} class="toggle"
    ><input id=${id} type="checkbox" .checked=${shown} @change=${(e: Event) => set((e.target as HTMLInputElement).checked)} /><span
      >${label}</span
    ></label
  >`;
}

/** Whether the panel is folded away, and how to fold or unfold it. */
export interface ControlsFold {
  collapsed: boolean;
  setCollapsed(collapsed: boolean): void;
}

/**
 * The paper's slider panel inside the element (the `controls` attribute): opacity, steps, minimum
 * tract length, the tract offsets, the intensity window, surface opacity and a toggle per layer.
 * Native inputs, so it is keyboard operable; styled through ::part() and custom properties. A
 * button at its top folds it away to that button alone (the viewer keeps the state while it lives).
 */
export function controlsPanel(host: ControlsHost, data: ControlsData, fold: ControlsFold): TemplateResult {
  const offset = parseVector3(host.tractOffset, [0, 0, 0]);
  const setOffset = (axis: number, value: number) => {
    const next = [...offset];
    next[axis] = value;
    host.tractOffset = next.join(' ');
  };
  const range = data.range;
  const window = parseWindow(host.window) ?? data.window;
  const windowStep = range ? (range.max - range.min) / WINDOW_SLIDER_STEPS || 1 : 1;
  const setWindow = (end: 'min' | 'max', value: number) => {
    if (!window) return;
    const next = { ...window, [end]: value };
    if (next.max <= next.min) return;
    host.window = `${next.min} ${next.max}`;
  };
  const foldButton = html`<button
    type="button"
    class="fold"
    part="controls-toggle"
    aria-controls="bvv-controls-body"
    aria-expanded=${fold.collapsed ? 'false' : 'true'}
    @click=${() => fold.setCollapsed(!fold.collapsed)}
  >
    ${fold.collapsed ? 'Controls ▸' : 'Controls ▾'}
  </button>`;
  if (fold.collapsed) {
    return html`<form class="controls collapsed" part="controls" aria-label="Rendering controls" @submit=${(e: Event) => e.preventDefault()}>
      ${foldButton}
    </form>`;
  }
  return html`<form class="controls" part="controls" aria-label="Rendering controls" @submit=${(e: Event) => e.preventDefault()}>
    ${foldButton}
    <div id="bvv-controls-body" class="body">
    ${data.volume
      ? html`${slider('Opacity', 'bvv-opacity', host.opacity, 0, OPACITY_MAX, 0.1, (v) => (host.opacity = v))}
        ${slider('Steps', 'bvv-steps', host.steps, STEPS_MIN, STEPS_MAX, 1, (v) => (host.steps = v))}
        ${data.frames > 1 ? slider(`Frame (of ${data.frames})`, 'bvv-frame', host.frame, 0, data.frames - 1, 1, (v) => (host.frame = v)) : nothing}
        ${range && window
          ? html`${slider('Window low', 'bvv-window-min', window.min, range.min, range.max, windowStep, (v) => setWindow('min', v))}
            ${slider('Window high', 'bvv-window-max', window.max, range.min, range.max, windowStep, (v) => setWindow('max', v))}`
          : nothing}`
      : nothing}
    ${data.tracts
      ? html`${slider('Minimum tract length (mm)', 'bvv-min-length', host.minTractLength, 0, Math.ceil(data.longestTractMm), 1, (v) => (host.minTractLength = v))}
        ${(['x', 'y', 'z'] as const).map((axis, i) =>
          slider(`Tract offset ${axis} (mm)`, `bvv-offset-${axis}`, offset[i]!, -OFFSET_MM, OFFSET_MM, 1, (v) => setOffset(i, v)),
        )}`
      : nothing}
    ${data.slices ? sliceControls(data.slices) : nothing}
    ${data.surfaces ? slider('Surface opacity', 'bvv-surface-opacity', host.surfaceOpacity, 0, 1, 0.05, (v) => (host.surfaceOpacity = v)) : nothing}
    <fieldset part="layers">
      <legend>Layers</legend>
      ${data.volume ? toggle('Volume', 'bvv-show-volume', !host.hideVolume, (v) => (host.hideVolume = !v)) : nothing}
      ${data.tracts ? toggle('Tracts', 'bvv-show-tracts', !host.hideTracts, (v) => (host.hideTracts = !v)) : nothing}
      ${data.surfaces ? toggle('Surfaces', 'bvv-show-surfaces', !host.hideSurfaces, (v) => (host.hideSurfaces = !v)) : nothing}
      ${data.network ? toggle('Network', 'bvv-show-network', !host.hideNetwork, (v) => (host.hideNetwork = !v)) : nothing}
      ${groupToggles(host, data.tractGroups)}
    </fieldset>
    ${data.tractLayers.length > 0 ? html`<fieldset part="tract-layers"><legend>Tract layers</legend>${data.tractLayers.map(tractLayerRow)}</fieldset>` : nothing}
    ${data.regions ? regionList(data.regions) : nothing}
    </div>
  </form>`;
}

/** A toggle and a position slider per slice plane. */
function sliceControls(row: SliceControlsRow): TemplateResult {
  return html`<fieldset part="slices">
    <legend>Slices</legend>
    ${SLICE_LABELS.map(([name, axis], i) => {
      const step = (row.max[i]! - row.min[i]!) / SLICE_SLIDER_STEPS || 1;
      return html`${toggle(name, `bvv-slice-${axis}-shown`, row.shown[i]!, (on) => row.setShown(i, on))}
      ${row.shown[i] ? slider(`${name} ${axis} (mm)`, `bvv-slice-${axis}`, row.point[i]!, row.min[i]!, row.max[i]!, step, (v) => row.setPosition(i, v)) : nothing}`;
    })}
  </fieldset>`;
}

/** One tract layer's controls: visibility (children), the colour swatch or mode, opacity and fraction. */
function tractLayerRow(row: TractLayerRow, i: number): TemplateResult {
  const colour =
    'swatch' in row.colour
      ? html`<svg class="swatch" viewBox="0 0 10 10" aria-hidden="true"><rect width="10" height="10" fill=${row.colour.swatch}></rect></svg>`
      : html`<span class="mode">${row.colour.mode}</span>`;
  return html`<div class="tract-layer" part="tract-layer">
    <div class="tract-layer-head">
      ${row.hidden === null
        ? html`<span>${row.label}</span>`
        : toggle(row.label, `bvv-tract-layer-${i}-shown`, !row.hidden, (shown) => row.set({ hidden: !shown }))}
      ${colour}
    </div>
    ${slider('Opacity', `bvv-tract-layer-${i}-opacity`, row.opacity, 0, 1, 0.05, (v) => row.set({ opacity: v }))}
    ${slider('Fraction', `bvv-tract-layer-${i}-fraction`, row.fraction, 0, 1, 0.01, (v) => row.set({ fraction: v }))}
    ${row.note ? html`<small class="note">${row.note}</small>` : nothing}
  </div>`;
}

/** Smallest and largest radius of a sphere's slider, mm. */
const RADIUS_MIN_MM = 0.5;
const RADIUS_MAX_MM = 40;

/** The regions: a row each (mode, a sphere's radius, remove), add a sphere, the selection's count and its export. */
function regionList(regions: RegionControls): TemplateResult {
  // The format is read from its menu when the button is pressed (a new render keeps the menu's choice).
  const exportChosen = (e: Event) => {
    const menu = (e.target as HTMLElement).parentElement?.querySelector('select');
    regions.exportSelection((menu?.value as ExportFormat | undefined) ?? 'trx');
  };
  return html`<fieldset part="regions">
    <legend>Regions</legend>
    <output class="selected" aria-live="polite">${regions.selected} of ${regions.total} streamlines selected</output>
    ${regions.rows.map(
      (row, i) => html`<div class="region" part="region">
        <div class="region-head">
          <span>${row.label}</span>
          <select id=${`bvv-region-${i}-mode`} aria-label=${`${row.label} mode`} @change=${(e: Event) => row.set({ mode: (e.target as HTMLSelectElement).value })}>
            ${REGION_MODES.map((mode) => html`<option value=${mode} ?selected=${mode === row.mode}>${mode}</option>`)}
          </select>
          <button type="button" aria-label=${`Remove ${row.label}`} @click=${() => row.remove()}>✕</button>
        </div>
        ${row.shape === 'sphere'
          ? slider('Radius (mm)', `bvv-region-${i}-radius`, row.radius, RADIUS_MIN_MM, RADIUS_MAX_MM, 0.5, (v) => row.set({ radius: v }))
          : nothing}
      </div>`,
    )}
    <div class="region-actions">
      <button type="button" id="bvv-add-region" @click=${() => regions.addSphere()}>Add sphere</button>
    </div>
    <div class="region-actions">
      <select id="bvv-export-format" aria-label="Export format">
        ${EXPORT_FORMATS.map((f) => html`<option value=${f}>${f.toUpperCase()}</option>`)}
      </select>
      <button type="button" id="bvv-export" @click=${exportChosen}>Export selection</button>
    </div>
  </fieldset>`;
}

/** One toggle per TRX group: `tract-groups` lists the groups shown (empty = all). */
function groupToggles(host: ControlsHost, groups: string[]): TemplateResult[] {
  const listed = parseGroupList(host.tractGroups).filter((g) => groups.includes(g));
  const shown = new Set(host.hideTracts ? [] : listed.length ? listed : groups);
  return groups.map((group, i) =>
    toggle(`Group ${group}`, `bvv-group-${i}`, shown.has(group), (on) => {
      const next = groups.filter((g) => (g === group ? on : shown.has(g)));
      // An empty tract-groups means every group: unchecking the last one hides the tracts instead.
      host.hideTracts = next.length === 0;
      if (next.length > 0) host.tractGroups = next.length === groups.length ? '' : next.join(' ');
    }),
  );
}

export const controlsStyles = css`
  .controls {
    position: absolute;
    top: 0.5em;
    right: 0.5em;
    width: var(--bvv-controls-width, 14em);
    max-height: calc(100% - 1em);
    overflow: auto;
    box-sizing: border-box;
    padding: 0.5em 0.7em;
    display: flex;
    flex-direction: column;
    gap: 0.35em;
    font: var(--bvv-controls-font, 12px system-ui, sans-serif);
    color: var(--bvv-controls-color, #eee);
    background: var(--bvv-controls-background, rgba(20, 20, 20, 0.75));
    border-radius: 6px;
    accent-color: var(--bvv-accent-color, #4c9ffe);
  }
  .controls.collapsed {
    width: auto;
  }
  .controls .body {
    display: flex;
    flex-direction: column;
    gap: 0.35em;
  }
  .controls .fold {
    align-self: flex-end;
    font: inherit;
    color: inherit;
    background: none;
    border: 0;
    padding: 0 0.2em;
    cursor: pointer;
  }
  .controls .fold:focus-visible {
    outline: 2px solid var(--bvv-focus-color, #4c9ffe);
  }
  .controls label {
    display: grid;
    grid-template-columns: 1fr auto;
    align-items: center;
    gap: 0 0.5em;
  }
  .controls label input[type='range'] {
    grid-column: 1 / -1;
    width: 100%;
    margin: 0;
  }
  .controls label.toggle {
    display: flex;
    gap: 0.4em;
  }
  .controls output {
    font-variant-numeric: tabular-nums;
  }
  .controls fieldset {
    border: 0;
    margin: 0.2em 0 0;
    padding: 0;
    display: flex;
    flex-direction: column;
    gap: 0.2em;
  }
  .controls legend {
    padding: 0;
    opacity: 0.8;
  }
  .controls .tract-layer {
    display: flex;
    flex-direction: column;
    gap: 0.15em;
    padding-top: 0.2em;
  }
  .controls .tract-layer-head {
    display: flex;
    justify-content: space-between;
    align-items: center;
    gap: 0.4em;
  }
  .controls .swatch {
    width: 0.9em;
    height: 0.9em;
    border-radius: 2px;
  }
  .controls .mode {
    opacity: 0.8;
  }
  .controls .region {
    display: flex;
    flex-direction: column;
    gap: 0.15em;
    padding-top: 0.2em;
  }
  .controls .region-head,
  .controls .region-actions {
    display: flex;
    align-items: center;
    gap: 0.4em;
  }
  .controls .region-head span {
    flex: 1;
  }
  .controls select,
  .controls button:not(.fold) {
    font: inherit;
  }
`;
