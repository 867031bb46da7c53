// The paper's ray caster (equations 1-4), shared by the WebGL2 and WebGL1 fragment shaders. The
// including file defines TEXTURE2D, FRAG_COLOUR, BVV_MAX_SAMPLES and `float sampleVolume(vec3 p)`
// (a 3D texture or the mosaic), and declares the varyings v_nearH / v_farH: the pixel ray's near
// and far points in texture space, homogeneous, from the vertex shader.
//
// A ray stops at early termination (A_a >= 1), at the cube's exit, or at the depth of the opaque
// geometry drawn before it (fibres and opaque meshes); what the ray did not cover shows that
// geometry, then the background.
//
// BVV_PROJECTION 1 (maximum) or 2 (minimum intensity projection) replaces equations 1-4 by the
// extreme windowed value e of the same samples (in front of the geometry): the volume adds Vrgb(e) * Lf
// with opacity e over the geometry behind it; translucent layers in front are composed over it.

uniform sampler2D u_exitTexture;     // back faces: exit point (texture space), alpha = covered
uniform sampler2D u_geometryColour;  // opaque geometry's colour (fibres, opaque meshes), alpha = covered
uniform sampler2D u_geometryDepth;   // its window depth: a depth texture, or packed RGBA8
uniform vec2 u_targetPx;          // size of the exit and geometry targets (they grow to the largest viewer)
uniform vec3 u_background;
uniform bool u_hasVolume;
uniform bool u_exitFromTexture;      // false: the exit point comes from the slab test (no float targets)
uniform bool u_packedDepth;          // true: u_geometryDepth holds packDepth() values
uniform mat3 u_textureToMm;          // linear part of texture -> world (mm)
uniform float u_stepMm;              // sample spacing: longest cube edge / steps
uniform float u_opacity;             // Of
uniform float u_light;               // Lf
uniform float u_steps;               // s
uniform int u_maxSamples;
uniform vec2 u_texelToIntensity;     // windowed intensity = texel * x + y, then clamped to 0..1
// Clip planes in texture space (src/scene/scene-cuts.ts, textureSpacePlanes): dot(xyz, p) > w is cut.
#define MAX_CLIP_PLANES 6
uniform int u_volumeClipCount;
uniform vec4 u_volumeClipPlanes[MAX_CLIP_PLANES];
#ifdef BVV_BRICKS
// Empty-space skipping: the including file defines `float brickDistance(vec3 cell)`, the distance
// in bricks (Chebyshev) from a brick of the grid in src/volume/brick-grid.ts to the nearest one the
// window does not map wholly to 0 (brickDistances): 0 for such a brick.
uniform bool u_skipEmpty;
uniform vec3 u_brickCells;           // bricks per unit of texture space (dims / brick voxels)
uniform vec3 u_brickCount;           // bricks along each axis (integers)
// The box (texture space) of the bricks the window does not map to 0: outside it a sample adds 0.
uniform vec3 u_occupiedMin;
uniform vec3 u_occupiedMax;

#endif

#include "ray.glsl"
#include "depth-packing.glsl"
#include "raymarch-layers.glsl"

// Vrgb of equation 2: the windowed value as grey, or (BVV_VOLUME_COLORMAP, `colormap`) through a
// colour map of the lookup texture, at the nearest of its 256 colours.
#ifdef BVV_VOLUME_COLORMAP
#include "colormap.glsl"
uniform float u_volumeColormapRow;
#define VOLUME_COLOUR(v) colormapLookup(u_volumeColormapRow, v)
#else
#define VOLUME_COLOUR(v) vec3(v)
#endif
// BVV_RGB_VOLUME (both paths): Vrgb of a colour volume is the sample's own hue at brightness v (the
// projections show v through VOLUME_COLOUR). BVV_OVERLAYS (the including file includes its
// overlay.glsl): the overlay volumes' colour at the sample point replaces their opacity's share of
// Vrgb. Opacity stays the base volume's.
#ifdef BVV_RGB_VOLUME
#define BASE_COLOUR(v) (hueOf(volumeTexel.rgb) * (v))
#else
#define BASE_COLOUR(v) VOLUME_COLOUR(v)
#endif
#ifdef BVV_OVERLAYS
#define SAMPLE_COLOUR(v, p) overlaid(BASE_COLOUR(v), p)
#else
#define SAMPLE_COLOUR(v, p) BASE_COLOUR(v)
#endif

// Narrows [sStart, sStop] of the ray to what no clip plane cuts; false when nothing is left.
bool clipRay(Ray ray, inout float sStart, inout float sStop) {
  for (int i = 0; i < MAX_CLIP_PLANES; i++) {
    if (i >= u_volumeClipCount) break;
    vec4 plane = u_volumeClipPlanes[i];
    float inside = plane.w - dot(plane.xyz, ray.origin);  // > 0 where the ray starts uncut
    float rate = dot(plane.xyz, ray.direction);
    if (abs(rate) < 1e-12) {
      if (inside < 0.0) return false;
    } else if (rate > 0.0) {
      sStop = min(sStop, inside / rate);
    } else {
      sStart = max(sStart, inside / rate);
    }
  }
  return sStop > sStart;
}

#ifdef BVV_BRICKS
// Whether the window maps all of the brick holding `p` to 0, and where the ray leaves it: for an
// empty brick at distance d, where it leaves the cube of bricks within d - 1 of it (all empty), so
// one step leaps over them.
float brickExit(Ray ray, vec3 p, out bool empty) {
  vec3 cell = clamp(floor(p * u_brickCells), vec3(0.0), u_brickCount - 1.0);
  float away = brickDistance(cell);
  empty = away > 0.0;
  float reach = max(away - 1.0, 0.0);
  vec3 safe = vec3(
    abs(ray.direction.x) > 1e-9 ? ray.direction.x : 1e-9,
    abs(ray.direction.y) > 1e-9 ? ray.direction.y : 1e-9,
    abs(ray.direction.z) > 1e-9 ? ray.direction.z : 1e-9);
  vec3 bound = mix(cell - reach, min(cell + 1.0 + reach, u_brickCount), step(0.0, safe)) / u_brickCells;
  vec3 t = (min(bound, vec3(1.0)) - ray.origin) / safe;
  return min(min(t.x, t.y), t.z);
}
#endif

// The ray through the volume, composed with the translucent layers it crosses, in depth order.
// Returns false where the cube does not cover the pixel.
bool marchVolume(vec2 uv, inout vec4 accumulated) {
  vec3 nearPoint = v_nearH.xyz / v_nearH.w;
  vec3 farPoint = v_farH.xyz / v_farH.w;
  Ray ray;
  if (u_exitFromTexture) {
    vec4 exitPoint = TEXTURE2D(u_exitTexture, uv);
    if (exitPoint.a < 0.5) return false;
    ray = rayBetween(nearPoint, exitPoint.xyz);
  } else {
    vec2 span = slabSpan(nearPoint, farPoint - nearPoint);
    if (span.y <= span.x) return false;
    ray = rayBetween(nearPoint, nearPoint + span.y * (farPoint - nearPoint));
  }
  float windowDepth = depthFromTexel(TEXTURE2D(u_geometryDepth, uv), u_packedDepth);
  float sEnd = 1.0;
  if (windowDepth < 1.0) {
    // The homogeneous point is linear in window depth along the pixel ray.
    vec4 hitH = mix(v_nearH, v_farH, windowDepth);
    sEnd = rayParameter(ray, hitH.xyz / hitH.w);
  }
  float rayMm = length(u_textureToMm * ray.direction);
  float ds = u_stepMm / max(rayMm, 1e-6);
  float sampleAlpha = u_opacity / u_steps;
  float maxSamples = float(u_maxSamples);
  // Clip planes shorten the ray rather than drop samples: a cut costs nothing. The samples left keep
  // their places on the unclipped ray's grid, so what the planes do not cut is unchanged.
  float sClipStart = ray.sEnter;
  if (!clipRay(ray, sClipStart, sEnd)) return false;
#if defined(BVV_BRICKS) && !defined(BVV_PROJECTION)
  // The paper's compositing adds nothing where every sample is 0: the march covers only the box of
  // the non-empty bricks (the samples keep their places). A ray that misses the box costs nothing,
  // where it would have walked every brick along it (most of the frame's work outside a brain).
  // (Not for the projections: their picture of an empty ray is not "nothing".)
  if (u_skipEmpty) {
    vec2 occupied = boxSpan(ray.origin, ray.direction, u_occupiedMin, u_occupiedMax);
    sClipStart = max(sClipStart, occupied.x);
    sEnd = min(sEnd, occupied.y);
    if (sEnd <= sClipStart) return false;
  }
#endif

  // Samples sit at sEnter + k ds whatever the layers. One loop, each step either composes the next
  // layer (once the march has passed it, or has ended) or takes a sample: no nested loops, which
  // some GLSL compilers unroll into very large shaders.
#if BVV_LAYERS > 0
  int layer = 0;
  float nextS = u_layerCount > 0 ? layerParameter(ray, layerDepthAt(0)) : S_NEVER;
#endif
  float k = max(0.0, ceil((sClipStart - ray.sEnter) / ds - 1e-4));
#ifdef BVV_BRICKS
  float brickEndS = -1.0;  // the samples before this lie in the current (non-empty) brick
#endif
#ifdef BVV_PROJECTION
  float extreme = BVV_PROJECTION == 1 ? 0.0 : 1.0;
  bool sampled = false;
#endif
  for (int i = 0; i < BVV_MAX_SAMPLES + BVV_LAYERS; i++) {
    if (accumulated.a >= 1.0) break;
    float s = ray.sEnter + k * ds;
    bool marchDone = s >= sEnd || k >= maxSamples;
#if BVV_LAYERS > 0
    if (layer < u_layerCount && (nextS <= s || marchDone)) {
      composeLayer(accumulated, layerColourAt(layer));
      layer++;
      nextS = layer < u_layerCount ? layerParameter(ray, layerDepthAt(layer)) : S_NEVER;
      continue;
    }
#endif
    if (marchDone) break;
    vec3 p = ray.origin + s * ray.direction;
#if defined(BVV_BRICKS) && (!defined(BVV_PROJECTION) || BVV_PROJECTION == 1)
    // (Not for the minimum projection: the bricks skipped hold its minimum, 0.)
    if (u_skipEmpty && s >= brickEndS) {
      bool empty;
      brickEndS = brickExit(ray, p, empty);
      if (empty) {
        // Every sample up to the brick's exit adds nothing: go on with the first one past it, on
        // the same sample grid, so the picture is the one without skipping.
        k = max(k + 1.0, ceil((brickEndS - ray.sEnter) / ds));
        continue;
      }
    }
#endif
    float v = clamp(sampleVolume(p) * u_texelToIntensity.x + u_texelToIntensity.y, 0.0, 1.0);
#ifdef BVV_PROJECTION
    extreme = BVV_PROJECTION == 1 ? max(extreme, v) : min(extreme, v);
    sampled = true;
    k += 1.0;
    // Nothing can pass the brightest (or the darkest) value.
    if (BVV_PROJECTION == 1 ? extreme >= 1.0 : extreme <= 0.0) break;
    continue;
#endif
    float sa = v * sampleAlpha;                       // (1) Sa = Va * Of / s
    vec3 srgb = SAMPLE_COLOUR(v, p) * sa * u_light;   // (2) Srgb = Vrgb * Sa * Lf
    accumulated.rgb += (1.0 - accumulated.a) * srgb;  // (3)
    accumulated.a += sa;                              // (4)
    k += 1.0;
#if defined(BVV_BRICKS) && BVV_LAYERS == 0 && !defined(BVV_PROJECTION)
    // The next sample in the same iteration while it stays inside this (non-empty) brick and the
    // march: half the loop's bookkeeping per sample (9 % of the paper T1's frame at 1 sample/voxel).
    float s2 = s + ds;
    if (accumulated.a < 1.0 && s2 < brickEndS && s2 < sEnd && k < maxSamples) {
      vec3 p2 = p + ds * ray.direction;
      float v2 = clamp(sampleVolume(p2) * u_texelToIntensity.x + u_texelToIntensity.y, 0.0, 1.0);
      float sa2 = v2 * sampleAlpha;
      accumulated.rgb += (1.0 - accumulated.a) * (SAMPLE_COLOUR(v2, p2) * sa2 * u_light);
      accumulated.a += sa2;
      k += 1.0;
    }
#endif
  }
#ifdef BVV_PROJECTION
  // The projection behind the layers the march composed in front of it.
  float e = sampled ? extreme : 0.0;
  float a = min(accumulated.a, 1.0);
  accumulated.rgb += (1.0 - a) * VOLUME_COLOUR(e) * u_light;
  accumulated.a = a + (1.0 - a) * e;
#endif
  return true;
}

void main() {
  vec2 uv = gl_FragCoord.xy / u_targetPx;
  vec4 geometry = TEXTURE2D(u_geometryColour, uv);
  vec3 behind = geometry.rgb + (1.0 - geometry.a) * u_background;
  readLayers(uv);
  vec4 accumulated = vec4(0.0);
  if (!(u_hasVolume && marchVolume(uv, accumulated))) {
    // No volume on this pixel: the translucent layers in depth order over the opaque geometry.
    for (int layer = 0; layer < BVV_LAYERS; layer++) {
      if (layer >= u_layerCount) break;
      composeLayer(accumulated, layerColour[layer]);
    }
  }
  float covered = min(accumulated.a, 1.0);
  FRAG_COLOUR = vec4(min(accumulated.rgb + (1.0 - covered) * behind, vec3(1.0)), 1.0);
}
