#version 300 es
// Colour cube: each vertex carries its own texture coordinate (the paper's colour = position).
in vec3 a_texCoord;
uniform mat4 u_textureToClip;
out vec3 v_texCoord;

void main() {
  v_texCoord = a_texCoord;
  gl_Position = u_textureToClip * vec4(a_texCoord, 1.0);
}
