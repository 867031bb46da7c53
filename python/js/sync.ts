// The element's attributes <-> the widget's traits. Python names them in snake_case; the model's
// `_properties` maps each to the element's property (from custom-elements.json, at build time).
import type { BrainVolumeViewer } from '../../src/brain-volume-viewer.js';
import type { WidgetModel } from './model.js';

/** Changes made in the element (controls, orbit, auto-rotate) reach Python at most this often. */
export const ELEMENT_SYNC_INTERVAL_MS = 200;

type PropertyBag = Record<string, unknown>;

function propertiesOf(model: WidgetModel): [trait: string, property: string][] {
  return Object.entries((model.get('_properties') ?? {}) as Record<string, string>);
}

/** Sets every trait on the element now. */
export function applyAllTraits(model: WidgetModel, element: BrainVolumeViewer): void {
  const bag = element as unknown as PropertyBag;
  for (const [trait, property] of propertiesOf(model)) bag[property] = model.get(trait);
}

/**
 * Keeps one element and the model in step: trait changes from Python set the element's property;
 * properties the element changed itself (a slider of the controls, a drag) are written back to the
 * model after the frame that shows them, batched. Any view may write back: a view nobody touched
 * holds the model's values, so it has nothing to write. Returns the function that stops it.
 */
export function syncTraits(model: WidgetModel, element: BrainVolumeViewer): () => void {
  const bag = element as unknown as PropertyBag;
  const stops: (() => void)[] = [];
  for (const [trait, property] of propertiesOf(model)) {
    const onChange = () => {
      bag[property] = model.get(trait);
    };
    model.on(`change:${trait}`, onChange);
    stops.push(() => model.off(`change:${trait}`, onChange));
  }
  let timer: ReturnType<typeof setTimeout> | 0 = 0;
  const writeBack = () => {
    timer = 0;
    let changed = false;
    for (const [trait, property] of propertiesOf(model)) {
      const value = bag[property];
      if (!Object.is(value, model.get(trait)) && value !== undefined) {
        model.set(trait, value);
        changed = true;
      }
    }
    if (changed) model.save_changes();
  };
  // Every property that changes the picture ends in a frame; the controls' inputs also say so at once.
  const schedule = () => {
    if (!timer) timer = setTimeout(writeBack, ELEMENT_SYNC_INTERVAL_MS);
  };
  for (const type of ['render', 'input', 'change']) {
    element.addEventListener(type, schedule);
    stops.push(() => element.removeEventListener(type, schedule));
  }
  return () => {
    if (timer) clearTimeout(timer);
    for (const stop of stops) stop();
  };
}
