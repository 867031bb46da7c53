// The colour-map lookup texture (src/colour/colormaps.ts): COLORMAP_TEXELS texels per map, one row
// per map. Nearest texel, as colormapTexel() on the CPU. The including file defines TEXTURE2D.
uniform sampler2D u_colormaps;
uniform float u_colormapCount;       // rows of the texture

vec3 colormapLookup(float row, float t) {
  float k = floor(clamp(t, 0.0, 1.0) * 255.0 + 0.5);
  return TEXTURE2D(u_colormaps, vec2((k + 0.5) / 256.0, (row + 0.5) / u_colormapCount)).rgb;
}
