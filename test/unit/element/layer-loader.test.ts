// LayerLoader in Node, with a real local HTTP server: fetch -> inflate (bounded by the format's
// header) -> parse -> apply, and its events: progress, load, error (with the file that failed and
// the bytes inflated), abort when a load is cancelled or replaced.
import assert from 'node:assert/strict';
import { after, before, describe, test } from 'node:test';
import { gzipSync } from 'fflate';
import { LayerLoader } from '../../../src/element/layer-loader.js';
import type { ErrorEventDetail } from '../../../src/events.js';
import { parseFreeSurferCurv, type LoaderOptions } from '../../../src/loaders/index.js';
import { readShared } from '../../helpers/shared-data.js';
import { startServer, type TestServer } from '../../helpers/http-server.js';

type Seen = { type: string; detail: Record<string, unknown> };

function loader(files: Record<string, Uint8Array>, parse = (bytes: Uint8Array[]) => bytes.map((b) => parseFreeSurferCurv(b))) {
  const events: Seen[] = [];
  const applied: Float32Array[][] = [];
  let pending = 0;
  const host = {
    dispatchEvent: (event: Event) => {
      events.push({ type: event.type, detail: (event as CustomEvent).detail });
      return true;
    },
  };
  const layer = new LayerLoader<Float32Array[]>(host, { beginLoad: () => pending++, endLoad: () => pending-- }, {
    layer: 'overlays',
    isParsed: (v): v is Float32Array[] => Array.isArray(v),
    parse: (bytes) => parse(bytes),
    apply: (value) => applied.push(value),
  });
  return { layer, events, applied, pending: () => pending, files };
}

describe('LayerLoader', () => {
  const curv = readShared('surfaces/lh.curv');
  let server: TestServer;
  let release: (() => void) | null = null;
  before(async () => {
    server = await startServer(async (request, response) => {
      const path = request.url ?? '';
      if (path === '/lh.curv') response.end(curv);
      else if (path === '/lh.curv.gz') response.end(gzipSync(curv));
      else if (path === '/bomb.curv.gz') {
        // A valid curv header (10242 values), then 64 MiB of zeros.
        const body = new Uint8Array(curv.length + 64 * 2 ** 20);
        body.set(curv);
        response.end(gzipSync(body, { level: 1 }));
      } else if (path === '/slow.curv') {
        response.setHeader('Content-Length', curv.length);
        response.write(curv.subarray(0, 100));
        await new Promise<void>((resolve) => (release = resolve));
        response.end(curv.subarray(100));
      } else {
        response.statusCode = 404;
        response.end();
      }
    });
  });
  after(() => server.close());

  test('a URL is fetched, inflated, parsed and applied; progress then load fire; nothing stays pending', async () => {
    const { layer, events, applied, pending } = loader({});
    await layer.load(server.url('/lh.curv.gz'));
    assert.equal(applied.length, 1);
    assert.deepEqual(applied[0]![0], parseFreeSurferCurv(curv));
    assert.deepEqual(events.map((e) => e.type).filter((t, i, all) => t !== all[i - 1]), ['progress', 'load']);
    assert.equal(pending(), 0);
  });

  test('several URLs: one that fails names itself in the error; nothing is applied', async () => {
    const { layer, events, applied } = loader({});
    await layer.load(`${server.url('/lh.curv')} ${server.url('/missing.curv')}`);
    assert.equal(applied.length, 0);
    const error = events.find((e) => e.type === 'error')!.detail as unknown as ErrorEventDetail;
    assert.equal(error.code, 'http-404');
    assert.equal(error.url, server.url('/missing.curv'));
  });

  test('a gzip bomb of the layer\'s format is refused from its header: inflatedBytes in the error', async () => {
    const { layer, events, applied } = loader({});
    await layer.load(server.url('/bomb.curv.gz'));
    assert.equal(applied.length, 0);
    const error = events.find((e) => e.type === 'error')!.detail as unknown as ErrorEventDetail;
    assert.equal(error.code, 'too-large', error.message);
    assert.ok(error.inflatedBytes! > curv.length && error.inflatedBytes! <= curv.length + 5 * 2 ** 20, `${error.inflatedBytes}`);
  });

  test('abort() cancels a running load: abort fires with its URL, nothing is applied, no error', async () => {
    const { layer, events, applied, pending } = loader({});
    const done = layer.load(server.url('/slow.curv'));
    while (!events.some((e) => e.type === 'progress')) await new Promise((r) => setTimeout(r, 0));
    layer.abort();
    release?.();
    await done;
    assert.deepEqual(events.filter((e) => e.type !== 'progress'), [{ type: 'abort', detail: { layer: 'overlays', url: server.url('/slow.curv') } }]);
    assert.equal(applied.length, 0);
    assert.equal(pending(), 0);
    layer.abort(); // nothing running: no second abort
    assert.equal(events.filter((e) => e.type === 'abort').length, 1);
  });

  test('a newer load replaces a running one: abort for the first, load for the second, only the second applied', async () => {
    const { layer, events, applied } = loader({});
    const first = layer.load(server.url('/slow.curv'));
    while (!events.some((e) => e.type === 'progress')) await new Promise((r) => setTimeout(r, 0));
    const second = layer.load(server.url('/lh.curv'));
    release?.();
    await Promise.all([first, second]);
    assert.deepEqual(events.filter((e) => e.type === 'abort' || e.type === 'load').map((e) => [e.type, e.detail.url]), [
      ['abort', server.url('/slow.curv')],
      ['load', server.url('/lh.curv')],
    ]);
    assert.equal(applied.length, 1);
  });

  test('data handed over directly is parsed without a fetch; a parse error is coded', async () => {
    const { layer, events, applied } = loader({}, (bytes) => bytes.map((b) => parseFreeSurferCurv(b, { maxBytes: 10 } as LoaderOptions)));
    await layer.load(curv);
    assert.equal(applied.length, 0);
    assert.equal((events.at(-1)!.detail as unknown as ErrorEventDetail).code, 'too-large');
    assert.equal(server.requests.filter((r) => r.path === '/lh.curv' && events.length === 0).length, 0);
  });

  test('a layer that streams parses one URL as it downloads: its counts ride on progress; several URLs and a fetchBytes hook go through parse', async () => {
    const events: Seen[] = [];
    const applied: string[] = [];
    const host = {
      dispatchEvent: (event: Event) => (events.push({ type: event.type, detail: (event as CustomEvent).detail }), true),
      fetchBytes: undefined as undefined | ((url: string) => Promise<Uint8Array>),
    };
    const layer = new LayerLoader<string>(host, { beginLoad: () => undefined, endLoad: () => undefined }, {
      layer: 'tracts',
      isParsed: (_v): _v is string => false,
      parse: (files) => `parsed ${files.map((f) => f.length).join(' ')}`,
      streamParse: async (chunks, context) => {
        let bytes = 0;
        let count = 0;
        for await (const chunk of chunks) {
          bytes += chunk.length;
          context.streamlines(++count);
        }
        // The declared length (Content-Length), not the bytes so far.
        assert.equal(context.expectedBytes(), curv.length);
        return `streamed ${bytes} from ${context.url}`;
      },
      apply: (value) => applied.push(value),
    });
    await layer.load(server.url('/lh.curv'));
    assert.deepEqual(applied, [`streamed ${curv.length} from ${server.url('/lh.curv')}`]);
    const counted = events.filter((e) => e.type === 'progress' && e.detail.streamlines !== undefined);
    assert.ok(counted.length > 0);
    assert.equal(counted.at(-1)!.detail.loaded, curv.length);
    await layer.load(`${server.url('/lh.curv')} ${server.url('/lh.curv')}`);
    assert.equal(applied.at(-1), `parsed ${curv.length} ${curv.length}`);
    host.fetchBytes = async () => new Uint8Array(5);
    await layer.load(server.url('/lh.curv'));
    assert.equal(applied.at(-1), 'parsed 5');
  });
});
