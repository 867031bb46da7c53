// npm run bench: load-to-first-frame and frame times of <brain-volume-viewer> and NiiVue on the same
// files, in one headless Chromium, and bench/RESULTS.md with the table.
//
//   node bench/run.mjs [--only=caseId,...] [--engines=engineId,...] [--frames=N] [--repeats=N]
//
// With a filter the table is printed (and written to the temp folder) but bench/RESULTS.md is left
// alone, so a quick partial run never replaces the full table.
import { startDevServer } from '@web/dev-server';
import { chromium } from 'playwright-core';
import { execFileSync } from 'node:child_process';
import { createHash } from 'node:crypto';
import { existsSync, mkdirSync, readFileSync, writeFileSync } from 'node:fs';
import os from 'node:os';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { CHROMIUM_FLAGS, chromiumLaunchOptions } from '../scripts/browsers.mjs';
import { folderMiddleware, sharedDataDir, sharedDataMiddleware } from '../scripts/shared-data-middleware.mjs';
import { CASES, ENGINES, REFERENCE_SAMPLES_PER_VOXEL } from './cases.mjs';
import { addRatios, mainTable, observations, resultsMarkdown } from './report.mjs';

// ---- settings (units in the names) ---------------------------------------------------------------
const CANVAS_WIDTH_CSS_PX = 800;
const CANVAS_HEIGHT_CSS_PX = 600;
const DEVICE_SCALE_FACTOR = 1;
/** Frames drawn and thrown away after the first frame: lazily compiled shader variants, caches. */
const WARMUP_FRAMES = 1;
/** Frames whose median is reported (odd, so the median is one measured frame; at least 7). */
const MEASURED_FRAMES = 9;
/**
 * Passes over each case. This machine is shared (other jobs push the load average well above its 2
 * cores), so every engine is run REPEATS times, alternating the engine order, and the table keeps
 * the best (lowest) of the passes: the least disturbed measurement of each engine.
 */
const REPEATS = 2;
/** Interactive drafts (keyboard orbit) timed after the measured frames, ours only (even: ends on the front view). */
const DRAFT_FRAMES = 6;
/** Quiet time after the last frame in which we count redraws nobody asked for. */
const IDLE_CHECK_MS = 500;
/** Longest a single engine × case run may take (SwiftShader frames take up to seconds). */
const RUN_TIMEOUT_MS = 300_000;
/** A screenshot with fewer lit pixels than this fraction counts as "did not render". */
const MIN_LIT_FRACTION = 0.02;
/**
 * Front view (looking at the face, superior up) in each engine's convention. Ours: azimuth 0 is the
 * front (src/scene/camera.ts). NiiVue's calculateMvpMatrix rotates by (azimuth - 180) about the
 * superior axis, and azimuth 180 shows the anterior side (checked on the screenshots).
 */
const OUR_FRONT_VIEW_DEG = { azimuth: 0, elevation: 0 };
const NIIVUE_FRONT_VIEW_DEG = { azimuth: 180, elevation: 0 };
/** NiiVue's default ortho fit is ~10-20 % smaller on screen than ours: match ours at the volume centre. */
const NIIVUE_MATCH_FRAMING = true;
/** MSAA in NiiVue's context; ours has none. (NiiVue's own default is hardwareConcurrency > 6.) */
const NIIVUE_ANTIALIAS = false;
/** --enable-precise-memory-info: performance.memory without Chromium's coarse bucketing. */
const EXTRA_CHROMIUM_FLAGS = ['--enable-precise-memory-info'];

const ROOT = join(dirname(fileURLToPath(import.meta.url)), '..');
const RESULTS_FILE = join(ROOT, 'bench', 'RESULTS.md');
/** Tables other bench scripts wrote before this one ran (npm run bench runs bench/regions.mjs first), shown in RESULTS.md under their own headings. */
const COMPANION_FILES = ['REGIONS.md', 'STREAMING.md'];

/** The companion tables, each as a section of RESULTS.md (its title one level down). */
function companionSections() {
  return COMPANION_FILES.map((name) => join(ROOT, 'bench', name))
    .filter((path) => existsSync(path))
    .map((path) => readFileSync(path, 'utf8').replace(/^# /m, '### ').replace(/^(### .*)$/m, `$1 (bench/${path.split(/[\\/]/).pop()})`));
}
const SCREENSHOT_DIR = join(os.tmpdir(), 'bvv-bench');
/** Generated inputs (the 100k tractogram), kept between runs: generating takes a while. */
const GENERATED_DIR = process.env.BVV_BENCH_DATA || join(os.tmpdir(), 'bvv-bench-data');
/** Python with numpy and nibabel for ../shared/data/make_synthetic_tracts.py. */
const PYTHON = process.env.BVV_PYTHON || 'python3';
const BUNDLE_PATH = '/dist/brain-volume-viewer.js';
const NIIVUE_VERSION = JSON.parse(readFileSync(join(ROOT, 'node_modules/@niivue/niivue/package.json'), 'utf8')).version;

function parseArgs(argv) {
  const get = (name) => argv.find((a) => a.startsWith(`--${name}=`))?.slice(name.length + 3);
  const list = (name) => get(name)?.split(',').filter(Boolean);
  return {
    only: list('only'),
    engines: list('engines'),
    frames: get('frames') ? Number(get('frames')) : MEASURED_FRAMES,
    repeats: get('repeats') ? Number(get('repeats')) : REPEATS,
  };
}

/**
 * Serves our bundle from a copy read when the bench starts. Others may run `npm run build` while the
 * bench runs (it empties dist/ first): every page must load the same bundle, and one at all.
 */
function bundleSnapshotMiddleware(bundle) {
  return async (context, next) => {
    if (context.path !== BUNDLE_PATH) return next();
    context.type = 'application/javascript';
    context.body = bundle;
    return undefined;
  };
}

/** Which source was measured: the commit, and whether src/ had uncommitted changes when built. */
function sourceVersion() {
  try {
    const git = (...args) => execFileSync('git', args, { cwd: ROOT, encoding: 'utf8' }).trim();
    const dirty = git('status', '--porcelain', '--', 'src').length > 0;
    return `${git('rev-parse', '--short', 'HEAD')}${dirty ? ' + uncommitted changes in src/' : ''}`;
  } catch {
    return 'unknown (no git)';
  }
}

function withTimeout(promise, ms, what) {
  let timer;
  const timeout = new Promise((_, reject) => {
    timer = setTimeout(() => reject(new Error(`${what}: no result after ${ms} ms`)), ms);
  });
  return Promise.race([promise, timeout]).finally(() => clearTimeout(timer));
}

function settingsText(engine, caseDef, result) {
  if (engine.engine === 'niivue') {
    const scale = result?.volScaleMultiplier;
    return [
      `NiiVue ${NIIVUE_VERSION} render view`,
      `az ${NIIVUE_FRONT_VIEW_DEG.azimuth}° el ${NIIVUE_FRONT_VIEW_DEG.elevation}°`,
      `orthographic${Number.isFinite(scale) ? `, volScale ${scale.toFixed(3)}` : ''}`,
      '1 sample/voxel (fixed by NiiVue)',
      `MSAA ${NIIVUE_ANTIALIAS ? 'on' : 'off'}`,
      caseDef.tracts || caseDef.generatedTracts ? (engine.fiberRadius ? `tracts as mesh (tubes: fiberRadius ${engine.fiberRadius} mm, fiberSides 5)` : 'tracts as mesh (lines)') : null,
    ]
      .filter(Boolean)
      .join(', ');
  }
  const steps = stepsFor(engine, caseDef);
  const stepsNote = { longest: ' (= longest dim)', reference: ` (${REFERENCE_SAMPLES_PER_VOXEL} × longest dim: the PSNR reference)` }[engine.steps] ?? '';
  return [
    `steps ${steps}${stepsNote}`,
    `opacity ${engine.opacity}`,
    caseDef.tracts || caseDef.generatedTracts ? `tract-detail ${engine.tractDetail ?? 'auto'}` : null,
    engine.tractShape === 'tubes' ? `tract-shape tubes, tract-radius ${engine.tractRadius} mm` : null,
    engine.tractOpacity !== undefined ? `tract-opacity ${engine.tractOpacity}` : null,
    engine.showSlices ? `show-slices ${engine.showSlices}` : null,
    engine.clipPlanes ? `clip-planes ${engine.clipPlanes}` : null,
    engine.overlays ? `${engine.overlays.length} <bvv-volume> (${engine.overlays.map((o) => o.src.split('/').pop()).join(', ')})` : null,
    engine.maxMosaicSize ? `max-mosaic-size ${engine.maxMosaicSize}${result?.mosaic ? ` (${result.mosaic})` : ''}` : null,
    `az ${OUR_FRONT_VIEW_DEG.azimuth}° el ${OUR_FRONT_VIEW_DEG.elevation}°, zoom 1, perspective 30°`,
    `renderer ${result?.activeRenderer ?? engine.renderer}`,
  ]
    .filter(Boolean)
    .join(', ');
}

/** Our `steps` for a case: a number, the longest dimension (1 sample/voxel), or the reference's. */
function stepsFor(engine, caseDef) {
  if (engine.steps === 'longest') return caseDef.longestDimVoxels;
  if (engine.steps === 'reference') return REFERENCE_SAMPLES_PER_VOXEL * caseDef.longestDimVoxels;
  return engine.steps;
}

/** Where a case's files are served from, and where they are on disk (null if missing). */
function caseFiles(caseDef) {
  const dataDir = sharedDataDir(ROOT);
  const files = [{ url: `/shared-data/${caseDef.volume}`, path: dataDir && join(dataDir, caseDef.volume), name: caseDef.volume }];
  if (caseDef.tracts) files.push({ url: `/shared-data/${caseDef.tracts}`, path: dataDir && join(dataDir, caseDef.tracts), name: caseDef.tracts });
  if (caseDef.generatedTracts) {
    files.push({ url: `/bench-data/${caseDef.generatedTracts}`, path: join(GENERATED_DIR, caseDef.generatedTracts), name: caseDef.generatedTracts });
  }
  return files;
}

/**
 * Generates the 100k tractogram with the data folder's own script (the 10k file is its first 10 000
 * streamlines) unless it is there already. Needs numpy and nibabel; says how to get them if not.
 */
function ensureGenerated(caseDef) {
  if (!caseDef.generatedTracts) return null;
  const target = join(GENERATED_DIR, caseDef.generatedTracts);
  if (existsSync(target)) return null;
  const script = join(sharedDataDir(ROOT), 'make_synthetic_tracts.py');
  const [, count, unit] = /(\d+)([km])/.exec(caseDef.generatedTracts) ?? [];
  const n = Number(count) * (unit === 'm' ? 1_000_000 : 1000);
  mkdirSync(GENERATED_DIR, { recursive: true });
  const out = target.replace(/\.trk$/, '');
  console.log(`generating ${target} (${n} streamlines) with ${script} ...`);
  try {
    execFileSync(PYTHON, [script, '--n', String(n), '--out', out, '--formats', 'trk'], { stdio: 'inherit' });
    return null;
  } catch (error) {
    return `could not generate ${target} (${String(error.message).split('\n')[0]}); run: python3 -m venv /tmp/bvv-pyenv && /tmp/bvv-pyenv/bin/pip install numpy nibabel && BVV_PYTHON=/tmp/bvv-pyenv/bin/python npm run bench`;
  }
}

/** One engine on one case, in a fresh browser context (no shared HTTP cache, GPU memory or heap). */
async function runOne(browser, baseUrl, caseDef, engine, frames) {
  const tag = `${caseDef.id}/${engine.id}`;
  const row = {
    caseId: caseDef.id,
    caseLabel: caseDef.label,
    engineId: engine.id,
    engineLabel: engine.engine === 'niivue' ? `NiiVue ${NIIVUE_VERSION}${engine.fiberRadius ? ' tubes' : ''}` : `ours (${engine.id})`,
    reference: Boolean(engine.reference),
    qualityReference: Boolean(engine.qualityReference),
    noPsnr: engine.noPsnr ?? false,
    compareWith: engine.compareWith ?? null,
    baselineFor: engine.baselineFor ?? null,
    linesRow: engine.linesRow ?? null,
    costLabel: engine.costLabel ?? 'our lines',
    settings: settingsText(engine, caseDef),
    result: null,
  };
  const files = caseFiles(caseDef);
  const missing = files.filter((f) => !(f.path && existsSync(f.path))).map((f) => f.name);
  if (missing.length) {
    row.result = { ok: false, error: `data file(s) missing: ${missing.join(', ')}` };
    return row;
  }

  const context = await browser.newContext({
    viewport: { width: CANVAS_WIDTH_CSS_PX, height: CANVAS_HEIGHT_CSS_PX },
    deviceScaleFactor: DEVICE_SCALE_FACTOR,
  });
  const pageErrors = [];
  try {
    const page = await context.newPage();
    page.on('pageerror', (e) => pageErrors.push(e.message));
    page.on('console', (m) => {
      // SwiftShader's "GPU stall due to ReadPixels" performance notes are expected (we sync on purpose).
      if (/GL Driver Message/.test(m.text())) return;
      if (m.type() === 'error' || m.type() === 'warning') console.log(`  [${tag} ${m.type()}] ${m.text()}`);
    });
    await page.goto(`${baseUrl}/bench/${engine.engine}.html`);
    await page.waitForFunction(() => window.benchmarkReady === true, null, { timeout: 60_000 });
    const front = engine.engine === 'niivue' ? NIIVUE_FRONT_VIEW_DEG : OUR_FRONT_VIEW_DEG;
    const params = {
      volumeUrl: files[0].url,
      tractsUrl: files[1]?.url ?? null,
      widthCss: CANVAS_WIDTH_CSS_PX,
      heightCss: CANVAS_HEIGHT_CSS_PX,
      azimuthDeg: front.azimuth,
      elevationDeg: front.elevation,
      warmupFrames: WARMUP_FRAMES,
      frames,
      idleCheckMs: IDLE_CHECK_MS,
      steps: stepsFor(engine, caseDef),
      opacity: engine.opacity,
      renderer: engine.renderer,
      maxMosaicSize: engine.maxMosaicSize ?? 0,
      tractDetail: engine.tractDetail ?? 'auto',
      tractShape: engine.tractShape ?? 'lines',
      tractRadius: engine.tractRadius ?? 0.5,
      tractOpacity: engine.tractOpacity ?? 1,
      showSlices: engine.showSlices ?? '',
      clipPlanes: engine.clipPlanes ?? '',
      overlays: engine.overlays ?? [],
      fiberRadius: engine.fiberRadius ?? 0,
      draftFrames: engine.qualityReference ? 0 : DRAFT_FRAMES,
      matchFraming: NIIVUE_MATCH_FRAMING,
      niivueAntiAlias: NIIVUE_ANTIALIAS,
    };
    const result = await withTimeout(
      page.evaluate((p) => window.benchmark(p), params),
      caseDef.runTimeoutMs ?? RUN_TIMEOUT_MS,
      tag,
    );
    row.result = result;
    row.settings = settingsText(engine, caseDef, result);
    if (pageErrors.length && result.ok) {
      result.ok = false;
      result.error = `page error: ${pageErrors.join('; ')}`;
    }
    if (result.ok && engine.steps === 'longest' && Math.max(...result.dims) !== caseDef.longestDimVoxels) {
      result.ok = false;
      result.error = `volume dims ${result.dims.join('×')} disagree with longestDimVoxels ${caseDef.longestDimVoxels}`;
    }

    // Screenshot of the final frame (the front view again, see azimuthForFrame), for a person to check.
    const shot = join(SCREENSHOT_DIR, `${caseDef.id}--${engine.id}.png`);
    const png = await page.locator(engine.engine === 'niivue' ? '#stage' : '#subject').screenshot({ path: shot });
    row.screenshot = shot;
    row.litFraction = await page.evaluate(
      async (url) => (await import('/bench/page-util.js')).litFraction(url),
      `data:image/png;base64,${png.toString('base64')}`,
    );
    if (result.ok && row.litFraction < MIN_LIT_FRACTION) {
      result.ok = false;
      result.error = `blank picture: ${(100 * row.litFraction).toFixed(2)} % lit pixels`;
    }
    // What stays alive once garbage is collected, including ArrayBuffer backing stores (voxels,
    // points), which usedJSHeapSize leaves out. Taken last: the GC must not fall into a timing.
    const cdp = await context.newCDPSession(page);
    await cdp.send('HeapProfiler.collectGarbage').catch(() => null);
    const heap = await cdp.send('Runtime.getHeapUsage').catch(() => null);
    row.retainedJsHeapBytes = heap?.usedSize ?? null;
    row.retainedArrayBufferBytes = heap?.backingStorageSize ?? null;
  } catch (error) {
    row.result = { ...(row.result ?? {}), ok: false, error: String(error?.message ?? error).split('\n')[0] };
  } finally {
    await context.close();
  }
  return row;
}

/**
 * One table row from the passes of an engine on a case: any failed pass fails the row; otherwise the
 * lowest load and frame times of the passes (the other fields come from the last pass).
 */
function bestOf(passes) {
  const last = passes[passes.length - 1];
  const failed = passes.find((p) => !p.result?.ok);
  const row = { ...last, passes: passes.map((p) => p.result) };
  if (failed) return { ...row, result: failed.result };
  const min = (key) => Math.min(...passes.map((p) => p.result[key] ?? NaN).filter(Number.isFinite));
  row.result = {
    ...last.result,
    loadToFirstFrameMs: min('loadToFirstFrameMs'),
    medianFrameMs: min('medianFrameMs'),
    medianRenderEventMs: last.result.medianRenderEventMs === null ? null : min('medianRenderEventMs'),
    frameWallMs: passes.flatMap((p) => p.result.frameWallMs),
    extraDraws: passes.reduce((n, p) => n + p.result.extraDraws, 0) / passes.length,
    idleDraws: Math.max(...passes.map((p) => p.result.idleDraws)),
  };
  row.litFraction = Math.min(...passes.map((p) => p.litFraction));
  return row;
}

/** The sampling floor (bench/page-util.js samplingFloor) in a fresh page, or null when it fails. */
async function measureSamplingFloor(browser, baseUrl) {
  const context = await browser.newContext();
  try {
    const page = await context.newPage();
    await page.goto(`${baseUrl}/bench/ours.html`);
    return await page.evaluate(async () => (await import('/bench/page-util.js')).samplingFloor());
  } catch (error) {
    console.warn(`sampling floor: ${error.message}`);
    return null;
  } finally {
    await context.close();
  }
}

/**
 * PSNR (dB) of each of our rows' last picture against the quality reference of its case (same view,
 * ${REFERENCE_SAMPLES_PER_VOXEL} samples per voxel), computed in the browser from the screenshots.
 * NiiVue's pictures use another transfer function: they get none.
 */
async function addPsnr(browser, baseUrl, rows) {
  const context = await browser.newContext();
  try {
    const page = await context.newPage();
    await page.goto(`${baseUrl}/bench/ours.html`);
    const dataUrl = (file) => `data:image/png;base64,${readFileSync(file).toString('base64')}`;
    for (const row of rows) {
      const against = ENGINES.find((e) => e.id === row.engineId)?.psnrAgainst ?? 'ours-reference';
      const reference = rows.find((r) => r.caseId === row.caseId && r.engineId === against && r.result?.ok && r.screenshot);
      if (!reference || row.engineId.startsWith('niivue') || row.noPsnr || !row.result?.ok || !row.screenshot) continue;
      row.psnrDb = await page.evaluate(
        async ([a, b]) => (await import('/bench/page-util.js')).psnr(a, b),
        [dataUrl(row.screenshot), dataUrl(reference.screenshot)],
      );
    }
  } finally {
    await context.close();
  }
}

function methodologyText(frames, repeats) {
  return `- **Pages.** One fresh browser context and page per engine × case (no shared HTTP cache, heap or GPU
  memory). Both run in the same headless Chromium, one after the other, never at the same time.
  Data is served from the read-only data folder over loopback HTTP by @web/dev-server; our element
  is the built bundle \`/dist/brain-volume-viewer.js\`; NiiVue ${NIIVUE_VERSION} is its package's
  self-contained ESM bundle \`dist/index.js\` (the \`build/\` entry imports a CommonJS dependency a
  browser cannot load without a bundler), called as a library.
- **load→first frame.** Ours: the element is created (${CANVAS_WIDTH_CSS_PX}×${CANVAS_HEIGHT_CSS_PX} CSS px), appended and its empty scene drawn
  first, so that the WebGL context and shaders exist before t0, as NiiVue's \`attachToCanvas()\`
  also runs before its t0. t0 is taken right before setting \`src\` (and \`tracts\`); the end is
  \`await renderComplete\`, which resolves once the loads finished and a frame was drawn and finished
  on the GPU (fence sync). NiiVue: t0 right before \`loadVolumes([{url}])\` (and \`loadMeshes([{url}])\`,
  started together), the end after both resolved, one \`drawScene()\` and a GPU sync. Both include
  fetch, gunzip, parse, texture upload (NiiVue also computes its gradient texture) and one frame.
  "loaded ms" in the details: ours, the last \`load\` event (layer parsed and handed to the GPU);
  NiiVue, its load promises resolved, then (+…) a GPU sync waiting for the GPU work they issued
  (texture upload and NiiVue's per-slice passes building its RGBA volume and gradient textures,
  which software rendering makes expensive). "draws during load" counts frames drawn between t0 and
  the first complete frame, that one included (NiiVue redraws as each layer arrives, ours when a
  layer is applied); on SwiftShader each such draw costs a full frame.
- **Passes.** Every engine × case is run ${repeats === 1 ? 'once' : `${repeats} times`}, the engine order alternating between passes;
  each number in the main table is the lowest of the passes (the details table lists every pass),
  because other jobs on this shared 2-core machine slow down whichever run they coincide with.
- **Frame time.** ${WARMUP_FRAMES} warm-up frame, then the median of ${frames} frames. Each frame moves the camera
  by 1° of azimuth (alternating +1°/−1° around the front view, so the last frame is the front view
  again). Ours: wall time from setting \`azimuth\` to \`await renderComplete\` (the headline; it
  includes the wait for the animation frame the element schedules its draw in, and the 1 ms fence
  polling); the \`render\` event's \`detail.ms\` (draw calls until the fence signalled) is in the
  details table. NiiVue: wall time from setting \`scene.renderAzimuth\` (a setter that does not draw)
  through \`drawScene()\` and a GPU sync: \`gl.finish()\` plus a 1-pixel \`readPixels\` of the default
  framebuffer. (\`drawScene()\` ends with \`gl.finish()\` itself, but in Chromium that returns in ~1 ms
  without the frame being executed; only the readPixels waits for it.) NiiVue only draws when \`drawScene()\` is called (by the
  API, input events or its ResizeObserver); the bench wraps \`drawScene\` to count calls: "draws per
  frame" must be 1 and "idle draws" (${IDLE_CHECK_MS} ms of quiet after the last frame) 0, for both engines.
- **Camera.** Both look at the front of the head (ours azimuth ${OUR_FRONT_VIEW_DEG.azimuth}°, NiiVue azimuth ${NIIVUE_FRONT_VIEW_DEG.azimuth}°, both
  elevation 0°). Ours is a 30° perspective camera, NiiVue's is orthographic; ${NIIVUE_MATCH_FRAMING ? `NiiVue's \`volScaleMultiplier\`
  is set so that both show the same mm per pixel at the volume centre (the "lit pixels" column shows
  how much of the canvas each engine covered: the ray-casting cost grows with it).` : 'both use their default framing.'}
  Each engine places the volume by its header; \`paper/orig_T1_256.nii.gz\` (axis codes L,I,A) comes
  out head-down in both, so its front view shows the face upside down in every screenshot.
- **Sampling.** NiiVue's ray caster takes one sample per voxel along each ray (with empty-space
  skipping and early ray termination of its own) and has no quality setting; ours takes \`steps\`
  samples along the volume's longest edge: the paper's default 50, and a second row with steps =
  the longest dimension in voxels (about one sample per voxel, comparable image quality).
- **GPU sync.** Software rendering (SwiftShader): a frame takes hundreds of ms, and a frame that is
  issued but not finished is not counted as done: ours waits on \`fenceSync\`, NiiVue on
  \`gl.finish()\` + \`readPixels\`. SwiftShader runs shaders on the same 2 CPU cores as JavaScript,
  so GPU-side preprocessing (NiiVue's load) and pixel work weigh far more than on a hardware GPU:
  these ratios say little about a machine with a real GPU.
- **Memory.** JS heap after load = \`performance.memory.usedJSHeapSize\` (with
  --enable-precise-memory-info), the larger of the samples after the first and after the last
  frame, garbage included. Retained after GC = CDP \`HeapProfiler.collectGarbage\` then
  \`Runtime.getHeapUsage()\` at the end of the run: \`usedSize\` and \`backingStorageSize\` (the
  ArrayBuffers of voxels and points live there, not in the JS heap). Our GPU MB =
  \`gpuResources.bytes\` (texture and buffer storage as requested); NiiVue does not report its GPU
  memory.
- **Checks.** A run fails (and the command exits with status 1) when the engine reports an error,
  the data is missing, a page throws, the run takes over ${RUN_TIMEOUT_MS / 1000} s (${CASES.filter((c) => c.runTimeoutMs).map((c) => `${c.id}: ${c.runTimeoutMs / 1000} s`).join(', ')}), or its screenshot has fewer than
  ${100 * MIN_LIT_FRACTION} % lit pixels (max channel > 8/255).
- **Not comparable.** Transfer functions and shading differ (NiiVue's default grey colormap and
  gradient-lit surface look vs the paper's equations 1–4), so the pictures are not the same image;
  the table compares the cost of each engine's own default render at matched size, view and
  sampling density. With tracts, NiiVue draws every streamline (its frame time includes them) but
  its default volume rendering is opaque, so they are hidden inside the brain in its screenshot;
  ours composites them inside the translucent volume. NiiVue's draw is synchronous (called
  directly), ours is scheduled in the next animation frame: the headline wall time of ours includes
  up to one frame interval of scheduling that NiiVue's does not.`;
}

async function main() {
  const started = performance.now();
  // Other work on this 2-core machine slows both engines down: the load average shows if there was any.
  const loadAverageAtStart = os.loadavg()[0];
  const args = parseArgs(process.argv.slice(2));
  const cases = CASES.filter((c) => !args.only || args.only.includes(c.id));
  const engines = ENGINES.filter((e) => !args.engines || args.engines.includes(e.id));
  if (!cases.length || !engines.length) throw new Error('no case or engine matches the filters');
  if (!(args.frames >= 1)) throw new Error('--frames must be a positive number');
  if (!(args.repeats >= 1)) throw new Error('--repeats must be a positive number');
  if (args.frames < 7) console.warn(`--frames=${args.frames}: fewer than 7 frames, for quick checks only`);
  const bundleFile = join(ROOT, BUNDLE_PATH);
  if (!existsSync(bundleFile)) throw new Error(`${BUNDLE_PATH} missing: run npm run build`);
  const bundle = readFileSync(bundleFile);
  const bundleText = `${BUNDLE_PATH.slice(1)} ${bundle.length} bytes, sha256 ${createHash('sha256').update(bundle).digest('hex').slice(0, 12)}, built from ${sourceVersion()}`;
  if (!sharedDataDir(ROOT)) throw new Error('data folder not found (set BVV_SHARED_DATA)');
  mkdirSync(SCREENSHOT_DIR, { recursive: true });

  const server = await startDevServer({
    config: { rootDir: ROOT, port: 0, hostname: '127.0.0.1', nodeResolve: false, middleware: [bundleSnapshotMiddleware(bundle), sharedDataMiddleware(ROOT), folderMiddleware('/bench-data/', GENERATED_DIR)] },
    readCliArgs: false,
    readFileConfig: false,
    logStartMessage: false,
  });
  const baseUrl = `http://127.0.0.1:${server.server.address().port}`;
  const browser = await chromium.launch(chromiumLaunchOptions({ args: [...CHROMIUM_FLAGS, ...EXTRA_CHROMIUM_FLAGS] }));
  const browserVersion = browser.version();
  const runs = [];
  let rows = [];
  let floor = null;
  try {
    for (const caseDef of cases) {
      const generationError = ensureGenerated(caseDef);
      if (generationError) console.warn(generationError);
      const runsHere = (e) => (!e.cases || e.cases.includes(caseDef.id)) && (!caseDef.engines || caseDef.engines.includes(e.id));
      const timed = engines.filter((e) => !e.qualityReference && runsHere(e));
      const frames = caseDef.frames && args.frames === MEASURED_FRAMES ? caseDef.frames : args.frames;
      for (let pass = 0; pass < args.repeats; pass++) {
        // Alternate the order so that a burst of outside load does not always hit the same engine.
        // The quality reference runs once, last: only its picture is used.
        const order = pass % 2 ? [...timed].reverse() : timed;
        if (pass === args.repeats - 1) order.push(...engines.filter((e) => e.qualityReference && runsHere(e)));
        for (const engine of order) {
          const t = performance.now();
          const run = await runOne(browser, baseUrl, caseDef, engine, engine.qualityReference ? 1 : frames);
          runs.push(run);
          const r = run.result;
          const where = `${caseDef.id} / ${engine.id} (pass ${pass + 1}, load average ${os.loadavg()[0].toFixed(1)})`;
          console.log(
            r?.ok
              ? `${where}: load→first frame ${r.loadToFirstFrameMs.toFixed(0)} ms, median frame ${r.medianFrameMs.toFixed(0)} ms (${((performance.now() - t) / 1000).toFixed(0)} s)`
              : `${where}: FAILED ${r?.error}`,
          );
        }
      }
    }
    rows = cases.flatMap((c) =>
      engines.map((e) => runs.filter((r) => r.caseId === c.id && r.engineId === e.id)).filter((passes) => passes.length).map(bestOf),
    );
    await addPsnr(browser, baseUrl, rows);
    floor = await measureSamplingFloor(browser, baseUrl);
  } finally {
    await browser.close();
    await server.stop();
  }
  addRatios(rows);

  const first = rows.find((r) => r.result?.ok)?.result;
  const gpu = rows.find((r) => r.result?.glRenderer)?.result.glRenderer ?? 'unknown';
  const cpus = os.cpus();
  const machine = [
    `${cpus.length} cores (${cpus[0]?.model.trim()}), navigator.hardwareConcurrency ${first?.hardwareConcurrency ?? '?'}`,
    `${(os.totalmem() / 2 ** 30).toFixed(0)} GB RAM`,
    /swiftshader/i.test(gpu) ? 'no GPU: WebGL2 on SwiftShader (software)' : first ? 'hardware GPU' : 'GPU unknown (no run succeeded)',
    `WebGL renderer "${gpu}"`,
    `1-min load average ${loadAverageAtStart.toFixed(2)} at start, ${os.loadavg()[0].toFixed(2)} at end`,
  ].join(', ');
  const floorText = floor
    ? `${(floor.samplesPerSecond / 1e6).toFixed(0)} M trilinear samples/s (a bare full-screen pass at the end of the run: ${floor.width}×${floor.height} pixels × ${floor.samples} samples of a ${floor.size}³ R8 3D texture in ${floor.ms.toFixed(0)} ms); a frame of N samples takes at least N / this`
    : 'not measured';
  const totalSeconds = (performance.now() - started) / 1000;
  const markdown = resultsMarkdown({
    date: new Date().toISOString(),
    command: process.argv.length > 2 ? `node bench/run.mjs ${process.argv.slice(2).join(' ')}` : 'npm run bench',
    machine: `${machine}\n- sampling floor: ${floorText}`,
    browser: `Chromium ${browserVersion} headless (playwright-core), devicePixelRatio ${first?.devicePixelRatio ?? '?'}`,
    bundle: `ours = ${bundleText}; NiiVue = @niivue/niivue ${NIIVUE_VERSION} (node_modules/@niivue/niivue/dist/index.js)`,
    rows,
    totalSeconds,
    methodology: methodologyText(args.frames, args.repeats),
    notes: observations(rows),
    sections: companionSections(),
  });
  const filtered = Boolean(args.only || args.engines || args.frames !== MEASURED_FRAMES || args.repeats !== REPEATS);
  const out = filtered ? join(SCREENSHOT_DIR, 'RESULTS.partial.md') : RESULTS_FILE;
  writeFileSync(out, markdown);

  console.log(`\n${mainTable(rows)}\n`);
  console.log(`Chromium ${browserVersion}, ${machine}`);
  console.log('screenshots:');
  for (const r of rows) if (r.screenshot) console.log(`  ${r.screenshot}`);
  console.log(`wrote ${out} (total ${totalSeconds.toFixed(0)} s)`);

  const failed = rows.filter((r) => !r.result?.ok);
  if (failed.length) {
    console.error(`${failed.length} run(s) failed: ${failed.map((r) => `${r.caseId}/${r.engineId}`).join(', ')}`);
    process.exitCode = 1;
  }
}

main().catch((error) => {
  console.error(error);
  process.exitCode = 1;
});
