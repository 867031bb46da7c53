import { checkPerPointCount, checkPerStreamlineCount } from '../loaders/match.js';
import type { TrackScalars, Tractogram, TrxTractogram } from '../loaders/types.js';
import { LoaderError } from '../loaders/errors.js';
import { buildFibreGeometry, type FibreGeometry, type FibreGeometryOptions, type TractColouring } from './fibre-geometry.js';
import type { TractPacking } from './tract-layer-style.js';
import { cutToBudget } from './gpu-budget.js';

/** Values from the files a `weights:URL` or `tsf:URL` colour names, once loaded. */
export interface ScalarFiles {
  weights?: Float32Array;
  tsf?: TrackScalars;
}

/** Why part of a packing could not be honoured: `unsupported` (an unknown name) or `mismatch` (a file that does not fit). */
export interface StyleIssue {
  code: 'unsupported' | 'mismatch';
  message: string;
}

/** What a packing asks for, resolved against the tracts on show. */
export interface TractStyle {
  options: FibreGeometryOptions;
  /** Why part of the request could not be honoured; empty when all went well. */
  problems: StyleIssue[];
}

/** The tracts' groups (TRX; other formats have none). */
function groupsOf(tracts: Tractogram): Record<string, Uint32Array> {
  return (tracts as Partial<TrxTractogram>).groups ?? {};
}

/** Names of the tracts' groups (TRX), for the controls panel's toggles. */
export function tractGroupNames(tracts: Tractogram | null): string[] {
  return tracts ? Object.keys(groupsOf(tracts)) : [];
}

/** The names in a `groups` value (space separated; empty = every group). */
export function parseGroupList(text: string): string[] {
  return text.split(/\s+/).filter(Boolean);
}

/**
 * Geometry options for a packing: the baked colour (direction, random, or a scalar: `dps:NAME` /
 * `dpv:NAME` of any format, TRX dps/dpv or TRK properties/scalars, `weights:` / `tsf:` from their
 * loaded files) and the groups to show (TRX; empty shows every tract). Unknown names fall back to the
 * direction colour and to every tract, and are reported; so is a weights or TSF file whose counts do
 * not fit the tracts (`mismatch`: nothing is coloured by half a file). A `weights:` / `tsf:` colour
 * whose file has not arrived yet packs the direction colour, silently.
 */
export function resolveTractStyle(tracts: Tractogram, packing: TractPacking, files: ScalarFiles = {}): TractStyle {
  const problems: StyleIssue[] = [];
  const colouring = resolveColouring(tracts, packing.bake, files, problems);
  let include: Uint8Array | null = null;
  const known = groupsOf(tracts);
  const wanted = parseGroupList(packing.groups);
  if (wanted.length) {
    const unknown = wanted.filter((name) => !Object.prototype.hasOwnProperty.call(known, name));
    if (unknown.length) {
      problems.push({
        code: 'unsupported',
        message: `groups: no group ${unknown.map((n) => `"${n}"`).join(', ')} in these tracts${Object.keys(known).length ? ` (groups: ${Object.keys(known).join(', ')})` : ''}`,
      });
    } else {
      include = new Uint8Array(Math.max(0, tracts.offsets.length - 1));
      for (const name of wanted) {
        for (const index of known[name]!) if (index < include.length) include[index] = 1;
      }
    }
  }
  return { options: { colouring, include }, problems };
}

function resolveColouring(tracts: Tractogram, bake: TractPacking['bake'], files: ScalarFiles, problems: StyleIssue[]): TractColouring {
  if (bake === 'direction' || bake === 'random') return { kind: bake };
  const [, source, ...rest] = bake.split(':');
  const name = rest.join(':');
  if (source === 'weights' || source === 'tsf') {
    const values = source === 'weights' ? files.weights : files.tsf?.values;
    if (!values) return { kind: 'direction' };
    try {
      if (source === 'weights') checkPerStreamlineCount(values, tracts);
      else checkPerPointCount(files.tsf!, tracts);
    } catch (error) {
      if (!(error instanceof LoaderError)) throw error;
      problems.push({ code: 'mismatch', message: `color="${source}:${name}": ${error.message}` });
      return { kind: 'direction' };
    }
    return { kind: 'scalar', name: `${source}:${fileName(name)}`, values, components: 1, perPoint: source === 'tsf' };
  }
  const perPoint = source === 'dpv';
  const arrays = (perPoint ? tracts.dataPerPoint : tracts.dataPerStreamline) ?? {};
  const array = Object.prototype.hasOwnProperty.call(arrays, name) ? arrays[name] : undefined;
  if (array) return { kind: 'scalar', name: `${source}:${name}`, values: array.values, components: array.components, perPoint };
  const offered = [...Object.keys(tracts.dataPerStreamline ?? {}).map((n) => `dps:${n}`), ...Object.keys(tracts.dataPerPoint ?? {}).map((n) => `dpv:${n}`)];
  problems.push({
    code: 'unsupported',
    message: `color="${source}:${name}": expected "direction"${offered.length ? ` or one of ${offered.map((o) => `"${o}"`).join(', ')}` : ' (these tracts carry no per-streamline or per-point values)'}`,
  });
  return { kind: 'direction' };
}

/** The last part of a URL, for the colour bar. */
function fileName(url: string): string {
  return url.split(/[/?#]/).filter(Boolean).pop() ?? url;
}

/** The tracts packed for the GPU as `packing` asks (cut to its budget, if it has one), and what could not be honoured. */
export function packTracts(tracts: Tractogram, packing: TractPacking, files: ScalarFiles = {}): { geometry: FibreGeometry; problems: StyleIssue[] } {
  const style = resolveTractStyle(tracts, packing, files);
  const geometry = buildFibreGeometry(tracts, style.options);
  return { geometry: packing.budget ? cutToBudget(geometry, packing.budget) : geometry, problems: style.problems };
}
