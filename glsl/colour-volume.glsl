// Colour volumes (RGB24, vectors; src/volume/colour-volume.ts): a sample's hue is its interpolated
// RGB at full brightness (its largest channel scaled to 1); the window applied to the interpolated
// largest channel (the texture's A) gives the brightness, as the grey value does for one-value volumes.
vec3 hueOf(vec3 rgb) {
  float m = max(max(rgb.r, rgb.g), rgb.b);
  return m > 0.0 ? rgb / m : vec3(0.0);
}
