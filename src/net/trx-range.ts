// A TRX file read by byte ranges (src/net/range-reader.ts): the central directory from the tail,
// then header.json, the offsets, dps, groups and dpg (each member's local header read for where its
// data start), then the positions by streamline ranges: all of them in chunks, or only those of a
// selection (streamline indices or group names), neighbours joined into one request. parseTrx's
// checks run on the directory and the members read (trxFromDirectory). A server without Range, or a
// deflated positions member, falls back to one streamed download (streamTractogram), and the
// selection is then taken from the whole file: the same result either way.
import { concatChunks } from '../loaders/concat.js';
import { LoaderError, type LoaderOptions } from '../loaders/errors.js';
import { selectStreamlines } from '../loaders/select.js';
import { TractogramAssembler } from '../loaders/stream/assemble.js';
import { streamTractogram } from '../loaders/stream/stream-tractogram.js';
import type { StreamlineBatch, TrxStreamEnd } from '../loaders/stream/types.js';
import { FORMAT, classify, countNonFinitePoints, numbersOf, toFloat32, trxFromDirectory } from '../loaders/trx.js';
import type { TrxArray, TrxTractogram } from '../loaders/types.js';
import {
  LOCAL_HEADER_BYTES,
  METHOD_STORED,
  dataOffsetOf,
  extract,
  localHeaderLength,
  locateCentralDirectory,
  parseDirectoryEntries,
  type ZipEntry,
} from '../loaders/zip.js';
import { HttpRangeSource, coalesceRanges, inOrder, type HttpRangeOptions, type RangeSource } from './range-reader.js';

/** Gap between two wanted ranges below which they are fetched as one (bytes). */
export const DEFAULT_GAP_BYTES = 64 * 1024;
/** Largest positions request (bytes): progress and batches come at least this often. */
export const DEFAULT_CHUNK_BYTES = 4 * 2 ** 20;
/** Requests in flight at once. */
export const DEFAULT_CONCURRENCY = 4;
/** Bytes read past a local header's fixed part for its name and extra field (more is read when needed). */
const LOCAL_HEADER_SLACK_BYTES = 512;

export interface TrxSelection {
  /** Streamline indices (any order, repeats allowed: read once, returned in ascending order). */
  streamlines?: ArrayLike<number>;
  /** Group names: their streamlines are added to the selection. */
  groups?: readonly string[];
}

export interface TrxRangeOptions extends LoaderOptions {
  selection?: TrxSelection;
  /** Each batch of streamlines as its bytes arrive (in ascending streamline order). */
  onBatch?: (batch: StreamlineBatch) => void;
  /** Bytes of the file received so far, after each request. */
  onProgress?: (bytesFetched: number, streamlines: number) => void;
  gapBytes?: number;
  chunkBytes?: number;
  concurrency?: number;
  signal?: AbortSignal;
}

export interface TrxRangeResult {
  /**
   * The streamlines read (all, or the selection in ascending order) with their dps rows and groups
   * renumbered as selectStreamlines does; dpv is not read by ranges (empty), see `skipped`.
   */
  tractogram: TrxTractogram;
  /** File indices of the streamlines returned. */
  selection: Uint32Array | null;
  via: 'ranges' | 'download';
  /** Why it was one download, when it was. */
  reason?: string;
  /** Streamlines in the file. */
  fileStreamlines: number;
  fileBytes: number;
  bytesFetched: number;
  requests: number;
  /** Members not read by ranges (dpv/...). */
  skipped: string[];
}

/** The streamline indices a selection names, sorted and unique (checked against the count). */
function selectedIndices(selection: TrxSelection, groups: Record<string, Uint32Array>, count: number): Uint32Array {
  const set = new Set<number>();
  for (const name of selection.groups ?? []) {
    const members = Object.prototype.hasOwnProperty.call(groups, name) ? groups[name] : undefined;
    if (!members) throw new LoaderError('mismatch', `The TRX file has no group "${name}" (it has ${Object.keys(groups).join(', ') || 'none'}).`);
    for (const s of members) set.add(s);
  }
  for (const s of Array.from(selection.streamlines ?? [])) {
    if (!Number.isInteger(s) || s < 0 || s >= count) throw new LoaderError('mismatch', `Streamline ${s} is not one of the file's ${count} streamlines.`);
    set.add(s);
  }
  return Uint32Array.from([...set].sort((a, b) => a - b));
}

/** dps rows and groups of `trx` for `indices` (ascending), as selectStreamlines renumbers them. */
function selectRows(trx: TrxTractogram, indices: Uint32Array): Pick<TrxTractogram, 'dps' | 'groups'> {
  const dps: Record<string, TrxArray> = {};
  for (const [name, array] of Object.entries(trx.dps)) {
    const c = array.components;
    const values = new Float32Array(indices.length * c);
    indices.forEach((s, i) => values.set(array.values.subarray(s * c, (s + 1) * c), i * c));
    dps[name] = { ...array, values };
  }
  const position = new Map<number, number>();
  indices.forEach((s, i) => position.set(s, i));
  const groups: Record<string, Uint32Array> = {};
  for (const [name, members] of Object.entries(trx.groups)) {
    groups[name] = Uint32Array.from(Array.from(members).filter((s) => position.has(s)).map((s) => position.get(s)!));
  }
  return { dps, groups };
}

/** Reads a TRX at `url` by ranges (or one download when the server cannot serve ranges). */
export async function readTrxUrl(url: string, options: TrxRangeOptions & HttpRangeOptions = {}): Promise<TrxRangeResult> {
  const opened = await HttpRangeSource.open(url, options);
  if (opened.kind === 'whole-file') {
    const body = opened.response.body;
    let fetched = 0;
    const counted = (async function* () {
      if (!body) {
        const bytes = new Uint8Array(await opened.response.arrayBuffer());
        fetched += bytes.length;
        yield bytes;
        return;
      }
      const reader = body.getReader();
      for (;;) {
        const { done, value } = await reader.read();
        if (done) return;
        fetched += value.length;
        options.onProgress?.(fetched, 0);
        yield value;
      }
    })();
    return downloadFallback(counted, options, opened.reason, () => fetched);
  }
  return readTrxRanges(opened.source, opened.tail, opened.tailStart, options);
}

/** One streamed download: streamTractogram on the whole file, then the selection taken from it. */
async function downloadFallback(chunks: AsyncIterable<Uint8Array> | Iterable<Uint8Array>, options: TrxRangeOptions, reason: string, fetched: () => number): Promise<TrxRangeResult> {
  const assembler = new TractogramAssembler();
  const selecting = options.selection !== undefined;
  const streamed = await streamTractogram(chunks, {
    ...(options.maxBytes !== undefined ? { maxBytes: options.maxBytes } : {}),
    ...(options.signal ? { signal: options.signal } : {}),
    onBatch: (batch) => {
      assembler.add(batch);
      if (!selecting) options.onBatch?.(batch);
    },
  });
  if (streamed.format !== 'trx') throw new LoaderError('bad-magic', 'The file is not a TRX file (a zip archive).');
  const end = streamed.end as TrxStreamEnd;
  const whole = assembler.finish(end) as TrxTractogram;
  let tractogram = whole;
  let selection: Uint32Array | null = null;
  if (options.selection) {
    selection = selectedIndices(options.selection, end.groups, end.streamlines);
    tractogram = { ...selectStreamlines(whole, selection), dpv: {}, dpg: whole.dpg };
    delete tractogram.dataPerPoint;
    const rows = selectRows(whole, selection);
    tractogram.dps = rows.dps;
    tractogram.groups = rows.groups;
    if (Object.keys(rows.dps).length > 0) tractogram.dataPerStreamline = rows.dps;
    else delete tractogram.dataPerStreamline;
    options.onBatch?.({ firstStreamline: 0, points: tractogram.points, offsets: tractogram.offsets, sourceStreamlines: selection });
  } else {
    tractogram = { ...whole, dpv: {} };
    delete tractogram.dataPerPoint;
  }
  return { tractogram, selection, via: 'download', reason, fileStreamlines: end.streamlines, fileBytes: fetched(), bytesFetched: fetched(), requests: 1, skipped: Object.keys(end.dpv).map((n) => `dpv/${n}`) };
}

/** Reads the TRX of `source` by ranges; `tail` holds its bytes from `tailStart` to the end. */
export async function readTrxRanges(source: RangeSource, tail: Uint8Array, tailStart: number, options: TrxRangeOptions = {}): Promise<TrxRangeResult> {
  const { signal } = options;
  const progress = (streamlines: number) => options.onProgress?.(source.bytesFetched, streamlines);
  // 1. The directory (fetch what of it the tail does not hold).
  const location = locateCentralDirectory(tail, FORMAT, tailStart);
  let directory: Uint8Array;
  if (location.offset >= tailStart) directory = tail.subarray(location.offset - tailStart, location.offset - tailStart + location.bytes);
  else {
    const before = await source.read(location.offset, tailStart, signal);
    directory = concatChunks([before, tail.subarray(0, location.offset + location.bytes - tailStart)]);
  }
  const entries = parseDirectoryEntries(directory, location.count, location.offset, FORMAT);
  const layout = classify(entries);
  const positions = layout.positions;
  if (positions && positions.entry.method !== METHOD_STORED) {
    // A deflated member cannot be read in parts: one download of the whole file.
    const whole = await source.read(0, source.size, signal);
    const result = await downloadFallback([whole], options, 'the positions are deflated (a compressed member cannot be read in parts)', () => source.bytesFetched);
    return { ...result, requests: source.requests, fileBytes: source.size };
  }
  // 2. Local headers and data of the small members; the positions' local header only.
  const dpv = layout.arrays.filter((m) => m.folder === 'dpv').map((m) => m.entry);
  const small = entries.filter((e) => e !== positions?.entry && !dpv.includes(e) && !e.name.endsWith('/'));
  const wanted = [...small.map((entry) => ({ entry, data: true })), ...(positions ? [{ entry: positions.entry, data: false }] : [])];
  const members = new Map<ZipEntry, Uint8Array>();
  const localSpan = (entry: ZipEntry, data: boolean) => ({
    start: entry.localHeaderOffset,
    end: Math.min(source.size, entry.localHeaderOffset + LOCAL_HEADER_BYTES + entry.name.length * 4 + LOCAL_HEADER_SLACK_BYTES + (data ? entry.compressedSize : 0)),
  });
  const ranges = coalesceRanges(wanted.map(({ entry, data }) => ({ ...localSpan(entry, data), item: { entry, data } })), options.gapBytes ?? DEFAULT_GAP_BYTES);
  await inOrder(
    ranges,
    options.concurrency ?? DEFAULT_CONCURRENCY,
    (range) => source.read(range.start, range.end, signal),
    (bytes, index) => {
      const range = ranges[index]!;
      for (const part of range.parts) members.set(part.item.entry, bytes.subarray(part.start - range.start, part.end - range.start));
    },
  );
  // A local header longer than guessed (a long extra field): read that member again, whole.
  for (const { entry, data } of wanted) {
    let bytes = members.get(entry)!;
    if (bytes.length >= LOCAL_HEADER_BYTES) {
      const need = localHeaderLength(bytes.subarray(0, LOCAL_HEADER_BYTES)) + (data ? entry.compressedSize : 0);
      if (need > bytes.length && entry.localHeaderOffset + need <= source.size) {
        bytes = await source.read(entry.localHeaderOffset, entry.localHeaderOffset + need, signal);
        members.set(entry, bytes);
      }
    }
  }
  progress(0);
  const local = (entry: ZipEntry) => members.get(entry)!;
  const archive = {
    locate: (entry: ZipEntry) => {
      const bytes = local(entry);
      if (entry === positions?.entry) {
        // Only its header was read: check it, and that its data fit in the file.
        const start = dataOffsetOf(bytes, { ...entry, localHeaderOffset: 0, compressedSize: 0 }, FORMAT);
        if (entry.localHeaderOffset + start + entry.compressedSize > source.size) {
          throw new LoaderError('truncated', `TRX member "${entry.name}" runs past the end of the ${source.size}-byte file: the file is truncated.`);
        }
        return;
      }
      dataOffsetOf(bytes, { ...entry, localHeaderOffset: 0 }, FORMAT);
    },
    extract: (entry: ZipEntry) => extract(local(entry), { ...entry, localHeaderOffset: 0 }, FORMAT),
  };
  // 3. parseTrx's checks on everything but dpv (not read) and the positions (read below).
  const trx = trxFromDirectory(
    entries.filter((e) => !dpv.includes(e)),
    archive,
    options,
    { nonFinitePoints: 0 },
  );
  const count = trx.offsets.length - 1;
  const selection = options.selection ? selectedIndices(options.selection, trx.groups, count) : null;
  const streamlines = selection ?? Uint32Array.from({ length: count }, (_, i) => i);
  // 4. The positions of the streamlines wanted, by ranges.
  const dtype = positions?.dtype;
  const vertexBytes = 3 * (dtype?.bytes ?? 4);
  const dataStart = positions ? positions.entry.localHeaderOffset + localHeaderLength(local(positions.entry).subarray(0, LOCAL_HEADER_BYTES)) : 0;
  const chunkBytes = options.chunkBytes ?? DEFAULT_CHUNK_BYTES;
  const parts: { start: number; end: number; item: number }[] = [];
  for (const s of streamlines) parts.push({ start: dataStart + trx.offsets[s]! * vertexBytes, end: dataStart + trx.offsets[s + 1]! * vertexBytes, item: s });
  const positionRanges = coalesceRanges(parts, options.gapBytes ?? DEFAULT_GAP_BYTES, chunkBytes);
  const totalPoints = streamlines.reduce((n, s) => n + trx.offsets[s + 1]! - trx.offsets[s]!, 0);
  const points = new Float32Array(3 * totalPoints);
  const offsets = new Uint32Array(streamlines.length + 1);
  let written = 0;
  let done = 0;
  let nonFinitePoints = 0;
  // Streamlines with no points are in no range: they are closed as the ranges after them arrive.
  const closeEmptyUpTo = (limit: number) => {
    while (done < limit && trx.offsets[streamlines[done]! + 1] === trx.offsets[streamlines[done]!]) offsets[++done] = written;
  };
  await inOrder(
    positionRanges,
    options.concurrency ?? DEFAULT_CONCURRENCY,
    (range) => source.read(range.start, range.end, signal),
    (bytes, index) => {
      const range = positionRanges[index]!;
      const first = done;
      const batchStart = written;
      for (const part of range.parts) {
        while (done < streamlines.length && streamlines[done] !== part.item) {
          if (trx.offsets[streamlines[done]! + 1] !== trx.offsets[streamlines[done]!]) break;
          offsets[++done] = written;
        }
        const copy = new Uint8Array(part.end - part.start);
        copy.set(bytes.subarray(part.start - range.start, part.end - range.start));
        const values = toFloat32(numbersOf(copy, dtype!));
        points.set(values, 3 * written);
        nonFinitePoints += countNonFinitePoints(values);
        written += values.length / 3;
        offsets[++done] = written;
      }
      const batchOffsets = offsets.slice(first, done + 1).map((o) => o - batchStart);
      options.onBatch?.({
        firstStreamline: first,
        points: points.slice(3 * batchStart, 3 * written),
        offsets: batchOffsets,
        ...(selection ? { sourceStreamlines: streamlines.slice(first, done) } : {}),
      });
      progress(done);
    },
  );
  closeEmptyUpTo(streamlines.length);
  if (done !== streamlines.length) throw new Error(`internal: ${done} of ${streamlines.length} streamlines read`);
  const header = { ...trx.header, nonFinitePoints };
  const rows = selection ? selectRows(trx, selection) : { dps: trx.dps, groups: trx.groups };
  const tractogram: TrxTractogram = { points, offsets, header, dps: rows.dps, dpv: {}, groups: rows.groups, dpg: trx.dpg };
  if (Object.keys(rows.dps).length > 0) tractogram.dataPerStreamline = rows.dps;
  return {
    tractogram,
    selection,
    via: 'ranges',
    fileStreamlines: count,
    fileBytes: source.size,
    bytesFetched: source.bytesFetched,
    requests: source.requests,
    skipped: dpv.map((e) => e.name),
  };
}

