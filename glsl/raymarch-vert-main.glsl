// Full-screen triangle (GLSL ES 1.00 and 3.00). The pixel ray's near and far points are computed
// here (vertex shaders always have highp) as homogeneous texture-space points: those are linear
// across the screen, so interpolation hands the fragment shader exact values even where it only
// has mediump.
ATTRIBUTE vec2 a_ndc;
uniform mat4 u_clipToTexture;
VARYING vec4 v_nearH;
VARYING vec4 v_farH;

void main() {
  v_nearH = u_clipToTexture * vec4(a_ndc, -1.0, 1.0);
  v_farH = u_clipToTexture * vec4(a_ndc, 1.0, 1.0);
  gl_Position = vec4(a_ndc, 0.0, 1.0);
}
