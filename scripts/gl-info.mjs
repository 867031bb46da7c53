// The bvv-gl-info server command: scripts/gl-probe.browser.js sends each engine's WebGL2 renderer
// strings (WEBGL_debug_renderer_info), and scripts/summary-reporter.mjs writes them into the
// summary JSON beside that engine's counts.

/** The probe page, relative to the config's rootDir (it runs as a test file without tests). */
export const GL_PROBE_FILE = 'scripts/gl-probe.browser.js';

/** Renderer info by browser name (session.browser.name), filled as the probes report. */
export const glInfoByBrowser = new Map();

/** Adds fields to a browser's renderer info (the probe's, or what the launcher found out itself). */
export function noteGlInfo(browserName, fields) {
  glInfoByBrowser.set(browserName, { ...glInfoByBrowser.get(browserName), ...fields });
}

export function glInfoPlugin() {
  return {
    name: 'bvv-gl-info',
    executeCommand({ command, payload, session }) {
      if (command !== 'bvv-gl-info') return undefined;
      noteGlInfo(session.browser.name, payload);
      return true;
    },
  };
}
