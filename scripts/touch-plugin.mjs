// A @web/test-runner command that sends real touch input to the page (Chromium, through the
// DevTools protocol), so phone tests exercise the browser's own gesture and scrolling handling.
export function touchPlugin() {
  return {
    name: 'bvv-touch',
    async executeCommand({ command, payload, session }) {
      if (command !== 'bvv-touch') return undefined;
      const launcher = session.browser;
      if (typeof launcher.getPage !== 'function') throw new Error('bvv-touch needs the Playwright launcher');
      const page = launcher.getPage(session.id);
      const cdp = await page.context().newCDPSession(page);
      try {
        for (const event of payload.events) {
          await cdp.send('Input.dispatchTouchEvent', {
            type: event.type,
            touchPoints: event.points.map((p, id) => ({ x: p.x, y: p.y, id, radiusX: 4, radiusY: 4, force: 1 })),
          });
          if (event.pauseMs) await new Promise((r) => setTimeout(r, event.pauseMs));
        }
      } finally {
        await cdp.detach();
      }
      return true;
    },
  };
}
