// Fibre vertex shader body for 1-pixel lines (GLSL ES 1.00 and 3.00: the including file defines
// ATTRIBUTE and VARYING). Positions are 16-bit normalised inside the tracts' box; w carries the
// tract's length. The vertex before and after this one in the buffer come in as attributes of their
// own (the buffer is padded by one vertex at each end), for the local direction and the
// illuminated-lines tangent.
ATTRIBUTE vec4 a_positionLength;
ATTRIBUTE vec4 a_colourFlags;     // baked rgb; alpha = flags / 255 (1 first point, 2 last point)
ATTRIBUTE vec4 a_previous;
ATTRIBUTE vec4 a_next;
ATTRIBUTE float a_scalar;         // the scalar colouring's value (0 without one)
ATTRIBUTE float a_selected;       // 1 where the regions select the vertex's tract (1 without regions), else 0
uniform mat4 u_worldToClip;
uniform vec3 u_eyeWorld;          // camera position, mm (illuminated lines)
VARYING vec3 v_colour;
VARYING float v_scalar;
VARYING vec3 v_tangent;           // world direction of the tract here
VARYING vec3 v_toEye;
VARYING vec3 v_world;           // RAS+ mm, for the cuts
VARYING float v_dim;            // 1: an unselected tract drawn dimmed

#include "fibre-vertex.glsl"

void main() {
  vec3 world = worldMm(a_positionLength);
  v_tangent = tangentAt(a_previous, a_positionLength, a_next, vertexFlags(a_colourFlags));
  v_toEye = u_eyeWorld - world;
  v_world = world;
  v_scalar = a_scalar;
  v_colour = vertexColour(a_colourFlags.rgb, v_tangent);
  v_dim = dimOf(a_selected);
  // Every vertex of a short (or hidden unselected) tract lands outside the clip volume, so the whole tract is culled.
  gl_Position = tooShort(a_positionLength) || unselectedAway(a_selected) ? CULLED : dimmedClip(u_worldToClip * vec4(world, 1.0), v_dim);
}
