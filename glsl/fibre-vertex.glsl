// What every fibre shape's vertex shader shares (lines, wide lines and tubes, endpoint dots): the
// packed vertex (16-bit position inside the tracts' box, the tract's length, a colour and flags), the
// layer's transform and offset, the minimum length, and the colour modes computed per vertex.
uniform mat4 u_tractsToWorld;     // the layer's transform (identity by default), RAS+ mm
uniform vec3 u_boxMinMm;
uniform vec3 u_boxSizeMm;
uniform float u_maxLengthMm;
uniform float u_minTractLengthMm;
uniform vec3 u_tractOffsetMm;
uniform mediump int u_colourMode; // 0 baked colour, 1 one colour, 2 local direction, 3 scalar (the same precision in both stages)
uniform vec3 u_uniformColour;

uniform bool u_dimUnselected;     // tracts the regions do not select: drawn dimmed (true) or not at all

/** True when a vertex of a tract the regions do not select (`selected` 0) is culled: unless such tracts are dimmed. */
bool unselectedAway(float selected) {
  return selected < 0.5 && !u_dimUnselected;
}

/** 1 where the vertex's tract is drawn dimmed (not selected), else 0. */
float dimOf(float selected) {
  return selected < 0.5 ? 1.0 : 0.0;
}

#include "dimmed-depth.glsl"

/** A dimmed vertex's clip position moved to DIMMED_WINDOW_DEPTH (x, y unchanged); others as they are. */
vec4 dimmedClip(vec4 clip, float dim) {
  return dim > 0.5 ? vec4(clip.xy, (2.0 * DIMMED_WINDOW_DEPTH - 1.0) * clip.w, clip.w) : clip;
}

/** Clip position of a culled vertex: outside the clip volume, so its primitive is dropped. */
const vec4 CULLED = vec4(2.0, 2.0, 2.0, 1.0);

vec3 tractMm(vec4 quantised) {
  return u_boxMinMm + quantised.xyz * u_boxSizeMm;
}

/** A packed vertex in world RAS+ mm: transformed, then offset. */
vec3 worldMm(vec4 quantised) {
  vec4 world = u_tractsToWorld * vec4(tractMm(quantised), 1.0);
  return world.xyz / world.w + u_tractOffsetMm;
}

/** The vertex flags (1 first point, 2 last point of its tract) from the colour attribute's alpha. */
float vertexFlags(vec4 colourFlags) {
  return floor(colourFlags.a * 255.0 + 0.5);
}

bool firstPoint(float flags) {
  return mod(flags, 2.0) > 0.5;
}

bool lastPoint(float flags) {
  return flags > 1.5;
}

/** True when the vertex's tract is shorter than the minimum length (every vertex of it is culled). */
bool tooShort(vec4 positionLength) {
  return positionLength.w * u_maxLengthMm < u_minTractLengthMm;
}

/** The tract's direction at a vertex, in world axes, from its neighbours (one-sided at the ends). */
vec3 tangentAt(vec4 previous, vec4 here, vec4 next, float flags) {
  vec3 at = tractMm(here);
  vec3 along = firstPoint(flags) ? tractMm(next) - at : lastPoint(flags) ? at - tractMm(previous) : tractMm(next) - tractMm(previous);
  return mat3(u_tractsToWorld) * along;
}

/** The colour before light of the colour modes decided per vertex (a scalar mode is coloured per fragment). */
vec3 vertexColour(vec3 baked, vec3 tangent) {
  if (u_colourMode == 1) return u_uniformColour;
  if (u_colourMode == 2) return abs(normalize(tangent + vec3(1e-20)));
  return baked;
}

/** vertexColour at a vertex, the tangent from its neighbours computed only for the local colour mode. */
vec3 vertexColourAt(vec3 baked, vec4 previous, vec4 here, vec4 next, float flags) {
  return vertexColour(baked, u_colourMode == 2 ? tangentAt(previous, here, next, flags) : vec3(0.0));
}
