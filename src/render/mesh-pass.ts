import * as twgl from 'twgl.js';
import { mat3, mat4 } from 'gl-matrix';
import meshVert2 from '../../glsl/mesh.vert';
import meshFrag2 from '../../glsl/mesh.frag';
import meshVert1 from '../../glsl/webgl1/mesh.vert';
import meshFrag1 from '../../glsl/webgl1/mesh.frag';
import { COLORMAP_NAMES, colormapRow, surfaceColormapSpan } from '../colour/colormaps.js';
import type { GL } from './capabilities.js';
import type { MeshFrameState } from './frame-state.js';
import type { GpuResourceRegistry } from './gpu-resources.js';
import { MESH_VERTEX_BYTES, type MeshGeometry } from './mesh-geometry.js';
import { drawWithDepth, type ColourDepthTargets } from './render-targets.js';
import { withDefines } from './shader-source.js';
import { cutUniforms, type SceneCuts } from '../scene/scene-cuts.js';
import { disableAttributes, trackedBuffer, trackedProgram } from './twgl-tracking.js';

/** Colour maps the mesh shader knows, by their uniform value. */

/** One viewer's mesh on the GPU: an interleaved vertex buffer and 32-bit indices. */
export class MeshBuffers {
  readonly vertices: WebGLBuffer;
  readonly indices: WebGLBuffer;
  readonly indexCount: number;

  constructor(
    gl: GL,
    private readonly registry: GpuResourceRegistry,
    geometry: MeshGeometry,
  ) {
    this.vertices = trackedBuffer(gl, registry, gl.ARRAY_BUFFER, geometry.vertices);
    this.indices = trackedBuffer(gl, registry, gl.ELEMENT_ARRAY_BUFFER, geometry.indices);
    this.indexCount = geometry.indices.length;
  }

  dispose(): void {
    this.registry.release(this.vertices);
    this.registry.release(this.indices);
  }
}

/** A mesh to draw this frame: its buffers and its frame state. */
export interface MeshDraw {
  buffers: MeshBuffers;
  state: MeshFrameState;
}

/** Where a peel pass reads the layer in front (null for the first, else packed) and the opaque geometry's depth. */
/** The uniforms of glsl/peel.glsl for a peel (null: no peeling); `empty` stands in for missing depth textures. */
export function peelUniforms(peel: PeelInputs | null, empty: WebGLTexture): Record<string, unknown> {
  return {
    u_peel: peel !== null,
    u_hasPrevious: (peel?.previousDepth ?? null) !== null,
    u_previousDepth: peel?.previousDepth ?? empty,
    u_opaqueDepth: peel?.opaqueDepth ?? empty,
    // Peel layers always hold packed depth (src/render/pipeline.ts).
    u_previousPacked: true,
    u_opaquePacked: peel?.opaquePacked ?? false,
    u_targetPx: peel?.targetSize ?? [1, 1],
  };
}

export interface PeelInputs {
  previousDepth: WebGLTexture | null;
  opaqueDepth: WebGLTexture;
  opaquePacked: boolean;
  targetSize: [number, number];
}

/** One MeshPass.draw: which meshes, into which target's corner, seen from where. */
export interface MeshPassDraw {
  targets: ColourDepthTargets;
  /** The corner of the targets drawn into, device pixels. */
  widthPx: number;
  heightPx: number;
  meshes: MeshDraw[];
  worldToClip: mat4;
  /** The camera's position (world mm), for the headlight. */
  eyeWorld: ArrayLike<number>;
  /** Depth peeling of translucent meshes; null for opaque ones. */
  peel: PeelInputs | null;
  cuts: SceneCuts;
}

/**
 * Surfaces and the network as lit triangle meshes. Opaque meshes go into the same colour + depth
 * target as the fibres, so the raymarch stops at them exactly as at the fibres. Translucent ones are
 * depth-peeled: each peel keeps, per pixel, the nearest surface fragment behind the previous layer
 * and in front of the opaque geometry, so the raymarch can compose volume and surface layers in
 * depth order and a translucent cortex never hides the fibres inside it. Layer depths are packed
 * into RGBA8 by a second draw rather than read from depth textures: the peel compares a surface
 * with itself, which needs the exact 24 bits our own packing keeps (WebKit's depth textures do not
 * read back exactly enough for that).
 */
export class MeshPass {
  private readonly program: twgl.ProgramInfo;
  /** The same meshes again, writing their packed window depth into a target pair's packed half. */
  private readonly depthProgram: twgl.ProgramInfo;
  /** Colour and packed depth in one draw (WebGL2 peel layers); compiled on first use. */
  private mrtProgram: twgl.ProgramInfo | null = null;
  private readonly fragmentSource: string;
  private readonly vertexSource: string;
  private readonly layerToWorld = mat4.create();
  private readonly normalToWorld = mat3.create();

  constructor(
    private readonly gl: GL,
    private readonly registry: GpuResourceRegistry,
    webgl2: boolean,
    /** The colour-map lookup texture (src/colour/colormaps.ts). */
    private readonly colormaps: WebGLTexture,
    /** A 1x1 texture bound to the peel's depth samplers when there is nothing to peel against. */
    private readonly emptyTexture2d: WebGLTexture,
  ) {
    const [vertex, fragment] = webgl2 ? [meshVert2, meshFrag2] : [meshVert1, meshFrag1];
    this.vertexSource = vertex;
    this.fragmentSource = fragment;
    this.program = trackedProgram(gl, registry, vertex, fragment);
    this.depthProgram = trackedProgram(gl, registry, vertex, withDefines(fragment, { BVV_PACK_DEPTH: true }));
  }

  /**
   * Draws the meshes into the corner of the targets with depth test and depth writes (then, without
   * depth textures, once more to pack their depth). With `peel`, only fragments between the previous
   * layer and the opaque depth survive.
   */
  draw(request: MeshPassDraw): void {
    const { targets, widthPx, heightPx, meshes } = request;
    if (meshes.length === 0) return;
    drawWithDepth(this.gl, targets, widthPx, heightPx, (output) => {
      this.drawWith(output === 'mrt' ? this.mrtProgramInfo() : output === 'packed-depth' ? this.depthProgram : this.program, request);
    });
  }

  private mrtProgramInfo(): twgl.ProgramInfo {
    this.mrtProgram ??= trackedProgram(this.gl, this.registry, this.vertexSource, withDefines(this.fragmentSource, { BVV_MRT_DEPTH: true }));
    return this.mrtProgram;
  }

  private drawWith(program: twgl.ProgramInfo, { meshes, worldToClip, eyeWorld, peel, cuts }: MeshPassDraw): void {
    const gl = this.gl;
    const empty = this.emptyTexture2d;
    gl.useProgram(program.program);
    twgl.setUniforms(program, {
      u_worldToClip: worldToClip,
      u_eyeWorld: eyeWorld,
      ...peelUniforms(peel, empty),
      u_colormaps: this.colormaps,
      u_colormapCount: COLORMAP_NAMES.length,
    });
    for (const { buffers, state } of meshes) {
      if (state.transform) mat4.copy(this.layerToWorld, state.transform);
      else mat4.identity(this.layerToWorld);
      mat3.normalFromMat4(this.normalToWorld, this.layerToWorld);
      twgl.setUniforms(program, {
        ...cutUniforms(cuts, state.kind),
        u_layerToWorld: this.layerToWorld,
        u_normalToWorld: this.normalToWorld,
        u_minScalar: state.minScalar,
        u_opacity: peel ? state.opacity : 1,
        u_overlay: state.overlay !== null,
        u_overlayRange: state.overlay ? [state.overlay.min, state.overlay.max] : [0, 1],
        u_overlayThreshold: state.overlay?.threshold ?? 0,
        u_colormapRow: colormapRow(state.overlay?.colormap ?? 'grey'),
        u_colormapSpan: surfaceColormapSpan(state.overlay?.colormap ?? 'grey'),
      });
      twgl.setBuffersAndAttributes(gl, program, {
        numElements: buffers.indexCount,
        elementType: gl.UNSIGNED_INT,
        indices: buffers.indices,
        attribs: {
          a_position: { buffer: buffers.vertices, numComponents: 3, type: gl.FLOAT, stride: MESH_VERTEX_BYTES, offset: 0 },
          a_normal: { buffer: buffers.vertices, numComponents: 3, type: gl.BYTE, normalize: true, stride: MESH_VERTEX_BYTES, offset: 12 },
          a_colour: { buffer: buffers.vertices, numComponents: 4, type: gl.UNSIGNED_BYTE, normalize: true, stride: MESH_VERTEX_BYTES, offset: 16 },
          a_scalar: { buffer: buffers.vertices, numComponents: 1, type: gl.FLOAT, stride: MESH_VERTEX_BYTES, offset: 20 },
        },
      });
      gl.drawElements(gl.TRIANGLES, buffers.indexCount, gl.UNSIGNED_INT, 0);
    }
    disableAttributes(gl, program);
  }
}

/** Clears the corner of a target pair to "nothing here": transparent colour, far depth. */
export function clearTargets(gl: GL, targets: ColourDepthTargets, width: number, height: number): void {
  gl.clearColor(0, 0, 0, 0);
  gl.clearDepth(1);
  gl.depthMask(true);
  if (targets.packed) {
    targets.packed.bind(width, height);
    gl.clear(gl.COLOR_BUFFER_BIT);
  }
  targets.colour.bind(width, height);
  gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
}
