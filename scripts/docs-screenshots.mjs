// npm run screenshots: regenerates the pictures in docs/images/ from the real element on the demo page.
import { chromium } from 'playwright-core';
import { mkdirSync } from 'node:fs';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { startDevServer } from '@web/dev-server';
import { chromiumLaunchOptions } from './browsers.mjs';
import { sharedDataMiddleware } from './shared-data-middleware.mjs';

const root = join(dirname(fileURLToPath(import.meta.url)), '..');
const out = join(root, 'docs', 'images');
mkdirSync(out, { recursive: true });

/**
 * Each picture: a file name, the demo page, what to set on the viewer, layer children to add to it
 * (`<bvv-tracts>` attributes, or `tag` names another child; /shared-data/ is ../shared/data), and whether to capture the whole page.
 */
const SHOTS = [
  { file: 'demo-page.png', attributes: { opacity: '4' }, fullPage: true },
  { file: 'demo-translucent.png', attributes: { opacity: '3' } },
  { file: 'demo-opaque.png', attributes: { opacity: '40' } },
  { file: 'demo-oblique.png', attributes: { opacity: '8', azimuth: '-50', elevation: '25' } },
  { file: 'webgl1-mosaic-4096.png', attributes: { renderer: 'webgl1', 'max-mosaic-size': '4096', opacity: '40' } },
  { file: 'webgl1-mosaic-1024.png', attributes: { renderer: 'webgl1', 'max-mosaic-size': '1024', opacity: '40' } },
  {
    file: 'surfaces-network.png',
    attributes: {
      surfaces: './data/lh.pial ./data/rh.pial',
      overlays: './data/lh.curv ./data/rh.curv',
      'surface-opacity': '0.45',
      network: './data/synthetic_10k_dosenbach68.json',
      'network-min-weight': '3',
      opacity: '1.5',
      azimuth: '-60',
      elevation: '20',
    },
  },
  {
    file: 'surfaces-opaque.png',
    attributes: { surfaces: './data/lh.pial ./data/rh.pial', overlays: './data/lh.curv ./data/rh.curv', 'hide-tracts': '', azimuth: '-90' },
  },
  { file: 'controls.png', attributes: { controls: '', opacity: '3' } },
  { file: 'error-message.png', attributes: { tracts: './data/not-there.trk' } },
  {
    // The markup of docs/api.md, "Tract layers".
    file: 'tract-layers.png',
    attributes: { tracts: '', opacity: '2', azimuth: '60', elevation: '10' },
    children: [
      { src: '/shared-data/tracts/synthetic_10k.trx', groups: 'long', fraction: '0.06', color: '#e41a1c', label: 'Long' },
      { src: '/shared-data/tracts/synthetic_10k.trk', fraction: '0.03', color: 'local', opacity: '0.5', shape: 'tubes', radius: '0.6' },
      { src: '/shared-data/tracts/synthetic_10k.trx', groups: 'short', fraction: '0.1', color: 'dps:length_mm', colormap: 'viridis', range: '40 90' },
    ],
  },
  {
    // docs/api.md, "Slices, slab, clip planes and picking": an axial slice with the crosshair, the tracts
    // within 6 mm of it, the front of the volume cut away (the demo's checkbox), and the readout of a
    // click on the slice.
    file: 'slices.png',
    attributes: {
      'show-slices': 'axial',
      slices: '0 -18 6',
      'pick-moves-slices': 'false',
      crosshair: '',
      'tract-slab': '6',
      'clip-planes': '0 1 0 -18',
      opacity: '6',
      azimuth: '35',
      elevation: '30',
    },
    click: [0.62, 0.7],
    fullPage: true,
  },
  {
    // docs/api.md, "Overlay volumes": the z-map fixture (hot above 2, cool below -2) and the label
    // fixture's hippocampi and thalami, on the axial slice at z = 0 and in the volume.
    file: 'overlays.png',
    attributes: { tracts: '', 'show-slices': 'axial', slices: '0 0 0', opacity: '2', azimuth: '30', elevation: '40', zoom: '1.6' },
    children: [
      { tag: 'bvv-volume', src: '/test/fixtures/colour/zstat_float32.nii.gz', colormap: 'hot', 'negative-colormap': 'cool', threshold: '2', range: '2 8' },
      { tag: 'bvv-volume', src: '/test/fixtures/colour/labels_int16.nii.gz', lut: '/test/fixtures/colour/labels_lut.txt', labels: '10 17 49 53', opacity: '0.8' },
    ],
  },
  {
    // docs/api.md, "Regions": the demo's 10k tracts dissected by an include sphere and an exclude box
    // (the unselected dimmed), the regions drawn translucent, the controls panel's region list.
    file: 'regions.png',
    attributes: { opacity: '2', unselected: 'dim', controls: '', azimuth: '-60', elevation: '15', zoom: '1.3' },
    scrollControls: true,
    children: [
      { tag: 'bvv-roi', shape: 'sphere', center: '-30 -20 20', radius: '8', mode: 'include', label: 'left' },
      { tag: 'bvv-roi', shape: 'box', center: '0 -20 10', size: '4 60 40', mode: 'exclude', label: 'midline' },
    ],
  },
  { file: 'paper-scene.png', page: 'paper.html', attributes: {} },
  { file: 'paper-scene-labels.png', page: 'paper.html', attributes: { 'network-labels': '', 'hide-tracts': '', opacity: '1.5' } },
];

const server = await startDevServer({
  config: { rootDir: root, port: 0, hostname: '127.0.0.1', middleware: [sharedDataMiddleware(root)] },
  readCliArgs: false,
  readFileConfig: false,
  logStartMessage: false,
});
const base = `http://127.0.0.1:${server.server.address().port}`;
const browser = await chromium.launch(chromiumLaunchOptions());
try {
  // BVV_SHOTS="a.png b.png" regenerates only those.
  const only = (process.env.BVV_SHOTS ?? '').split(/\s+/).filter(Boolean);
  for (const shot of SHOTS.filter((s) => only.length === 0 || only.includes(s.file))) {
    const page = await browser.newPage({ viewport: { width: 1100, height: 760 }, deviceScaleFactor: 1 });
    await page.goto(`${base}/demo/${shot.page ?? ''}`);
    await page.evaluate(async ({ attributes, children }) => {
      await customElements.whenDefined('brain-volume-viewer');
      const viewer = document.querySelector('brain-volume-viewer');
      for (const { tag = 'bvv-tracts', ...child } of children) {
        const layer = document.createElement(tag);
        for (const [name, value] of Object.entries(child)) layer.setAttribute(name, value);
        viewer.append(layer);
      }
      for (const [name, value] of Object.entries(attributes)) {
        viewer.setAttribute(name, value);
        const input = document.querySelector(`[data-attr="${name}"]`);
        if (input) {
          input.value = value;
          input.dispatchEvent(new Event('input'));
        }
      }
      // The demo's checkboxes show what the attributes set.
      for (const box of document.querySelectorAll('#controls input[type="checkbox"]')) {
        const { flag, slice, clip } = box.dataset;
        if (flag && flag in attributes) box.checked = true;
        if (slice && (attributes['show-slices'] ?? '').split(' ').includes(slice)) box.checked = true;
        if (clip && attributes['clip-planes'] === clip) box.checked = true;
      }
      await viewer.renderComplete;
      return { renderer: viewer.activeRenderer, layout: viewer.mosaicLayout };
    }, { attributes: shot.attributes, children: shot.children ?? [] }).then((info) => info.layout && console.log(`  ${info.renderer}: mosaic ${JSON.stringify(info.layout)}`));
    if (shot.click) {
      // A real click (not a drag) on the viewer: the demo's readout shows what `pick` reported.
      const box = await page.locator('brain-volume-viewer').boundingBox();
      const picked = page.evaluate(
        () =>
          new Promise((resolve, reject) => {
            document.querySelector('brain-volume-viewer').addEventListener('pick', (e) => resolve(e.detail.layer), { once: true });
            setTimeout(() => reject(new Error('no pick event within 60 s of the click')), 60_000);
          }),
      );
      await page.mouse.click(box.x + box.width * shot.click[0], box.y + box.height * shot.click[1]);
      console.log(`  picked: ${await picked}`);
      await page.evaluate(() => document.querySelector('brain-volume-viewer').renderComplete);
    }
    if (shot.scrollControls) {
      // The controls panel scrolled to its end (its last fieldsets: the region list).
      await page.evaluate(() => {
        const panel = document.querySelector('brain-volume-viewer').shadowRoot.querySelector('.controls');
        panel.scrollTop = panel.scrollHeight;
      });
    }
    const target = shot.fullPage ? page : page.locator('brain-volume-viewer');
    await target.screenshot({ path: join(out, shot.file) });
    console.log(`docs/images/${shot.file}`);
    await page.close();
  }
} finally {
  await browser.close();
  await server.stop();
}
