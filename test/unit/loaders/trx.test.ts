import { describe, test } from 'node:test';
import assert from 'node:assert/strict';
import { createHash } from 'node:crypto';
import { readdirSync } from 'node:fs';
import { join } from 'node:path';
import { deflateSync, unzipSync } from 'fflate';
import { REFUSAL_ALLOCATION_BYTES, arrayBufferGrowth, expectLoaderError } from '../../helpers/loader-errors.js';
import { parseTrk } from '../../../src/loaders/trk.js';
import { float16ToFloat32, parseTrx } from '../../../src/loaders/trx.js';
import type { TrxTractogram } from '../../../src/loaders/types.js';
import { readGolden, readShared, sharedDataDir } from '../../helpers/shared-data.js';

/** Float64 sums: 1e-9 relative for small files, 1e-6 for sums over millions of float32 values. */
const SUM_REL_TOL_SMALL = 1e-9;
const SUM_REL_TOL_LARGE = 1e-6;
const LARGE_SUM_VALUES = 1_000_000;
const FORNIX = 'tracts/fornix.trx';
const FORNIX_F16 = 'tracts/fornix_f16.trx';
const SYNTHETIC = 'tracts/synthetic_10k.trx';

// ------------------------------------------------------------------ helpers (independent of the loader)


function relClose(actual: number, expected: number, rel: number, what: string): void {
  const tol = rel * Math.abs(expected) + 1e-9;
  assert.ok(Math.abs(actual - expected) <= tol, `${what}: ${actual} vs golden ${expected} (tolerance ${tol})`);
}

const CRC_TABLE = Uint32Array.from({ length: 256 }, (_, n) => {
  let c = n;
  for (let k = 0; k < 8; k++) c = c & 1 ? 0xedb88320 ^ (c >>> 1) : c >>> 1;
  return c >>> 0;
});
function crc32(data: Uint8Array): number {
  let crc = 0xffffffff;
  for (const b of data) crc = CRC_TABLE[(crc ^ b) & 0xff]! ^ (crc >>> 8);
  return (crc ^ 0xffffffff) >>> 0;
}

interface ZipMember {
  name: string;
  data: Uint8Array;
  /** 0 stored (default), 8 deflate. */
  method?: number;
  /** Bytes written as the member's data instead of data (deflated) itself. */
  stored?: Uint8Array;
  /** Uncompressed size the directory declares (default: data.length). */
  size?: number;
  crc?: number;
}

/** A minimal zip writer (what Python's zipfile writes, no data descriptors), optionally with Zip64 records. */
function makeZip(members: ZipMember[], options: { zip64?: boolean } = {}): Uint8Array {
  const chunks: Uint8Array[] = [];
  const central: Uint8Array[] = [];
  let offset = 0;
  const push = (chunk: Uint8Array) => {
    chunks.push(chunk);
    offset += chunk.length;
  };
  for (const m of members) {
    const name = new TextEncoder().encode(m.name);
    const method = m.method ?? 0;
    const body = m.stored ?? (method === 8 ? deflateSync(m.data, { level: 6 }) : m.data);
    const size = m.size ?? m.data.length;
    const crc = m.crc ?? crc32(m.data);
    const local = new Uint8Array(30 + name.length);
    const lv = new DataView(local.buffer);
    lv.setUint32(0, 0x04034b50, true);
    lv.setUint16(4, 20, true);
    lv.setUint16(8, method, true);
    lv.setUint16(12, 0x21, true); // 1980-01-01
    lv.setUint32(14, crc, true);
    lv.setUint32(18, body.length, true);
    lv.setUint32(22, size, true);
    lv.setUint16(26, name.length, true);
    local.set(name, 30);
    const headerOffset = offset;
    push(local);
    push(body);
    const extra = options.zip64 ? 28 : 0;
    const entry = new Uint8Array(46 + name.length + extra);
    const cv = new DataView(entry.buffer);
    cv.setUint32(0, 0x02014b50, true);
    cv.setUint16(4, 20, true);
    cv.setUint16(6, 20, true);
    cv.setUint16(10, method, true);
    cv.setUint16(14, 0x21, true);
    cv.setUint32(16, crc, true);
    cv.setUint32(20, options.zip64 ? 0xffffffff : body.length, true);
    cv.setUint32(24, options.zip64 ? 0xffffffff : size, true);
    cv.setUint16(28, name.length, true);
    cv.setUint16(30, extra, true);
    cv.setUint32(42, options.zip64 ? 0xffffffff : headerOffset, true);
    entry.set(name, 46);
    if (options.zip64) {
      const x = 46 + name.length;
      cv.setUint16(x, 0x0001, true);
      cv.setUint16(x + 2, 24, true);
      cv.setBigUint64(x + 4, BigInt(size), true);
      cv.setBigUint64(x + 12, BigInt(body.length), true);
      cv.setBigUint64(x + 20, BigInt(headerOffset), true);
    }
    central.push(entry);
  }
  const directoryOffset = offset;
  for (const entry of central) push(entry);
  const directoryBytes = offset - directoryOffset;
  if (options.zip64) {
    const record = new Uint8Array(56);
    const rv = new DataView(record.buffer);
    rv.setUint32(0, 0x06064b50, true);
    rv.setBigUint64(4, 44n, true);
    rv.setUint16(12, 45, true);
    rv.setUint16(14, 45, true);
    rv.setBigUint64(24, BigInt(members.length), true);
    rv.setBigUint64(32, BigInt(members.length), true);
    rv.setBigUint64(40, BigInt(directoryBytes), true);
    rv.setBigUint64(48, BigInt(directoryOffset), true);
    const recordOffset = offset;
    push(record);
    const locator = new Uint8Array(20);
    const xv = new DataView(locator.buffer);
    xv.setUint32(0, 0x07064b50, true);
    xv.setBigUint64(8, BigInt(recordOffset), true);
    xv.setUint32(16, 1, true);
    push(locator);
  }
  const end = new Uint8Array(22);
  const ev = new DataView(end.buffer);
  ev.setUint32(0, 0x06054b50, true);
  ev.setUint16(8, options.zip64 ? 0xffff : members.length, true);
  ev.setUint16(10, options.zip64 ? 0xffff : members.length, true);
  ev.setUint32(12, options.zip64 ? 0xffffffff : directoryBytes, true);
  ev.setUint32(16, options.zip64 ? 0xffffffff : directoryOffset, true);
  push(end);
  const out = new Uint8Array(offset);
  let at = 0;
  for (const c of chunks) {
    out.set(c, at);
    at += c.length;
  }
  return out;
}

/** The members of a reference TRX, read with fflate (not the loader), in file order. */
function membersOf(path: string): Map<string, Uint8Array> {
  return new Map(Object.entries(unzipSync(readShared(path))));
}

/** A TRX rebuilt from members (default: those of `path`) with some replaced, removed (null) or added. */
function rebuild(path: string, changes: Record<string, Uint8Array | null> = {}, method = 0, options: { zip64?: boolean; prefix?: string } = {}): Uint8Array {
  const members = membersOf(path);
  for (const [name, data] of Object.entries(changes)) {
    if (data === null) members.delete(name);
    else members.set(name, data);
  }
  const list = [...members].map(([name, data]) => ({ name: (options.prefix ?? '') + name, data, method }));
  return makeZip(list, options);
}

function json(value: unknown): Uint8Array {
  return new TextEncoder().encode(JSON.stringify(value));
}

function headerOf(path: string): Record<string, any> {
  return JSON.parse(new TextDecoder().decode(membersOf(path).get('header.json')!));
}

function littleEndian(values: ArrayLike<number> | bigint[], type: 'u32' | 'u64' | 'f32' | 'f64' | 'i16' | 'u8'): Uint8Array {
  const size = { u8: 1, i16: 2, u32: 4, f32: 4, u64: 8, f64: 8 }[type];
  const out = new Uint8Array(values.length * size);
  const view = new DataView(out.buffer);
  for (let i = 0; i < values.length; i++) {
    const v = values[i]!;
    if (type === 'u8') view.setUint8(i, Number(v));
    else if (type === 'i16') view.setInt16(2 * i, Number(v), true);
    else if (type === 'u32') view.setUint32(4 * i, Number(v), true);
    else if (type === 'f32') view.setFloat32(4 * i, Number(v), true);
    else if (type === 'f64') view.setFloat64(8 * i, Number(v), true);
    else view.setBigUint64(8 * i, BigInt(v), true);
  }
  return out;
}

function lengthsOf(t: TrxTractogram): number[] {
  return Array.from({ length: t.offsets.length - 1 }, (_, s) => t.offsets[s + 1]! - t.offsets[s]!);
}

function pointAt(t: TrxTractogram, index: number): number[] {
  return Array.from(t.points.subarray(3 * index, 3 * index + 3));
}

/** An independent float16 -> float32: build the float32 bit pattern. */
function halfBitsToFloat(h: number): number {
  const sign = (h & 0x8000) << 16;
  let exponent = (h >> 10) & 0x1f;
  let fraction = h & 0x3ff;
  let bits: number;
  if (exponent === 0x1f) bits = sign | 0x7f800000 | (fraction << 13);
  else if (exponent === 0) {
    if (fraction === 0) bits = sign;
    else {
      exponent = 127 - 15 + 1;
      while ((fraction & 0x400) === 0) {
        fraction <<= 1;
        exponent--;
      }
      bits = sign | (exponent << 23) | ((fraction & 0x3ff) << 13);
    }
  } else bits = sign | ((exponent - 15 + 127) << 23) | (fraction << 13);
  const view = new DataView(new ArrayBuffer(4));
  view.setUint32(0, bits >>> 0);
  return view.getFloat32(0);
}

// ------------------------------------------------------------------ golden comparisons

function trxFiles(): string[] {
  return readdirSync(join(sharedDataDir(), 'tracts')).filter((f) => f.endsWith('.trx')).sort().map((f) => `tracts/${f}`);
}

const cache = new Map<string, TrxTractogram>();
function parsed(path: string): TrxTractogram {
  let t = cache.get(path);
  if (!t) {
    t = parseTrx(readShared(path));
    cache.set(path, t);
  }
  return t;
}

test('the reference folder holds the TRX files this suite expects', () => {
  assert.deepEqual(trxFiles(), [FORNIX, FORNIX_F16, SYNTHETIC]);
});

for (const path of trxFiles()) {
  describe(`golden: ${path}`, () => {
    const g = readGolden(path);

    test('file sha256/size; header.json as stored; zip members as the directory lists them', () => {
      const bytes = readShared(path);
      assert.equal(bytes.length, g.size_bytes);
      assert.equal(createHash('sha256').update(bytes).digest('hex'), g.sha256);
      const h = parsed(path).header as Record<string, any>;
      for (const key of Object.keys(g.header)) assert.deepEqual(h[key], g.header[key], `header.${key}`);
      assert.equal(h.format, 'trx');
      assert.equal(h.positions_dtype, g.positions_dtype);
      assert.equal(h.offsets_dtype, g.offsets_dtype);
      assert.equal(h.offsets_stored, g.offsets.count);
      assert.equal(h.zipRootFolder, null);
      assert.deepEqual(h.skippedMembers, []);
      assert.equal(h.nonFinitePoints, 0);
      assert.equal(h.zip.length, g.zip.n_members);
      g.zip.members.forEach((m: any, k: number) => {
        const z = h.zip[k];
        for (const key of ['name', 'compression', 'compress_type', 'file_size', 'compress_size', 'crc32', 'local_header_offset']) {
          assert.equal(z[key], m[key], `zip member ${m.name}: ${key}`);
        }
      });
    });

    test('offsets, streamline lengths and first/last points (exact: stored values widened)', () => {
      const t = parsed(path);
      const n = t.offsets.length - 1;
      assert.equal(n, g.nb_streamlines);
      assert.equal(t.points.length / 3, g.total_points);
      assert.deepEqual(Array.from(t.offsets.subarray(0, 5)), g.offsets.first_5);
      assert.equal(t.offsets[n], g.offsets.last);
      const lengths = lengthsOf(t);
      const pps = g.points_per_streamline;
      assert.equal(Math.min(...lengths), pps.min);
      assert.equal(Math.max(...lengths), pps.max);
      relClose(lengths.reduce((a, b) => a + b, 0) / n, pps.mean, 1e-12, 'mean points per streamline');
      if (pps.all) assert.deepEqual(lengths, pps.all);
      if (pps.first_10) assert.deepEqual(lengths.slice(0, 10), pps.first_10);
      if (pps.last_10) assert.deepEqual(lengths.slice(-10), pps.last_10);
      for (const s of g.streamlines) {
        const first = t.offsets[s.index]!;
        const last = t.offsets[s.index + 1]! - 1;
        assert.equal(last - first + 1, s.n_points);
        assert.deepEqual(pointAt(t, first), s.first_rasmm, `first point of ${s.index}`);
        assert.deepEqual(pointAt(t, last), s.last_rasmm, `last point of ${s.index}`);
      }
    });

    test('coordinate sums and bounding box', () => {
      const t = parsed(path);
      const sum = [0, 0, 0];
      const min = [Infinity, Infinity, Infinity];
      const max = [-Infinity, -Infinity, -Infinity];
      for (let i = 0; i < t.points.length; i++) {
        const v = t.points[i]!;
        const k = i % 3;
        sum[k] += v;
        if (v < min[k]!) min[k] = v;
        if (v > max[k]!) max[k] = v;
      }
      const rel = t.points.length > LARGE_SUM_VALUES ? SUM_REL_TOL_LARGE : SUM_REL_TOL_SMALL;
      relClose(sum[0]!, g.coord_sum_rasmm.x, rel, 'sum x');
      relClose(sum[1]!, g.coord_sum_rasmm.y, rel, 'sum y');
      relClose(sum[2]!, g.coord_sum_rasmm.z, rel, 'sum z');
      relClose(sum[0]! + sum[1]! + sum[2]!, g.coord_sum_rasmm.total, rel, 'sum total');
      assert.deepEqual(min, g.bbox_rasmm.min);
      assert.deepEqual(max, g.bbox_rasmm.max);
    });

    test('dps, dpv, groups and dpg as trx-python reads them', () => {
      const t = parsed(path);
      const n = t.offsets.length - 1;
      assert.deepEqual(Object.keys(t.dps).sort(), Object.keys(g.data_per_streamline).sort());
      assert.deepEqual(Object.keys(t.dpv).sort(), Object.keys(g.data_per_vertex).sort());
      for (const [kind, goldens, perRow] of [['dps', g.data_per_streamline, 'values_per_streamline'], ['dpv', g.data_per_vertex, 'values_per_point']] as const) {
        for (const [name, e] of Object.entries<any>(goldens)) {
          const a = (kind === 'dps' ? t.dps : t.dpv)[name]!;
          assert.equal(a.dtype, e.dtype);
          assert.equal(a.components, e[perRow]);
          assert.equal(a.values.length, (kind === 'dps' ? n : t.points.length / 3) * a.components);
          let sum = 0;
          let min = Infinity;
          let max = -Infinity;
          for (const v of a.values) {
            sum += v;
            if (v < min) min = v;
            if (v > max) max = v;
          }
          relClose(sum, e.sum, a.values.length > LARGE_SUM_VALUES ? SUM_REL_TOL_LARGE : SUM_REL_TOL_SMALL, `${kind}/${name} sum`);
          assert.equal(min, e.min);
          assert.equal(max, e.max);
          const row = (i: number) => Array.from(a.values.subarray(i * a.components, (i + 1) * a.components));
          if (kind === 'dps') {
            assert.deepEqual(row(0), e.streamline0);
            assert.deepEqual(row(n - 1), e.last_streamline);
          } else {
            assert.deepEqual(row(t.offsets[0]!), e.streamline0_first_point);
            assert.deepEqual(row(t.offsets[1]! - 1), e.streamline0_last_point);
          }
        }
      }
      assert.equal(t.dataPerStreamline, Object.keys(t.dps).length ? t.dps : undefined);
      assert.equal(t.dataPerPoint, Object.keys(t.dpv).length ? t.dpv : undefined);
      assert.deepEqual(Object.keys(t.groups).sort(), Object.keys(g.groups).sort());
      for (const [name, e] of Object.entries<any>(g.groups)) {
        const indices = t.groups[name]!;
        assert.ok(indices instanceof Uint32Array);
        assert.ok((t.header as any).zip.some((z: any) => z.name === e.member && z.name.endsWith(`.${e.dtype}`)));
        assert.equal(indices.length, e.size);
        assert.equal(indices.reduce((a, b) => a + b, 0), e.index_sum);
        assert.deepEqual(Array.from(indices.subarray(0, 5)), e.first_5);
        assert.equal(indices[indices.length - 1], e.last);
      }
      assert.deepEqual(Object.keys(t.dpg).sort(), Object.keys(g.data_per_group).sort());
      for (const [group, arrays] of Object.entries<any>(g.data_per_group)) {
        for (const [name, e] of Object.entries<any>(arrays)) {
          const a = t.dpg[group]![name]!;
          assert.equal(a.dtype, e.dtype);
          assert.deepEqual(Array.from(a.values), e.values);
          assert.equal(a.components, e.values.length);
        }
      }
    });

    if (g.cross_check) {
      test(`points agree with the source tractogram (${g.cross_check.source_file}) within ${g.cross_check.tolerance_mm} mm`, () => {
        const source = parseTrk(readShared(`tracts/${g.cross_check.source_file}`));
        const t = parsed(path);
        assert.deepEqual(t.offsets, source.offsets);
        let worst = 0;
        for (let i = 0; i < t.points.length; i++) worst = Math.max(worst, Math.abs(t.points[i]! - source.points[i]!));
        assert.ok(worst <= g.cross_check.tolerance_mm, `max difference ${worst} mm`);
      });
    }
  });
}

// ------------------------------------------------------------------ float16

describe('float16 -> float32', () => {
  test('known values: ±0, 1, -2, 65504, the smallest subnormal and normal, ±Inf, NaN', () => {
    assert.ok(Object.is(float16ToFloat32(0x0000), 0));
    assert.ok(Object.is(float16ToFloat32(0x8000), -0));
    assert.equal(float16ToFloat32(0x3c00), 1);
    assert.equal(float16ToFloat32(0xc000), -2);
    assert.equal(float16ToFloat32(0x7bff), 65504);
    assert.equal(float16ToFloat32(0x0001), 2 ** -24);
    assert.equal(float16ToFloat32(0x03ff), 1023 * 2 ** -24);
    assert.equal(float16ToFloat32(0x0400), 2 ** -14);
    assert.equal(float16ToFloat32(0x3555), 0.333251953125);
    assert.equal(float16ToFloat32(0x7c00), Infinity);
    assert.equal(float16ToFloat32(0xfc00), -Infinity);
    assert.ok(Number.isNaN(float16ToFloat32(0x7e00)));
  });

  test('all 65536 bit patterns match a bit-level reference exactly (and are float32 values)', () => {
    for (let h = 0; h < 0x10000; h++) {
      const value = float16ToFloat32(h);
      const reference = halfBitsToFloat(h);
      if (Number.isNaN(reference)) assert.ok(Number.isNaN(value), `0x${h.toString(16)}`);
      else assert.ok(Object.is(value, reference), `0x${h.toString(16)}: ${value} vs ${reference}`);
      assert.ok(Object.is(Math.fround(value), value) || Number.isNaN(value));
    }
  });
});

// ------------------------------------------------------------------ variants that must parse

describe('variants that must parse', () => {
  test('every member deflated (and a mix of stored and deflated) gives the same tractogram', () => {
    const reference = parsed(SYNTHETIC);
    const deflated = parseTrx(rebuild(SYNTHETIC, {}, 8));
    assert.deepEqual(deflated.points, reference.points);
    assert.deepEqual(deflated.offsets, reference.offsets);
    assert.deepEqual(deflated.dps, reference.dps);
    assert.deepEqual(deflated.dpv, reference.dpv);
    assert.deepEqual(deflated.groups, reference.groups);
    assert.deepEqual(deflated.dpg, reference.dpg);
    assert.ok((deflated.header as any).zip.every((z: any) => z.compression === 'deflated'));
    const members = [...membersOf(FORNIX)].map(([name, data], k) => ({ name, data, method: k % 2 ? 8 : 0 }));
    const mixed = parseTrx(makeZip(members));
    assert.deepEqual(mixed.points, parsed(FORNIX).points);
  });

  test('Zip64 records (end record, locator, extra fields) are read', () => {
    const t = parseTrx(rebuild(FORNIX, {}, 0, { zip64: true }));
    assert.deepEqual(t.points, parsed(FORNIX).points);
    assert.deepEqual(t.offsets, parsed(FORNIX).offsets);
  });

  test('unaligned views, ArrayBuffers and Node Buffers give the same tractogram', () => {
    const file = readShared(FORNIX);
    const padded = new Uint8Array(file.length + 1);
    padded.set(file, 1);
    for (const input of [padded.subarray(1), file.slice().buffer, Buffer.from(file), new DataView(padded.buffer, 1, file.length)]) {
      const t = parseTrx(input);
      assert.deepEqual(t.points, parsed(FORNIX).points);
      assert.notEqual(t.points.buffer, padded.buffer);
    }
  });

  test('offsets with NB_STREAMLINES entries (the spec form) get NB_VERTICES appended', () => {
    const offsets = membersOf(FORNIX).get('offsets.uint32')!;
    const t = parseTrx(rebuild(FORNIX, { 'offsets.uint32': offsets.subarray(0, offsets.length - 4) }));
    assert.deepEqual(t.offsets, parsed(FORNIX).offsets);
    assert.equal(t.header.offsets_stored, 300);
  });

  test('uint64 offsets, float64 positions and integer / multi-column dps, dpv, dpg of other dtypes', () => {
    const reference = parsed(FORNIX);
    const n = 300;
    const nv = 14576;
    const t = parseTrx(
      rebuild(FORNIX, {
        'offsets.uint32': null,
        'offsets.uint64': littleEndian(Array.from(reference.offsets), 'u64'),
        'positions.3.float32': null,
        'positions.3.float64': littleEndian(reference.points, 'f64'),
        'dps/id.int16': littleEndian(Array.from({ length: n }, (_, s) => s - 150), 'i16'),
        'dps/colour.3.uint8': littleEndian(Array.from({ length: 3 * n }, (_, i) => i % 256), 'u8'),
        'dpv/flag.bit': littleEndian(Array.from({ length: nv }, (_, i) => (i % 3 === 0 ? 7 : 0)), 'u8'),
        'dpv/big.uint64': littleEndian(Array.from({ length: nv }, (_, i) => BigInt(i) * 1000n), 'u64'),
        'groups/first.uint32': littleEndian([0, 1, 299], 'u32'),
        'dpg/first/rgb.3.float32': littleEndian([0.25, 0.5, 1], 'f32'),
      }),
    );
    assert.deepEqual(t.points, reference.points);
    assert.deepEqual(t.offsets, reference.offsets);
    assert.equal(t.header.positions_dtype, 'float64');
    assert.equal(t.header.offsets_dtype, 'uint64');
    assert.deepEqual({ ...t.dps.id!, values: t.dps.id!.values.slice(0, 3) }, { components: 1, dtype: 'int16', values: Float32Array.from([-150, -149, -148]) });
    assert.equal(t.dps.colour!.components, 3);
    assert.deepEqual(Array.from(t.dps.colour!.values.subarray(765, 771)), [253, 254, 255, 0, 1, 2]);
    assert.equal(t.dpv.flag!.dtype, 'bool');
    assert.deepEqual(Array.from(t.dpv.flag!.values.subarray(0, 4)), [1, 0, 0, 1]);
    assert.equal(t.dpv.big!.values[14575], 14575000);
    assert.deepEqual(Array.from(t.groups.first!), [0, 1, 299]);
    assert.deepEqual(t.dpg.first!.rgb, { components: 3, values: Float32Array.from([0.25, 0.5, 1]), dtype: 'float32' });
  });

  test('a TRX folder zipped under its own name is read from that folder; side files and unknown dtypes are skipped', () => {
    const t = parseTrx(rebuild(FORNIX, { 'dps/algo.json': json({ a: 1 }), 'dps/odd.complex64': new Uint8Array(8), 'notes/readme.txt': new Uint8Array(3) }, 0, { prefix: 'fornix.trx/' }));
    assert.deepEqual(t.points, parsed(FORNIX).points);
    assert.equal(t.header.zipRootFolder, 'fornix.trx');
    assert.deepEqual(
      (t.header.skippedMembers as any[]).map((s) => s.name).sort(),
      ['fornix.trx/dps/algo.json', 'fornix.trx/dps/odd.complex64', 'fornix.trx/notes/readme.txt'],
    );
    assert.deepEqual(Object.keys(t.dps), []);
    // Hidden files and __MACOSX/ entries are ignored as well.
    const mac = parseTrx(rebuild(FORNIX, { '__MACOSX/._header.json': new Uint8Array(4), '.DS_Store': new Uint8Array(4) }));
    assert.equal((mac.header.skippedMembers as any[]).length, 2);
  });

  test('an empty tractogram (NB_STREAMLINES 0, no arrays) has one offset and no points', () => {
    const header = { ...headerOf(FORNIX), NB_STREAMLINES: 0, NB_VERTICES: 0 };
    const t = parseTrx(makeZip([{ name: 'header.json', data: json(header) }]));
    assert.deepEqual(Array.from(t.offsets), [0]);
    assert.equal(t.points.length, 0);
    // Streamlines without vertices: that many empty streamlines.
    const hollow = parseTrx(makeZip([{ name: 'header.json', data: json({ ...header, NB_STREAMLINES: 3 }) }]));
    assert.deepEqual(Array.from(hollow.offsets), [0, 0, 0, 0]);
  });

  test('file-controlled names such as __proto__ stay plain keys', () => {
    const t = parseTrx(rebuild(FORNIX, { 'dps/__proto__.float32': littleEndian(new Array(300).fill(1), 'f32') }));
    assert.ok(Object.prototype.hasOwnProperty.call(t.dps, '__proto__'));
    assert.equal(Object.getPrototypeOf(t.dps), Object.prototype);
    assert.equal(t.dps['__proto__']!.values.length, 300);
  });

});

// ------------------------------------------------------------------ bad input

describe('bad input is refused with a coded LoaderError', () => {
  const fornix = readShared(FORNIX);

  test('a TRX cut at many offsets is truncated (the zip directory is at the end)', () => {
    for (const cut of [0, 1, 3, 4, 21, 22, 100, 1000, fornix.length >> 1, fornix.length - 200, fornix.length - 22, fornix.length - 1]) {
      const error = expectLoaderError(() => parseTrx(fornix.subarray(0, cut)), 'truncated');
      assert.match(error.message, /truncated|empty/, `cut ${cut}`);
    }
  });

  test('a deflated member whose compressed data are cut short is truncated; a damaged stream is corrupt', () => {
    const members = [...membersOf(FORNIX)].map(([name, data]) => ({ name, data, method: 8 }) as ZipMember);
    const positions = members.find((m) => m.name.startsWith('positions'))!;
    const full = deflateSync(positions.data, { level: 6 });
    for (const keep of [10, full.length >> 1, full.length - 1]) {
      positions.stored = full.subarray(0, keep);
      expectLoaderError(() => parseTrx(makeZip(members)), 'truncated', /positions\.3\.float32.*end early/);
    }
    const damaged = new Uint8Array(full);
    damaged[0] = 0xff; // block type 3 does not exist
    positions.stored = damaged;
    expectLoaderError(() => parseTrx(makeZip(members)), 'corrupt', /could not be inflated/);
  });

  test('a zip bomb: declared sizes over the cap are refused before inflating; a stream larger than declared is corrupt', () => {
    const members = [...membersOf(FORNIX)].map(([name, data]) => ({ name, data, method: 8 }) as ZipMember);
    const positions = members.find((m) => m.name.startsWith('positions'))!;
    positions.size = 0xfffffff0; // ~4 GiB declared
    const declared = makeZip(members);
    expectLoaderError(() => parseTrx(declared), 'too-large');
    assert.ok(arrayBufferGrowth(() => parseTrx(declared)) < REFUSAL_ALLOCATION_BYTES, 'refused before allocating what the directory declares');
    // 1 MiB of zeros deflates to ~1 KiB; declaring 16 bytes for it must not inflate the rest.
    const bomb = new Uint8Array(2 ** 20);
    const bombZip = makeZip([
      ...[...membersOf(FORNIX)].map(([name, data]) => ({ name, data })),
      { name: 'dpg/g/x.16.uint8', data: bomb.subarray(0, 16), stored: deflateSync(bomb), method: 8 },
      { name: 'groups/g.uint32', data: littleEndian([0], 'u32') },
    ]);
    expectLoaderError(() => parseTrx(bombZip), 'corrupt', /x\.16\.uint8" inflates to more than 16 bytes, but the zip directory declares 16/);
    expectLoaderError(() => parseTrx(fornix, { maxBytes: 100_000 }), 'too-large', /maxBytes/);
  });

  test('a header claiming more vertices (or streamlines) than the arrays hold is corrupt; terabytes are too-large at once', () => {
    const header = headerOf(FORNIX);
    expectLoaderError(
      () => parseTrx(rebuild(FORNIX, { 'header.json': json({ ...header, NB_VERTICES: 14577 }) })),
      'corrupt',
      /declares 14577 vertices .* holds 14576/,
    );
    expectLoaderError(() => parseTrx(rebuild(FORNIX, { 'header.json': json({ ...header, NB_STREAMLINES: 301 }) })), 'corrupt', /one streamline more than the file holds \(300\)/);
    expectLoaderError(() => parseTrx(rebuild(FORNIX, { 'header.json': json({ ...header, NB_STREAMLINES: 299 }) })), 'corrupt', /300 offsets, but it holds 301/);
    const terabytes = [rebuild(FORNIX, { 'header.json': json({ ...header, NB_VERTICES: 1e13 }) }), rebuild(FORNIX, { 'header.json': json({ ...header, NB_STREAMLINES: 2 ** 40 }) })];
    expectLoaderError(() => parseTrx(terabytes[0]!), 'too-large', /NB_VERTICES/);
    expectLoaderError(() => parseTrx(terabytes[1]!), 'too-large', /NB_STREAMLINES/);
    for (const file of terabytes) assert.ok(arrayBufferGrowth(() => parseTrx(file)) < REFUSAL_ALLOCATION_BYTES, 'refused before allocating');
    expectLoaderError(() => parseTrx(rebuild(FORNIX, { 'dps/x.float32': littleEndian([1, 2, 3], 'f32') })), 'corrupt', /data per streamline/);
    expectLoaderError(() => parseTrx(rebuild(FORNIX, { 'dpv/x.2.float32': littleEndian(new Array(14576).fill(1), 'f32') })), 'corrupt', /14576 x 2/);
    expectLoaderError(() => parseTrx(rebuild(FORNIX, { 'positions.3.float32': new Uint8Array(10) })), 'corrupt', /whole number/);
  });

  test('offsets that do not start at 0, decrease, pass NB_VERTICES or end before it are corrupt', () => {
    const offsets = Array.from(parsed(FORNIX).offsets);
    const withOffsets = (values: number[]) => rebuild(FORNIX, { 'offsets.uint32': littleEndian(values, 'u32') });
    expectLoaderError(() => parseTrx(withOffsets([5, ...offsets.slice(1)])), 'corrupt', /start at vertex 0/);
    const decreasing = offsets.slice();
    decreasing[10] = decreasing[9]! - 1;
    expectLoaderError(() => parseTrx(withOffsets(decreasing)), 'corrupt', /offset 10 .* smaller than offset 9/);
    const beyond = offsets.slice();
    beyond[299] = 20000;
    expectLoaderError(() => parseTrx(withOffsets(beyond)), 'corrupt', /beyond the 14576 vertices/);
    const short = offsets.slice();
    short[300] = 14560;
    expectLoaderError(() => parseTrx(withOffsets(short)), 'corrupt', /last TRX offset is 14560/);
    expectLoaderError(() => parseTrx(rebuild(FORNIX, { 'offsets.uint32': null, 'offsets.float32': littleEndian(offsets, 'f32') })), 'corrupt', /integer dtype/);
  });

  test('group indices >= NB_STREAMLINES, float groups and dpg of a missing group are corrupt', () => {
    expectLoaderError(() => parseTrx(rebuild(FORNIX, { 'groups/g.uint32': littleEndian([0, 300], 'u32') })), 'corrupt', /streamline 300 .* 300 streamlines/);
    expectLoaderError(() => parseTrx(rebuild(FORNIX, { 'groups/g.float32': littleEndian([0, 1], 'f32') })), 'corrupt', /integer dtype/);
    expectLoaderError(() => parseTrx(rebuild(FORNIX, { 'dpg/nope/x.float32': littleEndian([1], 'f32') })), 'corrupt', /group "nope"/);
  });

  test('missing header.json, positions or offsets is corrupt; so are bad header fields and names', () => {
    expectLoaderError(() => parseTrx(rebuild(FORNIX, { 'header.json': null })), 'corrupt', /no header\.json/);
    expectLoaderError(() => parseTrx(rebuild(FORNIX, { 'positions.3.float32': null })), 'corrupt', /no positions/);
    expectLoaderError(() => parseTrx(rebuild(FORNIX, { 'offsets.uint32': null })), 'corrupt', /no offsets/);
    const header = headerOf(FORNIX);
    expectLoaderError(() => parseTrx(rebuild(FORNIX, { 'header.json': new TextEncoder().encode('{"NB_') })), 'corrupt', /not valid JSON/);
    expectLoaderError(() => parseTrx(rebuild(FORNIX, { 'header.json': json({ ...header, NB_VERTICES: -1 }) })), 'corrupt', /non-negative integer/);
    expectLoaderError(() => parseTrx(rebuild(FORNIX, { 'header.json': json({ ...header, VOXEL_TO_RASMM: [[1, 0], [0, 1]] }) })), 'corrupt', /VOXEL_TO_RASMM/);
    const { DIMENSIONS: _d, ...noDims } = header;
    expectLoaderError(() => parseTrx(rebuild(FORNIX, { 'header.json': json(noDims) })), 'corrupt', /DIMENSIONS is missing/);
    expectLoaderError(() => parseTrx(rebuild(FORNIX, { 'dps/a.b.c.float32': new Uint8Array(0) })), 'corrupt', /not named/);
    expectLoaderError(() => parseTrx(rebuild(FORNIX, { 'dps/a.x.float32': new Uint8Array(0) })), 'corrupt', /columns/);
    expectLoaderError(() => parseTrx(rebuild(FORNIX, { 'positions.3.float16': new Uint8Array(6) })), 'corrupt', /both define positions/);
    expectLoaderError(() => parseTrx(rebuild(FORNIX, { 'positions.3.float32': null, 'positions.3.complex64': new Uint8Array(0) })), 'unsupported', /dtype/);
  });

  test('a damaged byte is caught by the CRC-32; unsupported compression methods and encryption are refused', () => {
    const damaged = new Uint8Array(fornix);
    damaged[1521 + 1000] ^= 0x01; // inside positions.3.float32 (data_offset 1521 in the golden)
    expectLoaderError(() => parseTrx(damaged), 'corrupt', /CRC-32/);
    const bzip2 = new Uint8Array(fornix);
    const view = new DataView(bzip2.buffer);
    const cd = view.getUint32(bzip2.length - 22 + 16, true);
    view.setUint16(cd + 10, 12, true); // header.json, central directory entry
    expectLoaderError(() => parseTrx(bzip2), 'unsupported', /bzip2/);
    view.setUint16(cd + 10, 0, true);
    view.setUint16(cd + 8, 1, true);
    expectLoaderError(() => parseTrx(bzip2), 'unsupported', /encrypted/);
  });

  test('not a zip is bad-magic', () => {
    expectLoaderError(() => parseTrx(readShared('tracts/tracks300.trk')), 'bad-magic', /zip/);
    expectLoaderError(() => parseTrx(new TextEncoder().encode('{"NB_STREAMLINES": 1}')), 'bad-magic');
    expectLoaderError(() => parseTrx(new Uint8Array([0x50, 0x4b, 0x01, 0x02, 0, 0])), 'bad-magic');
  });
});
