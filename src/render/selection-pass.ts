// The regions' selection of a tract layer's streamlines on the GPU (WebGL2): one POINTS draw per
// region over the tractogram's points (glsl/selection.vert tests each segment against the region as
// src/tracts/selection.ts does, in float32) marks each streamline that meets it in one channel of an
// RGBA8 mask (a texel per streamline, four regions per draw target); one readPixels brings the mask
// back and the regions' modes combine there. The CPU rule (regionSelection) stays the reference and
// serves WebGL1, and label volumes whose walk along a segment could exceed the shader's bound.
import * as twgl from 'twgl.js';
import selectionVert from '../../glsl/selection.vert';
import selectionFrag from '../../glsl/selection.frag';
import { labelMask as labelVoxels, type Region, type RegionShape, type SelectionTracts } from '../tracts/selection.js';
import { fromRowMajor } from '../scene/camera.js';
import type { GpuResourceRegistry } from './gpu-resources.js';
import { disableAttributes, trackedBuffer, trackedProgram } from './twgl-tracking.js';

/** Widest mask row (texels); streamline s is texel (s % width, s / width). */
const MASK_WIDTH = 4096;
/** Regions marked per draw target: one per channel of RGBA8. */
const CHANNELS = 4;
/** glsl/selection.vert's MAX_WALK: the most voxels it visits along one segment. */
const MAX_WALK = 64;
/** Largest streamline index a float32 attribute holds exactly. */
const MAX_STREAMLINES = 2 ** 24;

/** A layer's points on the GPU for the selection: positions and streamline indices, padded by one point at each end. */
export class SelectionInputs {
  readonly positions: WebGLBuffer;
  readonly streamlines: WebGLBuffer;
  readonly pointCount: number;
  readonly streamlineCount: number;
  /** The longest segment, mm (bounds a label volume's walk). */
  readonly longestSegmentMm: number;

  constructor(
    gl: WebGL2RenderingContext,
    private readonly registry: GpuResourceRegistry,
    readonly tracts: SelectionTracts,
  ) {
    const { points, offsets } = tracts;
    this.pointCount = points.length / 3;
    this.streamlineCount = Math.max(0, offsets.length - 1);
    const padded = new Float32Array(points.length + 6);
    padded.set(points, 3);
    const ids = new Float32Array(this.pointCount + 2).fill(-1);
    let longest = 0;
    for (let s = 0; s < this.streamlineCount; s++) {
      ids.fill(s, offsets[s]! + 1, offsets[s + 1]! + 1);
      for (let p = offsets[s]!; p + 1 < offsets[s + 1]!; p++) {
        const dx = points[3 * p + 3]! - points[3 * p]!;
        const dy = points[3 * p + 4]! - points[3 * p + 1]!;
        const dz = points[3 * p + 5]! - points[3 * p + 2]!;
        const length2 = dx * dx + dy * dy + dz * dz;
        if (length2 > longest) longest = length2;
      }
    }
    this.longestSegmentMm = Math.sqrt(longest);
    this.positions = trackedBuffer(gl, registry, gl.ARRAY_BUFFER, padded);
    this.streamlines = trackedBuffer(gl, registry, gl.ARRAY_BUFFER, ids);
  }

  dispose(): void {
    this.registry.release(this.positions);
    this.registry.release(this.streamlines);
  }
}

/** A label region's voxels as an R8UI 3D texture (1 inside), kept while its volume and labels stay. */
interface LabelMask {
  labels: string;
  texture: WebGLTexture;
}

export class SelectionPass {
  private readonly program: twgl.ProgramInfo;
  private readonly framebuffer: WebGLFramebuffer;
  private mask: { texture: WebGLTexture; width: number; height: number } | null = null;
  private readonly labelMasks = new WeakMap<object, LabelMask>();
  private readonly emptyLabels: WebGLTexture;

  constructor(
    private readonly gl: WebGL2RenderingContext,
    private readonly registry: GpuResourceRegistry,
  ) {
    this.program = trackedProgram(gl, registry, selectionVert, selectionFrag);
    this.framebuffer = registry.track('framebuffer', gl.createFramebuffer()!);
    this.emptyLabels = this.labelTexture(new Uint8Array(1), [1, 1, 1]);
  }

  /**
   * The regions' selection (1 = selected per streamline, as regionSelection), or null when a region
   * cannot be evaluated here (a label volume too coarse for the shader's walk, too many streamlines).
   */
  select(inputs: SelectionInputs, regions: readonly Region[]): Uint8Array | null {
    const count = inputs.streamlineCount;
    if (count >= MAX_STREAMLINES) return null;
    if (regions.some((r) => r.shape.kind === 'labels' && !this.walkFits(r.shape, inputs.longestSegmentMm))) return null;
    const gl = this.gl;
    const width = Math.max(1, Math.min(MASK_WIDTH, count));
    const height = Math.max(1, Math.ceil(count / width));
    const target = this.maskTarget(width, height);
    const hits = new Uint8Array(width * height * CHANNELS);
    const selected = new Uint8Array(count);
    // Streamlines without points are never selected; the others start selected and each region may drop them.
    for (let s = 0; s < count; s++) selected[s] = inputs.tracts.offsets[s + 1]! > inputs.tracts.offsets[s]! ? 1 : 0;
    gl.bindFramebuffer(gl.FRAMEBUFFER, this.framebuffer);
    gl.framebufferTexture2D(gl.FRAMEBUFFER, gl.COLOR_ATTACHMENT0, gl.TEXTURE_2D, target.texture, 0);
    gl.viewport(0, 0, width, height);
    gl.disable(gl.DEPTH_TEST);
    gl.disable(gl.BLEND);
    gl.disable(gl.CULL_FACE);
    gl.useProgram(this.program.program);
    this.bindInputs(inputs);
    for (let first = 0; first < regions.length; first += CHANNELS) {
      const batch = regions.slice(first, first + CHANNELS);
      gl.colorMask(true, true, true, true);
      gl.clearColor(0, 0, 0, 0);
      gl.clear(gl.COLOR_BUFFER_BIT);
      batch.forEach((region, channel) => {
        gl.colorMask(channel === 0, channel === 1, channel === 2, channel === 3);
        twgl.setUniforms(this.program, this.uniforms(region, width, height));
        gl.drawArrays(gl.POINTS, 0, inputs.pointCount);
      });
      gl.colorMask(true, true, true, true);
      gl.readPixels(0, 0, width, height, gl.RGBA, gl.UNSIGNED_BYTE, hits);
      batch.forEach((region, channel) => {
        const exclude = region.mode === 'exclude';
        for (let s = 0; s < count; s++) {
          const met = hits[CHANNELS * s + channel]! > 0;
          if (exclude ? met : !met) selected[s] = 0;
        }
      });
    }
    disableAttributes(gl, this.program);
    gl.bindFramebuffer(gl.FRAMEBUFFER, null);
    return selected;
  }

  dispose(): void {
    if (this.mask) this.registry.release(this.mask.texture);
    this.mask = null;
  }

  private bindInputs(inputs: SelectionInputs): void {
    const gl = this.gl;
    const position = (point: number) => ({ buffer: inputs.positions, numComponents: 3, type: gl.FLOAT, stride: 12, offset: 12 * point });
    const streamline = (point: number) => ({ buffer: inputs.streamlines, numComponents: 1, type: gl.FLOAT, stride: 4, offset: 4 * point });
    // Buffer point k + 1 is the tractogram's point k: the padding sits before the first and after the last.
    twgl.setBuffersAndAttributes(gl, this.program, {
      numElements: 0,
      attribs: {
        a_point: position(1),
        a_next: position(2),
        a_streamline: streamline(1),
        a_previousStreamline: streamline(0),
        a_nextStreamline: streamline(2),
      },
    });
  }

  private uniforms(region: Region, width: number, height: number): Record<string, unknown> {
    const shape = region.shape;
    const common = { u_endpoint: region.mode === 'endpoint', u_maskSize: [width, height], u_labelMask: this.emptyLabels };
    if (shape.kind === 'sphere') return { ...common, u_kind: 0, u_centre: shape.center, u_radius2: shape.radius * shape.radius };
    if (shape.kind === 'box') return { ...common, u_kind: 1, u_min: shape.min, u_max: shape.max };
    // Row-major to the column-major mat4 GLSL reads.
    return { ...common, u_kind: 2, u_worldToVoxel: fromRowMajor(shape.worldToVoxel), u_labelMask: this.labelMask(shape).texture };
  }

  /** Whether the shader's walk (MAX_WALK voxels) covers the longest segment in a label volume's voxels. */
  private walkFits(shape: Extract<RegionShape, { kind: 'labels' }>, longestSegmentMm: number): boolean {
    const m = shape.worldToVoxel;
    // Voxels per mm along each voxel axis, at most: the rows of worldToVoxel.
    const perMm = [0, 1, 2].map((r) => Math.hypot(m[4 * r]!, m[4 * r + 1]!, m[4 * r + 2]!));
    const cells = perMm.reduce((sum, k) => sum + Math.ceil(k * longestSegmentMm) + 1, 0);
    return cells + 3 <= MAX_WALK;
  }

  private labelMask(shape: Extract<RegionShape, { kind: 'labels' }>): LabelMask {
    const { volume, labels } = shape;
    const key = labels ? [...labels].sort((a, b) => a - b).join(' ') : '*';
    const cached = this.labelMasks.get(volume);
    if (cached?.labels === key) return cached;
    if (cached) this.registry.release(cached.texture);
    const [nx, ny, nz] = [volume.dims[0] ?? 1, volume.dims[1] ?? 1, volume.dims[2] ?? 1];
    // No voxel holding the labels: an all-zero mask.
    const inside = labelVoxels(volume, labels)?.inside ?? new Uint8Array(nx * ny * nz);
    const mask = { labels: key, texture: this.labelTexture(inside, [nx, ny, nz]) };
    this.labelMasks.set(volume, mask);
    return mask;
  }

  private labelTexture(inside: Uint8Array, [nx, ny, nz]: number[]): WebGLTexture {
    const gl = this.gl;
    const texture = this.registry.track('texture', gl.createTexture()!, inside.length);
    gl.bindTexture(gl.TEXTURE_3D, texture);
    gl.pixelStorei(gl.UNPACK_ALIGNMENT, 1);
    gl.texImage3D(gl.TEXTURE_3D, 0, gl.R8UI, nx!, ny!, nz!, 0, gl.RED_INTEGER, gl.UNSIGNED_BYTE, inside);
    gl.texParameteri(gl.TEXTURE_3D, gl.TEXTURE_MIN_FILTER, gl.NEAREST);
    gl.texParameteri(gl.TEXTURE_3D, gl.TEXTURE_MAG_FILTER, gl.NEAREST);
    gl.bindTexture(gl.TEXTURE_3D, null);
    return texture;
  }

  private maskTarget(width: number, height: number): { texture: WebGLTexture; width: number; height: number } {
    if (this.mask && this.mask.width === width && this.mask.height === height) return this.mask;
    if (this.mask) this.registry.release(this.mask.texture);
    const gl = this.gl;
    const texture = this.registry.track('texture', gl.createTexture()!, width * height * 4);
    gl.bindTexture(gl.TEXTURE_2D, texture);
    gl.texStorage2D(gl.TEXTURE_2D, 1, gl.RGBA8, width, height);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, gl.NEAREST);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAG_FILTER, gl.NEAREST);
    gl.bindTexture(gl.TEXTURE_2D, null);
    this.mask = { texture, width, height };
    return this.mask;
  }
}
