// Extra routes of the browser-test server: a resource that demands a token (portals keep data on
// a secure server) and a slow one (so a test can watch the progress display). The file is a query
// parameter, /secure?file=<fixture>: NOTE @web/test-runner marks every path with an extension as
// cacheable for a year, and a cached 403 would then answer the retry with the right token.
import { createReadStream, existsSync, statSync } from 'node:fs';
import { join, normalize, resolve } from 'node:path';

/** The token the tests send; anything else is refused. */
export const TEST_TOKEN = 'bvv-test-token';
/** Bytes per chunk and pause between chunks of /slow/. */
const SLOW_CHUNK_BYTES = 64 << 10;
const SLOW_PAUSE_MS = 40;

function fixture(rootDir, relativePath) {
  const base = resolve(rootDir, 'test', 'fixtures');
  const file = resolve(base, normalize(decodeURIComponent(relativePath)));
  if (!file.startsWith(base) || !existsSync(file) || !statSync(file).isFile()) return null;
  return file;
}

/** /secure?file=<fixture>: 401 without a bearer token, 403 with a wrong one, the file with the right one. */
export function secureFixtureMiddleware(rootDir) {
  return async (context, next) => {
    if (context.path !== '/secure') return next();
    // NOTE: no caching: with the dev server's ETags a browser would revalidate and reuse a 403.
    context.set('Cache-Control', 'no-store');
    const auth = context.get('authorization');
    if (!auth) {
      context.status = 401;
      context.set('WWW-Authenticate', 'Bearer');
      context.body = 'a token is needed';
      return undefined;
    }
    if (auth !== `Bearer ${TEST_TOKEN}`) {
      context.status = 403;
      context.body = 'wrong token';
      return undefined;
    }
    const file = fixture(rootDir, String(context.query.file ?? ''));
    if (!file) {
      context.status = 404;
      return undefined;
    }
    context.type = 'application/octet-stream';
    context.body = createReadStream(file);
    return undefined;
  };
}

/** /slow?file=<fixture>: the file with its Content-Length, 64 KiB every 40 ms. */
export function slowFixtureMiddleware(rootDir) {
  return async (context, next) => {
    if (context.path !== '/slow') return next();
    context.set('Cache-Control', 'no-store');
    const file = fixture(rootDir, String(context.query.file ?? ''));
    if (!file) {
      context.status = 404;
      return undefined;
    }
    const { Readable } = await import('node:stream');
    const stream = createReadStream(file, { highWaterMark: SLOW_CHUNK_BYTES });
    context.type = 'application/octet-stream';
    context.length = statSync(file).size;
    context.body = Readable.from(
      (async function* () {
        for await (const chunk of stream) {
          yield chunk;
          await new Promise((r) => setTimeout(r, SLOW_PAUSE_MS));
        }
      })(),
    );
    return undefined;
  };
}

/** Held downloads waiting for /release, by key. */
const held = new Map();

/**
 * /held?file=<path>&bytes=N&key=K[&cut=M]: a file of the reference data folder sent in two parts:
 * its first N bytes at once, the rest only once /release?key=K has been asked for (so a test can
 * look at what a viewer shows of a download that is under way, without timing anything). With `cut`
 * the answer ends after M bytes (chunked, no Content-Length: a file cut short, not a network error).
 */
export function heldDownloadMiddleware(rootDir) {
  return async (context, next) => {
    if (context.path === '/release') {
      const key = String(context.query.key ?? '');
      const release = held.get(key);
      held.set(key, 'released');
      if (typeof release === 'function') release();
      context.set('Cache-Control', 'no-store');
      context.body = 'released';
      return undefined;
    }
    if (context.path !== '/held') return next();
    context.set('Cache-Control', 'no-store');
    const { sharedDataDir } = await import('./shared-data-middleware.mjs');
    const base = resolve(sharedDataDir(rootDir));
    const file = resolve(base, normalize(String(context.query.file ?? '')));
    if (!file.startsWith(base) || !existsSync(file) || !statSync(file).isFile()) {
      context.status = 404;
      return undefined;
    }
    const { readFileSync } = await import('node:fs');
    const { Readable } = await import('node:stream');
    const key = String(context.query.key ?? '');
    const bytes = readFileSync(file);
    const end = context.query.cut ? Math.min(bytes.length, Number(context.query.cut)) : bytes.length;
    const first = Math.min(end, Number(context.query.bytes ?? 0));
    if (!context.query.cut) context.length = bytes.length;
    context.type = 'application/octet-stream';
    context.body = Readable.from(
      (async function* () {
        yield bytes.subarray(0, first);
        if (held.get(key) !== 'released') await new Promise((r) => held.set(key, r));
        held.delete(key);
        for (let at = first; at < end; at += SLOW_CHUNK_BYTES) yield bytes.subarray(at, Math.min(end, at + SLOW_CHUNK_BYTES));
      })(),
    );
    return undefined;
  };
}

/**
 * /range/<path> and /no-range/<path>: files of the reference data folder, test/fixtures/ and the
 * OME-Zarr test images (written once by scripts/ome-zarr-fixtures.mjs under ome-zarr/), served as
 * web storage serves them: honouring Range, If-Range, CORS and gzip Content-Encoding, or (no-range)
 * answering every request with 200 and the whole file (scripts/range-server.mjs).
 */
export async function rangeRouteMiddleware(rootDir) {
  const { rangeMiddleware } = await import('./range-server.mjs');
  const { sharedDataDir } = await import('./shared-data-middleware.mjs');
  const { ensureOmeZarr } = await import('./ome-zarr-fixtures.mjs');
  const omeZarr = ensureOmeZarr('fixtures', { log: (m) => console.log(m) });
  if (!omeZarr.dir) console.warn(`test server: no OME-Zarr test images (${omeZarr.reason}); /range/ome-zarr/ answers 404`);
  const roots = [sharedDataDir(rootDir), join(rootDir, 'test', 'fixtures')];
  const omeRoots = omeZarr.dir ? [omeZarr.dir] : [];
  // The same files from another origin (another port): cross-origin reads need the CORS headers and
  // the preflight that Range and If-Range cause. /range-origin says where it is.
  const { startRangeServer } = await import('./range-server.mjs');
  const crossOrigin = await startRangeServer({ roots: [...roots, ...omeRoots.map((r) => r)], mode: 'range' });
  process.once('exit', () => void crossOrigin.close());
  const routes = [
    async (context, next) => {
      if (context.path !== '/range-origin') return next();
      context.set('Cache-Control', 'no-store');
      context.body = { url: crossOrigin.url };
      return undefined;
    },
    rangeMiddleware('/range/ome-zarr/', omeRoots, 'range'),
    rangeMiddleware('/no-range/ome-zarr/', omeRoots, 'no-range'),
    rangeMiddleware('/range/', roots, 'range'),
    rangeMiddleware('/no-range/', roots, 'no-range'),
  ];
  return async (context, next) => {
    let index = 0;
    const step = () => (index < routes.length ? routes[index++](context, step) : next());
    return step();
  };
}
