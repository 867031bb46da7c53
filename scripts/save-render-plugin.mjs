// A @web/test-runner command that saves a rendered image (PNG bytes, base64) from a browser test into
// a temp folder, so a person can look at what the render tests drew.
import { mkdirSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';

/** Folder the images go to: $BVV_RENDER_OUT or <tmp>/bvv-renders. */
export const RENDER_OUT = process.env.BVV_RENDER_OUT || join(tmpdir(), 'bvv-renders');

export function saveRenderPlugin() {
  return {
    name: 'bvv-save-render',
    executeCommand({ command, payload, session }) {
      if (command !== 'bvv-save-render') return undefined;
      const engine = (session.browser.name || 'browser').toLowerCase().replace(/[^a-z0-9]+/g, '-');
      const dir = join(RENDER_OUT, engine);
      mkdirSync(dir, { recursive: true });
      const name = String(payload.name).replace(/[^A-Za-z0-9._-]+/g, '_');
      writeFileSync(join(dir, `${name}.png`), Buffer.from(payload.base64, 'base64'));
      return true;
    },
  };
}
