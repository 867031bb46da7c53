// WebGL1 (GLSL ES 1.00): one overlay resampled into one tile (one layer k) of the overlay colour
// mosaic in the base volume's grid (src/render/overlay-mosaic.ts), as ../overlay-resample.frag does
// into a 3D texture. The overlay's values come from a mosaic of their own: a scalar one is 16 bits a
// voxel (high byte in L, low byte in A), NEAREST-filtered and interpolated here from its 8 neighbours'
// decoded values (a texture unit's own filter weighs 8-bit texels with as few as 8 bits: a 0 next to
// a 10 would be off by 0.04); a label one is its label in RGB (R + 256 G + 65536 B), read at the
// nearest voxel; a colour one is RGBA (its colours, the largest channel its coverage), filtered by
// the texture unit.
#include "../precision.glsl"
#define TEXTURE2D texture2D

uniform sampler2D u_values;
uniform sampler2D u_lut;          // RGBA8 colour per label, label l at (l mod width, l / width)
uniform mat4 u_baseToOverlay;     // base texture space -> overlay texture space
uniform vec3 u_baseTexels;        // the colour grid's size in voxels (the mosaic's tiles)
uniform float u_layer;            // the colour grid's k of this draw
uniform vec2 u_tileOrigin;        // where tile k starts in the colour mosaic, in texels
uniform vec2 u_texelToValue;      // value = code * x + y, code = the 16-bit texel (256 L + A)
uniform float u_zeroBand;         // half a code: a value this near 0 is 0 (no value)
uniform bool u_labels;
uniform bool u_rgb;
uniform vec2 u_lutTexels;         // the colour table texture's width and rows
uniform float u_lutSize;          // labels 0 .. u_lutSize - 1 have a texel
uniform vec3 u_valueTexels;       // the values' mosaic: tiles, columns, size, scale (MosaicLayout)
uniform float u_valueColumns;
uniform vec2 u_valueMosaicTexels;
uniform vec3 u_valueScale;

#include "../colormap.glsl"
#include "../mosaic-sampling.glsl"
#include "../overlay-colour.glsl"

// The scalar value of voxel `voxel` of the overlay's grid.
float valueAt(vec3 voxel) {
  vec4 texel = floor(mosaicVoxel(u_values, u_valueTexels, u_valueColumns, u_valueMosaicTexels, voxel) * 255.0 + 0.5);
  return (texel.r * 256.0 + texel.a) * u_texelToValue.x + u_texelToValue.y;
}

// Trilinear between voxel centres (clamped to the edge, as a 3D texture's CLAMP_TO_EDGE).
float trilinearValue(vec3 q) {
  vec3 texel = q * u_valueScale * u_valueTexels - 0.5;
  vec3 v = floor(texel);
  vec3 f = texel - v;
  float x00 = mix(valueAt(v), valueAt(v + vec3(1.0, 0.0, 0.0)), f.x);
  float x10 = mix(valueAt(v + vec3(0.0, 1.0, 0.0)), valueAt(v + vec3(1.0, 1.0, 0.0)), f.x);
  float x01 = mix(valueAt(v + vec3(0.0, 0.0, 1.0)), valueAt(v + vec3(1.0, 0.0, 1.0)), f.x);
  float x11 = mix(valueAt(v + vec3(0.0, 1.0, 1.0)), valueAt(v + vec3(1.0, 1.0, 1.0)), f.x);
  return mix(mix(x00, x10, f.y), mix(x01, x11, f.y), f.z);
}

void main() {
  vec3 p = vec3(gl_FragCoord.xy - u_tileOrigin, u_layer + 0.5) / u_baseTexels;
  vec3 q = (u_baseToOverlay * vec4(p, 1.0)).xyz;
  gl_FragColor = vec4(0.0);
  if (any(lessThan(q, vec3(0.0))) || any(greaterThan(q, vec3(1.0)))) return;
  if (u_labels) {
    vec4 texel = floor(mosaicNearest(u_values, u_valueTexels, u_valueColumns, u_valueMosaicTexels, q) * 255.0 + 0.5);
    float label = texel.r + 256.0 * texel.g + 65536.0 * texel.b;
    if (label < 0.5 || label > u_lutSize - 0.5) return;
    float row = floor(label / u_lutTexels.x);
    vec2 at = vec2(label - row * u_lutTexels.x, row) + 0.5;
    gl_FragColor = labelOverlayColour(texture2D(u_lut, at / u_lutTexels));
    return;
  }
  if (u_rgb) {
    gl_FragColor = mosaicTrilinear(u_values, u_valueTexels, u_valueColumns, u_valueMosaicTexels, u_valueScale, q) * u_opacity;
    return;
  }
  gl_FragColor = scalarOverlayColour(trilinearValue(q), u_zeroBand);
}
