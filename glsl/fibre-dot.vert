#version 300 es
#define ATTRIBUTE in
#define VARYING out
#include "fibre-dot-main.glsl"
