// Sampling a volume packed into a 2D mosaic (WebGL1 has no 3D textures), for any mosaic: its tiles
// (tile width, tile height, slices), its columns of tiles, its size in texels and the scale from the
// source cube to its grid (MosaicLayout in src/types.ts). Slice k is the tile at row
// floor(k / columns), column k mod columns; inside a tile, voxel (i, j) is texel (i, j). Samples are
// clamped half a texel inside their tile, so linear filtering never reads a neighbour tile: the same
// result as CLAMP_TO_EDGE on a 3D texture.
vec4 mosaicTile(sampler2D mosaic, vec3 tiles, float columns, vec2 texels, vec2 texel, float slice) {
  float row = floor((slice + 0.5) / columns);
  float column = slice - row * columns;
  vec2 inTile = clamp(texel, vec2(0.5), tiles.xy - 0.5);
  return texture2D(mosaic, (vec2(column, row) * tiles.xy + inTile) / texels);
}

// Trilinear: bilinear in the two nearest slices (the texture's LINEAR filter), mixed.
vec4 mosaicTrilinear(sampler2D mosaic, vec3 tiles, float columns, vec2 texels, vec3 scale, vec3 p) {
  vec3 texel = p * scale * tiles;
  float w = clamp(texel.z - 0.5, 0.0, tiles.z - 1.0);
  float k0 = floor(w);
  float k1 = min(k0 + 1.0, tiles.z - 1.0);
  return mix(mosaicTile(mosaic, tiles, columns, texels, texel.xy, k0), mosaicTile(mosaic, tiles, columns, texels, texel.xy, k1), w - k0);
}

// Voxel `voxel` (whole numbers, clamped to the grid) of a NEAREST-filtered mosaic.
vec4 mosaicVoxel(sampler2D mosaic, vec3 tiles, float columns, vec2 texels, vec3 voxel) {
  vec3 v = clamp(voxel, vec3(0.0), tiles - 1.0);
  return mosaicTile(mosaic, tiles, columns, texels, v.xy + 0.5, v.z);
}

// The nearest voxel (a NEAREST-filtered mosaic of a grid not downsampled): labels, never interpolated.
vec4 mosaicNearest(sampler2D mosaic, vec3 tiles, float columns, vec2 texels, vec3 p) {
  return mosaicVoxel(mosaic, tiles, columns, texels, floor(p * tiles));
}
