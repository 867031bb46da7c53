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
import { DEFAULT_MAX_MOSAIC_SIZE } from '../volume/mosaic.js';
import { MEDIUMP_MAX_MOSAIC_SIZE, type GL, type RendererKind, type Webgl1Capabilities, type Webgl2Capabilities } from './capabilities.js';
import { CubePass } from './cube-pass.js';
import type { FibreGeometry } from './fibre-geometry.js';
import { FibreBuffers, FibrePass } from './fibre-pass.js';
import type { FrameState } from './frame-state.js';
import { GpuResourceRegistry } from './gpu-resources.js';
import { RaymarchPass } from './raymarch-pass.js';
import { exitTarget, geometryTarget, packedDepthTargets, webgl1ExitTarget, type RenderTarget } from './render-targets.js';
import { MosaicSampler, Texture3dSampler, type VolumeSampler } from './volume-samplers.js';

/** Most samples per longest edge on WebGL1, whose loops need a constant bound. */
export const WEBGL1_MAX_STEPS = 1024;
/** Most samples per longest edge on WebGL2. */
export const WEBGL2_MAX_STEPS = 2048;

/** One viewer's data on the GPU (in that viewer's registry), drawn by a shared pipeline. */
export interface ViewerResources {
  volume: VolumeSampler | null;
  fibres: FibreBuffers | null;
}

/**
 * The paper's passes on one context, shared by every viewer that draws with it: the programs, the
 * unit cube and the intermediate targets live here once; each viewer brings its own volume and
 * fibres. Draws a viewer into the width x height corner of the canvas.
 */
export abstract class Pipeline {
  abstract readonly kind: RendererKind;
  /** Shared objects: programs, the cube, targets. */
  readonly registry: GpuResourceRegistry;
  protected abstract readonly cube: CubePass | null;
  protected abstract readonly fibres: FibrePass;
  protected abstract readonly raymarch: RaymarchPass;
  protected abstract readonly exit: RenderTarget | null;
  protected abstract readonly geometry: RenderTarget;
  /** Packed-depth target (WebGL1 without depth textures). */
  protected packedDepth: RenderTarget | null = null;

  constructor(protected readonly gl: GL) {
    this.registry = new GpuResourceRegistry(gl);
  }

  /** Uploads a viewer's volume into `registry`; throws RangeError if the device cannot hold it. */
  abstract createVolume(volume: Volume, registry: GpuResourceRegistry, maxMosaicSize: number | null): VolumeSampler;

  /** Uploads a viewer's tracts into `registry`. */
  createFibres(geometry: FibreGeometry, registry: GpuResourceRegistry): FibreBuffers {
    return new FibreBuffers(this.gl, registry, geometry, this.fibres.mode);
  }

  /** Draws one viewer's frame into the corner of the canvas. */
  draw(resources: ViewerResources, frame: FrameState): void {
    const { widthPx: w, heightPx: h } = frame;
    for (const target of [this.exit, this.geometry, this.packedDepth]) target?.ensureSize(w, h);
    const worldToClip = frame.camera.worldToClip;
    this.fibres.draw(this.geometry, w, h, frame.tracts ? resources.fibres : null, worldToClip, frame.tracts, this.packedDepth ?? undefined);
    const volume = resources.volume && frame.volume ? resources.volume : null;
    if (this.cube && this.exit) this.cube.draw(this.exit, w, h, worldToClip, volume ? frame.volume!.space.textureToWorld : null);
    this.raymarch.draw(frame, volume, {
      targetSize: this.geometry.size,
      exit: this.exit,
      geometryColour: this.geometry.texture(0),
      geometryDepth: this.packedDepth ? this.packedDepth.texture(0) : this.geometry.texture(1),
      packedDepth: this.packedDepth !== null,
    });
  }

  dispose(): void {
    this.registry.releaseAll();
  }
}

/** WebGL2: a 3D texture per volume, float exit points, a depth texture, line strips with primitive restart. */
export class Webgl2Pipeline extends Pipeline {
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

  createVolume(volume: Volume, registry: GpuResourceRegistry): VolumeSampler {
    return new Texture3dSampler(this.gl, registry, volume, this.capabilities.floatLinear, this.capabilities.max3dTextureSize);
  }

  /** Bound to u_volume when a viewer has no volume: a sampler3D must never share a unit with a 2D texture. */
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
export class Webgl1Pipeline extends Pipeline {
  readonly kind = 'webgl1';
  protected readonly cube: CubePass | null;
  protected readonly fibres: FibrePass;
  protected readonly raymarch: RaymarchPass;
  protected readonly exit: RenderTarget | null;
  protected readonly geometry: RenderTarget;
  /** Largest mosaic side the device allows (texture limit; 1024 without highp). */
  readonly deviceMaxMosaicSize: number;

  constructor(
    protected override readonly gl: WebGLRenderingContext,
    readonly capabilities: Webgl1Capabilities,
  ) {
    super(gl);
    this.deviceMaxMosaicSize = Math.min(capabilities.maxTextureSize, capabilities.highp ? Infinity : MEDIUMP_MAX_MOSAIC_SIZE);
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
      }
      this.raymarch = new RaymarchPass(gl, this.registry, { vertex: raymarchVert1, fragment: raymarchFrag1 }, WEBGL1_MAX_STEPS, {
        BVV_FORCE_MEDIUMP: !capabilities.highp,
      });
    } catch (error) {
      this.registry.releaseAll();
      throw error;
    }
  }

  /** The mosaic is no larger than `max-mosaic-size`, the device limit, and 4096 by default. */
  createVolume(volume: Volume, registry: GpuResourceRegistry, maxMosaicSize: number | null): VolumeSampler {
    const requested = maxMosaicSize && maxMosaicSize > 0 ? maxMosaicSize : DEFAULT_MAX_MOSAIC_SIZE;
    return new MosaicSampler(this.gl, registry, volume, Math.min(this.deviceMaxMosaicSize, requested));
  }
}
