// The one place that says how close a GPU image must be to its reference.
//
// Why these numbers: GPU and CPU differ by texture-filter weight precision, float32 vs float64 ray
// set-up and 8-bit output rounding. Measured on SwiftShader (Chromium 156) the volume scenes differ
// by at most 1 level of 255 and a mean under 0.03; fibre scenes add up to 6 pixels where the two
// line rasterisers pick a different pixel at a segment's end. A defect moves whole regions or a
// whole fibre: a half-texel shift, reversed or off-by-one slices and a ray that ignores the
// fibres' depth each exceed these limits (raycast.test.ts injects each into the reference).

/** A pixel "differs" when one of its channels is off by more than this (levels of 255). */
export const PIXEL_TOLERANCE = 8;
/** Mean absolute channel difference allowed over the whole image (levels of 255). */
export const MEAN_TOLERANCE = 0.5;
/** Share of pixels that may differ (line-end and silhouette pixels the two rasterisers decide differently): 32 of 128². */
export const OUTLIER_FRACTION = 0.002;
