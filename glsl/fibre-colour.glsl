// What every fibre shape's fragment shader shares (lines, wide lines and tubes, endpoint dots): the
// scalar colour through the colour map, the threshold, the illuminated-lines headlight, the layer's
// opacity. The including file defines TEXTURE2D and includes colormap.glsl first.
uniform mediump int u_colourMode; // 3: scalar through the colour map (the same precision as the vertex stage)
uniform float u_colormapRow;
uniform vec2 u_scalarRange;       // scalar at the start and end of the map
uniform bool u_thresholded;
uniform vec2 u_threshold;         // scalars outside are not drawn
uniform bool u_lighting;
uniform float u_opacity;          // 1 for opaque layers; a translucent layer's colour is premultiplied

/** Ambient share of the headlight, so lines seen end-on stay visible. */
const float AMBIENT = 0.3;
/** The colour of a missing (NaN) scalar. */
const vec3 NO_VALUE = vec3(0.5);

// NOTE: v != v is the NaN test GLSL ES 1.00 allows (it has no isnan).
bool missingValue(float scalar) {
  return scalar != scalar;
}

// True when the threshold hides this scalar (a missing one too).
bool thresholdedAway(float scalar) {
  return u_thresholded && (missingValue(scalar) || scalar < u_threshold.x || scalar > u_threshold.y);
}

// The fragment's colour before light: the vertex colour, or the scalar through the colour map.
vec3 fibreColour(vec3 vertexColour, float scalar) {
  if (u_colourMode != 3) return vertexColour;
  if (missingValue(scalar)) return NO_VALUE;
  float span = u_scalarRange.y - u_scalarRange.x;
  return colormapLookup(u_colormapRow, (scalar - u_scalarRange.x) / (abs(span) > 1e-30 ? span : 1e-30));
}

// A tract the regions do not select, with unselected="dim": a dark grey that keeps a little of the colour's
// brightness, so the selected tracts stand out and the unselected still show the brain's shape.
vec3 dimmedColour(vec3 colour, float dim) {
  if (dim < 0.5) return colour;
  return vec3(0.12 + 0.18 * dot(colour, vec3(0.299, 0.587, 0.114)));
}

#include "dimmed-depth.glsl"

// The depth a fragment writes: a dimmed tract's is DIMMED_WINDOW_DEPTH.
float dimmedDepth(float depth, float dim) {
  return dim > 0.5 ? DIMMED_WINDOW_DEPTH : depth;
}

// Illuminated lines (Zöckler et al.): the diffuse term of a line lit along the view direction.
vec3 litAlongLine(vec3 colour, vec3 tangent, vec3 toEye) {
  if (!u_lighting) return colour;
  float along = dot(normalize(tangent + vec3(1e-20)), normalize(toEye));
  return colour * (AMBIENT + (1.0 - AMBIENT) * sqrt(max(0.0, 1.0 - along * along)));
}

// A surface lit by the headlight (tubes): the diffuse term of its normal.
vec3 litSurface(vec3 colour, vec3 normal, vec3 toEye) {
  if (!u_lighting) return colour;
  return colour * (AMBIENT + (1.0 - AMBIENT) * abs(dot(normalize(normal), normalize(toEye))));
}

// The output colour: premultiplied by the layer's opacity.
vec4 fibreOutput(vec3 colour) {
  return vec4(colour * u_opacity, u_opacity);
}
