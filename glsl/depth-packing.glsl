// Window depth in [0, 1) packed into 24 bits of RGB (8 per channel), alpha 1 = "a fibre is here".
// Not one 8-bit channel: the original viewer kept depth in 8 bits and fibres z-fought the volume.
vec4 packDepth(float depth) {
  vec3 scaled = floor(clamp(depth, 0.0, 1.0 - 1.0 / 16777216.0) * vec3(256.0, 65536.0, 16777216.0));
  vec3 bytes = mod(scaled, 256.0);
  return vec4(bytes / 255.0, 1.0);
}

float unpackDepth(vec4 encoded) {
  vec3 bytes = floor(encoded.rgb * 255.0 + 0.5);
  return dot(bytes, vec3(1.0 / 256.0, 1.0 / 65536.0, 1.0 / 16777216.0));
}

// Window depth from a texel of a depth target: a depth texture's red channel, or a packed RGBA8
// texel (alpha 0 = nothing drawn there: far).
float depthFromTexel(vec4 texel, bool isPacked) {
  if (!isPacked) return texel.r;
  return texel.a > 0.5 ? unpackDepth(texel) : 1.0;
}
