// Builds the framework examples under docs/examples/ (React, Vue, Svelte) into docs/examples/<name>/dist/app.js
// (gitignored). Part of `npm run build` (scripts/build.mjs), after the package's own bundles: each example
// imports 'brain-volume-viewer' as an npm user would, and gets the package's built ESM entry
// (dist/brain-volume-viewer.js). React's JSX goes through esbuild, Vue's SFC through vue/compiler-sfc,
// Svelte's component through svelte/compiler; every dependency is a devDependency of the root project.
//
//   node scripts/build-examples.mjs            # all examples
//   node scripts/build-examples.mjs react vue  # some
import { build } from 'esbuild';
import { copyFileSync, existsSync, readFileSync, rmSync } from 'node:fs';
import { basename, dirname, join, relative } from 'node:path';
import { fileURLToPath } from 'node:url';

const root = join(dirname(fileURLToPath(import.meta.url)), '..');
const examplesDir = join(root, 'docs', 'examples');
const TAG = 'brain-volume-viewer';

/** `import 'brain-volume-viewer'` gives the package's built bundle, as from npm (run `npm run build` first). */
const thisPackage = {
  name: 'brain-volume-viewer',
  setup(esbuild) {
    esbuild.onResolve({ filter: /^brain-volume-viewer(\/.*)?$/ }, ({ path }) => {
      const entry = { 'brain-volume-viewer': 'dist/brain-volume-viewer.js', 'brain-volume-viewer/loaders': 'dist/loaders.js' }[path];
      if (!entry) return { errors: [{ text: `${path}: not a runtime entry of the package (types-only subpaths need "import type")` }] };
      const file = join(root, entry);
      if (!existsSync(file)) return { errors: [{ text: `${relative(root, file)} is missing: run npm run build first` }] };
      return { path: file };
    });
  },
};

/** .vue single-file components: <script setup> with the template inlined, no styles. */
const vueSfc = {
  name: 'vue-sfc',
  setup(esbuild) {
    esbuild.onLoad({ filter: /\.vue$/ }, async ({ path }) => {
      const { compileScript, parse } = await import('vue/compiler-sfc');
      const { descriptor, errors } = parse(readFileSync(path, 'utf8'), { filename: path });
      if (errors.length) return { errors: errors.map((e) => ({ text: String(e.message ?? e) })) };
      if (descriptor.styles.length) return { errors: [{ text: `${basename(path)}: <style> blocks are not supported by this small build` }] };
      const script = compileScript(descriptor, {
        id: basename(path),
        inlineTemplate: true,
        // The one thing Vue needs to know about the element: it is not a Vue component.
        templateOptions: { compilerOptions: { isCustomElement: (tag) => tag === TAG } },
      });
      return { contents: script.content, loader: script.lang === 'ts' ? 'ts' : 'js', resolveDir: dirname(path) };
    });
  },
};

/** .svelte components (Svelte 5, client side, CSS injected by the component). */
const svelteComponents = {
  name: 'svelte',
  setup(esbuild) {
    esbuild.onLoad({ filter: /\.svelte$/ }, async ({ path }) => {
      const { compile } = await import('svelte/compiler');
      const { js, warnings } = compile(readFileSync(path, 'utf8'), { filename: path, generate: 'client', css: 'injected', dev: false });
      return { contents: js.code, loader: 'js', resolveDir: dirname(path), warnings: warnings.map((w) => ({ text: w.message })) };
    });
  },
};

const EXAMPLES = {
  react: { entry: 'src/main.tsx', plugins: [thisPackage] },
  vue: {
    entry: 'src/main.js',
    plugins: [thisPackage, vueSfc],
    define: { __VUE_OPTIONS_API__: 'false', __VUE_PROD_DEVTOOLS__: 'false', __VUE_PROD_HYDRATION_MISMATCH_DETAILS__: 'false' },
  },
  svelte: { entry: 'src/main.js', plugins: [thisPackage, svelteComponents], conditions: ['svelte', 'browser'] },
};

export async function buildExamples(names = Object.keys(EXAMPLES), { quiet = false } = {}) {
  for (const name of names) {
    const example = EXAMPLES[name];
    if (!example) throw new Error(`unknown example ${name} (one of ${Object.keys(EXAMPLES).join(', ')})`);
    const dir = join(examplesDir, name);
    const outdir = join(dir, 'dist');
    rmSync(outdir, { recursive: true, force: true });
    const started = Date.now();
    await build({
      entryPoints: [join(dir, example.entry)],
      outfile: join(outdir, 'app.js'),
      bundle: true,
      format: 'esm',
      platform: 'browser',
      target: 'es2022',
      minify: true,
      legalComments: 'linked',
      conditions: example.conditions ?? [],
      // The example's own tsconfig.json only serves type checking (its "paths" point at dist/types/).
      tsconfigRaw: { compilerOptions: { jsx: 'react-jsx' } },
      define: { 'process.env.NODE_ENV': '"production"', ...(example.define ?? {}) },
      plugins: example.plugins,
      logLevel: quiet ? 'error' : 'warning',
    });
    // The bundled element starts its parse worker from next to itself (new URL('./parse-worker.js',
    // import.meta.url)), which a bundler that knows that pattern copies; esbuild does not, so copy it.
    const worker = join(root, 'dist', 'parse-worker.js');
    if (existsSync(worker)) copyFileSync(worker, join(outdir, 'parse-worker.js'));
    if (!quiet) console.log(`examples: ${relative(root, join(outdir, 'app.js'))} (${Date.now() - started} ms)`);
  }
}

if (process.argv[1] && fileURLToPath(import.meta.url) === process.argv[1]) {
  await buildExamples(process.argv.length > 2 ? process.argv.slice(2) : undefined);
}
