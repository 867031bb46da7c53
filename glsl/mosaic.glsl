// Trilinear sampling of the volume's mosaic (u_mosaic, declared by the including file; WebGL1).
#include "mosaic-sampling.glsl"
uniform vec3 u_volumeTexels;   // tile width, tile height, slices
uniform float u_mosaicColumns;
uniform vec2 u_mosaicTexels;   // mosaic width, height
uniform vec3 u_mosaicScale;    // source cube -> downsampled grid (partial last blocks)

// The whole texel: a colour volume's mosaic is RGBA (R, G, B and their largest in A).
vec4 sampleMosaicTexel(vec3 p) {
  return mosaicTrilinear(u_mosaic, u_volumeTexels, u_mosaicColumns, u_mosaicTexels, u_mosaicScale, p);
}

// A one-value volume's mosaic is LUMINANCE: its value in R.
float sampleMosaic(vec3 p) {
  return sampleMosaicTexel(p).r;
}
