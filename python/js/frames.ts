// Pictures for Python: answers to snapshot requests, and the latest finished picture pushed after
// each settled state, tagged with the `_state_version` it shows, so that `viewer.snapshot()` in a
// later cell returns at once and never returns a stale picture.
import type { KernelMessage, WidgetModel } from './model.js';
import type { ModelViews, ViewEntry } from './views.js';

/** The picture is sent this long after the last finished frame (or state change), not after every frame. */
export const FRAME_PUSH_DELAY_MS = 300;

async function pngOf(entry: ViewEntry): Promise<ArrayBuffer> {
  await entry.ready();
  return (await entry.element.snapshot()).arrayBuffer();
}

/** Answers `{type: 'snapshot', id}` from Python with the primary view's PNG (once per model, not per view). */
export function answerSnapshots(model: WidgetModel, views: ModelViews): () => void {
  const onMessage = async (message: KernelMessage) => {
    if (message?.type !== 'snapshot') return;
    const entry = views.primary;
    if (!entry) {
      model.send({ type: 'snapshot', id: message.id, ok: false, message: 'the widget is not displayed anywhere' });
      return;
    }
    try {
      const png = await pngOf(entry);
      model.send({ type: 'snapshot', id: message.id, ok: true }, undefined, [png]);
    } catch (error) {
      model.send({ type: 'snapshot', id: message.id, ok: false, message: error instanceof Error ? error.message : String(error) });
    }
  };
  model.on('msg:custom', onMessage);
  return () => model.off('msg:custom', onMessage);
}

/** Pushes the primary view's picture once it settles: `{type: 'frame', version}` with the PNG as a buffer. */
export function pushFrames(model: WidgetModel, entry: ViewEntry, views: ModelViews): () => void {
  const { element } = entry;
  let timer: ReturnType<typeof setTimeout> | 0 = 0;
  let pushing = false;
  let serial = 0;
  let stopped = false;
  const schedule = () => {
    serial++;
    if (timer) clearTimeout(timer);
    timer = setTimeout(() => void push(), FRAME_PUSH_DELAY_MS);
  };
  const push = async () => {
    timer = 0;
    if (stopped || !views.isPrimary(entry)) return;
    const version = model.get('_state_version');
    const started = serial;
    let png: ArrayBuffer;
    pushing = true;
    try {
      png = await pngOf(entry);
    } catch {
      return; // nothing drawn (no WebGL, no size): snapshot requests say why
    } finally {
      pushing = false;
    }
    // Something changed while the picture was read: it is tagged wrongly, the next push follows.
    if (stopped || serial !== started || model.get('_state_version') !== version) return;
    model.send({ type: 'frame', version }, undefined, [png]);
  };
  const onRender = (event: Event) => {
    const quality = event instanceof CustomEvent ? (event.detail as { quality?: string } | null)?.quality : undefined;
    if (!pushing && quality === 'full') schedule();
  };
  element.addEventListener('render', onRender);
  model.on('change:_state_version', schedule);
  return () => {
    stopped = true;
    if (timer) clearTimeout(timer);
    element.removeEventListener('render', onRender);
    model.off('change:_state_version', schedule);
  };
}
