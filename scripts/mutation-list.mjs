// The mutations `npm run test:mutations` applies (scripts/mutations.mjs), one at a time.
// test/unit/mutation-list.test.ts checks that each still finds its text in its file.

/**
 * Each mutation: a file, one exact text it must find there once, and what replaces it. Small, the
 * kind of slip a change could bring in.
 */
export const MUTATIONS = [
  {
    name: 'camera-distance',
    what: 'camera 7 % closer than the framing rule (distance × 0.93)',
    file: 'src/scene/camera.ts',
    find: 'const distance = fitRadius / Math.sin(halfFov) / clampZoom(pose.zoom);',
    replace: 'const distance = (0.93 * fitRadius) / Math.sin(halfFov) / clampZoom(pose.zoom);',
  },
  {
    name: 'field-of-view',
    what: 'field of view 32° instead of 30°',
    file: 'src/scene/camera.ts',
    find: 'export const FIELD_OF_VIEW_DEG = 30;',
    replace: 'export const FIELD_OF_VIEW_DEG = 32;',
  },
  {
    name: 'half-voxel',
    what: 'texture cube placed at voxel centres instead of voxel corners (half a voxel off)',
    file: 'src/scene/volume-space.ts',
    find: 'mat4.translate(textureToVoxel, textureToVoxel, [-0.5, -0.5, -0.5]);',
    replace: 'mat4.translate(textureToVoxel, textureToVoxel, [0, 0, 0]);',
  },
  {
    name: 'step-length',
    what: 'samples 10 % further apart than longest edge / steps',
    file: 'src/render/raymarch-pass.ts',
    find: 'u_stepMm: volumeFrame.stepEdgeMm / steps,',
    replace: 'u_stepMm: (1.1 * volumeFrame.stepEdgeMm) / steps,',
  },
  {
    name: 'opacity-factor',
    what: 'opacity factor Of 5 % too high in equation 1',
    file: 'glsl/raymarch-main.glsl',
    find: 'float sampleAlpha = u_opacity / u_steps;',
    replace: 'float sampleAlpha = u_opacity * 1.05 / u_steps;',
  },
  {
    name: 'fibre-depth',
    what: 'the ray ignores the fibres\' depth (runs on to the exit)',
    file: 'glsl/raymarch-main.glsl',
    find: 'if (windowDepth < 1.0) {',
    replace: 'if (windowDepth < 0.0) {',
  },
  {
    name: 'fibre-half-voxel',
    what: 'fibres drawn 1 mm (half a 2 mm voxel) off along every axis',
    file: 'glsl/fibre-vertex.glsl',
    find: 'return world.xyz / world.w + u_tractOffsetMm;',
    replace: 'return world.xyz / world.w + u_tractOffsetMm + 1.0;',
  },
  {
    name: 'fibre-colour',
    what: 'tract colour channels swapped (|dy|, |dx|, |dz|)',
    file: 'src/tracts/fibre-geometry.ts',
    find: 'return [Math.round((d[0]! / norm) * 255), Math.round((d[1]! / norm) * 255), Math.round((d[2]! / norm) * 255)];',
    replace: 'return [Math.round((d[1]! / norm) * 255), Math.round((d[0]! / norm) * 255), Math.round((d[2]! / norm) * 255)];',
  },
  {
    name: 'slice-order',
    what: 'WebGL1 mosaic: slices stored in reverse order',
    file: 'src/volume/mosaic.ts',
    find: 'const z0 = k * fz;',
    replace: 'const z0 = (nz - 1 - k) * fz;',
  },
  {
    name: 'tile-clamp',
    what: 'WebGL1 mosaic: samples not clamped inside their tile (filtering bleeds across tiles)',
    file: 'glsl/mosaic-sampling.glsl',
    find: 'vec2 inTile = clamp(texel, vec2(0.5), tiles.xy - 0.5);',
    replace: 'vec2 inTile = texel;',
  },
  {
    name: 'nan-as-zero',
    what: 'NaN/Inf voxels drawn as 0 instead of the lowest value (WebGL2)',
    file: 'src/volume/volume-texture.ts',
    find: 'replacement = Number.isFinite(replacement) ? sign * replacement : 0;',
    replace: 'replacement = 0;',
  },
  {
    name: 'lut-index',
    what: 'colour-map row index off by one: every map reads the next one (grey reads hot)',
    file: 'src/colour/colormaps.ts',
    find: 'return COLORMAP_NAMES.indexOf(name);',
    replace: 'return (COLORMAP_NAMES.indexOf(name) + 1) % COLORMAP_NAMES.length;',
  },
  {
    name: 'headlight-ambient',
    what: 'mesh headlight ambient share 0.35 instead of 0.3',
    file: 'glsl/mesh-frag-main.glsl',
    find: 'const float AMBIENT = 0.3;',
    replace: 'const float AMBIENT = 0.35;',
  },
  {
    name: 'node-radius',
    what: 'network node spheres 10 % larger',
    file: 'src/render/mesh-geometry.ts',
    find: 'export const DEFAULT_NETWORK_STYLE: NetworkStyle = { nodeRadiusMm: 3, edgeRadiusMm: 1.2 };',
    replace: 'export const DEFAULT_NETWORK_STYLE: NetworkStyle = { nodeRadiusMm: 3.3, edgeRadiusMm: 1.2 };',
  },
];
