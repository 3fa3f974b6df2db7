// One cell of the distance matrix, explained (issue 13 §1): from a transition playing ("What is
// its distance made of?") and from a click on the pair's heat map, the 3D view shows the two
// windows' point clouds, the alignment slider moves B's from as captured onto A's, the window
// slider shows one frame; the numbers are the core's: the alignment is the distance stage's for
// that transition, and what the page sums for the points drawn, fully aligned, is D.
import type { Page } from '@playwright/test';
import { expect, openWithGraph, test } from './fixtures';

test.use({ viewport: { width: 1100, height: 650 } });

const cell = (page: Page) => page.evaluate(() => window.__walkreach!.cell.state);

test("a transition's distance opens as its two windows, aligned step by step, with the formula's terms", async ({ page }) => {
  await openWithGraph(page);
  await page.evaluate(() => window.__walkreach!.openInspector());
  await page.evaluate(() => window.__walkreach!.clickTransition(0));
  await expect.poll(async () => (await page.evaluate(() => window.__walkreach!.playingTransition))?.index).toBe(0);
  const playing = (await page.evaluate(() => window.__walkreach!.playingTransition))!;
  await page.getByTestId('explain-playing').click();
  await expect.poll(async () => (await cell(page)).cell !== null).toBe(true);
  let s = await cell(page);
  const c = s.cell!;
  expect(s.open).toBe(true);
  expect(s.error).toBeNull();
  // The transition's window pair, and the distance stage's alignment for it (the cell's sums
  // are added in another order: equal to rounding).
  expect([c.a, c.i, c.b, c.j]).toEqual([playing.ends.from, playing.ends.i, playing.ends.to, playing.ends.j]);
  expect(Math.abs(c.theta - playing.alignment.theta)).toBeLessThan(1e-9);
  expect(Math.abs(c.x0 - playing.alignment.x0)).toBeLessThan(1e-9);
  expect(Math.abs(c.z0 - playing.alignment.z0)).toBeLessThan(1e-9);
  // The closed form from its terms, and its RMS.
  const t = c.terms;
  expect(t.y + t.sa + t.sb - 2 * Math.hypot(t.big_a, t.big_b)).toBeCloseTo(t.d, 9);
  expect(Math.sqrt(t.d / t.w) * 100).toBeCloseTo(c.rms_cm, 9);
  expect(c.a_points.length).toBe(c.k * c.joints * 3);
  await expect(page.getByTestId('cell-formula')).toContainText(`RMS = √(D / W) = ${c.rms_cm.toFixed(2)} cm`);
  // As captured, the points are farther apart than D; aligned, what the lines sum is D.
  expect(s.alignment).toBe(0);
  expect(s.residual!).toBeGreaterThan(t.d);
  await page.getByTestId('cell-align').fill('500');
  const half = (await cell(page)).residual!;
  await page.getByTestId('cell-align').fill('1000');
  s = await cell(page);
  expect(s.alignment).toBe(1);
  expect(Math.abs(s.residual! - t.d)).toBeLessThan(1e-5 * Math.max(1, t.d) + 1e-6 * t.w);
  expect(half).toBeGreaterThanOrEqual(s.residual! - 1e-9);
  await expect(page.getByTestId('cell-formula')).toContainText('the alignment is the minimum');
  // One frame of the window, then all again; the animation ends aligned.
  await page.getByTestId('cell-frame').fill('0');
  s = await cell(page);
  expect(s.frame).toBe(0);
  expect(s.residual!).toBeLessThan(t.d + 1e-9);
  await page.getByTestId('cell-frame').fill('-1');
  expect((await cell(page)).frame).toBeNull();
  await page.getByTestId('cell-align').fill('0');
  await page.getByTestId('cell-animate').click();
  await expect.poll(async () => (await cell(page)).alignment, { timeout: 10_000 }).toBe(1);
  await page.screenshot({ path: test.info().outputPath('distance-cell.png') });
  await page.getByTestId('cell-close').click();
  expect((await cell(page)).open).toBe(false);
});

test('a click on the pair heat map away from the transitions explains that cell', async ({ page }) => {
  await openWithGraph(page);
  await page.evaluate(() => window.__walkreach!.openInspector());
  const k = (await page.evaluate(() => window.__walkreach!.graph!.stats))!;
  expect(k).not.toBeNull();
  // Frame 0 of A against B's last frame: no transition there in the default library.
  const point = await page.evaluate(() => window.__walkreach!.graph!.pairCellPoint(0, 10_000));
  expect(point).not.toBeNull();
  await page.getByTestId('pair-heatmap').scrollIntoViewIfNeeded();
  const p = (await page.evaluate(() => window.__walkreach!.graph!.pairCellPoint(0, 10_000)))!;
  await page.mouse.click(p.x, p.y);
  await expect.poll(async () => (await cell(page)).cell !== null).toBe(true);
  const c = (await cell(page)).cell!;
  expect(c.i).toBe(0);
  expect(c.j).toBeGreaterThanOrEqual(c.k - 1);
  await expect(page.getByTestId('cell-title')).toContainText(`D(0, ${c.j})`);
  expect(await page.evaluate(() => window.__walkreach!.playingTransition)).toBeNull();
});
