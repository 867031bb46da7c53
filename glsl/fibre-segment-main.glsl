// Fibre segments as screen-space quads (GLSL ES 1.00 and 3.00: the including file defines ATTRIBUTE
// and VARYING): one instance per pair of consecutive vertices of the buffer, four corners each (a
// triangle strip), or on WebGL2 (BVV_PULL) six corners per pair fetched by gl_VertexID. A pair whose start is the last point of its tract joins two tracts and is culled.
// BVV_TUBES: the quad covers the segment's piece of a tube of radius u_radiusMm, cut at each joint
// by the plane that halves the turn (so consecutive pieces meet without gap or overlap), and the
// fragment shader ray-casts it. Otherwise a line u_halfWidthPx wide, drawn flat.
ATTRIBUTE vec2 a_corner;            // x: 0 at the start, 1 at the end; y: -1 or 1, the side
ATTRIBUTE vec4 a_before;            // the vertex before the start (the buffer is padded at both ends)
ATTRIBUTE vec4 a_start;
ATTRIBUTE vec4 a_end;
ATTRIBUTE vec4 a_after;             // the vertex after the end
ATTRIBUTE vec4 a_startColourFlags;
ATTRIBUTE vec4 a_endColourFlags;
ATTRIBUTE vec2 a_scalars;           // the scalar colouring's value at the start and the end
ATTRIBUTE float a_selected;         // 1 where the regions select the segment's tract, else 0
uniform mat4 u_worldToView;
uniform mat4 u_viewToClip;          // a symmetric perspective frustum (src/scene/camera.ts)
uniform float u_nearMm;
uniform vec2 u_viewportPx;
uniform float u_radiusMm;
uniform float u_halfWidthPx;
VARYING vec3 v_startColour;
VARYING vec3 v_endColour;
VARYING vec2 v_scalars;
VARYING float v_dim;                // 1: an unselected tract drawn dimmed
#ifdef BVV_TUBES
VARYING vec4 v_startView;           // xyz: the start, view space; w: 1 when the tract ends there (a flat cap)
VARYING vec4 v_endView;
VARYING vec3 v_startCut;            // normals of the cut planes at the start and the end, view space
VARYING vec3 v_endCut;
#else
VARYING float v_along;              // 0 at the start, 1 at the end
VARYING vec3 v_tangent;             // the segment's direction, view space
VARYING vec3 v_toEye;
#endif

#include "fibre-vertex.glsl"

#ifdef BVV_PULL
// WebGL2 (src/render/vertex-textures.ts): six corners (two triangles) per segment, drawn without
// instancing; each corner fetches its segment's four vertices (before, start, end, after) and their
// scalars from texture copies of the vertex buffer: texel i = buffer vertex i, RGB32UI holding the
// 12 bytes of a vertex (16-bit x, y, z, length; 8-bit r, g, b, flags), as the attributes read them.
uniform highp usampler2D u_vertexData;
uniform highp sampler2D u_scalarData;
uniform bool u_pullScalars;
uniform highp sampler2D u_selectedData; // R8: 1 where the vertex's tract is selected (without regions, u_pullSelected is false)
uniform bool u_pullSelected;

const vec2 PULL_CORNERS[6] = vec2[6](vec2(0.0, -1.0), vec2(1.0, -1.0), vec2(0.0, 1.0), vec2(0.0, 1.0), vec2(1.0, -1.0), vec2(1.0, 1.0));
/** Buffer vertices before the first tract's first point (src/tracts/fibre-geometry.ts, PADDING_VERTICES). */
const int PULL_PADDING = 1;

uvec3 pulledVertex(int vertex) {
  int width = textureSize(u_vertexData, 0).x;
  return texelFetch(u_vertexData, ivec2(vertex % width, vertex / width), 0).xyz;
}

vec4 pulledPosition(uvec3 v) {
  return vec4(float(v.x & 0xFFFFu), float(v.x >> 16u), float(v.y & 0xFFFFu), float(v.y >> 16u)) / 65535.0;
}

vec4 pulledColourFlags(uvec3 v) {
  return vec4(float(v.z & 0xFFu), float((v.z >> 8u) & 0xFFu), float((v.z >> 16u) & 0xFFu), float(v.z >> 24u)) / 255.0;
}

float pulledScalar(int vertex) {
  int width = textureSize(u_scalarData, 0).x;
  return texelFetch(u_scalarData, ivec2(vertex % width, vertex / width), 0).r;
}

float pulledSelected(int vertex) {
  if (!u_pullSelected) return 1.0;
  int width = textureSize(u_selectedData, 0).x;
  return texelFetch(u_selectedData, ivec2(vertex % width, vertex / width), 0).r;
}

/** Fills the per-segment inputs the instanced path reads from attributes. */
void pullSegment() {
  int segment = gl_VertexID / 6;
  a_corner = PULL_CORNERS[gl_VertexID - 6 * segment];
  int start = segment + PULL_PADDING;
  uvec3 startVertex = pulledVertex(start);
  uvec3 endVertex = pulledVertex(start + 1);
  a_before = pulledPosition(pulledVertex(start - 1));
  a_start = pulledPosition(startVertex);
  a_end = pulledPosition(endVertex);
  a_after = pulledPosition(pulledVertex(start + 2));
  a_startColourFlags = pulledColourFlags(startVertex);
  a_endColourFlags = pulledColourFlags(endVertex);
  a_scalars = u_pullScalars ? vec2(pulledScalar(start), pulledScalar(start + 1)) : vec2(0.0);
  a_selected = pulledSelected(start);
}
#endif

/** Most a cut plane's ellipse reaches beyond the tube's radius (a turn of 120°); sharper joints are cut short. */
const float MAX_CUT_STRETCH = 2.0;
/**
 * Quad margins: a round outline at angle a off the view axis is stretched by 1 / cos a along the
 * radius on screen (OUTLINE_MARGIN covers the rest of the small-angle approximation), and one pixel of slack.
 */
const float OUTLINE_MARGIN = 1.1;
const float SLACK_PX = 1.0;

vec3 viewOf(vec3 world) {
  return (u_worldToView * vec4(world, 1.0)).xyz;
}

/** Pixels from the viewport's centre of a view-space point in front of the near plane. */
vec2 pixelOf(vec3 view) {
  vec4 clip = u_viewToClip * vec4(view, 1.0);
  return clip.xy / clip.w * 0.5 * u_viewportPx;
}

/** Pixels a length of `mm` at view depth `z` (negative, in front of the eye) covers on screen. */
float pixelsOf(float mm, float z) {
  return mm * u_viewToClip[1][1] * 0.5 * u_viewportPx.y / max(-z, 1e-3 * u_nearMm);
}

/** Unit vector of `v`, or `fallback` when `v` is (nearly) zero. */
vec3 unitOr(vec3 v, vec3 fallback) {
  float n = length(v);
  return n > 1e-9 ? v / n : fallback;
}

void main() {
#ifdef BVV_PULL
  pullSegment();
#endif
  float startFlags = vertexFlags(a_startColourFlags);
  float endFlags = vertexFlags(a_endColourFlags);
  if (lastPoint(startFlags) || tooShort(a_start) || unselectedAway(a_selected)) {
    gl_Position = CULLED;
    return;
  }
  bool startCap = firstPoint(startFlags);
  bool endCap = lastPoint(endFlags);
  vec3 startWorld = worldMm(a_start);
  vec3 endWorld = worldMm(a_end);
  v_startColour = vertexColourAt(a_startColourFlags.rgb, a_before, a_start, a_end, startFlags);
  v_endColour = vertexColourAt(a_endColourFlags.rgb, a_start, a_end, a_after, endFlags);
  v_scalars = a_scalars;
  v_dim = dimOf(a_selected);

  vec3 s = viewOf(startWorld);
  vec3 e = viewOf(endWorld);
  vec3 d = unitOr(e - s, vec3(0.0, 0.0, 1.0));
  // The quad's ends: the segment clipped to just in front of the near plane.
  float zLimit = -1.001 * u_nearMm;
  if (s.z > zLimit && e.z > zLimit) {
    gl_Position = CULLED;
    return;
  }
  vec3 qs = s.z > zLimit ? mix(s, e, (zLimit - s.z) / (e.z - s.z)) : s;
  vec3 qe = e.z > zLimit ? mix(e, s, (zLimit - e.z) / (s.z - e.z)) : e;
  bool atEnd = a_corner.x > 0.5;
  vec3 q = atEnd ? qe : qs;
  vec2 ps = pixelOf(qs);
  vec2 pe = pixelOf(qe);
  vec2 along = pe - ps;
  along = length(along) > 1e-3 ? normalize(along) : vec2(1.0, 0.0);
  vec2 side = vec2(-along.y, along.x);

#ifdef BVV_TUBES
  vec3 before = viewOf(worldMm(a_before));
  vec3 after = viewOf(worldMm(a_after));
  vec3 startCut = startCap ? d : unitOr(d + unitOr(s - before, d), d);
  vec3 endCut = endCap ? d : unitOr(d + unitOr(after - e, d), d);
  v_startView = vec4(s, startCap ? 1.0 : 0.0);
  v_endView = vec4(e, endCap ? 1.0 : 0.0);
  v_startCut = startCut;
  v_endCut = endCut;
  // The cut at this end leans by half the turn: its ellipse reaches r / cos(turn) from the axis in
  // all (the depth bound below) and r tan(turn) along the axis past the end.
  float cosTurn = max(dot(atEnd ? endCut : startCut, d), 1.0 / MAX_CUT_STRETCH);
  float reach = u_radiusMm / cosTurn;
  float tanTurn = sqrt(max(0.0, 1.0 - cosTurn * cosTurn)) / cosTurn;
  // Sizes are measured where the tube comes nearest the eye, and stretched for the angle off the axis.
  float z = min(q.z + reach, zLimit);
  float stretch = OUTLINE_MARGIN * length(q) / max(-q.z, 1e-6 * u_nearMm);
  // Across: the tube's radius. Along, past the end: the lean of the cut, and the round cross-section
  // seen at an angle (r |d . toEye| on screen along the segment).
  float acrossPx = stretch * pixelsOf(u_radiusMm, z) + SLACK_PX;
  float alongPx = stretch * pixelsOf(u_radiusMm * (tanTurn + abs(dot(d, normalize(-q)))), z) + SLACK_PX;
  vec2 corner = (atEnd ? pe : ps) + side * a_corner.y * acrossPx + along * (atEnd ? alongPx : -alongPx);
  vec4 clip = u_viewToClip * vec4(0.0, 0.0, z, 1.0);
  gl_Position = dimmedClip(vec4(corner / (0.5 * u_viewportPx), clip.z / clip.w, 1.0), v_dim);
#else
  // Interior joints stretch the quad along by as much as the turn opens the outer side.
  vec2 neighbour = atEnd ? pixelOf(viewOf(worldMm(a_after))) - pe : ps - pixelOf(viewOf(worldMm(a_before)));
  bool cap = atEnd ? endCap : startCap;
  float turnCos = length(neighbour) > 1e-3 ? dot(normalize(neighbour), along) : 1.0;
  float stretch = cap ? 0.0 : u_halfWidthPx * min(1.0, sqrt(max(0.0, 1.0 - turnCos) / max(1.0 + turnCos, 1e-3)));
  vec2 corner = (atEnd ? pe : ps) + side * a_corner.y * u_halfWidthPx + along * (atEnd ? stretch : -stretch);
  vec4 clip = u_viewToClip * vec4(q, 1.0);
  v_along = atEnd ? 1.0 : 0.0;
  v_tangent = d;
  v_toEye = -q;
  gl_Position = dimmedClip(vec4(corner / (0.5 * u_viewportPx), clip.z / clip.w, 1.0), v_dim);
#endif
}
