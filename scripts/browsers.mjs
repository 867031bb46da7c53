// Where each engine's browser lives on this machine, with environment overrides, and the
// flags that give Chromium WebGL on a machine without a GPU (SwiftShader).
import { existsSync } from 'node:fs';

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

const SYSTEM_CHROMIUM = ['/usr/bin/chromium', '/usr/bin/chromium-browser'];

/** Chromium executable: $CHROMIUM_PATH, else a system Chromium, else undefined (Playwright's own browser). */
export function chromiumPath() {
  if (process.env.CHROMIUM_PATH) return process.env.CHROMIUM_PATH;
  return SYSTEM_CHROMIUM.find((p) => existsSync(p));
}

/** Launch options for playwright-core's chromium.launch(). */
export function chromiumLaunchOptions(extra = {}) {
  const executablePath = chromiumPath();
  return { headless: true, args: CHROMIUM_FLAGS, ...(executablePath ? { executablePath } : {}), ...extra };
}
