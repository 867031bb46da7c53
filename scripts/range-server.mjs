// Static files over HTTP the way web storage serves them, for tests and the bench, on 127.0.0.1:
//  - mode 'range': honours Range (one range; suffix ranges; 416 past the end), If-Range against a
//    strong ETag, CORS (Access-Control-Allow-Origin *, Range allowed, Content-Range, Content-Length,
//    ETag, Accept-Ranges exposed, OPTIONS preflight), and gzip Content-Encoding for whole-file
//    answers when the client accepts it and the file is not compressed already;
//  - mode 'no-range': ignores Range and If-Range: 200 with the whole file (what some servers do).
// Every answer is counted (requests, body bytes sent), so tests can assert on the work done.
//
//   import { startRangeServer } from './scripts/range-server.mjs';
//   const server = await startRangeServer({ root: '/some/folder', mode: 'range' });
//   fetch(`${server.url}/file.trx`, { headers: { Range: 'bytes=0-99' } }); ... await server.close();
//
// rangeMiddleware(prefix, roots, mode) is the same as Koa middleware for @web/test-runner's server.
import { createReadStream, existsSync, statSync } from 'node:fs';
import { createServer } from 'node:http';
import { join, normalize, resolve, sep } from 'node:path';
import { createGzip } from 'node:zlib';

/** Extensions (and magic) served without gzip coding: they are compressed already. */
const COMPRESSED = /\.(gz|zip|trx|png|jpg|mgz)$/i;

/** The file under one of `roots` that `relativePath` names (no escaping a root), or null. */
export function resolveUnder(roots, relativePath) {
  for (const root of roots.filter(Boolean)) {
    const base = resolve(root);
    const file = resolve(base, normalize(decodeURIComponent(relativePath)).replace(/^([/\\])+/, ''));
    if ((file === base || file.startsWith(base + sep)) && existsSync(file) && statSync(file).isFile()) return file;
  }
  return null;
}

function etagOf(stat) {
  return `"${stat.size.toString(16)}-${Math.floor(stat.mtimeMs).toString(16)}"`;
}

/**
 * Answers `req` with `file` on `res` (node:http objects) as a server of `mode` would; `stats`
 * counts requests and body bytes. Returns when the answer has been sent.
 */
export function serveFile(req, res, file, mode, stats) {
  stats.requests++;
  res.setHeader('Access-Control-Allow-Origin', '*');
  res.setHeader('Access-Control-Allow-Headers', 'Range, If-Range, Authorization');
  res.setHeader('Access-Control-Expose-Headers', 'Content-Range, Content-Length, ETag, Accept-Ranges, Content-Encoding');
  res.setHeader('Cache-Control', 'no-store');
  res.setHeader('Content-Type', 'application/octet-stream');
  if (req.method === 'OPTIONS') {
    res.setHeader('Access-Control-Allow-Methods', 'GET, HEAD, OPTIONS');
    res.writeHead(204);
    res.end();
    return Promise.resolve();
  }
  const stat = statSync(file);
  const size = stat.size;
  const etag = etagOf(stat);
  res.setHeader('ETag', etag);
  let start = 0;
  let end = size - 1;
  let status = 200;
  const range = mode === 'range' ? req.headers.range : undefined;
  const ifRange = req.headers['if-range'];
  if (range && (ifRange === undefined || ifRange === etag)) {
    const match = /^bytes=(\d*)-(\d*)$/.exec(range.trim());
    if (match && (match[1] !== '' || match[2] !== '')) {
      if (match[1] === '') {
        start = Math.max(0, size - Number(match[2]));
      } else {
        start = Number(match[1]);
        end = match[2] === '' ? size - 1 : Math.min(size - 1, Number(match[2]));
      }
      if (start >= size || start > end) {
        res.setHeader('Content-Range', `bytes */${size}`);
        res.writeHead(416);
        res.end();
        return Promise.resolve();
      }
      status = 206;
      res.setHeader('Content-Range', `bytes ${start}-${end}/${size}`);
    }
  }
  if (mode === 'range') res.setHeader('Accept-Ranges', 'bytes');
  const accepts = String(req.headers['accept-encoding'] ?? '');
  const gzip = status === 200 && mode === 'range' && /\bgzip\b/.test(accepts) && !COMPRESSED.test(file);
  if (gzip) res.setHeader('Content-Encoding', 'gzip');
  else res.setHeader('Content-Length', String(end - start + 1));
  res.writeHead(status);
  if (req.method === 'HEAD' || size === 0) {
    res.end();
    return Promise.resolve();
  }
  return new Promise((done) => {
    const body = createReadStream(file, { start, end });
    const out = gzip ? body.pipe(createGzip({ level: 1 })) : body;
    out.on('data', (chunk) => (stats.bytesSent += chunk.length));
    out.on('end', done);
    out.on('error', () => {
      res.destroy();
      done();
    });
    res.on('close', () => {
      body.destroy();
      done();
    });
    out.pipe(res);
  });
}

/**
 * A server on 127.0.0.1 (a free port) serving the files under `root` (or `roots`) at /<path> in
 * `mode`. `stats` counts what was served; `resetStats()` zeroes it.
 */
export async function startRangeServer({ root, roots = [root], mode = 'range' } = {}) {
  const stats = { requests: 0, bytesSent: 0 };
  const server = createServer((req, res) => {
    const path = new URL(req.url ?? '/', 'http://127.0.0.1').pathname;
    const file = resolveUnder(roots, path);
    if (!file) {
      stats.requests++;
      res.setHeader('Access-Control-Allow-Origin', '*');
      res.writeHead(404);
      res.end('not found');
      return;
    }
    void serveFile(req, res, file, mode, stats);
  });
  await new Promise((ok) => server.listen(0, '127.0.0.1', ok));
  const { port } = server.address();
  return {
    url: `http://127.0.0.1:${port}`,
    stats,
    resetStats() {
      stats.requests = 0;
      stats.bytesSent = 0;
    },
    close: () =>
      new Promise((ok) => {
        server.closeAllConnections?.();
        server.close(() => ok());
      }),
  };
}

/** Koa middleware: `<prefix><path>` served from `roots` in `mode` (the browser-test server's /range/ and /no-range/ routes). */
export function rangeMiddleware(prefix, roots, mode, stats = { requests: 0, bytesSent: 0 }) {
  return async (context, next) => {
    if (!context.path.startsWith(prefix)) return next();
    const file = resolveUnder(roots, context.path.slice(prefix.length));
    if (!file) {
      context.status = 404;
      context.set('Access-Control-Allow-Origin', '*');
      return undefined;
    }
    context.respond = false;
    await serveFile(context.req, context.res, file, mode, stats);
    return undefined;
  };
}
