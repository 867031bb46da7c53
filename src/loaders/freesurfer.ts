/**
 * FreeSurfer binary surface (lh.pial, rh.white, ...) and per-vertex "curv" (lh.curv, lh.sulc,
 * lh.thickness, ...) readers, optionally gzip-compressed. Follow nibabel.freesurfer.io
 * (read_geometry, read_morph_data; nibabel 5.5). Everything is big-endian.
 *
 * Surface (triangle format): 3-byte magic ff ff fe, a create-stamp line and one more line
 * (FreeSurfer writes "created by <user> on <date>\n\n"), int32 vertex and face counts,
 * float32 x y z per vertex, int32 v0 v1 v2 per face, then an optional volume-info footer.
 *
 * Edge-case rules (nibabel 5.5 behaviour unless stated):
 *  - The stamp is the text up to the first "\n"; the next line is skipped whatever it holds
 *    (nibabel's two readline() calls). No line end before the file ends: 'truncated'.
 *    The stamp is decoded as UTF-8 with replacement characters (nibabel raises on bad UTF-8).
 *  - Quad surfaces (magic ff ff ff, or ff ff fd for the float "new quad" format) are
 *    'unsupported'; ff ff ff also starts a "new" curv file, so the message says so.
 *  - Negative counts: 'corrupt'. Counts whose arrays exceed maxBytes: 'too-large', before any
 *    allocation; arrays running past the end of the file: 'truncated'.
 *  - A face index < 0 or >= the vertex count: 'corrupt' (nibabel does not check).
 *  - Footer: int32 20 (or 2, 0, 20) then the lines valid, filename, volume, voxelsize, xras,
 *    yras, zras, cras as "key = value", as nibabel's read_geometry(read_metadata=True) parses
 *    them ('valid' and 'filename' as text, 'volume' as integers, the rest as floats; the rest
 *    of the file ignored). Another code, or no footer at all, gives volumeInfo null. A footer
 *    nibabel cannot parse also gives null, with the reason in header.volumeInfoWarning (nibabel
 *    raises only when asked for metadata; its default read ignores the footer entirely).
 *
 * Curv: "new" format ff ff ff, int32 vnum, fnum, vals_per_vertex, then vnum float32; or the
 * "old" format: 3-byte vnum (anything but ff ff ff / fe / fd), 3-byte fnum, vnum int16 / 100.
 *  - vals_per_vertex other than 1: 'unsupported' (FreeSurfer supports only 1; nibabel ignores it).
 *  - A surface passed to the curv reader (ff ff fe, ff ff fd): 'bad-magic'.
 *  - Old-format values are rounded to float32 (nibabel returns float64 of int16 / 100).
 *  - Bytes after the values are ignored, as nibabel does.
 */
import { LoaderError, checkSize, type LoaderOptions } from './errors.js';
import { asBytes, gunzipIfNeeded } from './gzip.js';
import { hostOrderCopy } from './byte-order.js';
import { headerGuard, type DeclaredSize } from './size-guard.js';
import type { FreeSurferVolumeInfo, Surface } from './types.js';

/** Magic numbers (first 3 bytes, big-endian) from nibabel.freesurfer.io. */
const TRIANGLE_MAGIC = 0xfffffe;
const QUAD_MAGIC = 0xffffff;
const NEW_QUAD_MAGIC = 0xfffffd;
/** The "new" curv format shares its magic with the quad surface. */
const NEW_CURV_MAGIC = 0xffffff;
const MAGIC_BYTES = 3;
/** Bytes of the int32 vertex and face counts after the stamp. */
const SURFACE_COUNTS_BYTES = 8;
/** Bytes of one vertex (3 float32) and one triangle (3 int32). */
const VERTEX_BYTES = 12;
const FACE_BYTES = 12;
/** New curv header: magic, vnum, fnum, vals_per_vertex (int32 each after the 3-byte magic). */
const NEW_CURV_HEADER_BYTES = 15;
/** Old curv header: 3-byte vnum and 3-byte fnum. */
const OLD_CURV_HEADER_BYTES = 6;
/** Old curv values are int16 hundredths. */
const OLD_CURV_SCALE = 100;
/** The footer's first int32 (or the third of [2, 0, 20]): TAG_OLD_SURF_GEOM's code. */
const VOLUME_INFO_CODE = 20;
/** Footer keys in the order nibabel requires them. */
const VOLUME_INFO_KEYS = ['valid', 'filename', 'volume', 'voxelsize', 'xras', 'yras', 'zras', 'cras'] as const;
const LINE_FEED = 0x0a;

function fail(code: 'bad-magic' | 'truncated' | 'unsupported' | 'corrupt', message: string): never {
  throw new LoaderError(code, message);
}

function magicOf(bytes: Uint8Array): number {
  return (bytes[0]! << 16) | (bytes[1]! << 8) | bytes[2]!;
}

/** Throws bad-magic (or unsupported, for quad surfaces) unless `bytes` start like a triangle surface (as far as they go). */
function checkSurfaceMagic(bytes: Uint8Array): void {
  const length = bytes.length;
  const triangle = [0xff, 0xff, 0xfe];
  for (let i = 0; i < Math.min(length, MAGIC_BYTES); i++) {
    if (bytes[i] === triangle[i]) continue;
    if (length >= MAGIC_BYTES) {
      const magic = magicOf(bytes);
      if (magic === QUAD_MAGIC || magic === NEW_QUAD_MAGIC) {
        fail(
          'unsupported',
          `This FreeSurfer file starts with the ${magic === QUAD_MAGIC ? 'quad (ff ff ff)' : 'new quad (ff ff fd)'} magic: quad surfaces are not supported, ` +
            'only triangle surfaces (ff ff fe). Convert it with mris_convert; if it is a per-vertex file (curv, sulc, thickness), read it with parseFreeSurferCurv.',
        );
      }
    }
    fail('bad-magic', 'This is not a FreeSurfer triangle surface: it must start with the bytes ff ff fe.');
  }
}

/** Longest create-stamp text read while looking for the surface's counts (real ones are one short line). */
const MAX_STAMP_BYTES = 1 << 16;

/**
 * What a FreeSurfer surface header declares of its file's length (magic, the two stamp lines, the
 * counts, then 12 bytes a vertex and a face; the volume-info footer falls in the slack), for the gzip guard.
 */
export function surfaceDeclaredSize(head: Uint8Array): DeclaredSize {
  if (head.length < MAGIC_BYTES) return { need: MAGIC_BYTES };
  checkSurfaceMagic(head);
  const stampEnd = head.indexOf(LINE_FEED, MAGIC_BYTES);
  const secondEnd = stampEnd < 0 ? -1 : head.indexOf(LINE_FEED, stampEnd + 1);
  if (secondEnd < 0) return head.length < MAX_STAMP_BYTES ? { need: Math.min(MAX_STAMP_BYTES, head.length * 2 + 64) } : null;
  const counts = secondEnd + 1;
  if (head.length < counts + SURFACE_COUNTS_BYTES) return { need: counts + SURFACE_COUNTS_BYTES };
  const view = new DataView(head.buffer, head.byteOffset, head.byteLength);
  const vertices = view.getInt32(counts, false);
  const faces = view.getInt32(counts + 4, false);
  if (vertices < 0 || faces < 0) return null;
  return { bytes: counts + SURFACE_COUNTS_BYTES + vertices * VERTEX_BYTES + faces * FACE_BYTES, what: `the surface header: ${vertices} vertices, ${faces} faces` };
}

/** What a FreeSurfer curv header declares of its file's length (new format: 15 + 4 bytes a value; old: 6 + 2), for the gzip guard. */
export function curvDeclaredSize(head: Uint8Array): DeclaredSize {
  if (head.length < MAGIC_BYTES) return { need: MAGIC_BYTES };
  const magic = magicOf(head);
  if (magic === NEW_CURV_MAGIC) {
    if (head.length < NEW_CURV_HEADER_BYTES) return { need: NEW_CURV_HEADER_BYTES };
    const view = new DataView(head.buffer, head.byteOffset, head.byteLength);
    const values = view.getInt32(3, false) * Math.max(1, view.getInt32(11, false));
    return values >= 0 ? { bytes: NEW_CURV_HEADER_BYTES + values * 4, what: `the curv header: ${values} values` } : null;
  }
  if (magic === TRIANGLE_MAGIC || magic === NEW_QUAD_MAGIC) return null;
  return { bytes: OLD_CURV_HEADER_BYTES + magic * 2, what: `the old-format curv header: ${magic} values` };
}

/** Parses a FreeSurfer triangle surface (raw or gzip) into vertex positions, triangle indices and its header. */
export function parseFreeSurferSurface(input: ArrayBuffer | ArrayBufferView, options?: LoaderOptions): Surface {
  const bytes = gunzipIfNeeded(asBytes(input), options, 'the FreeSurfer surface', headerGuard(surfaceDeclaredSize));
  const length = bytes.length;
  checkSurfaceMagic(bytes);
  if (length < MAGIC_BYTES) {
    fail('truncated', length === 0 ? 'The file is empty: there is no FreeSurfer surface to read.' : `The FreeSurfer surface has only ${length} bytes: the file is truncated.`);
  }

  // Two lines: the create stamp, then one more (normally empty).
  const stampEnd = bytes.indexOf(LINE_FEED, MAGIC_BYTES);
  const secondEnd = stampEnd < 0 ? -1 : bytes.indexOf(LINE_FEED, stampEnd + 1);
  if (secondEnd < 0) {
    fail('truncated', 'The FreeSurfer surface ends inside its create-stamp lines (expected text ending in "\\n\\n" after the magic): the file is truncated.');
  }
  const createStamp = new TextDecoder('utf-8').decode(bytes.subarray(MAGIC_BYTES, stampEnd));
  let pos = secondEnd + 1;
  if (length - pos < SURFACE_COUNTS_BYTES) {
    fail('truncated', `The FreeSurfer surface ends ${length - pos} byte(s) into its vertex and face counts (byte ${pos}): the file is truncated.`);
  }
  const view = new DataView(bytes.buffer, bytes.byteOffset, length);
  const nVertices = view.getInt32(pos, false);
  const nFaces = view.getInt32(pos + 4, false);
  pos += SURFACE_COUNTS_BYTES;
  if (nVertices < 0 || nFaces < 0) {
    fail('corrupt', `The FreeSurfer surface header gives ${nVertices} vertices and ${nFaces} faces; counts cannot be negative, so the file is corrupt.`);
  }
  const vertexBytes = nVertices * VERTEX_BYTES;
  const faceBytes = nFaces * FACE_BYTES;
  checkSize(vertexBytes + faceBytes, options, `The FreeSurfer surface's ${nVertices} vertices and ${nFaces} faces`);
  if (length - pos < vertexBytes + faceBytes) {
    fail(
      'truncated',
      `The FreeSurfer surface header gives ${nVertices} vertices and ${nFaces} faces (${vertexBytes + faceBytes} bytes from byte ${pos}), ` +
        `but only ${length - pos} bytes follow: the file is truncated.`,
    );
  }

  const positions = new Float32Array(hostOrderCopy(bytes, pos, vertexBytes, 4, false));
  pos += vertexBytes;
  const indices = new Uint32Array(hostOrderCopy(bytes, pos, faceBytes, 4, false));
  pos += faceBytes;
  // The words were int32: a negative index shows up as >= 2^31, so one comparison covers both.
  for (let i = 0; i < indices.length; i++) {
    if (indices[i]! >= nVertices) {
      const face = Math.floor(i / 3);
      const signed = indices[i]! | 0;
      fail(
        'corrupt',
        `FreeSurfer surface face ${face} uses vertex ${signed}, but the surface has ${nVertices} vertices (valid indices 0 to ${nVertices - 1}): the file is corrupt.`,
      );
    }
  }

  const footer = readVolumeInfo(bytes, pos);
  const header: Surface['header'] = { createStamp, volumeInfo: footer.info };
  if (footer.warning !== undefined) header.volumeInfoWarning = footer.warning;
  return { positions, indices, header };
}

/** nibabel's _read_volume_info, returning null (and why) where nibabel would warn or raise. */
function readVolumeInfo(bytes: Uint8Array, start: number): { info: FreeSurferVolumeInfo | null; warning?: string } {
  const left = bytes.length - start;
  if (left === 0) return { info: null };
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  const int = (k: number) => (start + 4 * (k + 1) <= bytes.length ? view.getInt32(start + 4 * k, false) : NaN);
  let head: number[];
  if (int(0) === VOLUME_INFO_CODE) head = [VOLUME_INFO_CODE];
  else if (int(0) === 2 && int(1) === 0 && int(2) === VOLUME_INFO_CODE) head = [2, 0, VOLUME_INFO_CODE];
  else return { info: null, warning: `${left} byte(s) after the faces do not start with the volume-info code 20 (or 2 0 20); they are ignored.` };

  let pos = start + 4 * head.length;
  const decoder = new TextDecoder('utf-8');
  const values: Record<string, string | number[]> = {};
  for (const key of VOLUME_INFO_KEYS) {
    let end = bytes.indexOf(LINE_FEED, pos);
    end = end < 0 ? bytes.length : end;
    const line = decoder.decode(bytes.subarray(pos, end));
    pos = end + 1;
    const pair = line.split('=');
    if (pair.length !== 2 || pair[0]!.trim() !== key) {
      return { info: null, warning: `The volume-info footer could not be parsed: expected a "${key} = ..." line, found "${line.slice(0, 80)}".` };
    }
    const value = pair[1]!;
    if (key === 'valid' || key === 'filename') {
      values[key] = value.trim();
      continue;
    }
    const words = value.trim() === '' ? [] : value.trim().split(/\s+/);
    const numbers = words.map((w) => (key === 'volume' ? (/^[+-]?\d+$/.test(w) ? Number(w) : NaN) : Number(w)));
    if (numbers.some((n) => Number.isNaN(n))) {
      return { info: null, warning: `The volume-info footer's ${key} line "${line.slice(0, 80)}" does not hold ${key === 'volume' ? 'integers' : 'numbers'}.` };
    }
    values[key] = numbers;
  }
  return {
    info: {
      head,
      valid: values.valid as string,
      filename: values.filename as string,
      volume: values.volume as number[],
      voxelsize: values.voxelsize as number[],
      xras: values.xras as number[],
      yras: values.yras as number[],
      zras: values.zras as number[],
      cras: values.cras as number[],
    },
  };
}

/** Parses a FreeSurfer per-vertex file (curv, sulc, thickness, area...; new or old format, raw or gzip) into one value per vertex. */
export function parseFreeSurferCurv(input: ArrayBuffer | ArrayBufferView, options?: LoaderOptions): Float32Array {
  const bytes = gunzipIfNeeded(asBytes(input), options, 'the FreeSurfer curv file', headerGuard(curvDeclaredSize));
  const length = bytes.length;
  if (length < MAGIC_BYTES) {
    fail('truncated', length === 0 ? 'The file is empty: there are no per-vertex values to read.' : `The FreeSurfer curv file has only ${length} bytes: the file is truncated.`);
  }
  const view = new DataView(bytes.buffer, bytes.byteOffset, length);
  const magic = magicOf(bytes);
  if (magic === TRIANGLE_MAGIC || magic === NEW_QUAD_MAGIC) {
    fail('bad-magic', 'This is a FreeSurfer surface (geometry), not a per-vertex curv file: read it with parseFreeSurferSurface.');
  }
  if (magic === NEW_CURV_MAGIC) {
    if (length < NEW_CURV_HEADER_BYTES) {
      fail('truncated', `The FreeSurfer curv file has ${length} bytes, fewer than its ${NEW_CURV_HEADER_BYTES}-byte header: the file is truncated.`);
    }
    const nVertices = view.getInt32(3, false);
    const valuesPerVertex = view.getInt32(11, false);
    if (nVertices < 0) fail('corrupt', `The FreeSurfer curv header gives ${nVertices} vertices; a count cannot be negative, so the file is corrupt.`);
    if (valuesPerVertex !== 1) {
      fail('unsupported', `The FreeSurfer curv file stores ${valuesPerVertex} values per vertex; only 1 (curv, sulc, thickness, ...) is supported, as in FreeSurfer.`);
    }
    const dataBytes = nVertices * 4;
    checkSize(dataBytes, options, `The ${nVertices} FreeSurfer curv values`);
    if (length - NEW_CURV_HEADER_BYTES < dataBytes) {
      fail(
        'truncated',
        `The FreeSurfer curv header gives ${nVertices} values (${dataBytes} bytes) but only ${length - NEW_CURV_HEADER_BYTES} bytes follow the header: the file is truncated.`,
      );
    }
    return new Float32Array(hostOrderCopy(bytes, NEW_CURV_HEADER_BYTES, dataBytes, 4, false));
  }
  // Old format: the magic bytes are the vertex count.
  if (length < OLD_CURV_HEADER_BYTES) {
    fail('truncated', `The file has ${length} bytes, fewer than the ${OLD_CURV_HEADER_BYTES}-byte header of an old-format FreeSurfer curv file: the file is truncated.`);
  }
  const nVertices = magic;
  const dataBytes = nVertices * 2;
  // The cap is on what is returned: float32, twice the stored int16.
  checkSize(nVertices * Float32Array.BYTES_PER_ELEMENT, options, `The ${nVertices} FreeSurfer curv values`);
  if (length - OLD_CURV_HEADER_BYTES < dataBytes) {
    fail(
      'truncated',
      `Read as an old-format FreeSurfer curv file (no ff ff ff magic) it gives ${nVertices} values (${dataBytes} bytes), but only ` +
        `${length - OLD_CURV_HEADER_BYTES} bytes follow the header: the file is truncated, or it is not a curv file.`,
    );
  }
  const out = new Float32Array(nVertices);
  for (let i = 0; i < nVertices; i++) out[i] = view.getInt16(OLD_CURV_HEADER_BYTES + 2 * i, false) / OLD_CURV_SCALE;
  return out;
}

