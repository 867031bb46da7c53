// npm run bench:scale: the data side of issue 16 measured in Node, on the inputs bench/prepare-scale.mjs
// makes (1M-streamline TRK / TCK / TRX, the MNI T1 and a 1024^3 volume as OME-Zarr), served by
// scripts/range-server.mjs on 127.0.0.1. Writes bench/SCALE.md.
//
//   node --import tsx --expose-gc bench/scale.mjs [--only=trk,tck,trx,range,zarr]
import { createReadStream, statSync, writeFileSync } from 'node:fs';
import os from 'node:os';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';

const ROOT = join(dirname(fileURLToPath(import.meta.url)), '..');
const { prepareScaleData } = await import(join(ROOT, 'bench', 'prepare-scale.mjs'));
const { streamTractogram } = await import(join(ROOT, 'src', 'loaders', 'stream', 'index.ts'));
const { readTrxUrl } = await import(join(ROOT, 'src', 'net', 'trx-range.ts'));
const { ChunkCache, loadOmeZarrCoarseToFine, openOmeZarr, readOmeZarrLevel, chooseLevel, defaultMaxVolumeBytes } = await import(join(ROOT, 'src', 'volume', 'ome-zarr.ts'));
const { startRangeServer } = await import(join(ROOT, 'scripts', 'range-server.mjs'));

const only = process.argv.find((a) => a.startsWith('--only='))?.slice(7).split(',');
const want = (name) => !only || only.includes(name);
const data = await prepareScaleData();
const rows = [];
const mb = (bytes) => `${(bytes / 2 ** 20).toFixed(1)} MiB`;
const seconds = (ms) => `${(ms / 1000).toFixed(2)} s`;

/** Samples RSS and ArrayBuffer memory every 50 ms while `run` goes; returns its result and the peaks. */
async function sampled(run) {
  globalThis.gc?.();
  const base = process.memoryUsage();
  let peakRss = base.rss;
  let peakBuffers = base.arrayBuffers;
  const timer = setInterval(() => {
    const m = process.memoryUsage();
    peakRss = Math.max(peakRss, m.rss);
    peakBuffers = Math.max(peakBuffers, m.arrayBuffers);
  }, 50);
  try {
    const value = await run();
    return { value, peakRssGrowth: peakRss - base.rss, peakArrayBufferGrowth: peakBuffers - base.arrayBuffers };
  } finally {
    clearInterval(timer);
  }
}

async function streamFile(file) {
  const start = performance.now();
  let first = null;
  let batches = 0;
  let points = 0;
  const { value, peakRssGrowth, peakArrayBufferGrowth } = await sampled(() =>
    streamTractogram(createReadStream(file, { highWaterMark: 1 << 20 }), {
      onBatch: (batch) => {
        first ??= performance.now() - start;
        batches++;
        points += batch.points.length / 3; // batches are dropped: what a consumer that uploads them keeps is its own
      },
    }),
  );
  const total = performance.now() - start;
  return { first, total, batches, points, streamlines: value.end.streamlines, peak: value.progress.peakRetainedBytes, peakRssGrowth, peakArrayBufferGrowth };
}

for (const [kind, name] of [['trk', 'synthetic_1m.trk'], ['tck', 'synthetic_1m.tck'], ['trx', 'synthetic_1m_f16.trx']]) {
  if (!want(kind)) continue;
  const file = join(data.dir, name);
  const r = await streamFile(file);
  console.log(kind, r);
  rows.push([
    `incremental parse of ${name} (${mb(statSync(file).size)}, ${r.streamlines} streamlines, ${r.points} points), 1 MiB reads`,
    `first batch ${seconds(r.first)}, all ${seconds(r.total)}, ${r.batches} batches; parser held at most ${mb(r.peak)}; process grew at most ${mb(r.peakArrayBufferGrowth)} ArrayBuffers / ${mb(r.peakRssGrowth)} RSS`,
  ]);
}

if (want('range')) {
  const server = await startRangeServer({ root: data.dir });
  try {
    const url = `${server.url}/synthetic_1m_f16.trx`;
    const size = statSync(join(data.dir, 'synthetic_1m_f16.trx')).size;
    for (const [label, options] of [
      ['group decile_3 (100 000 consecutive streamlines)', { selection: { groups: ['decile_3'] } }],
      ['group random_10pct (100 000 scattered streamlines), gap 64 KiB', { selection: { groups: ['random_10pct'] } }],
      ['group random_10pct, gap 0 (only its bytes)', { selection: { groups: ['random_10pct'] }, gapBytes: 0 }],
    ]) {
      server.resetStats();
      const start = performance.now();
      const r = await readTrxUrl(url, options);
      const ms = performance.now() - start;
      console.log(label, r.bytesFetched, r.requests, ms);
      rows.push([
        `TRX range read of ${label} from synthetic_1m_f16.trx (${mb(size)}), local range server`,
        `${mb(r.bytesFetched)} fetched (${((100 * r.bytesFetched) / size).toFixed(1)} % of the file) in ${r.requests} requests, ${r.tractogram.offsets.length - 1} streamlines, ${seconds(ms)}`,
      ]);
    }
  } finally {
    await server.close();
  }
}

if (want('zarr')) {
  const server = await startRangeServer({ roots: [data.omeZarrFixtures, data.dir] });
  try {
    for (const name of ['mni_v04.ome.zarr', 'mni_v05.ome.zarr']) {
      const start = performance.now();
      const times = [];
      await loadOmeZarrCoarseToFine(`${server.url}/${name}`, {
        budget: { maxVolumeBytes: defaultMaxVolumeBytes(), max3dTextureSize: 2048 },
        onVolume: (v, level) => times.push(`level ${level} (${v.dims.join('×')}) at ${seconds(performance.now() - start)}`),
      });
      rows.push([`OME-Zarr MNI T1, 3 levels (${name}), coarse to fine, default budget`, times.join(', ')]);
    }
    const url = `${server.url}/synthetic_1024.ome.zarr`;
    const image = await openOmeZarr(url);
    const budget = { maxVolumeBytes: defaultMaxVolumeBytes(), max3dTextureSize: 2048 };
    const start = performance.now();
    const times = [];
    await loadOmeZarrCoarseToFine(url, { budget, onVolume: (v, level) => times.push(`level ${level} (${v.dims.join('×')}) at ${seconds(performance.now() - start)}`) });
    rows.push([`OME-Zarr 1024³ uint8, 4 levels, coarse to fine, budget ${mb(budget.maxVolumeBytes)} (level ${chooseLevel(image, budget)} fits)`, times.join(', ')]);
    const cache = new ChunkCache(64 * 2 ** 20);
    const box = { min: [384, 384, 384], max: [640, 640, 640] };
    let t0 = performance.now();
    const roi = await readOmeZarrLevel(image, 0, { box, cache });
    const cold = performance.now() - t0;
    const requests = image.counters.requests;
    t0 = performance.now();
    const again = await readOmeZarrLevel(image, 0, { box, cache });
    const warm = performance.now() - t0;
    rows.push([
      'OME-Zarr 1024³ level 0, a 256³ region of interest with a 64 MiB brick cache',
      `cold ${seconds(cold)} (${roi.stats.chunks} chunks of 64³), again from the cache ${seconds(warm)} (${again.stats.cacheHits} hits, ${image.counters.requests - requests} requests); cache holds ${mb(cache.bytes)}`,
    ]);
  } finally {
    await server.close();
  }
}

const table = ['| what | measured |', '|---|---|', ...rows.map(([a, b]) => `| ${a} | ${b} |`)].join('\n');
const generation = Object.entries(data.timings).map(([k, v]) => `| generate: ${k} | ${v.toFixed(1)} s |`).join('\n');
const text = `# Scale data bench (Node)

\`node --import tsx --expose-gc bench/scale.mjs\` (inputs from \`bench/prepare-scale.mjs\`), ${new Date().toISOString().slice(0, 10)},
Node ${process.version}, ${os.cpus().length} × ${os.cpus()[0]?.model ?? 'CPU'}, load average ${os.loadavg()[0].toFixed(2)} (a shared machine: times vary).
One run each. The unit tests check what these calls return and fetch, never how long they take.

${table}
${generation}
`;
if (!only) writeFileSync(join(ROOT, 'bench', 'SCALE.md'), text);
console.log(text);
