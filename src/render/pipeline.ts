import type { VolumeTextureData } from '../volume/volume-texture.js';
import type { Webgl2Capabilities } from './capabilities.js';
import { CubePass } from './cube-pass.js';
import type { FibreGeometry } from './fibre-geometry.js';
import { FibrePass } from './fibre-pass.js';
import type { FrameState } from './frame-state.js';
import { GpuResourceRegistry, type GpuResourceCounts } from './gpu-resources.js';
import { RaymarchPass } from './raymarch-pass.js';
import { exitTarget, geometryTarget, type RenderTarget } from './render-targets.js';

/**
 * The paper's multi-pass renderer on WebGL2: fibres into colour + depth, the colour cube's exit
 * points, then the depth-limited raymarch onto the canvas. Holds only GPU state; the scene it
 * draws arrives whole in each FrameState.
 */
export class Webgl2Pipeline {
  readonly registry: GpuResourceRegistry;
  private readonly cube: CubePass;
  private readonly fibres: FibrePass;
  private readonly raymarch: RaymarchPass;
  private readonly exit: RenderTarget;
  private readonly geometry: RenderTarget;

  constructor(
    private readonly gl: WebGL2RenderingContext,
    readonly capabilities: Webgl2Capabilities,
  ) {
    this.registry = new GpuResourceRegistry(gl);
    try {
      this.cube = new CubePass(gl, this.registry);
      this.fibres = new FibrePass(gl, this.registry);
      this.raymarch = new RaymarchPass(gl, this.registry);
      this.exit = exitTarget(gl, this.registry, capabilities.exitFormat, 1, 1);
      this.geometry = geometryTarget(gl, this.registry, 1, 1);
    } catch (error) {
      this.registry.releaseAll();
      throw error;
    }
  }

  setVolume(data: VolumeTextureData | null, slope?: number, inter?: number): void {
    if (data && Math.max(data.width, data.height, data.depth) > this.capabilities.max3dTextureSize) {
      throw new RangeError(
        `volume of ${data.width}×${data.height}×${data.depth} voxels exceeds this device's 3D texture limit ` +
          `of ${this.capabilities.max3dTextureSize}`,
      );
    }
    this.raymarch.setVolume(data, slope, inter);
  }

  setFibres(geometry: FibreGeometry | null): void {
    this.fibres.setGeometry(geometry);
  }

  /** Draws one frame onto the canvas. */
  draw(frame: FrameState): void {
    const gl = this.gl;
    this.exit.resize(frame.widthPx, frame.heightPx);
    this.geometry.resize(frame.widthPx, frame.heightPx);
    gl.viewport(0, 0, frame.widthPx, frame.heightPx);
    this.fibres.draw(this.geometry, frame.camera.worldToClip, frame.tracts);
    this.cube.draw(this.exit, frame.camera.worldToClip, this.raymarch.hasVolume && frame.volume ? frame.volume.space.textureToWorld : null);
    this.raymarch.draw(frame, this.exit, this.geometry);
  }

  resources(): GpuResourceCounts {
    return this.registry.snapshot();
  }

  /** Deletes every GPU object this pipeline made. */
  dispose(): void {
    this.registry.releaseAll();
  }
}
