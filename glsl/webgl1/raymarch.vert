#define ATTRIBUTE attribute
#define VARYING varying
#include "../raymarch-vert-main.glsl"
