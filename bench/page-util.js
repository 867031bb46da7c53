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

/**
 * The sampling floor of this machine's WebGL2: trilinear samples per second of a bare full-screen
 * pass (width x height, `samples` samples of an R8 3D texture of size³ per pixel along a ray, a
 * constant loop bound and nothing else), the median of `frames` timed draws after one untimed.
 * A frame of N samples cannot take less than N / this rate.
 */
export function samplingFloor({ width = 800, height = 600, samples = 128, size = 256, frames = 5 } = {}) {
  const canvas = document.createElement('canvas');
  canvas.width = width;
  canvas.height = height;
  const gl = canvas.getContext('webgl2');
  if (!gl) throw new Error('no WebGL2');
  const texels = new Uint8Array(size * size * size);
  for (let i = 0; i < texels.length; i++) texels[i] = (i * 2654435761) >>> 24;
  const texture = gl.createTexture();
  gl.bindTexture(gl.TEXTURE_3D, texture);
  gl.pixelStorei(gl.UNPACK_ALIGNMENT, 1);
  gl.texImage3D(gl.TEXTURE_3D, 0, gl.R8, size, size, size, 0, gl.RED, gl.UNSIGNED_BYTE, texels);
  gl.texParameteri(gl.TEXTURE_3D, gl.TEXTURE_MIN_FILTER, gl.LINEAR);
  gl.texParameteri(gl.TEXTURE_3D, gl.TEXTURE_MAG_FILTER, gl.LINEAR);
  const compile = (type, source) => {
    const shader = gl.createShader(type);
    gl.shaderSource(shader, source);
    gl.compileShader(shader);
    if (!gl.getShaderParameter(shader, gl.COMPILE_STATUS)) throw new Error(gl.getShaderInfoLog(shader));
    return shader;
  };
  const program = gl.createProgram();
  gl.attachShader(program, compile(gl.VERTEX_SHADER, '#version 300 es\nin vec2 a;out vec2 uv;void main(){uv=a*0.5+0.5;gl_Position=vec4(a,0.0,1.0);}'));
  gl.attachShader(
    program,
    compile(
      gl.FRAGMENT_SHADER,
      `#version 300 es
precision highp float; precision highp sampler3D;
uniform sampler3D u_volume; in vec2 uv; out vec4 colour;
void main() {
  vec3 p = vec3(uv, 0.0);
  vec3 dp = vec3(0.1, 0.05, 1.0) / float(${samples});
  float sum = 0.0;
  for (int i = 0; i < ${samples}; i++) { sum += texture(u_volume, p).r; p += dp; }
  colour = vec4(vec3(sum / float(${samples})), 1.0);
}`,
    ),
  );
  gl.bindAttribLocation(program, 0, 'a');
  gl.linkProgram(program);
  gl.useProgram(program);
  gl.bindBuffer(gl.ARRAY_BUFFER, gl.createBuffer());
  gl.bufferData(gl.ARRAY_BUFFER, new Float32Array([-1, -1, 3, -1, -1, 3]), gl.STATIC_DRAW);
  gl.enableVertexAttribArray(0);
  gl.vertexAttribPointer(0, 2, gl.FLOAT, false, 0, 0);
  const pixel = new Uint8Array(4);
  const draw = () => {
    const t = performance.now();
    gl.drawArrays(gl.TRIANGLES, 0, 3);
    gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, pixel);
    return performance.now() - t;
  };
  draw();
  const ms = median(Array.from({ length: frames }, draw));
  gl.getExtension('WEBGL_lose_context')?.loseContext();
  return { ms, samplesPerSecond: (width * height * samples) / (ms / 1000), width, height, samples, size };
}
