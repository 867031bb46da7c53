#define ATTRIBUTE attribute
#define VARYING varying
#include "../fibre-dot-main.glsl"
