/** Why `snapshot()` could not give a picture. */
export type SnapshotErrorCode = 'no-size' | 'no-renderer' | 'encoding-failed';

/** The rejection of `snapshot()`: `code` says why (the element has no size, no WebGL, or PNG encoding failed). */
export class SnapshotError extends Error {
  constructor(
    readonly code: SnapshotErrorCode,
    message: string,
  ) {
    super(message);
    this.name = 'SnapshotError';
  }
}

/** A PNG of `canvas` (drawn at `sizePx`, device pixels), or a SnapshotError when there is nothing to encode. */
export function canvasPng(canvas: HTMLCanvasElement | null, live: boolean, sizePx: readonly [number, number]): Promise<Blob> {
  if (!canvas || !live) {
    return Promise.reject(new SnapshotError('no-renderer', 'snapshot: nothing is drawn: there is no WebGL context (see the error event of layer "renderer").'));
  }
  if (sizePx[0] === 0 || sizePx[1] === 0) {
    return Promise.reject(new SnapshotError('no-size', 'snapshot: the element has no size (its width or height is 0), so nothing is drawn.'));
  }
  return new Promise((resolve, reject) =>
    canvas.toBlob((blob) => (blob ? resolve(blob) : reject(new SnapshotError('encoding-failed', 'snapshot: the browser could not encode the picture as PNG.'))), 'image/png'),
  );
}
