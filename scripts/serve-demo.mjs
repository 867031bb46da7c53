// npm start: serves the repository so that /demo/ loads the built bundle and the shipped data.
import { startDevServer } from '@web/dev-server';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';

const rootDir = join(dirname(fileURLToPath(import.meta.url)), '..');
const port = Number(process.env.PORT) || 8000;

await startDevServer({
  config: { rootDir, port, hostname: process.env.HOST || '127.0.0.1', open: process.env.OPEN === '1' ? '/demo/' : false, appIndex: undefined },
  readCliArgs: false,
  readFileConfig: false,
  logStartMessage: false,
});
console.log(`brain-volume-viewer demo: http://${process.env.HOST || '127.0.0.1'}:${port}/demo/`);
