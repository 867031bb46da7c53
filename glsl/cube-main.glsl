// Colour cube vertex shader body (GLSL ES 1.00 and 3.00): each vertex carries its own texture
// coordinate, the paper's colour = position.
ATTRIBUTE vec3 a_texCoord;
uniform mat4 u_textureToClip;
VARYING vec3 v_texCoord;

void main() {
  v_texCoord = a_texCoord;
  gl_Position = u_textureToClip * vec4(a_texCoord, 1.0);
}
