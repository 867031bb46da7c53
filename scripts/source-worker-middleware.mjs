// Serving the element from its TypeScript sources (the render tests, bench/regions.mjs): the element
// starts its parse worker as `new URL('./parse-worker.js', import.meta.url)`, which from the sources is
// /src/parse/parse-worker.js; this serves the .ts beside it (the esbuild plugin transforms it).
import { existsSync } from 'node:fs';

/** Koa middleware: a request for /src/**.js whose .ts exists is served the .ts. */
export function sourceWorkerMiddleware(rootDir) {
  return async (context, next) => {
    if (context.path.startsWith('/src/') && context.path.endsWith('.js') && existsSync(`${rootDir}${context.path.slice(0, -3)}.ts`)) {
      context.url = `${context.path.slice(0, -3)}.ts${context.search ?? ''}`;
    }
    return next();
  };
}
