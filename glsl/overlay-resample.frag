#version 300 es
// One overlay resampled into one layer of the base volume's grid (src/render/overlay-pass.ts): each
// fragment is a base voxel centre, carried into the overlay's texture space by the two affines. A
// scalar overlay is sampled trilinearly and coloured as overlay-colour.glsl says; a label overlay
// (u_labels) is sampled at the nearest voxel (the texture is NEAREST-filtered) and coloured by its
// colour table, label 0 and labels not in the table drawn as nothing. The output is premultiplied by
// the overlay's opacity; blending (ONE, ONE_MINUS_SRC_ALPHA) lays the overlays over each other in
// document order. A colour overlay (u_rgb: RGB24, vectors) gives its own interpolated colour, its
// largest channel as its coverage. webgl1/overlay-resample.frag is the same from mosaics.
precision highp float;
precision highp int;
precision highp sampler3D;
#define TEXTURE2D texture

uniform sampler3D u_values;
uniform sampler2D u_lut;          // RGBA8 colour per label, label l at (l % width, l / width)
uniform mat4 u_baseToOverlay;     // base texture space -> overlay texture space
uniform vec3 u_baseTexels;        // the base grid's size in voxels
uniform float u_layer;            // the base grid's k of this draw
uniform vec2 u_texelToValue;      // value = texel * x + y (scl_slope, scl_inter)
uniform bool u_labels;
uniform bool u_rgb;               // a colour overlay: RGBA8, its own colours, the largest channel its coverage
uniform int u_lutWidth;
uniform int u_lutSize;            // labels 0 .. u_lutSize - 1 have a texel
out vec4 o_colour;

#include "colormap.glsl"
#include "overlay-colour.glsl"

void main() {
  vec3 p = vec3(gl_FragCoord.xy, u_layer + 0.5) / u_baseTexels;
  vec3 q = (u_baseToOverlay * vec4(p, 1.0)).xyz;
  o_colour = vec4(0.0);
  if (any(lessThan(q, vec3(0.0))) || any(greaterThan(q, vec3(1.0)))) return;
  if (u_rgb) {
    o_colour = texture(u_values, q) * u_opacity;
    return;
  }
  float value = texture(u_values, q).r * u_texelToValue.x + u_texelToValue.y;
  if (u_labels) {
    int label = int(floor(value + 0.5));
    if (label <= 0 || label >= u_lutSize) return;
    o_colour = labelOverlayColour(texelFetch(u_lut, ivec2(label % u_lutWidth, label / u_lutWidth), 0));
    return;
  }
  o_colour = scalarOverlayColour(value, 0.0);
}
