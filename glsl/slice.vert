#version 300 es
#define ATTRIBUTE in
#define VARYING out
#include "slice-vert-main.glsl"
