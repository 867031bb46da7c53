// Slice planes and the crosshair (GLSL ES 1.00 and 3.00: the including file defines ATTRIBUTE and
// VARYING): a rectangle (or a line, edge V zero) in world RAS+ mm spanned from an origin by two edges.
ATTRIBUTE vec2 a_corner;          // 0..1 along edge U and edge V
uniform mat4 u_worldToClip;
uniform vec3 u_originMm;
uniform vec3 u_edgeUMm;
uniform vec3 u_edgeVMm;
VARYING vec3 v_world;

void main() {
  vec3 world = u_originMm + a_corner.x * u_edgeUMm + a_corner.y * u_edgeVMm;
  v_world = world;
  gl_Position = u_worldToClip * vec4(world, 1.0);
}
