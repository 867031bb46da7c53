// npm run bench:streaming (also part of npm run bench): tracts drawn while they download (issue 16),
// in Chromium on the built bundle: from adding a <bvv-tracts src> to an MNI T1 scene, the time to the
// first frame with streamlines on show, to `load`, and to the whole file drawn (renderComplete), for
// the file streamed (parsed in the parse worker as it arrives, partial pictures) and for the same file
// through the whole-file path (download, then parse). Written to bench/STREAMING.md.
//
//   npm run build && node bench/streaming.mjs [--only=10k,100k,1m] [--shots]
import { startDevServer } from '@web/dev-server';
import { createReadStream, existsSync, statSync, writeFileSync } from 'node:fs';
import os from 'node:os';
import { basename, dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';
import { chromiumLaunchOptions } from '../scripts/browsers.mjs';
import { sharedDataDir, sharedDataMiddleware } from '../scripts/shared-data-middleware.mjs';

const ROOT = join(dirname(fileURLToPath(import.meta.url)), '..');
const SIZE_PX = 512;
/** Where npm run bench (bench/run.mjs) and bench/prepare-scale.mjs leave the generated tractograms. */
const GENERATED = [process.env.BVV_BENCH_DATA, '/tmp/bvv-bench-data', join(ROOT, 'node_modules', '.cache', 'brain-volume-viewer', 'bench-data')].filter(Boolean);
const CASES = [
  { id: '10k', file: join(sharedDataDir(ROOT), 'tracts', 'synthetic_10k.trk') },
  { id: '100k', file: GENERATED.map((d) => join(d, 'synthetic_100k.trk')).find((f) => existsSync(f)), make: 'npm run bench (bench/run.mjs generates it)' },
  { id: '1m', file: GENERATED.map((d) => join(d, 'synthetic_1m.trk')).find((f) => existsSync(f)), make: 'node --import tsx bench/prepare-scale.mjs' },
  // The same streamlines as TRX (float16 positions, stored zip), as bench/prepare-scale.mjs writes them.
  { id: '1m-trx', file: GENERATED.map((d) => join(d, 'synthetic_1m_f16.trx')).find((f) => existsSync(f)), make: 'node --import tsx bench/prepare-scale.mjs' },
];
const only = process.argv.find((a) => a.startsWith('--only='))?.slice(7).split(',');
/** --shots: the last case's (of those run) first and last pictures (streamed) into docs/images/ for docs/large-data.md. */
const shots = process.argv.includes('--shots');

/** /bench-file/<id>: a case's file, with its Content-Length (a static server). */
const files = new Map(CASES.filter((c) => c.file).map((c) => [c.id, c.file]));
const fileRoute = async (context, next) => {
  const id = /^\/bench-file\/([^/]+)$/.exec(context.path)?.[1];
  if (!id || !files.has(id)) return next();
  const file = files.get(id);
  context.type = 'application/octet-stream';
  context.length = statSync(file).size;
  context.body = createReadStream(file);
  return undefined;
};

const server = await startDevServer({
  config: { rootDir: ROOT, port: 0, hostname: '127.0.0.1', middleware: [sharedDataMiddleware(ROOT), fileRoute] },
  readCliArgs: false,
  readFileConfig: false,
  logStartMessage: false,
});
const base = `http://127.0.0.1:${server.server.address().port}`;
const browser = await chromium.launch(chromiumLaunchOptions({ args: [...chromiumLaunchOptions().args, '--enable-precise-memory-info'] }));
const rows = [];
try {
  for (const c of CASES) {
    if (only && !only.includes(c.id)) continue;
    if (!c.file) {
      rows.push({ c, missing: `not generated (${c.make})` });
      continue;
    }
    for (const whole of [false, true]) {
      const page = await browser.newPage({ viewport: { width: SIZE_PX + 40, height: SIZE_PX + 40 }, deviceScaleFactor: 1 });
      page.setDefaultTimeout(0);
      await page.goto(`${base}/bench/streaming.html`);
      await page.waitForFunction(() => typeof window.streamBench === 'function' && customElements.get('brain-volume-viewer'));
      const shoot = shots && !whole && c === CASES.filter((k) => k.file && (!only || only.includes(k.id))).at(-1);
      const result = await page.evaluate((params) => window.streamBench(params), { url: `/bench-file/${c.id}`, whole, sizePx: SIZE_PX, shots: shoot });
      if (shoot) {
        for (const [key, name] of [['firstShot', 'first'], ['wholeShot', 'whole']]) {
          const file = join(ROOT, 'docs', 'images', `streaming-${c.id}-${name}.png`);
          writeFileSync(file, Buffer.from(result[key].split(',')[1], 'base64'));
          console.log(`wrote ${file}`);
          delete result[key];
        }
      }
      await page.close();
      rows.push({ c, whole, result });
      const r = result;
      console.log(`${c.id} ${whole ? 'whole file' : 'streamed'}: first picture ${r.firstPictureMs.toFixed(0)} ms (${r.firstCount} streamlines, ${r.firstQuality}), first full ${r.firstFullMs.toFixed(0)} ms, load ${r.loadMs.toFixed(0)} ms, all drawn ${r.allMs.toFixed(0)} ms, ${r.pictures} pictures, page heap ${r.peakPageHeapMb.toFixed(0)} MB (${r.arrivalPeakHeapMb.toFixed(0)} MB as a worker reply arrived)`);
    }
  }
} finally {
  await browser.close();
  await server.stop();
}

const s = (ms) => (ms / 1000).toFixed(2);
const table = [
  '| tractogram | path | first picture, s (streamlines on it) | first full frame, s | `load`, s | whole file drawn, s | pictures with tracts | tracts on the GPU (MB) | peak page JS heap, MB | as a worker reply arrives, MB |',
  '|---|---|---:|---:|---:|---:|---:|---:|---:|---:|',
  ...rows.map(({ c, whole, result: r, missing }) =>
    missing
      ? `| ${c.id} | | ${missing} | | | | | | | |`
      : `| ${basename(c.file)} (${(statSync(c.file).size / 2 ** 20).toFixed(1)} MiB, ${r.streamlines} streamlines) | ${whole ? 'whole file (fetchBytes hook)' : 'streamed'} | ${s(r.firstPictureMs)} (${r.firstCount}${r.firstQuality === 'preview' ? ', preview' : ''}) | ${s(r.firstFullMs)} | ${s(r.loadMs)} | ${s(r.allMs)} | ${r.pictures} | ${r.drawn}${r.budget ? ` (budget: ${((100 * r.budget.kept) / r.budget.of).toFixed(0)} %)` : ''} (${r.gpuMb.toFixed(0)}) | ${r.peakPageHeapMb.toFixed(0)} | ${r.arrivalPeakHeapMb.toFixed(0)} |`,
  ),
].join('\n');
const text = `# Tracts while they download (Chromium)

\`node bench/streaming.mjs\` (part of \`npm run bench\`), ${new Date().toISOString().slice(0, 10)}, Node ${process.version},
${os.cpus().length} × ${os.cpus()[0]?.model ?? 'CPU'}, load average ${os.loadavg()[0].toFixed(2)} at the end, Chromium on SwiftShader
(no GPU), the built bundle (dist/) with its parse worker, a ${SIZE_PX}×${SIZE_PX} viewer showing the MNI T1 (opacity 2). One
run each, local server (127.0.0.1, Content-Length, no compression). Times from appending \`<bvv-tracts src>\` to the viewer:
the first frame drawn with streamlines on show (a \`render\` event; "preview": the draft at \`interaction-scale\` 0.5 that
the first streamlines of a download are drawn in before their full frame), the first full frame with streamlines, \`load\`,
and renderComplete (the whole file drawn).
"Whole file" loads the same URL through a \`fetchBytes\` hook, which the element treats as a file handed over whole
(download, then parse and pack in the worker): what every load did before tracts were streamed. The page's heap only
(the parse worker's is not in it). The default \`gpu-memory-budget\` (1024 MB here) applies: "tracts on the GPU" says how
many of the file's tracts it kept and the MB their buffers take.
The parse worker cuts a layer to the budget before it sends it to the page. What stays on the page is the
tractogram's Float32 points (859 MB for the 1M files' 71.6M points; \`tractogram\` hands them out). The kept
tracts' buffers (about the 1024 MB budget) are freed as soon as they are uploaded. "Peak page JS heap" is sampled
once an animation frame; the last column samples it as each reply of the parse worker arrives, inside the task that
handles it: the packed buffers come in a reply of their own, uploaded and freed before the reply with the
tractogram (a whole file's, since after this table was measured: 1826 MB for the 1M TRK, in a run of \`--only=1m\`).

${table}
`;
writeFileSync(join(ROOT, 'bench', 'STREAMING.md'), text);
console.log('\nwrote bench/STREAMING.md');
