// Browser tests: the render suite under test/render/, served from source through esbuild.
import { esbuildPlugin } from '@web/dev-server-esbuild';
import { playwrightLauncher } from '@web/test-runner-playwright';
import { dirname } from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromiumLaunchOptions } from './scripts/browsers.mjs';
import { glslDevServer } from './scripts/glsl-plugin.mjs';
import { saveRenderPlugin } from './scripts/save-render-plugin.mjs';
import { sharedDataMiddleware } from './scripts/shared-data-middleware.mjs';
import { summaryReporter } from './scripts/summary-reporter.mjs';
import { defaultReporter } from '@web/test-runner';

const rootDir = dirname(fileURLToPath(import.meta.url));

export default {
  rootDir,
  files: process.env.BVV_RENDER_FILES ? process.env.BVV_RENDER_FILES.split(',') : ['test/render/**/*.test.ts'],
  nodeResolve: true,
  concurrency: 1,
  concurrentBrowsers: 1,
  browserStartTimeout: 120000,
  testsStartTimeout: 120000,
  testsFinishTimeout: 600000,
  testFramework: { config: { timeout: 120000 } },
  plugins: [
    glslDevServer(rootDir),
    saveRenderPlugin(),
    esbuildPlugin({ ts: true, target: 'es2022', tsconfig: `${rootDir}/tsconfig.json` }),
  ],
  middleware: [sharedDataMiddleware(rootDir)],
  browsers: [
    playwrightLauncher({
      product: 'chromium',
      launchOptions: chromiumLaunchOptions(),
      createPage: async ({ context }) => context.newPage({ viewport: { width: 800, height: 600 }, deviceScaleFactor: 1 }),
    }),
  ],
  reporters: [defaultReporter(), summaryReporter(process.env.BVV_SUMMARY_FILE)],
};
