// Browser tests: the render suite under test/render/, served from source through esbuild, in the
// engines named by $ENGINES (docs/testing-engines.md).
//
// `npm test` (scripts/run-tests.mjs) runs this config once per engine with ENGINES=<that engine>,
// after starting what the engine needs (Xvfb as $DISPLAY, WebKitWebDriver on $WEBKIT_DRIVER_PORT).
// Run directly (`npm run test:render`) it defaults to Chromium; for the others provide a display
// and the driver yourself, e.g.
//   ENGINES=firefox xvfb-run -a npm run test:render
//   WebKitWebDriver --port=4444 & ENGINES=webkit WEBKIT_DRIVER_PORT=4444 xvfb-run -a npm run test:render
import { esbuildPlugin } from '@web/dev-server-esbuild';
import { defaultReporter } from '@web/test-runner';
import { playwrightLauncher } from '@web/test-runner-playwright';
import { dirname } from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromiumLaunchOptions, parseEngines, resolveEngine } from './scripts/browsers.mjs';
import { glslDevServer } from './scripts/glsl-plugin.mjs';
import { GL_PROBE_FILE, glInfoPlugin, noteGlInfo } from './scripts/gl-info.mjs';
import { goldenPlugin } from './scripts/golden-plugin.mjs';
import { saveRenderPlugin } from './scripts/save-render-plugin.mjs';
import { sharedDataMiddleware } from './scripts/shared-data-middleware.mjs';
import { sourceWorkerMiddleware } from './scripts/source-worker-middleware.mjs';
import { heldDownloadMiddleware, rangeRouteMiddleware, secureFixtureMiddleware, slowFixtureMiddleware } from './scripts/test-server-routes.mjs';
import { touchPlugin } from './scripts/touch-plugin.mjs';
import { freePort } from './scripts/test-services.mjs';
import { summaryReporter } from './scripts/summary-reporter.mjs';

const rootDir = dirname(fileURLToPath(import.meta.url));

/** Page size for every engine: 800x600 CSS px at devicePixelRatio 1 (the tests draw 128 px canvases). */
const VIEWPORT = { width: 800, height: 600 };

/**
 * A launcher whose `name` is the engine's label: the default reporter, the summary JSON and the
 * bvv-save-render folder ($TMPDIR/bvv-renders/<name>/) all use session.browser.name, and the
 * WebDriver launcher would otherwise build it from the capabilities (empty here: no browserName).
 */
function named(launcher, label) {
  const initialize = launcher.initialize.bind(launcher);
  launcher.initialize = async (...args) => {
    await initialize(...args);
    launcher.name = label;
  };
  launcher.name = label;
  return launcher;
}

async function chromium(engine) {
  return playwrightLauncher({
    product: 'chromium',
    // Playwright's own Chromium when there is no system one (executablePath left out).
    launchOptions: chromiumLaunchOptions(engine.via === 'playwright' ? { executablePath: undefined } : {}),
    createPage: async ({ context }) => context.newPage({ viewport: VIEWPORT, deviceScaleFactor: 1 }),
  });
}

async function firefox(engine) {
  if (engine.via === 'playwright') {
    return playwrightLauncher({
      product: 'firefox',
      launchOptions: { headless: !process.env.DISPLAY },
      createPage: async ({ context }) => context.newPage({ viewport: VIEWPORT, deviceScaleFactor: 1 }),
    });
  }
  const { puppeteerLauncher } = await import('@web/test-runner-puppeteer');
  return puppeteerLauncher({
    // Headful: headless Firefox gets no WebGL without a GPU. Puppeteer drives it over WebDriver BiDi.
    launchOptions: {
      browser: 'firefox',
      executablePath: engine.executablePath,
      headless: false,
      defaultViewport: { ...VIEWPORT, deviceScaleFactor: 1 },
      protocolTimeout: 120000,
      // The real GL renderer in WEBGL_debug_renderer_info (Firefox reports "llvmpipe, or similar" otherwise).
      extraPrefsFirefox: { 'webgl.sanitize-unmasked-renderer': false },
    },
  });
}

const WEBKIT_LABEL = 'WebKit';

async function webkit(engine) {
  if (engine.via === 'playwright') {
    return playwrightLauncher({
      product: 'webkit',
      launchOptions: { headless: !process.env.DISPLAY },
      createPage: async ({ context }) => context.newPage({ viewport: VIEWPORT, deviceScaleFactor: 1 }),
    });
  }
  const { WebdriverLauncher } = await import('@web/test-runner-webdriver');
  const port = Number(process.env.WEBKIT_DRIVER_PORT || 4444);
  // WebKitWebDriver launches the browser itself from webkitgtk:browserOptions; no browserName
  // (as in the recipe that ran here, /work/shared/BROWSERS.md).
  const launcher = new WebdriverLauncher({
    automationProtocol: 'webdriver',
    hostname: '127.0.0.1',
    port,
    path: '/',
    logLevel: 'error',
    connectionRetryTimeout: 120000,
    capabilities: { 'webkitgtk:browserOptions': { binary: engine.executablePath, args: ['--automation'] } },
  });
  const createDriverManager = launcher.createDriverManager.bind(launcher);
  launcher.createDriverManager = async () => {
    const manager = await createDriverManager();
    const driver = launcher.driver;
    // Size the window so that the page is 800x600 (MiniBrowser has no size option; its toolbar takes some height).
    try {
      await driver.setWindowSize(VIEWPORT.width, VIEWPORT.height);
      const [w, h] = await driver.execute('return [innerWidth, innerHeight]');
      if (w !== VIEWPORT.width || h !== VIEWPORT.height) await driver.setWindowSize(2 * VIEWPORT.width - w, 2 * VIEWPORT.height - h);
    } catch {
      // keep the default size
    }
    // WebKit answers WEBGL_debug_renderer_info with "Apple GPU" on every platform; its webkit://gpu
    // page names the GL implementation underneath (Mesa llvmpipe without a GPU).
    try {
      await driver.navigateTo('webkit://gpu');
      const text = await driver.execute('return document.body.innerText');
      const after = (key) => text.split('\n').map((l) => l.trim()).find((_l, i, lines) => lines[i - 1] === key);
      noteGlInfo(WEBKIT_LABEL, { platformRenderer: after('GL_RENDERER'), platformVersion: after('GL_VERSION') });
    } catch {
      // not every WebKit build has webkit://gpu
    }
    return manager;
  };
  return launcher;
}

const LAUNCHERS = { chromium, firefox, webkit };

const browsers = [];
for (const id of parseEngines(process.env.ENGINES || 'chromium')) {
  const engine = resolveEngine(id);
  if (engine.via === 'missing') throw new Error(`${engine.label}: ${engine.missing}. Install: ${engine.install}`);
  if (engine.needsDisplay && !process.env.DISPLAY) {
    throw new Error(`${engine.label} runs headful and needs an X display: use npm test (it starts Xvfb), or xvfb-run -a npm run test:render`);
  }
  browsers.push(named(await LAUNCHERS[id](engine), engine.label));
}

// The copyable user test of docs/testing.md runs too, against the built bundle (see selfReference).
const testFiles = process.env.BVV_RENDER_FILES
  ? process.env.BVV_RENDER_FILES.split(',')
  : ['test/render/*.test.ts', 'test/render/data/*.test.ts', 'docs/examples/user-test/*.test.js'];

/** `import 'brain-volume-viewer'` in the user test resolves to the built bundle, as in a user's project. */
function selfReference() {
  return {
    name: 'bvv-self-reference',
    resolveImport({ source }) {
      if (source === 'brain-volume-viewer') return '/dist/brain-volume-viewer.js';
      return undefined;
    },
  };
}

/** A phone: 390x844 CSS px at devicePixelRatio 3, touch (Playwright's device emulation, Chromium). */
const PHONE = { viewport: { width: 390, height: 844 }, deviceScaleFactor: 3, isMobile: true, hasTouch: true };
const MOBILE_FILES = 'test/render/mobile/*.test.ts';
const groups = [];
if (browsers.some((b) => b.name === 'Chromium') && !process.env.BVV_RENDER_FILES) {
  const engine = resolveEngine('chromium');
  const phone = playwrightLauncher({
    product: 'chromium',
    launchOptions: chromiumLaunchOptions(engine.via === 'playwright' ? { executablePath: undefined } : {}),
    createBrowserContext: ({ browser }) => browser.newContext(PHONE),
    createPage: async ({ context }) => {
      const page = await context.newPage();
      // NOTE: @web/test-runner-playwright sets every page to 800x600 before a test file; keep the phone's size.
      const setViewportSize = page.setViewportSize.bind(page);
      page.setViewportSize = () => setViewportSize(PHONE.viewport);
      return page;
    },
  });
  groups.push({ name: 'phone', files: MOBILE_FILES, browsers: [named(phone, 'Chromium (phone)')] });
}

export default {
  rootDir,
  // A free port: the default 8000 may be taken by another run on the same machine.
  port: Number(process.env.BVV_TEST_PORT) || (await freePort()),
  // The GL probe first: it has no tests, it only records the engine's WebGL renderer strings.
  files: process.env.BVV_GL_PROBE === '0' ? testFiles : [GL_PROBE_FILE, ...testFiles],
  nodeResolve: true,
  // One engine and one test file at a time: software rendering on a 2-core machine.
  concurrency: 1,
  concurrentBrowsers: 1,
  // Generous for software rendering (frames take hundreds of ms): a browser start, a test file,
  // one test. scripts/run-tests.mjs also stops an engine's whole run after BVV_ENGINE_TIMEOUT_S.
  browserStartTimeout: 60000,
  testsStartTimeout: 60000,
  testsFinishTimeout: Number(process.env.BVV_FILE_TIMEOUT_MS) || 120000,
  testFramework: { config: { timeout: 60000 } },
  groups,
  plugins: [
    selfReference(),
    glslDevServer(rootDir),
    saveRenderPlugin(),
    goldenPlugin(),
    touchPlugin(),
    glInfoPlugin(),
    esbuildPlugin({ ts: true, target: 'es2022', tsconfig: `${rootDir}/tsconfig.json` }),
  ],
  middleware: [
    sourceWorkerMiddleware(rootDir),
    sharedDataMiddleware(rootDir),
    secureFixtureMiddleware(rootDir),
    slowFixtureMiddleware(rootDir),
    heldDownloadMiddleware(rootDir),
    await rangeRouteMiddleware(rootDir),
  ],
  browsers,
  reporters: [defaultReporter(), summaryReporter(process.env.BVV_SUMMARY_FILE)],
};
