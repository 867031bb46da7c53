#define ATTRIBUTE attribute
#define VARYING varying
#include "../mesh-vert-main.glsl"
