// Vrgb under the overlay volumes (WebGL2): their colour, resampled into the base volume's grid and
// laid over each other (glsl/overlay-resample.frag), premultiplied by their opacity, replaces that
// share of the base colour. Sampled trilinearly at the same texture point as the base volume.
uniform sampler3D u_overlayColours;

vec3 overlaid(vec3 base, vec3 p) {
  vec4 o = texture(u_overlayColours, p);
  return base * (1.0 - o.a) + o.rgb;
}
