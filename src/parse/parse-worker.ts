// The parse worker: NIfTI/MGH volumes and TRK/TCK/TRX tracts are parsed here, and tracts also packed
// for the GPU (quantised vertices, line and simplified indices), so the page stays responsive while a
// large file is read. The results' buffers are transferred back, not copied. Built as
// dist/parse-worker.js; src/parse/client.ts starts it next to the element's bundle.
import { LoaderError } from '../loaders/errors.js';
import { parseTractogram, parseVolume } from '../loaders/index.js';
import { packTracts } from '../tracts/tract-style.js';
import { buffersOf, type ParseReply, type ParseRequest } from './protocol.js';

interface WorkerScope {
  onmessage: ((event: MessageEvent<ParseRequest>) => void) | null;
  postMessage(message: ParseReply, transfer?: ArrayBuffer[]): void;
}
const scope = globalThis as unknown as WorkerScope;

scope.onmessage = (event) => {
  const request = event.data;
  try {
    if (request.kind === 'volume') {
      const volume = parseVolume(request.bytes);
      scope.postMessage({ id: request.id, ok: true, volume }, buffersOf(volume.data));
      return;
    }
    const tracts = parseTractogram(request.bytes);
    const { geometry, problems } = packTracts(tracts, request.tractColor, request.tractGroups);
    const transfer = buffersOf(
      tracts.points,
      tracts.offsets,
      geometry.vertices,
      geometry.lineIndices,
      geometry.simplifiedLines,
      geometry.draftLines,
      geometry.lengthsMm,
      geometry.sourceStreamline,
    );
    scope.postMessage({ id: request.id, ok: true, packed: { tracts, geometry, problems } }, transfer);
  } catch (error) {
    const code = error instanceof LoaderError ? error.code : 'internal';
    scope.postMessage({ id: request.id, ok: false, code, message: error instanceof Error ? error.message : String(error) });
  }
};

scope.postMessage({ ready: true });
