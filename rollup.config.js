// Bundles: the element (ESM with every dependency inside, and a minified copy) and the loaders (no DOM).
import { nodeResolve } from '@rollup/plugin-node-resolve';
import terser from '@rollup/plugin-terser';
import esbuild from 'rollup-plugin-esbuild';
import { glslRollup } from './scripts/glsl-plugin.mjs';

const plugins = () => [glslRollup(), nodeResolve({ browser: true }), esbuild({ target: 'es2022', tsconfig: 'tsconfig.json' })];

export default [
  {
    input: 'src/brain-volume-viewer.ts',
    output: [
      { file: 'dist/brain-volume-viewer.js', format: 'es', sourcemap: true },
      { file: 'dist/brain-volume-viewer.min.js', format: 'es', sourcemap: true, plugins: [terser({ module: true, ecma: 2020 })] },
    ],
    plugins: plugins(),
  },
  {
    input: 'src/loaders/index.ts',
    output: { file: 'dist/loaders.js', format: 'es', sourcemap: true },
    plugins: [glslRollup(), nodeResolve(), esbuild({ target: 'es2022', tsconfig: 'tsconfig.json' })],
  },
];
