// Gzip bombs refused from the header: most formats say in their header how many bytes follow it
// (NIfTI: vox_offset + voxels; MGH: voxels + the tail; TRK: n_count records; FreeSurfer surfaces and
// curv files: vertex and face counts). While a gzip stream inflates, a SizeGuard reads the header as
// soon as its bytes are out and from then on bounds the stream: the inflaters (src/loaders/gzip.ts,
// src/net/decompress.ts) stop with `too-large` the moment the output passes the header's claim plus
// TRAILING_SLACK_BYTES, after inflating at most one small input step more.
import { LoaderError, formatBytes } from './errors.js';

/**
 * Bytes a file may hold past what its header declares: padding some writers add, MGH tags, the
 * volume-info footer of a surface, and the like. More than that is refused.
 */
export const TRAILING_SLACK_BYTES = 2 ** 20;
/** A header that needs more than this many bytes to be read says nothing we use: no bound. */
const MAX_HEAD_BYTES = 2 ** 20;

/** What a header says about the length of its file. */
export type DeclaredSize =
  /** The file holds at most `bytes` bytes (before TRAILING_SLACK_BYTES); `what` says how that was counted. */
  | { bytes: number; what: string }
  /** The header is not complete yet: call again with at least `need` bytes. */
  | { need: number }
  /** The format does not say (or not from its header alone). */
  | null;

/** Reads a declared size from the first bytes of a file; may throw the LoaderError its parser would (a bad magic). */
export type DeclaredSizeReader = (head: Uint8Array) => DeclaredSize;

/** Bounds one inflating stream by what its header declares. */
export interface SizeGuard {
  /**
   * Gives the guard the next inflated chunk; returns the most bytes the whole file may hold
   * (Infinity while not known or not declared). Throws a LoaderError when the head shows the file
   * cannot be valid.
   */
  push(chunk: Uint8Array): number;
  /** How the bound was counted, for the refusal's message (empty while there is none). */
  readonly basis: string;
  /** True once the header was read (or found to declare nothing). */
  readonly decided: boolean;
  /**
   * True when the bound can no longer shrink. False while it is still being worked out from the
   * stream (TRK records walked one by one): the inflater then keeps its steps small relative to what
   * it has inflated, so a stream that ends its records and goes on is stopped soon after.
   */
  readonly final: boolean;
}

/** A guard that reads the file's header with `read` once enough bytes are out, then keeps that bound. */
export function headerGuard(read: DeclaredSizeReader): SizeGuard {
  return new HeaderGuard(read);
}

/** A guard for streams whose format declares nothing: no bound (the inflater's cap still holds). */
export const UNBOUNDED: SizeGuard = { push: () => Infinity, basis: '', decided: true, final: true };

class HeaderGuard implements SizeGuard {
  private chunks: Uint8Array[] = [];
  private length = 0;
  private need = 4;
  private limit: number | null = null;
  basis = '';

  get decided(): boolean {
    return this.limit !== null;
  }

  get final(): boolean {
    return this.limit !== null;
  }

  constructor(private readonly read: DeclaredSizeReader) {}

  push(chunk: Uint8Array): number {
    if (this.limit !== null) return this.limit;
    this.chunks.push(chunk);
    this.length += chunk.length;
    while (this.limit === null && this.length >= this.need) {
      const declared = this.read(this.head(this.need));
      if (declared && 'need' in declared && declared.need > this.need && declared.need <= MAX_HEAD_BYTES) {
        this.need = declared.need;
        continue;
      }
      if (declared && 'bytes' in declared && Number.isFinite(declared.bytes)) {
        this.limit = declared.bytes + TRAILING_SLACK_BYTES;
        this.basis = declared.what;
      } else {
        this.limit = Infinity;
      }
      this.chunks = [];
    }
    return this.limit ?? Infinity;
  }

  /** The first `n` bytes seen (n <= length). */
  private head(n: number): Uint8Array {
    const first = this.chunks[0]!;
    return first.length >= n ? first.subarray(0, n) : concatHead(this.chunks, n);
  }
}

/** The refusal of a stream that inflated past its header's claim, carrying the bytes inflated (`inflatedBytes`). */
export function beyondDeclaredSize(what: string, guard: SizeGuard, limit: number, inflated: number): LoaderError {
  return new LoaderError(
    'too-large',
    `${what} is gzip-compressed and inflates past what its header declares (${guard.basis}: at most ${formatBytes(limit)} with ` +
      `${formatBytes(TRAILING_SLACK_BYTES)} allowed after it); stopped after ${formatBytes(inflated)}. The file is damaged or a decompression bomb.`,
    { inflatedBytes: inflated },
  );
}

/** Deflate's largest expansion (a run of one byte): output bytes per input byte. */
export const DEFLATE_MAX_RATIO = 1032;
/** Bounds of the compressed bytes handed to an inflater per step. */
export const MIN_INFLATE_STEP_BYTES = 256;
export const MAX_INFLATE_STEP_BYTES = 1 << 16;

/** While a guard's bound is not final, one step may inflate at most this share of what was inflated so far. */
const PROVISIONAL_STEP_SHARE = 1 / 4;

/**
 * Compressed bytes to inflate next so that the output cannot pass `limit` (the header's bound, or
 * the inflater's cap) by more than 264 KB: each step inflates to at most DEFLATE_MAX_RATIO times its
 * input. Small (256 bytes, at most 264 KB out) until the guard has read the header, then as large as
 * the room left allows; while the bound is not final (TRK records being walked), also at most a
 * quarter of what came out so far, so the stream is stopped within that of where the records end.
 * (Steps are not smaller still because each costs a stream round trip: 4 KiB steps inflated a 30 MB
 * stream 3x slower than 64 KiB ones in Node's DecompressionStream.)
 */
export function inflateStepBytes(guard: SizeGuard, limit: number, inflated: number): number {
  if (!guard.decided) return MIN_INFLATE_STEP_BYTES;
  let bytes = Math.floor((limit - inflated) / DEFLATE_MAX_RATIO);
  if (!guard.final) bytes = Math.min(bytes, Math.floor((inflated * PROVISIONAL_STEP_SHARE) / DEFLATE_MAX_RATIO));
  return Math.min(MAX_INFLATE_STEP_BYTES, Math.max(MIN_INFLATE_STEP_BYTES, bytes));
}

/**
 * A guard chosen from the first `headBytes` bytes (the magic): `choose` returns the format's guard
 * (or throws the LoaderError of a file that is no such format); the bytes seen so far are replayed
 * into it.
 */
export function chosenGuard(headBytes: number, choose: (head: Uint8Array) => SizeGuard): SizeGuard {
  let chosen: SizeGuard | null = null;
  const seen: Uint8Array[] = [];
  let length = 0;
  return {
    push(chunk: Uint8Array): number {
      if (chosen) return chosen.push(chunk);
      seen.push(chunk);
      length += chunk.length;
      if (length < headBytes) return Infinity;
      const head = seen.length === 1 ? chunk : concatHead(seen, headBytes);
      chosen = choose(head.subarray(0, headBytes));
      let bound = Infinity;
      for (const earlier of seen) bound = chosen.push(earlier);
      seen.length = 0;
      return bound;
    },
    get basis() {
      return chosen?.basis ?? '';
    },
    get decided() {
      return chosen?.decided ?? false;
    },
    get final() {
      return chosen?.final ?? false;
    },
  };
}

function concatHead(chunks: Uint8Array[], n: number): Uint8Array {
  const out = new Uint8Array(n);
  let at = 0;
  for (const chunk of chunks) {
    if (at >= n) break;
    const take = chunk.subarray(0, n - at);
    out.set(take, at);
    at += take.length;
  }
  return out;
}
