// Fibre vertex shader body (GLSL ES 1.00 and 3.00: the including file defines ATTRIBUTE and VARYING).
// Positions are 16-bit normalised inside the tracts' box; w carries the tract's length.
ATTRIBUTE vec4 a_positionLength;
ATTRIBUTE vec4 a_colour;
uniform mat4 u_worldToClip;
uniform mat4 u_tractsToWorld;     // the `tracts-transform` (identity by default), RAS+ mm
uniform vec3 u_boxMinMm;
uniform vec3 u_boxSizeMm;
uniform float u_maxLengthMm;
uniform float u_minTractLengthMm;
uniform vec3 u_tractOffsetMm;
VARYING vec4 v_colour;

void main() {
  float lengthMm = a_positionLength.w * u_maxLengthMm;
  vec4 worldMm = u_tractsToWorld * vec4(u_boxMinMm + a_positionLength.xyz * u_boxSizeMm, 1.0);
  worldMm.xyz += u_tractOffsetMm * worldMm.w;
  v_colour = a_colour;
  // Every vertex of a short tract lands outside the clip volume, so the whole tract is culled.
  gl_Position = lengthMm < u_minTractLengthMm ? vec4(2.0, 2.0, 2.0, 1.0) : u_worldToClip * worldMm;
}
