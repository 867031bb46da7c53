// Mesh fragment shader body (GLSL ES 1.00 and 3.00; the including file defines TEXTURE2D, FRAG_COLOUR
// and VARYING). Two-sided headlight shading; optional overlay colour map on the scalar; depth peeling
// for translucent surfaces: keep only fragments behind the previous layer and in front of the
// opaque geometry.
VARYING vec3 v_normal;
VARYING vec3 v_toEye;
VARYING vec4 v_colour;
VARYING float v_scalar;
VARYING vec3 v_world;
uniform float u_opacity;
uniform bool u_overlay;
uniform vec2 u_overlayRange;      // scalar at the start and end of the colour map (may be reversed)
uniform float u_overlayThreshold; // |scalar| below this keeps the base colour
uniform float u_colormapRow;
uniform vec2 u_colormapSpan;      // the part of the map used (the curvature grey: 25 % to 90 %)

#include "depth-packing.glsl"
#include "peel.glsl"
#include "colormap.glsl"
#include "cut.glsl"

/** Ambient share of the headlight, so faces seen edge-on stay visible. */
const float AMBIENT = 0.3;

void main() {
  if (cutAway(v_world) || peeledAway(gl_FragCoord.z)) discard;
  // The packed-depth pass writes its depth and returns; a WebGL2 peel writes it beside the colour.
  WRITE_PACKED_DEPTH(gl_FragCoord.z);
  vec3 base = v_colour.rgb;
  if (u_overlay && abs(v_scalar) >= u_overlayThreshold) {
    float span = u_overlayRange.y - u_overlayRange.x;
    float t = clamp((v_scalar - u_overlayRange.x) / (abs(span) > 1e-9 ? span : 1e-9), 0.0, 1.0);
    base = colormapLookup(u_colormapRow, mix(u_colormapSpan.x, u_colormapSpan.y, t));
  }
  float facing = abs(dot(normalize(v_normal), normalize(v_toEye)));
  vec3 lit = base * (AMBIENT + (1.0 - AMBIENT) * facing);
  FRAG_COLOUR = vec4(lit * u_opacity, u_opacity);
}
