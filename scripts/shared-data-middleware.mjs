// Serves the read-only reference data folder under /shared-data/ for browser tests and the bench.
import { createReadStream, existsSync, statSync } from 'node:fs';
import { join, normalize, resolve } from 'node:path';

/** The reference data folder: $BVV_SHARED_DATA, ../shared/data beside the checkout, or /work/shared/data. */
export function sharedDataDir(rootDir) {
  const candidates = [process.env.BVV_SHARED_DATA, join(rootDir, '..', 'shared', 'data'), '/work/shared/data'];
  return candidates.find((c) => c && existsSync(join(c, 'README.md')));
}

/** Koa middleware mapping /shared-data/<path> to files of that folder (no listing, no escaping it). */
export function sharedDataMiddleware(rootDir) {
  return folderMiddleware('/shared-data/', sharedDataDir(rootDir), 'reference data folder not found (set BVV_SHARED_DATA)');
}

/** Serves the files of folder `base` (read-only, no listing) under the URL path `prefix`. */
export function folderMiddleware(prefix, base, missingMessage = 'folder not found') {
  return async (context, next) => {
    if (!context.path.startsWith(prefix)) return next();
    if (!base) {
      context.status = 404;
      context.body = missingMessage;
      return undefined;
    }
    const relative = normalize(decodeURIComponent(context.path.slice(prefix.length)));
    const file = resolve(base, relative);
    if (!file.startsWith(resolve(base)) || !existsSync(file) || !statSync(file).isFile()) {
      context.status = 404;
      return undefined;
    }
    context.type = 'application/octet-stream';
    context.length = statSync(file).size;
    context.body = createReadStream(file);
    return undefined;
  };
}
