/**
 * Why a loader refused its input (or a writer its data). Stable strings: events and tests rely on
 * them. `mismatch`: two inputs that must describe the same streamlines do not (a TSF or weights
 * file against its tractogram, an array against the streamline or point count).
 */
export type LoaderErrorCode = 'bad-magic' | 'truncated' | 'unsupported' | 'too-large' | 'corrupt' | 'mismatch';

/** The one error every loader throws for bad input: `code` says what kind, `message` what to do. */
export class LoaderError extends Error {
  readonly code: LoaderErrorCode;
  /** A gzip stream refused while inflating: the bytes inflated when it was stopped. */
  readonly inflatedBytes?: number;

  constructor(code: LoaderErrorCode, message: string, details: { inflatedBytes?: number } = {}) {
    super(message);
    this.name = 'LoaderError';
    this.code = code;
    if (details.inflatedBytes !== undefined) this.inflatedBytes = details.inflatedBytes;
  }
}

/** Largest decoded payload a loader accepts by default (2^31 bytes, what one ArrayBuffer can hold everywhere). */
export const DEFAULT_MAX_BYTES = 2 ** 31;

/** Options every loader takes. */
export interface LoaderOptions {
  /** Refuse input whose decoded size would exceed this many bytes (`too-large`). */
  maxBytes?: number;
}

/**
 * Throws `too-large` unless `bytes` fits under the cap; `what` names the thing in the message.
 * `inflatedBytes`: the check stops an inflating stream, which had given that many bytes.
 */
export function checkSize(bytes: number, options: LoaderOptions | undefined, what: string, inflatedBytes?: number): void {
  const cap = options?.maxBytes ?? DEFAULT_MAX_BYTES;
  if (!Number.isFinite(bytes) || bytes > cap) {
    throw new LoaderError(
      'too-large',
      `${what} needs ${formatBytes(bytes)}, more than the ${formatBytes(cap)} this viewer accepts; ` +
        'check the header or pass a larger maxBytes.',
      inflatedBytes === undefined ? {} : { inflatedBytes },
    );
  }
}

/** Human-readable byte count for error messages. */
export function formatBytes(bytes: number): string {
  if (!Number.isFinite(bytes)) return `${bytes} bytes`;
  const units = ['bytes', 'KiB', 'MiB', 'GiB', 'TiB', 'PiB', 'EiB'];
  let value = bytes;
  let unit = 0;
  while (value >= 1024 && unit < units.length - 1) {
    value /= 1024;
    unit++;
  }
  return unit === 0 ? `${bytes} bytes` : `${value.toFixed(1)} ${units[unit]}`;
}
