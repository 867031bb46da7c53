// Tractograms read while they download: incremental TRK / TCK / TRX parsers and the driver that
// inflates gzip and picks the parser by content. See docs/large-data.md.
export { TrkStreamParser } from './trk-stream.js';
export { TckStreamParser } from './tck-stream.js';
export { TrxStreamParser } from './trx-stream.js';
export { streamTractogram, createStreamParser, chunksOf, type StreamTractogramOptions, type StreamProgress, type StreamedTractogram } from './stream-tractogram.js';
export { gunzipStream, type GunzipStreamOptions } from './gzip-stream.js';
export type { BatchValues, StreamEnd, StreamlineBatch, TractogramStreamParser, TrxStreamEnd } from './types.js';
