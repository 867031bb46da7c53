// Slice planes (GLSL ES 1.00 and 3.00; the including file defines TEXTURE2D, FRAG_COLOUR, VARYING and
// `float sampleVolume(vec3 p)`): the volume sampled trilinearly where the plane crosses its cube, in
// the volume's own grid (the plane is axis-aligned in RAS+ mm, the grid may be oblique), under the
// same window as the ray caster; outside the cube nothing is drawn. The crosshair (u_solid) is one
// colour. Opaque planes go into the geometry target, so the raymarch stops at them; translucent
// ones are depth-peeled like translucent surfaces.
uniform mat4 u_worldToTexture;
uniform vec2 u_texelToIntensity;  // windowed intensity = texel * x + y, then clamped to 0..1
uniform float u_opacity;
uniform bool u_solid;
uniform vec3 u_solidColour;
uniform bool u_colormapped;       // the volume's `colormap` is not grey
uniform float u_volumeColormapRow;
uniform bool u_hasOverlays;
VARYING vec3 v_world;

#include "colormap.glsl"
#include "depth-packing.glsl"
#include "peel.glsl"
#include "cut.glsl"

void main() {
  if (cutAway(v_world)) discard;
  vec3 colour = u_solidColour;
  if (!u_solid) {
    vec3 p = (u_worldToTexture * vec4(v_world, 1.0)).xyz;
    if (any(lessThan(p, vec3(0.0))) || any(greaterThan(p, vec3(1.0)))) discard;
    float v = clamp(sampleVolume(p) * u_texelToIntensity.x + u_texelToIntensity.y, 0.0, 1.0);
    colour = u_colormapped ? colormapLookup(u_volumeColormapRow, v) : vec3(v);
#ifdef BVV_COLOUR_VOLUMES
    if (u_rgbVolume) colour = hueOf(volumeTexel.rgb) * v;
#endif
#ifdef BVV_OVERLAY_TEXTURE
    if (u_hasOverlays) colour = overlaid(colour, p);
#endif
  }
  if (peeledAway(gl_FragCoord.z)) discard;
  // The packed-depth pass writes its depth and returns; a WebGL2 peel writes it beside the colour.
  WRITE_PACKED_DEPTH(gl_FragCoord.z);
  FRAG_COLOUR = vec4(colour * u_opacity, u_opacity);
}
