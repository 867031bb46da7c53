// Drives a real JupyterLab with Playwright (the system Chromium) through a notebook that uses the
// Python widget, and checks what a person would see: the brain and its fibres in the output cell,
// traits changing the picture, controls changing traits, events reaching Python callbacks, PNG
// snapshots, and no WebGL context left behind when the cell runs again. Used by test-python.mjs.
import { randomBytes } from 'node:crypto';
import { readFileSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { chromium } from 'playwright-core';
import { chromiumLaunchOptions } from './browsers.mjs';

/** Hang guards only: nothing here asserts on time. Software rendering is slow and machines are shared. */
const PAGE_TIMEOUT_MS = 180_000;
const CELL_TIMEOUT_MS = 300_000;
const POLL_CELL_TRIES = 60;
/** The widget stays small: frames take hundreds of ms under SwiftShader. */
export const TEST_WIDGET_SIZE = [256, 192];
const BACKGROUND = [16, 32, 48]; // #102030

/** Counts WebGL contexts the page creates (init script: before any page script runs). */
const COUNT_CONTEXTS = `
  (() => {
    const made = [];
    window.__bvvContexts = made;
    const wrap = (proto) => {
      const original = proto.getContext;
      proto.getContext = function (type, ...rest) {
        const context = original.call(this, type, ...rest);
        if (context && /webgl/i.test(String(type)) && !made.includes(context)) made.push(context);
        return context;
      };
    };
    wrap(HTMLCanvasElement.prototype);
    if (typeof OffscreenCanvas !== 'undefined') wrap(OffscreenCanvas.prototype);
  })();
`;

/** A notebook: a setup cell, the viewer cell (run again and again) and a scratch cell the test fills. */
export function writeNotebook(path, { kernel, volume, tracts, size = TEST_WIDGET_SIZE }) {
  const code = (text) => ({ cell_type: 'code', metadata: {}, execution_count: null, outputs: [], source: text });
  const setup = [
    'import json, pathlib',
    'import brain_volume_viewer',
    'from brain_volume_viewer import SnapshotPending, Url, Viewer',
    'loads, errors = [], []',
    'print("MODULE", brain_volume_viewer.__file__)',
  ].join('\n');
  const viewer = [
    `viewer = Viewer(volume=${JSON.stringify(volume)},`,
    `                tracts=${JSON.stringify(tracts)},`,
    '                opacity=3, background="#102030",',
    `                layout={"width": "${size[0]}px", "height": "${size[1]}px"})`,
    'viewer.on_load(loads.append)',
    'viewer.on_error(errors.append)',
    'viewer',
  ].join('\n');
  const notebook = {
    cells: [code(setup), code(viewer), code('# scratch cell: the test writes here')],
    metadata: { kernelspec: { name: kernel, display_name: kernel, language: 'python' }, language_info: { name: 'python' } },
    nbformat: 4,
    nbformat_minor: 5,
  };
  writeFileSync(path, JSON.stringify(notebook, null, 1));
}

/** The picture in the element's canvas, summarised: what the checks below need, computed in the page. */
async function pictureStats(page) {
  return page.evaluate((background) => {
    const elements = document.querySelectorAll('brain-volume-viewer');
    const element = elements[elements.length - 1];
    const canvas = element?.shadowRoot?.querySelector('canvas');
    if (!canvas || canvas.width === 0) return null;
    const { width, height } = canvas;
    const data = canvas.getContext('2d').getImageData(0, 0, width, height).data;
    const near = (i, rgb, tol) => Math.abs(data[i] - rgb[0]) <= tol && Math.abs(data[i + 1] - rgb[1]) <= tol && Math.abs(data[i + 2] - rgb[2]) <= tol;
    let border = 0;
    let borderBackground = 0;
    let centre = 0;
    let centreGrey = 0;
    let centreCovered = 0;
    let coloured = 0;
    let sum = 0;
    const margin = Math.round(Math.min(width, height) * 0.06);
    for (let y = 0; y < height; y++) {
      for (let x = 0; x < width; x++) {
        const i = (y * width + x) * 4;
        const [r, g, b] = [data[i], data[i + 1], data[i + 2]];
        const spread = Math.max(r, g, b) - Math.min(r, g, b);
        const light = (r + g + b) / 3;
        sum += light;
        if (spread > 60) coloured++;
        if (x < margin || y < margin || x >= width - margin || y >= height - margin) {
          border++;
          if (near(i, background, 6)) borderBackground++;
        }
        if (Math.abs(x - width / 2) < width / 6 && Math.abs(y - height / 2) < height / 4) {
          centre++;
          // Grey brain: bright above the background, channels within 24 levels of each other.
          if (spread < 24 && light > 70) centreGrey++;
          if (!near(i, background, 12)) centreCovered++;
        }
      }
    }
    return {
      width,
      height,
      borderBackground: borderBackground / border,
      centreGrey: centreGrey / centre,
      centreCovered: centreCovered / centre,
      coloured: coloured / (width * height),
      meanLight: sum / (width * height),
      pixels: Array.from(data),
    };
  }, BACKGROUND);
}

/** Saves the picture on screen (the element's canvas) as a PNG, for a person to look at. */
async function saveCanvas(page, file) {
  const dataUrl = await page.evaluate(() => {
    const elements = document.querySelectorAll('brain-volume-viewer');
    return elements[elements.length - 1]?.shadowRoot?.querySelector('canvas')?.toDataURL('image/png') ?? null;
  });
  if (dataUrl) writeFileSync(file, Buffer.from(dataUrl.split(',')[1], 'base64'));
}

/** Mean absolute difference of two equal-size RGBA pixel arrays, in levels. */
function meanDifference(a, b) {
  let sum = 0;
  for (let i = 0; i < a.length; i += 4) sum += Math.abs(a[i] - b[i]) + Math.abs(a[i + 1] - b[i + 1]) + Math.abs(a[i + 2] - b[i + 2]);
  return sum / ((a.length / 4) * 3);
}

class Checks {
  constructor(prefix, log) {
    this.prefix = prefix;
    this.log = log;
    this.results = [];
  }

  async run(name, body) {
    const started = Date.now();
    try {
      const note = await body();
      this.results.push({ name: `${this.prefix}: ${name}`, ok: true, note });
      this.log(`  ok   ${this.prefix}: ${name}${note ? ` (${note})` : ''} [${((Date.now() - started) / 1000).toFixed(1)} s]`);
      return true;
    } catch (error) {
      this.results.push({ name: `${this.prefix}: ${name}`, ok: false, message: error.message });
      this.log(`  FAIL ${this.prefix}: ${name}: ${error.message}`);
      return false;
    }
  }
}

/** Rejects when `promise` has not settled after `ms` (a hung kernel or page must not hold the run). */
function guard(promise, ms, what) {
  let timer;
  const timeout = new Promise((_, reject) => {
    timer = setTimeout(() => reject(new Error(`${what}: no answer after ${ms / 1000} s`)), ms);
  });
  return Promise.race([promise, timeout]).finally(() => clearTimeout(timer));
}

function expect(condition, message) {
  if (!condition) throw new Error(message);
}

/** Opens the notebook in JupyterLab and returns helpers that run cells through JupyterLab's own commands. */
async function openNotebook(page, url) {
  await page.goto(url, { timeout: PAGE_TIMEOUT_MS });
  await page.waitForFunction(
    () => {
      const panel = window.jupyterapp?.shell?.currentWidget;
      return panel?.content?.widgets?.length >= 3 && panel.sessionContext?.session?.kernel?.status === 'idle';
    },
    null,
    { timeout: PAGE_TIMEOUT_MS, polling: 250 },
  );
  /** Runs cell `index` (optionally with new source) and returns its text output; throws on a Python error. */
  const runCell = async (index, source) => {
    const outcome = await guard(page.evaluate(
      async ([i, text]) => {
        const app = window.jupyterapp;
        const panel = app.shell.currentWidget;
        const cell = panel.content.widgets[i];
        if (text !== null) cell.model.sharedModel.setSource(text);
        panel.content.activeCellIndex = i;
        await app.commands.execute('notebook:run-cell');
        const outputs = cell.model.outputs.toJSON();
        const text_ = outputs.map((o) => (o.output_type === 'stream' ? [].concat(o.text).join('') : '')).join('');
        const error = outputs.find((o) => o.output_type === 'error');
        return { text: text_, error: error ? `${error.ename}: ${error.evalue}` : null };
      },
      [index, source ?? null],
    ), CELL_TIMEOUT_MS, `running cell ${index}`);
    if (outcome.error) throw new Error(`cell ${index} raised ${outcome.error}`);
    return outcome.text;
  };
  return { runCell };
}

/** Waits for one viewer element in the page with both layers on screen and its frame finished. */
async function waitForViewer(page) {
  await page.waitForFunction(
    () => {
      const elements = document.querySelectorAll('brain-volume-viewer');
      return elements.length === 1 && elements[0].volume !== null && elements[0].tractogram !== null;
    },
    null,
    { timeout: CELL_TIMEOUT_MS, polling: 100 },
  );
  await frameDone(page);
}

/** Waits for the viewer's renderComplete (with a hang guard). */
function frameDone(page) {
  return guard(page.evaluate(() => document.querySelector('brain-volume-viewer').renderComplete), CELL_TIMEOUT_MS, 'renderComplete');
}

async function liveContexts(page) {
  return page.evaluate(() => window.__bvvContexts.filter((gl) => !gl.isContextLost()).length);
}

/**
 * Runs the checks on one JupyterLab server. `full` adds the longer ones (controls, events, the 20
 * re-runs); the wheel's run does the picture, a trait and the snapshots.
 */
export async function runNotebookChecks({ base, token, notebook, prefix, outDir, full, screenshot, expectModuleUnder, size = TEST_WIDGET_SIZE, log = console.log }) {
  const checks = new Checks(prefix, log);
  const browser = await chromium.launch(chromiumLaunchOptions({ timeout: 60_000 }));
  try {
    const context = await browser.newContext({ viewport: { width: 1100, height: 1000 }, deviceScaleFactor: 1 });
    await context.addInitScript(COUNT_CONTEXTS);
    const page = await context.newPage();
    const consoleErrors = [];
    page.on('pageerror', (error) => consoleErrors.push(error.message));
    // `reset`: a fresh workspace. The server keeps the layout of the run before (the source notebook, whose
    // kernel still runs); restored beside this notebook, its viewer would be the page's first one.
    const { runCell } = await openNotebook(page, `${base}/lab/tree/${notebook}?reset&token=${token}`);
    const setupOutput = await runCell(0);
    if (expectModuleUnder) {
      const where = /MODULE (.*)/.exec(setupOutput)?.[1] ?? '';
      await checks.run('the kernel imports the installed wheel', () => {
        expect(where.startsWith(expectModuleUnder), `brain_volume_viewer came from ${where}, not from ${expectModuleUnder}`);
        return where;
      });
    }
    await runCell(1);
    let first = null;
    await checks.run('the viewer cell shows the brain and coloured fibres', async () => {
      await waitForViewer(page);
      first = await pictureStats(page);
      expect(first, 'no canvas with a picture in the output cell');
      expect(first.width === size[0] && first.height === size[1], `canvas ${first.width}x${first.height}, layout asked ${size.join('x')}`);
      await saveCanvas(page, join(outDir, `${prefix}-opacity-3.png`));
      // Opacity 3: a translucent brain in the middle of the background, its fibres showing through.
      expect(first.borderBackground > 0.9, `only ${(first.borderBackground * 100).toFixed(1)} % of the border is the background #102030`);
      expect(first.centreCovered > 0.8, `only ${(first.centreCovered * 100).toFixed(1)} % of the centre is drawn (brain or fibres)`);
      expect(first.coloured > 0.05, `only ${(first.coloured * 100).toFixed(2)} % coloured (fibre) pixels`);
      return `border ${(first.borderBackground * 100).toFixed(0)} % background, centre ${(first.centreCovered * 100).toFixed(0)} % drawn, ${(first.coloured * 100).toFixed(1)} % coloured`;
    });
    if (screenshot) {
      // The setup cell and the viewer cell with its output, as a person sees them.
      const boxes = await Promise.all([0, 1].map((i) => page.locator('.jp-Notebook .jp-Cell').nth(i).boundingBox()));
      const x = Math.min(...boxes.map((b) => b.x)) - 4;
      const y = Math.min(...boxes.map((b) => b.y)) - 4;
      const right = Math.max(...boxes.map((b) => b.x + b.width)) + 4;
      const bottom = Math.max(...boxes.map((b) => b.y + b.height)) + 4;
      await page.screenshot({ path: screenshot, clip: { x: Math.max(0, x), y: Math.max(0, y), width: right - Math.max(0, x), height: bottom - Math.max(0, y) } });
    }
    await checks.run('opacity set from Python changes the picture', async () => {
      expect(first, 'no first picture');
      await runCell(2, 'viewer.opacity = 40');
      await page.waitForFunction(() => document.querySelector('brain-volume-viewer')?.opacity === 40, null, { timeout: CELL_TIMEOUT_MS });
      await frameDone(page);
      const after = await pictureStats(page);
      await saveCanvas(page, join(outDir, `${prefix}-opacity-40.png`));
      const difference = meanDifference(first.pixels, after.pixels);
      expect(difference > 3, `the picture barely changed (mean difference ${difference.toFixed(2)} levels)`);
      // Opacity 40: an opaque grey cortex that hides the fibres inside the brain.
      expect(after.centreGrey > 0.5, `only ${(after.centreGrey * 100).toFixed(1)} % grey brain pixels in the centre at opacity 40`);
      expect(after.coloured < first.coloured * 0.3, `coloured pixels ${(first.coloured * 100).toFixed(1)} % -> ${(after.coloured * 100).toFixed(1)} %: the opaque cortex should hide most fibres`);
      expect(after.borderBackground > 0.9, 'the background around the brain is gone at opacity 40');
      return `mean difference ${difference.toFixed(1)} levels, centre ${(after.centreGrey * 100).toFixed(0)} % grey, coloured ${(first.coloured * 100).toFixed(1)} % -> ${(after.coloured * 100).toFixed(1)} %`;
    });
    await checks.run('snapshot_async returns a PNG of the picture after a change in the same cell', async () => {
      const file = join(outDir, `${prefix}-snapshot-async.png`);
      const text = await runCell(2, `viewer.opacity = 3\npng = await viewer.snapshot_async()\npathlib.Path(${JSON.stringify(file)}).write_bytes(png)\nprint("PNG", len(png), viewer.opacity)`);
      expect(/PNG \d+ 3\.0/.test(text), `unexpected output ${JSON.stringify(text)}`);
      const png = readFileSync(file);
      expect(png.subarray(1, 4).toString() === 'PNG', 'not a PNG');
      const [w, h] = [png.readUInt32BE(16), png.readUInt32BE(20)];
      expect(w === size[0] && h === size[1], `PNG is ${w}x${h}`);
      // The same picture as on screen: compare with the canvas (decoded by the browser).
      const difference = await page.evaluate(async (bytes) => {
        const bitmap = await createImageBitmap(new Blob([new Uint8Array(bytes)], { type: 'image/png' }));
        const c = new OffscreenCanvas(bitmap.width, bitmap.height);
        const g = c.getContext('2d');
        g.drawImage(bitmap, 0, 0);
        const png = g.getImageData(0, 0, bitmap.width, bitmap.height).data;
        const shown = document.querySelector('brain-volume-viewer').shadowRoot.querySelector('canvas');
        const screen = shown.getContext('2d').getImageData(0, 0, shown.width, shown.height).data;
        let sum = 0;
        for (let i = 0; i < png.length; i++) if (i % 4 !== 3) sum += Math.abs(png[i] - screen[i]);
        return sum / ((png.length / 4) * 3);
      }, Array.from(png));
      expect(difference < 0.5, `the PNG differs from the picture on screen by ${difference.toFixed(2)} levels on average`);
      const stats = await pictureStats(page);
      expect(meanDifference(stats.pixels, first.pixels) < 0.5, 'opacity 3 again does not give the first picture again');
      return `${png.length} bytes, ${w}x${h}, same as the screen`;
    });
    await checks.run('snapshot() in a later cell returns the picture the front end pushed; save_png writes it', async () => {
      const file = join(outDir, `${prefix}-save-png.png`);
      const code = `try:\n    viewer.save_png(${JSON.stringify(file)})\n    print("SAVED")\nexcept SnapshotPending:\n    print("PENDING")`;
      // The picture arrives once the frame settled; each run of the cell lets the kernel read messages.
      let text = '';
      for (let i = 0; i < POLL_CELL_TRIES && !text.includes('SAVED'); i++) {
        text = await runCell(2, code);
        if (!text.includes('SAVED')) await page.waitForTimeout(500);
      }
      expect(text.includes('SAVED'), `still ${JSON.stringify(text)}`);
      const png = readFileSync(file);
      expect(png.subarray(1, 4).toString() === 'PNG', 'not a PNG');
      // A change in the same cell makes the pushed picture stale: snapshot() must not return it.
      const stale = await runCell(2, `viewer.azimuth = 30\ntry:\n    viewer.snapshot()\n    print("RETURNED")\nexcept SnapshotPending:\n    print("PENDING")`);
      expect(stale.includes('PENDING'), `snapshot() right after a change gave ${JSON.stringify(stale)}`);
      await runCell(2, 'viewer.azimuth = 0');
      return `${png.length} bytes`;
    });
    if (full) {
      await checks.run('a slider of the built-in controls changes the trait', async () => {
        await runCell(2, 'viewer.controls = True');
        const slider = page.locator('brain-volume-viewer #bvv-opacity');
        await slider.waitFor({ timeout: CELL_TIMEOUT_MS });
        await slider.fill('12');
        let text = '';
        for (let i = 0; i < POLL_CELL_TRIES && !text.includes('12.0'); i++) {
          text = await runCell(2, 'print(viewer.opacity)');
          if (!text.includes('12.0')) await page.waitForTimeout(250);
        }
        expect(text.trim() === '12.0', `viewer.opacity is ${text.trim()} after the slider moved to 12`);
        await runCell(2, 'viewer.controls = False\nviewer.opacity = 3');
        return 'viewer.opacity == 12.0';
      });
      await checks.run('load and error events reach on_load and on_error with the element details', async () => {
        await frameDone(page);
        const before = await pictureStats(page);
        await runCell(2, 'viewer.tracts = b"this is not a tractogram"\nviewer.volume = Url("/files/no-such-volume.nii.gz")');
        let state = null;
        for (let i = 0; i < POLL_CELL_TRIES; i++) {
          state = JSON.parse(await runCell(2, 'print(json.dumps({"loads": loads, "errors": errors}))'));
          if (state.errors.length >= 2) break;
          await page.waitForTimeout(250);
        }
        const layers = state.loads.map((l) => l.layer).sort();
        expect(JSON.stringify(layers) === '["tracts","volume"]', `loads ${JSON.stringify(state.loads)}`);
        expect(state.loads.every((l) => l.url === ''), 'data given as bytes should load with url ""');
        const tracts = state.errors.find((e) => e.layer === 'tracts');
        const volume = state.errors.find((e) => e.layer === 'volume');
        expect(tracts && tracts.code === 'bad-magic' && tracts.message, `tracts error ${JSON.stringify(tracts)}`);
        expect(volume && volume.code === 'http-404' && volume.url === '/files/no-such-volume.nii.gz', `volume error ${JSON.stringify(volume)}`);
        // The previous scene stays on screen.
        await frameDone(page);
        const stats = await pictureStats(page);
        const difference = meanDifference(stats.pixels, before.pixels);
        expect(difference < 0.5, `the failed loads changed the scene (mean difference ${difference.toFixed(2)} levels)`);
        return `${state.loads.length} loads, errors ${state.errors.map((e) => e.code).join(', ')}`;
      });
      await checks.run('on_pick gets the detail of a pick event the element fires', async () => {
        // The element fires no pick yet (picking is its own issue): the page fires one as the element
        // will, and the callback must get its detail as JSON (the Float32Array as a list).
        await runCell(2, 'picks = []\nviewer.on_pick(picks.append)');
        await page.evaluate(() => {
          const detail = { layer: 'tracts', streamline: 7, point: new Float32Array([1.5, -2, 30]) };
          document.querySelector('brain-volume-viewer').dispatchEvent(new CustomEvent('pick', { detail }));
        });
        let picks = [];
        for (let i = 0; i < POLL_CELL_TRIES && picks.length === 0; i++) {
          picks = JSON.parse(await runCell(2, 'print(json.dumps(picks))'));
          if (picks.length === 0) await page.waitForTimeout(250);
        }
        expect(JSON.stringify(picks) === '[{"layer":"tracts","streamline":7,"point":[1.5,-2,30]}]', `picks ${JSON.stringify(picks)}`);
        return JSON.stringify(picks[0]);
      });
      await checks.run('a list of two tract sources (a file and streamlines) shows as two tract layers', async () => {
        // The element's load events of this cell's tract layers (the root's: no target).
        await page.evaluate(() => {
          const el = document.querySelector('brain-volume-viewer');
          window.__bvvTractLoads = [];
          el.addEventListener('load', (e) => {
            if (e.detail.layer === 'tracts' && !e.detail.target) window.__bvvTractLoads.push(e.detail.url);
          });
        });
        const code = [
          'import numpy as np',
          'extra = [np.array([[0, 0, 0], [0, 0, 40]], np.float32) + i for i in range(3)]',
          'viewer.tracts = ["data/synthetic_10k.trk", extra]',
        ].join('\n');
        await runCell(2, code);
        await page.waitForFunction(() => window.__bvvTractLoads.length === 2, null, { timeout: CELL_TIMEOUT_MS });
        await frameDone(page);
        const first = await page.evaluate(() => document.querySelector('brain-volume-viewer').tractogram?.offsets.length - 1);
        expect(first === 10_000, `the first layer has ${first} streamlines, not the file's 10 000`);
        const stats = await pictureStats(page);
        expect(stats.coloured > 0.05, 'no fibres on screen after the two tract layers loaded');
        return 'two load events, the first layer with the file\'s 10 000 streamlines';
      });
      await checks.run('surfaces, overlays and a network given as local files reach the element', async () => {
        const code = [
          'viewer.surfaces = ["data/lh.pial", "data/rh.pial"]',
          'viewer.overlays = ["data/lh.curv", "data/rh.curv"]',
          'viewer.network = "data/synthetic_10k_dosenbach68.json"',
        ].join('\n');
        await runCell(2, code);
        await page.waitForFunction(
          () => {
            const el = document.querySelector('brain-volume-viewer');
            return el?.surfaceData.length === 2 && el.overlayData.length === 2 && el.networkData !== null;
          },
          null,
          { timeout: CELL_TIMEOUT_MS },
        );
        await frameDone(page);
        const found = await page.evaluate(() => {
          const el = document.querySelector('brain-volume-viewer');
          return { vertices: el.surfaceData.map((s) => s.positions.length / 3), overlay: el.overlayData.map((o) => o.length), nodes: el.networkData.nodes.length };
        });
        expect(found.vertices.every((n, i) => n > 1000 && n === found.overlay[i]), `surfaces ${found.vertices}, overlays ${found.overlay}`);
        expect(found.nodes === 68, `${found.nodes} network nodes, the Dosenbach network has 68`);
        await runCell(2, 'viewer.surfaces = None\nviewer.overlays = None\nviewer.network = None\nviewer.tracts = "data/synthetic_10k.trk"');
        await page.waitForFunction(() => {
          const el = document.querySelector('brain-volume-viewer');
          return el?.surfaceData.length === 0 && el.networkData === null && el.tractogram?.offsets.length === 10_001;
        }, null, { timeout: CELL_TIMEOUT_MS });
        return `${found.vertices.join(' + ')} vertices with their curvature, ${found.nodes} nodes; removed again`;
      });
      await checks.run('snapshot() from another thread asks the front end and waits; an undisplayed widget says so', async () => {
        const start = [
          'import threading',
          'box = {}',
          'def grab():',
          '    try:',
          '        box["png"] = viewer.snapshot(timeout=120)',
          '    except Exception as error:',
          '        box["error"] = repr(error)',
          'viewer.azimuth = 20  # the pushed picture is stale now: the thread must ask',
          'grabber = threading.Thread(target=grab)',
          'grabber.start()',
        ].join('\n');
        await runCell(2, start);
        let text = '';
        for (let i = 0; i < POLL_CELL_TRIES && !/PNG|ERROR/.test(text); i++) {
          text = await runCell(2, 'grabber.join(0.2)\nprint("PNG" if "png" in box else ("ERROR " + box["error"]) if "error" in box else "WAITING")');
        }
        expect(text.startsWith('PNG'), `the thread got ${JSON.stringify(text)}`);
        const hidden = await runCell(
          2,
          'hidden = Viewer()\ntry:\n    await hidden.snapshot_async(timeout=60)\n    print("RETURNED")\nexcept RuntimeError as error:\n    print("REFUSED", error)\nviewer.azimuth = 0',
        );
        expect(/REFUSED .*not displayed/.test(hidden), `an undisplayed widget's snapshot gave ${JSON.stringify(hidden)}`);
        return 'thread: PNG; undisplayed: RuntimeError';
      });
      await checks.run('running the viewer cell 20 more times keeps one live WebGL context and no GPU objects behind', async () => {
        await runCell(1);
        await waitForViewer(page);
        const baseline = await page.evaluate(() => customElements.get('brain-volume-viewer').pageGpuResources);
        const created = await page.evaluate(() => window.__bvvContexts.length);
        let most = 0;
        for (let i = 0; i < 20; i++) {
          await runCell(1);
          await waitForViewer(page);
          most = Math.max(most, await liveContexts(page));
          expect(most === 1, `${most} live WebGL contexts after run ${i + 1}`);
        }
        const resources = await page.evaluate(() => customElements.get('brain-volume-viewer').pageGpuResources);
        for (const key of ['textures', 'buffers', 'framebuffers', 'programs', 'bytes']) {
          expect(resources[key] === baseline[key], `${key}: ${baseline[key]} after one run, ${resources[key]} after 20 more`);
        }
        const total = await page.evaluate(() => window.__bvvContexts.length);
        return `live contexts 1 throughout; ${total - created} created and released; ${resources.textures} textures, ${resources.buffers} buffers, ${(resources.bytes / 1e6).toFixed(1)} MB as after the first run`;
      });
    }
    if (consoleErrors.length) log(`  page errors: ${consoleErrors.slice(0, 5).join(' | ')}`);
  } finally {
    await browser.close();
  }
  return checks.results;
}

export function newToken() {
  return randomBytes(16).toString('hex');
}
