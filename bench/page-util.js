// Helpers shared by the two benchmark pages (runs in the browser).

export function median(values) {
  const sorted = [...values].sort((a, b) => a - b);
  const mid = sorted.length >> 1;
  return sorted.length % 2 ? sorted[mid] : (sorted[mid - 1] + sorted[mid]) / 2;
}

export function sleep(ms) {
  return new Promise((resolve) => setTimeout(resolve, ms));
}

/** Resolves after `n` animation frames: lets pending ResizeObserver/rAF work of an engine run. */
export async function animationFrames(n) {
  for (let i = 0; i < n; i++) await new Promise((resolve) => requestAnimationFrame(resolve));
}

/** Used JS heap in bytes (Chromium only; precise with --enable-precise-memory-info), or null. */
export function jsHeapBytes() {
  return performance.memory ? performance.memory.usedJSHeapSize : null;
}

/** The GPU (renderer string) behind a WebGL context, e.g. "ANGLE (Google, Vulkan ... SwiftShader ...)". */
export function glRendererName(gl) {
  const info = gl.getExtension('WEBGL_debug_renderer_info');
  return String(gl.getParameter(info ? info.UNMASKED_RENDERER_WEBGL : gl.RENDERER));
}

/**
 * Degrees of azimuth for frame `i` of a run: alternate +1°/-1° around the start so every frame moves
 * the camera (nothing can be served from a cache) and an even number of frames ends on the start view,
 * which is then the one in the screenshot.
 */
export function azimuthForFrame(startDeg, i) {
  return startDeg + (i % 2 === 0 ? 1 : 0);
}

/**
 * Fraction of pixels of a PNG (a data: URL) brighter than `threshold` in any channel: tells a blank
 * canvas from a drawn brain, and shows whether both engines cover about the same screen area (the
 * ray-casting cost grows with it).
 */
export async function litFraction(pngDataUrl, threshold = 8) {
  const blob = await (await fetch(pngDataUrl)).blob();
  const bitmap = await createImageBitmap(blob);
  const canvas = new OffscreenCanvas(bitmap.width, bitmap.height);
  const context = canvas.getContext('2d');
  context.drawImage(bitmap, 0, 0);
  const { data } = context.getImageData(0, 0, bitmap.width, bitmap.height);
  let lit = 0;
  for (let p = 0; p < data.length; p += 4) {
    if (data[p] > threshold || data[p + 1] > threshold || data[p + 2] > threshold) lit++;
  }
  return lit / (data.length / 4);
}

/** Samples usedJSHeapSize every `intervalMs` until stop(), which returns the largest sample (or null). */
export function heapPeakSampler(intervalMs = 20) {
  let peak = jsHeapBytes();
  const timer = setInterval(() => {
    const now = jsHeapBytes();
    if (now !== null && (peak === null || now > peak)) peak = now;
  }, intervalMs);
  return {
    stop() {
      clearInterval(timer);
      const now = jsHeapBytes();
      return now !== null && (peak === null || now > peak) ? now : peak;
    },
  };
}

async function rgbOf(pngDataUrl) {
  const bitmap = await createImageBitmap(await (await fetch(pngDataUrl)).blob());
  const canvas = new OffscreenCanvas(bitmap.width, bitmap.height);
  const context = canvas.getContext('2d');
  context.drawImage(bitmap, 0, 0);
  return context.getImageData(0, 0, bitmap.width, bitmap.height).data;
}

/** PSNR in dB of image `a` against reference `b` (RGB channels, peak 255; Infinity when identical). */
export async function psnr(aDataUrl, bDataUrl) {
  const [a, b] = await Promise.all([rgbOf(aDataUrl), rgbOf(bDataUrl)]);
  if (a.length !== b.length) return NaN;
  let sum = 0;
  for (let p = 0; p < a.length; p += 4) {
    for (let c = 0; c < 3; c++) sum += (a[p + c] - b[p + c]) ** 2;
  }
  const mse = sum / ((a.length / 4) * 3);
  return mse === 0 ? Infinity : 10 * Math.log10((255 * 255) / mse);
}

/** Records main-thread long tasks (Chromium's longtask entries, 50 ms and more) until stop(): the longest, in ms. */
export function longTaskRecorder() {
  let longest = 0;
  let observer = null;
  try {
    observer = new PerformanceObserver((list) => {
      for (const entry of list.getEntries()) longest = Math.max(longest, entry.duration);
    });
    observer.observe({ type: 'longtask' });
  } catch {
    return { stop: () => null };
  }
  return {
    stop() {
      for (const entry of observer.takeRecords()) longest = Math.max(longest, entry.duration);
      observer.disconnect();
      return longest;
    },
  };
}
