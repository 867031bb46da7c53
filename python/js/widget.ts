// The anywidget front-end module of brain_volume_viewer.Viewer, bundled with the element into one
// self-contained ES module (anywidget imports it from a blob: URL, where relative imports cannot
// resolve): python/src/brain_volume_viewer/static/widget.js, written by `npm run build`.
//
// NOTE: anywidget imports this module afresh for every widget model. The element is defined by the
// first copy only (the definition is guarded), so every viewer on the page is an instance of that
// one class and shares its one WebGL context.
import { TAG_NAME } from '../../src/brain-volume-viewer.js';
import type { BrainVolumeViewer } from '../../src/brain-volume-viewer.js';
import { forwardEvents } from './events.js';
import { answerSnapshots, pushFrames } from './frames.js';
import { LAYER_KINDS, LayerApplier, type LayerSpec } from './layers.js';
import type { InitializeProps, RenderProps, WidgetModel } from './model.js';
import { applyAllTraits, syncTraits } from './sync.js';
import { ModelViews, type ViewEntry } from './views.js';

/**
 * The views of each model, by the model's `_viewer_id`: anywidget hands `initialize` and each
 * `render` a different proxy of the model, so the proxy cannot be the key.
 */
const viewsById = new Map<string, ModelViews>();

function viewsOf(model: WidgetModel): ModelViews {
  const id = String(model.get('_viewer_id'));
  let views = viewsById.get(id);
  if (!views) {
    views = new ModelViews();
    viewsById.set(id, views);
  }
  return views;
}

function layerSpecs(model: WidgetModel, kind: string): LayerSpec[] {
  const value = model.get(`_${kind}`);
  return Array.isArray(value) ? (value as LayerSpec[]) : [];
}

/** Once per model: snapshot requests are answered by its primary view. */
function initialize({ model }: InitializeProps): () => void {
  const stop = answerSnapshots(model, viewsOf(model));
  return () => {
    stop();
    viewsById.delete(String(model.get('_viewer_id')));
  };
}

/** Once per view: an element in `el`, kept in step with the model; removed (freeing its GPU objects) on cleanup. */
function render({ model, el }: RenderProps): () => void {
  const views = viewsOf(model);
  const element = document.createElement(TAG_NAME) as BrainVolumeViewer;
  // The widget's layout (width, height) sizes `el`; the element fills it.
  element.style.width = '100%';
  element.style.height = '100%';
  applyAllTraits(model, element);
  const applier = new LayerApplier(element);
  const stops: (() => void)[] = [];
  for (const kind of LAYER_KINDS) {
    void applier.apply(kind, layerSpecs(model, kind));
    const onChange = () => void applier.apply(kind, layerSpecs(model, kind));
    model.on(`change:_${kind}`, onChange);
    stops.push(() => model.off(`change:_${kind}`, onChange));
  }
  const entry: ViewEntry = {
    element,
    ready: async () => {
      await applier.idle();
      await element.renderComplete;
    },
  };
  views.add(entry);
  stops.push(syncTraits(model, element), forwardEvents(model, entry, views), pushFrames(model, entry, views));
  el.append(element);
  return () => {
    for (const stop of stops) stop();
    views.remove(entry);
    // Leaving the page frees the element's GPU objects and, for the last viewer, the context.
    element.remove();
  };
}

export default { initialize, render };
