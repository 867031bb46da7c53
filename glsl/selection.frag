#version 300 es
// The mask of the regions' selection: every channel 1 where a point lands (colorMask picks the
// region's channel; src/render/selection-pass.ts).
precision mediump float;
out vec4 fragColour;

void main() {
  fragColour = vec4(1.0);
}
