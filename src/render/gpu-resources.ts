import type { GpuResourceCounts } from '../types.js';

export type { GpuResourceCounts } from '../types.js';
/** Kinds of GPU object the pipeline creates. */
export type GpuResourceKind = 'texture' | 'buffer' | 'framebuffer' | 'renderbuffer' | 'program' | 'vertexArray';

type GL = WebGLRenderingContext | WebGL2RenderingContext;
type GpuObject = WebGLTexture | WebGLBuffer | WebGLFramebuffer | WebGLRenderbuffer | WebGLProgram | WebGLVertexArrayObject;

/** Page-wide totals over every registry, so a test can check that removed elements gave memory back. */
const pageTotals: GpuResourceCounts = emptyCounts();

function emptyCounts(): GpuResourceCounts {
  return { textures: 0, buffers: 0, framebuffers: 0, renderbuffers: 0, programs: 0, vertexArrays: 0, bytes: 0 };
}

const FIELD: Record<GpuResourceKind, keyof Omit<GpuResourceCounts, 'bytes'>> = {
  texture: 'textures',
  buffer: 'buffers',
  framebuffer: 'framebuffers',
  renderbuffer: 'renderbuffers',
  program: 'programs',
  vertexArray: 'vertexArrays',
};

/** Live GPU objects of every viewer on the page. */
export function pageGpuResources(): GpuResourceCounts {
  return { ...pageTotals };
}

/** Remembers every GPU object one pipeline made, so all of them can be deleted at teardown. */
export class GpuResourceRegistry {
  private readonly objects = new Map<GpuObject, { kind: GpuResourceKind; bytes: number }>();
  private readonly counts = emptyCounts();

  constructor(private readonly gl: GL) {}

  /** Records `object` (and the bytes it holds) and returns it. */
  track<T extends GpuObject>(kind: GpuResourceKind, object: T, bytes = 0): T {
    const known = this.objects.get(object);
    if (known) {
      this.adjust(known.kind, 0, bytes - known.bytes);
      known.bytes = bytes;
      return object;
    }
    this.objects.set(object, { kind, bytes });
    this.adjust(kind, 1, bytes);
    return object;
  }

  /** Updates the byte size of a tracked object (a texture resized in place). */
  resize(object: GpuObject, bytes: number): void {
    const known = this.objects.get(object);
    if (known) this.track(known.kind, object, bytes);
  }

  /** Deletes one tracked object. */
  release(object: GpuObject | null | undefined): void {
    if (!object) return;
    const known = this.objects.get(object);
    if (!known) return;
    this.objects.delete(object);
    this.adjust(known.kind, -1, -known.bytes);
    this.destroy(known.kind, object);
  }

  /** Deletes every tracked object. */
  releaseAll(): void {
    for (const object of [...this.objects.keys()]) this.release(object);
  }

  /** Forgets every object without calling into GL (the context is lost: the driver already freed them). */
  forgetAll(): void {
    for (const [, { kind, bytes }] of this.objects) this.adjust(kind, -1, -bytes);
    this.objects.clear();
  }

  snapshot(): GpuResourceCounts {
    return { ...this.counts };
  }

  private adjust(kind: GpuResourceKind, count: number, bytes: number): void {
    const field = FIELD[kind];
    this.counts[field] += count;
    this.counts.bytes += bytes;
    pageTotals[field] += count;
    pageTotals.bytes += bytes;
  }

  private destroy(kind: GpuResourceKind, object: GpuObject): void {
    const gl = this.gl;
    switch (kind) {
      case 'texture':
        gl.deleteTexture(object as WebGLTexture);
        break;
      case 'buffer':
        gl.deleteBuffer(object as WebGLBuffer);
        break;
      case 'framebuffer':
        gl.deleteFramebuffer(object as WebGLFramebuffer);
        break;
      case 'renderbuffer':
        gl.deleteRenderbuffer(object as WebGLRenderbuffer);
        break;
      case 'program': {
        const program = object as WebGLProgram;
        for (const shader of gl.getAttachedShaders(program) ?? []) gl.deleteShader(shader);
        gl.deleteProgram(program);
        break;
      }
      case 'vertexArray':
        (gl as WebGL2RenderingContext).deleteVertexArray(object as WebGLVertexArrayObject);
        break;
    }
  }
}
