// Saves a PNG of a page's <brain-volume-viewer> once it reports renderComplete.
// Usage: node scripts/screenshot.mjs <url> <out.png> [attr=value ...] [--size=WxH]
import { chromium } from 'playwright-core';
import { chromiumLaunchOptions } from './browsers.mjs';

const [url, out, ...rest] = process.argv.slice(2);
const sizeArg = rest.find((a) => a.startsWith('--size='));
const [width, height] = sizeArg ? sizeArg.slice(7).split('x').map(Number) : [1000, 800];
const attributes = rest.filter((a) => !a.startsWith('--')).map((a) => a.split('='));

const browser = await chromium.launch(chromiumLaunchOptions());
const page = await browser.newPage({ viewport: { width, height }, deviceScaleFactor: 1 });
page.on('console', (m) => console.log('[page]', m.text()));
page.on('pageerror', (e) => console.log('[pageerror]', e.message));
await page.goto(url);
const ms = await page.evaluate(async (attrs) => {
  await customElements.whenDefined('brain-volume-viewer');
  const viewer = document.querySelector('brain-volume-viewer');
  for (const [k, v] of attrs) {
    if (v === undefined) viewer.toggleAttribute(k, true);
    else viewer.setAttribute(k, v);
  }
  const start = performance.now();
  await viewer.renderComplete;
  return performance.now() - start;
}, attributes);
await page.locator(rest.includes('--page') ? 'body' : 'brain-volume-viewer').screenshot({ path: out });
console.log(`saved ${out} (${ms.toFixed(0)} ms to renderComplete)`);
await browser.close();
