// Turns glsl/*.vert|frag|glsl files into ES modules that export the source string,
// expanding `#include "name.glsl"` lines from the same folder so shared snippets live once.
import { readFileSync } from 'node:fs';
import { dirname, resolve } from 'node:path';

const SHADER_FILE = /\.(vert|frag|glsl)$/;
const INCLUDE_LINE = /^[ \t]*#include[ \t]+"([^"]+)"[ \t]*$/gm;

/** Source of a shader file with its includes expanded (each file at most once per shader). */
export function expandShader(file, seen = new Set()) {
  if (seen.has(file)) return '';
  seen.add(file);
  const text = readFileSync(file, 'utf8');
  return text.replace(INCLUDE_LINE, (_line, name) => expandShader(resolve(dirname(file), name), seen));
}

/** The module text a shader file becomes. */
export function shaderModule(file) {
  return `export default ${JSON.stringify(expandShader(file))};\n`;
}

/** Rollup plugin: `import src from '../../glsl/x.frag'` gives the expanded source string. */
export function glslRollup() {
  return {
    name: 'bvv-glsl',
    load(id) {
      if (!SHADER_FILE.test(id)) return null;
      this.addWatchFile(id);
      return shaderModule(id);
    },
  };
}

/** @web/dev-server plugin doing the same for tests and the demo server. */
export function glslDevServer(rootDir) {
  return {
    name: 'bvv-glsl',
    resolveMimeType(context) {
      if (SHADER_FILE.test(context.path)) return 'js';
      return undefined;
    },
    serve(context) {
      if (!SHADER_FILE.test(context.path)) return undefined;
      return { body: shaderModule(resolve(rootDir, `.${decodeURIComponent(context.path)}`)), type: 'js' };
    },
  };
}
