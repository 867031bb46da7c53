// @web/test-runner commands that save what the render tests drew into a temp folder, one per engine:
// a rendered image (PNG bytes, base64), so a person can look at it, and the measured agreement of a
// picture with its reference (one JSON line each in agreement.jsonl), which
// `node scripts/agreement-table.mjs` turns into the measured basis of test/render/support/tolerance.ts.
import { appendFileSync, mkdirSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';

/** Folder the images go to: $BVV_RENDER_OUT or <tmp>/bvv-renders. */
export const RENDER_OUT = process.env.BVV_RENDER_OUT || join(tmpdir(), 'bvv-renders');

export function saveRenderPlugin() {
  return {
    name: 'bvv-save-render',
    executeCommand({ command, payload, session }) {
      if (command !== 'bvv-save-render' && command !== 'bvv-record-agreement') return undefined;
      const engine = (session.browser.name || 'browser').toLowerCase().replace(/[^a-z0-9]+/g, '-');
      const dir = join(RENDER_OUT, engine);
      mkdirSync(dir, { recursive: true });
      if (command === 'bvv-record-agreement') {
        appendFileSync(join(dir, 'agreement.jsonl'), `${JSON.stringify({ engine, ...payload })}\n`);
        return true;
      }
      const name = String(payload.name).replace(/[^A-Za-z0-9._-]+/g, '_');
      writeFileSync(join(dir, `${name}.png`), Buffer.from(payload.base64, 'base64'));
      return true;
    },
  };
}
