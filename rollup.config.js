// Bundles: the element (ESM with every dependency inside, and a minified copy), the loaders (no DOM),
// and the Python widget's front-end module.
import { nodeResolve } from '@rollup/plugin-node-resolve';
import terser from '@rollup/plugin-terser';
import esbuild from 'rollup-plugin-esbuild';
import { glslRollup } from './scripts/glsl-plugin.mjs';

const plugins = () => [glslRollup(), nodeResolve({ browser: true }), esbuild({ target: 'es2022', tsconfig: 'tsconfig.json' })];

// NOTE: zarrita loads its blosc, lz4 and zstd codecs with import(); each is 0.05-0.75 MB of
// WebAssembly as base64. The element's bundles leave them out and import them from one copy next to
// the bundle (dist/codecs/, unminified, no source map: it is almost all base64), fetched only when an
// OME-Zarr image uses that codec. The Python widget, imported from a blob: URL, cannot import files
// next to it: it inlines them.
const CODECS = ['blosc', 'lz4', 'zstd'];
const codecImports = {
  external: CODECS.map((name) => `numcodecs/${name}`),
  paths: Object.fromEntries(CODECS.map((name) => [`numcodecs/${name}`, `./codecs/${name}.js`])),
};

export default [
  {
    input: 'src/brain-volume-viewer.ts',
    output: [
      { file: 'dist/brain-volume-viewer.js', format: 'es', sourcemap: true, paths: codecImports.paths },
      { file: 'dist/brain-volume-viewer.min.js', format: 'es', sourcemap: true, paths: codecImports.paths, plugins: [terser({ module: true, ecma: 2020 })] },
    ],
    external: codecImports.external,
    plugins: plugins(),
  },
  {
    // zarrita's codecs, each a file of its own (see CODECS).
    input: Object.fromEntries(CODECS.map((name) => [name, `numcodecs/${name}`])),
    output: { dir: 'dist/codecs', format: 'es', entryFileNames: '[name].js', chunkFileNames: '[name].js', sourcemap: false },
    plugins: [nodeResolve({ browser: true })],
  },
  {
    // For Node and server-side rendering: lit's node build shims HTMLElement and customElements, so
    // importing the package there defines nothing harmful and throws nothing.
    input: 'src/brain-volume-viewer.ts',
    output: { file: 'dist/brain-volume-viewer.node.js', format: 'es', sourcemap: false, paths: codecImports.paths },
    external: codecImports.external,
    plugins: [glslRollup(), nodeResolve({ exportConditions: ['node'] }), esbuild({ target: 'es2022', tsconfig: 'tsconfig.json' })],
  },
  {
    // The parse worker (src/parse/client.ts starts it from next to the element's bundle).
    input: 'src/parse/parse-worker.ts',
    output: { file: 'dist/parse-worker.js', format: 'es', sourcemap: true, plugins: [terser({ module: true, ecma: 2020 })] },
    plugins: plugins(),
  },
  {
    // The Python widget's front-end module (python/js/widget.ts): the element and the widget glue in one
    // self-contained ES module, which the wheel carries (anywidget imports it from a blob: URL).
    input: 'python/js/widget.ts',
    output: { file: 'python/src/brain_volume_viewer/static/widget.js', format: 'es', sourcemap: false, inlineDynamicImports: true, plugins: [terser({ module: true, ecma: 2020 })] },
    plugins: plugins(),
  },
  {
    input: 'src/loaders/index.ts',
    output: { file: 'dist/loaders.js', format: 'es', sourcemap: true },
    plugins: [glslRollup(), nodeResolve(), esbuild({ target: 'es2022', tsconfig: 'tsconfig.json' })],
  },
];
