// One overlay's colour at a sample (both resample shaders; src/volume/overlay-style.ts is the same
// rule on the CPU), premultiplied by its opacity. A scalar overlay is coloured by the sign of its value:
// colormap at or above the threshold, negative-colormap at or below minus the threshold, the magnitude
// along the map from range lo to hi; a value within `zeroBand` of 0 is no value. A label's entry of
// the colour table gives its colour and alpha. The including file includes colormap.glsl.
uniform float u_threshold;        // magnitude
uniform vec2 u_rangeMagnitude;    // magnitudes at the ends of the maps
uniform float u_positiveRow;      // colour-map rows; -1: not drawn
uniform float u_negativeRow;
uniform float u_opacity;

vec4 scalarOverlayColour(float value, float zeroBand) {
  float magnitude = abs(value);
  if (magnitude <= zeroBand || magnitude < u_threshold) return vec4(0.0);
  float row = value > 0.0 ? u_positiveRow : u_negativeRow;
  if (row < 0.0) return vec4(0.0);
  float span = u_rangeMagnitude.y - u_rangeMagnitude.x;
  float t = span > 0.0 ? (magnitude - u_rangeMagnitude.x) / span : 1.0;
  return vec4(colormapLookup(row, t) * u_opacity, u_opacity);
}

vec4 labelOverlayColour(vec4 entry) {
  float a = entry.a * u_opacity;
  return vec4(entry.rgb * a, a);
}
