// The parse worker: NIfTI/MGH volumes and TRK/TCK/TRX tracts are inflated and parsed here, and tracts
// also packed for the GPU (quantised vertices, line and simplified indices), so the page stays
// responsive while a large file is read. The results' buffers are transferred back, not copied.
// Built as dist/parse-worker.js; src/parse/client.ts starts it next to the element's bundle.
import { LoaderError } from '../loaders/errors.js';
import { parseTractsFile, parseVolumeFile } from './parse-files.js';
import { ChunkQueue } from './chunk-queue.js';
import { buffersOf, geometryBuffers, packedBuffers, type PackedTracts, type ParseReply, type ParseRequest, type SelectRequest, type StreamRequest } from './protocol.js';
import { SelectionStore } from './selection-store.js';
import { streamPackedTracts } from './stream-tracts.js';

interface WorkerScope {
  onmessage: ((event: MessageEvent<ParseRequest>) => void) | null;
  postMessage(message: ParseReply, transfer?: ArrayBuffer[]): void;
}
const scope = globalThis as unknown as WorkerScope;

const selections = new SelectionStore();

function select(request: SelectRequest): void {
  try {
    const selection = selections.handle(request);
    if (selection) scope.postMessage({ id: request.id, ok: true, selection }, buffersOf(selection));
  } catch (error) {
    scope.postMessage(failure(request.id, error));
  }
}

async function answer(request: Extract<ParseRequest, { kind: 'volume' | 'tracts' }>): Promise<void> {
  try {
    if (request.kind === 'volume') {
      const volume = await parseVolumeFile(request.bytes, request.cut);
      scope.postMessage({ id: request.id, ok: true, volume }, buffersOf(volume.data));
      return;
    }
    postPacked(request.id, await parseTractsFile(request.bytes, request.packing));
  } catch (error) {
    scope.postMessage(failure(request.id, error));
  }
}

/**
 * Answers with packed tracts in two replies: the packed arrays first (the page uploads them and lets
 * them go), then the tractogram, so that the page never holds both (about 1.85 GB at a million streamlines).
 */
function postPacked(id: number, { tracts, geometry, problems }: PackedTracts): void {
  scope.postMessage({ id, geometry }, geometryBuffers(geometry));
  scope.postMessage({ id, ok: true, afterGeometry: { tracts, problems } }, buffersOf(tracts.points, tracts.offsets));
}

function failure(id: number, error: unknown): ParseReply {
  const reply: ParseReply = {
    id,
    ok: false,
    code: error instanceof LoaderError ? error.code : 'internal',
    message: error instanceof Error ? error.message : String(error),
  };
  if (error instanceof LoaderError && error.inflatedBytes !== undefined) reply.inflatedBytes = error.inflatedBytes;
  return reply;
}

/** A tractogram arriving chunk by chunk; `shown` ends the hold of the last partial picture sent. */
interface TractStream {
  queue: ChunkQueue;
  abort: AbortController;
  expectedBytes: number;
  shown(): void;
}

/** The streams, by id. */
const streams = new Map<number, TractStream>();

function onStream(request: StreamRequest): void {
  if (request.kind === 'tracts-stream') {
    const queue = new ChunkQueue();
    const abort = new AbortController();
    const stream: TractStream = { queue, abort, expectedBytes: 0, shown: () => undefined };
    // Parsing waits while the page draws a partial picture: until it answers `shown` (streamPackedTracts waits at most PICTURE_HOLD_MAX_MS).
    const held = () => new Promise<void>((resolve) => (stream.shown = resolve));
    streams.set(request.id, stream);
    const { id } = request;
    streamPackedTracts(
      queue,
      request.packing,
      {
        onPartial: (partial) => {
          scope.postMessage({ id, partial }, packedBuffers(partial));
          return held();
        },
        onProgress: (streamlines) => scope.postMessage({ id, streamlines }),
        expectedBytes: () => stream.expectedBytes,
      },
      abort.signal,
    )
      .then((packed) => postPacked(id, packed))
      .catch((error: unknown) => {
        if (!abort.signal.aborted) scope.postMessage(failure(id, error));
      })
      .finally(() => streams.delete(id));
    return;
  }
  const stream = streams.get(request.id);
  if (!stream) return;
  if (request.kind === 'chunk') {
    stream.expectedBytes = request.expectedBytes;
    stream.queue.push(request.bytes);
  }
  else if (request.kind === 'shown') stream.shown();
  else if (request.kind === 'end') stream.queue.close();
  else {
    stream.shown();
    stream.abort.abort();
    stream.queue.fail(new Error('cancelled'));
    streams.delete(request.id);
  }
}

scope.onmessage = (event) => {
  const request = event.data;
  if (request.kind === 'volume' || request.kind === 'tracts') void answer(request);
  else if (request.kind === 'select' || request.kind === 'select-drop') select(request);
  else onStream(request);
};

scope.postMessage({ ready: true });
