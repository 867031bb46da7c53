/** Byte order: the one place that knows the host's and turns file words into host words. */

/** True on little-endian hosts (every browser and Node target in practice). */
export const HOST_IS_LITTLE_ENDIAN = new Uint8Array(new Uint16Array([1]).buffer)[0] === 1;

/** Reverses the bytes of every `itemSize`-byte word of `bytes`, in place (a trailing partial word is left alone). */
export function swapBytes(bytes: Uint8Array, itemSize: number): void {
  if (itemSize < 2) return;
  const end = bytes.length - (bytes.length % itemSize);
  if (itemSize === 2) {
    for (let at = 0; at < end; at += 2) {
      const b0 = bytes[at]!;
      bytes[at] = bytes[at + 1]!;
      bytes[at + 1] = b0;
    }
    return;
  }
  if (itemSize === 4) {
    for (let at = 0; at < end; at += 4) {
      const b0 = bytes[at]!;
      const b1 = bytes[at + 1]!;
      bytes[at] = bytes[at + 3]!;
      bytes[at + 1] = bytes[at + 2]!;
      bytes[at + 2] = b1;
      bytes[at + 3] = b0;
    }
    return;
  }
  for (let at = 0; at < end; at += itemSize) {
    for (let lo = at, hi = at + itemSize - 1; lo < hi; lo++, hi--) {
      const kept = bytes[lo]!;
      bytes[lo] = bytes[hi]!;
      bytes[hi] = kept;
    }
  }
}

/**
 * A fresh, aligned ArrayBuffer holding `byteLength` bytes of `bytes` from `start`, whose
 * `itemSize`-byte words are turned from the file's byte order into the host's.
 */
export function hostOrderCopy(bytes: Uint8Array, start: number, byteLength: number, itemSize: number, fileIsLittleEndian: boolean): ArrayBuffer {
  // Not bytes.slice(): on a Node Buffer that is a view, not a copy.
  const out = new Uint8Array(byteLength);
  out.set(bytes.subarray(start, start + byteLength));
  if (fileIsLittleEndian !== HOST_IS_LITTLE_ENDIAN) swapBytes(out, itemSize);
  return out.buffer;
}

/**
 * `byteLength` bytes of `bytes` from `start` as an ArrayBuffer region whose words of `wordBytes`
 * are aligned and in host byte order, so typed arrays can read them directly: a view of the input
 * when it already is, otherwise an aligned (and swapped) copy.
 */
export function hostOrderWords(
  bytes: Uint8Array,
  start: number,
  byteLength: number,
  wordBytes: 4 | 8,
  fileIsLittleEndian: boolean,
): { buffer: ArrayBufferLike; byteOffset: number } {
  const at = bytes.byteOffset + start;
  if (fileIsLittleEndian === HOST_IS_LITTLE_ENDIAN && at % wordBytes === 0) return { buffer: bytes.buffer, byteOffset: at };
  return { buffer: hostOrderCopy(bytes, start, byteLength, wordBytes, fileIsLittleEndian), byteOffset: 0 };
}
