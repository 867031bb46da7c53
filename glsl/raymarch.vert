#version 300 es
#define ATTRIBUTE in
#define VARYING out
#include "raymarch-vert-main.glsl"
