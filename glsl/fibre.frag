#version 300 es
precision mediump float;
in vec4 v_colour;
out vec4 o_colour;

void main() {
  o_colour = vec4(v_colour.rgb, 1.0);
}
