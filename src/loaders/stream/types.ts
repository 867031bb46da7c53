// What the incremental tractogram parsers hand out: batches of complete streamlines as the bytes
// arrive, then, at the end of the stream, what only the whole file can say (the header's counts,
// TRX's per-streamline arrays and groups).
import type { TrxArray } from '../types.js';

/** Per-point or per-streamline values of a batch, `components` floats per row. */
export interface BatchValues {
  components: number;
  values: Float32Array;
}

/** Complete streamlines, in file order: streamline `firstStreamline + i` spans points offsets[i] .. offsets[i+1]-1. */
export interface StreamlineBatch {
  /** Index in the file of the batch's first streamline. */
  firstStreamline: number;
  /** x, y, z in RAS+ mm (as parseTrk / parseTck / parseTrx return them). */
  points: Float32Array;
  /** n + 1 entries, in points, from 0. */
  offsets: Uint32Array;
  /** A selection read by ranges: the file index of each of the batch's streamlines (firstStreamline counts in the selection). */
  sourceStreamlines?: Uint32Array;
  /** TRK per-point scalars (by nibabel's names), for this batch's points. */
  dataPerPoint?: Record<string, BatchValues>;
  /** TRK per-streamline properties, for this batch's streamlines. */
  dataPerStreamline?: Record<string, BatchValues>;
}

/** What a stream says once it has ended: the header record the batch parser returns, and the totals. */
export interface StreamEnd {
  /** Exactly the `header` parseTrk / parseTck / parseTrx return for the same bytes. */
  header: Record<string, unknown>;
  streamlines: number;
  points: number;
}

/** The end of a TRX stream: also its arrays, as parseTrx returns them (dpv rows for every vertex). */
export interface TrxStreamEnd extends StreamEnd {
  dps: Record<string, TrxArray>;
  dpv: Record<string, TrxArray>;
  groups: Record<string, Uint32Array>;
  dpg: Record<string, Record<string, TrxArray>>;
}

/** An incremental parser: bytes in order, in chunks of any size; batches out as streamlines complete. */
export interface TractogramStreamParser<End extends StreamEnd = StreamEnd> {
  /** Feeds the next bytes; returns the streamlines they completed (none, or one batch). Throws a LoaderError. */
  push(chunk: Uint8Array): StreamlineBatch[];
  /** The stream has ended: the last streamlines (if any), and what the whole file says. Throws a LoaderError (often 'truncated'). */
  end(): { batches: StreamlineBatch[]; end: End };
  /** Streamlines handed out so far. */
  readonly streamlines: number;
  /** Bytes the parser holds now: input waiting to be parsed, the unfinished streamline, small arrays (not the batches it gave). */
  readonly retainedBytes: number;
}
