#version 300 es
// Back faces only: writes the ray's exit point (texture space); alpha 1 marks "the cube is here".
precision highp float;
in vec3 v_texCoord;
out vec4 o_exit;

void main() {
  o_exit = vec4(v_texCoord, 1.0);
}
