/**
 * TRX tractography reader (https://tee-ar-ex.github.io/trx-spec), following trx-python 0.6
 * (trx.trx_file_memmap.load). A TRX file is a zip of header.json and raw little-endian,
 * C-order arrays named `<name>[.<ncols>].<dtype>`: positions.3.<float> (RAS+ mm, used as is),
 * offsets.<uint> (where each streamline starts), and optional dps/, dpv/, groups/, dpg/<group>/.
 *
 * Edge-case rules (trx-python behaviour unless stated):
 *  - Not a zip (no PK\x03\x04 / PK\x05\x06 at byte 0): 'bad-magic'. A zip without its end of
 *    central directory (a cut file): 'truncated'. Encrypted members, other compression methods
 *    than stored (0) and deflate (8), multi-disk zips: 'unsupported'. Zip64 records are read.
 *  - The central directory is the index (as Python's zipfile). Every uncompressed size is
 *    checked against maxBytes before anything is inflated or copied; a deflated member that
 *    inflates to more (or fewer) bytes than the directory says: 'corrupt' (so a zip bomb
 *    never allocates more than its declared, capped sizes). CRC-32 mismatches: 'corrupt'.
 *    A deflated stream that ends early: 'truncated'. Members are copied before typed views are
 *    made (trx-python does not align them).
 *  - No header.json, or no positions / offsets while the header counts vertices / streamlines:
 *    'corrupt'. header.json must hold NB_STREAMLINES and NB_VERTICES (non-negative integers),
 *    VOXEL_TO_RASMM (4x4, or 16 numbers) and DIMENSIONS (3 integers); they are kept as stored.
 *  - Header counts whose arrays exceed maxBytes: 'too-large', before member sizes are compared.
 *    Member sizes must then match the counts: positions NB_VERTICES x 3, dps NB_STREAMLINES x
 *    ncols, dpv NB_VERTICES x ncols, dpg ncols values, groups 1 column; otherwise 'corrupt'.
 *  - offsets: NB_STREAMLINES + 1 entries (trx-python; the last must be NB_VERTICES) or
 *    NB_STREAMLINES entries (the spec's form, still written by some tools; NB_VERTICES is
 *    appended; such offsets ending at NB_VERTICES mean NB_STREAMLINES is one too many:
 *    'corrupt'). Any integer dtype; values must start at 0, never decrease and stay <=
 *    NB_VERTICES ('corrupt'). (NB_VERTICES is far below 2^32 once its points fit in 2^31 bytes,
 *    so Uint32Array offsets always suffice.)
 *  - Positions of any numeric dtype are converted to float32 (float16 exactly, float64 rounded);
 *    NaN/Inf are kept and counted in header.nonFinitePoints.
 *  - dps/dpv/dpg values of every TRX dtype (float16/32/64, int/uint 8..64, bit) become float32
 *    (64-bit integers above 2^24 lose precision); TrxArray.dtype keeps the stored one.
 *  - Group members must be an integer dtype with indices 0 <= i < NB_STREAMLINES ('corrupt');
 *    dpg for a group that does not exist: 'corrupt' (trx-python's check_dpg).
 *  - A member name with other than 2 or 3 dot-separated parts, or a non-integer ncols, in one
 *    of those folders: 'corrupt'. Unknown dtypes, *.json besides header.json, files in other
 *    folders, directories, hidden files and __MACOSX/ are skipped (listed in header.skippedMembers).
 *    Two members for the same array: 'corrupt' (trx-python would silently keep the last one).
 *  - Unlike trx-python, a zip whose members all sit in one top folder ("bundle.trx/header.json"
 *    ..., what zipping a TRX folder produces) is read with that folder as the root (NiiVue does
 *    the same); header.zipRootFolder names it.
 *  - NB_STREAMLINES or NB_VERTICES 0 with no positions/offsets members: an empty tractogram
 *    with NB_STREAMLINES empty streamlines (trx-python returns an empty TrxFile).
 */
import { LoaderError, checkSize, formatBytes, type LoaderOptions } from './errors.js';
import { asBytes, gunzipIfNeeded } from './gzip.js';
import { HOST_IS_LITTLE_ENDIAN, swapBytes } from './byte-order.js';
import { setField } from './fields.js';
import { END_RECORD_BYTES, METHOD_DEFLATE, METHOD_STORED, checkReadable, hex32, dataOffsetOf, extract, readCentralDirectory, type ZipEntry } from './zip.js';

/** The file kind the zip reader names in its messages. */
export const FORMAT = 'TRX';
import type { TrxArray, TrxTractogram } from './types.js';

/** Largest header.json read, bytes (real ones are a few hundred). */
const MAX_HEADER_JSON_BYTES = 16 * 2 ** 20;
/** Largest array ever returned, whatever maxBytes says (2^31 bytes: one ArrayBuffer everywhere). */
const HARD_MAX_ARRAY_BYTES = 2 ** 31;
/** Values per position. */
const COORDS_PER_POINT = 3;

/** The dtypes TRX defines (trx-spec), with their item sizes and how to read them. */
type TrxKind = 'float' | 'int' | 'uint' | 'bool';
export interface TrxDtype {
  name: string;
  bytes: 1 | 2 | 4 | 8;
  kind: TrxKind;
}
export const TRX_DTYPES: ReadonlyMap<string, TrxDtype> = new Map(
  (
    [
      ['float16', 2, 'float'],
      ['float32', 4, 'float'],
      ['float64', 8, 'float'],
      ['int8', 1, 'int'],
      ['int16', 2, 'int'],
      ['int32', 4, 'int'],
      ['int64', 8, 'int'],
      ['uint8', 1, 'uint'],
      ['uint16', 2, 'uint'],
      ['uint32', 4, 'uint'],
      ['uint64', 8, 'uint'],
      ['bit', 1, 'bool'],
      ['bool', 1, 'bool'],
    ] as const
  ).map(([name, bytes, kind]) => [name, { name: name === 'bit' ? 'bool' : name, bytes, kind }]),
);

type TrxErrorCode = 'bad-magic' | 'truncated' | 'unsupported' | 'corrupt' | 'too-large';

function fail(code: TrxErrorCode, message: string): never {
  throw new LoaderError(code, message);
}

// ------------------------------------------------------------------ float16

let float16Table: Float32Array | null = null;

/** The exact float32 value of IEEE 754 binary16 bits `h` (every float16 is a float32). */
export function float16ToFloat32(h: number): number {
  const sign = h & 0x8000 ? -1 : 1;
  const exponent = (h >> 10) & 0x1f;
  const fraction = h & 0x3ff;
  if (exponent === 0) return sign * fraction * 2 ** -24; // zero and subnormals
  if (exponent === 0x1f) return fraction === 0 ? sign * Infinity : NaN;
  return sign * (0x400 + fraction) * 2 ** (exponent - 25);
}

/** float16 bits -> float32, through a 65536-entry table built once. */
function float16Lookup(): Float32Array {
  if (float16Table === null) {
    float16Table = new Float32Array(0x10000);
    for (let h = 0; h < 0x10000; h++) float16Table[h] = float16ToFloat32(h);
  }
  return float16Table;
}

// ------------------------------------------------------------------ arrays

/** A TRX array member, its parsed name and where it goes. */
export interface ArrayMember {
  entry: ZipEntry;
  /** Path inside the TRX (after any top folder). */
  path: string;
  folder: 'root' | 'dps' | 'dpv' | 'groups' | 'dpg';
  group?: string;
  base: string;
  columns: number;
  dtype: TrxDtype;
}

/** The members of the TRX, classified. */
export interface Layout {
  header: ZipEntry | null;
  positions: ArrayMember | null;
  offsets: ArrayMember | null;
  arrays: ArrayMember[];
  skipped: { name: string; reason: string }[];
  rootFolder: string | null;
}

/** Sorts the zip entries into header, positions, offsets and named arrays (see the rules at the top). */
export function classify(entries: ZipEntry[]): Layout {
  const layout: Layout = { header: null, positions: null, offsets: null, arrays: [], skipped: [], rootFolder: null };
  const used: ZipEntry[] = [];
  for (const entry of entries) {
    const parts = entry.name.split('/');
    if (entry.name.endsWith('/')) continue; // a directory entry
    if (parts.some((part) => part.startsWith('.') || part === '__MACOSX')) {
      layout.skipped.push({ name: entry.name, reason: 'hidden or system file' });
      continue;
    }
    used.push(entry);
  }
  // A TRX folder zipped with its own name: every member under one top folder that holds header.json.
  let prefix = '';
  if (!used.some((e) => e.name === 'header.json')) {
    const tops = new Set(used.map((e) => e.name.split('/')[0]!));
    const top = [...tops][0];
    if (tops.size === 1 && top !== undefined && used.every((e) => e.name.includes('/')) && used.some((e) => e.name === `${top}/header.json`)) {
      prefix = `${top}/`;
      layout.rootFolder = top;
    }
  }
  const seen = new Map<string, string>();
  for (const entry of used) {
    const path = entry.name.slice(prefix.length);
    const parts = path.split('/');
    const fileName = parts[parts.length - 1]!;
    if (path === 'header.json') {
      layout.header = entry;
      continue;
    }
    if (fileName.endsWith('.json')) {
      layout.skipped.push({ name: entry.name, reason: 'JSON side file (not read)' });
      continue;
    }
    let folder: ArrayMember['folder'];
    let group: string | undefined;
    if (parts.length === 1) folder = 'root';
    else if (parts.length === 2 && (parts[0] === 'dps' || parts[0] === 'dpv' || parts[0] === 'groups')) folder = parts[0];
    else if (parts.length === 3 && parts[0] === 'dpg') {
      folder = 'dpg';
      group = parts[1]!;
    } else {
      layout.skipped.push({ name: entry.name, reason: 'not part of the TRX layout' });
      continue;
    }
    const pieces = fileName.split('.');
    const base = pieces[0]!;
    if (folder === 'root' && base !== 'positions' && base !== 'offsets') {
      layout.skipped.push({ name: entry.name, reason: 'not part of the TRX layout' });
      continue;
    }
    if (pieces.length !== 2 && pieces.length !== 3) {
      fail('corrupt', `TRX member "${entry.name}" is not named <name>[.<columns>].<dtype> (e.g. fa.float32 or colors.3.uint8).`);
    }
    const dtype = TRX_DTYPES.get(pieces[pieces.length - 1]!);
    if (!dtype) {
      if (folder === 'root') {
        fail('unsupported', `TRX member "${entry.name}" has the dtype "${pieces[pieces.length - 1]}", which TRX does not define (float16/32/64, int/uint 8 to 64, bit).`);
      }
      layout.skipped.push({ name: entry.name, reason: `unknown dtype "${pieces[pieces.length - 1]}"` });
      continue;
    }
    const columnsText = pieces.length === 3 ? pieces[1]! : '1';
    if (!/^\d+$/.test(columnsText) || Number(columnsText) < 1) {
      fail('corrupt', `TRX member "${entry.name}" gives "${columnsText}" as its number of columns; expected a positive integer.`);
    }
    const member: ArrayMember = { entry, path, folder, base, columns: Number(columnsText), dtype };
    if (group !== undefined) member.group = group;
    const key = `${folder}/${group ?? ''}/${base}`;
    const earlier = seen.get(key);
    if (earlier !== undefined) fail('corrupt', `TRX members "${earlier}" and "${entry.name}" both define ${folder === 'root' ? base : `${folder} "${base}"`}; keep one of them.`);
    seen.set(key, entry.name);
    if (folder === 'root' && base === 'positions') layout.positions = member;
    else if (folder === 'root') layout.offsets = member;
    else layout.arrays.push(member);
  }
  return layout;
}

/** A member's bytes as numbers: a typed array over its aligned little-endian copy, in host order. */
export function numbersOf(bytes: Uint8Array, dtype: TrxDtype): ArrayLike<number> | BigInt64Array | BigUint64Array {
  const n = bytes.length / dtype.bytes;
  if (!HOST_IS_LITTLE_ENDIAN && dtype.bytes > 1) {
    swapBytes(bytes, dtype.bytes);
  }
  const buffer = bytes.buffer;
  switch (dtype.name) {
    case 'float16': {
      const bits = new Uint16Array(buffer, 0, n);
      const table = float16Lookup();
      const out = new Float32Array(n);
      for (let i = 0; i < n; i++) out[i] = table[bits[i]!]!;
      return out;
    }
    case 'float32': return new Float32Array(buffer, 0, n);
    case 'float64': return new Float64Array(buffer, 0, n);
    case 'int8': return new Int8Array(buffer, 0, n);
    case 'int16': return new Int16Array(buffer, 0, n);
    case 'int32': return new Int32Array(buffer, 0, n);
    case 'int64': return new BigInt64Array(buffer, 0, n);
    case 'uint8': return new Uint8Array(buffer, 0, n);
    case 'uint16': return new Uint16Array(buffer, 0, n);
    case 'uint32': return new Uint32Array(buffer, 0, n);
    case 'uint64': return new BigUint64Array(buffer, 0, n);
    default: {
      const flags = new Uint8Array(buffer, 0, n);
      return Uint8Array.from(flags, (v) => (v === 0 ? 0 : 1));
    }
  }
}

/** The values as float32 (the float32 case keeps the copy it is given, without another). */
export function toFloat32(values: ArrayLike<number> | BigInt64Array | BigUint64Array): Float32Array {
  if (values instanceof Float32Array) return values;
  const out = new Float32Array(values.length);
  if (values instanceof BigInt64Array || values instanceof BigUint64Array) {
    for (let i = 0; i < values.length; i++) out[i] = Number(values[i]!);
  } else {
    out.set(values);
  }
  return out;
}

function isNonNegativeInteger(value: unknown): value is number {
  return typeof value === 'number' && Number.isInteger(value) && value >= 0;
}

/** header.json, parsed and checked. */
export function readHeaderJson(bytes: Uint8Array): Record<string, unknown> & { NB_STREAMLINES: number; NB_VERTICES: number } {
  let parsed: unknown;
  try {
    parsed = JSON.parse(new TextDecoder('utf-8').decode(bytes));
  } catch (error) {
    fail('corrupt', `The TRX header.json is not valid JSON (${error instanceof Error ? error.message : String(error)}).`);
  }
  if (parsed === null || typeof parsed !== 'object' || Array.isArray(parsed)) fail('corrupt', 'The TRX header.json must hold a JSON object.');
  const header = parsed as Record<string, unknown>;
  for (const key of ['NB_STREAMLINES', 'NB_VERTICES']) {
    const value = header[key];
    if (value === undefined) fail('corrupt', `The TRX header.json has no ${key}; it is required.`);
    if (!isNonNegativeInteger(value)) fail('corrupt', `The TRX header.json's ${key} is ${JSON.stringify(value)}; it must be a non-negative integer.`);
    if (!Number.isSafeInteger(value)) fail('too-large', `The TRX header.json's ${key} is about ${value}, far more than this viewer can hold.`);
  }
  const affine = header.VOXEL_TO_RASMM;
  const flat = Array.isArray(affine) ? (affine.length === 4 && affine.every((row) => Array.isArray(row) && row.length === 4) ? affine.flat() : affine) : null;
  if (flat === null || flat.length !== 16 || !flat.every((v) => typeof v === 'number' && Number.isFinite(v))) {
    fail('corrupt', `The TRX header.json's VOXEL_TO_RASMM is ${affine === undefined ? 'missing' : 'not a 4x4 matrix of finite numbers'}; it is required.`);
  }
  const dims = header.DIMENSIONS;
  if (!Array.isArray(dims) || dims.length !== 3 || !dims.every(isNonNegativeInteger)) {
    fail('corrupt', `The TRX header.json's DIMENSIONS is ${dims === undefined ? 'missing' : JSON.stringify(dims)}; it must be 3 non-negative integers.`);
  }
  return header as Record<string, unknown> & { NB_STREAMLINES: number; NB_VERTICES: number };
}

// ------------------------------------------------------------------ parse

/** Parses a TRX file (zip, stored or deflated) into streamlines in RAS+ mm with its dps, dpv, groups and dpg. */
export function parseTrx(input: ArrayBuffer | ArrayBufferView, options?: LoaderOptions): TrxTractogram {
  const raw = asBytes(input);
  checkSize(raw.length, options, 'The TRX file');
  const bytes = gunzipIfNeeded(raw, options, 'the TRX file');
  const length = bytes.length;
  const magicSeen = Math.min(length, 4);
  for (let i = 0; i < magicSeen; i++) {
    if (bytes[i] !== ZIP_LOCAL_MAGIC[i] && bytes[i] !== ZIP_EMPTY_MAGIC[i]) throw notATrx();
  }
  if (length < END_RECORD_BYTES) {
    fail('truncated', length === 0 ? 'The file is empty: there is no TRX archive to read.' : `The TRX file has only ${length} bytes, less than the smallest zip: the file is truncated.`);
  }
  const entries = readCentralDirectory(bytes, FORMAT);
  return trxFromDirectory(entries, { locate: (entry) => void dataOffsetOf(bytes, entry, FORMAT), extract: (entry) => extract(bytes, entry, FORMAT) }, options);
}

/** The first bytes of a zip that has members, and of an empty one. */
export const ZIP_LOCAL_MAGIC = [0x50, 0x4b, 0x03, 0x04] as const;
export const ZIP_EMPTY_MAGIC = [0x50, 0x4b, 0x05, 0x06] as const;

export function notATrx(): LoaderError {
  return new LoaderError('bad-magic', 'This is not a TRX file: a TRX file is a zip archive and starts with "PK\\x03\\x04".');
}

/** Where the TRX reader takes member bytes from: the whole file, or what a stream or range reader kept. */
export interface TrxArchive {
  /** Throws unless `entry`'s data lie in the file (its local header where the directory says, all its bytes there). */
  locate(entry: ZipEntry): void;
  /** `entry`'s uncompressed, CRC-checked bytes in a fresh buffer (offset 0). */
  extract(entry: ZipEntry): Uint8Array;
}

/**
 * Positions a stream reader already converted and handed out in batches: the directory reader then
 * checks everything else as parseTrx does but does not read the positions member again (the
 * returned `points` are empty).
 */
export interface StreamedPositions {
  nonFinitePoints: number;
}

/**
 * A TRX tractogram from its zip directory (`entries`, as the central directory lists them) and its
 * members' bytes: parseTrx's checks, in its order, on any archive.
 */
export function trxFromDirectory(entries: ZipEntry[], archive: TrxArchive, options?: LoaderOptions, streamed?: StreamedPositions): TrxTractogram {
  const layout = classify(entries);
  if (layout.header === null) fail('corrupt', 'The TRX archive has no header.json, which every TRX file must have.');
  const reading = [layout.positions, layout.offsets, ...layout.arrays].filter((m): m is ArrayMember => m !== null);
  // The zip directory's declared sizes, before anything is inflated or copied (a zip bomb stops here).
  let memberBytes = layout.header.size;
  for (const { entry } of reading) {
    if (!(entry.size <= HARD_MAX_ARRAY_BYTES)) {
      fail('too-large', `TRX member "${entry.name}" inflates to ${formatBytes(entry.size)}, more than the ${formatBytes(HARD_MAX_ARRAY_BYTES)} one array can hold in this viewer.`);
    }
    memberBytes += entry.size;
  }
  checkSize(memberBytes, options, `The ${reading.length + 1} TRX members (uncompressed, as the zip directory declares them)`);
  if (layout.header.size > MAX_HEADER_JSON_BYTES) {
    fail('too-large', `The TRX header.json is ${formatBytes(layout.header.size)}, far larger than any real header (at most ${formatBytes(MAX_HEADER_JSON_BYTES)} is read): the file is damaged.`);
  }
  checkReadable(layout.header, FORMAT);
  const header = readHeaderJson(archive.extract(layout.header));
  const nStreamlines = header.NB_STREAMLINES;
  const nVertices = header.NB_VERTICES;

  // Absurd counts first (too-large), then every member's size against the counts (corrupt).
  const pointBytes = nVertices * COORDS_PER_POINT * Float32Array.BYTES_PER_ELEMENT;
  const offsetBytes = (nStreamlines + 1) * Uint32Array.BYTES_PER_ELEMENT;
  for (const [bytesNeeded, what] of [
    [pointBytes, `The ${nVertices} TRX vertices (NB_VERTICES) as float32`],
    [offsetBytes, `The offsets of the ${nStreamlines} TRX streamlines (NB_STREAMLINES)`],
  ] as const) {
    if (!(bytesNeeded <= HARD_MAX_ARRAY_BYTES)) {
      fail('too-large', `${what} need ${formatBytes(bytesNeeded)}, more than the ${formatBytes(HARD_MAX_ARRAY_BYTES)} one array can hold in this viewer; check header.json.`);
    }
    checkSize(bytesNeeded, options, what);
  }

  for (const member of reading) checkReadable(member.entry, FORMAT);
  let outputBytes = pointBytes + offsetBytes;
  for (const member of reading) {
    const { entry, dtype } = member;
    if (entry.size % dtype.bytes !== 0) {
      fail('corrupt', `TRX member "${entry.name}" has ${entry.size} bytes, not a whole number of ${dtype.name} values (${dtype.bytes} bytes each): the file is damaged.`);
    }
    if (member.folder !== 'root') outputBytes += (entry.size / dtype.bytes) * Float32Array.BYTES_PER_ELEMENT;
  }
  checkSize(outputBytes, options, 'The TRX arrays converted to float32');
  checkMemberSizes(layout, nStreamlines, nVertices);
  const groupNames = new Set(layout.arrays.filter((m) => m.folder === 'groups').map((m) => m.base));
  for (const member of layout.arrays) {
    if (member.folder === 'dpg' && !groupNames.has(member.group!)) {
      fail('corrupt', `TRX member "${member.entry.name}" holds data for the group "${member.group}", but there is no groups/${member.group}.<dtype> member.`);
    }
  }
  // Every byte range is in the file before the first large copy.
  for (const member of reading) archive.locate(member.entry);

  // Positions.
  let points: Float32Array;
  let positionsDtype: string | null = null;
  if (layout.positions && !streamed) {
    positionsDtype = layout.positions.dtype.name;
    points = toFloat32(numbersOf(archive.extract(layout.positions.entry), layout.positions.dtype));
  } else {
    positionsDtype = layout.positions?.dtype.name ?? null;
    points = new Float32Array(0);
  }
  let nonFinitePoints = streamed?.nonFinitePoints ?? 0;
  if (!streamed) nonFinitePoints = countNonFinitePoints(points);

  // Offsets.
  const offsets = new Uint32Array(nStreamlines + 1);
  let offsetsDtype: string | null = null;
  let storedOffsets = 0;
  if (layout.offsets) {
    const member = layout.offsets;
    offsetsDtype = member.dtype.name;
    const values = numbersOf(archive.extract(member.entry), member.dtype);
    storedOffsets = values.length;
    let previous = 0;
    for (let s = 0; s < values.length; s++) {
      const value = Number(values[s]!);
      if (s === 0 && value !== 0) fail('corrupt', `The first TRX offset is ${value}; streamline 0 must start at vertex 0.`);
      if (value < previous) fail('corrupt', `TRX offset ${s} (${value}) is smaller than offset ${s - 1} (${previous}); offsets must never decrease.`);
      if (value > nVertices) fail('corrupt', `TRX offset ${s} is ${value}, beyond the ${nVertices} vertices header.json declares (NB_VERTICES).`);
      offsets[s] = value;
      previous = value;
    }
    if (storedOffsets === nStreamlines + 1 && previous !== nVertices) {
      fail('corrupt', `The last TRX offset is ${previous}, but header.json declares ${nVertices} vertices (NB_VERTICES); they must be equal.`);
    }
    if (storedOffsets === nStreamlines && nStreamlines > 0 && nVertices > 0 && previous === nVertices) {
      // Read as the spec's form this would make the last streamline empty; far more likely the
      // offsets are trx-python's NB_STREAMLINES + 1 form and header.json counts one too many.
      fail(
        'corrupt',
        `"${member.entry.name}" holds ${storedOffsets} offsets ending at NB_VERTICES (${nVertices}), as if header.json's NB_STREAMLINES ` +
          `(${nStreamlines}) counted one streamline more than the file holds (${nStreamlines - 1}); fix NB_STREAMLINES.`,
      );
    }
  } else if (nStreamlines > 0 && nVertices > 0) {
    fail('corrupt', `The TRX archive has no offsets.<dtype> member, but header.json declares ${nStreamlines} streamlines.`);
  }
  if (nStreamlines === 0 && nVertices > 0) {
    fail('corrupt', `header.json declares ${nVertices} vertices (NB_VERTICES) but no streamlines (NB_STREAMLINES 0): the vertices belong to none.`);
  }
  offsets[nStreamlines] = nVertices;

  // dps, dpv, groups, dpg.
  const dps: Record<string, TrxArray> = {};
  const dpv: Record<string, TrxArray> = {};
  const groups: Record<string, Uint32Array> = {};
  const dpg: Record<string, Record<string, TrxArray>> = {};
  for (const member of layout.arrays.filter((m) => m.folder === 'groups')) {
    if (member.dtype.kind !== 'int' && member.dtype.kind !== 'uint') {
      fail('corrupt', `TRX group member "${member.entry.name}" is ${member.dtype.name}; group members are streamline indices and need an integer dtype (uint32).`);
    }
    const values = numbersOf(archive.extract(member.entry), member.dtype);
    const indices = values instanceof Uint32Array ? values : new Uint32Array(values.length);
    for (let i = 0; i < values.length; i++) {
      const value = Number(values[i]!);
      if (value < 0 || value >= nStreamlines) {
        fail('corrupt', `TRX group "${member.base}" lists streamline ${value} (entry ${i}), but there are ${nStreamlines} streamlines (valid indices 0 to ${nStreamlines - 1}).`);
      }
      indices[i] = value;
    }
    setField(groups, member.base, indices);
  }
  for (const member of layout.arrays.filter((m) => m.folder !== 'groups')) {
    const values = toFloat32(numbersOf(archive.extract(member.entry), member.dtype));
    const array: TrxArray = { components: member.columns, values, dtype: member.dtype.name };
    if (member.folder === 'dps') setField(dps, member.base, array);
    else if (member.folder === 'dpv') setField(dpv, member.base, array);
    else {
      if (!Object.prototype.hasOwnProperty.call(dpg, member.group!)) setField(dpg, member.group!, {});
      setField(dpg[member.group!]!, member.base, array);
    }
  }

  const out: Record<string, unknown> = {};
  for (const [key, value] of Object.entries(header)) setField(out, key, value);
  const fields: Record<string, unknown> = {
    format: 'trx',
    positions_dtype: positionsDtype,
    offsets_dtype: offsetsDtype,
    offsets_stored: storedOffsets,
    offsets_layout: storedOffsets === nStreamlines ? 'NB_STREAMLINES (spec; NB_VERTICES appended)' : 'NB_STREAMLINES + 1 (trx-python)',
    nb_streamlines: nStreamlines,
    nonFinitePoints,
    zipRootFolder: layout.rootFolder,
    zip: entries.map((e) => ({
      name: e.name,
      compression: e.method === METHOD_STORED ? 'stored' : e.method === METHOD_DEFLATE ? 'deflated' : `method ${e.method}`,
      compress_type: e.method,
      file_size: e.size,
      compress_size: e.compressedSize,
      crc32: hex32(e.crc32),
      local_header_offset: e.localHeaderOffset,
    })),
    skippedMembers: layout.skipped,
  };
  for (const [key, value] of Object.entries(fields)) setField(out, key, value);

  const tractogram: TrxTractogram = { points, offsets, header: out, dps, dpv, groups, dpg };
  if (Object.keys(dpv).length > 0) tractogram.dataPerPoint = dpv;
  if (Object.keys(dps).length > 0) tractogram.dataPerStreamline = dps;
  return tractogram;
}

/** Points (x, y, z triplets) with at least one NaN or infinite coordinate. */
export function countNonFinitePoints(points: Float32Array): number {
  let count = 0;
  for (let p = 0; p < points.length; p += 3) {
    const x = points[p]!;
    const y = points[p + 1]!;
    const z = points[p + 2]!;
    // v - v is 0 for finite v and NaN for NaN/Inf.
    if (x - x !== 0 || y - y !== 0 || z - z !== 0) count++;
  }
  return count;
}

/** Every member's element count against header.json's counts (trx-python's checks, before any copy). */
function checkMemberSizes(layout: Layout, nStreamlines: number, nVertices: number): void {
  const count = (m: ArrayMember) => m.entry.size / m.dtype.bytes;
  const { positions, offsets } = layout;
  if (positions) {
    if (positions.columns !== COORDS_PER_POINT) {
      fail('corrupt', `TRX member "${positions.entry.name}" has ${positions.columns} columns; positions need 3 (positions.3.<dtype>).`);
    }
    if (count(positions) !== nVertices * COORDS_PER_POINT) {
      fail(
        'corrupt',
        `header.json declares ${nVertices} vertices (NB_VERTICES), but "${positions.entry.name}" holds ${count(positions) / COORDS_PER_POINT} ` +
          `(${positions.entry.size} bytes): the header and the positions disagree.`,
      );
    }
  } else if (nVertices > 0) {
    fail('corrupt', `The TRX archive has no positions.3.<dtype> member, but header.json declares ${nVertices} vertices.`);
  }
  if (offsets) {
    if (offsets.columns !== 1) fail('corrupt', `TRX member "${offsets.entry.name}" has ${offsets.columns} columns; offsets have 1.`);
    if (offsets.dtype.kind !== 'int' && offsets.dtype.kind !== 'uint') {
      fail('corrupt', `TRX member "${offsets.entry.name}" is ${offsets.dtype.name}; offsets need an integer dtype (uint32 or uint64).`);
    }
    const n = count(offsets);
    if (n !== nStreamlines + 1 && n !== nStreamlines) {
      fail(
        'corrupt',
        `header.json declares ${nStreamlines} streamlines (NB_STREAMLINES), so "${offsets.entry.name}" should hold ${nStreamlines + 1} offsets, but it holds ${n}.`,
      );
    }
  }
  for (const member of layout.arrays) {
    const n = count(member);
    const name = member.entry.name;
    if (member.folder === 'dps' && n !== nStreamlines * member.columns) {
      fail('corrupt', `TRX member "${name}" holds ${n} values; as data per streamline with ${member.columns} column(s) it needs ${nStreamlines} x ${member.columns}.`);
    }
    if (member.folder === 'dpv' && n !== nVertices * member.columns) {
      fail('corrupt', `TRX member "${name}" holds ${n} values; as data per vertex with ${member.columns} column(s) it needs ${nVertices} x ${member.columns}.`);
    }
    if (member.folder === 'dpg' && n !== member.columns) {
      fail('corrupt', `TRX member "${name}" holds ${n} values; as data per group with ${member.columns} column(s) it needs ${member.columns}.`);
    }
    if (member.folder === 'groups' && member.columns !== 1) {
      fail('corrupt', `TRX group member "${name}" has ${member.columns} columns; a group is one column of streamline indices.`);
    }
  }
}
