// WebGL1 slices: trilinear samples of the 2D mosaic.
#include "../precision.glsl"
#define VARYING varying
#define TEXTURE2D texture2D
#define FRAG_COLOUR gl_FragColor
uniform sampler2D u_mosaic;
#include "../mosaic.glsl"

// A colour volume (an RGBA mosaic: R, G, B, and their largest in A as the intensity): its texel is kept for the colour.
#define BVV_COLOUR_VOLUMES 1
uniform bool u_rgbVolume;
#include "../colour-volume.glsl"
vec4 volumeTexel;

float sampleVolume(vec3 p) {
  volumeTexel = sampleMosaicTexel(p);
  return u_rgbVolume ? volumeTexel.a : volumeTexel.r;
}

// The overlay volumes' colour (src/render/overlay-mosaic.ts); u_hasOverlays false: none this frame.
#define BVV_OVERLAY_TEXTURE 1
#include "overlay.glsl"

#include "../slice-frag-main.glsl"
