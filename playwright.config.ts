// Browser tests of the built page (dist/, served by `vite preview`). Build first: `npm run build`
// (scripts/test.sh does). Runs Debian's Chromium: Playwright's own browsers cannot be downloaded.
import { defineConfig } from '@playwright/test';

const baseURL = process.env['WALKREACH_URL'] ?? 'http://127.0.0.1:4173';

export default defineConfig({
  testDir: './e2e',
  // One worker: WebGL runs in software (SwiftShader) and the machine has two cores.
  workers: 1,
  fullyParallel: false,
  forbidOnly: !!process.env['CI'],
  retries: 0,
  timeout: 45_000,
  expect: { timeout: 15_000 },
  reporter: [['list'], ['./e2e/plain-reporter.ts']],
  use: {
    baseURL,
    viewport: { width: 800, height: 500 },
    browserName: 'chromium',
    launchOptions: {
      executablePath: process.env['WALKREACH_CHROMIUM'] ?? '/usr/bin/chromium',
      args: ['--disable-gpu', '--disable-quic', '--use-angle=swiftshader', '--enable-unsafe-swiftshader'],
    },
    trace: 'retain-on-failure',
  },
  webServer: {
    command: 'npx vite preview',
    url: baseURL,
    reuseExistingServer: !process.env['CI'],
    timeout: 30_000,
  },
});
