/**
 * A zip reader for formats that are zips of raw arrays (TRX): the central directory as the index
 * (as Python's zipfile), Zip64 records, stored and deflate members with their sizes and CRC-32
 * checked. `format` names the file kind in messages ("TRX"). Every size is checked by the caller
 * before `extract` allocates; a deflated member that inflates to more than its declared size is
 * 'corrupt', so a zip bomb never allocates past its declared (capped) size.
 */
import { inflateSync } from 'fflate';
import { LoaderError } from './errors.js';

/** Zip record signatures (little-endian uint32). */
export const SIG_LOCAL = 0x04034b50;
export const SIG_CENTRAL = 0x02014b50;
export const SIG_END = 0x06054b50;
export const SIG_ZIP64_END = 0x06064b50;
const SIG_ZIP64_LOCATOR = 0x07064b50;
/** Fixed sizes of the zip records, bytes. */
export const LOCAL_HEADER_BYTES = 30;
const CENTRAL_HEADER_BYTES = 46;
export const END_RECORD_BYTES = 22;
const ZIP64_LOCATOR_BYTES = 20;
const ZIP64_END_BYTES = 56;
/** Longest zip comment, so the end record is within this many bytes of the end. */
const MAX_ZIP_COMMENT_BYTES = 0xffff;
/** Extra-field id of the Zip64 sizes. */
const ZIP64_EXTRA_ID = 0x0001;
/** General-purpose flag bit 0: the member is encrypted. */
const FLAG_ENCRYPTED = 0x0001;
/** General-purpose flag bit 3: sizes and CRC follow the data (a data descriptor), the local header has zeros. */
export const FLAG_DATA_DESCRIPTOR = 0x0008;
/** Longest zip comment, so the end record is within this many bytes of the end (exported for tail reads). */
export const MAX_END_RECORD_SEARCH_BYTES = 0xffff + 22;
export const METHOD_STORED = 0;
export const METHOD_DEFLATE = 8;
/** Names of other zip compression methods, for messages. */
const METHOD_NAMES: ReadonlyMap<number, string> = new Map([
  [9, 'Deflate64'],
  [12, 'bzip2'],
  [14, 'LZMA'],
  [93, 'Zstandard'],
  [95, 'xz'],
]);
function fail(code: 'truncated' | 'unsupported' | 'corrupt', message: string): never {
  throw new LoaderError(code, message);
}

/** One member as the central directory describes it. */
export interface ZipEntry {
  name: string;
  method: number;
  flags: number;
  crc32: number;
  compressedSize: number;
  size: number;
  localHeaderOffset: number;
}

/** Where the central directory is, as the end-of-central-directory record (or its Zip64 form) says; offsets from the file's start. */
export interface DirectoryLocation {
  /** Entries in the directory. */
  count: number;
  /** File offset and length of the directory, bytes. */
  offset: number;
  bytes: number;
  /** File offset of the first record after the directory (the Zip64 end record or the end record): the directory must end by then. */
  limit: number;
}

/**
 * Finds the end-of-central-directory record in `bytes`, which hold the file from byte `fileOffset`
 * to its end (the whole file, or its tail when read by ranges), and returns where the directory is.
 * The end record (and the Zip64 records it points to) must lie in `bytes`.
 */
export function locateCentralDirectory(bytes: Uint8Array, format: string, fileOffset = 0): DirectoryLocation {
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  const length = bytes.length;
  let end = -1;
  const lowest = Math.max(0, length - END_RECORD_BYTES - MAX_ZIP_COMMENT_BYTES);
  for (let p = length - END_RECORD_BYTES; p >= lowest; p--) {
    if (view.getUint32(p, true) === SIG_END && p + END_RECORD_BYTES + view.getUint16(p + 20, true) <= length) {
      end = p;
      break;
    }
  }
  if (end < 0) {
    fail('truncated', `The ${format} file starts like a zip but has no end-of-central-directory record (${fileOffset + length} bytes): the file is truncated or not a complete zip.`);
  }
  const disk = view.getUint16(end + 4, true);
  const directoryDisk = view.getUint16(end + 6, true);
  let count = view.getUint16(end + 10, true);
  let directoryBytes = view.getUint32(end + 12, true);
  let directoryOffset = view.getUint32(end + 16, true);
  let directoryLimit = fileOffset + end;
  if (count === 0xffff || directoryBytes === 0xffffffff || directoryOffset === 0xffffffff) {
    const locator = end - ZIP64_LOCATOR_BYTES;
    if (locator >= 0 && view.getUint32(locator, true) === SIG_ZIP64_LOCATOR) {
      const record = Number(view.getBigUint64(locator + 8, true)) - fileOffset;
      if (!(record >= 0 && record + ZIP64_END_BYTES <= locator) || view.getUint32(record, true) !== SIG_ZIP64_END) {
        fail('corrupt', `The ${format} zip has a Zip64 locator that does not point at a Zip64 end record: the zip is damaged.`);
      }
      count = Number(view.getBigUint64(record + 32, true));
      directoryBytes = Number(view.getBigUint64(record + 40, true));
      directoryOffset = Number(view.getBigUint64(record + 48, true));
      directoryLimit = fileOffset + record;
    }
  }
  if ((disk !== 0 && disk !== 0xffff) || (directoryDisk !== 0 && directoryDisk !== 0xffff)) {
    fail('unsupported', `The ${format} file is one part of a multi-disk (split) zip; join the parts into one zip first.`);
  }
  if (!(directoryOffset + directoryBytes <= directoryLimit) || count * CENTRAL_HEADER_BYTES > directoryBytes) {
    fail(
      'corrupt',
      `The ${format} zip's central directory (${count} entries, ${directoryBytes} bytes at byte ${directoryOffset}) does not fit before its end record at byte ${directoryLimit}: the zip is damaged.`,
    );
  }
  return { count, offset: directoryOffset, bytes: directoryBytes, limit: directoryLimit };
}

/** The central directory's entries, found from the end-of-central-directory record (`bytes`: the file from `fileOffset` on). */
export function readCentralDirectory(bytes: Uint8Array, format: string, fileOffset = 0): ZipEntry[] {
  const location = locateCentralDirectory(bytes, format, fileOffset);
  const at = location.offset - fileOffset;
  if (at < 0) {
    fail('corrupt', `The ${format} zip's central directory starts at byte ${location.offset}, before the end of the file data read (byte ${fileOffset}): the zip is damaged.`);
  }
  return parseDirectoryEntries(bytes.subarray(at, at + location.bytes), location.count, location.offset, format);
}

/** The `count` entries of a central directory whose `directory` bytes start at file offset `directoryOffset` (for messages). */
export function parseDirectoryEntries(directory: Uint8Array, count: number, directoryOffset: number, format: string): ZipEntry[] {
  const view = new DataView(directory.buffer, directory.byteOffset, directory.byteLength);
  const decoder = new TextDecoder('utf-8');
  const entries: ZipEntry[] = [];
  let p = 0;
  const directoryEnd = directory.length;
  for (let k = 0; k < count; k++) {
    if (p + CENTRAL_HEADER_BYTES > directoryEnd || view.getUint32(p, true) !== SIG_CENTRAL) {
      fail('corrupt', `The ${format} zip's central directory entry ${k} (byte ${directoryOffset + p}) is damaged.`);
    }
    const nameBytes = view.getUint16(p + 28, true);
    const extraBytes = view.getUint16(p + 30, true);
    const commentBytes = view.getUint16(p + 32, true);
    const next = p + CENTRAL_HEADER_BYTES + nameBytes + extraBytes + commentBytes;
    if (next > directoryEnd) fail('corrupt', `The ${format} zip's central directory entry ${k} (byte ${directoryOffset + p}) runs past the directory: the zip is damaged.`);
    const entry: ZipEntry = {
      name: decoder.decode(directory.subarray(p + CENTRAL_HEADER_BYTES, p + CENTRAL_HEADER_BYTES + nameBytes)),
      flags: view.getUint16(p + 8, true),
      method: view.getUint16(p + 10, true),
      crc32: view.getUint32(p + 16, true),
      compressedSize: view.getUint32(p + 20, true),
      size: view.getUint32(p + 24, true),
      localHeaderOffset: view.getUint32(p + 42, true),
    };
    readZip64Extra(view, p + CENTRAL_HEADER_BYTES + nameBytes, extraBytes, entry, format);
    entries.push(entry);
    p = next;
  }
  return entries;
}

/** Replaces the 0xffffffff size/offset fields of `entry` by their Zip64 extra-field values. */
function readZip64Extra(view: DataView, start: number, length: number, entry: ZipEntry, format: string): void {
  const wanted = [entry.size, entry.compressedSize, entry.localHeaderOffset].some((v) => v === 0xffffffff);
  if (!wanted) return;
  for (let p = start; p + 4 <= start + length; ) {
    const id = view.getUint16(p, true);
    const size = view.getUint16(p + 2, true);
    if (id === ZIP64_EXTRA_ID) {
      let q = p + 4;
      const take = () => {
        if (q + 8 > p + 4 + size) fail('corrupt', `The Zip64 sizes of ${format} member "${entry.name}" are missing from its extra field: the zip is damaged.`);
        const value = Number(view.getBigUint64(q, true));
        q += 8;
        return value;
      };
      if (entry.size === 0xffffffff) entry.size = take();
      if (entry.compressedSize === 0xffffffff) entry.compressedSize = take();
      if (entry.localHeaderOffset === 0xffffffff) entry.localHeaderOffset = take();
      return;
    }
    p += 4 + size;
  }
  fail('corrupt', `${format} member "${entry.name}" needs Zip64 sizes but has no Zip64 extra field: the zip is damaged.`);
}

/** Where `entry`'s stored bytes start, from its local header; checks they are all in the file. */
export function dataOffsetOf(bytes: Uint8Array, entry: ZipEntry, format: string): number {
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  const at = entry.localHeaderOffset;
  if (at + LOCAL_HEADER_BYTES > bytes.length) {
    fail('truncated', `The ${format} file ends before the local header of member "${entry.name}" (byte ${at}): the file is truncated.`);
  }
  if (view.getUint32(at, true) !== SIG_LOCAL) {
    fail('corrupt', `The ${format} zip's member "${entry.name}" has no local header at byte ${at}, where the central directory puts it: the zip is damaged.`);
  }
  const start = at + LOCAL_HEADER_BYTES + view.getUint16(at + 26, true) + view.getUint16(at + 28, true);
  if (start + entry.compressedSize > bytes.length) {
    fail(
      'truncated',
      `${format} member "${entry.name}" needs ${entry.compressedSize} bytes from byte ${start}, but the file ends at byte ${bytes.length}: the file is truncated.`,
    );
  }
  return start;
}

/** Throws 'unsupported' for encrypted members and compression methods other than stored and deflate. */
export function checkReadable(entry: ZipEntry, format: string): void {
  if (entry.flags & FLAG_ENCRYPTED) fail('unsupported', `${format} member "${entry.name}" is encrypted; decrypt the archive first.`);
  if (entry.method !== METHOD_STORED && entry.method !== METHOD_DEFLATE) {
    const name = METHOD_NAMES.get(entry.method);
    fail(
      'unsupported',
      `${format} member "${entry.name}" uses zip compression method ${entry.method}${name ? ` (${name})` : ''}; only stored and deflate members can be read. ` +
        `Re-zip the ${format} with plain deflate or without compression.`,
    );
  }
}

/** `entry`'s uncompressed bytes in a fresh buffer (offset 0, so any typed view is aligned), CRC-checked. */
export function extract(bytes: Uint8Array, entry: ZipEntry, format: string): Uint8Array {
  const start = dataOffsetOf(bytes, entry, format);
  const stored = bytes.subarray(start, start + entry.compressedSize);
  let out: Uint8Array;
  if (entry.method === METHOD_STORED) {
    if (entry.compressedSize !== entry.size) {
      fail('corrupt', `${format} member "${entry.name}" is stored (not compressed) but its sizes differ (${entry.compressedSize} vs ${entry.size} bytes): the zip is damaged.`);
    }
    out = new Uint8Array(entry.size);
    out.set(stored);
  } else {
    // One spare byte: a stream that fills it inflates to more than the directory declares.
    let inflated: Uint8Array;
    try {
      inflated = inflateSync(stored, { out: new Uint8Array(entry.size + 1) });
    } catch (error) {
      const message = error instanceof Error ? error.message : String(error);
      if (/unexpected EOF/i.test(message)) {
        fail('truncated', `${format} member "${entry.name}" is deflate-compressed but its compressed data end early (${message}): the file is truncated or damaged.`);
      }
      fail('corrupt', `${format} member "${entry.name}" is deflate-compressed but could not be inflated (${message}): the file is damaged.`);
    }
    if (inflated.length !== entry.size) {
      fail(
        'corrupt',
        `${format} member "${entry.name}" inflates to ${inflated.length > entry.size ? `more than ${entry.size}` : inflated.length} bytes, but the zip directory declares ${entry.size}: the zip is damaged.`,
      );
    }
    out = inflated;
  }
  const actual = crc32(out);
  if (actual !== entry.crc32) {
    fail(
      'corrupt',
      `${format} member "${entry.name}" fails its CRC-32 check (${hex32(actual)}, the zip says ${hex32(entry.crc32)}): the file is damaged.`,
    );
  }
  return out;
}

/** A member's local header: what it says, and where its data start (a file offset). */
export interface LocalHeader {
  name: string;
  flags: number;
  method: number;
  crc32: number;
  compressedSize: number;
  size: number;
  /** Bytes of the local header with its name and extra field. */
  headerBytes: number;
}

/**
 * The local header at the start of `bytes` (which must hold LOCAL_HEADER_BYTES plus the name and
 * extra field: see localHeaderLength), with Zip64 sizes from its extra field. `at` names the file
 * offset in messages.
 */
export function readLocalHeader(bytes: Uint8Array, at: number, format: string): LocalHeader {
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  if (view.getUint32(0, true) !== SIG_LOCAL) {
    fail('corrupt', `The ${format} zip has no local header at byte ${at}: the zip is damaged.`);
  }
  const nameBytes = view.getUint16(26, true);
  const extraBytes = view.getUint16(28, true);
  const header: LocalHeader = {
    name: new TextDecoder('utf-8').decode(bytes.subarray(LOCAL_HEADER_BYTES, LOCAL_HEADER_BYTES + nameBytes)),
    flags: view.getUint16(6, true),
    method: view.getUint16(8, true),
    crc32: view.getUint32(14, true),
    compressedSize: view.getUint32(18, true),
    size: view.getUint32(22, true),
    headerBytes: LOCAL_HEADER_BYTES + nameBytes + extraBytes,
  };
  if (header.size === 0xffffffff || header.compressedSize === 0xffffffff) {
    // Zip64 local extra: uncompressed size, then compressed size (both present in a local header).
    for (let p = LOCAL_HEADER_BYTES + nameBytes; p + 4 <= header.headerBytes; ) {
      const id = view.getUint16(p, true);
      const size = view.getUint16(p + 2, true);
      if (id === ZIP64_EXTRA_ID && size >= 16) {
        header.size = Number(view.getBigUint64(p + 4, true));
        header.compressedSize = Number(view.getBigUint64(p + 12, true));
        break;
      }
      p += 4 + size;
    }
  }
  return header;
}

/** Bytes of the local header whose first LOCAL_HEADER_BYTES are `fixed`, with its name and extra field. */
export function localHeaderLength(fixed: Uint8Array): number {
  const view = new DataView(fixed.buffer, fixed.byteOffset, fixed.byteLength);
  return LOCAL_HEADER_BYTES + view.getUint16(26, true) + view.getUint16(28, true);
}

let crcTable: Uint32Array | null = null;

/** CRC-32 (zip / IEEE 802.3) of `data`. */
export function crc32(data: Uint8Array): number {
  return crc32Update(0, data);
}

/** The CRC-32 of the bytes whose CRC-32 is `crc`, followed by `data` (start with 0). */
export function crc32Update(crc: number, data: Uint8Array): number {
  if (crcTable === null) {
    crcTable = new Uint32Array(256);
    for (let n = 0; n < 256; n++) {
      let c = n;
      for (let k = 0; k < 8; k++) c = c & 1 ? 0xedb88320 ^ (c >>> 1) : c >>> 1;
      crcTable[n] = c >>> 0;
    }
  }
  const table = crcTable;
  let c = (crc ^ 0xffffffff) >>> 0;
  for (let i = 0; i < data.length; i++) c = table[(c ^ data[i]!) & 0xff]! ^ (c >>> 8);
  return (c ^ 0xffffffff) >>> 0;
}

export function hex32(value: number): string {
  return value.toString(16).padStart(8, '0');
}
