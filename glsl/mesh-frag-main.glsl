// Mesh fragment shader body (GLSL ES 1.00 and 3.00; the including file defines TEXTURE2D, FRAG_COLOUR
// and VARYING). Two-sided headlight shading; optional overlay colour map on the scalar; depth peeling
// for translucent surfaces: keep only fragments behind the previous layer and in front of the
// opaque geometry.
VARYING vec3 v_normal;
VARYING vec3 v_toEye;
VARYING vec4 v_colour;
VARYING float v_scalar;
uniform float u_opacity;
uniform bool u_overlay;
uniform vec2 u_overlayRange;      // scalar at the start and end of the colour map (may be reversed)
uniform float u_overlayThreshold; // |scalar| below this keeps the base colour
uniform int u_colormap;           // 0 grey, 1 red-blue, 2 hot
uniform bool u_peel;
uniform bool u_hasPrevious;        // false for the first layer: nothing in front
uniform sampler2D u_previousDepth; // the layer in front
uniform sampler2D u_opaqueDepth;   // fibres and opaque meshes
uniform bool u_previousPacked;     // the layer in front holds packed RGBA8 depth
uniform bool u_opaquePacked;       // the opaque depth is packed RGBA8 (no depth textures)
uniform vec2 u_targetPx;

#include "depth-packing.glsl"

/** Ambient share of the headlight, so faces seen edge-on stay visible. */
const float AMBIENT = 0.3;
/** Peeled depths must differ by this much to count as a new layer (packed depth keeps 24 bits). */
const float PEEL_EPSILON = 2.0e-7;

vec3 colormap(float t) {
  t = clamp(t, 0.0, 1.0);
  if (u_colormap == 1) return t < 0.5 ? mix(vec3(0.15, 0.3, 0.9), vec3(0.95), t * 2.0) : mix(vec3(0.95), vec3(0.9, 0.15, 0.1), t * 2.0 - 1.0);
  if (u_colormap == 2) return clamp(vec3(t * 3.0, t * 3.0 - 1.0, t * 3.0 - 2.0), 0.0, 1.0);
  return vec3(mix(0.25, 0.9, t));
}

void main() {
  if (u_peel) {
    vec2 uv = gl_FragCoord.xy / u_targetPx;
    float previous = u_hasPrevious ? depthFromTexel(TEXTURE2D(u_previousDepth, uv), u_previousPacked) : 0.0;
    if (gl_FragCoord.z <= previous + PEEL_EPSILON) discard;
    if (gl_FragCoord.z >= depthFromTexel(TEXTURE2D(u_opaqueDepth, uv), u_opaquePacked)) discard;
  }
#ifdef BVV_PACK_DEPTH
  // The second draw of a packed-depth target: its window depth instead of its colour.
  FRAG_COLOUR = packDepth(gl_FragCoord.z);
  return;
#endif
  vec3 base = v_colour.rgb;
  if (u_overlay && abs(v_scalar) >= u_overlayThreshold) {
    float span = u_overlayRange.y - u_overlayRange.x;
    base = colormap((v_scalar - u_overlayRange.x) / (abs(span) > 1e-9 ? span : 1e-9));
  }
  float facing = abs(dot(normalize(v_normal), normalize(v_toEye)));
  vec3 lit = base * (AMBIENT + (1.0 - AMBIENT) * facing);
  FRAG_COLOUR = vec4(lit * u_opacity, u_opacity);
}
