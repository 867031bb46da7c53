import * as twgl from 'twgl.js';
import cubeVert2 from '../../glsl/cube.vert';
import cubeFrag2 from '../../glsl/cube.frag';
import raymarchVert2 from '../../glsl/raymarch.vert';
import raymarchFrag2 from '../../glsl/raymarch.frag';
import cubeVert1 from '../../glsl/webgl1/cube.vert';
import cubeFrag1 from '../../glsl/webgl1/cube.frag';
import raymarchVert1 from '../../glsl/webgl1/raymarch.vert';
import raymarchFrag1 from '../../glsl/webgl1/raymarch.frag';
import type { Volume } from '../loaders/types.js';
import { DEFAULT_MAX_MOSAIC_SIZE, type MosaicLayout } from '../volume/mosaic.js';
import { MEDIUMP_MAX_MOSAIC_SIZE, type RendererKind, type Webgl1Capabilities, type Webgl2Capabilities } from './capabilities.js';
import { CubePass } from './cube-pass.js';
import type { FibreGeometry } from './fibre-geometry.js';
import { FibrePass } from './fibre-pass.js';
import type { FrameState } from './frame-state.js';
import { GpuResourceRegistry, type GpuResourceCounts } from './gpu-resources.js';
import { RaymarchPass } from './raymarch-pass.js';
import { exitTarget, geometryTarget, packedDepthTargets, webgl1ExitTarget, type RenderTarget } from './render-targets.js';
import { MosaicSampler, Texture3dSampler, type VolumeSampler } from './volume-samplers.js';

/** Most samples per longest edge on WebGL1, whose loops need a constant bound. */
export const WEBGL1_MAX_STEPS = 1024;
/** Most samples per longest edge on WebGL2. */
export const WEBGL2_MAX_STEPS = 2048;

/** What a rendering path offers the element; both paths draw the same passes. */
export interface Pipeline {
  readonly kind: RendererKind;
  readonly registry: GpuResourceRegistry;
  /** Uploads a volume (replacing the old one); throws RangeError if the device cannot hold it. */
  setVolume(volume: Volume | null): void;
  setFibres(geometry: FibreGeometry | null): void;
  /** Draws one frame onto the canvas. */
  draw(frame: FrameState): void;
  /** The mosaic in use (WebGL1), for reporting the downsampling it did. */
  readonly mosaicLayout: MosaicLayout | null;
  resources(): GpuResourceCounts;
  dispose(): void;
}

/** Shared shape of both paths: the three passes in order, then the raymarch onto the canvas. */
abstract class BasePipeline implements Pipeline {
  abstract readonly kind: RendererKind;
  readonly registry: GpuResourceRegistry;
  protected sampler: VolumeSampler | null = null;
  protected abstract readonly cube: CubePass | null;
  protected abstract readonly fibres: FibrePass;
  protected abstract readonly raymarch: RaymarchPass;
  protected abstract readonly exit: RenderTarget | null;
  protected abstract readonly geometry: RenderTarget;
  /** Packed-depth target (WebGL1 without depth textures). */
  protected readonly packedDepth: RenderTarget | null = null;

  constructor(protected readonly gl: WebGLRenderingContext | WebGL2RenderingContext) {
    this.registry = new GpuResourceRegistry(gl);
  }

  get mosaicLayout(): MosaicLayout | null {
    return this.sampler instanceof MosaicSampler ? this.sampler.layout : null;
  }

  protected abstract createSampler(volume: Volume): VolumeSampler;

  setVolume(volume: Volume | null): void {
    const next = volume ? this.createSampler(volume) : null;
    this.sampler?.dispose();
    this.sampler = next;
  }

  setFibres(geometry: FibreGeometry | null): void {
    this.fibres.setGeometry(geometry);
  }

  draw(frame: FrameState): void {
    const { widthPx, heightPx } = frame;
    for (const target of [this.exit, this.geometry, this.packedDepth]) target?.resize(widthPx, heightPx);
    this.gl.viewport(0, 0, widthPx, heightPx);
    this.fibres.draw(this.geometry, frame.camera.worldToClip, frame.tracts, this.packedDepth ?? undefined);
    const volume = this.sampler && frame.volume ? this.sampler : null;
    if (this.cube && this.exit) this.cube.draw(this.exit, frame.camera.worldToClip, volume ? frame.volume!.space.textureToWorld : null);
    this.raymarch.draw(frame, volume, {
      exit: this.exit,
      geometryColour: this.geometry.texture(0),
      geometryDepth: this.packedDepth ? this.packedDepth.texture(0) : this.geometry.texture(1),
      packedDepth: this.packedDepth !== null,
    });
  }

  resources(): GpuResourceCounts {
    return this.registry.snapshot();
  }

  dispose(): void {
    this.sampler = null;
    this.registry.releaseAll();
  }
}

/**
 * The paper's multi-pass renderer on WebGL2: fibres into colour + depth, the colour cube's exit
 * points, then the depth-limited raymarch over a 3D texture onto the canvas.
 */
export class Webgl2Pipeline extends BasePipeline {
  readonly kind = 'webgl2';
  protected readonly cube: CubePass;
  protected readonly fibres: FibrePass;
  protected readonly raymarch: RaymarchPass;
  protected readonly exit: RenderTarget;
  protected readonly geometry: RenderTarget;

  constructor(
    protected override readonly gl: WebGL2RenderingContext,
    readonly capabilities: Webgl2Capabilities,
  ) {
    super(gl);
    try {
      this.cube = new CubePass(gl, this.registry, { vertex: cubeVert2, fragment: cubeFrag2 });
      this.fibres = new FibrePass(gl, this.registry, 'strip');
      this.raymarch = new RaymarchPass(gl, this.registry, { vertex: raymarchVert2, fragment: raymarchFrag2 }, WEBGL2_MAX_STEPS, {}, {
        u_volume: this.emptyVolumeTexture(),
      });
      this.exit = exitTarget(gl, this.registry, capabilities.exitFormat);
      this.geometry = geometryTarget(gl, this.registry);
    } catch (error) {
      this.registry.releaseAll();
      throw error;
    }
  }

  protected createSampler(volume: Volume): VolumeSampler {
    return new Texture3dSampler(this.gl, this.registry, volume, this.capabilities.floatLinear, this.capabilities.max3dTextureSize);
  }

  private emptyVolumeTexture(): WebGLTexture {
    const gl = this.gl;
    const texture = twgl.createTexture(gl, {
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
    });
    return this.registry.track('texture', texture, 1);
  }
}

/**
 * The same passes on WebGL1 (GLSL ES 1.00): the volume in a 2D mosaic with manual slice
 * interpolation, exit points in a float target when the device renders to float (else by the slab
 * test), the fibres' depth in a depth texture or packed into RGBA8, 32-bit or chunked 16-bit indices.
 */
export class Webgl1Pipeline extends BasePipeline {
  readonly kind = 'webgl1';
  protected readonly cube: CubePass | null;
  protected readonly fibres: FibrePass;
  protected readonly raymarch: RaymarchPass;
  protected readonly exit: RenderTarget | null;
  protected readonly geometry: RenderTarget;
  protected override readonly packedDepth: RenderTarget | null;
  /** Largest mosaic side this device and the `max-mosaic-size` attribute allow. */
  readonly maxMosaicSize: number;

  constructor(
    protected override readonly gl: WebGLRenderingContext,
    readonly capabilities: Webgl1Capabilities,
    maxMosaicSize: number | null,
  ) {
    super(gl);
    const deviceLimit = Math.min(capabilities.maxTextureSize, capabilities.highp ? Infinity : MEDIUMP_MAX_MOSAIC_SIZE);
    this.maxMosaicSize = Math.min(deviceLimit, maxMosaicSize && maxMosaicSize > 0 ? maxMosaicSize : DEFAULT_MAX_MOSAIC_SIZE);
    try {
      let exit: RenderTarget | null = null;
      if (capabilities.exitFormat) {
        try {
          exit = webgl1ExitTarget(gl, this.registry, capabilities.exitFormat);
        } catch {
          // NOTE: some drivers expose the float extensions but cannot render to them; fall back to the slab test.
          exit = null;
        }
      }
      this.exit = exit;
      this.cube = exit ? new CubePass(gl, this.registry, { vertex: cubeVert1, fragment: cubeFrag1 }) : null;
      const packed = !capabilities.depthTexture;
      this.fibres = new FibrePass(gl, this.registry, capabilities.uintIndices ? 'lines32' : 'lines16', packed);
      if (packed) {
        const targets = packedDepthTargets(gl, this.registry);
        this.geometry = targets.colour;
        this.packedDepth = targets.depth;
      } else {
        this.geometry = geometryTarget(gl, this.registry);
        this.packedDepth = null;
      }
      this.raymarch = new RaymarchPass(gl, this.registry, { vertex: raymarchVert1, fragment: raymarchFrag1 }, WEBGL1_MAX_STEPS, {
        BVV_FORCE_MEDIUMP: !capabilities.highp,
      });
    } catch (error) {
      this.registry.releaseAll();
      throw error;
    }
  }

  protected createSampler(volume: Volume): VolumeSampler {
    return new MosaicSampler(this.gl, this.registry, volume, this.maxMosaicSize);
  }
}
