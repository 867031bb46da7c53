// Package hygiene: what `npm publish` would ship (npm pack --dry-run), the package.json fields that
// tools read (exports, types, sideEffects, customElements), and the published types used the way a
// React / Vue / Svelte project with TypeScript uses them. Needs `npm run build` first (dist/,
// custom-elements.json); CI runs the build before the tests.
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { cpSync, existsSync, mkdirSync, mkdtempSync, readFileSync, rmSync, symlinkSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { dirname, join } from 'node:path';
import { after, before, describe, test } from 'node:test';
import { fileURLToPath } from 'node:url';

const root = join(dirname(fileURLToPath(import.meta.url)), '..', '..');
const pkg = JSON.parse(readFileSync(join(root, 'package.json'), 'utf8'));
const NEEDS_BUILD = 'run `npm run build` before the tests';

/**
 * Upper bounds of the tarball. It is about 3.0 MB packed, 12.0 MB unpacked (the element bundles, the
 * loaders, the parse worker with the CPU selection, their source maps, the Zarr codecs' bundles: zstd
 * 0.76 MB and blosc 0.61 MB, the types; `npm pack --dry-run --json`, 2026-12-25): a bound above that, so
 * that the features still to come pass, and below what a stray data file (the demo's 8.6 MB tractogram is
 * 2.9 MB gzipped, its 256³ T1 6.0 MB) or node_modules would add.
 */
const MAX_PACKED_BYTES = 4_000_000;
const MAX_UNPACKED_BYTES = 16_000_000;

/** Files every tarball must hold. */
const REQUIRED = [
  'package.json',
  'README.md',
  'CHANGELOG.md',
  'LICENSE',
  'custom-elements.json',
  'dist/brain-volume-viewer.js',
  'dist/parse-worker.js',
  'dist/brain-volume-viewer.min.js',
  'dist/brain-volume-viewer.node.js',
  'dist/loaders.js',
  'dist/types/brain-volume-viewer.d.ts',
  'dist/types/events.d.ts',
  'dist/types/loaders/index.d.ts',
  'dist/types/framework-types/attributes.d.ts',
  'dist/types/framework-types/react.d.ts',
  'dist/types/framework-types/vue.d.ts',
  'dist/types/framework-types/svelte.d.ts',
];

/** What may be in it at all: the bundles with their maps, the types, and the five files at the root. */
function allowed(path: string): boolean {
  if (['package.json', 'README.md', 'CHANGELOG.md', 'LICENSE', 'custom-elements.json'].includes(path)) return true;
  if (/^dist\/(brain-volume-viewer(\.min)?|loaders|parse-worker)\.js(\.map)?$/.test(path)) return true;
  // The Node / SSR build ships without a source map.
  if (path === 'dist/brain-volume-viewer.node.js') return true;
  // zarrita's WebAssembly codecs, imported by the bundles when an OME-Zarr image needs one (no source maps).
  if (/^dist\/codecs\/[\w-]+\.js$/.test(path)) return true;
  return /^dist\/types\/[\w/-]+\.d\.ts$/.test(path);
}

interface PackResult {
  size: number;
  unpackedSize: number;
  entryCount: number;
  files: { path: string; size: number }[];
}

let pack: PackResult;

before(() => {
  assert.ok(existsSync(join(root, 'dist', 'brain-volume-viewer.min.js')) && existsSync(join(root, 'custom-elements.json')), NEEDS_BUILD);
  const out = execFileSync('npm', ['pack', '--dry-run', '--json', '--ignore-scripts'], { cwd: root, encoding: 'utf8', stdio: ['ignore', 'pipe', 'pipe'] });
  pack = JSON.parse(out)[0];
});

describe('npm pack', () => {
  test('ships the bundles, the types, the manifest, README, CHANGELOG and LICENSE', () => {
    const paths = new Set(pack.files.map((f) => f.path));
    for (const file of REQUIRED) assert.ok(paths.has(file), `${file} missing from the tarball`);
  });

  test('ships nothing else: no sources, tests, demo, data, bench, docs or scripts', () => {
    const unexpected = pack.files.map((f) => f.path).filter((path) => !allowed(path));
    assert.deepEqual(unexpected, [], 'files outside dist/ bundles and types and the root files');
    for (const { path } of pack.files) {
      assert.doesNotMatch(path, /^(src|test|demo|bench|docs|docs-site|scripts|glsl|node_modules|\.ci)\//, path);
      assert.doesNotMatch(path, /\.(nii|gz|trk|tck|trx|mgz|mgh|png|jpe?g|tgz)$/i, `${path}: data or images`);
      assert.ok(!path.endsWith('.ts') || path.endsWith('.d.ts'), `${path}: TypeScript source`);
    }
  });

  test(`stays under ${MAX_PACKED_BYTES / 1e6} MB packed and ${MAX_UNPACKED_BYTES / 1e6} MB unpacked`, () => {
    assert.ok(pack.size < MAX_PACKED_BYTES, `tarball ${pack.size} bytes`);
    assert.ok(pack.unpackedSize < MAX_UNPACKED_BYTES, `unpacked ${pack.unpackedSize} bytes`);
    assert.equal(pack.entryCount, pack.files.length);
  });

  test('LICENSE is the Apache License 2.0 that package.json declares', () => {
    assert.equal(pkg.license, 'Apache-2.0');
    const text = readFileSync(join(root, 'LICENSE'), 'utf8');
    assert.match(text, /Apache License\s+Version 2\.0, January 2004/);
    assert.match(text, /END OF TERMS AND CONDITIONS/);
    assert.ok(text.length > 10_000, 'the full text, not a notice');
  });
});

describe('package.json', () => {
  /** Every file an export can point at, with the condition path that leads there. */
  function targets(value: unknown, where: string): [string, string][] {
    if (typeof value === 'string') return [[where, value]];
    return Object.entries(value as Record<string, unknown>).flatMap(([key, v]) => targets(v, `${where} > ${key}`));
  }

  test('every export target exists after the build and is in the tarball; "types" comes first', () => {
    const packed = new Set(pack.files.map((f) => f.path));
    for (const [subpath, entry] of Object.entries(pkg.exports as Record<string, unknown>)) {
      if (typeof entry === 'object' && entry !== null) {
        assert.equal(Object.keys(entry)[0], 'types', `exports["${subpath}"]: "types" must be the first condition`);
        assert.match((entry as Record<string, string>).types!, /\.d\.ts$/, `exports["${subpath}"].types`);
      }
      for (const [where, target] of targets(entry, subpath)) {
        assert.match(target, /^\.\//, `${where}: relative to the package`);
        assert.ok(existsSync(join(root, target)), `${where}: ${target} does not exist (${NEEDS_BUILD})`);
        assert.ok(packed.has(target.slice(2)), `${where}: ${target} is not in the tarball`);
      }
    }
    for (const field of ['main', 'module', 'types']) assert.ok(existsSync(join(root, pkg[field])), `${field}: ${pkg[field]}`);
    assert.equal(pkg.types, pkg.exports['.'].types);
    assert.equal(pkg.main, pkg.exports['.'].default);
  });

  test('sideEffects names only the element bundles (the loaders are pure)', () => {
    assert.deepEqual([...pkg.sideEffects].sort(), ['./dist/brain-volume-viewer.js', './dist/brain-volume-viewer.min.js', './dist/brain-volume-viewer.node.js']);
    for (const file of pkg.sideEffects) assert.ok(existsSync(join(root, file)), file);
  });

  test('customElements points at the manifest, which describes the tag', () => {
    assert.equal(pkg.customElements, 'custom-elements.json');
    const manifest = JSON.parse(readFileSync(join(root, pkg.customElements), 'utf8'));
    const tags = manifest.modules.flatMap((m: { declarations?: { tagName?: string }[] }) => (m.declarations ?? []).map((d) => d.tagName));
    assert.ok(tags.includes('brain-volume-viewer'), 'no declaration with tagName brain-volume-viewer');
  });
});

/**
 * The published types as a project would use them: a temporary project whose node_modules has this
 * package (a link to the repository, so resolution goes through "exports") and the frameworks' types
 * from the root devDependencies. skipLibCheck is off, so the shipped .d.ts files are checked too.
 */
describe('published types in a TypeScript project', () => {
  let project: string;

  before(() => {
    project = mkdtempSync(join(tmpdir(), 'bvv-types-'));
    const modules = join(project, 'node_modules');
    mkdirSync(join(modules, '@types'), { recursive: true });
    symlinkSync(root, join(modules, 'brain-volume-viewer'), 'dir');
    for (const name of ['vue', 'svelte', '@types/react', '@types/react-dom', 'react', 'react-dom']) {
      symlinkSync(join(root, 'node_modules', name), join(modules, name), 'dir');
    }
  });
  after(() => rmSync(project, { recursive: true, force: true }));

  const tsc = (dir: string): string => {
    try {
      execFileSync(process.execPath, [join(root, 'node_modules', 'typescript', 'bin', 'tsc'), '-p', dir], { encoding: 'utf8', stdio: 'pipe' });
      return '';
    } catch (error) {
      const e = error as { stdout?: string; stderr?: string };
      return `${e.stdout ?? ''}${e.stderr ?? ''}` || String(error);
    }
  };

  test('the React example (docs/examples/react) type-checks, and JSX attributes are typed', () => {
    const dir = join(project, 'react');
    cpSync(join(root, 'docs', 'examples', 'react', 'src'), join(dir, 'src'), { recursive: true });
    cpSync(join(root, 'docs', 'examples', 'react', 'tsconfig.json'), join(dir, 'tsconfig.json'));
    writeFileSync(
      join(dir, 'src', 'typing.tsx'),
      `import { useRef } from 'react';
import type { BrainVolumeViewer } from 'brain-volume-viewer';
import type {} from 'brain-volume-viewer/types/react';
export function Ok() {
  const ref = useRef<BrainVolumeViewer>(null);
  return <brain-volume-viewer ref={ref} className="v" src="a.nii.gz" tracts="b.trk" opacity={4} min-tract-length="20"
    tract-offset="1 2 3" renderer="webgl1" hide-volume minTractLength={5} onrender={(e) => e.detail.ms.toFixed(0)}>
    <bvv-tracts src="af.trk" color="#e41a1c" shape="tubes" radius={0.4} opacity="0.5" max-tracts={100} lighting />
  </brain-volume-viewer>;
}
// @ts-expect-error shape is lines or tubes
export const badShape = <bvv-tracts shape="ribbons" />;
// @ts-expect-error colormap is one of the named maps
export const badColormap = <bvv-tracts colormap="jet" />;
// @ts-expect-error opacity is a number or a numeric string
export const badOpacity = <brain-volume-viewer opacity={{}} />;
// @ts-expect-error renderer is auto, webgl2 or webgl1
export const badRenderer = <brain-volume-viewer renderer="webgl3" />;
// @ts-expect-error the load event's detail has layer and url
export const badEvent = <brain-volume-viewer onload={(e) => e.detail.ms} />;
`,
    );
    assert.equal(tsc(dir), '');
  });

  test('Vue GlobalComponents and Svelte SvelteHTMLElements know the tag; the element type and loaders resolve', () => {
    const dir = join(project, 'others');
    mkdirSync(dir, { recursive: true });
    writeFileSync(
      join(dir, 'tsconfig.json'),
      JSON.stringify({
        compilerOptions: { target: 'ES2022', module: 'ESNext', moduleResolution: 'Bundler', lib: ['ES2022', 'DOM'], strict: true, noEmit: true, skipLibCheck: false, types: [] },
        include: ['*.ts'],
      }),
    );
    writeFileSync(
      join(dir, 'check.ts'),
      `import type { GlobalComponents } from 'vue';
import type { SvelteHTMLElements } from 'svelte/elements';
import type {} from 'brain-volume-viewer/types/vue';
import type {} from 'brain-volume-viewer/types/svelte';
import type { BrainVolumeViewer } from 'brain-volume-viewer';
import { parseNifti } from 'brain-volume-viewer/loaders';

type VueProps = InstanceType<GlobalComponents['brain-volume-viewer']>['$props'];
export const vueOk: VueProps = { src: 'a.nii.gz', opacity: 4, 'min-tract-length': 20, onLoad: (e) => e.detail.layer };
// @ts-expect-error renderer is auto, webgl2 or webgl1
export const vueBad: VueProps = { renderer: 'webgl3' };

type VueTracts = InstanceType<GlobalComponents['bvv-tracts']>['$props'];
export const vueTracts: VueTracts = { src: 'a.trx', color: 'dps:w', colormap: 'hot', fraction: 0.1 };
// @ts-expect-error shape is lines or tubes
export const vueTractsBad: VueTracts = { shape: 'ribbons' };

type SvelteTracts = SvelteHTMLElements['bvv-tracts'];
export const svelteTracts: SvelteTracts = { src: 'a.tck', radius: 0.4, shape: 'tubes', class: 't' };

type SvelteProps = SvelteHTMLElements['brain-volume-viewer'];
export const svelteOk: SvelteProps = { src: 'a', opacity: 4, class: 'v', onload: (e) => e.detail.url, 'on:error': (e) => e.detail.code };
// @ts-expect-error opacity is a number or a numeric string
export const svelteBad: SvelteProps = { opacity: {} };

export const viewer: BrainVolumeViewer = document.createElement('brain-volume-viewer');
export const layerOpacity: number = document.createElement('bvv-tracts').opacity;
export const opacity: number = viewer.opacity;
export const parse: (bytes: Uint8Array) => { dims: number[] } = parseNifti;
`,
    );
    assert.equal(tsc(dir), '');
  });

  test('the main entry needs no framework: its types check without React, Vue or Svelte installed', () => {
    const bare = mkdtempSync(join(tmpdir(), 'bvv-types-bare-'));
    try {
      mkdirSync(join(bare, 'node_modules'));
      symlinkSync(root, join(bare, 'node_modules', 'brain-volume-viewer'), 'dir');
      writeFileSync(
        join(bare, 'tsconfig.json'),
        JSON.stringify({
          compilerOptions: { target: 'ES2022', module: 'NodeNext', moduleResolution: 'NodeNext', lib: ['ES2022', 'DOM'], strict: true, noEmit: true, skipLibCheck: false, types: [] },
          include: ['*.mts'],
        }),
      );
      writeFileSync(
        join(bare, 'main.mts'),
        `import { BrainVolumeViewer, TAG_NAME } from 'brain-volume-viewer';
const el = document.querySelector('brain-volume-viewer');
el?.addEventListener('load', (e) => e.detail.layer);
export const ok: boolean = el instanceof BrainVolumeViewer && TAG_NAME === 'brain-volume-viewer';
`,
      );
      assert.equal(tsc(bare), '');
    } finally {
      rmSync(bare, { recursive: true, force: true });
    }
  });
});

/**
 * The tarball as a new project installs it (`npm pack`, unpacked into node_modules, its dependencies
 * beside it as npm would put them), type-checked by the newest TypeScript (the `typescript-7`
 * devDependency) and by the project's own, with skipLibCheck at its default (off): the element's
 * public .d.ts must name only public types, never internal render modules that pull in twgl's
 * declarations (TypeScript 7 rejects those with TS1540).
 */
describe('the packed tarball in a fresh TypeScript project', () => {
  let project: string;

  before(() => {
    project = mkdtempSync(join(tmpdir(), 'bvv-consumer-'));
    const out = execFileSync('npm', ['pack', '--json', '--ignore-scripts', '--pack-destination', project], { cwd: root, encoding: 'utf8', stdio: ['ignore', 'pipe', 'pipe'] });
    const tarball = join(project, JSON.parse(out)[0].filename as string);
    const installed = join(project, 'node_modules', 'brain-volume-viewer');
    mkdirSync(installed, { recursive: true });
    execFileSync('tar', ['xzf', tarball, '-C', installed, '--strip-components', '1']);
    // The dependencies (and theirs) as npm hoists them, from this repository's install.
    for (const name of ['lit', 'lit-html', 'lit-element', '@lit/reactive-element', '@lit-labs/ssr-dom-shim', 'twgl.js', 'gl-matrix', 'fflate']) {
      const from = join(root, 'node_modules', name);
      if (!existsSync(from)) continue;
      mkdirSync(dirname(join(project, 'node_modules', name)), { recursive: true });
      symlinkSync(from, join(project, 'node_modules', name), 'dir');
    }
    writeFileSync(
      join(project, 'tsconfig.json'),
      JSON.stringify({
        compilerOptions: { target: 'ES2022', module: 'ESNext', moduleResolution: 'Bundler', lib: ['ES2022', 'DOM', 'DOM.Iterable'], strict: true, noEmit: true, types: [] },
        include: ['src/*.ts'],
      }),
    );
    mkdirSync(join(project, 'src'));
    writeFileSync(
      join(project, 'src', 'main.ts'),
      `import 'brain-volume-viewer';
import { SnapshotError, type RendererKind } from 'brain-volume-viewer';
import { parseNifti, parseTrk } from 'brain-volume-viewer/loaders';
type Viewer = HTMLElementTagNameMap['brain-volume-viewer'];
const viewer: Viewer = document.createElement('brain-volume-viewer');
viewer.opacity = 4;
viewer.addEventListener('error', (e) => console.log(e.detail.code, e.detail.inflatedBytes));
viewer.addEventListener('abort', (e) => console.log(e.detail.layer));
export const renderer: RendererKind | null = viewer.activeRenderer;
export const picture: Promise<Blob> = viewer.snapshot().catch((error: unknown) => {
  if (error instanceof SnapshotError) console.log(error.code);
  throw error;
});
export const loaders = [parseNifti, parseTrk];
// @ts-expect-error opacity is a number
viewer.opacity = 'high';
`,
    );
  });
  after(() => rmSync(project, { recursive: true, force: true }));

  const tscOf = (bin: string): string => {
    try {
      execFileSync(process.execPath, [bin, '-p', project], { encoding: 'utf8', stdio: 'pipe' });
      return '';
    } catch (error) {
      const e = error as { stdout?: string; stderr?: string };
      return `${e.stdout ?? ''}${e.stderr ?? ''}` || String(error);
    }
  };

  test('the element .d.ts imports no internal render module', () => {
    const dts = readFileSync(join(project, 'node_modules', 'brain-volume-viewer', 'dist', 'types', 'brain-volume-viewer.d.ts'), 'utf8');
    const imports = [...dts.matchAll(/from '([^']+)'/g)].map((m) => m[1]!);
    assert.deepEqual(imports.filter((from) => /\/render\/|twgl/.test(from)), [], `imports: ${imports.join(', ')}`);
  });

  for (const [name, bin] of [
    ['TypeScript 7 (the newest)', join(root, 'node_modules', 'typescript-7', 'bin', 'tsc')],
    ['TypeScript 5 (the project\'s)', join(root, 'node_modules', 'typescript', 'bin', 'tsc')],
  ] as const) {
    test(`${name} type-checks a consumer that uses HTMLElementTagNameMap, the events, SnapshotError and the loaders`, () => {
      const version = execFileSync(process.execPath, [bin, '--version'], { encoding: 'utf8' }).trim();
      assert.equal(tscOf(bin), '', version);
    });
  }
});
