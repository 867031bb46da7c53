/**
 * Per-streamline weights as MRtrix writes them (tcksift2 -out_weights, tckedit -tck_weights_out,
 * any "text scalar file"): MRtrix's save_vector writes "# key: value" comment lines (the command
 * history), then the values on one line, separated by a space (a comma for .csv, a tab for .tsv).
 *
 * Rules (MRtrix3 core/math/math.h load_matrix / load_vector):
 *  - Everything from a '#' to the end of its line is a comment; blank lines are skipped.
 *  - Values are separated by spaces, tabs, commas or semicolons.
 *  - The values form a vector: all on one line, or one per line. A table (several lines with
 *    several values, or uneven lines) is 'corrupt', naming the line: it is not one weight per
 *    streamline (tck2connectome's -out_assignments files look like that).
 *  - A value that is not a decimal number, or is not finite (nan, inf, 1e999) or outside the
 *    float32 range, is 'corrupt' with its line number. (tcksift2 writes 0 for non-finite weights.)
 *  - No values at all: an empty Float32Array (the weights of an empty tractogram).
 */
import { LoaderError, checkSize, type LoaderOptions } from './errors.js';
import { asBytes, gunzipIfNeeded } from './gzip.js';

/** A decimal number as C's strtod / MRtrix's to<float> reads it (no hex, no inf/nan). */
const NUMBER = /^[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?$/;
/** Longest token quoted back in a message. */
const MAX_QUOTED_CHARS = 40;

function fail(message: string): never {
  throw new LoaderError('corrupt', message);
}

function quote(token: string): string {
  return JSON.stringify(token.length > MAX_QUOTED_CHARS ? `${token.slice(0, MAX_QUOTED_CHARS)}…` : token);
}

/** Parses a text file of one number per streamline (tcksift2 -out_weights) into a Float32Array, in file order. */
export function parseStreamlineWeights(input: string | ArrayBuffer | ArrayBufferView, options?: LoaderOptions): Float32Array {
  let text: string;
  if (typeof input === 'string') {
    checkSize(input.length, options, 'The weights text');
    text = input;
  } else {
    const raw = asBytes(input);
    checkSize(raw.length, options, 'The weights file');
    text = new TextDecoder('utf-8').decode(gunzipIfNeeded(raw, options, 'the weights file'));
  }
  if (text.charCodeAt(0) === 0xfeff) text = text.slice(1);

  const values: number[] = [];
  let rows = 0;
  let firstRowLine = 0;
  let firstRowValues = 0;
  const lines = text.split('\n');
  for (let n = 0; n < lines.length; n++) {
    let line = lines[n]!;
    const hash = line.indexOf('#');
    if (hash >= 0) line = line.slice(0, hash);
    const tokens = line.split(/[\s,;]+/).filter((t) => t !== '');
    if (tokens.length === 0) continue;
    const lineNumber = n + 1;
    rows++;
    if (rows === 1) {
      firstRowLine = lineNumber;
      firstRowValues = tokens.length;
    } else if (tokens.length !== 1 || firstRowValues !== 1) {
      fail(
        `Weights file line ${lineNumber} holds ${tokens.length} value(s) after line ${firstRowLine} held ${firstRowValues}: ` +
          'a weights file is one value per streamline, all on one line or one per line, not a table.',
      );
    }
    for (const token of tokens) {
      if (!NUMBER.test(token)) fail(`Weights file line ${lineNumber}: ${quote(token)} is not a number.`);
      const value = Number(token);
      const single = Math.fround(value);
      if (!Number.isFinite(single)) {
        fail(`Weights file line ${lineNumber}: ${quote(token)} is ${Number.isFinite(value) ? 'outside the float32 range' : 'not finite'}; a weight must be a finite number.`);
      }
      values.push(single);
    }
  }
  checkSize(values.length * Float32Array.BYTES_PER_ELEMENT, options, `The ${values.length} weights`);
  return Float32Array.from(values);
}
