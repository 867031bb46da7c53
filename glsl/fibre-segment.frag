#version 300 es
precision highp float;
#define VARYING in
#define TEXTURE2D texture
#define FRAG_COLOUR o_colour
#define FRAG_DEPTH gl_FragDepth
out vec4 o_colour;
#include "fibre-segment-frag-main.glsl"
