// The 3D view draws on change (web/src/viewer.ts): while a clip plays it draws every frame; at
// rest, with nothing moving and no input, it draws at most a few frames a second (a software
// renderer spent a core drawing the same frame again); a step of the player is drawn at once.
import type { Page } from '@playwright/test';
import { expect, openPage, test } from './fixtures';

const drawn = (page: Page) => page.evaluate(() => window.__walkreach!.camera.drawnFrames);
const playing = (page: Page) => page.evaluate(() => window.__walkreach!.current.playing);

/** Frames drawn over `ms` of page time. */
async function drawnOver(page: Page, ms: number): Promise<number> {
  const before = await drawn(page);
  await page.waitForTimeout(ms);
  return (await drawn(page)) - before;
}

test('the view draws while the clip plays, next to nothing at rest, and a step at once', async ({ page }) => {
  await openPage(page);
  await expect.poll(() => playing(page)).toBe(true);
  const whilePlaying = await drawnOver(page, 3000);
  await page.keyboard.press('Space');
  await expect.poll(() => playing(page)).toBe(false);
  // Input keeps the view live for 1.5 s, and the camera eases onto the character a moment
  // longer; then at rest, a frame every 250 ms at least.
  await page.waitForTimeout(3000);
  const atRest = await drawnOver(page, 3000);
  console.log(`frames drawn in 3 s: ${whilePlaying} playing, ${atRest} at rest`);
  expect(atRest).toBeLessThanOrEqual(3000 / 250 + 2);
  expect(whilePlaying).toBeGreaterThan(atRest * 1.5);
  // A step of the player (a new pose) is drawn in the next frame.
  const before = await drawn(page);
  const frame = await page.evaluate(() => window.__walkreach!.current.frame);
  await page.keyboard.press('ArrowRight');
  await expect.poll(() => page.evaluate(() => window.__walkreach!.current.frame)).toBe(frame + 1);
  await expect.poll(() => drawn(page), { timeout: 2000 }).toBeGreaterThan(before);
});
