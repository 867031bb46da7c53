/** Sets `key` as an own enumerable property, even for names like "__proto__" that come from a file. */
export function setField(target: Record<string, unknown>, key: string, value: unknown): void {
  Object.defineProperty(target, key, { value, enumerable: true, writable: true, configurable: true });
}
