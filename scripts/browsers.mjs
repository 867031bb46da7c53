// Where each engine's browser lives on this machine, with environment overrides, and the
// flags that give Chromium WebGL on a machine without a GPU (SwiftShader).
//
// Three engines run the render suite (docs/testing-engines.md):
//   chromium  system Chromium through Playwright, headless            (CHROMIUM_PATH)
//   firefox   system Firefox ESR through Puppeteer (WebDriver BiDi),  (FIREFOX_PATH)
//             headful under Xvfb: headless Firefox gets no WebGL without a GPU
//   webkit    WebKitGTK's MiniBrowser through WebKitWebDriver,        (WEBKIT_DRIVER_PATH,
//             under Xvfb                                               WEBKIT_BROWSER_PATH)
// When a system browser is absent, Playwright's own build of that engine is used if it is
// installed (`npx playwright-core install chromium firefox webkit`).
import { accessSync, constants, existsSync } from 'node:fs';
import { createRequire } from 'node:module';
import { delimiter, join } from 'node:path';

export const CHROMIUM_FLAGS = [
  '--no-sandbox',
  '--disable-quic',
  '--no-first-run',
  '--disable-background-networking',
  '--disable-component-update',
  '--disable-sync',
  '--enable-unsafe-swiftshader',
  '--ignore-gpu-blocklist',
];

/** Debian/Ubuntu multiarch folder of this machine (WebKitGTK keeps MiniBrowser under it). */
const MULTIARCH = { x64: 'x86_64-linux-gnu', arm64: 'aarch64-linux-gnu', arm: 'arm-linux-gnueabihf', ppc64: 'powerpc64le-linux-gnu', s390x: 's390x-linux-gnu' }[process.arch];

const SYSTEM_CHROMIUM = ['/usr/bin/chromium', '/usr/bin/chromium-browser'];
const SYSTEM_FIREFOX = ['/usr/bin/firefox-esr', '/usr/bin/firefox'];
const SYSTEM_MINIBROWSER = [
  ...(MULTIARCH ? [`/usr/lib/${MULTIARCH}/webkit2gtk-4.1/MiniBrowser`, `/usr/lib/${MULTIARCH}/webkit2gtk-4.0/MiniBrowser`] : []),
  '/usr/libexec/webkit2gtk-4.1/MiniBrowser', // Fedora, Arch
  '/usr/libexec/webkit2gtk-4.0/MiniBrowser',
];

/** What installs each engine's system packages (Debian/Ubuntu), for the "skipped" message. */
export const INSTALL_HINTS = {
  chromium: 'sudo apt-get install chromium',
  firefox: 'sudo apt-get install firefox-esr xvfb xauth',
  webkit: 'sudo apt-get install webkit2gtk-driver xvfb xauth',
  playwright: 'npx playwright-core install chromium firefox webkit',
};

function isExecutable(path) {
  try {
    accessSync(path, constants.X_OK);
    return true;
  } catch {
    return false;
  }
}

/** An executable by absolute path, or looked up in $PATH. */
export function which(name) {
  if (!name) return undefined;
  if (name.includes('/')) return isExecutable(name) ? name : undefined;
  for (const dir of (process.env.PATH ?? '').split(delimiter)) {
    if (dir && isExecutable(join(dir, name))) return join(dir, name);
  }
  return undefined;
}

/** $VARIABLE when set (even if it does not exist: then the engine is reported missing), else the first candidate present. */
function fromEnvOr(variable, candidates) {
  if (process.env[variable]) return process.env[variable];
  return candidates.find((p) => isExecutable(p));
}

/** Chromium executable: $CHROMIUM_PATH, else a system Chromium, else undefined (Playwright's own browser). */
export function chromiumPath() {
  return fromEnvOr('CHROMIUM_PATH', SYSTEM_CHROMIUM);
}

/** Firefox executable: $FIREFOX_PATH, else Firefox ESR or Firefox in /usr/bin. */
export function firefoxPath() {
  return fromEnvOr('FIREFOX_PATH', SYSTEM_FIREFOX);
}

/** WebKitGTK's WebDriver: $WEBKIT_DRIVER_PATH, else WebKitWebDriver in $PATH. */
export function webkitDriverPath() {
  return process.env.WEBKIT_DRIVER_PATH || which('WebKitWebDriver');
}

/** The WebKitGTK browser the driver automates: $WEBKIT_BROWSER_PATH, else WebKitGTK's MiniBrowser. */
export function webkitBrowserPath() {
  return fromEnvOr('WEBKIT_BROWSER_PATH', SYSTEM_MINIBROWSER);
}

/** Xvfb and xauth: $XVFB_PATH / $XAUTH_PATH, else in $PATH. */
export function xvfbPath() {
  return process.env.XVFB_PATH || which('Xvfb');
}
export function xauthPath() {
  return process.env.XAUTH_PATH || which('xauth');
}

/** Launch options for playwright-core's chromium.launch(). */
export function chromiumLaunchOptions(extra = {}) {
  const executablePath = chromiumPath();
  return { headless: true, args: CHROMIUM_FLAGS, ...(executablePath ? { executablePath } : {}), ...extra };
}

/** Playwright's own build of an engine ('chromium' | 'firefox' | 'webkit') when it is installed, else undefined. */
export function playwrightBrowserPath(product) {
  try {
    const playwright = createRequire(import.meta.url)('playwright-core');
    const path = playwright[product].executablePath();
    return path && existsSync(path) ? path : undefined;
  } catch {
    return undefined;
  }
}

/** The engines, in the order they run and are reported. */
export const ENGINES = [
  { id: 'chromium', label: 'Chromium' },
  { id: 'firefox', label: 'Firefox' },
  { id: 'webkit', label: 'WebKit' },
];
export const ENGINE_IDS = ENGINES.map((e) => e.id);

/** Engine ids named by a comma list (case-insensitive; "all" = every engine); throws on an unknown name. */
export function parseEngines(list) {
  const ids = String(list)
    .split(',')
    .map((s) => s.trim().toLowerCase())
    .filter(Boolean)
    .flatMap((s) => (s === 'all' ? ENGINE_IDS : s === 'none' ? [] : [s]));
  const unknown = ids.filter((id) => !ENGINE_IDS.includes(id));
  if (unknown.length) throw new Error(`ENGINES: unknown engine ${unknown.join(', ')} (known: ${ENGINE_IDS.join(', ')})`);
  return ENGINE_IDS.filter((id) => ids.includes(id));
}

/**
 * How an engine would run here. Returns { id, label, via, ... } where via is
 *   'system'     the system browser (paths below),
 *   'playwright' Playwright's own build of the engine (no system browser, but `playwright install` was run),
 *   'missing'    neither: `missing` says what is absent and `install` the command that installs it.
 * needsDisplay: the browser must run headful on an X display (Xvfb is started for it).
 * Set BVV_NO_PLAYWRIGHT_FALLBACK=1 to ignore Playwright's builds.
 */
export function resolveEngine(id) {
  const label = ENGINES.find((e) => e.id === id)?.label ?? id;
  const fallback = process.env.BVV_NO_PLAYWRIGHT_FALLBACK === '1' ? undefined : playwrightBrowserPath(id);
  // A path set explicitly (CHROMIUM_PATH, FIREFOX_PATH, WEBKIT_*_PATH) that does not work is reported,
  // not silently replaced by Playwright's build.
  const explicit = { chromium: ['CHROMIUM_PATH'], firefox: ['FIREFOX_PATH'], webkit: ['WEBKIT_DRIVER_PATH', 'WEBKIT_BROWSER_PATH'] }[id].some(
    (variable) => process.env[variable],
  );
  const viaPlaywright = (why) =>
    fallback && !explicit
      ? { id, label, via: 'playwright', executablePath: fallback, needsDisplay: false, note: `${why}; using Playwright's ${id}` }
      : { id, label, via: 'missing', missing: why, install: INSTALL_HINTS[id] };
  if (id === 'chromium') {
    const path = chromiumPath();
    if (path && isExecutable(path)) return { id, label, via: 'system', executablePath: path, needsDisplay: false };
    return viaPlaywright(path ? `CHROMIUM_PATH=${path} is not an executable` : 'no system Chromium (/usr/bin/chromium)');
  }
  if (id === 'firefox') {
    const path = firefoxPath();
    const display = displayAvailable();
    if (path && isExecutable(path) && display) return { id, label, via: 'system', executablePath: path, needsDisplay: true };
    const why = !path
      ? 'no system Firefox (/usr/bin/firefox-esr)'
      : !isExecutable(path)
        ? `FIREFOX_PATH=${path} is not an executable`
        : 'no X display for a headful Firefox (Xvfb not found, DISPLAY not set)';
    return viaPlaywright(why);
  }
  if (id === 'webkit') {
    const driver = webkitDriverPath();
    const browser = webkitBrowserPath();
    const display = displayAvailable();
    if (driver && isExecutable(driver) && browser && isExecutable(browser) && display) {
      return { id, label, via: 'system', driverPath: driver, executablePath: browser, needsDisplay: true };
    }
    const why = !driver
      ? 'no WebKitWebDriver (package webkit2gtk-driver)'
      : !isExecutable(driver)
        ? `WEBKIT_DRIVER_PATH=${driver} is not an executable`
        : !browser
          ? 'no WebKitGTK MiniBrowser (package libwebkit2gtk-4.1-0)'
          : !isExecutable(browser)
            ? `WEBKIT_BROWSER_PATH=${browser} is not an executable`
            : 'no X display for WebKitGTK (Xvfb not found, DISPLAY not set)';
    return viaPlaywright(why);
  }
  throw new Error(`unknown engine ${id}`);
}

/** A display can be had: Xvfb can be started, or $DISPLAY is set (used when there is no Xvfb, or with BVV_USE_DISPLAY=1). */
export function displayAvailable() {
  return Boolean(xvfbPath() || process.env.DISPLAY);
}
