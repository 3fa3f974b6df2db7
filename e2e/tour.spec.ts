// The guided tour (issue 13 §5): a first visit starts it; each step opens the view it talks
// about and names its source; Back and Next move through the stages in order; Skip closes it
// and a reload does not bring it back; the "?" button reopens it at the first step.
import { expect, test } from './fixtures';

test.use({ viewport: { width: 1280, height: 760 } });
test.describe.configure({ timeout: 120_000 });

const STEPS = [
  'Clips',
  'The distance between two windows',
  'Local minima become transitions',
  'The motion graph, pruned',
  'A path on the floor',
  'The search',
  'Where the hand can reach',
  'FABRIK',
];

test('a first visit gets the tour: every stage in order, each opening its view, skippable, and back from "?"', async ({ browser }, info) => {
  // A fresh context: nothing says the tour was seen (the fixtures' pages are returning visitors).
  const baseURL = info.project.use.baseURL;
  const context = await browser.newContext({ viewport: { width: 1280, height: 760 }, ...(baseURL ? { baseURL } : {}) });
  const page = await context.newPage();
  const errors: string[] = [];
  page.on('pageerror', (e) => errors.push(e.message));
  page.on('console', (m) => {
    if (m.type() === 'error') errors.push(m.text());
  });
  await page.goto('/');
  await expect.poll(() => page.evaluate(() => window.__walkreach?.ready ?? false), { timeout: 30_000 }).toBe(true);
  await expect.poll(() => page.evaluate(() => window.__walkreach!.graph?.builds ?? 0), { timeout: 30_000 }).toBeGreaterThan(0);
  const tour = () => page.evaluate(() => window.__walkreach!.tour.state);
  await expect(page.getByTestId('tour')).toBeVisible();
  expect((await tour()).step).toBe(0);
  expect((await tour()).steps).toBe(STEPS.length);
  await page.getByTestId('tour-back').isDisabled();
  // Each step in turn: its title, a source named, its view open.
  for (const [n, title] of STEPS.entries()) {
    if (n > 0) await page.getByTestId('tour-next').click();
    await expect(page.getByTestId('tour-title')).toHaveText(title);
    await expect(page.getByTestId('tour-source')).not.toBeEmpty();
    expect((await tour()).step).toBe(n);
    switch (title) {
      case 'The distance between two windows':
        await expect(page.getByTestId('inspector')).toBeVisible();
        await expect.poll(() => page.evaluate(() => window.__walkreach!.cell.state.cell !== null)).toBe(true);
        await expect(page.getByTestId('cell-view')).toBeVisible();
        await page.screenshot({ path: info.outputPath('tour-distance.png') });
        break;
      case 'Local minima become transitions':
        await expect.poll(() => page.evaluate(() => window.__walkreach!.playingTransition?.index ?? null)).toBe(0);
        break;
      case 'The motion graph, pruned':
        expect(await page.evaluate(() => window.__walkreach!.graph!.pruneStep)).toBe(1);
        break;
      case 'A path on the floor':
        await expect(page.getByTestId('walk-panel')).toBeVisible();
        await expect(page.getByTestId('inspector')).toBeHidden();
        break;
      case 'The search':
        expect(await page.getByTestId('search-steps').evaluate((d) => (d as HTMLDetailsElement).open)).toBe(true);
        break;
      case 'Where the hand can reach':
      case 'FABRIK':
        await expect(page.getByTestId('reach-section')).toBeVisible();
        break;
    }
  }
  await expect(page.getByTestId('tour-next')).toHaveText('Finish');
  // Back one, then skip: closed, and a reload keeps it closed.
  await page.getByTestId('tour-back').click();
  expect((await tour()).step).toBe(STEPS.length - 2);
  await page.getByTestId('tour-skip').click();
  await expect(page.getByTestId('tour')).toBeHidden();
  await page.reload();
  await expect.poll(() => page.evaluate(() => window.__walkreach?.ready ?? false), { timeout: 30_000 }).toBe(true);
  await expect(page.getByTestId('tour')).toBeHidden();
  // "?" opens it again, at the start.
  await page.getByTestId('tour-open').click();
  await expect(page.getByTestId('tour')).toBeVisible();
  expect((await tour()).step).toBe(0);
  await page.keyboard.press('Escape');
  await expect(page.getByTestId('tour')).toBeHidden();
  expect(errors).toEqual([]);
  await context.close();
});
