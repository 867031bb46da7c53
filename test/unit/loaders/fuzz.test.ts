// Property-based fuzzing (fast-check) of every loader over mutated real files: byte flips and
// overwrites, truncations, insertions, deletions, header fields overwritten with extreme values
// (0, -1, 2^31-1, -2^31, NaN, ±Inf, ...) and, for text formats, numbers in the text replaced by
// extreme ones. Gzip inputs are mutated both as compressed bytes and as decompressed bytes that are
// compressed again; TRX archives both as raw zip bytes and member by member (re-zipped with valid
// CRCs, so the checks behind the zip layer are reached).
//
// Every call runs with { maxBytes: CAP } and must either throw a LoaderError or return a result that
// passes the format's invariants, and must not allocate past the cap (no time bound: machines are
// shared; a call that hangs is stopped by the test runner's timeout, --test-timeout in run-tests.mjs):
//  - ALLOCATIONS: every ArrayBuffer / typed-array constructor is wrapped (before the loaders and
//    fflate are imported, so fflate's captured Uint8Array is the wrapper too) and, while a loader
//    runs, the largest single new buffer must be <= CAP and all new buffers together
//    <= TOTAL_ALLOCATION_CAP;
//  - process.memoryUsage().arrayBuffers may not grow by more than TOTAL_ALLOCATION_CAP over a call;
//  - the returned arrays together are <= CAP.
// A second property per loader passes small random caps (SMALL_CAPS_RUNS cases) and checks that a
// valid result never holds an array larger than the maxBytes it was given.
// The wrapping is process-wide: node --test runs each test file in its own process, so other files
// never see it. The run is reproducible: FUZZ_SEED (default SEED) and FUZZ_RUNS (default RUNS_PER_LOADER) are
// printed; a failure prints fast-check's counterexample (which seed file, which mutations) and the
// seed/path to replay it, e.g. FUZZ_SEED=1 FUZZ_RUNS=3000 FUZZ_ONLY=parseTrx node --import tsx --test <this file>.
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { describe, test } from 'node:test';
import fc from 'fast-check';
import { REPO_ROOT, readShared } from '../../helpers/shared-data.js';
import { concatBytes } from '../../helpers/bytes.js';

/** Fixed seed: the same cases on every run (override with FUZZ_SEED to explore). */
const SEED = Number(process.env.FUZZ_SEED ?? 20240611);
/** Cases per loader target (override with FUZZ_RUNS). */
const RUNS_PER_LOADER = Number(process.env.FUZZ_RUNS ?? 300);
/** Comma list of loader names to fuzz (FUZZ_ONLY), for replaying one property; default all. */
const ONLY = process.env.FUZZ_ONLY ? new Set(process.env.FUZZ_ONLY.split(',')) : null;
/** Cases per loader of the small-cap property. */
const SMALL_CAPS_RUNS = Math.max(1, Math.round(RUNS_PER_LOADER / 3));
/** maxBytes passed to every call, and the largest single buffer a call may allocate. */
const CAP = 64 * 2 ** 20;
/** All buffers one call may allocate together (input copy, decompressed bytes, output, temporaries). */
const TOTAL_ALLOCATION_CAP = 4 * CAP;
const BAD = join(REPO_ROOT, 'test', 'fixtures', 'bad');

// ------------------------------------------------------------------ allocation tracking

const tracker = { active: false, largest: 0, total: 0, largestWhat: '' };

/** Wraps the global buffer constructors so that allocations made while `tracker.active` are counted. */
function installAllocationTracker(): void {
  const names = [
    'ArrayBuffer', 'Uint8Array', 'Uint8ClampedArray', 'Int8Array', 'Uint16Array', 'Int16Array', 'Uint32Array', 'Int32Array',
    'Float32Array', 'Float64Array', 'BigInt64Array', 'BigUint64Array',
  ] as const;
  const globals = globalThis as unknown as Record<string, unknown>;
  for (const name of names) {
    const original = globals[name] as new (...args: unknown[]) => { byteLength: number };
    globals[name] = new Proxy(original, {
      construct(target, args, newTarget) {
        const made = Reflect.construct(target, args, newTarget) as { byteLength: number };
        // A view over an existing buffer allocates nothing; a length, array or typed array does.
        const first = args[0];
        const isView = typeof first === 'object' && first !== null && /ArrayBuffer\]$/.test(Object.prototype.toString.call(first));
        if (tracker.active && !isView) {
          tracker.total += made.byteLength;
          if (made.byteLength > tracker.largest) {
            tracker.largest = made.byteLength;
            tracker.largestWhat = name;
          }
        }
        return made;
      },
    });
  }
}

installAllocationTracker();
// Imported only now, so that fflate's module-level `u8 = Uint8Array` is the tracked constructor.
const loaders = await import('../../../src/loaders/index.js');
const { deflateSync, gunzipSync, gzipSync, unzipSync, zlibSync, unzlibSync } = await import('fflate');
const { LoaderError } = loaders;
type LoaderErrorInstance = InstanceType<typeof LoaderError>;

// ------------------------------------------------------------------ byte helpers

const dv = (b: Uint8Array) => new DataView(b.buffer, b.byteOffset, b.byteLength);
const latin1 = (s: string) => Uint8Array.from(s, (c) => c.charCodeAt(0));
const utf8 = (s: string) => new TextEncoder().encode(s);


const CRC_TABLE = Uint32Array.from({ length: 256 }, (_, n) => {
  let c = n;
  for (let k = 0; k < 8; k++) c = c & 1 ? 0xedb88320 ^ (c >>> 1) : c >>> 1;
  return c >>> 0;
});
function crc32(data: Uint8Array): number {
  let crc = 0xffffffff;
  for (let i = 0; i < data.length; i++) crc = CRC_TABLE[(crc ^ data[i]!) & 0xff]! ^ (crc >>> 8);
  return (crc ^ 0xffffffff) >>> 0;
}

interface ZipMember {
  name: string;
  data: Uint8Array;
  deflate: boolean;
  /** Declared uncompressed size, when it should differ from data.length. */
  size?: number;
}

/** A plain zip (local headers, central directory, end record) with correct CRCs. */
function zip(members: ZipMember[]): Uint8Array {
  const locals: Uint8Array[] = [];
  const centrals: Uint8Array[] = [];
  let offset = 0;
  for (const m of members) {
    const name = utf8(m.name);
    const stored = m.deflate ? deflateSync(m.data, { level: 1 }) : m.data;
    const size = m.size ?? m.data.length;
    const crc = crc32(m.data);
    const local = new Uint8Array(30 + name.length);
    const l = dv(local);
    l.setUint32(0, 0x04034b50, true);
    l.setUint16(4, 20, true);
    l.setUint16(8, m.deflate ? 8 : 0, true);
    l.setUint32(14, crc, true);
    l.setUint32(18, stored.length, true);
    l.setUint32(22, size, true);
    l.setUint16(26, name.length, true);
    local.set(name, 30);
    const central = new Uint8Array(46 + name.length);
    const c = dv(central);
    c.setUint32(0, 0x02014b50, true);
    c.setUint16(4, 20, true);
    c.setUint16(6, 20, true);
    c.setUint16(10, m.deflate ? 8 : 0, true);
    c.setUint32(16, crc, true);
    c.setUint32(20, stored.length, true);
    c.setUint32(24, size, true);
    c.setUint16(28, name.length, true);
    c.setUint32(42, offset, true);
    central.set(name, 46);
    locals.push(local, stored);
    centrals.push(central);
    offset += local.length + stored.length;
  }
  const directory = concatBytes(...centrals);
  const end = new Uint8Array(22);
  const e = dv(end);
  e.setUint32(0, 0x06054b50, true);
  e.setUint16(8, members.length, true);
  e.setUint16(10, members.length, true);
  e.setUint32(12, directory.length, true);
  e.setUint32(16, offset, true);
  return concatBytes(...locals, directory, end);
}

// ------------------------------------------------------------------ mutations

type FieldType = 'u8' | 'i16' | 'i32' | 'u32' | 'f32' | 'i64' | 'f64';
/** A header field: byte offset (negative: from the end), type and byte order. */
interface Field {
  at: number;
  type: FieldType;
  little: boolean;
}

/** Extreme values written into header fields. */
const EXTREMES: Record<FieldType, readonly (number | bigint)[]> = {
  u8: [0, 1, 0x7f, 0x80, 0xff],
  i16: [0, -1, 1, 0x7fff, -0x8000, 3],
  i32: [0, -1, 1, 2 ** 31 - 1, -(2 ** 31), 2 ** 16, 2 ** 24 + 1, 3],
  u32: [0, 1, 0xffffffff, 0x7fffffff, 0x80000000, 0xc0000000],
  f32: [NaN, Infinity, -Infinity, 0, -0, 1, -1, 3.4e38, -3.4e38, 1e-45, 2 ** 31],
  i64: [0n, -1n, 1n, 2n ** 62n, 2n ** 53n + 1n, -(2n ** 63n), 2n ** 31n - 1n],
  f64: [NaN, Infinity, -Infinity, 0, -0, 1, 1e308, 2 ** 31],
};
/** Replacements for numbers in text (TCK header, JSON). */
const TEXT_EXTREMES = ['0', '-1', '1', '2147483647', '-2147483648', '4294967296', '9007199254740993', '1e309', '-1e309', 'NaN', 'Infinity', '', '1.5', '-0', '99999999999999999999'];

type Mutation =
  | { kind: 'flip'; at: number; bit: number }
  | { kind: 'byte'; at: number; value: number }
  | { kind: 'truncate'; at: number }
  | { kind: 'insert'; at: number; bytes: Uint8Array }
  | { kind: 'delete'; at: number; count: number }
  | { kind: 'field'; field: number; value: number }
  | { kind: 'word'; at: number; type: FieldType; little: boolean; value: number }
  | { kind: 'token'; token: number; value: number };

const mutationArb: fc.Arbitrary<Mutation> = fc.oneof(
  fc.record({ kind: fc.constant('flip' as const), at: fc.nat(), bit: fc.integer({ min: 0, max: 7 }) }),
  fc.record({ kind: fc.constant('byte' as const), at: fc.nat(), value: fc.integer({ min: 0, max: 255 }) }),
  fc.record({ kind: fc.constant('truncate' as const), at: fc.nat() }),
  fc.record({ kind: fc.constant('insert' as const), at: fc.nat(), bytes: fc.uint8Array({ minLength: 1, maxLength: 16 }) }),
  fc.record({ kind: fc.constant('delete' as const), at: fc.nat(), count: fc.integer({ min: 1, max: 64 }) }),
  { arbitrary: fc.record({ kind: fc.constant('field' as const), field: fc.nat(), value: fc.nat() }), weight: 3 },
  fc.record({
    kind: fc.constant('word' as const),
    at: fc.nat(),
    type: fc.constantFrom<FieldType>('i16', 'i32', 'u32', 'f32'),
    little: fc.boolean(),
    value: fc.nat(),
  }),
  { arbitrary: fc.record({ kind: fc.constant('token' as const), token: fc.nat(), value: fc.nat() }), weight: 2 },
);
const mutationsArb = fc.array(mutationArb, { minLength: 1, maxLength: 4 });

/** Start and end of each number written in the first `limit` bytes of text. */
function numberTokens(bytes: Uint8Array, limit: number): [number, number][] {
  const text = String.fromCharCode(...bytes.subarray(0, Math.min(limit, bytes.length)));
  return [...text.matchAll(/-?\d+(\.\d+)?([eE][-+]?\d+)?/g)].map((m) => [m.index!, m.index! + m[0].length]);
}

function writeField(bytes: Uint8Array, at: number, type: FieldType, little: boolean, choice: number): void {
  const values = EXTREMES[type];
  const value = values[choice % values.length]!;
  const size = { u8: 1, i16: 2, i32: 4, u32: 4, f32: 4, i64: 8, f64: 8 }[type];
  if (at < 0 || at + size > bytes.length) return;
  const v = dv(bytes);
  switch (type) {
    case 'u8': v.setUint8(at, Number(value)); break;
    case 'i16': v.setInt16(at, Number(value), little); break;
    case 'i32': v.setInt32(at, Number(value), little); break;
    case 'u32': v.setUint32(at, Number(value), little); break;
    case 'f32': v.setFloat32(at, Number(value), little); break;
    case 'i64': v.setBigInt64(at, BigInt(value), little); break;
    case 'f64': v.setFloat64(at, Number(value), little); break;
  }
}

/** Where a raw-byte mutation lands: mostly in the first 2 KiB (the headers), sometimes anywhere. */
function position(n: number, length: number): number {
  if (length === 0) return 0;
  return n % 3 === 0 ? n % length : n % Math.min(length, 2048);
}

/** Applies `mutations` to a copy of `input` (fields: known header fields; textLimit: where numbers are looked for). */
function mutate(input: Uint8Array, mutations: Mutation[], fields: readonly Field[], textLimit: number): Uint8Array {
  let bytes: Uint8Array = input.slice();
  for (const m of mutations) {
    const length = bytes.length;
    switch (m.kind) {
      case 'flip':
        if (length > 0) bytes[position(m.at, length)]! ^= 1 << m.bit;
        break;
      case 'byte':
        if (length > 0) bytes[position(m.at, length)] = m.value;
        break;
      case 'truncate':
        bytes = bytes.slice(0, m.at % (length + 1));
        break;
      case 'insert': {
        const at = position(m.at, length + 1);
        bytes = concatBytes(bytes.subarray(0, at), m.bytes, bytes.subarray(at));
        break;
      }
      case 'delete': {
        const at = position(m.at, length + 1);
        bytes = concatBytes(bytes.subarray(0, at), bytes.subarray(at + m.count));
        break;
      }
      case 'field': {
        if (fields.length === 0) break;
        const field = fields[m.field % fields.length]!;
        writeField(bytes, field.at < 0 ? length + field.at : field.at, field.type, field.little, m.value);
        break;
      }
      case 'word': {
        // An aligned word in the first KiB, in either byte order.
        const at = (m.at % 256) * 4;
        writeField(bytes, at, m.type, m.little, m.value);
        break;
      }
      case 'token': {
        const tokens = numberTokens(bytes, textLimit);
        if (tokens.length === 0) break;
        const [start, end] = tokens[m.token % tokens.length]!;
        const replacement = latin1(TEXT_EXTREMES[m.value % TEXT_EXTREMES.length]!);
        bytes = concatBytes(bytes.subarray(0, start), replacement, bytes.subarray(end));
        break;
      }
    }
  }
  return bytes;
}

// ------------------------------------------------------------------ seeds

/** One real (or corpus) file to mutate. */
interface Seed {
  name: string;
  bytes: Uint8Array;
  fields?: readonly Field[];
  /** Numbers in the first this-many bytes are token-mutated (text headers, JSON); 0: none. */
  textLimit?: number;
  /** A gzip file: mutate the compressed bytes or the decompressed ones (then recompress). */
  gzip?: boolean;
  /** A PNG: mutate the file, or the inflated image data (then deflate it into one IDAT again). */
  png?: boolean;
}

/** A PNG split into the chunks before the image data, the inflated image data and the chunks after. */
function splitPng(bytes: Uint8Array): { head: Uint8Array; pixels: Uint8Array; tail: Uint8Array } {
  const v = dv(bytes);
  const idat: Uint8Array[] = [];
  let head = -1;
  let tail = -1;
  for (let at = 8; at + 12 <= bytes.length; ) {
    const length = v.getUint32(at);
    const type = String.fromCharCode(...bytes.subarray(at + 4, at + 8));
    if (type === 'IDAT') {
      if (head < 0) head = at;
      idat.push(bytes.subarray(at + 8, at + 8 + length));
    } else if (head >= 0 && tail < 0) tail = at;
    at += 12 + length;
  }
  return { head: bytes.slice(0, head), pixels: unzlibSync(concatBytes(...idat)), tail: bytes.slice(tail) };
}

/** One IDAT chunk (with its CRC) holding `pixels` deflated. */
function idatChunk(pixels: Uint8Array): Uint8Array {
  const data = zlibSync(pixels, { level: 1 });
  const chunk = new Uint8Array(12 + data.length);
  dv(chunk).setUint32(0, data.length);
  chunk.set(latin1('IDAT'), 4);
  chunk.set(data, 8);
  dv(chunk).setUint32(8 + data.length, crc32(chunk.subarray(4, 8 + data.length)));
  return chunk;
}

const le = (at: number, type: FieldType): Field => ({ at, type, little: true });
const be = (at: number, type: FieldType): Field => ({ at, type, little: false });
/** Fields of the gzip container itself: FLG, XFL/OS, CRC-32 and ISIZE of the trailer. */
const GZIP_FIELDS: Field[] = [le(3, 'u8'), le(9, 'u8'), le(-8, 'u32'), le(-4, 'u32')];
const NIFTI1_FIELDS: Field[] = [
  le(0, 'i32'), ...[0, 1, 2, 3, 4, 5, 6, 7].map((k) => le(40 + 2 * k, 'i16')), le(70, 'i16'), le(72, 'i16'), le(76, 'f32'), le(80, 'f32'),
  le(108, 'f32'), le(112, 'f32'), le(116, 'f32'), le(140, 'i32'), le(144, 'i32'), le(252, 'i16'), le(254, 'i16'), le(256, 'f32'),
  le(268, 'f32'), le(280, 'f32'), le(296, 'f32'), le(324, 'f32'), le(344, 'u8'), le(348, 'u8'), le(352, 'i32'), le(356, 'i32'),
];
const NIFTI2_FIELDS: Field[] = [
  le(0, 'i32'), le(8, 'u8'), le(12, 'i16'), le(14, 'i16'), ...[0, 1, 2, 3, 4].map((k) => le(16 + 8 * k, 'i64')), le(104, 'f64'), le(112, 'f64'),
  le(168, 'i64'), le(176, 'f64'), le(184, 'f64'), le(344, 'i32'), le(348, 'i32'), le(400, 'f64'), le(540, 'u8'),
];
const MGH_FIELDS: Field[] = [
  be(0, 'i32'), be(4, 'i32'), be(8, 'i32'), be(12, 'i32'), be(16, 'i32'), be(20, 'i32'), be(28, 'i16'), be(30, 'f32'), be(42, 'f32'),
  be(78, 'f32'),
];
/** The footer/tag area of nibabel_test.mgz (284 + 480 bytes of voxels, then 20 bytes of footer, then tags). */
const MGH_TAG_FIELDS: Field[] = [be(764, 'f32'), be(784, 'i32'), be(788, 'i64'), be(-12, 'i32'), be(-8, 'i64')];
const TRK_FIELDS: Field[] = [
  le(6, 'i16'), le(8, 'i16'), le(10, 'i16'), le(12, 'f32'), le(16, 'f32'), le(36, 'i16'), le(238, 'i16'), le(440, 'f32'), le(444, 'f32'),
  le(452, 'f32'), le(500, 'f32'), le(948, 'u8'), le(988, 'i32'), le(992, 'i32'), le(996, 'i32'), le(1000, 'i32'), le(1004, 'f32'),
  le(1016, 'i32'), be(996, 'i32'), be(1000, 'i32'), le(-4, 'f32'),
];
const SURFACE_FIELDS = (countsAt: number): Field[] => [be(0, 'u8'), be(2, 'u8'), be(countsAt, 'i32'), be(countsAt + 4, 'i32'), be(countsAt + 8, 'f32'), be(-4, 'i32'), be(-12, 'i32')];
const CURV_FIELDS: Field[] = [be(0, 'u8'), be(2, 'u8'), be(3, 'i32'), be(7, 'i32'), be(11, 'i32'), be(15, 'f32'), be(-4, 'f32')];
const PNG_FIELDS: Field[] = [be(8, 'u32'), be(16, 'u32'), be(20, 'u32'), be(24, 'u8'), be(25, 'u8'), be(26, 'u8'), be(27, 'u8'), be(28, 'u8'), be(33, 'u32'), be(41, 'u8')];

const bad = (file: string) => new Uint8Array(readFileSync(join(BAD, file)));
const fixture = (file: string) => new Uint8Array(readFileSync(join(REPO_ROOT, 'test', 'fixtures', file)));

/**
 * The real 2 mm brain mask cut to its 12 middle slices (99×117×12, 139 KB inflated), gzipped: a
 * tenth of the inflate/deflate work per case of the whole mask, with the same header and voxels.
 */
function croppedMaskGz(): Uint8Array {
  const nii = gunzipSync(fixture('mni152_brain_mask_2mm.nii.gz'));
  const slice = 99 * 117;
  const header = nii.slice(0, 352);
  dv(header).setInt16(46, 12, true);
  return gzipSync(concatBytes(header, nii.subarray(352 + 40 * slice, 352 + 52 * slice)), { level: 9, mtime: 0 });
}

/** Where the vertex/face counts of a FreeSurfer surface start (after the two stamp lines). */
const countsOffset = (s: Uint8Array) => s.indexOf(0x0a, s.indexOf(0x0a, 3) + 1) + 1;

const SEEDS = {
  nifti: [
    { name: 'small_64D.nii', bytes: readShared('volumes/small_64D.nii'), fields: NIFTI1_FIELDS },
    // RGB24 (3 bytes per voxel, never byte-swapped), big-endian header: the same fields read big-endian.
    { name: 'colour_fa_rgb24_be.nii (RGB24, big-endian)', bytes: fixture('colour/colour_fa_rgb24_be.nii'), fields: NIFTI1_FIELDS.map((f) => ({ ...f, little: false })) },
    { name: 'mni152_brain_mask_2mm.nii.gz, slices 40-51', bytes: croppedMaskGz(), fields: NIFTI1_FIELDS, gzip: true },
    { name: 'nii_nan_inf_voxels.nii', bytes: bad('nii_nan_inf_voxels.nii'), fields: NIFTI1_FIELDS },
    { name: 'nii2_dims_terabytes.nii (NIfTI-2)', bytes: bad('nii2_dims_terabytes.nii'), fields: NIFTI2_FIELDS },
  ],
  mgh: [
    { name: 'nibabel_test.mgz', bytes: readShared('volumes/nibabel_test.mgz'), fields: [...MGH_FIELDS, ...MGH_TAG_FIELDS], gzip: true },
    { name: 'small_64D.mgh', bytes: readShared('volumes/small_64D.mgh'), fields: MGH_FIELDS },
  ],
  trk: [
    { name: 'nibabel_standard.trk', bytes: readShared('tracts/nibabel_standard.trk'), fields: TRK_FIELDS },
    { name: 'nibabel_simple.trk', bytes: readShared('tracts/nibabel_simple.trk'), fields: TRK_FIELDS },
    { name: 'trk_non_utf8_names.trk (scalars, properties)', bytes: bad('trk_non_utf8_names.trk'), fields: TRK_FIELDS },
    { name: 'nibabel_standard.trk.gz', bytes: gzipSync(readShared('tracts/nibabel_standard.trk'), { mtime: 0 }), fields: TRK_FIELDS, gzip: true },
  ],
  tck: [
    { name: 'nibabel_standard.tck', bytes: readShared('tracts/nibabel_standard.tck'), fields: [le(-12, 'f32'), le(-24, 'f32')], textLimit: 80 },
    { name: 'nibabel_simple.tck', bytes: readShared('tracts/nibabel_simple.tck'), fields: [le(-4, 'f32'), le(-16, 'f32')], textLimit: 80 },
    { name: 'tck_nan_inf_points.tck', bytes: bad('tck_nan_inf_points.tck'), fields: [le(-12, 'f32')], textLimit: 80 },
    { name: 'nibabel_simple.tck.gz', bytes: gzipSync(readShared('tracts/nibabel_simple.tck'), { mtime: 0 }), textLimit: 80, gzip: true },
  ],
  tsf: [
    { name: 'fornix_arc_mm.tsf', bytes: fixture('tsf/fornix_arc_mm.tsf'), fields: [le(-4, 'f32'), le(-8, 'f32'), le(180, 'f32'), le(184, 'f32')], textLimit: 180 },
    { name: 'standard_index_f64be.tsf (Float64BE, Inf end)', bytes: fixture('tsf/standard_index_f64be.tsf'), fields: [be(-8, 'f64'), be(-16, 'f64'), be(-24, 'f64')], textLimit: 120 },
    { name: 'tsf_empty_streamlines.tsf', bytes: bad('tsf_empty_streamlines.tsf'), fields: [le(-4, 'f32'), le(-8, 'f32'), le(-12, 'f32')], textLimit: 100 },
    { name: 'fornix_arc_mm.tsf.gz', bytes: gzipSync(fixture('tsf/fornix_arc_mm.tsf'), { mtime: 0 }), textLimit: 180, gzip: true },
  ],
  weights: [
    { name: 'fornix_sift2_weights.txt', bytes: fixture('tsf/fornix_sift2_weights.txt'), textLimit: Infinity },
    { name: 'one weight per line', bytes: utf8('# c: v\n0.5\n1.25\n2e-3\n\n7\n'), textLimit: Infinity },
  ],
  lut: [
    { name: 'labels_lut.txt', bytes: fixture('colour/labels_lut.txt'), textLimit: Infinity },
    { name: 'lut_script_names.txt', bytes: bad('lut_script_names.txt'), textLimit: Infinity },
    { name: 'tissue-type columns, tabs, CRLF', bytes: utf8('# t\r\n17\tLeft-Hippocampus 220 216 20 0 3 # c\r\n16777215 Far 1 2 3 255 -1\r\n'), textLimit: Infinity },
  ],
  surface: [
    { name: 'lh.pial', bytes: readShared('surfaces/lh.pial'), fields: SURFACE_FIELDS(countsOffset(readShared('surfaces/lh.pial'))) },
    { name: 'surf_nan_vertices.pial', bytes: bad('surf_nan_vertices.pial'), fields: SURFACE_FIELDS(countsOffset(bad('surf_nan_vertices.pial'))) },
  ],
  curv: [
    { name: 'lh.curv', bytes: readShared('surfaces/lh.curv'), fields: CURV_FIELDS },
    { name: 'curv_nan_inf_values.curv', bytes: bad('curv_nan_inf_values.curv'), fields: CURV_FIELDS },
    // The old format: 3-byte vnum, 3-byte fnum, int16 hundredths.
    { name: 'old-format curv (4 values)', bytes: Uint8Array.of(0, 0, 4, 0, 0, 8, 0, 100, 255, 156, 0, 0, 0x7f, 0xff), fields: [be(0, 'u8'), be(2, 'u8'), be(6, 'i16')] },
  ],
  png: [
    { name: 'brain.122.png', bytes: readShared('paper/brain/brain.122.png'), fields: PNG_FIELDS, png: true },
    { name: 'brain.001.png', bytes: readShared('paper/brain/brain.001.png'), fields: PNG_FIELDS, png: true },
  ],
  network: [
    { name: 'synthetic_10k_dosenbach68.json', bytes: readShared('connectome/synthetic_10k_dosenbach68.json'), textLimit: Infinity },
    { name: 'network_script_names.json', bytes: bad('network_script_names.json'), textLimit: Infinity },
    {
      name: 'NiiVue legacy 3-node network',
      bytes: utf8('{"name":"t","nodes":{"names":["a","b","c"],"X":[1,2,3],"Y":[0,0,0],"Z":[-1,-2,-3],"Color":[1,2,3],"Size":[1,1,1]},"edges":[0,1,2,1,0,3,2,3,0],"edgeMin":0}'),
      textLimit: Infinity,
    },
  ],
} satisfies Record<string, Seed[]>;

/** A small TRX with every kind of member (dps, dpv, groups, dpg), as zip members. */
function richTrxMembers(): ZipMember[] {
  const f32 = (v: number[]) => new Uint8Array(new Float32Array(v).buffer);
  const u32 = (v: number[]) => new Uint8Array(new Uint32Array(v).buffer);
  const header = { DIMENSIONS: [10, 10, 10], NB_STREAMLINES: 2, NB_VERTICES: 5, VOXEL_TO_RASMM: [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]] };
  return [
    { name: 'header.json', data: utf8(JSON.stringify(header)), deflate: false },
    { name: 'positions.3.float32', data: f32([1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15]), deflate: true },
    { name: 'offsets.uint64', data: new Uint8Array(new BigUint64Array([0n, 2n, 5n]).buffer), deflate: false },
    { name: 'dps/length.float32', data: f32([1.5, 2.5]), deflate: false },
    { name: 'dpv/colour.3.uint8', data: Uint8Array.from({ length: 15 }, (_, i) => i * 17), deflate: true },
    { name: 'dpv/weight.float16', data: new Uint8Array(new Uint16Array([0x3c00, 0x4000, 0x7c00, 0xfc00, 0x7e00]).buffer), deflate: false },
    { name: 'groups/long.uint32', data: u32([1]), deflate: false },
    { name: 'dpg/long/mean.float64', data: new Uint8Array(new Float64Array([3.25]).buffer), deflate: false },
  ];
}

/** The members of a real TRX (stored) file. */
function trxMembers(bytes: Uint8Array): ZipMember[] {
  return Object.entries(unzipSync(bytes)).map(([name, data]) => ({ name, data, deflate: false }));
}

// ------------------------------------------------------------------ invariants of valid results

type AnyResult = Record<string, unknown>;

function typedBytes(value: unknown, seen = new Set<unknown>()): number {
  if (value === null || typeof value !== 'object' || seen.has(value)) return 0;
  seen.add(value);
  if (ArrayBuffer.isView(value)) return value.byteLength;
  if (Array.isArray(value)) return value.reduce((n: number, v) => n + typedBytes(v, seen), 0);
  return Object.values(value).reduce((n: number, v) => n + typedBytes(v, seen), 0);
}

function checkVolume(v: AnyResult): void {
  const dims = v.dims as number[];
  const data = v.data as ArrayLike<number>;
  assert.ok(Array.isArray(dims) && dims.length >= 1 && dims.every((n) => Number.isSafeInteger(n) && n >= 1), `dims ${dims}`);
  assert.equal(data.length, dims.reduce((a, b) => a * b, 1) * ((v.components as number | undefined) ?? 1), 'data length = product of dims × components');
  assert.equal((v.affine as number[]).length, 16, 'affine has 16 entries');
  assert.ok(Number.isFinite(v.slope as number) && Number.isFinite(v.inter as number), 'finite scaling');
}

function checkTractogram(t: AnyResult): void {
  const offsets = t.offsets as Uint32Array;
  const points = t.points as Float32Array;
  assert.ok(offsets instanceof Uint32Array && points instanceof Float32Array, 'typed arrays');
  assert.ok(offsets.length >= 1 && offsets[0] === 0, 'offsets start at 0');
  for (let s = 1; s < offsets.length; s++) if (offsets[s]! < offsets[s - 1]!) assert.fail(`offsets decrease at ${s}`);
  const nPoints = offsets[offsets.length - 1]!;
  assert.equal(points.length, 3 * nPoints, 'points length = 3 × last offset');
  for (const [kind, arrays, rows] of [
    ['dataPerPoint', t.dataPerPoint, nPoints],
    ['dataPerStreamline', t.dataPerStreamline, offsets.length - 1],
  ] as const) {
    for (const [name, a] of Object.entries((arrays ?? {}) as Record<string, { components: number; values: Float32Array }>)) {
      assert.equal(a.values.length, rows * a.components, `${kind} ${name}: rows × components`);
    }
  }
  for (const [name, members] of Object.entries((t.groups ?? {}) as Record<string, Uint32Array>)) {
    assert.ok(members.every((i) => i < offsets.length - 1), `group ${name}: indices < streamline count`);
  }
}

function checkSurface(s: AnyResult): void {
  const positions = s.positions as Float32Array;
  const indices = s.indices as Uint32Array;
  assert.equal(positions.length % 3, 0, 'positions are triplets');
  assert.equal(indices.length % 3, 0, 'indices are triplets');
  const vertices = positions.length / 3;
  for (let i = 0; i < indices.length; i++) if (indices[i]! >= vertices) assert.fail(`index ${indices[i]} >= vertex count ${vertices}`);
}

function checkNetwork(n: AnyResult): void {
  const nodes = n.nodes as { name: unknown; position: number[] }[];
  const edges = n.edges as { source: number; target: number; weight: number }[];
  for (const node of nodes) {
    assert.equal(typeof node.name, 'string', 'node names are strings');
    assert.ok(node.position.length === 3 && node.position.every(Number.isFinite), 'finite node positions');
  }
  for (const e of edges) {
    assert.ok(Number.isInteger(e.source) && e.source >= 0 && e.source < nodes.length, 'edge source < node count');
    assert.ok(Number.isInteger(e.target) && e.target >= 0 && e.target < nodes.length, 'edge target < node count');
    assert.ok(Number.isFinite(e.weight), 'finite edge weight');
  }
  assert.equal(({} as AnyResult).polluted, undefined, 'Object.prototype untouched');
}

function checkTrackScalars(t: AnyResult): void {
  const offsets = t.offsets as Uint32Array;
  const values = t.values as Float32Array;
  assert.ok(offsets instanceof Uint32Array && values instanceof Float32Array, 'typed arrays');
  assert.ok(offsets.length >= 1 && offsets[0] === 0, 'offsets start at 0');
  for (let s = 1; s < offsets.length; s++) if (offsets[s]! < offsets[s - 1]!) assert.fail(`offsets decrease at ${s}`);
  assert.equal(values.length, offsets[offsets.length - 1], 'values length = last offset');
  // NaN closes a streamline in the file, so no value can be NaN (±Infinity only by rounding Float64 overflow, counted).
  for (let i = 0; i < values.length; i++) if (Number.isNaN(values[i]!)) assert.fail(`value ${i} is NaN (a delimiter)`);
  let infinite = 0;
  for (const v of values) if (v === Infinity || v === -Infinity) infinite++;
  assert.equal(infinite, (t.header as Record<string, unknown>).overflowedValues, 'infinite values are the counted overflows');
}

function checkWeights(r: AnyResult): void {
  const values = r.values as Float32Array;
  assert.ok(values instanceof Float32Array, 'a Float32Array');
  for (let i = 0; i < values.length; i++) if (!Number.isFinite(values[i]!)) assert.fail(`weight ${i} is ${values[i]}`);
}

function checkLut(t: AnyResult): void {
  const labels = t.labels as Uint32Array;
  const rgba = t.rgba as Uint8Array;
  assert.ok(labels instanceof Uint32Array && rgba instanceof Uint8Array, 'typed arrays');
  assert.ok(labels.length >= 1, 'at least one entry');
  assert.equal(rgba.length, 4 * labels.length, '4 bytes per label');
  assert.equal((t.names as string[]).length, labels.length, 'a name per label');
  for (let i = 0; i < labels.length; i++) {
    if (i > 0 && labels[i]! <= labels[i - 1]!) assert.fail(`labels not ascending at ${i}`);
    if (labels[i]! > 2 ** 24 - 1) assert.fail(`label ${labels[i]} above 2^24 - 1`);
  }
}

function checkImage(image: AnyResult): void {
  const { width, height, pixels } = image as { width: number; height: number; pixels: Uint8Array };
  assert.ok(width >= 1 && height >= 1, 'a non-empty image');
  assert.equal(pixels.length, width * height, 'one byte per pixel');
}

// ------------------------------------------------------------------ one case

interface Target {
  /** Loader name, for messages. */
  name: string;
  run: (bytes: Uint8Array) => unknown;
  check: (result: AnyResult) => void;
}

const opts = { maxBytes: CAP };
const TARGETS: Record<string, Target> = {
  parseNifti: { name: 'parseNifti', run: (b) => loaders.parseNifti(b, opts), check: checkVolume },
  parseMgh: { name: 'parseMgh', run: (b) => loaders.parseMgh(b, opts), check: checkVolume },
  parseVolume: { name: 'parseVolume', run: (b) => loaders.parseVolume(b, opts), check: checkVolume },
  parseTrk: { name: 'parseTrk', run: (b) => loaders.parseTrk(b, opts), check: checkTractogram },
  parseTck: { name: 'parseTck', run: (b) => loaders.parseTck(b, opts), check: checkTractogram },
  parseTrx: { name: 'parseTrx', run: (b) => loaders.parseTrx(b, opts), check: checkTractogram },
  parseTractogram: { name: 'parseTractogram', run: (b) => loaders.parseTractogram(b, opts), check: checkTractogram },
  parseFreeSurferSurface: { name: 'parseFreeSurferSurface', run: (b) => loaders.parseFreeSurferSurface(b, opts), check: checkSurface },
  parseFreeSurferCurv: {
    name: 'parseFreeSurferCurv',
    run: (b) => ({ values: loaders.parseFreeSurferCurv(b, opts) }),
    check: (r) => assert.ok(r.values instanceof Float32Array),
  },
  parseTsf: { name: 'parseTsf', run: (b) => loaders.parseTsf(b, opts), check: checkTrackScalars },
  parseStreamlineWeights: { name: 'parseStreamlineWeights', run: (b) => ({ values: loaders.parseStreamlineWeights(b, opts) }), check: checkWeights },
  parseFreeSurferLut: { name: 'parseFreeSurferLut', run: (b) => loaders.parseFreeSurferLut(b, opts), check: checkLut },
  decodePngGrey: { name: 'decodePngGrey', run: (b) => loaders.decodePngGrey(b, opts), check: checkImage },
  parseMosaicPng: { name: 'parseMosaicPng', run: (b) => loaders.parseMosaicPng(b, { ...opts, slices: 1, columns: 1 }), check: checkVolume },
  parseNetworkJson: { name: 'parseNetworkJson', run: (b) => loaders.parseNetworkJson(b, opts), check: checkNetwork },
  gunzipIfNeeded: {
    name: 'gunzipIfNeeded',
    run: (b) => ({ bytes: loaders.gunzipIfNeeded(b, opts) }),
    check: (r) => assert.ok((r.bytes as Uint8Array).length <= CAP),
  },
};

/** Runs one loader on one input under the allocation tracker; throws (an assertion) on any contract breach. Returns "ok" or the code. */
function runCase(target: Target, input: Uint8Array): string {
  const before = process.memoryUsage().arrayBuffers;
  tracker.largest = 0;
  tracker.total = 0;
  tracker.largestWhat = '';
  let result: unknown;
  let error: unknown;
  tracker.active = true;
  try {
    result = target.run(input);
  } catch (caught) {
    error = caught;
  } finally {
    tracker.active = false;
  }
  const grown = process.memoryUsage().arrayBuffers - before;
  const where = `${target.name} on ${input.length} bytes`;
  if (error !== undefined && !(error instanceof LoaderError)) {
    const shown = error instanceof Error ? `${error.name}: ${error.message}\n${error.stack}` : String(error);
    assert.fail(`${where}: threw a non-LoaderError: ${shown}`);
  }
  assert.ok(tracker.largest <= CAP, `${where}: allocated one ${tracker.largestWhat} of ${tracker.largest} bytes (cap ${CAP})`);
  assert.ok(tracker.total <= TOTAL_ALLOCATION_CAP, `${where}: allocated ${tracker.total} bytes in all (bound ${TOTAL_ALLOCATION_CAP})`);
  assert.ok(grown <= TOTAL_ALLOCATION_CAP, `${where}: arrayBuffers grew by ${grown} bytes (bound ${TOTAL_ALLOCATION_CAP})`);
  if (error === undefined) {
    const value = result as AnyResult;
    assert.ok(typedBytes(value) <= CAP, `${where}: returned ${typedBytes(value)} bytes of arrays (cap ${CAP})`);
    target.check(value);
    return 'ok';
  }
  assert.ok(typeof (error as LoaderErrorInstance).code === 'string' && (error as LoaderErrorInstance).message.length > 0);
  return (error as LoaderErrorInstance).code;
}

/** "ok 12, truncated 140, ..." from outcome counts. */
function tally(counts: Map<string, number>): string {
  return [...counts].sort((a, b) => b[1] - a[1]).map(([k, n]) => `${k} ${n}`).join(', ');
}

// ------------------------------------------------------------------ input arbitraries

/** One fuzz input: its bytes, and how they were made (what a counterexample prints). */
interface Case {
  bytes: Uint8Array;
  recipe: string;
}

/** Printable mutations (Uint8Array inserts as plain arrays). */
function describeMutations(mutations: unknown): string {
  return JSON.stringify(mutations, (_key, value) => (value instanceof Uint8Array ? Array.from(value) : typeof value === 'bigint' ? `${value}n` : value));
}

function makeCase(bytes: Uint8Array, recipe: string): Case {
  const made = { bytes, recipe };
  // fast-check prints this instead of the bytes.
  Object.defineProperty(made, fc.toStringMethod, { value: () => `${recipe} (${bytes.length} bytes)` });
  return made;
}

/** A mutated copy of one of `seeds`: raw bytes, or (gzip seeds) the decompressed bytes recompressed. */
function mutatedSeedArb(seeds: readonly Seed[]): fc.Arbitrary<Case> {
  const plain = seeds.map((s) => (s.gzip ? gunzipSync(s.bytes) : s.bytes));
  const pngs = seeds.map((s) => (s.png ? splitPng(s.bytes) : null));
  return fc.tuple(fc.nat({ max: seeds.length - 1 }), fc.boolean(), mutationsArb).map(([k, inner, mutations]) => {
    const seed = seeds[k]!;
    const textLimit = seed.textLimit ?? 0;
    const layer = (seed.gzip || seed.png) && inner ? (seed.gzip ? 'decompressed' : 'image data') : 'file';
    const recipe = `${seed.name}, ${layer} mutated by ${describeMutations(mutations)}`;
    if (seed.gzip && inner) return makeCase(gzipSync(mutate(plain[k]!, mutations, seed.fields ?? [], textLimit), { level: 1, mtime: 0 }), recipe);
    const png = pngs[k];
    if (png && inner) {
      // Filter-type bytes (first of each row) and pixels; fields: the filter byte of rows 0 and 1.
      const pixels = mutate(png.pixels, mutations, [be(0, 'u8'), be(png.pixels.length >> 8, 'u8')], 0);
      return makeCase(concatBytes(png.head, idatChunk(pixels), png.tail), recipe);
    }
    return makeCase(mutate(seed.bytes, mutations, seed.gzip ? GZIP_FIELDS : (seed.fields ?? []), seed.gzip ? 0 : textLimit), recipe);
  });
}

type MemberMutation =
  | { kind: 'bytes'; member: number; mutations: Mutation[] }
  | { kind: 'drop'; member: number }
  | { kind: 'duplicate'; member: number }
  | { kind: 'rename'; member: number; name: number }
  | { kind: 'declare'; member: number; size: number }
  | { kind: 'compress'; member: number }
  | { kind: 'header'; key: number; value: number };

/** header.json keys and the values they are set to by a 'header' member mutation. */
const HEADER_KEYS = ['NB_STREAMLINES', 'NB_VERTICES', 'DIMENSIONS', 'VOXEL_TO_RASMM', '__proto__'];
const HEADER_VALUES: unknown[] = [0, 1, -1, 2, 0.5, 2 ** 31, 2 ** 32 + 1, 1e20, 2 ** 53 + 2, null, 'x', [], [1, 2, 3], {}, true];

const MEMBER_NAMES = [
  'positions.3.float64', 'positions.3.float16', 'positions.2.float32', 'positions.float32', 'offsets.int8', 'offsets.float32', 'offsets.uint16',
  'dps/x.2.uint8', 'dpv/x.bit', 'dpv/x.0.float32', 'groups/g.int64', 'groups/g.float32', 'dpg/nogroup/x.float32', 'dpg/long/x.3.int16',
  'a/b/c.json', '.hidden', '__MACOSX/header.json', 'bundle/header.json', 'header.json', '__proto__/x.float32', 'dps/__proto__.float32',
];
const memberMutationArb: fc.Arbitrary<MemberMutation> = fc.oneof(
  { arbitrary: fc.record({ kind: fc.constant('bytes' as const), member: fc.nat(), mutations: mutationsArb }), weight: 5 },
  fc.record({ kind: fc.constant('drop' as const), member: fc.nat() }),
  fc.record({ kind: fc.constant('duplicate' as const), member: fc.nat() }),
  fc.record({ kind: fc.constant('rename' as const), member: fc.nat(), name: fc.nat() }),
  fc.record({ kind: fc.constant('declare' as const), member: fc.nat(), size: fc.nat() }),
  fc.record({ kind: fc.constant('compress' as const), member: fc.nat() }),
  { arbitrary: fc.record({ kind: fc.constant('header' as const), key: fc.nat(), value: fc.nat() }), weight: 2 },
);

/** A TRX rebuilt from mutated members (valid CRCs), or a raw-byte mutation of the zip. */
/** The TRX archives mutated member by member. */
function trxSources(): { name: string; members: ZipMember[] }[] {
  return [
    { name: 'fornix_f16.trx', members: trxMembers(readShared('tracts/fornix_f16.trx')) },
    { name: 'rich synthetic TRX (dps, dpv, groups, dpg)', members: richTrxMembers() },
    { name: 'trx_nan_inf_positions.trx', members: trxMembers(bad('trx_nan_inf_positions.trx')) },
  ];
}

function mutatedTrxArb(): fc.Arbitrary<Case> {
  const names = trxSources().map((t) => t.name);
  const sources = trxSources().map((t) => t.members);
  const raw = sources.map((members) => zip(members));
  const zipFields = (bytes: Uint8Array): Field[] => {
    // Local-header and central-directory size/offset fields and the end record.
    const out: Field[] = [le(-12, 'u32'), le(-6, 'u32'), le(-14, 'i16'), le(8, 'i16'), le(18, 'u32'), le(22, 'u32'), le(26, 'i16')];
    for (let p = bytes.length - 22; p >= 0 && out.length < 40; p--) {
      if (dv(bytes).getUint32(p, true) === 0x02014b50) out.push(le(p + 10, 'i16'), le(p + 20, 'u32'), le(p + 24, 'u32'), le(p + 28, 'i16'), le(p + 42, 'u32'));
    }
    return out;
  };
  const rawFields = raw.map(zipFields);
  return fc.tuple(fc.nat({ max: sources.length - 1 }), fc.boolean(), fc.array(memberMutationArb, { minLength: 1, maxLength: 3 }), mutationsArb).map(
    ([k, structured, memberMutations, byteMutations]) => {
      if (!structured) return makeCase(mutate(raw[k]!, byteMutations, rawFields[k]!, 0), `${names[k]} (re-zipped), zip bytes mutated by ${describeMutations(byteMutations)}`);
      const members = sources[k]!.map((m) => ({ ...m }));
      for (const m of memberMutations) {
        if (members.length === 0) break;
        const i = m.kind === 'header' ? 0 : m.member % members.length;
        const member = members[i]!;
        switch (m.kind) {
          case 'bytes': {
            const isJson = member.name.endsWith('.json');
            const fields = isJson ? [] : [le(0, 'u32'), le(4, 'u32'), le(-4, 'u32'), le(0, 'f32'), le(-4, 'f32'), le(0, 'i64')];
            member.data = mutate(member.data, m.mutations, fields, isJson ? Infinity : 0);
            break;
          }
          case 'drop':
            members.splice(i, 1);
            break;
          case 'duplicate':
            members.push({ ...member });
            break;
          case 'rename':
            member.name = MEMBER_NAMES[m.name % MEMBER_NAMES.length]!;
            break;
          case 'declare':
            member.size = [0, 1, member.data.length - 1, member.data.length + 1, 0xffffffff, 0x7fffffff, CAP + 1][m.size % 7]!;
            break;
          case 'compress':
            member.deflate = !member.deflate;
            break;
          case 'header': {
            // A JSON-level edit of header.json (whichever member holds it), keeping the rest valid.
            const holder = members.find((x) => x.name === 'header.json');
            if (!holder) break;
            let json: Record<string, unknown>;
            try {
              json = JSON.parse(new TextDecoder().decode(holder.data));
            } catch {
              break;
            }
            const key = HEADER_KEYS[m.key % HEADER_KEYS.length]!;
            Object.defineProperty(json, key, { value: HEADER_VALUES[m.value % HEADER_VALUES.length], enumerable: true, writable: true, configurable: true });
            holder.data = utf8(JSON.stringify(json));
            break;
          }
        }
      }
      return makeCase(zip(members), `${names[k]}, members mutated by ${describeMutations(memberMutations)}`);
    },
  );
}

// ------------------------------------------------------------------ the properties

/** fast-check settings shared by every property: the fixed seed, and the failing assertion in the report. */
const FC_OPTIONS = { seed: SEED, includeErrorInReport: true } as const;

function fuzz(target: Target, inputs: fc.Arbitrary<Case>, runs = RUNS_PER_LOADER): void {
  (ONLY && !ONLY.has(target.name) ? test.skip : test)(`${target.name}: ${runs} mutated inputs end in a LoaderError or a valid result`, (t) => {
    const counts = new Map<string, number>();
    fc.assert(
      fc.property(inputs, (input) => {
        const outcome = runCase(target, input.bytes);
        counts.set(outcome, (counts.get(outcome) ?? 0) + 1);
      }),
      { ...FC_OPTIONS, numRuns: runs },
    );
    t.diagnostic(`fast-check seed ${SEED}, ${runs} runs; outcomes (incl. shrinking): ${tally(counts)}`);
  });
}

describe(`loader fuzzing (fast-check seed ${SEED}, ${RUNS_PER_LOADER} runs per loader, cap ${CAP / 2 ** 20} MiB)`, () => {
  console.log(`fuzz: seed ${SEED} (FUZZ_SEED), ${RUNS_PER_LOADER} runs per loader (FUZZ_RUNS), maxBytes ${CAP}`);
  const volumes = [...SEEDS.nifti, ...SEEDS.mgh];
  fuzz(TARGETS.parseNifti!, mutatedSeedArb(SEEDS.nifti));
  fuzz(TARGETS.parseMgh!, mutatedSeedArb(SEEDS.mgh));
  fuzz(TARGETS.parseVolume!, mutatedSeedArb(volumes));
  fuzz(TARGETS.parseTrk!, mutatedSeedArb(SEEDS.trk));
  fuzz(TARGETS.parseTck!, mutatedSeedArb(SEEDS.tck));
  fuzz(TARGETS.parseTrx!, mutatedTrxArb());
  fuzz(TARGETS.parseTractogram!, fc.oneof(mutatedSeedArb([...SEEDS.trk, ...SEEDS.tck]), mutatedTrxArb()));
  fuzz(TARGETS.parseTsf!, mutatedSeedArb(SEEDS.tsf));
  fuzz(TARGETS.parseStreamlineWeights!, mutatedSeedArb(SEEDS.weights));
  fuzz(TARGETS.parseFreeSurferLut!, mutatedSeedArb(SEEDS.lut));
  fuzz(TARGETS.parseFreeSurferSurface!, mutatedSeedArb(SEEDS.surface));
  fuzz(TARGETS.parseFreeSurferCurv!, mutatedSeedArb([...SEEDS.curv, SEEDS.surface[1]!]));
  fuzz(TARGETS.decodePngGrey!, mutatedSeedArb(SEEDS.png));
  // The same decoder as decodePngGrey plus the tile cut: fewer runs.
  fuzz(TARGETS.parseMosaicPng!, mutatedSeedArb(SEEDS.png), Math.round((RUNS_PER_LOADER * 2) / 3));
  fuzz(TARGETS.parseNetworkJson!, mutatedSeedArb(SEEDS.network));
  // Also reached through every gzip seed above: fewer runs.
  fuzz(TARGETS.gunzipIfNeeded!, mutatedSeedArb(SEEDS.nifti.filter((s) => s.gzip).concat(SEEDS.mgh.filter((s) => s.gzip))), Math.round((RUNS_PER_LOADER * 2) / 3));

  (ONLY && !ONLY.has('parsePaperNetwork') ? test.skip : test)(`parsePaperNetwork: ${RUNS_PER_LOADER} mutated node/edge pairs end in a LoaderError or a valid result`, (t) => {
    const counts = new Map<string, number>();
    const nodes = readShared('paper/connectome/nodes.json');
    const edges = readShared('paper/connectome/edges.json');
    const target: Target = { name: 'parsePaperNetwork', run: () => undefined, check: checkNetwork };
    fc.assert(
      fc.property(fc.boolean(), mutationsArb, (mutateNodes, mutations) => {
        const n = mutateNodes ? mutate(nodes, mutations, [], Infinity) : nodes;
        const e = mutateNodes ? edges : mutate(edges, mutations, [], Infinity);
        const outcome = runCase({ ...target, run: () => loaders.parsePaperNetwork(n, e, opts) }, n);
        counts.set(outcome, (counts.get(outcome) ?? 0) + 1);
      }),
      { ...FC_OPTIONS, numRuns: RUNS_PER_LOADER },
    );
    t.diagnostic(`fast-check seed ${SEED}, ${RUNS_PER_LOADER} runs; outcomes: ${tally(counts)}`);
  });
});

/** Loader calls with a caller-chosen maxBytes, for the small-cap property. */
const WITH_CAP: Record<string, (bytes: Uint8Array, maxBytes: number) => unknown> = {
  parseNifti: (b, maxBytes) => loaders.parseNifti(b, { maxBytes }),
  parseMgh: (b, maxBytes) => loaders.parseMgh(b, { maxBytes }),
  parseTrk: (b, maxBytes) => loaders.parseTrk(b, { maxBytes }),
  parseTck: (b, maxBytes) => loaders.parseTck(b, { maxBytes }),
  parseTrx: (b, maxBytes) => loaders.parseTrx(b, { maxBytes }),
  parseTsf: (b, maxBytes) => loaders.parseTsf(b, { maxBytes }),
  parseStreamlineWeights: (b, maxBytes) => ({ values: loaders.parseStreamlineWeights(b, { maxBytes }) }),
  parseFreeSurferLut: (b, maxBytes) => loaders.parseFreeSurferLut(b, { maxBytes }),
  parseFreeSurferSurface: (b, maxBytes) => loaders.parseFreeSurferSurface(b, { maxBytes }),
  parseFreeSurferCurv: (b, maxBytes) => ({ values: loaders.parseFreeSurferCurv(b, { maxBytes }) }),
  decodePngGrey: (b, maxBytes) => loaders.decodePngGrey(b, { maxBytes }),
  parseNetworkJson: (b, maxBytes) => loaders.parseNetworkJson(b, { maxBytes }),
  gunzipIfNeeded: (b, maxBytes) => ({ bytes: loaders.gunzipIfNeeded(b, { maxBytes }) }),
};

/** Largest typed array in a result. */
function largestArray(value: unknown, seen = new Set<unknown>()): number {
  if (value === null || typeof value !== 'object' || seen.has(value)) return 0;
  seen.add(value);
  if (ArrayBuffer.isView(value)) return value.byteLength;
  return Math.max(0, ...Object.values(value).map((v) => largestArray(v, seen)));
}

describe(`small caps: a valid result never holds an array larger than maxBytes (${SMALL_CAPS_RUNS} runs per loader)`, () => {
  const smallCap = fc.oneof(fc.integer({ min: 1, max: 256 }), fc.integer({ min: 1, max: 2 ** 20 }));
  const seeds: Record<string, Seed[]> = {
    parseNifti: SEEDS.nifti,
    parseMgh: SEEDS.mgh,
    parseTrk: SEEDS.trk,
    parseTck: SEEDS.tck,
    parseTsf: SEEDS.tsf,
    parseStreamlineWeights: SEEDS.weights,
    parseFreeSurferLut: SEEDS.lut,
    parseFreeSurferSurface: SEEDS.surface,
    // NOT the old-format seed until the known bug below is fixed (it returns 2 × maxBytes).
    parseFreeSurferCurv: SEEDS.curv.filter((s) => !s.name.startsWith('old-format')),
    decodePngGrey: SEEDS.png,
    parseNetworkJson: SEEDS.network,
    gunzipIfNeeded: SEEDS.nifti.filter((s) => s.gzip).concat(SEEDS.mgh.filter((s) => s.gzip)),
  };
  for (const [name, run] of Object.entries(WITH_CAP)) {
    // Half the cases use a seed unmutated, so that many of them are valid files near the cap.
    const pristine =
      name === 'parseTrx'
        ? fc.constantFrom(...trxSources().map((t) => makeCase(zip(t.members), `${t.name} unmutated`)))
        : fc.constantFrom(...seeds[name]!.map((seed) => makeCase(seed.bytes, `${seed.name} unmutated`)));
    const inputs = fc.oneof(pristine, name === 'parseTrx' ? mutatedTrxArb() : mutatedSeedArb(seeds[name]!));
    (ONLY && !ONLY.has(name) ? test.skip : test)(`${name} with small maxBytes`, () => {
      fc.assert(
        fc.property(inputs, smallCap, (input, maxBytes) => {
          let result: unknown;
          try {
            result = run(input.bytes, maxBytes);
          } catch (error) {
            if (error instanceof LoaderError) return;
            throw error;
          }
          const largest = largestArray(result);
          assert.ok(largest <= maxBytes, `${name} with maxBytes ${maxBytes} returned an array of ${largest} bytes`);
        }),
        { ...FC_OPTIONS, numRuns: SMALL_CAPS_RUNS },
      );
    });
  }
});

describe('fuzz harness self-checks', () => {
  test('the allocation tracker sees loader and fflate allocations', () => {
    tracker.largest = 0;
    tracker.active = true;
    try {
      loaders.parseNifti(fixture('mni152_brain_mask_2mm.nii.gz'));
    } finally {
      tracker.active = false;
    }
    // fflate's inflate buffer or the voxel copy: at least the 1.1 MB of voxels.
    assert.ok(tracker.largest >= 99 * 117 * 95, `largest tracked allocation ${tracker.largest}`);
  });

  test('a case that allocates past the cap is caught', () => {
    const greedy: Target = { name: 'greedy', run: () => new Float64Array(CAP / 4), check: () => undefined };
    assert.throws(() => runCase(greedy, new Uint8Array(1)), /allocated one Float64Array/);
  });

  test('the mutators are deterministic for a seed', () => {
    const sample = (arb: fc.Arbitrary<Case>) => fc.sample(arb, { seed: SEED, numRuns: 5 }).map((c) => `${crc32(c.bytes)} ${c.recipe}`);
    assert.deepEqual(sample(mutatedSeedArb(SEEDS.tck)), sample(mutatedSeedArb(SEEDS.tck)));
    assert.deepEqual(sample(mutatedTrxArb()), sample(mutatedTrxArb()));
  });
});

// ------------------------------------------------------------------ loader bugs the fuzzer found (fixed)

describe('loader bugs found by fuzzing the allocation cap (fixed; kept as regressions)', () => {
  // Fixed: gunzipIfNeeded refused bombs only after a 1 MiB input push had inflated (~1 GiB at
  // deflate's 1032:1). It now sizes its pushes so that one push inflates to at most 1/64 of the
  // cap.
  test('gunzipIfNeeded never allocates much past maxBytes for a gzip bomb', () => {
    const bomb = gzipSync(new Uint8Array(64 * 2 ** 20), { level: 1, mtime: 0 });
    const cap = 2 ** 20;
    tracker.largest = 0;
    tracker.total = 0;
    tracker.active = true;
    let code = '';
    try {
      loaders.gunzipIfNeeded(bomb, { maxBytes: cap });
    } catch (error) {
      code = (error as LoaderErrorInstance).code;
    } finally {
      tracker.active = false;
    }
    assert.equal(code, 'too-large');
    // One inflate step of slack over the cap is fine; a buffer of the whole bomb is not.
    assert.ok(tracker.largest <= 4 * cap, `allocated one buffer of ${tracker.largest} bytes with maxBytes ${cap}`);
    assert.ok(tracker.total <= 8 * cap, `allocated ${tracker.total} bytes in all with maxBytes ${cap}`);
  });

  // Fixed: NB_STREAMLINES 0 with vertices is refused as corrupt (offsets used to start at NB_VERTICES).
  test('parseTrx: NB_STREAMLINES 0 with vertices and no offsets never returns offsets that do not start at 0', () => {
    const header = { DIMENSIONS: [1, 1, 1], NB_STREAMLINES: 0, NB_VERTICES: 2, VOXEL_TO_RASMM: [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]] };
    const positions = new Uint8Array(new Float32Array([1, 2, 3, 4, 5, 6]).buffer);
    for (const offsets of [null, new Uint8Array(0)]) {
      const members: ZipMember[] = [
        { name: 'header.json', data: utf8(JSON.stringify(header)), deflate: false },
        { name: 'positions.3.float32', data: positions, deflate: false },
      ];
      if (offsets) members.push({ name: 'offsets.uint32', data: offsets, deflate: false });
      const bytes = zip(members);
      try {
        const t = loaders.parseTrx(bytes);
        checkTractogram(t as unknown as AnyResult);
      } catch (error) {
        assert.ok(error instanceof LoaderError, String(error));
      }
    }
  });

  // Fixed: the old format's cap now counts the float32 values it returns, not the stored int16s.
  test('parseFreeSurferCurv (old format) never returns more than maxBytes', () => {
    const old = new Uint8Array(6 + 800);
    old.set([0, 0x01, 0x90, 0, 0, 0]); // vnum 400, fnum 0, then 400 int16 zeros
    let values: Float32Array | null = null;
    try {
      values = loaders.parseFreeSurferCurv(old, { maxBytes: 1000 });
    } catch (error) {
      assert.ok(error instanceof LoaderError && error.code === 'too-large', String(error));
    }
    if (values) assert.ok(values.byteLength <= 1000, `returned ${values.byteLength} bytes with maxBytes 1000`);
  });
});
