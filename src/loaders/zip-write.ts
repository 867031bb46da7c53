/**
 * A small zip writer for formats that are zips of raw arrays (TRX): one local header + data per
 * member, then the central directory and the end record, members stored or deflated (fflate), no
 * directory entries, as Python's zipfile writes them for trx-python. Every member gets the same
 * fixed time stamp (1980-01-01 00:00, the earliest zip time), so equal input gives equal bytes.
 * No Zip64: archives or members of 4 GiB and more, or more than 65535 members, are 'too-large'.
 */
import { deflateSync } from 'fflate';
import { LoaderError } from './errors.js';
import { crc32 } from './zip.js';

const SIG_LOCAL = 0x04034b50;
const SIG_CENTRAL = 0x02014b50;
const SIG_END = 0x06054b50;
const LOCAL_HEADER_BYTES = 30;
const CENTRAL_HEADER_BYTES = 46;
const END_RECORD_BYTES = 22;
const METHOD_STORED = 0;
const METHOD_DEFLATE = 8;
/** "Version needed to extract": 1.0 for stored, 2.0 for deflate. */
const VERSION_STORED = 10;
const VERSION_DEFLATE = 20;
/** "Version made by": Unix (3) in the high byte, zip 2.0, so the permissions below are read. */
const VERSION_MADE_BY = (3 << 8) | 20;
/** External attributes: a regular file, rw-r--r--, in the Unix high 16 bits. */
const EXTERNAL_ATTRIBUTES = (0o100644 << 16) >>> 0;
/** General-purpose flag bit 11: the name is UTF-8. */
const FLAG_UTF8 = 0x0800;
/** MS-DOS date of 1980-01-01 ((year - 1980) << 9 | month << 5 | day), time 00:00:00. */
const DOS_DATE = (1 << 5) | 1;
const DOS_TIME = 0;
/** Largest size or offset a zip without Zip64 records can hold. */
const MAX_ZIP32 = 0xffffffff;
const MAX_MEMBERS = 0xffff;
/** fflate's deflate level (zlib's default, as Python's zipfile uses). */
const DEFLATE_LEVEL = 6;

/** One file of the archive. */
export interface ZipMemberInput {
  name: string;
  data: Uint8Array;
}

/** How members are compressed. */
export type ZipCompression = 'stored' | 'deflate';

/** The zip archive of `members`, in the order given; `format` names the file kind in messages. */
export function writeZip(members: readonly ZipMemberInput[], compression: ZipCompression, format: string): Uint8Array {
  if (members.length > MAX_MEMBERS) throw new LoaderError('too-large', `A ${format} zip holds at most ${MAX_MEMBERS} members without Zip64; this one would have ${members.length}.`);
  const encoder = new TextEncoder();
  const method = compression === 'deflate' ? METHOD_DEFLATE : METHOD_STORED;
  const prepared = members.map((m) => {
    if (m.data.length > MAX_ZIP32) throw new LoaderError('too-large', `${format} member "${m.name}" has ${m.data.length} bytes; zips without Zip64 hold members below 4 GiB.`);
    const name = encoder.encode(m.name);
    const stored = method === METHOD_DEFLATE ? deflateSync(m.data, { level: DEFLATE_LEVEL }) : m.data;
    const flags = /[^\x00-\x7f]/.test(m.name) ? FLAG_UTF8 : 0;
    return { name, stored, size: m.data.length, crc: crc32(m.data), flags };
  });
  let localBytes = 0;
  let directoryBytes = 0;
  for (const m of prepared) {
    localBytes += LOCAL_HEADER_BYTES + m.name.length + m.stored.length;
    directoryBytes += CENTRAL_HEADER_BYTES + m.name.length;
  }
  if (localBytes + directoryBytes > MAX_ZIP32) {
    throw new LoaderError('too-large', `The ${format} zip would have ${localBytes + directoryBytes} bytes; zips without Zip64 stay below 4 GiB.`);
  }
  const out = new Uint8Array(localBytes + directoryBytes + END_RECORD_BYTES);
  const view = new DataView(out.buffer);
  const version = method === METHOD_DEFLATE ? VERSION_DEFLATE : VERSION_STORED;
  const localOffsets: number[] = [];
  let at = 0;
  for (const m of prepared) {
    localOffsets.push(at);
    view.setUint32(at, SIG_LOCAL, true);
    view.setUint16(at + 4, version, true);
    view.setUint16(at + 6, m.flags, true);
    view.setUint16(at + 8, method, true);
    view.setUint16(at + 10, DOS_TIME, true);
    view.setUint16(at + 12, DOS_DATE, true);
    view.setUint32(at + 14, m.crc, true);
    view.setUint32(at + 18, m.stored.length, true);
    view.setUint32(at + 22, m.size, true);
    view.setUint16(at + 26, m.name.length, true);
    view.setUint16(at + 28, 0, true);
    out.set(m.name, at + LOCAL_HEADER_BYTES);
    out.set(m.stored, at + LOCAL_HEADER_BYTES + m.name.length);
    at += LOCAL_HEADER_BYTES + m.name.length + m.stored.length;
  }
  const directoryStart = at;
  prepared.forEach((m, k) => {
    view.setUint32(at, SIG_CENTRAL, true);
    view.setUint16(at + 4, VERSION_MADE_BY, true);
    view.setUint16(at + 6, version, true);
    view.setUint16(at + 8, m.flags, true);
    view.setUint16(at + 10, method, true);
    view.setUint16(at + 12, DOS_TIME, true);
    view.setUint16(at + 14, DOS_DATE, true);
    view.setUint32(at + 16, m.crc, true);
    view.setUint32(at + 20, m.stored.length, true);
    view.setUint32(at + 24, m.size, true);
    view.setUint16(at + 28, m.name.length, true);
    // extra, comment, disk number, internal attributes: 0.
    view.setUint32(at + 38, EXTERNAL_ATTRIBUTES, true);
    view.setUint32(at + 42, localOffsets[k]!, true);
    out.set(m.name, at + CENTRAL_HEADER_BYTES);
    at += CENTRAL_HEADER_BYTES + m.name.length;
  });
  view.setUint32(at, SIG_END, true);
  view.setUint16(at + 8, prepared.length, true);
  view.setUint16(at + 10, prepared.length, true);
  view.setUint32(at + 12, at - directoryStart, true);
  view.setUint32(at + 16, directoryStart, true);
  return out;
}
