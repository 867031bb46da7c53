// Depth peeling of translucent geometry (meshes and tract layers): a peel keeps, per pixel, only the
// fragments behind the previous layer and in front of the opaque geometry. The including file
// defines TEXTURE2D and includes depth-packing.glsl first.
uniform bool u_peel;
uniform bool u_hasPrevious;        // false for the first layer: nothing in front
uniform sampler2D u_previousDepth; // the layer in front
uniform sampler2D u_opaqueDepth;   // fibres and meshes drawn opaque
uniform bool u_previousPacked;     // the layer in front holds packed RGBA8 depth
uniform bool u_opaquePacked;       // the opaque depth is packed RGBA8 (no depth textures)
uniform vec2 u_targetPx;

/** Peeled depths must differ by this much to count as a new layer (packed depth keeps 24 bits). */
const float PEEL_EPSILON = 2.0e-7;

// True when this fragment, at window depth `depth` (gl_FragCoord.z, or what a tube writes as its
// depth), is not part of the layer being peeled.
bool peeledAway(float depth) {
  if (!u_peel) return false;
  vec2 uv = gl_FragCoord.xy / u_targetPx;
  float previous = u_hasPrevious ? depthFromTexel(TEXTURE2D(u_previousDepth, uv), u_previousPacked) : 0.0;
  if (depth <= previous + PEEL_EPSILON) return true;
  return depth >= depthFromTexel(TEXTURE2D(u_opaqueDepth, uv), u_opaquePacked);
}

// What a fragment that survived the peel writes of its window depth, in the main function before its
// colour: BVV_PACK_DEPTH (the second draw of a packed target) writes the packed depth instead of the
// colour and returns; FRAG_PACKED_DEPTH (WebGL2 peel layers, two render targets) writes it beside the
// colour; otherwise nothing.
#if defined(BVV_PACK_DEPTH)
#define WRITE_PACKED_DEPTH(depth) FRAG_COLOUR = packDepth(depth); return
#elif defined(FRAG_PACKED_DEPTH)
#define WRITE_PACKED_DEPTH(depth) FRAG_PACKED_DEPTH = packDepth(depth)
#else
#define WRITE_PACKED_DEPTH(depth)
#endif
