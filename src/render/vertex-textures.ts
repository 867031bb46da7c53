// WebGL2: a copy of a tract vertex buffer (and its scalars) in textures, for vertex shaders that fetch
// the vertices they need by gl_VertexID (tubes and wide lines: six corners per segment) instead of
// instanced attributes. SwiftShader runs every instance of an instanced draw as a draw of its own; a
// quad per segment of a 10k-tract layer cost seconds a frame in instance overhead alone.
import { FIBRE_VERTEX_BYTES } from '../tracts/fibre-geometry.js';
import type { GpuResourceRegistry } from './gpu-resources.js';

/** A buffer's copy in a texture, `width` texels a row, texel i = element i of the buffer. */
export interface BufferTexture {
  texture: WebGLTexture;
  width: number;
}

/** The vertex buffer as RGB32UI (one 12-byte vertex a texel) and its scalars as R32F (or null). */
export interface VertexTextures {
  vertices: BufferTexture;
  scalars: BufferTexture | null;
}

/**
 * Copies `elements` elements of `texelBytes` bytes from `buffer` into a new texture on the GPU
 * (through PIXEL_UNPACK_BUFFER: nothing comes back to the CPU). Null when it does not fit a texture.
 */
function bufferTexture(
  gl: WebGL2RenderingContext,
  registry: GpuResourceRegistry,
  buffer: WebGLBuffer,
  elements: number,
  texel: { bytes: number; internalFormat: number; format: number; type: number },
): BufferTexture | null {
  const maxSize = gl.getParameter(gl.MAX_TEXTURE_SIZE) as number;
  const width = Math.max(1, Math.min(elements, maxSize));
  const rows = Math.ceil(elements / width);
  if (rows > maxSize) return null;
  const texture = registry.track('texture', gl.createTexture()!, width * rows * texel.bytes);
  gl.bindTexture(gl.TEXTURE_2D, texture);
  gl.texStorage2D(gl.TEXTURE_2D, 1, texel.internalFormat, width, rows);
  for (const [name, value] of [
    [gl.TEXTURE_MIN_FILTER, gl.NEAREST],
    [gl.TEXTURE_MAG_FILTER, gl.NEAREST],
    [gl.TEXTURE_WRAP_S, gl.CLAMP_TO_EDGE],
    [gl.TEXTURE_WRAP_T, gl.CLAMP_TO_EDGE],
  ] as const) {
    gl.texParameteri(gl.TEXTURE_2D, name, value);
  }
  gl.bindBuffer(gl.PIXEL_UNPACK_BUFFER, buffer);
  gl.pixelStorei(gl.UNPACK_ALIGNMENT, 4);
  const fullRows = Math.floor(elements / width);
  if (fullRows > 0) gl.texSubImage2D(gl.TEXTURE_2D, 0, 0, 0, width, fullRows, texel.format, texel.type, 0);
  const rest = elements - fullRows * width;
  if (rest > 0) gl.texSubImage2D(gl.TEXTURE_2D, 0, 0, fullRows, rest, 1, texel.format, texel.type, fullRows * width * texel.bytes);
  gl.bindBuffer(gl.PIXEL_UNPACK_BUFFER, null);
  gl.bindTexture(gl.TEXTURE_2D, null);
  return { texture, width };
}

/** Copies a vertex buffer of `vertexCount` vertices (padding included) and its scalar buffer into textures. */
export function createVertexTextures(
  gl: WebGL2RenderingContext,
  registry: GpuResourceRegistry,
  vertices: WebGLBuffer,
  scalars: WebGLBuffer | null,
  vertexCount: number,
): VertexTextures | null {
  const vertexTexture = bufferTexture(gl, registry, vertices, vertexCount, {
    bytes: FIBRE_VERTEX_BYTES,
    internalFormat: gl.RGB32UI,
    format: gl.RGB_INTEGER,
    type: gl.UNSIGNED_INT,
  });
  if (!vertexTexture) return null;
  const scalarTexture = scalars ? bufferTexture(gl, registry, scalars, vertexCount, { bytes: 4, internalFormat: gl.R32F, format: gl.RED, type: gl.FLOAT }) : null;
  if (scalars && !scalarTexture) {
    registry.release(vertexTexture.texture);
    return null;
  }
  return { vertices: vertexTexture, scalars: scalarTexture };
}

/** Copies `elements` bytes of `buffer` (one a vertex) into a new R8 texture, or null when it does not fit one. */
export function byteTexture(gl: WebGL2RenderingContext, registry: GpuResourceRegistry, buffer: WebGLBuffer, elements: number): BufferTexture | null {
  return bufferTexture(gl, registry, buffer, elements, { bytes: 1, internalFormat: gl.R8, format: gl.RED, type: gl.UNSIGNED_BYTE });
}
