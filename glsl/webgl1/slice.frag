// WebGL1 slices: trilinear samples of the 2D mosaic.
#include "../precision.glsl"
#define VARYING varying
#define TEXTURE2D texture2D
#define FRAG_COLOUR gl_FragColor
uniform sampler2D u_mosaic;
#include "../mosaic.glsl"

float sampleVolume(vec3 p) {
  return sampleMosaic(p);
}

#include "../slice-frag-main.glsl"
