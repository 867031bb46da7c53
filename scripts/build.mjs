// npm run build: bundles with rollup, writes .d.ts types with tsc and custom-elements.json with the CEM analyzer.
import { execFileSync } from 'node:child_process';
import { rmSync } from 'node:fs';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';

const root = join(dirname(fileURLToPath(import.meta.url)), '..');
const bin = (name) => join(root, 'node_modules', '.bin', name);
const run = (command, args) => execFileSync(command, args, { cwd: root, stdio: 'inherit' });

rmSync(join(root, 'dist'), { recursive: true, force: true });
run(bin('tsc'), ['-p', 'tsconfig.json', '--emitDeclarationOnly']);
run(bin('rollup'), ['-c', 'rollup.config.js', '--silent']);
run(bin('cem'), ['analyze', '--litelement', '--globs', 'src/brain-volume-viewer.ts', '--outdir', '.', '--quiet']);
