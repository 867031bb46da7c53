// WebGL1 ray caster (GLSL ES 1.00): trilinear samples of the 2D mosaic.
#include "../precision.glsl"

uniform sampler2D u_mosaic;
varying vec4 v_nearH;
varying vec4 v_farH;

#define TEXTURE2D texture2D
#define FRAG_COLOUR gl_FragColor

#include "../mosaic.glsl"

float sampleVolume(vec3 p) {
  return sampleMosaic(p);
}

#include "../raymarch-main.glsl"
