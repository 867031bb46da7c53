/** Parses "x y z" (spaces or commas) into three numbers; `fallback` when malformed. */
export function parseVector3(text: string | null | undefined, fallback: [number, number, number]): [number, number, number] {
  if (!text) return fallback;
  const parts = text.trim().split(/[\s,]+/).map(Number);
  return parts.length === 3 && parts.every(Number.isFinite) ? (parts as [number, number, number]) : fallback;
}

/** Parses a CSS hex colour (#rgb or #rrggbb) into 0..1 RGB; `fallback` when malformed. */
export function parseHexColour(text: string | null | undefined, fallback: [number, number, number]): [number, number, number] {
  const match = /^#?([0-9a-f]{3}|[0-9a-f]{6})$/i.exec(text?.trim() ?? '');
  if (!match) return fallback;
  const hex = match[1]!.length === 3 ? [...match[1]!].map((c) => c + c).join('') : match[1]!;
  return [0, 2, 4].map((i) => parseInt(hex.slice(i, i + 2), 16) / 255) as [number, number, number];
}

/** A finite number, else `fallback`. */
export function finiteOr(value: number, fallback: number): number {
  return Number.isFinite(value) ? value : fallback;
}

/** Parses "a b" into two distinct finite numbers in the order given; null when malformed. */
export function parsePair(text: string | null | undefined): [number, number] | null {
  if (!text) return null;
  const parts = text.trim().split(/[\s,]+/).map(Number);
  return parts.length === 2 && parts.every(Number.isFinite) && parts[0] !== parts[1] ? (parts as [number, number]) : null;
}

/** A refused attribute value: the attribute and why. */
export interface AttributeProblem {
  attribute: string;
  message: string;
}

/**
 * Applies attribute values (strings, numbers or booleans, by attribute name) to `spec` through one
 * parser per attribute (a partial spec, or a message for a value it refuses); a refused value is
 * reported and leaves its attribute as it was. Attributes without a parser are ignored.
 */
export function applyAttributeParsers<S>(
  parsers: Readonly<Record<string, (text: string) => Partial<S> | string>>,
  spec: S,
  values: Readonly<Record<string, unknown>>,
): { spec: S; problems: AttributeProblem[] } {
  let next = spec;
  const problems: AttributeProblem[] = [];
  for (const [attribute, value] of Object.entries(values)) {
    const parse = parsers[attribute];
    if (!parse || value === undefined) continue;
    const result = parse(value === null ? '' : String(value));
    if (typeof result === 'string') problems.push({ attribute, message: result });
    else next = { ...next, ...result };
  }
  return { spec: next, problems };
}
