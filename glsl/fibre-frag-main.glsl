// Fibre fragment shader body (GLSL ES 1.00 and 3.00; the including file defines TEXTURE2D,
// FRAG_COLOUR and VARYING). Scalar colours through the colour map and the threshold, the illuminated-
// lines headlight, and depth peeling of translucent layers. With BVV_PACK_DEPTH it writes the
// fragment's window depth packed into RGBA8 instead (targets without depth textures, peel layers).
VARYING vec3 v_colour;
VARYING float v_scalar;
VARYING vec3 v_tangent;
VARYING vec3 v_toEye;
uniform mediump int u_colourMode; // 3: scalar through the colour map
uniform float u_colormapRow;
uniform vec2 u_scalarRange;       // scalar at the start and end of the map
uniform bool u_thresholded;
uniform vec2 u_threshold;         // scalars outside are not drawn
uniform bool u_lighting;
uniform float u_opacity;          // 1 for opaque layers; a translucent layer's colour is premultiplied

#include "depth-packing.glsl"
#include "peel.glsl"
#include "colormap.glsl"

/** Ambient share of the illuminated lines' headlight, so lines seen end-on stay visible. */
const float AMBIENT = 0.3;
/** The colour of a missing (NaN) scalar. */
const vec3 NO_VALUE = vec3(0.5);

void main() {
  // NOTE: v != v is the NaN test GLSL ES 1.00 allows (it has no isnan).
  bool missing = v_scalar != v_scalar;
  if (u_thresholded && (missing || v_scalar < u_threshold.x || v_scalar > u_threshold.y)) discard;
  if (peeledAway()) discard;
#ifdef BVV_PACK_DEPTH
  FRAG_COLOUR = packDepth(gl_FragCoord.z);
  return;
#endif
  vec3 colour = v_colour;
  if (u_colourMode == 3) {
    float span = u_scalarRange.y - u_scalarRange.x;
    colour = missing ? NO_VALUE : colormapLookup(u_colormapRow, (v_scalar - u_scalarRange.x) / (abs(span) > 1e-30 ? span : 1e-30));
  }
  if (u_lighting) {
    // Illuminated lines (Zöckler et al.): the diffuse term of a line lit along the view direction.
    vec3 t = normalize(v_tangent + vec3(1e-20));
    float along = dot(t, normalize(v_toEye));
    colour *= AMBIENT + (1.0 - AMBIENT) * sqrt(max(0.0, 1.0 - along * along));
  }
  FRAG_COLOUR = vec4(colour * u_opacity, u_opacity);
}
