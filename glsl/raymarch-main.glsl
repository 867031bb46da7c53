// The paper's ray caster (equations 1-4), shared by the WebGL2 and WebGL1 fragment shaders. The
// including file defines TEXTURE2D, FRAG_COLOUR, BVV_MAX_SAMPLES and `float sampleVolume(vec3 p)`
// (a 3D texture or the mosaic), and declares the varyings v_nearH / v_farH: the pixel ray's near
// and far points in texture space, homogeneous, from the vertex shader.
//
// A ray stops at early termination (A_a >= 1), at the cube's exit, or at the depth of the geometry
// drawn before it; what the ray did not cover shows that geometry, then the background.

uniform sampler2D u_exitTexture;     // back faces: exit point (texture space), alpha = covered
uniform sampler2D u_geometryColour;  // fibres' colour, alpha = covered
uniform sampler2D u_geometryDepth;   // fibres' window depth: a depth texture, or packed RGBA8
uniform vec2 u_targetPx;          // size of the exit and geometry targets (they grow to the largest viewer)
uniform vec3 u_background;
uniform bool u_hasVolume;
uniform bool u_exitFromTexture;      // false: the exit point comes from the slab test (no float targets)
uniform bool u_packedDepth;          // true: u_geometryDepth holds packDepth() values
uniform mat3 u_textureToMm;          // linear part of texture -> world (mm)
uniform float u_stepMm;              // sample spacing: longest cube edge / steps
uniform float u_opacity;             // Of
uniform float u_light;               // Lf
uniform float u_steps;               // s
uniform int u_maxSamples;
uniform vec2 u_texelToIntensity;     // windowed intensity = texel * x + y, then clamped to 0..1

#include "ray.glsl"
#include "depth-packing.glsl"

void main() {
  vec2 uv = gl_FragCoord.xy / u_targetPx;
  vec4 geometry = TEXTURE2D(u_geometryColour, uv);
  vec3 behind = geometry.rgb + (1.0 - geometry.a) * u_background;
  FRAG_COLOUR = vec4(behind, 1.0);
  if (!u_hasVolume) return;

  vec3 nearPoint = v_nearH.xyz / v_nearH.w;
  vec3 farPoint = v_farH.xyz / v_farH.w;
  Ray ray;
  if (u_exitFromTexture) {
    vec4 exitPoint = TEXTURE2D(u_exitTexture, uv);
    if (exitPoint.a < 0.5) return;
    ray = rayBetween(nearPoint, exitPoint.xyz);
  } else {
    vec2 span = slabSpan(nearPoint, farPoint - nearPoint);
    if (span.y <= span.x) return;
    ray = rayBetween(nearPoint, nearPoint + span.y * (farPoint - nearPoint));
  }
  vec4 depthSample = TEXTURE2D(u_geometryDepth, uv);
  float windowDepth = u_packedDepth ? (depthSample.a > 0.5 ? unpackDepth(depthSample) : 1.0) : depthSample.r;
  float sEnd = 1.0;
  if (windowDepth < 1.0) {
    // The homogeneous point is linear in window depth along the pixel ray.
    vec4 hitH = mix(v_nearH, v_farH, windowDepth);
    sEnd = rayParameter(ray, hitH.xyz / hitH.w);
  }
  float rayMm = length(u_textureToMm * ray.direction);
  float ds = u_stepMm / max(rayMm, 1e-6);
  float sampleAlpha = u_opacity / u_steps;

  vec4 accumulated = vec4(0.0);
  for (int k = 0; k < BVV_MAX_SAMPLES; k++) {
    float s = ray.sEnter + float(k) * ds;
    if (k >= u_maxSamples || s >= sEnd) break;
    float v = clamp(sampleVolume(ray.origin + s * ray.direction) * u_texelToIntensity.x + u_texelToIntensity.y, 0.0, 1.0);
    float sa = v * sampleAlpha;                       // (1) Sa = Va * Of / s
    vec3 srgb = vec3(v) * sa * u_light;               // (2) Srgb = Vrgb * Sa * Lf
    accumulated.rgb += (1.0 - accumulated.a) * srgb;  // (3)
    accumulated.a += sa;                              // (4)
    if (accumulated.a >= 1.0) break;
  }
  float covered = min(accumulated.a, 1.0);
  FRAG_COLOUR = vec4(min(accumulated.rgb + (1.0 - covered) * behind, vec3(1.0)), 1.0);
}
