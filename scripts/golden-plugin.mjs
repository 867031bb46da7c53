// @web/test-runner commands for the golden images in test/render/goldens/: `bvv-golden-read` returns a
// scene's golden PNG (base64; the engine's own file `<scene>.<engine>.png` when there is one, else the
// shared `<scene>.png`), and with BVV_UPDATE_GOLDENS=1 `bvv-golden-write` stores what a test drew as
// the shared golden. Goldens are written only on purpose, never by a normal test run.
import { existsSync, mkdirSync, readFileSync, writeFileSync } from 'node:fs';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';

export const GOLDEN_DIR = join(dirname(fileURLToPath(import.meta.url)), '..', 'test', 'render', 'goldens');
const UPDATE = process.env.BVV_UPDATE_GOLDENS === '1';

const safe = (text) => String(text).replace(/[^A-Za-z0-9._-]+/g, '_');
const engineOf = (session) => (session.browser.name || 'browser').toLowerCase().replace(/[^a-z0-9]+/g, '-');

export function goldenPlugin() {
  return {
    name: 'bvv-golden',
    executeCommand({ command, payload, session }) {
      if (command === 'bvv-golden-read') {
        const scene = safe(payload.name);
        for (const file of [join(GOLDEN_DIR, `${scene}.${engineOf(session)}.png`), join(GOLDEN_DIR, `${scene}.png`)]) {
          if (existsSync(file)) return { base64: readFileSync(file).toString('base64'), file: file.slice(GOLDEN_DIR.length + 1), update: UPDATE };
        }
        return { base64: null, file: null, update: UPDATE };
      }
      if (command === 'bvv-golden-write') {
        if (!UPDATE) return false;
        mkdirSync(GOLDEN_DIR, { recursive: true });
        writeFileSync(join(GOLDEN_DIR, `${safe(payload.name)}.png`), Buffer.from(payload.base64, 'base64'));
        return true;
      }
      return undefined;
    },
  };
}
