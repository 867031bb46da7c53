// npm run build: bundles with rollup, writes .d.ts types with tsc and custom-elements.json with the CEM analyzer,
// the Python package's static files (python/src/brain_volume_viewer/static/), then builds the framework
// examples under docs/examples/ (scripts/build-examples.mjs).
import { execFileSync } from 'node:child_process';
import { readFileSync, rmSync, writeFileSync } from 'node:fs';
import { dirname, join, relative } from 'node:path';
import { fileURLToPath } from 'node:url';
import { STATIC_DIR, buildPythonStatic } from './build-python-static.mjs';

const root = join(dirname(fileURLToPath(import.meta.url)), '..');
const bin = (name) => join(root, 'node_modules', '.bin', name);
const run = (command, args) => execFileSync(command, args, { cwd: root, stdio: 'inherit' });

rmSync(join(root, 'dist'), { recursive: true, force: true });
run(bin('tsc'), ['-p', 'tsconfig.json', '--emitDeclarationOnly']);
run(bin('rollup'), ['-c', 'rollup.config.js', '--silent']);
run(bin('cem'), ['analyze', '--litelement', '--globs', 'src/brain-volume-viewer.ts', 'src/layers/*.ts', '--outdir', '.', '--quiet']);
resolveTagNames(join(root, 'custom-elements.json'));
// The Python widget's attribute table, from the manifest just written (rollup wrote its widget.js).
const python = await buildPythonStatic();
console.log(`python: widget.js and attributes.json (${python.attributes.length} attributes) in ${relative(root, STATIC_DIR)}/`);
// The framework examples (docs/examples/<name>/dist/), bundled against the dist/ just written.
run(process.execPath, [join(root, 'scripts', 'build-examples.mjs')]);

/**
 * `customElements.define(TAG_NAME, BrainVolumeViewer)` names the tag through a constant, which the CEM
 * analyzer (0.11) leaves unresolved: the definition is called "TAG_NAME" and the class gets no (or that)
 * tagName. Replace such names by the string the constant holds (declared in any module: the layer
 * children are defined in src/layers/index.ts with constants of src/layers/bvv-tracts.ts), so that
 * editors, Storybook and the docs site see `brain-volume-viewer` and `bvv-tracts`.
 */
function resolveTagNames(file) {
  const manifest = JSON.parse(readFileSync(file, 'utf8'));
  const modules = manifest.modules ?? [];
  const constants = new Map();
  for (const mod of modules) {
    for (const d of mod.declarations ?? []) {
      const literal = d.kind === 'variable' && /^(['"`])([a-z][\w.-]*-[\w.-]*)\1$/.exec(d.default ?? '');
      if (literal) constants.set(d.name, literal[2]);
    }
  }
  /** The class a definition names: in the module its declaration points at (paths as the analyzer writes them). */
  const classOf = (name, modulePath) => {
    const path = (modulePath ?? '').replace(/^\//, '').replace(/\.js$/, '.ts');
    const home = modules.find((m) => m.path === path);
    return (home?.declarations ?? []).find((d) => d.name === name && d.kind === 'class');
  };
  for (const mod of modules) {
    for (const e of mod.exports ?? []) {
      if (e.kind !== 'custom-element-definition') continue;
      const tag = constants.get(e.name) ?? e.name;
      e.name = tag;
      const declaration = classOf(e.declaration?.name, e.declaration?.module) ?? (mod.declarations ?? []).find((d) => d.name === e.declaration?.name && d.kind === 'class');
      if (declaration && (!declaration.tagName || constants.has(declaration.tagName))) {
        declaration.tagName = tag;
        declaration.customElement = true;
      }
    }
  }
  writeFileSync(file, `${JSON.stringify(manifest, null, 2)}\n`);
}
