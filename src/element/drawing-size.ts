import type { ReactiveController, ReactiveControllerHost } from 'lit';

/** Largest devicePixelRatio honoured, so a phone at DPR 3 keeps a drawing buffer the GPU can fill. */
export const MAX_PIXEL_RATIO = 2;
/** Largest drawing buffer, in device pixels: the ratio is lowered further for a larger element. */
export const MAX_DRAWING_BUFFER_PIXELS = 2_400_000;

/** Device pixels of a CSS box: the ratio capped at MAX_PIXEL_RATIO, then lowered until it fits the pixel budget. */
export function drawingBufferSize(cssWidth: number, cssHeight: number, devicePixelRatio: number): [number, number] {
  const budgetRatio = Math.sqrt(MAX_DRAWING_BUFFER_PIXELS / Math.max(1, cssWidth * cssHeight));
  const ratio = Math.min(devicePixelRatio || 1, MAX_PIXEL_RATIO, budgetRatio);
  return [Math.max(0, Math.round(cssWidth * ratio)), Math.max(0, Math.round(cssHeight * ratio))];
}

/**
 * The element's drawing-buffer size in device pixels, from a ResizeObserver (the content box times
 * devicePixelRatio, within the pixel budget). `changed` runs when it changes.
 */
export class DrawingSize implements ReactiveController {
  /** Device pixels, [0, 0] until measured or while the element has no size. */
  sizePx: [number, number] = [0, 0];
  /** False until the first measurement: a zero size before it means "not known yet", after it "no size". */
  measured = false;
  private observer: ResizeObserver | null = null;

  constructor(
    private readonly host: ReactiveControllerHost & HTMLElement,
    private readonly changed: () => void,
  ) {
    host.addController(this);
  }

  hostConnected(): void {
    this.observer = new ResizeObserver((entries) => this.onResize(entries));
    this.observer.observe(this.host);
  }

  hostDisconnected(): void {
    this.observer?.disconnect();
    this.observer = null;
    this.measured = false;
  }

  /** CSS px per device pixel of the drawing buffer's width (1 before it is measured). */
  get ratio(): number {
    return this.sizePx[0] / Math.max(1, this.host.clientWidth) || 1;
  }

  /**
   * Measures the content box now (a layout flush) instead of waiting for the ResizeObserver: someone
   * awaits renderComplete right after changing the element's size, and means the new size.
   */
  measureNow(): void {
    if (!this.host.isConnected) return;
    const box = this.host.getBoundingClientRect();
    const style = getComputedStyle(this.host);
    const px = (value: string) => parseFloat(value) || 0;
    const width = box.width - px(style.paddingLeft) - px(style.paddingRight) - px(style.borderLeftWidth) - px(style.borderRightWidth);
    const height = box.height - px(style.paddingTop) - px(style.paddingBottom) - px(style.borderTopWidth) - px(style.borderBottomWidth);
    this.apply(Math.max(0, width), Math.max(0, height));
  }

  private onResize(entries: ResizeObserverEntry[]): void {
    const entry = entries[entries.length - 1];
    if (!entry) return;
    const box = entry.contentBoxSize?.[0];
    this.apply(box ? box.inlineSize : entry.contentRect.width, box ? box.blockSize : entry.contentRect.height);
  }

  private apply(cssWidth: number, cssHeight: number): void {
    const size = drawingBufferSize(cssWidth, cssHeight, window.devicePixelRatio);
    const first = !this.measured;
    this.measured = true;
    if (!first && size[0] === this.sizePx[0] && size[1] === this.sizePx[1]) return;
    this.sizePx = size;
    this.changed();
  }
}
