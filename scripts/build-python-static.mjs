// The Python package's attribute table: python/src/brain_volume_viewer/static/attributes.json, reduced
// from custom-elements.json (attribute, property, type, nullable, default), so that every attribute of
// the element becomes a synced trait of the widget without editing Python. scripts/build.mjs calls it
// after the CEM analyzer; rollup writes the widget's bundle (widget.js) next to it.
//
// The manifest leaves some types and defaults as written in the source: a type alias (`RendererRequest`)
// or a constant (`DEFAULT_OPACITY`). Types then come from the default's literal; constants are read
// from the element's Node build (dist/brain-volume-viewer.node.js), which exports them.
import { mkdirSync, readFileSync, writeFileSync } from 'node:fs';
import { dirname, join } from 'node:path';
import { fileURLToPath, pathToFileURL } from 'node:url';

const root = join(dirname(fileURLToPath(import.meta.url)), '..');
export const STATIC_DIR = join(root, 'python', 'src', 'brain_volume_viewer', 'static');
const TAG = 'brain-volume-viewer';
const PRIMITIVES = new Set(['number', 'boolean', 'string']);

/** A default as written in the source -> its value; identifiers are looked up in `constants`. */
function parseDefault(text, constants, where) {
  if (text === undefined) return { value: undefined };
  const t = text.trim();
  const quoted = /^(['"`])([\s\S]*)\1$/.exec(t);
  if (quoted) return { value: quoted[2].replace(/\\(['"`\\])/g, '$1'), literal: 'string' };
  if (/^-?(\d+\.?\d*|\.\d+)(e[+-]?\d+)?$/i.test(t)) return { value: Number(t), literal: 'number' };
  if (t === 'true' || t === 'false') return { value: t === 'true', literal: 'boolean' };
  if (t === 'null') return { value: null, literal: 'null' };
  if (/^[A-Za-z_$][\w$]*$/.test(t) && t in constants) return { value: constants[t], literal: typeof constants[t] };
  throw new Error(`build-python-static: cannot resolve the default ${JSON.stringify(text)} of ${where}`);
}

/** number | boolean | string, and whether null is allowed, from the manifest's type text and the default. */
function attributeType(typeText, parsed, where) {
  const parts = (typeText ?? '').split('|').map((s) => s.trim()).filter(Boolean);
  const nullable = parts.includes('null') || parsed.literal === 'null';
  const named = parts.filter((p) => p !== 'null' && p !== 'undefined');
  if (named.length === 1 && PRIMITIVES.has(named[0])) return { type: named[0], nullable };
  if (named.length > 0 && named.every((p) => /^(['"`]).*\1$/.test(p))) return { type: 'string', nullable };
  if (parsed.literal && PRIMITIVES.has(parsed.literal)) return { type: parsed.literal, nullable };
  if (parsed.literal === 'null' && named.length === 0) return { type: 'string', nullable: true };
  throw new Error(`build-python-static: cannot tell the type of ${where} (type ${JSON.stringify(typeText)}, default ${JSON.stringify(parsed.value)})`);
}

/** The reduced table from a manifest object and the element module's exports. */
export function reduceManifest(manifest, constants, version) {
  const declaration = manifest.modules
    ?.flatMap((m) => m.declarations ?? [])
    .find((d) => d.kind === 'class' && d.customElement && d.tagName === TAG);
  if (!declaration) throw new Error(`build-python-static: custom-elements.json declares no <${TAG}>`);
  const attributes = (declaration.attributes ?? []).map((a) => {
    const where = `attribute ${a.name}`;
    const parsed = parseDefault(a.default, constants, where);
    const { type, nullable } = attributeType(a.type?.text, parsed, where);
    const fallback = { number: 0, boolean: false, string: '' }[type];
    return { attribute: a.name, property: a.fieldName ?? a.name, type, nullable, default: parsed.value === undefined ? fallback : parsed.value };
  });
  return { tag: TAG, version, attributes };
}

export async function buildPythonStatic() {
  const manifest = JSON.parse(readFileSync(join(root, 'custom-elements.json'), 'utf8'));
  const constants = await import(pathToFileURL(join(root, 'dist', 'brain-volume-viewer.node.js')).href);
  const { version } = JSON.parse(readFileSync(join(root, 'package.json'), 'utf8'));
  const table = reduceManifest(manifest, constants, version);
  mkdirSync(STATIC_DIR, { recursive: true });
  writeFileSync(join(STATIC_DIR, 'attributes.json'), `${JSON.stringify(table, null, 2)}\n`);
  return table;
}

if (import.meta.url === pathToFileURL(process.argv[1] ?? '').href) {
  const table = await buildPythonStatic();
  console.log(`python: ${table.attributes.length} attributes -> ${join(STATIC_DIR, 'attributes.json')}`);
}
