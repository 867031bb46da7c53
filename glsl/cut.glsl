// Scene cuts every geometry pass shares (src/scene/scene-cuts.ts): clip planes, each cutting away the
// points with dot(plane.xyz, p) > plane.w (world RAS+ mm), and the tract slab: with u_slabMm > 0 only
// points within u_slabMm of a shown slice plane are kept. Per fragment, so moving a slice or a plane
// uploads nothing.
#define MAX_CLIP_PLANES 6
uniform int u_clipCount;
uniform vec4 u_clipPlanes[MAX_CLIP_PLANES];
uniform float u_slabMm;
uniform vec3 u_slabCentre;        // the slices' crossing point, RAS+ mm
uniform vec3 u_slabAxes;          // 1 for each shown plane: x sagittal, y coronal, z axial
uniform mat4 u_viewToWorld;       // for fragment shaders that know their point in view space

bool cutAway(vec3 world) {
  for (int i = 0; i < MAX_CLIP_PLANES; i++) {
    if (i >= u_clipCount) break;
    if (dot(u_clipPlanes[i].xyz, world) > u_clipPlanes[i].w) return true;
  }
  if (u_slabMm > 0.0) {
    vec3 near = step(abs(world - u_slabCentre), vec3(u_slabMm)) * u_slabAxes;
    if (max(max(near.x, near.y), near.z) < 0.5) return true;
  }
  return false;
}

bool cutAwayView(vec3 view) {
  return cutAway((u_viewToWorld * vec4(view, 1.0)).xyz);
}
