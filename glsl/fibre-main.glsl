// Fibre vertex shader body (GLSL ES 1.00 and 3.00: the including file defines ATTRIBUTE and VARYING).
// Positions are 16-bit normalised inside the tracts' box; w carries the tract's length. The vertex
// before and after this one in the buffer come in as attributes of their own (the buffer is padded
// by one vertex at each end), for the local direction and the illuminated-lines tangent.
ATTRIBUTE vec4 a_positionLength;
ATTRIBUTE vec4 a_colourFlags;     // baked rgb; alpha = flags / 255 (1 first point, 2 last point)
ATTRIBUTE vec4 a_previous;
ATTRIBUTE vec4 a_next;
ATTRIBUTE float a_scalar;         // the scalar colouring's value (0 without one)
uniform mat4 u_worldToClip;
uniform mat4 u_tractsToWorld;     // the layer's transform (identity by default), RAS+ mm
uniform vec3 u_boxMinMm;
uniform vec3 u_boxSizeMm;
uniform float u_maxLengthMm;
uniform float u_minTractLengthMm;
uniform vec3 u_tractOffsetMm;
uniform vec3 u_eyeWorld;          // camera position, mm (illuminated lines)
uniform mediump int u_colourMode; // 0 baked colour, 1 one colour, 2 local direction, 3 scalar (the same precision in both stages)
uniform vec3 u_uniformColour;
VARYING vec3 v_colour;
VARYING float v_scalar;
VARYING vec3 v_tangent;           // world direction of the tract here
VARYING vec3 v_toEye;

vec3 tractMm(vec4 quantised) {
  return u_boxMinMm + quantised.xyz * u_boxSizeMm;
}

void main() {
  float lengthMm = a_positionLength.w * u_maxLengthMm;
  vec4 worldMm = u_tractsToWorld * vec4(tractMm(a_positionLength), 1.0);
  worldMm.xyz += u_tractOffsetMm * worldMm.w;
  float flags = floor(a_colourFlags.a * 255.0 + 0.5);
  bool first = mod(flags, 2.0) > 0.5;
  bool last = flags > 1.5;
  vec3 here = tractMm(a_positionLength);
  vec3 along = first ? tractMm(a_next) - here : last ? here - tractMm(a_previous) : tractMm(a_next) - tractMm(a_previous);
  v_tangent = mat3(u_tractsToWorld) * along;
  v_toEye = u_eyeWorld - worldMm.xyz;
  v_scalar = a_scalar;
  if (u_colourMode == 1) v_colour = u_uniformColour;
  else if (u_colourMode == 2) v_colour = abs(normalize(v_tangent + vec3(1e-20)));
  else v_colour = a_colourFlags.rgb;
  // Every vertex of a short tract lands outside the clip volume, so the whole tract is culled.
  gl_Position = lengthMm < u_minTractLengthMm ? vec4(2.0, 2.0, 2.0, 1.0) : u_worldToClip * worldMm;
}
