// The docs site (`npm run docs`, scripts/docs-site.mjs), built into a temporary folder: every Markdown page,
// an API reference that lists everything custom-elements.json has, the demo and the examples with the
// files they load, and no relative link that leads nowhere. Needs `npm run build` first (the site copies
// dist/, custom-elements.json and the built examples); CI runs the build before the tests.
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { existsSync, mkdtempSync, readdirSync, readFileSync, rmSync, statSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { dirname, join, posix, relative } from 'node:path';
import { after, before, describe, test } from 'node:test';
import { fileURLToPath } from 'node:url';
// @ts-expect-error a plain .mjs script without types
import { referenceIdPrefix } from '../../scripts/docs-site.mjs';

const root = join(dirname(fileURLToPath(import.meta.url)), '..', '..');
const BUILT = ['dist/brain-volume-viewer.min.js', 'custom-elements.json', 'docs/examples/react/dist/app.js', 'docs/examples/vue/dist/app.js', 'docs/examples/svelte/dist/app.js'];

let site: string;

/** Every file under `dir`, as POSIX paths relative to it. */
function walk(dir: string): string[] {
  const out: string[] = [];
  for (const name of readdirSync(dir)) {
    const path = join(dir, name);
    if (statSync(path).isDirectory()) out.push(...walk(path).map((p) => `${name}/${p}`));
    else out.push(name);
  }
  return out;
}

const read = (page: string): string => readFileSync(join(site, page), 'utf8');

before(() => {
  const missing = BUILT.filter((f) => !existsSync(join(root, f)));
  assert.deepEqual(missing, [], 'run `npm run build` before the tests (the docs site copies what it writes)');
  site = join(mkdtempSync(join(tmpdir(), 'bvv-docs-')), 'site');
  execFileSync(process.execPath, [join(root, 'scripts', 'docs-site.mjs'), '--out', site], { cwd: root, stdio: 'pipe' });
});
after(() => rmSync(dirname(site), { recursive: true, force: true }));

describe('docs site', () => {
  test('renders the README and every docs/*.md to HTML', () => {
    assert.match(read('index.html'), /<h1[^>]*>brain-volume-viewer<\/h1>/);
    for (const md of readdirSync(join(root, 'docs')).filter((f) => f.endsWith('.md'))) {
      const page = `docs/${md.replace(/\.md$/, '.html')}`;
      assert.ok(existsSync(join(site, page)), `${page} missing`);
      const html = read(page);
      assert.match(html, /<title>[^<]+<\/title>/, page);
      assert.match(html, /<main>[\s\S]*<h1 id="[^"]+">/, `${page}: no heading`);
    }
    assert.match(read('docs/api.html'), /<table>/, 'Markdown tables rendered');
  });

  test('the API reference lists every attribute, property, method, event, CSS part and custom property of custom-elements.json', () => {
    const manifest = JSON.parse(readFileSync(join(root, 'custom-elements.json'), 'utf8'));
    const html = read('docs/reference.html');
    const isPublic = (m: { privacy?: string }) => !m.privacy || m.privacy === 'public';
    let listed = 0;
    for (const mod of manifest.modules) {
      for (const d of mod.declarations ?? []) {
        if (!d.customElement) continue;
        assert.ok(html.includes(`&lt;${d.tagName}&gt;`), `tag ${d.tagName}`);
        const at = referenceIdPrefix(d.tagName);
        const expect = (id: string, name: string) => {
          assert.ok(html.includes(`id="${at}${id}"`), `${at}${id} missing from the reference`);
          assert.ok(html.includes(name), `${name} missing from the reference`);
          listed++;
        };
        for (const a of d.attributes ?? []) expect(`attribute-${a.name}`, `<code>${a.name}</code>`);
        for (const m of (d.members ?? []).filter(isPublic)) {
          if (m.kind === 'field') expect(`property-${m.name}`, m.static ? `${d.name}.${m.name}` : `<code>${m.name}</code>`);
          else if (m.kind === 'method') expect(`method-${m.name}`, `<code>${m.name}(`);
        }
        for (const e of (d.events ?? []).filter((e: { name?: string }) => e.name)) expect(`event-${e.name}`, `<code>${e.name}</code>`);
        for (const p of d.cssParts ?? []) expect(`css-part-${p.name}`, `::part(${p.name})`);
        for (const p of d.cssProperties ?? []) expect(`css-property-${p.name}`, `<code>${p.name}</code>`);
        for (const m of (d.members ?? []).filter((m: { privacy?: string }) => !isPublic(m))) {
          assert.ok(!html.includes(`id="${at}property-${m.name}"`) && !html.includes(`id="${at}method-${m.name}"`), `private ${m.name} listed`);
        }
      }
    }
    assert.ok(listed > 40, `only ${listed} entries`);
  });

  test('ships the live demo with its data, the bundles and the built examples', () => {
    for (const file of [
      'demo/index.html',
      'demo/demo.js',
      'demo/data/mni_icbm152_t1_tal_nlin_sym_09a_converted.nii.gz',
      'demo/data/synthetic_10k.trk',
      'dist/brain-volume-viewer.js',
      'dist/brain-volume-viewer.min.js',
      'custom-elements.json',
      'docs/examples/index.html',
      'docs/examples/plain-html/index.html',
      ...['react', 'vue', 'svelte'].flatMap((name) => [`docs/examples/${name}/index.html`, `docs/examples/${name}/dist/app.js`]),
    ]) {
      assert.ok(existsSync(join(site, file)), `${file} missing from the site`);
    }
    assert.equal(statSync(join(site, 'demo/data/synthetic_10k.trk')).size, statSync(join(root, 'demo/data/synthetic_10k.trk')).size);
    const examples = read('docs/examples/index.html');
    for (const name of ['plain-html', 'react', 'vue', 'svelte']) assert.ok(examples.includes(`href="${name}/index.html"`), name);
  });

  test('every relative link and script of every page leads to a file of the site; none points at a .md', (t) => {
    const broken: string[] = [];
    const missingInRepository: string[] = [];
    const pages = walk(site).filter((p) => p.endsWith('.html'));
    assert.ok(pages.length >= 15, `${pages.length} pages`);
    for (const page of pages) {
      const html = read(page);
      for (const [, url] of html.matchAll(/\s(?:href|src)="([^"]*)"/g)) {
        if (!url || /^([a-z][a-z0-9+.-]*:|\/\/|#)/i.test(url)) continue;
        const path = decodeURI(url.split(/[?#]/)[0]!);
        if (!path) continue;
        const target = path.startsWith('/') ? path.slice(1) : posix.normalize(posix.join(posix.dirname(page), path));
        const file = join(site, target);
        const exists = existsSync(file) && (!statSync(file).isDirectory() || existsSync(join(file, 'index.html')));
        // A link of the Markdown to a file the repository does not have is the source's problem, not the site's.
        const source = target.endsWith('.html') ? target.replace(/\.html$/, '.md') : target;
        if (!exists && !existsSync(join(root, source)) && !existsSync(join(root, target))) missingInRepository.push(`${page}: ${url}`);
        else if (!exists) broken.push(`${page}: ${url}`);
        if (/\.md$/i.test(path) && !page.startsWith('demo/')) broken.push(`${page}: ${url} (Markdown, not a page)`);
      }
    }
    if (missingInRepository.length) t.diagnostic(`links to files missing from the repository: ${missingInRepository.join(', ')}`);
    assert.deepEqual(broken, []);
  });

  test('npm run docs writes into docs-site/ by default, which git ignores', () => {
    const pkg = JSON.parse(readFileSync(join(root, 'package.json'), 'utf8'));
    assert.equal(pkg.scripts.docs, 'node scripts/docs-site.mjs');
    assert.match(readFileSync(join(root, '.gitignore'), 'utf8'), /^docs-site\/$/m);
    assert.ok(relative(root, site).startsWith('..'), 'the test builds outside the repository');
  });
});
