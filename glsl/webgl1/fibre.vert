#define ATTRIBUTE attribute
#define VARYING varying
#include "../fibre-main.glsl"
