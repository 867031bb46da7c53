#version 300 es
// The regions' selection on the GPU (src/render/selection-pass.ts): one POINT per point of the
// tractogram in file order, in world RAS+ mm as the CPU reads them (src/tracts/selection.ts, the
// rule and the reference). A point that starts a segment of its streamline tests that segment (a
// one-point streamline tests its point; `endpoint` regions test the first and last points only);
// when the region is met, the point lands on its streamline's pixel of the mask (streamline s at
// x = s % width, y = s / width), else it is culled. The arithmetic follows the CPU's step by step.
in vec3 a_point;
in vec3 a_next;                // the point after it in the buffer (padded at both ends)
in float a_streamline;         // its streamline's index (exact in float32 below 2^24), -1 for padding
in float a_previousStreamline;
in float a_nextStreamline;
uniform int u_kind;            // 0 sphere, 1 box, 2 labels
uniform bool u_endpoint;
uniform vec3 u_centre;         // sphere
uniform float u_radius2;
uniform vec3 u_min;            // box
uniform vec3 u_max;
uniform highp usampler3D u_labelMask; // labels: 1 where the voxel is in the region (R8UI)
uniform mat4 u_worldToVoxel;   // column-major, world mm -> continuous voxel index
uniform ivec2 u_maskSize;

const vec4 CULLED = vec4(2.0, 2.0, 2.0, 1.0);
/** Most voxels a segment's walk visits (the walk's own budget, |Δi| + |Δj| + |Δk| + 3, is checked against it on the CPU). */
const int MAX_WALK = 64;

bool inSphere(vec3 p) {
  vec3 d = p - u_centre;
  return dot(d, d) <= u_radius2;
}

bool sphereSegment(vec3 a, vec3 b) {
  vec3 d = b - a;
  float length2 = dot(d, d);
  float t = length2 > 0.0 ? dot(u_centre - a, d) / length2 : 0.0;
  vec3 e = a + clamp(t, 0.0, 1.0) * d - u_centre;
  return dot(e, e) <= u_radius2;
}

bool inBox(vec3 p) {
  return all(greaterThanEqual(p, u_min)) && all(lessThanEqual(p, u_max));
}

/** The slab test clipped to the segment; boundaries count as inside. */
bool boxSegment(vec3 a, vec3 b) {
  float enter = 0.0;
  float exit = 1.0;
  for (int axis = 0; axis < 3; axis++) {
    float d = b[axis] - a[axis];
    if (d == 0.0) {
      if (a[axis] < u_min[axis] || a[axis] > u_max[axis]) return false;
      continue;
    }
    float t0 = (u_min[axis] - a[axis]) / d;
    float t1 = (u_max[axis] - a[axis]) / d;
    if (t0 > t1) {
      float swap = t0;
      t0 = t1;
      t1 = swap;
    }
    enter = max(enter, t0);
    exit = min(exit, t1);
    if (enter > exit) return false;
  }
  return true;
}

/** JavaScript's Math.round (halves up), which the CPU uses; GLSL's round() may go either way. */
ivec3 roundHalfUp(vec3 v) {
  return ivec3(floor(v + 0.5));
}

bool labelAt(ivec3 cell) {
  ivec3 dims = textureSize(u_labelMask, 0);
  if (any(lessThan(cell, ivec3(0))) || any(greaterThanEqual(cell, dims))) return false;
  return texelFetch(u_labelMask, cell, 0).r > 0u;
}

vec3 voxelOf(vec3 p) {
  return (u_worldToVoxel * vec4(p, 1.0)).xyz;
}

/** The voxels the segment crosses, in order (src/tracts/selection.ts, walkVoxels). */
bool labelSegment(vec3 pa, vec3 pb) {
  vec3 a = voxelOf(pa);
  vec3 b = voxelOf(pb);
  ivec3 cell = roundHalfUp(a);
  ivec3 end = roundHalfUp(b);
  vec3 d = b - a;
  ivec3 stepOf = ivec3(sign(d));
  vec3 next = vec3(1e30);
  vec3 delta = vec3(1e30);
  for (int axis = 0; axis < 3; axis++) {
    if (stepOf[axis] == 0) continue;
    next[axis] = (float(cell[axis]) + 0.5 * float(stepOf[axis]) - a[axis]) / d[axis];
    delta[axis] = abs(1.0 / d[axis]);
  }
  ivec3 span = abs(end - cell);
  int budget = span.x + span.y + span.z + 3;
  for (int n = 0; n <= MAX_WALK; n++) {
    if (n > budget) return false;
    if (labelAt(cell)) return true;
    if (cell == end) return false;
    int axis = next.x <= next.y ? (next.x <= next.z ? 0 : 2) : (next.y <= next.z ? 1 : 2);
    if (next[axis] > 1.0) return false;
    cell[axis] += stepOf[axis];
    next[axis] += delta[axis];
  }
  return false;
}

bool contains(vec3 p) {
  if (u_kind == 0) return inSphere(p);
  if (u_kind == 1) return inBox(p);
  return labelAt(roundHalfUp(voxelOf(p)));
}

bool segmentMeets(vec3 a, vec3 b) {
  if (u_kind == 0) return sphereSegment(a, b);
  if (u_kind == 1) return boxSegment(a, b);
  return labelSegment(a, b);
}

void main() {
  gl_PointSize = 1.0;
  bool first = a_previousStreamline != a_streamline;
  bool last = a_nextStreamline != a_streamline;
  bool hit;
  if (u_endpoint) hit = (first || last) && contains(a_point);
  else if (!last) hit = segmentMeets(a_point, a_next);
  else hit = first && contains(a_point);
  if (!hit || a_streamline < 0.0) {
    gl_Position = CULLED;
    return;
  }
  int s = int(a_streamline);
  vec2 pixel = vec2(float(s % u_maskSize.x), float(s / u_maskSize.x)) + 0.5;
  gl_Position = vec4(pixel / vec2(u_maskSize) * 2.0 - 1.0, 0.0, 1.0);
}
