import { testHooks } from '../test-hooks.js';

export type { RendererKind, RendererRequest } from '../types.js';

/** Either WebGL context. */
export type GL = WebGLRenderingContext | WebGL2RenderingContext;

/** Context attributes of every viewer: opaque, no MSAA (the passes resolve their own targets). */
export const CONTEXT_ATTRIBUTES: WebGLContextAttributes = {
  alpha: false,
  antialias: false,
  depth: false,
  stencil: false,
  premultipliedAlpha: false,
  preserveDrawingBuffer: false,
  powerPreference: 'high-performance',
};

/** Largest mosaic side a fragment shader without highp can address to about half a texel. */
export const MEDIUMP_MAX_MOSAIC_SIZE = 1024;

/** What the WebGL2 path needs to know about the device. */
export interface Webgl2Capabilities {
  kind: 'webgl2';
  max3dTextureSize: number;
  maxTextureSize: number;
  /** R32F textures can be filtered linearly (OES_texture_float_linear). */
  floatLinear: boolean;
  /** Float colour targets can be rendered to (EXT_color_buffer_float); else RGBA16F via the half-float extension. */
  exitFormat: 'rgba32f' | 'rgba16f';
}

/** What the WebGL1 (mosaic) path needs to know about the device. */
export interface Webgl1Capabilities {
  kind: 'webgl1';
  maxTextureSize: number;
  /** The fragment shader has highp floats; without them the mosaic is capped at MEDIUMP_MAX_MOSAIC_SIZE. */
  highp: boolean;
  /** WEBGL_depth_texture: the opaque geometry's depth is a texture; else it is packed into an RGBA8 target. */
  depthTexture: boolean;
  /** OES_element_index_uint: one 32-bit index buffer; else 16-bit indices drawn in chunks. */
  uintIndices: boolean;
  /** Float target for the colour cube's exit points, or null: the exit is then computed analytically. */
  exitFormat: 'float' | 'half-float' | null;
  /** ANGLE_instanced_arrays: wide lines and tubes (a quad per segment); without it they are drawn as 1-pixel lines. */
  instancing: boolean;
  /** EXT_frag_depth: tubes and endpoint dots write their surface's depth; without it, the depth of their quad. */
  fragDepth: boolean;
}

export type Capabilities = Webgl2Capabilities | Webgl1Capabilities;

/** True when a test made `name` (an extension, or "webgl2" / "highp") unavailable. */
export function disabledForTesting(name: string): boolean {
  return testHooks.disabledExtensions.has(name);
}

/** gl.getExtension, honouring the extensions a test disabled (src/test-hooks.ts). */
export function extension<T = unknown>(gl: GL, name: string): T | null {
  return testHooks.disabledExtensions.has(name) ? null : (gl.getExtension(name) as T | null);
}

/** Reads the limits and turns on the extensions the WebGL2 path uses; null if a needed one is missing. */
export function webgl2Capabilities(gl: WebGL2RenderingContext): Webgl2Capabilities | null {
  const floatLinear = extension(gl, 'OES_texture_float_linear') !== null;
  const colorFloat = extension(gl, 'EXT_color_buffer_float') !== null;
  const colorHalf = colorFloat || extension(gl, 'EXT_color_buffer_half_float') !== null;
  if (!colorHalf) return null;
  return {
    kind: 'webgl2',
    max3dTextureSize: gl.getParameter(gl.MAX_3D_TEXTURE_SIZE) as number,
    maxTextureSize: gl.getParameter(gl.MAX_TEXTURE_SIZE) as number,
    floatLinear,
    exitFormat: colorFloat ? 'rgba32f' : 'rgba16f',
  };
}

/** Reads the limits and turns on the optional extensions of the WebGL1 path (it needs none). */
export function webgl1Capabilities(gl: WebGLRenderingContext): Webgl1Capabilities {
  const high = gl.getShaderPrecisionFormat(gl.FRAGMENT_SHADER, gl.HIGH_FLOAT);
  const forcedMediump = testHooks.disabledExtensions.has('highp');
  let exitFormat: Webgl1Capabilities['exitFormat'] = null;
  if (extension(gl, 'OES_texture_float') && extension(gl, 'WEBGL_color_buffer_float')) exitFormat = 'float';
  else if (extension(gl, 'OES_texture_half_float') && extension(gl, 'EXT_color_buffer_half_float')) exitFormat = 'half-float';
  return {
    kind: 'webgl1',
    maxTextureSize: gl.getParameter(gl.MAX_TEXTURE_SIZE) as number,
    highp: !forcedMediump && (high?.precision ?? 0) > 0,
    depthTexture: extension(gl, 'WEBGL_depth_texture') !== null,
    uintIndices: extension(gl, 'OES_element_index_uint') !== null,
    exitFormat,
    instancing: extension(gl, 'ANGLE_instanced_arrays') !== null,
    fragDepth: extension(gl, 'EXT_frag_depth') !== null,
  };
}

/** Instanced drawing on either context: WebGL2's own, or WebGL1's ANGLE_instanced_arrays. */
export interface Instancing {
  divisor(location: number, divisor: number): void;
  drawArraysInstanced(mode: number, first: number, count: number, instances: number): void;
}

/** The context's instanced drawing, or null (WebGL1 without ANGLE_instanced_arrays). */
export function instancing(gl: GL): Instancing | null {
  if (typeof WebGL2RenderingContext !== 'undefined' && gl instanceof WebGL2RenderingContext) {
    return {
      divisor: (location, divisor) => gl.vertexAttribDivisor(location, divisor),
      drawArraysInstanced: (mode, first, count, instances) => gl.drawArraysInstanced(mode, first, count, instances),
    };
  }
  const ext = extension<ANGLE_instanced_arrays>(gl, 'ANGLE_instanced_arrays');
  if (!ext) return null;
  return {
    divisor: (location, divisor) => ext.vertexAttribDivisorANGLE(location, divisor),
    drawArraysInstanced: (mode, first, count, instances) => ext.drawArraysInstancedANGLE(mode, first, count, instances),
  };
}
