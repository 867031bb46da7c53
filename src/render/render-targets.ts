import * as twgl from 'twgl.js';
import type { GL } from './capabilities.js';
import type { GpuResourceRegistry } from './gpu-resources.js';

/** An attachment and the bytes per pixel it holds (for the resource counter). */
export type TargetAttachment = twgl.AttachmentOptions & { bytesPerPixel: number };

/** GL constants of extensions, which WebGL1 contexts do not carry as properties. */
const HALF_FLOAT_OES = 0x8d61;

/** One off-screen target of a pass, created at the canvas size and resized with it. */
export class RenderTarget {
  info: twgl.FramebufferInfo;

  constructor(
    private readonly gl: GL,
    private readonly registry: GpuResourceRegistry,
    private readonly attachments: TargetAttachment[],
    width: number,
    height: number,
  ) {
    this.info = twgl.createFramebufferInfo(gl, attachments, width, height);
    registry.track('framebuffer', this.info.framebuffer);
    this.trackAttachments();
    this.check();
  }

  /** Texture of attachment `index`, in the order given. */
  texture(index: number): WebGLTexture {
    return this.info.attachments[index] as WebGLTexture;
  }

  /** Width and height in pixels. */
  get size(): [number, number] {
    return [this.info.width, this.info.height];
  }

  /**
   * Grows the target to hold at least width x height (it never shrinks): one context draws viewers
   * of different sizes in turn, each into the corner (0, 0) of the shared targets.
   */
  ensureSize(width: number, height: number): void {
    const w = Math.max(this.info.width, width);
    const h = Math.max(this.info.height, height);
    if (this.info.width === w && this.info.height === h) return;
    twgl.resizeFramebufferInfo(this.gl, this.info, this.attachments, w, h);
    this.info.width = w;
    this.info.height = h;
    this.trackAttachments();
  }

  /** Binds the target with a viewport of width x height at its corner. */
  bind(width: number, height: number): void {
    this.gl.bindFramebuffer(this.gl.FRAMEBUFFER, this.info.framebuffer);
    this.gl.viewport(0, 0, width, height);
  }

  private trackAttachments(): void {
    const pixels = this.info.width * this.info.height;
    this.info.attachments.forEach((attachment, i) => {
      const spec = this.attachments[i]!;
      // A shared attachment (passed in as `attachment`) belongs to the target that made it.
      if (spec.attachment) return;
      const kind = attachment instanceof WebGLRenderbuffer ? 'renderbuffer' : 'texture';
      this.registry.track(kind, attachment as WebGLTexture | WebGLRenderbuffer, pixels * spec.bytesPerPixel);
    });
  }

  private check(): void {
    const gl = this.gl;
    const status = gl.checkFramebufferStatus(gl.FRAMEBUFFER);
    gl.bindFramebuffer(gl.FRAMEBUFFER, null);
    if (status !== gl.FRAMEBUFFER_COMPLETE) {
      // Leave nothing behind: the caller falls back or reports the error.
      for (const attachment of this.info.attachments) this.registry.release(attachment as WebGLTexture);
      this.registry.release(this.info.framebuffer);
      throw new Error(`render target incomplete (status 0x${status.toString(16)})`);
    }
  }
}

/** Exit-point target of the colour cube pass (WebGL2): float RGBA so texture coordinates keep their precision. */
export function exitTarget(gl: WebGL2RenderingContext, registry: GpuResourceRegistry, format: 'rgba32f' | 'rgba16f'): RenderTarget {
  const internalFormat = format === 'rgba32f' ? gl.RGBA32F : gl.RGBA16F;
  return new RenderTarget(
    gl,
    registry,
    [{ internalFormat, format: gl.RGBA, type: gl.FLOAT, minMag: gl.NEAREST, bytesPerPixel: format === 'rgba32f' ? 16 : 8 }],
    1,
    1,
  );
}

/** Exit-point target of the colour cube pass (WebGL1): RGBA float or half float (OES_texture_float / _half_float). */
export function webgl1ExitTarget(gl: WebGLRenderingContext, registry: GpuResourceRegistry, format: 'float' | 'half-float'): RenderTarget {
  const type = format === 'float' ? gl.FLOAT : HALF_FLOAT_OES;
  return new RenderTarget(
    gl,
    registry,
    [{ internalFormat: gl.RGBA, format: gl.RGBA, type, minMag: gl.NEAREST, bytesPerPixel: format === 'float' ? 16 : 8 }],
    1,
    1,
  );
}

/** Colour + depth target of the geometry (fibre) pass, both textures: the raymarch reads them. */
function geometryTarget(gl: GL, registry: GpuResourceRegistry): RenderTarget {
  const webgl2 = 'texImage3D' in gl;
  const colour: TargetAttachment = webgl2
    ? { internalFormat: (gl as WebGL2RenderingContext).RGBA8, format: gl.RGBA, type: gl.UNSIGNED_BYTE, minMag: gl.NEAREST, bytesPerPixel: 4 }
    : { internalFormat: gl.RGBA, format: gl.RGBA, type: gl.UNSIGNED_BYTE, minMag: gl.NEAREST, bytesPerPixel: 4 };
  const depth: TargetAttachment = {
    internalFormat: webgl2 ? (gl as WebGL2RenderingContext).DEPTH_COMPONENT24 : gl.DEPTH_COMPONENT,
    format: gl.DEPTH_COMPONENT,
    type: gl.UNSIGNED_INT,
    attachmentPoint: gl.DEPTH_ATTACHMENT,
    minMag: gl.NEAREST,
    bytesPerPixel: 4,
  };
  return new RenderTarget(gl, registry, [colour, depth], 1, 1);
}

/**
 * For WebGL1 without WEBGL_depth_texture: a colour target with a 16-bit depth renderbuffer for the
 * depth test, and a second RGBA8 target sharing that renderbuffer, into which a second draw writes
 * the window depth packed into 24 bits.
 */
function packedDepthTargets(gl: WebGLRenderingContext, registry: GpuResourceRegistry): { colour: RenderTarget; depth: RenderTarget } {
  const rgba = { internalFormat: gl.RGBA, format: gl.RGBA, type: gl.UNSIGNED_BYTE, minMag: gl.NEAREST, bytesPerPixel: 4 };
  const colour = new RenderTarget(
    gl,
    registry,
    [rgba, { format: gl.DEPTH_COMPONENT16, attachmentPoint: gl.DEPTH_ATTACHMENT, bytesPerPixel: 2 }],
    1,
    1,
  );
  const sharedDepth = colour.info.attachments[1] as WebGLRenderbuffer;
  // Both targets resize the shared renderbuffer (same format) and grow together: same size.
  const depth = new RenderTarget(
    gl,
    registry,
    [rgba, { attachment: sharedDepth, format: gl.DEPTH_COMPONENT16, attachmentPoint: gl.DEPTH_ATTACHMENT, bytesPerPixel: 0 }],
    1,
    1,
  );
  return { colour, depth };
}

/**
 * WebGL2 peel layers: colour and the packed window depth as two colour attachments written by one
 * draw (multiple render targets), over a 24-bit depth texture for the depth test (never sampled).
 */
function packedDepthMrtTarget(gl: WebGL2RenderingContext, registry: GpuResourceRegistry): RenderTarget {
  const rgba = { internalFormat: gl.RGBA8, format: gl.RGBA, type: gl.UNSIGNED_BYTE, minMag: gl.NEAREST, bytesPerPixel: 4 };
  const depth = { internalFormat: gl.DEPTH_COMPONENT24, format: gl.DEPTH_COMPONENT, type: gl.UNSIGNED_INT, attachmentPoint: gl.DEPTH_ATTACHMENT, minMag: gl.NEAREST, bytesPerPixel: 4 };
  const target = new RenderTarget(gl, registry, [rgba, { ...rgba, attachmentPoint: gl.COLOR_ATTACHMENT1 }, depth], 1, 1);
  gl.bindFramebuffer(gl.FRAMEBUFFER, target.info.framebuffer);
  gl.drawBuffers([gl.COLOR_ATTACHMENT0, gl.COLOR_ATTACHMENT1]);
  gl.bindFramebuffer(gl.FRAMEBUFFER, null);
  return target;
}

/**
 * How a target pair keeps its depth for sampling: `textures`, a depth texture; `packed`, an RGBA8
 * target sharing the depth renderbuffer, into which a second draw packs the depth (WebGL1, and
 * WebGL1 peel layers); `packed-mrt`, the packed depth as a second colour attachment written in the
 * same draw (WebGL2 peel layers). Peel layers pack their depth because the peel compares a surface
 * with itself and needs it exactly (WebKit's depth textures did not read back exactly enough).
 */
export type DepthStorage = 'textures' | 'packed' | 'packed-mrt';

/** A colour target and where its depth can be sampled (see DepthStorage). */
export class ColourDepthTargets {
  private constructor(
    readonly colour: RenderTarget,
    /** The second target a second draw packs the depth into (`packed` only). */
    readonly packed: RenderTarget | null,
    /** The depth is packed into the colour target's second attachment by the same draw. */
    readonly mrt: boolean,
  ) {}

  static create(gl: GL, registry: GpuResourceRegistry, storage: DepthStorage): ColourDepthTargets {
    if (storage === 'textures') return new ColourDepthTargets(geometryTarget(gl, registry), null, false);
    if (storage === 'packed-mrt') return new ColourDepthTargets(packedDepthMrtTarget(gl as WebGL2RenderingContext, registry), null, true);
    const targets = packedDepthTargets(gl as WebGLRenderingContext, registry);
    return new ColourDepthTargets(targets.colour, targets.depth, false);
  }

  /** The sampled depth is packed RGBA8 (else a depth texture). */
  get depthPacked(): boolean {
    return this.packed !== null || this.mrt;
  }

  get colourTexture(): WebGLTexture {
    return this.colour.texture(0);
  }

  /** The depth texture, or the packed-depth colour texture (the second attachment with `mrt`). */
  get depthTexture(): WebGLTexture {
    return this.packed ? this.packed.texture(0) : this.colour.texture(1);
  }

  get size(): [number, number] {
    return this.colour.size;
  }

  ensureSize(width: number, height: number): void {
    this.colour.ensureSize(width, height);
    this.packed?.ensureSize(width, height);
  }
}

/**
 * What a geometry draw writes: the colour; the packed depth (the second draw of a packed target); or
 * both at once into two render targets (WebGL2 peel layers).
 */
export type GeometryOutput = 'colour' | 'packed-depth' | 'mrt';

/**
 * Draws geometry into the corner of a target pair with depth test and depth writes; where the
 * depth is packed into a second target (no depth textures, WebGL1 peel layers) the same geometry is
 * drawn again to write it, and LEQUAL keeps exactly the nearest fragment of each pixel.
 */
export function drawWithDepth(gl: GL, targets: ColourDepthTargets, widthPx: number, heightPx: number, draw: (output: GeometryOutput) => void): void {
  gl.enable(gl.DEPTH_TEST);
  gl.depthMask(true);
  gl.depthFunc(gl.LESS);
  targets.colour.bind(widthPx, heightPx);
  draw(targets.mrt ? 'mrt' : 'colour');
  if (targets.packed) {
    targets.packed.bind(widthPx, heightPx);
    gl.depthFunc(gl.LEQUAL);
    gl.depthMask(false);
    draw('packed-depth');
    gl.depthMask(true);
  }
  gl.disable(gl.DEPTH_TEST);
}
