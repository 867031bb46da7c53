/**
 * The text header MRtrix puts in front of its track files (.tck, "mrtrix tracks") and track scalar
 * files (.tsf, "mrtrix track scalars"): the magic line, "key: value" lines up to a line "END", and
 * a "file: . <offset>" field that says where the binary data start. Shared by parseTck and parseTsf.
 *
 * Rules (nibabel's TCK reader, which MRtrix's own agrees with on valid files):
 *  - Exactly one byte after the magic is skipped (the newline; MRtrix writes the magic padded with
 *    spaces, "mrtrix tracks    ", and the spaces then read as an empty line).
 *  - A line without a colon continues the previous key (values joined with "\n").
 *  - No END line: 'truncated' when the file ends while the header is still text, 'corrupt' when
 *    binary bytes (NUL) come before any END line.
 */
import { LoaderError } from './errors.js';

/** Line that closes the text header. */
const END_LINE = 'END';
/** Byte value of '\n', which ends header lines. */
const LINE_FEED = 0x0a;
/** A NUL byte: never in header text, always present in binary float data sooner or later. */
const NUL = 0x00;
/** Longest header line quoted back in an error message, in characters. */
const MAX_QUOTED_LINE_CHARS = 80;

/** Which MRtrix file a header belongs to, for the messages. */
export interface MrtrixFileKind {
  /** The first line, without its newline ("mrtrix tracks"). */
  magic: string;
  /** Short name in messages ("TCK"). */
  label: string;
  /** What the file is, after "This is not " ("an MRtrix .tck file"). */
  description: string;
}

type HeaderErrorCode = 'bad-magic' | 'truncated' | 'unsupported' | 'corrupt';

function fail(code: HeaderErrorCode, message: string): never {
  throw new LoaderError(code, message);
}

/** Parses the text header; returns the fields (multi-line values joined with "\n") and the byte after the END line. */
export function readMrtrixHeader(bytes: Uint8Array, kind: MrtrixFileKind): { fields: Map<string, string>; afterEnd: number } {
  const length = bytes.length;
  const magic = kind.magic;
  const magicSeen = Math.min(length, magic.length);
  for (let i = 0; i < magicSeen; i++) {
    if (bytes[i] !== magic.charCodeAt(i)) {
      fail('bad-magic', `This is not ${kind.description}: it does not start with "${magic}".`);
    }
  }
  let pos = magic.length + 1;
  const decoder = new TextDecoder('utf-8');
  const values = new Map<string, string[]>();
  let key: string | null = null;
  let lineNumber = 0;
  while (pos < length) {
    const newline = bytes.indexOf(LINE_FEED, pos);
    const lineEnd = newline < 0 ? length : newline;
    const lineBytes = bytes.subarray(pos, lineEnd);
    lineNumber++;
    if (lineBytes.includes(NUL)) {
      fail('corrupt', `The ${kind.label} header has no "${END_LINE}" line before binary data at byte ${pos}: the header is corrupt.`);
    }
    const line = decoder.decode(lineBytes).trim();
    pos = newline < 0 ? length : newline + 1;
    if (line === '') continue;
    if (line === END_LINE) return { fields: new Map([...values].map(([k, v]) => [k, v.join('\n')])), afterEnd: pos };
    const colon = line.indexOf(':');
    let value = line;
    if (colon >= 0) {
      key = line.slice(0, colon).trim();
      value = line.slice(colon + 1).trim();
    } else if (key === null) {
      const quoted = line.length > MAX_QUOTED_LINE_CHARS ? `${line.slice(0, MAX_QUOTED_LINE_CHARS)}…` : line;
      fail('corrupt', `${kind.label} header line ${lineNumber} ("${quoted}") is not "key: value" and follows no key.`);
    }
    let list = values.get(key);
    if (list === undefined) values.set(key, (list = []));
    list.push(value);
  }
  return fail(
    'truncated',
    `The ${kind.label} header has no "${END_LINE}" line: the file ends inside the header (after ${length} bytes), so it is truncated.`,
  );
}

/**
 * The data offset of the "file" field (". <offset>"; missing: right after END), checked against
 * the file length. Data in another file is 'unsupported'.
 */
export function mrtrixDataOffset(fields: Map<string, string>, afterEnd: number, length: number, kind: MrtrixFileKind): number {
  const file = fields.get('file') ?? `. ${afterEnd}`;
  const tokens = file.split(/\s+/).filter((t) => t !== '');
  if (tokens[0] !== '.') {
    fail(
      tokens.length === 0 ? 'corrupt' : 'unsupported',
      `The ${kind.label} "file" field is "${file}"; only single-file data (". <offset>") are supported, not data stored in another file.`,
    );
  }
  const offsetText = tokens[1] ?? '';
  if (!/^\+?\d+$/.test(offsetText)) {
    fail('corrupt', `The ${kind.label} "file" field "${file}" does not give a non-negative data offset in bytes.`);
  }
  const dataOffset = Number(offsetText);
  if (dataOffset > length) {
    fail('truncated', `The ${kind.label} header puts the data at byte ${dataOffset}, but the file has only ${length} bytes: the file is truncated.`);
  }
  return dataOffset;
}
