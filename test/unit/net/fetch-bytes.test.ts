// fetchBytes against a real local HTTP server: progress as the bytes arrive, HTTP failures as codes,
// aborts, requestInit headers on every request, the credentials of `crossorigin`, and a portal's hook.
import assert from 'node:assert/strict';
import { after, before, describe, test } from 'node:test';
import { FetchError, fetchBytes, toBytes } from '../../../src/net/fetch-bytes.js';
import { startServer, type TestServer } from '../../helpers/http-server.js';

const BODY = Uint8Array.from({ length: 300_000 }, (_, i) => (i * 31) % 251);

describe('fetchBytes', () => {
  let server: TestServer;
  before(async () => {
    server = await startServer(async (request, response) => {
      const path = request.url ?? '';
      if (path === '/file') {
        response.setHeader('Content-Length', BODY.length);
        // Three writes, so the body arrives in several chunks.
        for (let at = 0; at < BODY.length; at += 100_000) response.write(BODY.subarray(at, at + 100_000));
        response.end();
      } else if (path === '/chunked') {
        response.write(BODY.subarray(0, 1000));
        response.end(BODY.subarray(1000, 2000));
      } else if (path === '/secure') {
        response.statusCode = request.headers.authorization === 'Bearer t0ken' ? 200 : 403;
        response.end(response.statusCode === 200 ? 'ok' : 'no');
      } else if (path === '/hang') {
        response.setHeader('Content-Length', 10);
        response.write('12345'); // never ends: only an abort finishes this request
      } else {
        response.statusCode = 404;
        response.end('missing');
      }
    });
  });
  after(() => server.close());

  test('reads the body with progress: loaded grows to the total (Content-Length)', async () => {
    const seen: [number, number][] = [];
    const bytes = await fetchBytes(server.url('/file'), { signal: new AbortController().signal, onProgress: (l, t) => seen.push([l, t]) });
    assert.deepEqual(bytes, BODY);
    assert.ok(seen.length >= 2, `${seen.length} progress calls`);
    for (let i = 1; i < seen.length; i++) assert.ok(seen[i]![0] >= seen[i - 1]![0], 'loaded never decreases');
    assert.deepEqual(seen[seen.length - 1], [BODY.length, BODY.length]);
    assert.ok(seen.every(([, total]) => total === BODY.length));
  });

  test('without Content-Length the total follows what arrived', async () => {
    const seen: [number, number][] = [];
    const bytes = await fetchBytes(server.url('/chunked'), { signal: new AbortController().signal, onProgress: (l, t) => seen.push([l, t]) });
    assert.equal(bytes.length, 2000);
    assert.ok(seen.every(([loaded, total]) => total === loaded));
  });

  test('HTTP failures are FetchErrors coded http-<status>; a refused connection is network', async () => {
    const code = (url: string) =>
      fetchBytes(url, { signal: new AbortController().signal }).then(
        () => 'ok',
        (error: unknown) => (error instanceof FetchError ? error.code : String(error)),
      );
    assert.equal(await code(server.url('/nothing')), 'http-404');
    assert.equal(await code(server.url('/secure')), 'http-403');
    assert.equal(await code('http://127.0.0.1:1/file'), 'network');
  });

  test('requestInit headers go with the request', async () => {
    const bytes = await fetchBytes(server.url('/secure'), { signal: new AbortController().signal, requestInit: { headers: { Authorization: 'Bearer t0ken' } } });
    assert.equal(new TextDecoder().decode(bytes), 'ok');
  });

  test('an abort ends a download that would never finish, as code aborted', async () => {
    const controller = new AbortController();
    const pending = fetchBytes(server.url('/hang'), { signal: controller.signal, onProgress: () => controller.abort() });
    const error = await pending.then(
      () => null,
      (caught: unknown) => caught,
    );
    assert.ok(error instanceof FetchError);
    assert.equal(error.code, 'aborted');
  });

  test('a portal hook is asked instead of fetch, with the signal; its Blob, ArrayBuffer or view becomes bytes', async () => {
    const asked: string[] = [];
    for (const answer of [new Blob([BODY.subarray(0, 10)]), BODY.buffer.slice(0, 10), BODY.subarray(0, 10)]) {
      const bytes = await fetchBytes('portal://study/1', {
        signal: new AbortController().signal,
        fetchBytes: async (url, init) => {
          asked.push(`${url} ${init.signal instanceof AbortSignal}`);
          return answer;
        },
      });
      assert.deepEqual(bytes, BODY.subarray(0, 10));
    }
    assert.deepEqual(asked, Array(3).fill('portal://study/1 true'));
    assert.deepEqual(await toBytes(new Uint16Array([1, 2])), new Uint8Array([1, 0, 2, 0]));
  });
});
