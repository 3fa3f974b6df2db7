// The browser benchmark (not part of `npm run test:e2e`): graph construction in the worker, in
// Chromium, over CMU subject 16's clips from ../shared/clips/cmu. `npm run bench:web` (build
// first). Prints a Markdown table and writes bench-results/web.json (git-ignored).
import { defineConfig } from '@playwright/test';
import base from './playwright.config';

export default defineConfig({
  ...base,
  testDir: './e2e/bench',
  testMatch: '**/*.bench.ts',
  timeout: 300_000,
  reporter: [['list']],
});
