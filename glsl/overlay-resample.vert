#version 300 es
// One full-screen triangle per layer of the base volume's grid (src/render/overlay-pass.ts).
in vec2 a_ndc;

void main() {
  gl_Position = vec4(a_ndc, 0.0, 1.0);
}
