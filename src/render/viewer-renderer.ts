import type { Volume } from '../loaders/types.js';
import { volumeTextureData } from '../volume/volume-texture.js';
import { CONTEXT_ATTRIBUTES, webgl2Capabilities, type RendererKind, type RendererRequest } from './capabilities.js';
import type { FibreGeometry } from './fibre-geometry.js';
import type { FrameState } from './frame-state.js';
import type { GpuResourceCounts } from './gpu-resources.js';
import { Webgl2Pipeline } from './pipeline.js';

/** How often a fence is polled while the GPU finishes a frame. */
const FENCE_POLL_MS = 1;

/** What the element hears from its renderer. */
export interface RendererEvents {
  /** The context was lost: stop drawing, show a notice. */
  onContextLost(): void;
  /** The context is back and every GPU resource was rebuilt: draw again. */
  onContextRestored(): void;
}

/** Why no renderer could be had. */
export class RendererUnavailableError extends Error {
  constructor(message: string) {
    super(message);
    this.name = 'RendererUnavailableError';
  }
}

/**
 * Owns one viewer's canvas, WebGL context and pipeline. Keeps references to the scene data it was
 * given so that a lost context is rebuilt from them without reloading anything.
 */
export class ViewerRenderer {
  readonly canvas: HTMLCanvasElement;
  private gl: WebGL2RenderingContext | null = null;
  private pipeline: Webgl2Pipeline | null = null;
  private volume: Volume | null = null;
  private fibres: FibreGeometry | null = null;
  private lost = false;
  private disposed = false;

  constructor(
    container: HTMLElement,
    private readonly request: RendererRequest,
    private readonly events: RendererEvents,
  ) {
    this.canvas = document.createElement('canvas');
    this.canvas.setAttribute('part', 'canvas');
    container.append(this.canvas);
    this.canvas.addEventListener('webglcontextlost', this.handleLost);
    this.canvas.addEventListener('webglcontextrestored', this.handleRestored);
    this.createContext();
    this.buildPipeline();
  }

  /** 'webgl2' or 'webgl1' while a context is live, else null. */
  get kind(): RendererKind | null {
    return this.pipeline && !this.lost ? 'webgl2' : null;
  }

  get contextLost(): boolean {
    return this.lost;
  }

  /** Uploads a volume's first frame as a 3D texture; throws RangeError if the device cannot hold it. */
  setVolume(volume: Volume | null): void {
    this.pipeline?.setVolume(volume ? volumeTextureData(volume, this.pipeline.capabilities.floatLinear) : null, volume?.slope, volume?.inter);
    this.volume = volume;
  }

  setFibres(geometry: FibreGeometry | null): void {
    this.pipeline?.setFibres(geometry);
    this.fibres = geometry;
  }

  /** Resizes the drawing buffer (device pixels). */
  resize(widthPx: number, heightPx: number): void {
    if (this.canvas.width !== widthPx) this.canvas.width = widthPx;
    if (this.canvas.height !== heightPx) this.canvas.height = heightPx;
  }

  /** Draws a frame and resolves when the GPU has finished it (a fence sync). False if nothing could be drawn. */
  draw(frame: FrameState): Promise<boolean> {
    const gl = this.gl;
    if (!gl || !this.pipeline || this.lost || gl.isContextLost()) return Promise.resolve(false);
    this.pipeline.draw(frame);
    return finished(gl);
  }

  /** Draws a frame and reads it back synchronously (RGBA, bottom row first). */
  drawAndRead(frame: FrameState): Uint8Array | null {
    const gl = this.gl;
    if (!gl || !this.pipeline || this.lost) return null;
    this.pipeline.draw(frame);
    const pixels = new Uint8Array(frame.widthPx * frame.heightPx * 4);
    gl.readPixels(0, 0, frame.widthPx, frame.heightPx, gl.RGBA, gl.UNSIGNED_BYTE, pixels);
    return pixels;
  }

  resources(): GpuResourceCounts | null {
    return this.pipeline?.resources() ?? null;
  }

  /** Frees every GPU resource and gives the context back to the browser. */
  dispose(): void {
    if (this.disposed) return;
    this.disposed = true;
    this.pipeline?.dispose();
    this.pipeline = null;
    this.canvas.removeEventListener('webglcontextlost', this.handleLost);
    this.canvas.removeEventListener('webglcontextrestored', this.handleRestored);
    // NOTE: browsers cap live contexts per page (~16 in Chromium); losing ours on purpose frees the
    // slot at once instead of when the garbage collector gets to the canvas.
    this.gl?.getExtension('WEBGL_lose_context')?.loseContext();
    this.gl = null;
    this.canvas.remove();
    this.volume = null;
    this.fibres = null;
  }

  private createContext(): void {
    if (this.request === 'webgl1') {
      throw new RendererUnavailableError('the WebGL1 renderer is not available in this version');
    }
    const gl = this.canvas.getContext('webgl2', CONTEXT_ATTRIBUTES);
    if (!gl) throw new RendererUnavailableError('this browser could not create a WebGL2 context');
    this.gl = gl;
  }

  private buildPipeline(): void {
    const gl = this.gl!;
    const capabilities = webgl2Capabilities(gl);
    if (!capabilities) {
      throw new RendererUnavailableError('WebGL2 is there but cannot render to float textures (EXT_color_buffer_float)');
    }
    this.pipeline = new Webgl2Pipeline(gl, capabilities);
    if (this.volume) this.setVolume(this.volume);
    if (this.fibres) this.setFibres(this.fibres);
  }

  private readonly handleLost = (event: Event) => {
    // preventDefault tells the browser we want the context back.
    event.preventDefault();
    this.lost = true;
    this.pipeline?.registry.forgetAll();
    this.pipeline = null;
    this.events.onContextLost();
  };

  private readonly handleRestored = () => {
    if (this.disposed) return;
    this.lost = false;
    this.buildPipeline();
    this.events.onContextRestored();
  };
}

/** Resolves true once the GPU has executed everything issued so far. */
function finished(gl: WebGL2RenderingContext): Promise<boolean> {
  const sync = gl.fenceSync(gl.SYNC_GPU_COMMANDS_COMPLETE, 0);
  gl.flush();
  if (!sync) return Promise.resolve(true);
  return new Promise((resolve) => {
    const poll = () => {
      if (gl.isContextLost()) {
        resolve(false);
        return;
      }
      const status = gl.clientWaitSync(sync, 0, 0);
      if (status === gl.TIMEOUT_EXPIRED) {
        setTimeout(poll, FENCE_POLL_MS);
        return;
      }
      gl.deleteSync(sync);
      resolve(status !== gl.WAIT_FAILED);
    };
    poll();
  });
}
