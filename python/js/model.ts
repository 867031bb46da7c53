// The part of anywidget's model and render contract this widget uses (anywidget >= 0.9: AFM, the
// "anywidget front-end module"). Declared here so the widget needs no types package.

/** A widget's state as the front end sees it: ipywidgets restores binary buffers as DataViews. */
export interface WidgetModel {
  get(name: string): unknown;
  set(name: string, value: unknown): void;
  save_changes(): void;
  on(event: string, callback: (...args: never[]) => void): void;
  off(event?: string | null, callback?: ((...args: never[]) => void) | null): void;
  send(content: object, callbacks?: unknown, buffers?: (ArrayBuffer | ArrayBufferView)[]): void;
}

export interface RenderProps {
  model: WidgetModel;
  el: HTMLElement;
}

export interface InitializeProps {
  model: WidgetModel;
}

/** Custom messages from Python. */
export type KernelMessage = { type: 'snapshot'; id: string };
