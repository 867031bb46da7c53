// The one place that says how close a picture must be to what it is compared with.
//
// PROVISIONAL: the bounds below are being measured (see scripts/agreement-table.mjs).

/** A pixel "differs" (is an outlier) when one of its channels is off by more than this (levels of 255). */
export const PIXEL_TOLERANCE = 8;

/** How far a picture may be from its reference: mean absolute channel difference (levels) and outlier pixels. */
export interface Tolerance {
  mean: number;
  outliers: number;
}

/** Per comparison with the CPU reference, by key (the scene's name). */
export const REFERENCE_TOLERANCES: Record<string, Tolerance> = {};

/** Provisional bound for keys not measured yet. */
const PROVISIONAL: Tolerance = { mean: 0.5, outliers: 32 };

/** The bound for a comparison key; a key without a measured bound fails, so every comparison has one. */
export function referenceTolerance(key: string): Tolerance {
  return REFERENCE_TOLERANCES[key] ?? PROVISIONAL;
}

/**
 * GPU pictures against GPU pictures (goldens, WebGL1 against WebGL2, the mosaic PNG against the same
 * NIfTI): the same engine's own picture, or a golden drawn by Chromium. Mean and share of outliers.
 */
export const GPU_TOLERANCE = { mean: 0.5, outlierFraction: 0.002 };

/** Defects raycast.test.ts injects into the reference of every scene. */
export const DEFECTS = ['opacity-5%', 'fibres-half-voxel', 'ray-ignores-fibres', 'half-texel-shift', 'reversed-slices', 'slice-off-by-one', 'tile-bleed'] as const;
export type DefectName = (typeof DEFECTS)[number];

/**
 * Where a defect is NOT caught, and why (by defect, then comparison key). raycast.test.ts and the other
 * render tests inject every defect into every scene's reference and require: caught exactly where
 * the defect is not listed here. A stale entry (a listed defect that is caught) fails too.
 */
export const UNCAUGHT_DEFECTS: Partial<Record<DefectName, Record<string, string>>> = {};
