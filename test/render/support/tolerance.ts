// The one place that says how close a picture must be to what it is compared with, and why.
//
// Every comparison has a key (its scene). MEASURED holds, per key and engine, the worst clean
// agreement seen over every comparison of that key (both WebGL paths where the test draws both):
// [mean absolute channel difference in levels of 255, pixels off by more than PIXEL_TOLERANCE].
// Measured with `node scripts/agreement-table.mjs --ts` after `npm test` (Chromium 156 on
// SwiftShader, Firefox ESR and WebKitGTK on Mesa llvmpipe, 2-core machine without a GPU). The bound
// of a key is BOUND_FACTOR times its worst engine, with small floors (boundOf), and a key without a
// measurement fails, so every comparison has a measured basis.
//
// Why the clean numbers are small but not zero: the GPU filters textures and sets up rays in float32
// (the reference in float64), rounds to 8 bits per channel, and Mesa's 8-bit fixed-point texture
// filtering gives the 1-level noise of Firefox and WebKit (means 0.01–0.08). The reference models
// what OpenGL ES leaves to the implementation as each engine does it, measured by probes
// (support/images.ts: the sub-pixel grid triangle vertices snap to, the line rule); a line pixel at a
// tie closer than 1/32 px is left out where that fibre would be in front (reference/raster.ts). What
// is left are a few line ends and silhouette pixels where float32 and float64 disagree, and the
// dense tractograms (10k tracts in 128 px: means 0.26–0.64, 61–108 pixels of about 15,000 in every
// engine): their segments are shorter than a pixel, and which of the dozens of fibres crossing a
// pixel ends up in front there follows each engine's handling of such short segments.
//
// The defects raycast.test.ts, meshes.test.ts and support/defects.ts inject into every scene's
// reference (a 5 % opacity error, the fibres half a voxel off, a ray that ignores the fibres' and
// meshes' depth, sampling half a voxel off, reversed or off-by-one slices, and on WebGL1 a tile
// bleed) must each fall outside the bound, except where UNCAUGHT_DEFECTS says why not. The weakest
// margins measured: the 5 % opacity error on mni2mm-pial-curv-network (mean 0.177 against a bound of
// 0.15: the opaque surfaces cover most of the volume) and on fibres-in-opaque-volume (0.239 against
// 0.19); the half-voxel shift of the fibres on translucent-surface (9 outliers against 2).

/**
 * true only in a measuring run's copy of the tree (`node scripts/agreement-table.mjs` explains how):
 * every comparison is recorded and none is asserted, so a test that would fail early still measures
 * all its comparisons. Always false in the repository.
 */
export const MEASURING = false;

/** A pixel "differs" (is an outlier) when one of its channels is off by more than this (levels of 255). */
export const PIXEL_TOLERANCE = 8;

/** How far a picture may be from what it is compared with: mean absolute channel difference (levels) and outlier pixels. */
export interface Tolerance {
  mean: number;
  outliers: number;
}

/** The bound is this many times the worst clean engine ("a few times above the worst clean case"). */
const BOUND_FACTOR = 2.5;
/** Floors, so that a key measured at 0 still allows the odd float32 rounding: mean levels, outlier pixels. */
const MIN_MEAN = 0.05;
const MIN_OUTLIERS = 2;

type Measurement = [mean: number, outliers: number];

/** Worst clean agreement per key and engine (see the top of this file). */
export const MEASURED: Record<string, Partial<Record<'chromium' | 'firefox' | 'webkit' | 'chromium-phone', Measurement>>> = {
  // raycast.test.ts: the scenes of support/scenes.ts on both paths, the block, the mosaic.
  'uint8-front': { chromium: [0.009, 0], firefox: [0.02, 0], webkit: [0.033, 0] },
  'int16-oblique-camera': { chromium: [0.023, 0], firefox: [0.016, 0], webkit: [0.037, 0] },
  'float32-rotated-mirrored-affine': { chromium: [0.013, 0], firefox: [0.014, 0], webkit: [0.022, 0] },
  'camera-inside-volume': { chromium: [0.002, 0], firefox: [0.031, 0], webkit: [0.036, 0] },
  'nan-inf-voxels': { chromium: [0.016, 0], firefox: [0.006, 0], webkit: [0.021, 0] },
  'fibres-only': { chromium: [0.0, 0], firefox: [0.0, 0], webkit: [0.0, 0] },
  'fibres-in-translucent-volume': { chromium: [0.013, 1], firefox: [0.018, 0], webkit: [0.051, 0] },
  'fibres-in-opaque-volume': { chromium: [0.016, 1], firefox: [0.062, 0], webkit: [0.075, 2] },
  'opaque-block': { chromium: [0.0, 0], firefox: [0.0, 0], webkit: [0.0, 0] },
  'opaque-block-fibre': { chromium: [0.0, 0], firefox: [0.0, 0], webkit: [0.0, 0] },
  'faint-block': { chromium: [0.007, 0], firefox: [0.0, 0], webkit: [0.004, 0] },
  'faint-block-fibre': { chromium: [0.007, 0], firefox: [0.0, 0], webkit: [0.005, 0] },
  'edge-volume': { chromium: [0.056, 10], firefox: [0.008, 0], webkit: [0.056, 5] },
  downsampled: { chromium: [0.014, 0], firefox: [0.012, 0], webkit: [0.019, 0] },
  // meshes.test.ts: surfaces, the network, the real-data scenes.
  'opaque-surface': { chromium: [0.004, 0], firefox: [0.008, 0], webkit: [0.042, 0] },
  'translucent-surface': { chromium: [0.004, 0], firefox: [0.01, 0], webkit: [0.019, 0] },
  'two-translucent-layers': { chromium: [0.004, 0], firefox: [0.008, 0], webkit: [0.018, 0] },
  network: { chromium: [0.001, 0], firefox: [0.002, 0], webkit: [0.002, 0] },
  'fsaverage-pial-curv': { chromium: [0.021, 5], firefox: [0.008, 0], webkit: [0.008, 0] },
  'fsaverage-pial': { chromium: [0.023, 5], firefox: [0.008, 0], webkit: [0.008, 0] },
  'mni2mm-pial-curv-network': { chromium: [0.024, 5], firefox: [0.008, 0], webkit: [0.057, 5] },
  'mni2mm-translucent-pial': { chromium: [0.029, 1], firefox: [0.01, 1], webkit: [0.049, 19] },
  // element.test.ts, lifecycle.test.ts, interaction.test.ts, hostile.test.ts.
  'mask-and-trk': { chromium: [0.012, 0], firefox: [0.0, 0], webkit: [0.029, 0] },
  'tract-length-offset': { chromium: [0.005, 0], firefox: [0.011, 0], webkit: [0.02, 0] },
  'property-change': { chromium: [0.01, 0], firefox: [0.027, 0], webkit: [0.035, 0] },
  're-attached': { chromium: [0.023, 0], firefox: [0.0, 0], webkit: [0.043, 0] },
  'lifecycle-restore': { chromium: [0.01, 0], firefox: [0.022, 0], webkit: [0.029, 0] },
  'many-viewers': { chromium: [0.031, 1], firefox: [0.017, 2], webkit: [0.028, 2] },
  'shadow-root': { chromium: [0.009, 0], firefox: [0.024, 0], webkit: [0.035, 0] },
  'csp-iframe': { chromium: [0.009, 0], firefox: [0.0, 0], webkit: [0.024, 0] },
  'refined-after-keys': { chromium: [0.014, 0], firefox: [0.019, 0], webkit: [0.034, 0] },
  // ecosystem.test.ts: the controls panel's opacity slider, every second pixel of a 320 px canvas.
  'controls-panel': { chromium: [0.005, 0], firefox: [0.053, 0], webkit: [0.062, 0] },
  // embedding.test.ts: the bundles and the framework examples on their own pages.
  'embedded-mask-tracks300': { chromium: [0.062, 3], firefox: [0.029, 4], webkit: [0.07, 5] },
  // Real data with tracts: the 10k synthetic tractogram (fibre-lod, parse-worker, trx-style).
  'mni2mm-10k-tracts': { chromium: [0.401, 72], firefox: [0.271, 61], webkit: [0.282, 61] },
  'mask-10k-tracts': { chromium: [0.429, 95], firefox: [0.255, 105], webkit: [0.278, 108] },
  'trx-10k': { chromium: [0.692, 102], firefox: [0.517, 79], webkit: [0.517, 79] },
  // The paper's T1 (mosaic-input.test.ts, empty-space.test.ts) and the MNI 1 mm T1.
  'paper-t1': { chromium: [0.039, 0], firefox: [0.05, 0], webkit: [0.082, 0] },
  'paper-t1-mosaic-1024': { chromium: [0.015, 0], firefox: [0.018, 0], webkit: [0.039, 0] },
  'paper-t1-256-steps': { chromium: [0.015, 0], firefox: [0.012, 0], webkit: [0.034, 0] },
  'mni1mm-translucent-pial': { chromium: [0.016, 0], firefox: [0.009, 0], webkit: [0.027, 0] },
  // mobile/phone.test.ts (Chromium's phone emulation only), every fourth pixel of a 780 × 600 buffer.
  'phone-synthetic': { 'chromium-phone': [0.001, 0] },
  'phone-paper-t1-mosaic': { 'chromium-phone': [0.004, 0] },
  // tract-layers.test.ts: fibres-in-translucent-volume with tract-opacity 0.5, both paths.
  'translucent-tracts-in-volume': { chromium: [0.012, 1], firefox: [0.02, 0], webkit: [0.03, 0] },
  // slices.test.ts: slice planes against the trilinear sample at each pixel's point, both paths.
  'slice-sample': { chromium: [0.038, 0], firefox: [0.191, 0], webkit: [0.191, 0] },
  // volume-modes.test.ts: render-mode mip / minip and colormap hot against the reference, both paths.
  projection: { chromium: [0.016, 1], firefox: [0.022, 0], webkit: [0.036, 0] },
  // The same engine drawing the same scene twice, or two states that must draw the same scene
  // (loose-ends.test.ts: zoom clamped, a refused transform, sized later; tract-layers.test.ts checks
  // a changed picture against it): identical pixels in every engine.
  'same-scene': { chromium: [0, 0], firefox: [0, 0], webkit: [0, 0] },
  // GPU against GPU: the same engine's other path or other file, and the goldens (drawn by Chromium,
  // except the real-data scenes' Firefox and WebKit files).
  'webgl1-vs-webgl2': { chromium: [0.017, 0], firefox: [0.042, 0], webkit: [0.048, 2] },
  'paper-mosaic-vs-nifti': { chromium: [0.0, 0], firefox: [0.0, 0], webkit: [0.009, 0] },
  'golden-scene-uint8-front': { chromium: [0.0, 0], firefox: [0.023, 0], webkit: [0.03, 0] },
  'golden-scene-int16-oblique-camera': { chromium: [0.017, 0], firefox: [0.037, 0], webkit: [0.04, 0] },
  'golden-scene-float32-rotated-mirrored-affine': { chromium: [0.011, 0], firefox: [0.025, 0], webkit: [0.024, 0] },
  'golden-scene-camera-inside-volume': { chromium: [0.0, 0], firefox: [0.032, 0], webkit: [0.036, 0] },
  'golden-scene-nan-inf-voxels': { chromium: [0.006, 0], firefox: [0.02, 0], webkit: [0.024, 0] },
  // Chromium draws line ends by the rectangle rule, Mesa by the diamond rule: a few ends differ.
  'golden-scene-fibres-only': { chromium: [0.0, 0], firefox: [0.05, 9], webkit: [0.05, 9] },
  'golden-scene-fibres-in-translucent-volume': { chromium: [0.0, 0], firefox: [0.037, 3], webkit: [0.043, 3] },
  'golden-scene-fibres-in-opaque-volume': { chromium: [0.0, 0], firefox: [0.073, 1], webkit: [0.082, 3] },
  'golden-mni2mm-pial-curv-network': { chromium: [0.007, 0], firefox: [0.012, 0], webkit: [0.031, 5] },
  'golden-mni2mm-translucent-pial': { chromium: [0.013, 0], firefox: [0.02, 0], webkit: [0.035, 20] },
  // overlays.test.ts: a z-map, the frames of a 4D one and RGB24 (as volume and overlay) in the ray
  // caster, labels and a marker on a slice; the frames of small_64D (its b0 frame saturates the window:
  // 8 silhouette pixels in Chromium where float32 and float64 disagree on the cube's edge).
  overlay: { chromium: [0.021, 0], firefox: [0.028, 0], webkit: [0.045, 0] },
  'volume-frame': { chromium: [0.031, 8], firefox: [0.0, 0], webkit: [0.018, 0] },
  'overlay-slice': { chromium: [0.002, 0], firefox: [0.008, 0], webkit: [0.008, 0] },
  // ome-zarr-src.test.ts: the MNI T1 as OME-Zarr (NGFF 0.4 and 0.5) against the same T1 as NIfTI, both
  // paths (the same voxels and affine: identical pixels); a frame of the 5D image against the reference
  // (7 silhouette pixels of the cube in Chromium, off by at most 9 levels). Chromium only so far.
  'ome-zarr-vs-nifti': { chromium: [0.0, 0] },
  'ome-zarr-5d-frame': { chromium: [0.03, 7] },
  // A detail region of level 0 against the NIfTI grown to level 1's box (the ray's samples start at the region's cube).
  'ome-zarr-detail-vs-nifti': { chromium: [0.031, 0] },
};

/** BOUND_FACTOR × the worst engine's measurement, at least the floors; the mean rounded up to 0.01. */
export function boundOf(measured: Partial<Record<string, Measurement>>): Tolerance {
  const values = Object.values(measured) as Measurement[];
  const worstMean = Math.max(0, ...values.map((m) => m[0]));
  const worstOutliers = Math.max(0, ...values.map((m) => m[1]));
  return {
    mean: Math.max(MIN_MEAN, Math.ceil(BOUND_FACTOR * worstMean * 100) / 100),
    outliers: Math.max(MIN_OUTLIERS, Math.ceil(BOUND_FACTOR * worstOutliers)),
  };
}

/** The bound for a comparison key; a key without a measurement fails, so every comparison has one. */
export function referenceTolerance(key: string): Tolerance {
  if (MEASURING) return { mean: Infinity, outliers: Infinity };
  const measured = MEASURED[key];
  if (!measured) throw new Error(`no measured tolerance for "${key}" in test/render/support/tolerance.ts: measure it (node scripts/agreement-table.mjs --ts)`);
  return boundOf(measured);
}

/** Defects raycast.test.ts and meshes.test.ts inject into the reference of every scene (support/defects.ts). */
export const DEFECTS = ['opacity-5%', 'fibres-half-voxel', 'ray-ignores-fibres', 'half-texel-shift', 'reversed-slices', 'slice-off-by-one', 'tile-bleed'] as const;
export type DefectName = (typeof DEFECTS)[number];

const NO_FIBRES = 'no fibres in the scene: nothing to move';
const NO_VOLUME = 'no volume in the scene: no opacity, no samples';
const NO_GEOMETRY = 'no fibres or meshes in the volume: nothing for the ray to stop at';
const NO_VOLUME_TO_STOP = 'no volume in the scene: no ray to stop';
const UNIFORM_BORDER =
  "every slice's border voxels hold the same value (0 outside the synthetic ellipsoid), so a sample that reads across a tile's edge reads that value again (edge-volume shows the bleed)";

/**
 * Where a defect is NOT caught, and why (by defect, then comparison key). Every defect is injected into
 * every scene's reference; it must be caught exactly where it is not listed here (a stale entry, a
 * listed defect that is caught, fails too). All of them change nothing in the listed scenes: the
 * scene lacks what the defect breaks.
 */
export const UNCAUGHT_DEFECTS: Partial<Record<DefectName, Record<string, string>>> = {
  'opacity-5%': {
    'fibres-only': NO_VOLUME,
    network: NO_VOLUME,
    'fsaverage-pial-curv': NO_VOLUME,
    'fsaverage-pial': NO_VOLUME,
  },
  'fibres-half-voxel': {
    'uint8-front': NO_FIBRES,
    'int16-oblique-camera': NO_FIBRES,
    'float32-rotated-mirrored-affine': NO_FIBRES,
    'camera-inside-volume': NO_FIBRES,
    'nan-inf-voxels': NO_FIBRES,
    'opaque-surface': NO_FIBRES,
    network: NO_FIBRES,
    'fsaverage-pial-curv': NO_FIBRES,
    'fsaverage-pial': NO_FIBRES,
    'mni2mm-pial-curv-network': NO_FIBRES,
    'mni2mm-translucent-pial': NO_FIBRES,
  },
  'ray-ignores-fibres': {
    'uint8-front': NO_GEOMETRY,
    'int16-oblique-camera': NO_GEOMETRY,
    'float32-rotated-mirrored-affine': NO_GEOMETRY,
    'camera-inside-volume': NO_GEOMETRY,
    'nan-inf-voxels': NO_GEOMETRY,
    'fibres-only': NO_VOLUME_TO_STOP,
    network: NO_VOLUME_TO_STOP,
    'fsaverage-pial-curv': NO_VOLUME_TO_STOP,
    'fsaverage-pial': NO_VOLUME_TO_STOP,
  },
  'half-texel-shift': { 'fibres-only': NO_VOLUME, network: NO_VOLUME, 'fsaverage-pial-curv': NO_VOLUME, 'fsaverage-pial': NO_VOLUME },
  'reversed-slices': { 'fibres-only': NO_VOLUME, network: NO_VOLUME, 'fsaverage-pial-curv': NO_VOLUME, 'fsaverage-pial': NO_VOLUME },
  'slice-off-by-one': { 'fibres-only': NO_VOLUME, network: NO_VOLUME, 'fsaverage-pial-curv': NO_VOLUME, 'fsaverage-pial': NO_VOLUME },
  'tile-bleed': {
    'uint8-front': UNIFORM_BORDER,
    'int16-oblique-camera': UNIFORM_BORDER,
    'float32-rotated-mirrored-affine': UNIFORM_BORDER,
    'camera-inside-volume': UNIFORM_BORDER,
    'nan-inf-voxels': "every slice's border voxels hold the lowest value, 0.25: reading across a tile's edge reads it again",
    'fibres-in-translucent-volume': UNIFORM_BORDER,
    'fibres-in-opaque-volume': UNIFORM_BORDER,
  },
};
