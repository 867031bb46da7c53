/**
 * MRtrix .tck writer. Layout as MRtrix's own writer makes it (src/dwi/tractography/file_base.h):
 * "mrtrix tracks", the caller's "key: value" fields, "datatype: Float32LE", "count: N",
 * "file: . <offset>", "END", zero bytes up to the data offset (a multiple of 4, as MRtrix
 * aligns it), then the points of each streamline as float32 x, y, z in RAS+ mm exactly as given,
 * a NaN triplet after each streamline and an Inf triplet at the end. nibabel and MRtrix read it.
 *
 * Rules:
 *  - TCK holds points only: dataPerPoint and dataPerStreamline are not written (nibabel drops
 *    them too, with a warning).
 *  - A streamline with no points cannot be stored (readers skip empty NaN runs): 'unsupported'.
 *  - A point whose three coordinates are all NaN, or all infinite, would read back as a separator
 *    or the end of the file: 'unsupported'. Other non-finite coordinates are written as given.
 *  - `fields`: keys non-empty, without ':' or line breaks; values without "\r"; a value with
 *    "\n" is written as one "key: line" per line (MRtrix's multi-line fields). The fields this
 *    writer sets (count, datatype, file) are ignored if given. Nothing is copied from the
 *    tractogram's own header: a "timestamp" there pairs it with its .tsf files, which a new
 *    file (a selection) no longer matches.
 */
import { LoaderError } from './errors.js';
import { HOST_IS_LITTLE_ENDIAN, swapBytes } from './byte-order.js';
import { checkTractogramInput } from './tractogram-input.js';
import type { Tractogram } from './types.js';

/** First line of a TCK file. */
const TCK_MAGIC = 'mrtrix tracks';
/** Header fields the writer computes. */
const RESERVED_FIELDS = new Set(['count', 'datatype', 'file']);
/** MRtrix aligns the start of the binary data to this many bytes. */
const DATA_ALIGNMENT = 4;
const TRIPLET_BYTES = 12;

/** Options of writeTck. */
export interface TckWriteOptions {
  /** Extra header fields, e.g. `{ step_size: '0.5', timestamp: '...' }` (see the rules above). */
  fields?: Record<string, string>;
}

/** The header lines of `fields`, checked. */
export function mrtrixFieldLines(fields: Record<string, string> | undefined, reserved: ReadonlySet<string>, what: string): string[] {
  const lines: string[] = [];
  for (const [key, value] of Object.entries(fields ?? {})) {
    if (reserved.has(key)) continue;
    if (key.trim() === '' || /[:\n\r]/.test(key) || key.trim() !== key) {
      throw new LoaderError('unsupported', `${what}: the header key ${JSON.stringify(key)} cannot be written; keys are non-empty, without ':', line breaks or surrounding spaces.`);
    }
    if (typeof value !== 'string' || value.includes('\r')) {
      throw new LoaderError('unsupported', `${what}: the value of header field "${key}" must be a string without carriage returns.`);
    }
    for (const line of value.split('\n')) lines.push(`${key}: ${line}`);
  }
  return lines;
}

/**
 * The full header (text plus zero padding) for `lines`, with "file: . <offset>" pointing just past
 * it at a multiple of DATA_ALIGNMENT.
 */
export function mrtrixHeaderBytes(magic: string, lines: string[]): Uint8Array {
  const encoder = new TextEncoder();
  const text = (offset: number) => `${magic}\n${lines.map((l) => `${l}\n`).join('')}file: . ${offset}\nEND\n`;
  let offset = 0;
  for (;;) {
    const length = encoder.encode(text(offset)).length;
    const aligned = Math.ceil(length / DATA_ALIGNMENT) * DATA_ALIGNMENT;
    if (aligned === offset) break;
    offset = aligned;
  }
  const out = new Uint8Array(offset);
  out.set(encoder.encode(text(offset)));
  return out;
}

/** Writes `tractogram` as an MRtrix .tck file (Float32LE, points in RAS+ mm as given). */
export function writeTck(tractogram: Tractogram, options: TckWriteOptions = {}): Uint8Array {
  const what = 'writeTck';
  const { streamlines, points } = checkTractogramInput(tractogram, what);
  const { offsets, points: xyz } = tractogram;
  for (let s = 0; s < streamlines; s++) {
    if (offsets[s + 1] === offsets[s]) {
      throw new LoaderError('unsupported', `${what}: streamline ${s} has no points, which a TCK file cannot store; leave it out or write TRK or TRX.`);
    }
  }
  for (let p = 0; p < points; p++) {
    const x = xyz[3 * p]!;
    const y = xyz[3 * p + 1]!;
    const z = xyz[3 * p + 2]!;
    const allNaN = x !== x && y !== y && z !== z;
    const allInfinite = Math.abs(x) === Infinity && Math.abs(y) === Infinity && Math.abs(z) === Infinity;
    if (allNaN || allInfinite) {
      throw new LoaderError(
        'unsupported',
        `${what}: point ${p} is (${x}, ${y}, ${z}); in a TCK file an all-${allNaN ? 'NaN' : 'infinite'} point reads back as ` +
          `${allNaN ? 'the end of a streamline' : 'the end of the file'}, so it cannot be written.`,
      );
    }
  }
  const lines = [...mrtrixFieldLines(options.fields, RESERVED_FIELDS, what), 'datatype: Float32LE', `count: ${streamlines}`];
  const head = mrtrixHeaderBytes(TCK_MAGIC, lines);
  const triplets = points + streamlines + 1;
  const out = new Uint8Array(head.length + triplets * TRIPLET_BYTES);
  out.set(head);
  const data = new Float32Array(out.buffer, head.length, triplets * 3);
  let t = 0;
  for (let s = 0; s < streamlines; s++) {
    data.set(xyz.subarray(3 * offsets[s]!, 3 * offsets[s + 1]!), 3 * t);
    t += offsets[s + 1]! - offsets[s]!;
    data.fill(NaN, 3 * t, 3 * t + 3);
    t++;
  }
  data.fill(Infinity, 3 * t, 3 * t + 3);
  if (!HOST_IS_LITTLE_ENDIAN) swapBytes(out.subarray(head.length), 4);
  return out;
}
