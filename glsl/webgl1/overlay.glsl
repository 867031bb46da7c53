// Vrgb under the overlay volumes (WebGL1): their colour, resampled into a grid over the base volume's
// cube and laid over each other (overlay-resample.frag), kept in an RGBA mosaic and premultiplied by
// their opacity, replaces that share of the base colour. Sampled trilinearly at the same texture point
// as the base volume. The including file includes ../mosaic-sampling.glsl (through ../mosaic.glsl).
uniform sampler2D u_overlayMosaic;
uniform vec3 u_overlayTexels;      // the colour mosaic's tiles (its grid), columns, size (MosaicLayout)
uniform float u_overlayColumns;
uniform vec2 u_overlayMosaicTexels;

vec3 overlaid(vec3 base, vec3 p) {
  vec4 o = mosaicTrilinear(u_overlayMosaic, u_overlayTexels, u_overlayColumns, u_overlayMosaicTexels, vec3(1.0), p);
  return base * (1.0 - o.a) + o.rgb;
}
