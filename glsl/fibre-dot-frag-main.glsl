// Fragment shader body of endpoint dots (glsl/fibre-dot-main.glsl; GLSL ES 1.00 and 3.00: the
// including file defines TEXTURE2D, FRAG_COLOUR, VARYING, and FRAG_DEPTH where the fragment depth
// can be written): the point sprite's disc shaded as the front of a sphere, its depth the sphere's
// (without FRAG_DEPTH, the centre's). With BVV_PACK_DEPTH it writes the packed window depth instead.
uniform mat4 u_viewToClip;
VARYING vec3 v_colour;
VARYING float v_scalar;
VARYING vec4 v_centreView;
VARYING float v_dim;

#include "depth-packing.glsl"
#include "peel.glsl"
#include "colormap.glsl"
#include "fibre-colour.glsl"
#include "cut.glsl"

void main() {
  // gl_PointCoord runs down the sprite; view y runs up.
  vec2 disc = vec2(2.0 * gl_PointCoord.x - 1.0, 1.0 - 2.0 * gl_PointCoord.y);
  float r2 = dot(disc, disc);
  if (r2 > 1.0) discard;
  vec3 normal = vec3(disc, sqrt(1.0 - r2));
  vec3 surface = v_centreView.xyz + v_centreView.w * normal;
  if (cutAwayView(surface)) discard;
  vec4 clip = u_viewToClip * vec4(surface, 1.0);
  float depth = dimmedDepth(0.5 * clip.z / clip.w + 0.5, v_dim);
#ifdef FRAG_DEPTH
  FRAG_DEPTH = depth;
#else
  depth = gl_FragCoord.z;
#endif
  if (thresholdedAway(v_scalar)) discard;
  if (peeledAway(depth)) discard;
  // The packed-depth pass writes its depth and returns; a WebGL2 peel writes it beside the colour.
  WRITE_PACKED_DEPTH(depth);
  FRAG_COLOUR = fibreOutput(litSurface(dimmedColour(fibreColour(v_colour, v_scalar), v_dim), normal, -surface));
}
