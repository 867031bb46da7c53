// Types of scripts/range-server.mjs (for the TypeScript tests that import it).
export interface RangeServerStats {
  requests: number;
  bytesSent: number;
}
export interface RangeServer {
  url: string;
  stats: RangeServerStats;
  resetStats(): void;
  close(): Promise<void>;
}
export function startRangeServer(options?: { root?: string; roots?: string[]; mode?: 'range' | 'no-range' }): Promise<RangeServer>;
export function resolveUnder(roots: string[], relativePath: string): string | null;
export function rangeMiddleware(prefix: string, roots: string[], mode: 'range' | 'no-range', stats?: RangeServerStats): unknown;
