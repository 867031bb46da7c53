// Without WEBGL_depth_texture: the nearest fibre's window depth packed into 24 bits of RGB.
#include "../precision.glsl"
#include "../depth-packing.glsl"

void main() {
  gl_FragColor = packDepth(gl_FragCoord.z);
}
