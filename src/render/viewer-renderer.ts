import type { Volume } from '../loaders/types.js';
import type { MosaicLayout } from '../volume/mosaic.js';
import {
  CONTEXT_ATTRIBUTES,
  webgl1Capabilities,
  webgl2Capabilities,
  type GL,
  type RendererKind,
  type RendererRequest,
} from './capabilities.js';
import type { FibreGeometry } from './fibre-geometry.js';
import type { FrameState } from './frame-state.js';
import type { GpuResourceCounts } from './gpu-resources.js';
import { Webgl1Pipeline, Webgl2Pipeline, type Pipeline } from './pipeline.js';

/** How often a fence is polled while the GPU finishes a frame. */
const FENCE_POLL_MS = 1;
/** Target of the one-pixel readback that makes WebGL1 wait for the GPU. */
const ONE_PIXEL = new Uint8Array(4);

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
  canvas: HTMLCanvasElement;
  private gl: GL | null = null;
  private pipeline: Pipeline | null = null;
  private volume: Volume | null = null;
  private fibres: FibreGeometry | null = null;
  private lost = false;
  private disposed = false;

  constructor(
    private readonly container: HTMLElement,
    request: RendererRequest,
    private readonly events: RendererEvents,
    /** Largest mosaic side for the WebGL1 path (`max-mosaic-size`), null for the device limit. */
    private readonly maxMosaicSize: number | null = null,
  ) {
    this.canvas = this.newCanvas();
    if (request !== 'webgl1') {
      const gl = this.canvas.getContext('webgl2', CONTEXT_ATTRIBUTES);
      const capabilities = gl && webgl2Capabilities(gl);
      if (gl && capabilities) {
        this.gl = gl;
        this.pipeline = new Webgl2Pipeline(gl, capabilities);
        return;
      }
      if (request === 'webgl2') {
        this.dispose();
        throw new RendererUnavailableError(
          gl ? 'WebGL2 is there but cannot render to float textures (EXT_color_buffer_float)' : 'this browser could not create a WebGL2 context',
        );
      }
      // NOTE: a canvas that handed out a WebGL2 context never gives a WebGL1 one: start afresh.
      if (gl) {
        gl.getExtension('WEBGL_lose_context')?.loseContext();
        this.canvas.remove();
        this.canvas = this.newCanvas();
      }
    }
    const gl = this.canvas.getContext('webgl', CONTEXT_ATTRIBUTES);
    if (!gl) {
      this.dispose();
      throw new RendererUnavailableError('this browser could not create a WebGL context');
    }
    this.gl = gl;
    this.pipeline = new Webgl1Pipeline(gl, webgl1Capabilities(gl), this.maxMosaicSize);
  }

  /** 'webgl2' or 'webgl1' while a context is live, else null. */
  get kind(): RendererKind | null {
    return this.pipeline && !this.lost ? this.pipeline.kind : null;
  }

  /** The mosaic the WebGL1 path packed the volume into (null on WebGL2). */
  get mosaicLayout(): MosaicLayout | null {
    return this.pipeline?.mosaicLayout ?? null;
  }

  get contextLost(): boolean {
    return this.lost;
  }

  /** Uploads a volume's first frame (3D texture or mosaic); throws RangeError if the device cannot hold it. */
  setVolume(volume: Volume | null): void {
    this.pipeline?.setVolume(volume);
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

  /**
   * Draws a frame and resolves when the GPU has finished it: a fence sync on WebGL2, a one-pixel
   * readback on WebGL1. False if nothing could be drawn.
   */
  draw(frame: FrameState): Promise<boolean> {
    const gl = this.gl;
    if (!gl || !this.pipeline || this.lost || gl.isContextLost()) return Promise.resolve(false);
    this.pipeline.draw(frame);
    if ('fenceSync' in gl) return finished(gl);
    gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, ONE_PIXEL);
    return Promise.resolve(!gl.isContextLost());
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

  private newCanvas(): HTMLCanvasElement {
    const canvas = document.createElement('canvas');
    canvas.setAttribute('part', 'canvas');
    this.container.append(canvas);
    canvas.addEventListener('webglcontextlost', this.handleLost);
    canvas.addEventListener('webglcontextrestored', this.handleRestored);
    return canvas;
  }

  /** Rebuilds the pipeline of the same kind on a restored context, from the data kept. */
  private rebuildPipeline(): void {
    const gl = this.gl!;
    if ('texImage3D' in gl) {
      const capabilities = webgl2Capabilities(gl);
      if (!capabilities) throw new RendererUnavailableError('the restored WebGL2 context cannot render to float textures');
      this.pipeline = new Webgl2Pipeline(gl, capabilities);
    } else {
      this.pipeline = new Webgl1Pipeline(gl, webgl1Capabilities(gl), this.maxMosaicSize);
    }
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
    this.rebuildPipeline();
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
