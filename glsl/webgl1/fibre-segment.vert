#define ATTRIBUTE attribute
#define VARYING varying
#include "../fibre-segment-main.glsl"
