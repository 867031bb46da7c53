import * as twgl from 'twgl.js';
import { mat4, vec3 } from 'gl-matrix';
import sliceVert2 from '../../glsl/slice.vert';
import sliceFrag2 from '../../glsl/slice.frag';
import sliceVert1 from '../../glsl/webgl1/slice.vert';
import sliceFrag1 from '../../glsl/webgl1/slice.frag';
import { COLORMAP_NAMES, colormapRow } from '../colour/colormaps.js';
import { cutUniforms, type SceneCuts } from '../scene/scene-cuts.js';
import { cubeBox } from '../scene/volume-space.js';
import type { GL } from './capabilities.js';
import type { VolumeFrameState } from './frame-state.js';
import type { OverlayColours } from './overlay-pass.js';
import type { GpuResourceRegistry } from './gpu-resources.js';
import { peelUniforms, type PeelInputs } from './mesh-pass.js';
import { drawWithDepth, type ColourDepthTargets, type GeometryOutput } from './render-targets.js';
import { withDefines } from './shader-source.js';
import { disableAttributes, trackedBufferInfo, trackedProgram } from './twgl-tracking.js';
import type { VolumeSampler } from './volume-samplers.js';

/** The crosshair's colour, linear RGB. */
export const CROSSHAIR_COLOUR: [number, number, number] = [1, 0.8, 0];

/** One SlicePass.draw: into which target's corner, which volume, with or without peeling. */
export interface SlicePassDraw {
  targets: ColourDepthTargets;
  widthPx: number;
  heightPx: number;
  worldToClip: mat4;
  volume: VolumeSampler;
  volumeFrame: VolumeFrameState;
  cuts: SceneCuts;
  /** Null: opaque slices (and the crosshair) into the geometry target; else one peel of translucent slices. */
  peel: PeelInputs | null;
  /** The overlay volumes' colour over the volume's grid, or null. */
  overlays: OverlayColours | null;
}

/** A rectangle (or, v zero, a line) in world mm: origin and two edges; `axis` is the world axis it is normal to (0 x, 1 y, 2 z). */
export interface WorldRectangle {
  origin: vec3;
  u: vec3;
  v: vec3;
  axis: number;
}

/**
 * The shown slice planes as rectangles over the volume's bounding box in world mm (each fragment
 * samples the volume, and the ones outside its cube are dropped), and the crosshair as three lines
 * across that box. Opaque slices are drawn with a small polygon offset behind the crosshair, which lies in them.
 */
export class SlicePass {
  private readonly programs = new Map<GeometryOutput, twgl.ProgramInfo>();
  private readonly quad: twgl.BufferInfo;
  private readonly line: twgl.BufferInfo;
  private readonly worldToTexture = mat4.create();

  constructor(
    private readonly gl: GL,
    private readonly registry: GpuResourceRegistry,
    private readonly webgl2: boolean,
    /** A 1x1 texture bound to the peel's depth samplers when there is nothing to peel against. */
    private readonly emptyTexture2d: WebGLTexture,
    /** The colour-map lookup texture (src/colour/colormaps.ts), for the volume's `colormap`. */
    private readonly colormaps: WebGLTexture,
    /** WebGL2: a 1x1x1 3D texture for the overlay sampler when no overlay is shown. */
    private readonly emptyTexture3d: WebGLTexture | null = null,
  ) {
    this.quad = trackedBufferInfo(gl, registry, { a_corner: { numComponents: 2, data: new Float32Array([0, 0, 1, 0, 0, 1, 1, 1]) } });
    this.line = trackedBufferInfo(gl, registry, { a_corner: { numComponents: 2, data: new Float32Array([0, 0, 1, 0]) } });
  }

  private program(output: GeometryOutput): twgl.ProgramInfo {
    let program = this.programs.get(output);
    if (!program) {
      const [vertex, fragment] = this.webgl2 ? [sliceVert2, sliceFrag2] : [sliceVert1, sliceFrag1];
      const defines = { BVV_PACK_DEPTH: output === 'packed-depth', BVV_MRT_DEPTH: output === 'mrt' };
      program = trackedProgram(this.gl, this.registry, vertex, withDefines(fragment, defines));
      this.programs.set(output, program);
    }
    return program;
  }

  /** Draws the shown planes (and, opaque, the crosshair); nothing when no plane is shown and no crosshair asked for. */
  draw(request: SlicePassDraw): void {
    const { targets, widthPx, heightPx, cuts, peel } = request;
    const slices = cuts.slices;
    const planes = slicePlanes(request.volumeFrame.space.textureToWorld, slices.point, slices.shown);
    const crosshair = peel === null && slices.crosshair ? crosshairLines(request.volumeFrame.space.textureToWorld, slices.point) : [];
    if (planes.length === 0 && crosshair.length === 0) return;
    const gl = this.gl;
    mat4.invert(this.worldToTexture, request.volumeFrame.space.textureToWorld);
    drawWithDepth(gl, targets, widthPx, heightPx, (output) => {
      const program = this.program(output);
      gl.useProgram(program.program);
      twgl.setUniforms(program, {
        ...request.volume.uniforms(request.volumeFrame.window),
        ...peelUniforms(peel, this.emptyTexture2d),
        ...cutUniforms(cuts, 'slices'),
        u_worldToClip: request.worldToClip,
        u_worldToTexture: this.worldToTexture,
        u_opacity: peel ? slices.opacity : 1,
        u_solid: false,
        u_solidColour: CROSSHAIR_COLOUR,
        u_colormaps: this.colormaps,
        u_colormapCount: COLORMAP_NAMES.length,
        u_colormapped: request.volumeFrame.colormap !== 'grey',
        u_volumeColormapRow: colormapRow(request.volumeFrame.colormap),
        u_hasOverlays: request.overlays !== null,
        u_rgbVolume: request.volume.colour,
        // Every sampler gets a texture of its type: no overlay binds an empty one.
        ...(request.overlays?.uniforms ?? (this.emptyTexture3d ? { u_overlayColours: this.emptyTexture3d } : { u_overlayMosaic: this.emptyTexture2d })),
      });
      if (planes.length > 0) {
        twgl.setBuffersAndAttributes(gl, program, this.quad);
        // NOTE: the crosshair lies in the planes; lines take no polygon offset, so pushing the
        // opaque planes back by a depth unit keeps the crosshair in front of them.
        if (!peel) {
          gl.enable(gl.POLYGON_OFFSET_FILL);
          gl.polygonOffset(1, 1);
        }
        for (const plane of planes) {
          twgl.setUniforms(program, { u_originMm: plane.origin, u_edgeUMm: plane.u, u_edgeVMm: plane.v });
          gl.drawArrays(gl.TRIANGLE_STRIP, 0, 4);
        }
        gl.disable(gl.POLYGON_OFFSET_FILL);
      }
      if (crosshair.length > 0) {
        twgl.setBuffersAndAttributes(gl, program, this.line);
        twgl.setUniforms(program, { u_solid: true });
        for (const line of crosshair) {
          twgl.setUniforms(program, { u_originMm: line.origin, u_edgeUMm: line.u, u_edgeVMm: line.v });
          gl.drawArrays(gl.LINES, 0, 2);
        }
      }
      disableAttributes(gl, program);
    });
  }
}

/** The shown planes through `point` (RAS+ mm) as rectangles over the volume's box; planes outside the box are left out. */
export function slicePlanes(textureToWorld: mat4, point: ArrayLike<number>, shown: readonly boolean[]): WorldRectangle[] {
  const { min, max } = cubeBox(textureToWorld);
  const planes: WorldRectangle[] = [];
  for (let axis = 0; axis < 3; axis++) {
    if (!shown[axis] || point[axis]! < min[axis]! || point[axis]! > max[axis]!) continue;
    const [a, b] = [(axis + 1) % 3, (axis + 2) % 3];
    const origin = vec3.clone(min);
    origin[axis] = point[axis]!;
    const u = vec3.create();
    u[a] = max[a]! - min[a]!;
    const v = vec3.create();
    v[b] = max[b]! - min[b]!;
    planes.push({ origin, u, v, axis });
  }
  return planes;
}

/** Three lines through `point` along the world axes, across the volume's box. */
function crosshairLines(textureToWorld: mat4, point: ArrayLike<number>): WorldRectangle[] {
  const { min, max } = cubeBox(textureToWorld);
  return [0, 1, 2].map((axis) => {
    const origin = vec3.fromValues(point[0]!, point[1]!, point[2]!);
    origin[axis] = min[axis]!;
    const u = vec3.create();
    u[axis] = max[axis]! - min[axis]!;
    return { origin, u, v: vec3.create(), axis };
  });
}
