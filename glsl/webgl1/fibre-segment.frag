// BVV_FRAG_DEPTH: the device has EXT_frag_depth (enabled before this compiles).
#ifdef BVV_FRAG_DEPTH
#extension GL_EXT_frag_depth : enable
#define FRAG_DEPTH gl_FragDepthEXT
#endif
#include "../precision.glsl"
#define VARYING varying
#define TEXTURE2D texture2D
#define FRAG_COLOUR gl_FragColor
#include "../fibre-segment-frag-main.glsl"
