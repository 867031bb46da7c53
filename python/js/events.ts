// Element events -> Python callbacks. Python lists the event names it has callbacks for in `_events`
// (load, error, pick, or any other name), so an event the element starts firing later (pick) is
// forwarded without a change here.
import type { WidgetModel } from './model.js';
import type { ModelViews, ViewEntry } from './views.js';

/** Longest array forwarded in an event's detail (a typed array of a million points stays in the browser). */
export const MAX_DETAIL_ARRAY = 10_000;
const MAX_DEPTH = 6;

/** A detail made of JSON values: typed arrays become lists, elements a small description, functions are dropped. */
export function jsonSafe(value: unknown, depth = 0): unknown {
  if (value === null || typeof value === 'string' || typeof value === 'boolean') return value;
  if (typeof value === 'number') return Number.isFinite(value) ? value : null;
  if (typeof value === 'bigint') return Number(value);
  if (typeof value !== 'object' || depth > MAX_DEPTH) return undefined;
  if (typeof Element !== 'undefined' && value instanceof Element) {
    return { tag: value.localName, id: value.id || undefined };
  }
  if (ArrayBuffer.isView(value) && !(value instanceof DataView)) {
    const list = Array.from(value as unknown as ArrayLike<number | bigint>).slice(0, MAX_DETAIL_ARRAY);
    return list.map((v) => jsonSafe(v, depth + 1));
  }
  if (Array.isArray(value)) return value.slice(0, MAX_DETAIL_ARRAY).map((v) => jsonSafe(v, depth + 1) ?? null);
  const out: Record<string, unknown> = {};
  for (const [key, v] of Object.entries(value)) {
    const safe = jsonSafe(v, depth + 1);
    if (safe !== undefined) out[key] = safe;
  }
  return out;
}

/** Forwards the listed events of one view's element while it is the primary view. Returns the stop function. */
export function forwardEvents(model: WidgetModel, entry: ViewEntry, views: ModelViews): () => void {
  const { element } = entry;
  let names: string[] = [];
  const forward = (event: Event) => {
    if (!views.isPrimary(entry)) return;
    const detail = event instanceof CustomEvent ? jsonSafe(event.detail) : {};
    model.send({ type: 'event', name: event.type, detail: detail ?? {} });
  };
  const listen = () => {
    for (const name of names) element.removeEventListener(name, forward);
    names = ((model.get('_events') as string[] | undefined) ?? []).slice();
    for (const name of names) element.addEventListener(name, forward);
  };
  listen();
  model.on('change:_events', listen);
  return () => {
    model.off('change:_events', listen);
    for (const name of names) element.removeEventListener(name, forward);
  };
}
