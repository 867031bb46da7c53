// Trilinear sampling of a volume packed into a 2D mosaic (WebGL1 has no 3D textures). Slice k is the
// tile at row floor(k / columns), column k mod columns; inside a tile, voxel (i, j) is texel (i, j).
// Samples are clamped half a texel inside their tile, so linear filtering never reads a neighbour
// tile: the same result as CLAMP_TO_EDGE on a 3D texture.
uniform vec3 u_volumeTexels;   // tile width, tile height, slices
uniform float u_mosaicColumns;
uniform vec2 u_mosaicTexels;   // mosaic width, height
uniform vec3 u_mosaicScale;    // source cube -> downsampled grid (partial last blocks)

vec4 mosaicSlice(vec2 texel, float slice) {
  float row = floor((slice + 0.5) / u_mosaicColumns);
  float column = slice - row * u_mosaicColumns;
  vec2 inTile = clamp(texel, vec2(0.5), u_volumeTexels.xy - 0.5);
  return texture2D(u_mosaic, (vec2(column, row) * u_volumeTexels.xy + inTile) / u_mosaicTexels);
}

// The whole texel: a colour volume's mosaic is RGBA (R, G, B and their largest in A).
vec4 sampleMosaicTexel(vec3 p) {
  vec3 texel = p * u_mosaicScale * u_volumeTexels;
  float w = clamp(texel.z - 0.5, 0.0, u_volumeTexels.z - 1.0);
  float k0 = floor(w);
  float k1 = min(k0 + 1.0, u_volumeTexels.z - 1.0);
  return mix(mosaicSlice(texel.xy, k0), mosaicSlice(texel.xy, k1), w - k0);
}

// A one-value volume's mosaic is LUMINANCE: its value in R.
float sampleMosaic(vec3 p) {
  return sampleMosaicTexel(p).r;
}
