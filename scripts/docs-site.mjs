// npm run docs: a static documentation site in docs-site/ (or --out <dir>), for any static server.
//
//   npm run build && npm run docs      # then serve docs-site/, e.g. npx http-server docs-site
//
// - README.md -> index.html, every docs/*.md -> docs/<name>.html, and every other Markdown file of the
//   repository those pages link to (CHANGELOG.md, demo/data/README.md, ...), rendered with `marked`;
//   links between them are rewritten to the .html pages, and the images and files they link to copied.
// - docs/reference.html: the API reference generated from custom-elements.json (attributes,
//   properties, methods, events, CSS parts, CSS custom properties, slots).
// - The built bundles (dist/), the demo with its data (demo/) and the framework examples
//   (docs/examples/<name>/index.html with their built dist/), at the paths they have in the
//   repository, so that their relative URLs work unchanged; docs/examples/index.html lists them.
//
// It reads what `npm run build` wrote (dist/, custom-elements.json, docs/examples/*/dist/) and stops
// with a message when that is missing. test/unit/docs-site.test.ts runs it into a temporary folder.
import { cpSync, existsSync, mkdirSync, readdirSync, readFileSync, rmSync, statSync, writeFileSync } from 'node:fs';
import { dirname, join, posix, relative, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { Marked } from 'marked';

const root = join(dirname(fileURLToPath(import.meta.url)), '..');
const TITLE = 'brain-volume-viewer';

/** Folders a page may link into but whose Markdown is not rendered (and never copied wholesale). */
const NEVER = /^(node_modules|\.git|dist|docs-site)(\/|$)/;

export const EXAMPLES = [
  { name: 'plain-html', title: 'Plain HTML', text: 'One script tag and the element; a slider sets an attribute.', source: 'index.html' },
  { name: 'react', title: 'React', text: 'React 19 (valid for 18): state bound to an attribute, events and an object property through a ref.', source: 'src/main.tsx' },
  { name: 'vue', title: 'Vue 3', text: 'compilerOptions.isCustomElement, a bound attribute, .prop for an object property, @load / @error.', source: 'src/App.vue' },
  { name: 'svelte', title: 'Svelte 5', text: 'State bound to an attribute, onload / onerror handlers, bind:this for an object property.', source: 'src/App.svelte' },
];

/** What `npm run build` must have written. */
export function missingBuildOutputs(base = root) {
  const needed = ['dist/brain-volume-viewer.js', 'dist/brain-volume-viewer.min.js', 'custom-elements.json', ...EXAMPLES.filter((e) => e.name !== 'plain-html').map((e) => `docs/examples/${e.name}/dist/app.js`)];
  return needed.filter((file) => !existsSync(join(base, file)));
}

const escapeHtml = (text) => String(text).replace(/[&<>"']/g, (c) => ({ '&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;', "'": '&#39;' })[c]);

/** GitHub-style heading ids: lower case, punctuation dropped, spaces to dashes. */
function slugger() {
  const seen = new Map();
  return (text) => {
    const base =
      text
        .toLowerCase()
        .replace(/<[^>]*>/g, '')
        .replace(/[^\p{L}\p{N}\s_-]/gu, '')
        .trim()
        .replace(/\s/g, '-') || 'section';
    const n = seen.get(base) ?? 0;
    seen.set(base, n + 1);
    return n ? `${base}-${n}` : base;
  };
}

/** Site path of the page made from a Markdown file (repository-relative, POSIX). */
const pageFor = (mdPath) => (mdPath === 'README.md' ? 'index.html' : mdPath.replace(/\.md$/i, '.html'));

const isExternal = (href) => /^([a-z][a-z0-9+.-]*:|\/\/|#)/i.test(href);

/** The navigation bar, with links relative to the page at `pagePath`. */
function nav(pagePath) {
  const link = (target, label) => `<a href="${escapeHtml(posix.relative(posix.dirname(pagePath), target) || '.')}"${target === pagePath ? ' aria-current="page"' : ''}>${label}</a>`;
  return [
    link('index.html', 'Home'),
    link('docs/embedding.html', 'Embedding'),
    link('docs/api.html', 'API'),
    link('docs/reference.html', 'Reference'),
    link('docs/architecture.html', 'Architecture'),
    link('docs/formats.html', 'Formats'),
    link('docs/examples/index.html', 'Examples'),
    link('demo/index.html', 'Live demo'),
  ].join('\n      ');
}

const STYLE = `
  :root { color-scheme: light dark; --fg: #1b1f24; --bg: #fff; --muted: #59636e; --line: #d1d9e0; --code: #f6f8fa; --accent: #0969da; }
  @media (prefers-color-scheme: dark) { :root { --fg: #e6edf3; --bg: #0d1117; --muted: #9198a1; --line: #3d444d; --code: #151b23; --accent: #4493f8; } }
  * { box-sizing: border-box; }
  body { margin: 0; font: 16px/1.55 system-ui, -apple-system, "Segoe UI", sans-serif; color: var(--fg); background: var(--bg); }
  header.site { display: flex; flex-wrap: wrap; gap: 0.4em 1.2em; align-items: baseline; padding: 0.8em 1.5em; border-bottom: 1px solid var(--line); }
  header.site strong { margin-right: 1em; }
  header.site a { color: var(--accent); text-decoration: none; }
  header.site a[aria-current] { font-weight: 600; text-decoration: underline; }
  main { max-width: 60rem; margin: 0 auto; padding: 1em 1.5em 4em; }
  a { color: var(--accent); }
  img { max-width: 100%; height: auto; }
  code, pre { font: 0.9em/1.45 ui-monospace, SFMono-Regular, Menlo, Consolas, monospace; background: var(--code); border-radius: 4px; }
  code { padding: 0.1em 0.3em; }
  pre { padding: 0.8em 1em; overflow: auto; }
  pre code { padding: 0; background: none; }
  table { border-collapse: collapse; display: block; overflow: auto; margin: 1em 0; }
  td:last-child { min-width: 18em; }
  td code { overflow-wrap: anywhere; }
  td:first-child code { white-space: nowrap; overflow-wrap: normal; }
  th, td { border: 1px solid var(--line); padding: 0.35em 0.6em; text-align: left; vertical-align: top; }
  th { background: var(--code); }
  .muted { color: var(--muted); }
`;

function layout({ pagePath, title, body }) {
  return `<!doctype html>
<html lang="en">
  <head>
    <meta charset="utf-8" />
    <meta name="viewport" content="width=device-width, initial-scale=1" />
    <title>${escapeHtml(title === TITLE ? TITLE : `${title} · ${TITLE}`)}</title>
    <style>${STYLE}</style>
  </head>
  <body>
    <header class="site">
      <strong>${TITLE}</strong>
      ${nav(pagePath)}
    </header>
    <main>
${body}
    </main>
  </body>
</html>
`;
}

/** Markdown renderer for one page: heading ids, links to Markdown rewritten to pages, assets collected. */
function renderMarkdown(markdown, mdPath, { onMarkdownLink, onAsset }) {
  const slug = slugger();
  const marked = new Marked({ gfm: true });
  marked.use({
    walkTokens(token) {
      if ((token.type !== 'link' && token.type !== 'image') || !token.href || isExternal(token.href)) return;
      const [path, hash] = token.href.split('#');
      const target = posix.normalize(posix.join(posix.dirname(mdPath), decodeURI(path)));
      if (target.startsWith('..')) return;
      if (/\.md$/i.test(path) && token.type === 'link') {
        onMarkdownLink(target);
        token.href = posix.relative(posix.dirname(pageFor(mdPath)), pageFor(target)) + (hash !== undefined ? `#${hash}` : '');
      } else {
        onAsset(target);
      }
    },
    renderer: {
      heading({ tokens, depth, text }) {
        return `<h${depth} id="${slug(text)}">${this.parser.parseInline(tokens)}</h${depth}>\n`;
      },
    },
  });
  const html = marked.parse(markdown);
  const title = /^#\s+(.+)$/m.exec(markdown)?.[1].replace(/[`*_]/g, '') ?? mdPath;
  return { html, title };
}

// --- the API reference from custom-elements.json --------------------------------------------------

const inline = (text) => (text ? new Marked({ gfm: true }).parseInline(String(text)) : '');
const code = (text) => (text === undefined || text === null || text === '' ? '' : `<code>${escapeHtml(text)}</code>`);

function table(id, caption, headers, rows, empty) {
  if (!rows.length) return `<h2 id="${id}">${caption}</h2>\n<p class="muted">${empty}</p>\n`;
  const head = headers.map((h) => `<th scope="col">${h}</th>`).join('');
  const body = rows.map(({ id: rowId, cells }) => `<tr id="${escapeHtml(rowId)}">${cells.map((c) => `<td>${c}</td>`).join('')}</tr>`).join('\n');
  return `<h2 id="${id}">${caption}</h2>\n<table>\n<thead><tr>${head}</tr></thead>\n<tbody>\n${body}\n</tbody>\n</table>\n`;
}

const isPublic = (member) => !member.privacy || member.privacy === 'public';

/** Public API of each custom element in the manifest, deduplicated by name (overloads are listed once). */
export function elementApi(manifest) {
  const elements = [];
  for (const mod of manifest.modules ?? []) {
    for (const d of mod.declarations ?? []) {
      if (!d.customElement) continue;
      const members = (d.members ?? []).filter(isPublic);
      const once = (list) => [...new Map(list.map((m) => [m.name, m])).values()];
      elements.push({
        declaration: d,
        module: mod.path,
        tagName: d.tagName,
        attributes: once(d.attributes ?? []),
        properties: once(members.filter((m) => m.kind === 'field')),
        methods: once(members.filter((m) => m.kind === 'method')),
        events: once((d.events ?? []).filter((e) => e.name)),
        cssParts: once(d.cssParts ?? []),
        cssProperties: once(d.cssProperties ?? []),
        slots: once(d.slots ?? []),
      });
    }
  }
  return elements;
}

/** What the reference's ids of an element start with: nothing for the viewer, `<tag>-` for the others. */
export function referenceIdPrefix(tagName) {
  return !tagName || tagName === 'brain-volume-viewer' ? '' : `${tagName}-`;
}

function referenceBody(manifest) {
  const parts = [
    '<h1 id="api-reference">API reference</h1>',
    `<p>Generated from <a href="../custom-elements.json"><code>custom-elements.json</code></a> (the package's Custom Elements Manifest, written by <code>npm run build</code>). The hand-written <a href="api.html">API page</a> has more detail.</p>`,
  ];
  for (const el of elementApi(manifest)) {
    const d = el.declaration;
    // Ids are unique on the page: the viewer's unprefixed (links to them predate the layer elements), the others' after their tag.
    const at = referenceIdPrefix(el.tagName);
    const methodSignature = (m) => `${m.name}(${(m.parameters ?? []).map((p) => `${p.name}${p.optional ? '?' : ''}${p.type ? `: ${p.type.text}` : ''}`).join(', ')})`;
    parts.push(
      `<h2 id="tag-${escapeHtml(el.tagName ?? d.name)}">${code(`<${el.tagName ?? '?'}>`)} <span class="muted">(class ${escapeHtml(d.name)})</span></h2>`,
      `<p>${inline(d.description)}</p>`,
      table(
        `${at}attributes`,
        'Attributes',
        ['attribute', 'property', 'type', 'default', 'description'],
        el.attributes.map((a) => ({ id: `${at}attribute-${a.name}`, cells: [code(a.name), code(a.fieldName), code(a.type?.text), code(a.default), inline(a.description)] })),
        'No attributes listed.',
      ),
      table(
        `${at}properties`,
        'Properties',
        ['property', 'attribute', 'type', 'default', 'notes', 'description'],
        el.properties.map((p) => ({
          id: `${at}property-${p.name}`,
          cells: [code(p.static ? `${d.name}.${p.name}` : p.name), code(p.attribute), code(p.type?.text), code(p.default), [p.static && 'static', p.readonly && 'read-only'].filter(Boolean).join(', '), inline(p.description)],
        })),
        'No properties listed.',
      ),
      table(
        `${at}methods`,
        'Methods',
        ['method', 'returns', 'description'],
        el.methods.map((m) => ({ id: `${at}method-${m.name}`, cells: [code(methodSignature(m)), code(m.return?.type?.text), inline(m.description)] })),
        'No methods listed.',
      ),
      table(
        `${at}events`,
        'Events',
        ['event', 'type', 'description'],
        el.events.map((e) => ({ id: `${at}event-${e.name}`, cells: [code(e.name), code(e.type?.text ?? 'CustomEvent'), inline(e.description)] })),
        'No events listed.',
      ),
      table(
        `${at}css-parts`,
        'CSS parts',
        ['part', 'description'],
        el.cssParts.map((p) => ({ id: `${at}css-part-${p.name}`, cells: [code(`::part(${p.name})`), inline(p.description)] })),
        'No CSS parts listed.',
      ),
      table(
        `${at}css-custom-properties`,
        'CSS custom properties',
        ['property', 'default', 'description'],
        el.cssProperties.map((p) => ({ id: `${at}css-property-${p.name}`, cells: [code(p.name), code(p.default), inline(p.description)] })),
        'The manifest lists none; see <a href="api.html#styling">Styling</a> in the API page.',
      ),
      table(`${at}slots`, 'Slots', ['slot', 'description'], el.slots.map((s) => ({ id: `${at}slot-${s.name || 'default'}`, cells: [code(s.name || '(default)'), inline(s.description)] })), 'No slots.'),
    );
  }
  return parts.join('\n');
}

// --- examples ---------------------------------------------------------------------------------------

function examplesBody() {
  const parts = [
    '<h1 id="examples">Examples</h1>',
    '<p>Each example shows the MNI152 demo data with its tractography, binds the opacity to a slider and listens to <code>load</code> and <code>error</code>. See <a href="../embedding.html">Embedding</a> for the rules behind them. The framework examples are built by <code>npm run build</code> (<code>scripts/build-examples.mjs</code>).</p>',
  ];
  for (const example of EXAMPLES) {
    const source = readFileSync(join(root, 'docs', 'examples', example.name, example.source), 'utf8');
    parts.push(
      `<h2 id="${example.name}"><a href="${example.name}/index.html">${escapeHtml(example.title)}</a></h2>`,
      `<p>${escapeHtml(example.text)} <a href="${example.name}/index.html">Open it</a>.</p>`,
      `<p class="muted"><code>docs/examples/${example.name}/${example.source}</code></p>`,
      `<pre><code>${escapeHtml(source)}</code></pre>`,
    );
  }
  return parts.join('\n');
}

// --- the build ----------------------------------------------------------------------------------------

function copy(from, to) {
  mkdirSync(dirname(to), { recursive: true });
  cpSync(from, to, { recursive: true });
}

export function buildSite(out) {
  const missing = missingBuildOutputs();
  if (missing.length) throw new Error(`docs-site: ${missing.join(', ')} missing: run \`npm run build\` first`);
  rmSync(out, { recursive: true, force: true });
  mkdirSync(out, { recursive: true });

  // Markdown: README, docs/*.md, then whatever they link to inside the repository.
  const queue = ['README.md', ...readdirSync(join(root, 'docs')).filter((f) => f.endsWith('.md')).sort().map((f) => `docs/${f}`)];
  const done = new Set();
  const assets = new Set();
  const pages = [];
  while (queue.length) {
    const mdPath = queue.shift();
    if (done.has(mdPath)) continue;
    done.add(mdPath);
    const { html, title } = renderMarkdown(readFileSync(join(root, mdPath), 'utf8'), mdPath, {
      onMarkdownLink: (target) => {
        if (!NEVER.test(target) && existsSync(join(root, target)) && !done.has(target)) queue.push(target);
      },
      onAsset: (target) => assets.add(target),
    });
    const pagePath = pageFor(mdPath);
    pages.push(pagePath);
    mkdirSync(dirname(join(out, pagePath)), { recursive: true });
    writeFileSync(join(out, pagePath), layout({ pagePath, title, body: html }));
  }
  for (const asset of assets) {
    const path = asset.replace(/\/$/, '');
    if (!path || NEVER.test(path) || !existsSync(join(root, path)) || statSync(join(root, path)).isDirectory()) continue;
    copy(join(root, path), join(out, path));
  }

  // The generated pages.
  const manifest = JSON.parse(readFileSync(join(root, 'custom-elements.json'), 'utf8'));
  writeFileSync(join(out, 'docs', 'reference.html'), layout({ pagePath: 'docs/reference.html', title: 'API reference', body: referenceBody(manifest) }));
  mkdirSync(join(out, 'docs', 'examples'), { recursive: true });
  writeFileSync(join(out, 'docs', 'examples', 'index.html'), layout({ pagePath: 'docs/examples/index.html', title: 'Examples', body: examplesBody() }));
  pages.push('docs/reference.html', 'docs/examples/index.html');

  // What runs: the bundles, the demo with its data, the built examples, the manifest.
  copy(join(root, 'dist'), join(out, 'dist'));
  copy(join(root, 'demo'), join(out, 'demo'));
  // The demo pages link to docs as Markdown (right in the repository); in the site they are HTML.
  for (const name of readdirSync(join(out, 'demo')).filter((f) => f.endsWith('.html'))) {
    const file = join(out, 'demo', name);
    writeFileSync(file, readFileSync(file, 'utf8').replace(/href="(\.\.\/docs\/[\w-]+)\.md"/g, 'href="$1.html"'));
  }
  copy(join(root, 'custom-elements.json'), join(out, 'custom-elements.json'));
  for (const { name } of EXAMPLES) {
    const dir = join(root, 'docs', 'examples', name);
    copy(join(dir, 'index.html'), join(out, 'docs', 'examples', name, 'index.html'));
    if (existsSync(join(dir, 'dist'))) copy(join(dir, 'dist'), join(out, 'docs', 'examples', name, 'dist'));
  }
  return { out, pages };
}

if (process.argv[1] && resolve(process.argv[1]) === fileURLToPath(import.meta.url)) {
  const at = process.argv.indexOf('--out');
  const out = resolve(at > 0 && process.argv[at + 1] ? process.argv[at + 1] : join(root, 'docs-site'));
  try {
    const { pages } = buildSite(out);
    console.log(`docs-site: ${pages.length} pages, the demo and ${EXAMPLES.length} examples in ${relative(process.cwd(), out) || '.'}/`);
  } catch (error) {
    console.error(error.message);
    process.exit(1);
  }
}

