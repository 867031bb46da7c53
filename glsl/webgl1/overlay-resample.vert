// One full-screen triangle per tile of the overlay colour mosaic (src/render/overlay-mosaic.ts).
attribute vec2 a_ndc;

void main() {
  gl_Position = vec4(a_ndc, 0.0, 1.0);
}
