#version 300 es
precision highp float;
#define VARYING in
#define TEXTURE2D texture
#define FRAG_COLOUR o_colour
#define FRAG_DEPTH gl_FragDepth
#ifdef BVV_MRT_DEPTH
// Peel layers: colour, and the packed window depth (src/render/render-targets.ts, ColourDepthTargets).
layout(location = 0) out vec4 o_colour;
layout(location = 1) out vec4 o_packedDepth;
#define FRAG_PACKED_DEPTH o_packedDepth
#else
out vec4 o_colour;
#endif
#include "fibre-segment-frag-main.glsl"
