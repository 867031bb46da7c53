// The CPU reference must not share code with what it checks: every file of test/render/support/
// (the reference ray caster and rasteriser in reference-raycaster.ts and reference/, the synthetic
// data and scenes it is given, the comparison helpers) and every file they import may import only
// types from src/. A value import (a function, a constant, a side-effect import) from src/ would let
// a change of the code move the reference with it.
import assert from 'node:assert/strict';
import { readdirSync, readFileSync, statSync } from 'node:fs';
import { dirname, join, relative, resolve } from 'node:path';
import { test } from 'node:test';
import { fileURLToPath } from 'node:url';
import ts from 'typescript';

const root = resolve(dirname(fileURLToPath(import.meta.url)), '../..');
const SRC = join(root, 'src');
const SUPPORT = join(root, 'test/render/support');

/** Module specifiers of a file that bring values (not only types), with the file they resolve to (relative ones only). */
function valueImports(file: string, text: string): { specifier: string; resolved: string | null; typeOnly: boolean }[] {
  const source = ts.createSourceFile(file, text, ts.ScriptTarget.Latest, true, ts.ScriptKind.TS);
  const found: { specifier: string; resolved: string | null; typeOnly: boolean }[] = [];
  const resolveSpecifier = (specifier: string) => (specifier.startsWith('.') ? resolve(dirname(file), specifier.replace(/\.js$/, '.ts')) : null);
  const visit = (node: ts.Node) => {
    if (ts.isImportDeclaration(node) && ts.isStringLiteral(node.moduleSpecifier)) {
      const clause = node.importClause;
      // `import 'x'` runs x; `import type {...}`, or only `type` names, bring no value.
      const typeOnly =
        clause !== undefined &&
        (clause.isTypeOnly ||
          (clause.name === undefined &&
            clause.namedBindings !== undefined &&
            ts.isNamedImports(clause.namedBindings) &&
            clause.namedBindings.elements.length > 0 &&
            clause.namedBindings.elements.every((e) => e.isTypeOnly)));
      found.push({ specifier: node.moduleSpecifier.text, resolved: resolveSpecifier(node.moduleSpecifier.text), typeOnly });
    } else if (ts.isExportDeclaration(node) && node.moduleSpecifier && ts.isStringLiteral(node.moduleSpecifier)) {
      const typeOnly =
        node.isTypeOnly || (node.exportClause !== undefined && ts.isNamedExports(node.exportClause) && node.exportClause.elements.every((e) => e.isTypeOnly));
      found.push({ specifier: node.moduleSpecifier.text, resolved: resolveSpecifier(node.moduleSpecifier.text), typeOnly });
    } else if (ts.isCallExpression(node) && node.expression.kind === ts.SyntaxKind.ImportKeyword && node.arguments[0] && ts.isStringLiteral(node.arguments[0])) {
      found.push({ specifier: node.arguments[0].text, resolved: resolveSpecifier(node.arguments[0].text), typeOnly: false });
    }
    ts.forEachChild(node, visit);
  };
  visit(source);
  return found;
}

/** Value imports that reach into src/ from `entries` and from every test file they import, transitively. */
function valueImportsOfSrc(entries: string[], read: (file: string) => string): string[] {
  const problems: string[] = [];
  const seen = new Set<string>();
  const queue = [...entries];
  while (queue.length) {
    const file = queue.pop()!;
    if (seen.has(file)) continue;
    seen.add(file);
    for (const imp of valueImports(file, read(file))) {
      if (!imp.resolved) continue;
      if (imp.resolved.startsWith(SRC + '/')) {
        if (!imp.typeOnly) problems.push(`${relative(root, file)} imports a value from ${relative(root, imp.resolved)} ("${imp.specifier}")`);
      } else if (imp.typeOnly === false) queue.push(imp.resolved);
    }
  }
  return problems;
}

function tsFiles(dir: string): string[] {
  return readdirSync(dir).flatMap((name) => {
    const path = join(dir, name);
    return statSync(path).isDirectory() ? tsFiles(path) : name.endsWith('.ts') ? [path] : [];
  });
}

test('the reference and the render tests\' support files import no value from src/ (types only)', () => {
  const files = tsFiles(SUPPORT);
  assert.ok(files.some((f) => f.endsWith('reference-raycaster.ts')) && files.some((f) => f.includes('/reference/')), 'the reference files are found');
  assert.deepEqual(valueImportsOfSrc(files, (f) => readFileSync(f, 'utf8')), []);
});

test('the check sees value imports, side-effect imports, re-exports and dynamic imports from src/, and follows test imports', () => {
  const fake = (name: string) => join(SUPPORT, name);
  const sources: Record<string, string> = {
    [fake('a.ts')]: "import type { Volume } from '../../../src/loaders/types.js';\nimport { type Surface } from '../../../src/loaders/types.js';\nimport { helper } from './b.js';",
    [fake('b.ts')]: "import { cameraMatrices } from '../../../src/scene/camera.js';\nexport const helper = 1;",
    [fake('c.ts')]: "import '../../../src/brain-volume-viewer.js';",
    [fake('d.ts')]: "export { buildMosaic } from '../../../src/volume/mosaic.js';\nexport type { Volume } from '../../../src/loaders/types.js';",
    [fake('e.ts')]: "const m = await import('../../../src/volume/mosaic.js');",
  };
  const problems = valueImportsOfSrc(Object.keys(sources).filter((f) => !f.endsWith('b.ts')), (f) => sources[f]!);
  assert.deepEqual(problems.sort(), [
    'test/render/support/b.ts imports a value from src/scene/camera.ts ("../../../src/scene/camera.js")',
    'test/render/support/c.ts imports a value from src/brain-volume-viewer.ts ("../../../src/brain-volume-viewer.js")',
    'test/render/support/d.ts imports a value from src/volume/mosaic.ts ("../../../src/volume/mosaic.js")',
    'test/render/support/e.ts imports a value from src/volume/mosaic.ts ("../../../src/volume/mosaic.js")',
  ]);
});
