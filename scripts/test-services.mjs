// Background programs the browser tests need, started and stopped by scripts/run-tests.mjs:
// an Xvfb display for the headful engines (Firefox, WebKitGTK) and WebKitWebDriver.
//
// Each runs in its own process group (spawn detached), so stopping it also ends what it started
// (WebKitWebDriver -> MiniBrowser -> WebKitWebProcess ...), and so a Ctrl-C in the terminal does not
// kill them before the tests that use them have shut down: run-tests.mjs stops them itself, on
// success, failure, SIGINT/SIGTERM/SIGHUP, and (synchronously, SIGKILL) on process exit.
import { spawn, spawnSync } from 'node:child_process';
import { randomBytes } from 'node:crypto';
import { closeSync, existsSync, openSync, readFileSync } from 'node:fs';
import { createServer } from 'node:net';
import { join } from 'node:path';

/** Services still running: { name, child, stop() }. */
const running = new Set();

function groupKill(child, signal) {
  try {
    process.kill(-child.pid, signal);
  } catch {
    try {
      child.kill(signal);
    } catch {
      // already gone
    }
  }
}

function exited(child) {
  return child.exitCode !== null || child.signalCode !== null;
}

/** SIGTERM to the service's process group, SIGKILL after `graceMs`; resolves when it has exited. */
function stopChild(child, graceMs = 5000) {
  if (exited(child)) return Promise.resolve();
  return new Promise((resolve) => {
    const timer = setTimeout(() => groupKill(child, 'SIGKILL'), graceMs);
    child.once('exit', () => {
      clearTimeout(timer);
      // Anything the service left in its group (a browser it started) goes too.
      groupKill(child, 'SIGKILL');
      resolve();
    });
    groupKill(child, 'SIGTERM');
  });
}

function track(name, child) {
  const service = { name, child, stop: () => stopChild(child).then(() => running.delete(service)) };
  running.add(service);
  child.once('exit', () => {
    if (!service.stopping) running.delete(service);
  });
  return service;
}

/** Stops every service still running (in reverse start order: the driver before the display). */
export async function stopAllServices() {
  for (const service of [...running].reverse()) {
    service.stopping = true;
    await service.stop();
  }
}

/** Last resort on process exit: no awaiting there, so SIGKILL each group. */
export function killAllServicesNow() {
  for (const service of running) groupKill(service.child, 'SIGKILL');
  running.clear();
}

function tail(file, lines = 15) {
  try {
    return readFileSync(file, 'utf8').trimEnd().split('\n').slice(-lines).join('\n');
  } catch {
    return '';
  }
}

/**
 * Starts `Xvfb :<n> -screen 0 1280x1024x24 -nolisten tcp` on the first free display number from
 * 99 up, with a fresh MIT-MAGIC-COOKIE in <workDir>/Xauthority when xauth is installed. Waits until
 * the server accepts connections (-displayfd: Xvfb writes the display number once it is ready).
 * Returns { display: ':n', env: { DISPLAY, XAUTHORITY? }, stop() }.
 */
export async function startXvfb({ xvfb, xauth, workDir, screen = '1280x1024x24', timeoutMs = 20000 }) {
  const errors = [];
  for (let n = 99; n < 199; n++) {
    if (existsSync(`/tmp/.X${n}-lock`) || existsSync(`/tmp/.X11-unix/X${n}`)) continue;
    const display = `:${n}`;
    // X11 even on a Wayland desktop: GTK (Firefox, MiniBrowser) would otherwise open its windows there.
    const env = { DISPLAY: display, GDK_BACKEND: 'x11', MOZ_ENABLE_WAYLAND: '0' };
    const args = [display, '-screen', '0', screen, '-nolisten', 'tcp', '-displayfd', '3'];
    if (xauth) {
      const authFile = join(workDir, 'Xauthority');
      closeSync(openSync(authFile, 'a'));
      const cookie = randomBytes(16).toString('hex');
      const added = spawnSync(xauth, ['-q', '-f', authFile, 'add', display, '.', cookie], { encoding: 'utf8' });
      if (added.status === 0) {
        args.push('-auth', authFile);
        env.XAUTHORITY = authFile;
      }
    }
    const log = join(workDir, `xvfb-${n}.log`);
    const logFd = openSync(log, 'w');
    const child = spawn(xvfb, args, { detached: true, stdio: ['ignore', logFd, logFd, 'pipe'] });
    closeSync(logFd);
    const service = track(`Xvfb ${display}`, child);
    const ready = await new Promise((resolve) => {
      const timer = setTimeout(() => resolve(false), timeoutMs);
      child.stdio[3].on('data', () => {
        clearTimeout(timer);
        resolve(true);
      });
      child.once('exit', () => {
        clearTimeout(timer);
        resolve(false);
      });
      child.once('error', (error) => {
        errors.push(error.message);
        clearTimeout(timer);
        resolve(false);
      });
    });
    if (ready) return { display, env, pid: child.pid, log, stop: service.stop };
    await service.stop();
    errors.push(`${display}: ${tail(log, 3) || 'did not start'}`);
    // "Server is already active for display n": another X server took it; try the next number.
    if (!/already active|in use|lock/i.test(errors.at(-1))) break;
  }
  throw new Error(`Xvfb (${xvfb}) did not start:\n${errors.join('\n')}`);
}

/** A TCP port nobody listens on right now (127.0.0.1). */
export function freePort() {
  return new Promise((resolve, reject) => {
    const server = createServer();
    server.unref();
    server.once('error', reject);
    server.listen(0, '127.0.0.1', () => {
      const { port } = server.address();
      server.close(() => resolve(port));
    });
  });
}

/**
 * Starts `WebKitWebDriver --port=<free port>` (loopback only) with the display in its
 * environment (the MiniBrowser it launches inherits it) and waits for GET /status to answer.
 * Returns { port, pid, log, stop() }.
 */
export async function startWebKitDriver({ driver, env = {}, workDir, timeoutMs = 20000 }) {
  let lastError = '';
  for (let attempt = 0; attempt < 3; attempt++) {
    const port = await freePort();
    const log = join(workDir, `webkitwebdriver-${port}.log`);
    const logFd = openSync(log, 'w');
    const child = spawn(driver, [`--port=${port}`], { detached: true, stdio: ['ignore', logFd, logFd], env: { ...process.env, ...env } });
    closeSync(logFd);
    const service = track(`WebKitWebDriver :${port}`, child);
    let failed = false;
    child.once('error', (error) => {
      failed = true;
      lastError = error.message;
    });
    const deadline = Date.now() + timeoutMs;
    while (Date.now() < deadline && !failed && !exited(child)) {
      try {
        const response = await fetch(`http://127.0.0.1:${port}/status`, { signal: AbortSignal.timeout(2000) });
        if (response.ok) return { port, pid: child.pid, log, stop: service.stop };
      } catch {
        // not listening yet
      }
      await new Promise((r) => setTimeout(r, 150));
    }
    await service.stop();
    lastError ||= tail(log, 5) || `no answer on port ${port}`;
  }
  throw new Error(`WebKitWebDriver (${driver}) did not start: ${lastError}`);
}
