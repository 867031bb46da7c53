/** Typed arrays that can be joined end to end. */
type Joinable = Uint8Array | Uint16Array | Uint32Array | Float32Array;

/**
 * The chunks one after another in one array (the chunk itself when there is only one, no copy).
 * `total` is their summed length when the caller already knows it.
 */
export function concatChunks<T extends Joinable>(chunks: readonly T[], total = chunks.reduce((n, c) => n + c.length, 0)): T {
  if (chunks.length === 1 && chunks[0]!.length === total) return chunks[0]!;
  const first = chunks[0];
  const Kind = (first?.constructor ?? Uint8Array) as new (length: number) => T;
  const out = new Kind(total);
  let offset = 0;
  for (const chunk of chunks) {
    (out as Uint8Array).set(chunk as Uint8Array, offset);
    offset += chunk.length;
  }
  return out;
}
