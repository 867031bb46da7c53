// Back faces only: the ray's exit point (texture space); alpha 1 marks "the cube is here".
#include "../precision.glsl"
varying vec3 v_texCoord;

void main() {
  gl_FragColor = vec4(v_texCoord, 1.0);
}
