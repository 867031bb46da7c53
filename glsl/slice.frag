#version 300 es
// WebGL2 slices: trilinear samples of the volume's 3D texture.
precision highp float;
precision highp sampler3D;
#define VARYING in
#define TEXTURE2D texture
#define FRAG_COLOUR o_colour
#ifdef BVV_MRT_DEPTH
// Peel layers: colour, and the packed window depth (src/render/render-targets.ts, ColourDepthTargets).
layout(location = 0) out vec4 o_colour;
layout(location = 1) out vec4 o_packedDepth;
#define FRAG_PACKED_DEPTH o_packedDepth
#else
out vec4 o_colour;
#endif
uniform sampler3D u_volume;
// A colour volume (RGBA8: R, G, B, and their largest in A as the intensity): its texel is kept for the colour.
#define BVV_COLOUR_VOLUMES 1
uniform bool u_rgbVolume;
#include "colour-volume.glsl"
vec4 volumeTexel;

float sampleVolume(vec3 p) {
  volumeTexel = texture(u_volume, p);
  return u_rgbVolume ? volumeTexel.a : volumeTexel.r;
}

// The overlay volumes' colour (src/render/overlay-pass.ts); u_hasOverlays false: none this frame.
#define BVV_OVERLAY_TEXTURE 1
#include "overlay.glsl"

#include "slice-frag-main.glsl"
