// Translucent surface layers peeled in depth order (BVV_LAYERS of them at most): each has a
// premultiplied colour and a window depth, always packed into RGBA8 (see MeshPass). The including shader defines BVV_LAYERS
// and TEXTURE2D, declares v_nearH / v_farH, and includes depth-packing.glsl first.
uniform int u_layerCount;
#if BVV_LAYERS > 0
uniform sampler2D u_layerColour0;
uniform sampler2D u_layerDepth0;
#endif
#if BVV_LAYERS > 1
uniform sampler2D u_layerColour1;
uniform sampler2D u_layerDepth1;
#endif
#if BVV_LAYERS > 2
uniform sampler2D u_layerColour2;
uniform sampler2D u_layerDepth2;
#endif
#if BVV_LAYERS > 3
uniform sampler2D u_layerColour3;
uniform sampler2D u_layerDepth3;
#endif

vec4 layerColour[BVV_LAYERS + 1];
float layerDepth[BVV_LAYERS + 1];

void readLayers(vec2 uv) {
#if BVV_LAYERS > 0
  layerColour[0] = TEXTURE2D(u_layerColour0, uv);
  layerDepth[0] = depthFromTexel(TEXTURE2D(u_layerDepth0, uv), true);
#endif
#if BVV_LAYERS > 1
  layerColour[1] = TEXTURE2D(u_layerColour1, uv);
  layerDepth[1] = depthFromTexel(TEXTURE2D(u_layerDepth1, uv), true);
#endif
#if BVV_LAYERS > 2
  layerColour[2] = TEXTURE2D(u_layerColour2, uv);
  layerDepth[2] = depthFromTexel(TEXTURE2D(u_layerDepth2, uv), true);
#endif
#if BVV_LAYERS > 3
  layerColour[3] = TEXTURE2D(u_layerColour3, uv);
  layerDepth[3] = depthFromTexel(TEXTURE2D(u_layerDepth3, uv), true);
#endif
  layerColour[BVV_LAYERS] = vec4(0.0);
  layerDepth[BVV_LAYERS] = 1.0;
}

// The layer arrays at a non-constant index: GLSL ES 1.00 indexes arrays by loop indices only.
vec4 layerColourAt(int i) {
  if (i == 0) return layerColour[0];
#if BVV_LAYERS > 1
  if (i == 1) return layerColour[1];
#endif
#if BVV_LAYERS > 2
  if (i == 2) return layerColour[2];
#endif
#if BVV_LAYERS > 3
  if (i == 3) return layerColour[3];
#endif
  return vec4(0.0);
}

float layerDepthAt(int i) {
  if (i == 0) return layerDepth[0];
#if BVV_LAYERS > 1
  if (i == 1) return layerDepth[1];
#endif
#if BVV_LAYERS > 2
  if (i == 2) return layerDepth[2];
#endif
#if BVV_LAYERS > 3
  if (i == 3) return layerDepth[3];
#endif
  return 1.0;
}

// Front-to-back "over" of a premultiplied layer.
void composeLayer(inout vec4 accumulated, vec4 colour) {
  float a = min(accumulated.a, 1.0);
  accumulated.rgb += (1.0 - a) * colour.rgb;
  accumulated.a = a + (1.0 - a) * colour.a;
}

// A ray parameter past every sample (samples lie at s <= 1): a layer that is empty, or none left.
const float S_NEVER = 2.0;

// Ray parameter of a layer's surface at window `depth` on this pixel's ray (S_NEVER if the layer is empty).
float layerParameter(Ray ray, float depth) {
  if (depth >= 1.0) return S_NEVER;
  vec4 hitH = mix(v_nearH, v_farH, depth);
  return rayParameter(ray, hitH.xyz / hitH.w);
}
