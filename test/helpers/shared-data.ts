import { existsSync, readFileSync } from 'node:fs';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';

/** Repository root (this file lives in test/helpers/). */
export const REPO_ROOT = resolve(dirname(fileURLToPath(import.meta.url)), '..', '..');

/**
 * The read-only reference data folder: $BVV_SHARED_DATA, else ../shared/data next to the
 * checkout, else /work/shared/data (where CI keeps it on this machine).
 */
export function sharedDataDir(): string {
  const candidates = [
    process.env.BVV_SHARED_DATA,
    join(REPO_ROOT, '..', 'shared', 'data'),
    '/work/shared/data',
  ].filter((c): c is string => Boolean(c));
  for (const candidate of candidates) {
    if (existsSync(join(candidate, 'README.md'))) return candidate;
  }
  throw new Error(`reference data not found; looked in ${candidates.join(', ')}; set BVV_SHARED_DATA`);
}

/** Bytes of a reference file, path relative to the data folder. */
export function readShared(relativePath: string): Uint8Array {
  return new Uint8Array(readFileSync(join(sharedDataDir(), relativePath)));
}

/** The parsed `<file>.golden.json` of a reference file. */
export function readGolden(relativePath: string): any {
  return JSON.parse(readFileSync(join(sharedDataDir(), `${relativePath}.golden.json`), 'utf8'));
}
