// Mesh vertex shader body (GLSL ES 1.00 and 3.00; the including file defines ATTRIBUTE and VARYING).
// Surfaces, network spheres and edge tubes: position in the layer's own mm, a normal for the
// headlight, a colour, and a scalar (overlay value, or edge weight for the threshold).
ATTRIBUTE vec3 a_position;
ATTRIBUTE vec3 a_normal;
ATTRIBUTE vec4 a_colour;
ATTRIBUTE float a_scalar;
uniform mat4 u_worldToClip;
uniform mat4 u_layerToWorld;      // the layer's transform (e.g. tkr-RAS -> scanner RAS), RAS+ mm
uniform mat3 u_normalToWorld;     // inverse transpose of its linear part
uniform vec3 u_eyeWorld;          // camera position, mm
uniform float u_minScalar;        // vertices below are hidden (minimum edge weight)
VARYING vec3 v_normal;
VARYING vec3 v_toEye;
VARYING vec4 v_colour;
VARYING float v_scalar;
VARYING vec3 v_world;             // RAS+ mm, for the clip planes

void main() {
  vec4 world = u_layerToWorld * vec4(a_position, 1.0);
  v_normal = u_normalToWorld * a_normal;
  v_toEye = u_eyeWorld - world.xyz;
  v_world = world.xyz;
  v_colour = a_colour;
  v_scalar = a_scalar;
  gl_Position = a_scalar < u_minScalar ? vec4(2.0, 2.0, 2.0, 1.0) : u_worldToClip * world;
}
