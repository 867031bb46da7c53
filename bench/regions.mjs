// npm run bench:regions (also part of npm run bench): how long a region move takes on 10k and 100k
// streamlines in Chromium, with the selection evaluated on the GPU (WebGL2, here SwiftShader: the GPU
// is the CPU) and on the CPU: until the new selection (`selection` event), and until the picture shows
// it (renderComplete, one frame). Median of the moves; written to bench/REGIONS.md.
//
//   node bench/regions.mjs [--moves=N]
import { esbuildPlugin } from '@web/dev-server-esbuild';
import { startDevServer } from '@web/dev-server';
import { writeFileSync } from 'node:fs';
import os from 'node:os';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';
import { chromiumLaunchOptions } from '../scripts/browsers.mjs';
import { glslDevServer } from '../scripts/glsl-plugin.mjs';
import { sharedDataMiddleware } from '../scripts/shared-data-middleware.mjs';
import { sourceWorkerMiddleware } from '../scripts/source-worker-middleware.mjs';

const ROOT = join(dirname(fileURLToPath(import.meta.url)), '..');
const movesArg = process.argv.find((a) => a.startsWith('--moves='));
const MOVES = movesArg ? Number(movesArg.slice(8)) : 5;
const SIZE_PX = 512;

const server = await startDevServer({
  config: {
    rootDir: ROOT,
    port: 0,
    hostname: '127.0.0.1',
    middleware: [sharedDataMiddleware(ROOT), sourceWorkerMiddleware(ROOT)],
    plugins: [glslDevServer(ROOT), esbuildPlugin({ ts: true, target: 'es2022', tsconfig: join(ROOT, 'tsconfig.json') })],
    nodeResolve: true,
  },
  readCliArgs: false,
  readFileConfig: false,
  logStartMessage: false,
});
const base = `http://127.0.0.1:${server.server.address().port}`;
const browser = await chromium.launch(chromiumLaunchOptions());
const rows = [];
try {
  for (const copies of [1, 10]) {
    for (const gpu of [true, false]) {
      const page = await browser.newPage({ viewport: { width: SIZE_PX + 40, height: SIZE_PX + 40 }, deviceScaleFactor: 1 });
      page.setDefaultTimeout(0);
      await page.goto(`${base}/bench/regions.html`);
      await page.waitForFunction(() => typeof window.regionBench === 'function');
      const result = await page.evaluate((params) => window.regionBench(params), { copies, gpu, moves: MOVES, sizePx: SIZE_PX });
      await page.close();
      rows.push({ ...result, path: gpu ? `GPU (${result.renderer})` : `CPU (${result.thread === 'worker' ? 'parse worker' : 'main thread'})` });
      console.log(`${result.streamlines} streamlines, ${gpu ? 'GPU' : 'CPU'}: selection ${result.selectMs.toFixed(0)} ms, picture ${result.pictureMs.toFixed(0)} ms, a frame ${result.frameMs.toFixed(0)} ms; selected ${result.selected.join(', ')}`);
    }
  }
} finally {
  await browser.close();
  await server.stop();
}

const table = [
  '| tracts | selection evaluated on | region move → new selection, ms | region move → picture, ms | a frame alone (camera move), ms | streamlines selected per move |',
  '|---|---|---:|---:|---:|---|',
  ...rows.map((r) => `| ${r.streamlines} streamlines (${(r.points / 1e6).toFixed(2)}M points) | ${r.path} | ${r.selectMs.toFixed(0)} | ${r.pictureMs.toFixed(0)} | ${r.frameMs.toFixed(0)} | ${r.selected.join(', ')} |`),
].join('\n');
const text = `# Region move timings (Chromium)

\`node bench/regions.mjs\` (part of \`npm run bench\`), ${new Date().toISOString().slice(0, 10)}, Node ${process.version},
${os.cpus().length} × ${os.cpus()[0]?.model ?? 'CPU'}, Chromium on SwiftShader (no GPU: "GPU" work runs on these cores), a
${SIZE_PX}×${SIZE_PX} viewer with the MNI T1 (opacity 2) and \`unselected="dim"\`; an include sphere of 8 mm moved by 4 mm
${MOVES} times, median. The 100k tractogram is the 10k file ten times over. "New selection": from the attribute change to the
\`selection\` event (the selection evaluated; its byte per vertex is uploaded right after); "picture": to renderComplete (one
frame drawn with it). The CPU rule alone, in Node: bench/LOADERS.md. By default a software context (as here) leaves the
selection to the CPU; the GPU rows force the GPU path to measure it.

${table}
`;
writeFileSync(join(ROOT, 'bench', 'REGIONS.md'), text);
console.log('\nwrote bench/REGIONS.md');
