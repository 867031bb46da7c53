// Ray set-up shared by the ray casters. Rays run from the near plane to the cube's exit point q in
// texture space: x(s) = origin + s * direction, s = 0 at the near plane and 1 at q.
struct Ray {
  vec3 origin;
  vec3 direction;
  float sEnter;  // where the ray enters the unit cube (0 when the near plane is already inside)
};

vec3 unprojectToTexture(mat4 clipToTexture, vec2 ndc, float ndcZ) {
  vec4 p = clipToTexture * vec4(ndc, ndcZ, 1.0);
  return p.xyz / p.w;
}

Ray rayToExit(mat4 clipToTexture, vec2 ndc, vec3 exitPoint) {
  Ray ray;
  ray.origin = unprojectToTexture(clipToTexture, ndc, -1.0);
  ray.direction = exitPoint - ray.origin;
  // Slab test: the entry is the last of the three planes the ray crosses into the cube. This is the
  // colour cube's front face, or the near plane itself when the camera is inside the volume.
  vec3 safe = vec3(
    abs(ray.direction.x) > 1e-9 ? ray.direction.x : 1e-9,
    abs(ray.direction.y) > 1e-9 ? ray.direction.y : 1e-9,
    abs(ray.direction.z) > 1e-9 ? ray.direction.z : 1e-9);
  vec3 t0 = -ray.origin / safe;
  vec3 t1 = (vec3(1.0) - ray.origin) / safe;
  vec3 tNear = min(t0, t1);
  ray.sEnter = max(max(tNear.x, tNear.y), max(tNear.z, 0.0));
  return ray;
}

// The ray parameter where the geometry's depth lies (exact: that point is on the same pixel ray).
float geometryStop(mat4 clipToTexture, vec2 ndc, Ray ray, float windowDepth) {
  if (windowDepth >= 1.0) return 1.0;
  vec3 hit = unprojectToTexture(clipToTexture, ndc, windowDepth * 2.0 - 1.0);
  return min(1.0, dot(hit - ray.origin, ray.direction) / dot(ray.direction, ray.direction));
}
