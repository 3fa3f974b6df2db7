// The test fixture for every spec: fails a test on any console error or uncaught page error
// (from the page or its workers), and offers helpers that read the page's test hooks
// (`window.__walkreach`, see web/src/testing.ts).
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { test as base, expect, type Page } from '@playwright/test';

export { expect };

export const test = base.extend<{ consoleProblems: string[] }>({
  // Every spec but the tour's own opens the page as a returning visitor: the guided tour
  // (web/src/tour.ts), which a first visit starts, would cover the page (e2e/tour.spec.ts
  // opens a fresh context without this).
  page: async ({ page }, use) => {
    await page.addInitScript(() => {
      try {
        localStorage.setItem('walkreach.tour', 'seen');
      } catch {
        // (A page without storage shows the tour.)
      }
    });
    await use(page);
  },
  consoleProblems: [
    async ({ page }, use) => {
      const problems: string[] = [];
      page.on('console', (message) => {
        if (message.type() === 'error') problems.push(`console error: ${message.text()}`);
      });
      page.on('pageerror', (error) => problems.push(`page error: ${error.message}`));
      page.on('worker', (worker) => {
        worker.on('console', (message) => {
          if (message.type() === 'error') problems.push(`worker console error: ${message.text()}`);
        });
      });
      await use(problems);
      expect(problems, 'the page logged errors').toEqual([]);
    },
    { auto: true },
  ],
});

/** The CMU sample clips beside the repository (../shared), or null when they are not there. */
const here = path.dirname(fileURLToPath(import.meta.url));
export const cmuDir = path.resolve(here, '../../shared/clips/cmu');
export const hasCmu = fs.existsSync(path.join(cmuDir, '16.asf')) && fs.existsSync(path.join(cmuDir, '16_15.amc'));
export const NO_CMU = `the CMU sample clips are not at ${cmuDir}`;

/** Opens the page and waits for the core and the default library. */
export async function openPage(page: Page): Promise<void> {
  await page.goto('/');
  await expect.poll(() => page.evaluate(() => window.__walkreach?.ready ?? false)).toBe(true);
}

/** Opens the page and waits for the default library's graph to be built. */
export async function openWithGraph(page: Page): Promise<void> {
  await openPage(page);
  await expect
    .poll(async () => (await page.evaluate(() => window.__walkreach!.graph))?.builds ?? 0, { timeout: 30_000 })
    .toBeGreaterThan(0);
  await expect.poll(async () => (await page.evaluate(() => window.__walkreach!.graph))?.building).toBe(false);
}

export const clips = (page: Page) => page.evaluate(() => window.__walkreach!.clips);
/** The planner's state (`window.__walkreach.walk`). */
export const walkState = (page: Page) => page.evaluate(() => window.__walkreach!.walk);

/** Sets the planner's switch `testid` to `on` (it must be the other way now) and waits until
 *  the walk it re-plans is shown; that walk's plan. */
export async function switchAndReplan(page: Page, testid: string, on: boolean) {
  const box = page.getByTestId(testid);
  if (on) await expect(box).not.toBeChecked();
  else await expect(box).toBeChecked();
  const plans = (await walkState(page))!.plans;
  await box.setChecked(on);
  await expect.poll(async () => (await walkState(page))!.plans, { timeout: 30_000 }).toBeGreaterThan(plans);
  await expect.poll(async () => (await walkState(page))!.planning).toBe(false);
  return (await walkState(page))!.result!;
}

/** 3 m ahead, then 3 m to the right: a walk that blends clips at the corner. */
export const CORNER: [number, number][] = [
  [0, 0],
  [0, 3],
  [-3, 3],
];
export const errors = (page: Page) => page.evaluate(() => window.__walkreach!.errors);

/** Simulates dropping text files on the page: a real DataTransfer carrying File objects. */
export async function dropFiles(page: Page, files: { name: string; text: string }[]): Promise<void> {
  const transfer = await page.evaluateHandle((list) => {
    const dt = new DataTransfer();
    for (const f of list) dt.items.add(new File([f.text], f.name, { type: 'text/plain' }));
    return dt;
  }, files);
  await page.dispatchEvent('#viewport', 'dragenter', { dataTransfer: transfer });
  await page.dispatchEvent('#viewport', 'drop', { dataTransfer: transfer });
}

/** Clicks the button `testid` and reads the file it downloads: the name the page suggests and
 *  its text. */
export async function downloaded(page: Page, testid: string): Promise<{ name: string; text: string }> {
  const [download] = await Promise.all([page.waitForEvent('download'), page.getByTestId(testid).click()]);
  const chunks: Buffer[] = [];
  for await (const chunk of await download.createReadStream()) chunks.push(chunk as Buffer);
  return { name: download.suggestedFilename(), text: Buffer.concat(chunks).toString('utf8') };
}
