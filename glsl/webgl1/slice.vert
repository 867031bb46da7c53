#define ATTRIBUTE attribute
#define VARYING varying
#include "../slice-vert-main.glsl"
