// Bundles: the element (ESM with every dependency inside, and a minified copy), the loaders (no DOM),
// and the Python widget's front-end module.
import { nodeResolve } from '@rollup/plugin-node-resolve';
import terser from '@rollup/plugin-terser';
import esbuild from 'rollup-plugin-esbuild';
import { glslRollup } from './scripts/glsl-plugin.mjs';

// NOTE: zarrita loads its blosc, lz4 and zstd codecs with import(), each about 0.6 MB of WebAssembly
// as base64: the element's bundles leave them in files of their own next to the bundle
// (dist/codecs/), fetched only by an OME-Zarr image that uses them; bundles that must be one file
// (Node, the Python widget, which is imported from a blob: URL) inline them (inlineDynamicImports).
const plugins = () => [glslRollup(), nodeResolve({ browser: true }), esbuild({ target: 'es2022', tsconfig: 'tsconfig.json' })];

export default [
  {
    input: 'src/brain-volume-viewer.ts',
    output: [
      { dir: 'dist', entryFileNames: 'brain-volume-viewer.js', chunkFileNames: 'codecs/[name]-[hash].js', format: 'es', sourcemap: true },
      {
        dir: 'dist',
        entryFileNames: 'brain-volume-viewer.min.js',
        chunkFileNames: 'codecs/[name]-[hash].min.js',
        format: 'es',
        sourcemap: true,
        plugins: [terser({ module: true, ecma: 2020 })],
      },
    ],
    plugins: plugins(),
  },
  {
    // For Node and server-side rendering: lit's node build shims HTMLElement and customElements, so
    // importing the package there defines nothing harmful and throws nothing.
    input: 'src/brain-volume-viewer.ts',
    output: { file: 'dist/brain-volume-viewer.node.js', format: 'es', sourcemap: false, inlineDynamicImports: true },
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
