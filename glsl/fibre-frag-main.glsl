// Fibre fragment shader body for 1-pixel lines (GLSL ES 1.00 and 3.00; the including file defines
// TEXTURE2D, FRAG_COLOUR and VARYING). With BVV_PACK_DEPTH it writes the fragment's window depth
// packed into RGBA8 instead (targets without depth textures, peel layers).
VARYING vec3 v_colour;
VARYING float v_scalar;
VARYING vec3 v_tangent;
VARYING vec3 v_toEye;
VARYING vec3 v_world;
VARYING float v_dim;

#include "depth-packing.glsl"
#include "peel.glsl"
#include "colormap.glsl"
#include "fibre-colour.glsl"
#include "cut.glsl"

void main() {
  if (thresholdedAway(v_scalar) || cutAway(v_world)) discard;
  if (peeledAway(gl_FragCoord.z)) discard;
  // The packed-depth pass writes its depth and returns; a WebGL2 peel writes it beside the colour.
  WRITE_PACKED_DEPTH(gl_FragCoord.z);
  FRAG_COLOUR = fibreOutput(litAlongLine(dimmedColour(fibreColour(v_colour, v_scalar), v_dim), v_tangent, v_toEye));
}
