// Endpoint dots (GLSL ES 1.00 and 3.00: the including file defines ATTRIBUTE and VARYING): POINTS
// over the fibre vertex buffer; every vertex but a tract's first and last is culled. A dot is a
// sphere of u_dotRadiusMm (tubes) or u_dotRadiusPx (lines) around the point, shaded and given
// depth as one in the fragment shader.
ATTRIBUTE vec4 a_positionLength;
ATTRIBUTE vec4 a_colourFlags;
ATTRIBUTE vec4 a_previous;
ATTRIBUTE vec4 a_next;
ATTRIBUTE float a_scalar;
ATTRIBUTE float a_selected;         // 1 where the regions select the vertex's tract, else 0
uniform mat4 u_worldToView;
uniform mat4 u_viewToClip;
uniform vec2 u_viewportPx;
uniform bool u_dotInMm;
uniform float u_dotRadiusMm;
uniform float u_dotRadiusPx;
uniform float u_maxPointSizePx;
VARYING vec3 v_colour;
VARYING float v_scalar;
VARYING vec4 v_centreView;          // xyz: the dot's centre, view space; w: its radius, mm
VARYING float v_dim;

#include "fibre-vertex.glsl"

void main() {
  float flags = vertexFlags(a_colourFlags);
  vec3 centre = (u_worldToView * vec4(worldMm(a_positionLength), 1.0)).xyz;
  // Pixels per mm at the centre's depth.
  float scale = u_viewToClip[1][1] * 0.5 * u_viewportPx.y / max(-centre.z, 1e-6);
  float radiusPx = min(u_dotInMm ? u_dotRadiusMm * scale : u_dotRadiusPx, 0.5 * u_maxPointSizePx);
  v_centreView = vec4(centre, radiusPx / scale);
  v_colour = vertexColourAt(a_colourFlags.rgb, a_previous, a_positionLength, a_next, flags);
  v_scalar = a_scalar;
  v_dim = dimOf(a_selected);
  gl_PointSize = 2.0 * radiusPx;
  bool end = firstPoint(flags) || lastPoint(flags);
  gl_Position = !end || tooShort(a_positionLength) || unselectedAway(a_selected) || centre.z > 0.0 ? CULLED : dimmedClip(u_viewToClip * vec4(centre, 1.0), v_dim);
}
