import * as twgl from 'twgl.js';
import type { GL } from './capabilities.js';
import type { GpuResourceRegistry } from './gpu-resources.js';

/** A program's two shader sources. */
export interface ShaderPair {
  vertex: string;
  fragment: string;
}

/** Compiles a program with twgl and registers it; a compile or link error throws with the log. */
export function trackedProgram(gl: GL, registry: GpuResourceRegistry, vertexSource: string, fragmentSource: string): twgl.ProgramInfo {
  let log = '';
  const info = twgl.createProgramInfo(gl, [vertexSource, fragmentSource], {
    errorCallback: (message: string) => {
      log += `${message}\n`;
    },
  });
  if (!info) throw new Error(`shader program failed to build:\n${log}`);
  registry.track('program', info.program);
  return info;
}

/** Creates a twgl BufferInfo from typed arrays and registers each buffer with its byte size. */
export function trackedBufferInfo(
  gl: GL,
  registry: GpuResourceRegistry,
  arrays: Record<string, { numComponents: number; data: ArrayBufferView }>,
): twgl.BufferInfo {
  const info = twgl.createBufferInfoFromArrays(gl, arrays);
  for (const [name, spec] of Object.entries(arrays)) {
    if (name === 'indices') continue;
    const buffer = info.attribs?.[name]?.buffer;
    if (buffer) registry.track('buffer', buffer, spec.data.byteLength);
  }
  if (info.indices && arrays.indices) registry.track('buffer', info.indices, arrays.indices.data.byteLength);
  return info;
}

/** Uploads `data` into a new registered buffer. */
export function trackedBuffer(gl: GL, registry: GpuResourceRegistry, target: number, data: ArrayBufferView): WebGLBuffer {
  const buffer = registry.track('buffer', gl.createBuffer()!, data.byteLength);
  gl.bindBuffer(target, buffer);
  gl.bufferData(target, data, gl.STATIC_DRAW);
  gl.bindBuffer(target, null);
  return buffer;
}

/**
 * Turns off the vertex arrays a program's draw turned on. Without VAOs (WebGL1) they stay enabled
 * for the next pass, pointing into this pass's buffers.
 */
export function disableAttributes(gl: GL, program: twgl.ProgramInfo): void {
  for (const location of Object.values(program.attribLocations)) gl.disableVertexAttribArray(location);
}
