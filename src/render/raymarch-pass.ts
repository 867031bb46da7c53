import * as twgl from 'twgl.js';
import { mat3, mat4 } from 'gl-matrix';
import type { GL } from './capabilities.js';
import type { FrameState, RenderMode } from './frame-state.js';
import { COLORMAP_NAMES, colormapRow } from '../colour/colormaps.js';
import type { OverlayColours } from './overlay-pass.js';
import type { GpuResourceRegistry } from './gpu-resources.js';
import type { RenderTarget } from './render-targets.js';
import { withDefines } from './shader-source.js';
import { planeArray, textureSpacePlanes } from '../scene/scene-cuts.js';
import { disableAttributes, trackedBufferInfo, trackedProgram, type ShaderPair } from './twgl-tracking.js';
import type { VolumeSampler } from './volume-samplers.js';

/** Rays are longest along the cube's diagonal: √3 times the longest edge, plus the sample at the entry. */
const DIAGONAL_FACTOR = Math.sqrt(3);

/** Samples a ray may take for `steps` samples per longest edge. */
export function maxSamplesFor(steps: number): number {
  return Math.ceil(steps * DIAGONAL_FACTOR) + 1;
}

/** BVV_PROJECTION of glsl/raymarch-main.glsl per render mode (false: the paper's compositing). */
const PROJECTION: Record<RenderMode, number | false> = { composite: false, mip: 1, minip: 2 };

/** How a RaymarchPass is built. */
export interface RaymarchOptions {
  shaders: ShaderPair;
  /** Most samples per longest edge (the loop bound is sized from it). */
  maxSteps: number;
  /** Most translucent layers the shader composes (each takes two texture units). */
  maxLayers: number;
  /** A 1x1 2D texture bound to the layer samplers unused this frame. */
  emptyTexture2d: WebGLTexture;
  /** The colour-map lookup texture (src/colour/colormaps.ts), for `colormap`. */
  colormaps: WebGLTexture;
  defines?: Record<string, string | number | boolean>;
  /** Bound when there is no volume (a sampler3D must not fall back to a unit holding a 2D texture). */
  emptyVolumeUniforms?: Record<string, unknown>;
}

/** The targets the raymarch reads (all of the same size, drawn in their width x height corner). */
export interface RaymarchInputs {
  targetSize: [number, number];
  /** Exit points of the colour cube, or null to compute them by the slab test. */
  exit: RenderTarget | null;
  geometryColour: WebGLTexture;
  geometryDepth: WebGLTexture;
  /** True when geometryDepth holds packed RGBA8 depth rather than a depth texture. */
  packedDepth: boolean;
  /** Peeled translucent layers, front to back: colour and depth textures. */
  layers: { colour: WebGLTexture; depth: WebGLTexture }[];
  /** The overlay volumes' colour over the volume's grid (src/render/overlay-pass.ts), or null. */
  overlays: OverlayColours | null;
}

/**
 * Pass (c): one full-screen triangle. Where the cube covers the pixel, the ray runs from the front
 * face (or the near plane) to the exit point, composing the paper's equations 1-4, and stops at
 * the depth of the opaque geometry (fibres, opaque meshes); the rest of the pixel shows that
 * geometry and then the background.
 */
export class RaymarchPass {
  /**
   * Programs by render mode and layers: without translucent layers the march loop has no layer logic
   * at all (a quarter faster on SwiftShader); each other variant is compiled the first time a frame needs it.
   */
  private readonly programs = new Map<string, twgl.ProgramInfo>();
  private readonly fragment: (layers: number, mode: RenderMode, colormapped: boolean, overlays: boolean, rgb: boolean) => string;
  private readonly colormaps: WebGLTexture;
  private readonly triangle: twgl.BufferInfo;
  private readonly textureToClip = mat4.create();
  private readonly clipToTexture = mat4.create();
  private readonly textureToMm = mat3.create();

  private readonly vertexSource: string;

  readonly maxSteps: number;
  readonly maxLayers: number;
  private readonly emptyTexture2d: WebGLTexture;
  private readonly emptyVolumeUniforms: Record<string, unknown>;

  constructor(
    private readonly gl: GL,
    private readonly registry: GpuResourceRegistry,
    options: RaymarchOptions,
  ) {
    const { shaders, maxSteps, maxLayers, defines = {} } = options;
    this.maxSteps = maxSteps;
    this.maxLayers = maxLayers;
    this.emptyTexture2d = options.emptyTexture2d;
    this.emptyVolumeUniforms = options.emptyVolumeUniforms ?? {};
    this.colormaps = options.colormaps;
    this.fragment = (layers, mode, colormapped, overlays, rgb) =>
      withDefines(shaders.fragment, {
        BVV_MAX_SAMPLES: maxSamplesFor(maxSteps),
        BVV_LAYERS: layers,
        BVV_PROJECTION: PROJECTION[mode],
        BVV_VOLUME_COLORMAP: colormapped,
        BVV_OVERLAYS: overlays,
        BVV_RGB_VOLUME: rgb,
        ...defines,
      });
    this.vertexSource = shaders.vertex;
    // The paper's compositing without layers is compiled now: a context that cannot build it fails at once.
    this.programFor(0, 'composite', false, false, false);
    this.triangle = trackedBufferInfo(gl, registry, {
      a_ndc: { numComponents: 2, data: new Float32Array([-1, -1, 3, -1, -1, 3]) },
    });
  }

  /** Draws the final image into the canvas's corner. `volume` null: fibres over the background only. */
  draw(frame: FrameState, volume: VolumeSampler | null, inputs: RaymarchInputs): void {
    const gl = this.gl;
    gl.bindFramebuffer(gl.FRAMEBUFFER, null);
    gl.viewport(0, 0, frame.widthPx, frame.heightPx);
    gl.disable(gl.DEPTH_TEST);
    gl.disable(gl.BLEND);
    const colormap = frame.volume && volume ? frame.volume.colormap : 'grey';
    const mode = frame.volume?.renderMode ?? 'composite';
    // The overlays colour the paper's compositing; the projections show the base volume alone.
    const overlays = mode === 'composite' && volume ? inputs.overlays : null;
    const program = this.programFor(inputs.layers.length, mode, colormap !== 'grey', overlays !== null, volume?.colour ?? false);
    gl.useProgram(program.program);
    const uniforms: Record<string, unknown> = {
      u_geometryColour: inputs.geometryColour,
      u_geometryDepth: inputs.geometryDepth,
      u_packedDepth: inputs.packedDepth,
      u_exitFromTexture: inputs.exit !== null,
      u_targetPx: inputs.targetSize,
      u_background: frame.background,
      u_hasVolume: false,
      u_clipToTexture: this.clipToTexture,
      u_layerCount: inputs.layers.length,
      u_volumeClipCount: 0,
      u_colormaps: this.colormaps,
      u_colormapCount: COLORMAP_NAMES.length,
      u_volumeColormapRow: colormapRow(colormap),
      ...this.emptyVolumeUniforms,
    };
    if (overlays) Object.assign(uniforms, overlays.uniforms);
    // NOTE: every sampler gets a texture even when unused: an unset one stays on unit 0, and if a
    // sampler of another type (the 3D volume) sits there too, Firefox refuses the draw call.
    for (let i = 0; i < this.maxLayers; i++) {
      const layer = inputs.layers[i];
      uniforms[`u_layerColour${i}`] = layer?.colour ?? this.emptyTexture2d;
      uniforms[`u_layerDepth${i}`] = layer?.depth ?? this.emptyTexture2d;
    }
    // A sampler must never share a texture unit with one of another type: bind the 2D inputs to
    // the exit slot even when it is unused.
    uniforms.u_exitTexture = inputs.exit ? inputs.exit.texture(0) : inputs.geometryColour;
    const volumeFrame = frame.volume;
    if (volume && volumeFrame) {
      const { space } = volumeFrame;
      mat4.multiply(this.textureToClip, frame.camera.worldToClip, space.textureToWorld);
      mat4.invert(this.clipToTexture, this.textureToClip);
      mat3.copy(this.textureToMm, space.textureToWorldLinear);
      const steps = Math.min(volumeFrame.steps, this.maxSteps);
      Object.assign(uniforms, volume.uniforms(volumeFrame.window), {
        u_hasVolume: true,
        u_textureToMm: this.textureToMm,
        u_stepMm: volumeFrame.stepEdgeMm / steps,
        u_opacity: volumeFrame.opacity,
        u_light: volumeFrame.light,
        u_steps: steps,
        u_maxSamples: maxSamplesFor(steps),
      });
      const clip = frame.cuts.clipLayers.has('volume') ? textureSpacePlanes(frame.cuts.clipPlanes, space.textureToWorld) : [];
      uniforms.u_volumeClipCount = clip.length;
      uniforms.u_volumeClipPlanes = planeArray(clip);
    }
    twgl.setBuffersAndAttributes(gl, program, this.triangle);
    twgl.setUniforms(program, uniforms);
    gl.drawArrays(gl.TRIANGLES, 0, 3);
    disableAttributes(gl, program);
  }

  private programFor(layers: number, mode: RenderMode, colormapped: boolean, overlays: boolean, rgb: boolean): twgl.ProgramInfo {
    const count = layers === 0 || this.maxLayers === 0 ? 0 : this.maxLayers;
    const key = `${count}:${mode}:${colormapped}:${overlays}:${rgb}`;
    let program = this.programs.get(key);
    if (!program) {
      program = trackedProgram(this.gl, this.registry, this.vertexSource, this.fragment(count, mode, colormapped, overlays, rgb));
      this.programs.set(key, program);
    }
    return program;
  }
}
