#define ATTRIBUTE attribute
#define VARYING varying
#include "../cube-main.glsl"
