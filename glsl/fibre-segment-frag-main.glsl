// Fragment shader body of fibre segments (glsl/fibre-segment-main.glsl; GLSL ES 1.00 and 3.00: the
// including file defines TEXTURE2D, FRAG_COLOUR, VARYING, and FRAG_DEPTH where the fragment depth can
// be written). With BVV_PACK_DEPTH it writes the fragment's window depth packed into RGBA8 instead.
// BVV_TUBES: the view ray through this pixel meets the segment's piece of tube (a cylinder cut by
// the planes at its joints, closed by flat caps where the tract ends); the depth written is the
// surface's, so the raymarch stops exactly there. Without FRAG_DEPTH (WebGL1 without EXT_frag_depth)
// the depth is the quad's: the tube's nearest point at that end of the segment.
uniform mat4 u_viewToClip;
uniform vec2 u_viewportPx;
uniform float u_radiusMm;
VARYING vec3 v_startColour;
VARYING vec3 v_endColour;
VARYING vec2 v_scalars;
VARYING float v_dim;
#ifdef BVV_TUBES
VARYING vec4 v_startView;
VARYING vec4 v_endView;
VARYING vec3 v_startCut;
VARYING vec3 v_endCut;
#else
VARYING float v_along;
VARYING vec3 v_tangent;
VARYING vec3 v_toEye;
#endif

#include "depth-packing.glsl"
#include "peel.glsl"
#include "colormap.glsl"
#include "fibre-colour.glsl"
#include "cut.glsl"

/** Window depth of a view-space point (the default depth range, 0 to 1). */
float windowDepth(vec3 view) {
  vec4 clip = u_viewToClip * vec4(view, 1.0);
  return 0.5 * clip.z / clip.w + 0.5;
}

/**
 * Where the ray from the eye along `ray` crosses the plane through `centre` with normal `axis`, if
 * within the tube's radius of `centre`; else -1.
 */
float capHit(vec3 ray, vec3 centre, vec3 axis) {
  float facing = dot(ray, axis);
  if (abs(facing) < 1e-9) return -1.0;
  float t = dot(centre, axis) / facing;
  return t > 0.0 && length(ray * t - centre) <= u_radiusMm ? t : -1.0;
}

void main() {
#ifdef BVV_TUBES
  vec2 ndc = gl_FragCoord.xy / u_viewportPx * 2.0 - 1.0;
  vec3 ray = normalize(vec3(ndc.x / u_viewToClip[0][0], ndc.y / u_viewToClip[1][1], -1.0));
  vec3 s = v_startView.xyz;
  vec3 e = v_endView.xyz;
  float segmentMm = length(e - s);
  vec3 axis = segmentMm > 1e-6 ? (e - s) / segmentMm : normalize(v_startCut);
  // The infinite cylinder: |(p - s) - ((p - s).axis) axis| = r for p = t ray.
  vec3 across = ray - dot(ray, axis) * axis;
  vec3 fromStart = -s - dot(-s, axis) * axis;
  float a = dot(across, across);
  float b = dot(across, fromStart);
  float c = dot(fromStart, fromStart) - u_radiusMm * u_radiusMm;
  float discriminant = b * b - a * c;
  float t = -1.0;
  vec3 normal = vec3(0.0);
  if (discriminant >= 0.0 && a > 1e-12) {
    float tNear = (-b - sqrt(discriminant)) / a;
    vec3 p = ray * tNear;
    if (tNear > 0.0 && dot(p - s, v_startCut) >= 0.0 && dot(p - e, v_endCut) <= 0.0) {
      t = tNear;
      normal = (p - s) - dot(p - s, axis) * axis;
    }
  }
  // A flat cap where the tract ends, when the side of the tube is not what the ray meets first.
  if (t < 0.0 && v_startView.w > 0.5) {
    t = capHit(ray, s, axis);
    normal = -axis;
  }
  if (t < 0.0 && v_endView.w > 0.5) {
    t = capHit(ray, e, axis);
    normal = axis;
  }
  if (t < 0.0) discard;
  vec3 hit = ray * t;
  float along = segmentMm > 1e-6 ? clamp(dot(hit - s, axis) / segmentMm, 0.0, 1.0) : 0.0;
  if (cutAwayView(hit)) discard;
  float depth = dimmedDepth(windowDepth(hit), v_dim);
#ifdef FRAG_DEPTH
  FRAG_DEPTH = depth;
#else
  depth = gl_FragCoord.z;
#endif
#else
  float along = v_along;
  float depth = gl_FragCoord.z;
  if (cutAwayView(-v_toEye)) discard;
#endif
  float scalar = mix(v_scalars.x, v_scalars.y, along);
  if (thresholdedAway(scalar)) discard;
  if (peeledAway(depth)) discard;
  // The packed-depth pass writes its depth and returns; a WebGL2 peel writes it beside the colour.
  WRITE_PACKED_DEPTH(depth);
  vec3 colour = dimmedColour(fibreColour(mix(v_startColour, v_endColour, along), scalar), v_dim);
#ifdef BVV_TUBES
  FRAG_COLOUR = fibreOutput(litSurface(colour, normal, -hit));
#else
  FRAG_COLOUR = fibreOutput(litAlongLine(colour, v_tangent, v_toEye));
#endif
}
