#version 300 es
#define ATTRIBUTE in
#define VARYING out
#include "mesh-vert-main.glsl"
