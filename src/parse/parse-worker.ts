// The parse worker: NIfTI/MGH volumes and TRK/TCK/TRX tracts are inflated and parsed here, and tracts
// also packed for the GPU (quantised vertices, line and simplified indices), so the page stays
// responsive while a large file is read. The results' buffers are transferred back, not copied.
// Built as dist/parse-worker.js; src/parse/client.ts starts it next to the element's bundle.
import { LoaderError } from '../loaders/errors.js';
import { parseTractsFile, parseVolumeFile } from './parse-files.js';
import { buffersOf, type ParseReply, type ParseRequest } from './protocol.js';

interface WorkerScope {
  onmessage: ((event: MessageEvent<ParseRequest>) => void) | null;
  postMessage(message: ParseReply, transfer?: ArrayBuffer[]): void;
}
const scope = globalThis as unknown as WorkerScope;

async function answer(request: ParseRequest): Promise<void> {
  try {
    if (request.kind === 'volume') {
      const volume = await parseVolumeFile(request.bytes, request.cut);
      scope.postMessage({ id: request.id, ok: true, volume }, buffersOf(volume.data));
      return;
    }
    const packed = await parseTractsFile(request.bytes, request.packing);
    const { tracts, geometry } = packed;
    const transfer = buffersOf(
      tracts.points,
      tracts.offsets,
      geometry.vertices,
      geometry.lineIndices,
      geometry.simplifiedLines,
      geometry.simplifiedVertices,
      geometry.simplifiedVertexStarts,
      geometry.simplifiedScalars,
      geometry.scalars,
      geometry.tractHashes,
      geometry.lineStarts,
      geometry.simplifiedStarts,
      geometry.vertexStarts,
      geometry.lengthsMm,
      geometry.sourceStreamline,
    );
    scope.postMessage({ id: request.id, ok: true, packed }, transfer);
  } catch (error) {
    const reply: ParseReply = {
      id: request.id,
      ok: false,
      code: error instanceof LoaderError ? error.code : 'internal',
      message: error instanceof Error ? error.message : String(error),
    };
    if (error instanceof LoaderError && error.inflatedBytes !== undefined) reply.inflatedBytes = error.inflatedBytes;
    scope.postMessage(reply);
  }
}

scope.onmessage = (event) => void answer(event.data);

scope.postMessage({ ready: true });
