#version 300 es
// WebGL2 ray caster: trilinear samples of a 3D texture.
precision highp float;
precision highp sampler3D;

uniform sampler3D u_volume;
in vec4 v_nearH;
in vec4 v_farH;
out vec4 o_colour;

#define TEXTURE2D texture
#define FRAG_COLOUR o_colour

#ifdef BVV_RGB_VOLUME
// RGBA8: R, G, B and their largest in A (the intensity); the sample's texel is kept for its colour.
#include "colour-volume.glsl"
vec4 volumeTexel;
float sampleVolume(vec3 p) {
  volumeTexel = texture(u_volume, p);
  return volumeTexel.a;
}
#else
float sampleVolume(vec3 p) {
  return texture(u_volume, p).r;
}
#endif

#define BVV_BRICKS 1
uniform sampler3D u_bricks;

float brickDistance(vec3 cell) {
  return floor(texelFetch(u_bricks, ivec3(cell), 0).r * 255.0 + 0.5);
}

#ifdef BVV_OVERLAYS
#include "overlay.glsl"
#endif

#include "raymarch-main.glsl"
