// Arrival as a user sees it: on the default library (it has a stop) a planned walk ends
// standing at the path's end, facing the way the path ends; with "Arrive standing" off it ends
// at a double support near the end. Assertions read `window.__walkreach.walk`
// (web/src/testing.ts).
import type { Page } from '@playwright/test';
import { CORNER, expect, openWithGraph, switchAndReplan, test, walkState } from './fixtures';

test.describe.configure({ timeout: 120_000 });

const walk = walkState;

const END = CORNER[CORNER.length - 1]!;

/** Waits until the walk shown has played to its last frame; the root there. */
async function rootAtEnd(page: Page): Promise<[number, number]> {
  await expect
    .poll(async () => {
      const w = (await walk(page))!;
      return !w.playing && w.frames > 0 && w.frame >= w.frames - 1;
    }, { timeout: 60_000 })
    .toBe(true);
  return (await walk(page))!.rootNow!;
}

test('the walk arrives standing at the path end; the switch ends it at a double support instead', async ({ page }) => {
  await openWithGraph(page);
  await page.evaluate((p) => window.__walkreach!.drawPath(p), CORNER);
  await expect.poll(async () => (await walk(page))?.result?.frames ?? 0, { timeout: 30_000 }).toBeGreaterThan(0);
  const arrived = (await walk(page))!.result!;
  expect(arrived.ending?.kind).toBe('standing');
  expect(arrived.notes).toEqual([]);
  expect(arrived.motion_frames).toBe(arrived.frames);
  const end = page.getByTestId('walk-end');
  await expect(end).toHaveText("standing at the path's end");
  const root = await rootAtEnd(page);
  expect(Math.hypot(root[0] - END[0], root[1] - END[1])).toBeLessThan(0.01);

  // Off: the same library walks to the path's end and stops at a double support there.
  const plain = await switchAndReplan(page, 'arrive', false);
  expect(plain.ending?.kind).toBe('double_support');
  await expect(end).toContainText('both feet on the floor');
  const shift = plain.ending!.kind === 'double_support' ? plain.ending!.shift : NaN;
  expect(plain.motion_frames).toBe(plain.frames + shift);
  // It reaches the end walking: shorter than the walk that slows to a stand.
  expect(plain.frames).toBeLessThan(arrived.frames);
  const plainRoot = await rootAtEnd(page);
  expect(Math.hypot(plainRoot[0] - END[0], plainRoot[1] - END[1])).toBeLessThan(0.6);
});
