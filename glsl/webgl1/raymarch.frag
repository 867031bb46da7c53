// WebGL1 ray caster (GLSL ES 1.00): trilinear samples of the 2D mosaic.
#include "../precision.glsl"

uniform sampler2D u_mosaic;
varying vec4 v_nearH;
varying vec4 v_farH;

#define TEXTURE2D texture2D
#define FRAG_COLOUR gl_FragColor

#include "../mosaic.glsl"

#ifdef BVV_RGB_VOLUME
// A colour volume's RGBA mosaic: the sample's texel is kept for its colour, A is the intensity.
#include "../colour-volume.glsl"
vec4 volumeTexel;
float sampleVolume(vec3 p) {
  volumeTexel = sampleMosaicTexel(p);
  return volumeTexel.a;
}
#else
float sampleVolume(vec3 p) {
  return sampleMosaic(p);
}
#endif

#ifdef BVV_OVERLAYS
#include "overlay.glsl"
#endif

#include "../raymarch-main.glsl"
