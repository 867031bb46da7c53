/** Byte helpers shared by the TRK and TCK loaders. */

/** True on little-endian hosts (every browser and Node target in practice). */
export const HOST_IS_LITTLE_ENDIAN = new Uint8Array(new Uint16Array([1]).buffer)[0] === 1;

/**
 * `byteLength` bytes of `bytes` from `start` as an ArrayBuffer region whose words of `wordBytes`
 * are aligned and in host byte order, so typed arrays can read them directly.
 * Returns a view of the input when it already is; otherwise an aligned (and swapped) copy.
 */
export function hostOrderWords(
  bytes: Uint8Array,
  start: number,
  byteLength: number,
  wordBytes: 4 | 8,
  fileIsLittleEndian: boolean,
): { buffer: ArrayBufferLike; byteOffset: number } {
  const swap = fileIsLittleEndian !== HOST_IS_LITTLE_ENDIAN;
  const at = bytes.byteOffset + start;
  if (!swap && at % wordBytes === 0) return { buffer: bytes.buffer, byteOffset: at };
  // Not bytes.slice(): on a Node Buffer that is a view, not a copy.
  const copy = new Uint8Array(byteLength);
  copy.set(bytes.subarray(start, start + byteLength));
  if (swap) {
    for (let i = 0; i + wordBytes <= byteLength; i += wordBytes) {
      for (let lo = i, hi = i + wordBytes - 1; lo < hi; lo++, hi--) {
        const t = copy[lo]!;
        copy[lo] = copy[hi]!;
        copy[hi] = t;
      }
    }
  }
  return { buffer: copy.buffer, byteOffset: 0 };
}

/** Sets `key` as an own enumerable property, even for names like "__proto__" that come from a file. */
export function setField(target: Record<string, unknown>, key: string, value: unknown): void {
  Object.defineProperty(target, key, { value, enumerable: true, writable: true, configurable: true });
}
