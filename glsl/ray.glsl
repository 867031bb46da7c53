// Ray set-up shared by the ray casters (GLSL ES 1.00 and 3.00). Rays run from the near plane to the
// cube's exit point q in texture space: x(s) = origin + s * direction, s = 0 at the near plane and
// 1 at q.
struct Ray {
  vec3 origin;
  vec3 direction;
  float sEnter;  // where the ray enters the unit cube (0 when the near plane is already inside)
};

// Entry and exit parameters of origin + t * direction through the box lo..hi (slab test); the
// entry is not before t = 0.
vec2 boxSpan(vec3 origin, vec3 direction, vec3 lo, vec3 hi) {
  vec3 safe = vec3(
    abs(direction.x) > 1e-9 ? direction.x : 1e-9,
    abs(direction.y) > 1e-9 ? direction.y : 1e-9,
    abs(direction.z) > 1e-9 ? direction.z : 1e-9);
  vec3 t0 = (lo - origin) / safe;
  vec3 t1 = (hi - origin) / safe;
  vec3 tNear = min(t0, t1);
  vec3 tFar = max(t0, t1);
  return vec2(max(max(tNear.x, tNear.y), max(tNear.z, 0.0)), min(min(tFar.x, tFar.y), tFar.z));
}

// The same through the unit cube.
vec2 slabSpan(vec3 origin, vec3 direction) {
  return boxSpan(origin, direction, vec3(0.0), vec3(1.0));
}

// The entry is the last of the three planes the ray crosses into the cube: the colour cube's front
// face, or the near plane itself when the camera is inside the volume.
Ray rayBetween(vec3 nearPoint, vec3 exitPoint) {
  Ray ray;
  ray.origin = nearPoint;
  ray.direction = exitPoint - nearPoint;
  ray.sEnter = slabSpan(ray.origin, ray.direction).x;
  return ray;
}

// The ray parameter of a point on the same pixel ray (exact: no depth linearisation).
float rayParameter(Ray ray, vec3 point) {
  return min(1.0, dot(point - ray.origin, ray.direction) / dot(ray.direction, ray.direction));
}
