#version 300 es
#ifdef BVV_PULL
// The segment's vertices come from textures (fibre-segment-main.glsl, pullSegment): plain globals.
#define ATTRIBUTE
#else
#define ATTRIBUTE in
#endif
#define VARYING out
#include "fibre-segment-main.glsl"
