// Chunks handed over one message at a time (the page posting a download to the parse worker) as an
// async iterable a stream parser reads: it waits while the queue is empty, ends at close() and throws
// the error given to fail().

export class ChunkQueue implements AsyncIterable<Uint8Array> {
  private chunks: Uint8Array[] = [];
  /** The next chunk to read: taken chunks stay before it until half the array is taken (a read is O(1), not a shift). */
  private head = 0;
  private closed = false;
  private failure: { error: unknown } | null = null;
  private wake: (() => void) | null = null;

  push(chunk: Uint8Array): void {
    if (this.closed) return;
    this.chunks.push(chunk);
    this.notify();
  }

  /** No more chunks: the reader ends once it has taken those queued. */
  close(): void {
    this.closed = true;
    this.notify();
  }

  /** The reader throws `error` at its next read (queued chunks are dropped). */
  fail(error: unknown): void {
    this.failure ??= { error };
    this.chunks = [];
    this.head = 0;
    this.closed = true;
    this.notify();
  }

  async *[Symbol.asyncIterator](): AsyncGenerator<Uint8Array> {
    for (;;) {
      if (this.failure) throw this.failure.error;
      const next = this.take();
      if (next) yield next;
      else if (this.closed) return;
      else await new Promise<void>((resolve) => (this.wake = resolve));
    }
  }

  private take(): Uint8Array | undefined {
    if (this.head >= this.chunks.length) return undefined;
    const next = this.chunks[this.head++];
    if (this.head * 2 >= this.chunks.length) {
      this.chunks = this.chunks.slice(this.head);
      this.head = 0;
    }
    return next;
  }

  private notify(): void {
    const wake = this.wake;
    this.wake = null;
    wake?.();
  }
}
