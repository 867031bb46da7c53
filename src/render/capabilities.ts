/** Which rendering path a viewer uses. */
export type RendererKind = 'webgl2' | 'webgl1';
/** What the `renderer` attribute asks for. */
export type RendererRequest = 'auto' | RendererKind;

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

/** Reads the limits and turns on the extensions the WebGL2 path uses; null if a needed one is missing. */
export function webgl2Capabilities(gl: WebGL2RenderingContext): Webgl2Capabilities | null {
  const floatLinear = gl.getExtension('OES_texture_float_linear') !== null;
  const colorFloat = gl.getExtension('EXT_color_buffer_float') !== null;
  const colorHalf = colorFloat || gl.getExtension('EXT_color_buffer_half_float') !== null;
  if (!colorHalf) return null;
  return {
    kind: 'webgl2',
    max3dTextureSize: gl.getParameter(gl.MAX_3D_TEXTURE_SIZE) as number,
    maxTextureSize: gl.getParameter(gl.MAX_TEXTURE_SIZE) as number,
    floatLinear,
    exitFormat: colorFloat ? 'rgba32f' : 'rgba16f',
  };
}
