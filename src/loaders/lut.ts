/**
 * FreeSurfer colour table reader (FreeSurferColorLUT.txt and the tables mri_segstats, mri_binarize
 * or freeview write): lines "label name R G B A" with an optional 7th column (tissue type), '#'
 * comment lines, blank lines.
 *
 * Rules (FreeSurfer utils/colortab.cpp CTABreadASCII, stricter where that one guesses):
 *  - A line whose first non-blank character is '#' is a comment; so is everything from a token
 *    that starts with '#' to the end of a line. Blank lines are skipped.
 *  - Every other line is label, name, R, G, B, A and optionally the tissue type, separated by
 *    spaces or tabs. FreeSurfer silently skips lines that do not scan; here they are 'corrupt'
 *    with their line number (a table that loses entries without a word is worse than an error).
 *  - label: a non-negative integer. Above 2^24 - 1: 'unsupported' (labels are looked up in
 *    float32 textures, which hold integers exactly only up to 2^24).
 *  - R, G, B, A: integers 0..255. A is FreeSurfer's transparency: alpha = 255 - A (0 is opaque).
 *  - tissue type: an integer (FreeSurfer: -1 when absent).
 *  - The same label twice: 'corrupt' naming both lines (FreeSurfer keeps the first and warns).
 *  - No entries at all: 'corrupt'.
 * The result is sorted by label (labels, names, rgba in parallel), ready for a lookup by binary
 * search or, through labelColourTexture, for a texture indexed by the label value.
 */
import { LoaderError, checkSize, type LoaderOptions } from './errors.js';
import { asBytes, gunzipIfNeeded } from './gzip.js';
import type { LabelColourTable } from './types.js';

/** Largest label accepted: float32 holds every integer up to 2^24 exactly. */
export const MAX_LABEL = 2 ** 24 - 1;
/** Longest line quoted back in a message. */
const MAX_QUOTED_CHARS = 80;
const INTEGER = /^[+-]?\d+$/;

function fail(code: 'corrupt' | 'unsupported', message: string): never {
  throw new LoaderError(code, message);
}

interface Entry {
  label: number;
  name: string;
  rgba: [number, number, number, number];
  tissue: number | null;
  line: number;
}

/** Parses a FreeSurfer colour table (text or bytes, gzip allowed) into entries sorted by label. */
export function parseFreeSurferLut(input: string | ArrayBuffer | ArrayBufferView, options?: LoaderOptions): LabelColourTable {
  let text: string;
  if (typeof input === 'string') {
    checkSize(input.length, options, 'The colour table text');
    text = input;
  } else {
    const raw = asBytes(input);
    checkSize(raw.length, options, 'The colour table file');
    text = new TextDecoder('utf-8').decode(gunzipIfNeeded(raw, options, 'the colour table'));
  }
  if (text.charCodeAt(0) === 0xfeff) text = text.slice(1);

  const entries: Entry[] = [];
  const firstLine = new Map<number, number>();
  const lines = text.split('\n');
  for (let n = 0; n < lines.length; n++) {
    const lineNumber = n + 1;
    const all = lines[n]!.split(/[ \t\r\f\v]+/).filter((t) => t !== '');
    const comment = all.findIndex((t) => t.startsWith('#'));
    const tokens = comment >= 0 ? all.slice(0, comment) : all;
    if (tokens.length === 0) continue;
    const shown = lines[n]!.trim();
    const quoted = JSON.stringify(shown.length > MAX_QUOTED_CHARS ? `${shown.slice(0, MAX_QUOTED_CHARS)}…` : shown);
    if (tokens.length < 6 || tokens.length > 7) {
      fail(
        'corrupt',
        `Colour table line ${lineNumber} (${quoted}) has ${tokens.length} field(s); expected "label name R G B A" (and optionally a tissue type).`,
      );
    }
    const [labelText, name, ...numbers] = tokens as [string, string, ...string[]];
    if (!INTEGER.test(labelText)) fail('corrupt', `Colour table line ${lineNumber} (${quoted}): the label "${labelText}" is not an integer.`);
    const label = Number(labelText);
    if (label < 0) fail('corrupt', `Colour table line ${lineNumber} (${quoted}): the label ${label} is negative.`);
    if (label > MAX_LABEL) {
      fail(
        'unsupported',
        `Colour table line ${lineNumber} (${quoted}): the label ${labelText} is above ${MAX_LABEL}, the largest label this viewer can look up ` +
          '(label values go through float32 textures, exact only up to 2^24).',
      );
    }
    const channels = numbers.slice(0, 4).map((t, k) => {
      const what = ['R', 'G', 'B', 'A (transparency)'][k]!;
      if (!INTEGER.test(t) || Number(t) < 0 || Number(t) > 255) {
        fail('corrupt', `Colour table line ${lineNumber} (${quoted}): ${what} is "${t}"; colour values are integers 0 to 255.`);
      }
      return Number(t);
    });
    let tissue: number | null = null;
    if (numbers.length === 5) {
      const t = numbers[4]!;
      if (!INTEGER.test(t) || !Number.isSafeInteger(Number(t))) fail('corrupt', `Colour table line ${lineNumber} (${quoted}): the tissue type "${t}" is not an integer.`);
      tissue = Number(t);
    }
    const earlier = firstLine.get(label);
    if (earlier !== undefined) {
      fail('corrupt', `Colour table line ${lineNumber} defines label ${label} again (line ${earlier} defined it first); each label needs one colour.`);
    }
    firstLine.set(label, lineNumber);
    const [r, g, b, transparency] = channels as [number, number, number, number];
    entries.push({ label, name, rgba: [r, g, b, 255 - transparency], tissue, line: lineNumber });
  }
  if (entries.length === 0) fail('corrupt', 'The colour table has no entries (no "label name R G B A" lines).');

  entries.sort((a, b) => a.label - b.label);
  const table: LabelColourTable = {
    labels: Uint32Array.from(entries, (e) => e.label),
    names: entries.map((e) => e.name),
    rgba: new Uint8Array(entries.length * 4),
  };
  entries.forEach((e, i) => table.rgba.set(e.rgba, 4 * i));
  if (entries.some((e) => e.tissue !== null)) table.tissueTypes = Int32Array.from(entries, (e) => e.tissue ?? -1);
  return table;
}

/** Index of `label` in the table (binary search), or -1 when the table does not list it. */
export function findLabel(table: LabelColourTable, label: number): number {
  const labels = table.labels;
  let lo = 0;
  let hi = labels.length - 1;
  while (lo <= hi) {
    const mid = (lo + hi) >>> 1;
    const value = labels[mid]!;
    if (value === label) return mid;
    if (value < label) lo = mid + 1;
    else hi = mid - 1;
  }
  return -1;
}

/**
 * The table as a dense RGBA8 texture row: texel L (bytes 4L .. 4L+3) is label L's colour, and
 * labels the table does not list are 0, 0, 0, 0 (transparent). `size` = largest label + 1 texels.
 */
export function labelColourTexture(table: LabelColourTable, options?: LoaderOptions): { rgba: Uint8Array; size: number } {
  const size = table.labels.length === 0 ? 0 : table.labels[table.labels.length - 1]! + 1;
  checkSize(size * 4, options, `A colour texture for labels 0 to ${size - 1}`);
  const rgba = new Uint8Array(size * 4);
  for (let i = 0; i < table.labels.length; i++) rgba.set(table.rgba.subarray(4 * i, 4 * i + 4), 4 * table.labels[i]!);
  return { rgba, size };
}
