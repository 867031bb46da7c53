import * as twgl from 'twgl.js';
import type { GpuResourceRegistry } from './gpu-resources.js';

/** One off-screen target of a pass, created at the canvas size and resized with it. */
export class RenderTarget {
  info: twgl.FramebufferInfo;

  constructor(
    private readonly gl: WebGL2RenderingContext,
    private readonly registry: GpuResourceRegistry,
    private readonly attachments: (twgl.AttachmentOptions & { bytesPerPixel: number })[],
    width: number,
    height: number,
  ) {
    this.info = twgl.createFramebufferInfo(gl, attachments, width, height);
    this.check();
    registry.track('framebuffer', this.info.framebuffer);
    this.trackAttachments();
  }

  /** Texture of attachment `index` (textures only, in the order given). */
  texture(index: number): WebGLTexture {
    return this.info.attachments[index] as WebGLTexture;
  }

  /** Matches the target to the drawing buffer; cheap when the size did not change. */
  resize(width: number, height: number): void {
    if (this.info.width === width && this.info.height === height) return;
    twgl.resizeFramebufferInfo(this.gl, this.info, this.attachments, width, height);
    this.info.width = width;
    this.info.height = height;
    this.trackAttachments();
  }

  bind(): void {
    twgl.bindFramebufferInfo(this.gl, this.info);
  }

  private trackAttachments(): void {
    const pixels = this.info.width * this.info.height;
    this.info.attachments.forEach((attachment, i) => {
      this.registry.track('texture', attachment as WebGLTexture, pixels * this.attachments[i]!.bytesPerPixel);
    });
  }

  private check(): void {
    const gl = this.gl;
    const status = gl.checkFramebufferStatus(gl.FRAMEBUFFER);
    gl.bindFramebuffer(gl.FRAMEBUFFER, null);
    if (status !== gl.FRAMEBUFFER_COMPLETE) {
      throw new Error(`render target incomplete (status 0x${status.toString(16)})`);
    }
  }
}

/** Exit-point target of the colour cube pass: float RGBA so texture coordinates keep their precision. */
export function exitTarget(
  gl: WebGL2RenderingContext,
  registry: GpuResourceRegistry,
  format: 'rgba32f' | 'rgba16f',
  width: number,
  height: number,
): RenderTarget {
  const internalFormat = format === 'rgba32f' ? gl.RGBA32F : gl.RGBA16F;
  return new RenderTarget(
    gl,
    registry,
    [{ internalFormat, format: gl.RGBA, type: gl.FLOAT, minMag: gl.NEAREST, bytesPerPixel: format === 'rgba32f' ? 16 : 8 }],
    width,
    height,
  );
}

/** Colour + depth target of the geometry (fibre) pass. Both are textures: the raymarch reads them. */
export function geometryTarget(
  gl: WebGL2RenderingContext,
  registry: GpuResourceRegistry,
  width: number,
  height: number,
): RenderTarget {
  return new RenderTarget(
    gl,
    registry,
    [
      { internalFormat: gl.RGBA8, format: gl.RGBA, type: gl.UNSIGNED_BYTE, minMag: gl.NEAREST, bytesPerPixel: 4 },
      {
        internalFormat: gl.DEPTH_COMPONENT24,
        format: gl.DEPTH_COMPONENT,
        type: gl.UNSIGNED_INT,
        attachmentPoint: gl.DEPTH_ATTACHMENT,
        minMag: gl.NEAREST,
        bytesPerPixel: 4,
      },
    ],
    width,
    height,
  );
}
