import {
  CONTEXT_ATTRIBUTES,
  disabledForTesting,
  webgl1Capabilities,
  webgl2Capabilities,
  type GL,
  type RendererKind,
  type RendererRequest,
} from './capabilities.js';
import { Webgl1Pipeline, Webgl2Pipeline, type Pipeline } from './pipeline.js';

/** How often a fence is polled while the GPU finishes a frame. */
const FENCE_POLL_MS = 1;
/** Target of the one-pixel readback that makes WebGL1 wait for the GPU. */
const ONE_PIXEL = new Uint8Array(4);

/** Why no context could be had. */
export class RendererUnavailableError extends Error {
  constructor(message: string) {
    super(message);
    this.name = 'RendererUnavailableError';
  }
}

/** A viewer drawing with a shared context hears about its loss and restoration. */
export interface ContextClient {
  /** The context is gone, and every GPU object with it: forget yours, stop drawing. */
  onContextLost(): void;
  /** The pipeline is rebuilt: upload your data again and draw. */
  onContextRestored(): void;
}

/** Live shared contexts, one per kind, created on first use (never at import). */
const pool: Partial<Record<RendererKind, GpuContext>> = {};
/** Set once a WebGL2 context (with float targets) proved impossible, so `auto` stops trying. */
let webgl2Impossible = false;

/**
 * One WebGL context shared by every viewer of a kind on the page. Browsers cap live contexts (about
 * 16 in Chromium, fewer on phones) and drop the oldest beyond that, so a page of 24 viewers cannot
 * give each its own; compiling the ray caster once instead of per viewer also saves seconds on
 * software rasterisers. Each viewer draws into the corner of this context's hidden canvas and copies
 * the result into its own 2D canvas; its data lives in its own registry, so removing a viewer frees
 * exactly its memory, and the last one to leave frees the context itself.
 */
export class GpuContext {
  /** The frame in flight, if any (see exclusive). */
  private queue: Promise<unknown> = Promise.resolve();
  readonly canvas: HTMLCanvasElement;
  readonly gl: GL;
  readonly kind: RendererKind;
  pipeline: Pipeline | null;
  private readonly clients = new Set<ContextClient>();
  private lost = false;

  private constructor(kind: RendererKind, canvas: HTMLCanvasElement, gl: GL, pipeline: Pipeline) {
    this.kind = kind;
    this.canvas = canvas;
    this.gl = gl;
    this.pipeline = pipeline;
    canvas.addEventListener('webglcontextlost', this.handleLost);
    canvas.addEventListener('webglcontextrestored', this.handleRestored);
  }

  /** The shared context for `request` ('auto': WebGL2 when it can be had, else WebGL1). */
  static acquire(request: RendererRequest, client: ContextClient): GpuContext {
    let context: GpuContext | null = null;
    if (request !== 'webgl1' && !disabledForTesting('webgl2')) context = pool.webgl2 ?? (webgl2Impossible ? null : GpuContext.create('webgl2'));
    if (!context && request === 'webgl2') {
      throw new RendererUnavailableError('this browser could not create a WebGL2 context that renders to float textures');
    }
    context ??= pool.webgl1 ?? GpuContext.create('webgl1');
    if (!context) throw new RendererUnavailableError('this browser could not create a WebGL context');
    pool[context.kind] = context;
    context.clients.add(client);
    return context;
  }

  /** Live shared contexts (tests lose and restore them through WEBGL_lose_context). */
  static live(): GpuContext[] {
    return Object.values(pool).filter((c): c is GpuContext => c !== undefined);
  }

  private static create(kind: RendererKind): GpuContext | null {
    const canvas = document.createElement('canvas');
    canvas.width = 1;
    canvas.height = 1;
    // Viewers copy from this canvas right after drawing; preserving the buffer keeps that valid even
    // where a browser would clear an undisplayed canvas between tasks.
    const attributes = { ...CONTEXT_ATTRIBUTES, preserveDrawingBuffer: true };
    if (kind === 'webgl2') {
      const gl = canvas.getContext('webgl2', attributes);
      const capabilities = gl && webgl2Capabilities(gl);
      if (!gl || !capabilities) {
        webgl2Impossible = true;
        gl?.getExtension('WEBGL_lose_context')?.loseContext();
        return null;
      }
      return new GpuContext(kind, canvas, gl, new Webgl2Pipeline(gl, capabilities));
    }
    const gl = canvas.getContext('webgl', attributes);
    if (!gl) return null;
    return new GpuContext(kind, canvas, gl, new Webgl1Pipeline(gl, webgl1Capabilities(gl)));
  }

  /**
   * Runs `frame` (draw, wait for the GPU, copy out) when no other viewer's frame is in flight: the
   * viewers share the canvas's corner, so one frame's copy must come before the next one's draw.
   */
  exclusive<T>(frame: () => Promise<T>): Promise<T> {
    const run = this.queue.then(frame, frame);
    this.queue = run.then(
      () => undefined,
      () => undefined,
    );
    return run;
  }

  get isLost(): boolean {
    return this.lost || this.gl.isContextLost();
  }

  /** Makes the hidden canvas at least width x height (it never shrinks). */
  ensureCanvasSize(width: number, height: number): void {
    if (this.canvas.width < width) this.canvas.width = width;
    if (this.canvas.height < height) this.canvas.height = height;
  }

  /** Copies the width x height corner into the whole of `output` (scaled up when the frame was a reduced draft). */
  present(output: CanvasRenderingContext2D, width: number, height: number): void {
    // The GL corner (0, 0) is bottom-left; as an image the canvas's top row comes first.
    output.drawImage(this.canvas, 0, this.canvas.height - height, width, height, 0, 0, output.canvas.width, output.canvas.height);
  }

  /** Resolves true once the GPU finished everything issued so far: a fence on WebGL2, a one-pixel readback on WebGL1. */
  finished(): Promise<boolean> {
    const gl = this.gl;
    if (!('fenceSync' in gl)) {
      gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, ONE_PIXEL);
      return Promise.resolve(!gl.isContextLost());
    }
    const sync = gl.fenceSync(gl.SYNC_GPU_COMMANDS_COMPLETE, 0);
    gl.flush();
    if (!sync) return Promise.resolve(!gl.isContextLost());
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

  /** A viewer is done with the context; the last one frees it and gives it back to the browser. */
  release(client: ContextClient): void {
    this.clients.delete(client);
    if (this.clients.size > 0) return;
    if (pool[this.kind] === this) delete pool[this.kind];
    this.pipeline?.dispose();
    this.pipeline = null;
    this.canvas.removeEventListener('webglcontextlost', this.handleLost);
    this.canvas.removeEventListener('webglcontextrestored', this.handleRestored);
    // NOTE: losing the context on purpose frees the browser's context slot at once, not at GC time.
    this.gl.getExtension('WEBGL_lose_context')?.loseContext();
  }

  private readonly handleLost = (event: Event) => {
    // preventDefault asks the browser to restore the context later.
    event.preventDefault();
    this.lost = true;
    this.pipeline?.registry.forgetAll();
    this.pipeline = null;
    for (const client of this.clients) client.onContextLost();
  };

  private readonly handleRestored = () => {
    if (this.clients.size === 0) return;
    this.lost = false;
    const gl = this.gl;
    if ('texImage3D' in gl) {
      const capabilities = webgl2Capabilities(gl);
      if (!capabilities) return;
      this.pipeline = new Webgl2Pipeline(gl, capabilities);
    } else {
      this.pipeline = new Webgl1Pipeline(gl, webgl1Capabilities(gl));
    }
    for (const client of this.clients) client.onContextRestored();
  };
}
