import * as twgl from 'twgl.js';
import { mat3, mat4 } from 'gl-matrix';
import fullscreenVert from '../../glsl/fullscreen.vert';
import raymarchFrag from '../../glsl/raymarch.frag';
import type { VolumeTextureData } from '../volume/volume-texture.js';
import type { FrameState } from './frame-state.js';
import type { GpuResourceRegistry } from './gpu-resources.js';
import type { RenderTarget } from './render-targets.js';
import { trackedProgram } from './twgl-tracking.js';

/** Rays are longest along the cube's diagonal: √3 times the longest edge, plus the sample at the entry. */
const DIAGONAL_FACTOR = Math.sqrt(3);

/** A volume's 3D texture and how its texels turn back into scaled values. */
interface VolumeTexture {
  texture: WebGLTexture;
  rawPerTexel: number;
  slope: number;
  inter: number;
}

/** Bytes per texel of each volume texture format. */
const TEXEL_BYTES = { r8: 1, r16f: 2, r32f: 4 } as const;

/**
 * Pass (c): one full-screen triangle. Where the cube covers the pixel, the ray runs from the front
 * face (or the near plane) to the exit point, composing the paper's equations 1-4, and stops at
 * the fibres' depth; the rest of the pixel shows the fibres and then the background.
 */
export class RaymarchPass {
  private readonly program: twgl.ProgramInfo;
  private volume: VolumeTexture | null = null;
  /** Bound to u_volume when there is no volume: a sampler must never share a unit with a 2D texture. */
  private readonly emptyVolume: WebGLTexture;
  private readonly textureToClip = mat4.create();
  private readonly clipToTexture = mat4.create();
  private readonly textureToMm = mat3.create();

  constructor(
    private readonly gl: WebGL2RenderingContext,
    private readonly registry: GpuResourceRegistry,
  ) {
    this.program = trackedProgram(gl, registry, fullscreenVert, raymarchFrag);
    this.emptyVolume = registry.track(
      'texture',
      twgl.createTexture(gl, {
        target: gl.TEXTURE_3D,
        width: 1,
        height: 1,
        depth: 1,
        internalFormat: gl.R8,
        format: gl.RED,
        type: gl.UNSIGNED_BYTE,
        src: new Uint8Array(1),
        auto: false,
        minMag: gl.NEAREST,
      }),
      1,
    );
  }

  /** Uploads a volume as a 3D texture with trilinear filtering (replacing the old one), or removes it. */
  setVolume(data: VolumeTextureData | null, slope = 1, inter = 0): void {
    const gl = this.gl;
    this.registry.release(this.volume?.texture);
    this.volume = null;
    if (!data) return;
    const formats = {
      r8: { internalFormat: gl.R8, type: gl.UNSIGNED_BYTE },
      r16f: { internalFormat: gl.R16F, type: gl.FLOAT },
      r32f: { internalFormat: gl.R32F, type: gl.FLOAT },
    } as const;
    const { internalFormat, type } = formats[data.format];
    gl.pixelStorei(gl.UNPACK_ALIGNMENT, 1);
    // auto: false with explicit filtering: twgl would otherwise build mipmaps (or pick NEAREST for floats).
    const texture = twgl.createTexture(gl, {
      target: gl.TEXTURE_3D,
      width: data.width,
      height: data.height,
      depth: data.depth,
      internalFormat,
      format: gl.RED,
      type,
      src: data.texels,
      auto: false,
      minMag: gl.LINEAR,
      wrap: gl.CLAMP_TO_EDGE,
    });
    gl.pixelStorei(gl.UNPACK_ALIGNMENT, 4);
    this.registry.track('texture', texture, data.width * data.height * data.depth * TEXEL_BYTES[data.format]);
    this.volume = { texture, rawPerTexel: data.rawPerTexel, slope, inter };
  }

  get hasVolume(): boolean {
    return this.volume !== null;
  }

  /** Draws the final image into the bound framebuffer (the canvas). */
  draw(frame: FrameState, exit: RenderTarget, geometry: RenderTarget): void {
    const gl = this.gl;
    gl.bindFramebuffer(gl.FRAMEBUFFER, null);
    gl.viewport(0, 0, frame.widthPx, frame.heightPx);
    gl.disable(gl.DEPTH_TEST);
    gl.disable(gl.BLEND);
    gl.useProgram(this.program.program);

    const uniforms: Record<string, unknown> = {
      u_exitTexture: exit.texture(0),
      u_geometryColour: geometry.texture(0),
      u_geometryDepth: geometry.texture(1),
      u_viewportPx: [frame.widthPx, frame.heightPx],
      u_background: frame.background,
      u_hasVolume: false,
      u_volume: this.emptyVolume,
    };
    const volumeFrame = frame.volume;
    if (this.volume && volumeFrame) {
      const { space, window } = volumeFrame;
      mat4.multiply(this.textureToClip, frame.camera.worldToClip, space.textureToWorld);
      mat4.invert(this.clipToTexture, this.textureToClip);
      mat3.copy(this.textureToMm, space.textureToWorldLinear);
      const width = window.max - window.min;
      const { rawPerTexel, slope, inter } = this.volume;
      Object.assign(uniforms, {
        u_hasVolume: true,
        u_volume: this.volume.texture,
        u_clipToTexture: this.clipToTexture,
        u_textureToMm: this.textureToMm,
        u_stepMm: space.longestEdgeMm / volumeFrame.steps,
        u_opacity: volumeFrame.opacity,
        u_light: volumeFrame.light,
        u_steps: volumeFrame.steps,
        u_maxSamples: Math.ceil(volumeFrame.steps * DIAGONAL_FACTOR) + 1,
        u_texelToIntensity: [(rawPerTexel * slope) / width, (inter - window.min) / width],
      });
    }
    twgl.setUniforms(this.program, uniforms);
    gl.drawArrays(gl.TRIANGLES, 0, 3);
  }
}
