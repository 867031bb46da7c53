#version 300 es
// The paper's ray caster (equations 1-4), stopped by early termination, the cube's exit or the
// depth of the geometry drawn before it; what the ray did not cover shows that geometry.
precision highp float;
precision highp sampler3D;

uniform sampler2D u_exitTexture;     // back faces: exit point (texture space), alpha = covered
uniform sampler2D u_geometryColour;  // fibres' colour, premultiplied, alpha = covered
uniform sampler2D u_geometryDepth;   // fibres' window depth, 1 = none
uniform sampler3D u_volume;
uniform mat4 u_clipToTexture;        // inverse of texture -> clip
uniform mat3 u_textureToMm;          // linear part of texture -> world (mm)
uniform vec2 u_viewportPx;
uniform vec3 u_background;
uniform bool u_hasVolume;
uniform float u_stepMm;              // sample spacing: longest cube edge / steps
uniform float u_opacity;             // Of
uniform float u_light;               // Lf
uniform float u_steps;               // s
uniform int u_maxSamples;
uniform vec2 u_texelToIntensity;     // windowed intensity = texel * x + y, then clamped to 0..1

out vec4 o_colour;

#include "ray.glsl"

void main() {
  vec2 uv = gl_FragCoord.xy / u_viewportPx;
  vec4 geometry = texture(u_geometryColour, uv);
  vec3 behind = geometry.rgb + (1.0 - geometry.a) * u_background;
  vec4 exitPoint = texture(u_exitTexture, uv);
  if (!u_hasVolume || exitPoint.a < 0.5) {
    o_colour = vec4(behind, 1.0);
    return;
  }
  vec2 ndc = uv * 2.0 - 1.0;
  Ray ray = rayToExit(u_clipToTexture, ndc, exitPoint.xyz);
  float sEnd = geometryStop(u_clipToTexture, ndc, ray, texture(u_geometryDepth, uv).r);
  float rayMm = length(u_textureToMm * ray.direction);
  float ds = u_stepMm / max(rayMm, 1e-6);
  float sampleAlpha = u_opacity / u_steps;

  vec4 accumulated = vec4(0.0);
  for (int k = 0; k < u_maxSamples; k++) {
    float s = ray.sEnter + float(k) * ds;
    if (s >= sEnd) break;
    float v = clamp(texture(u_volume, ray.origin + s * ray.direction).r * u_texelToIntensity.x + u_texelToIntensity.y, 0.0, 1.0);
    float sa = v * sampleAlpha;                       // (1) Sa = Va * Of / s
    vec3 srgb = vec3(v) * sa * u_light;               // (2) Srgb = Vrgb * Sa * Lf
    accumulated.rgb += (1.0 - accumulated.a) * srgb;  // (3)
    accumulated.a += sa;                              // (4)
    if (accumulated.a >= 1.0) break;
  }
  float covered = min(accumulated.a, 1.0);
  o_colour = vec4(min(accumulated.rgb + (1.0 - covered) * behind, vec3(1.0)), 1.0);
}
