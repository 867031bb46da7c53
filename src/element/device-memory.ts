/** `navigator.deviceMemory` (GiB; Chromium only, at most 8), undefined where the browser does not tell (or in Node). */
export function deviceMemoryGiB(): number | undefined {
  const memory = typeof navigator === 'undefined' ? undefined : (navigator as { deviceMemory?: unknown }).deviceMemory;
  return typeof memory === 'number' && memory > 0 ? memory : undefined;
}
