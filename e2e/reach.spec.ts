// Walk, then reach, as a student uses it: a target on its pedestal, "Walk and reach", the hand
// ends on the target (read from the pose buffer the page plays, via window.__walkreach.reach);
// a target out of reach gets words and the page keeps going. web/src/reach/reach-tool.ts.
import type { Page } from '@playwright/test';
import { expect, openWithGraph, test } from './fixtures';

test.describe.configure({ timeout: 90_000 });

const reach = (page: Page) => page.evaluate(() => window.__walkreach!.reach);

test('walk and reach: the hand ends within 1 cm of the target', async ({ page }) => {
  await openWithGraph(page);
  await page.evaluate(() => window.__walkreach!.reachFor([0.4, 1.0, 3.0]));
  const r = (await reach(page))!;
  expect(r.result?.result, r.result?.message).toBe('Reached');
  expect(r.result!.status).toBe('Converged');
  expect(r.result!.candidates.length).toBeGreaterThan(0);
  expect(r.handErrorMm).not.toBeNull();
  expect(r.handErrorMm!).toBeLessThan(10);
  // The panel says what happened; the walk plays to its end, where the hand holds the target.
  await expect(page.getByTestId('reach-message')).toContainText('reached with the');
  const w = (await page.evaluate(() => window.__walkreach!.walk))!;
  expect(w.frames).toBe(w.result!.frames);
  await expect.poll(async () => (await page.evaluate(() => window.__walkreach!.walk))!.playing, { timeout: 30_000 }).toBe(false);
  await page.screenshot({ path: 'test-results/reach.png' });
});

test('a target out of reach gets words; the next one is reached', async ({ page }) => {
  await openWithGraph(page);
  await page.evaluate(() => window.__walkreach!.reachFor([0, 4, 3]));
  let r = (await reach(page))!;
  expect(r.result!.result).toBe('OutOfReach');
  await expect(page.getByTestId('reach-message')).toContainText('out of reach');
  await page.evaluate(() => window.__walkreach!.reachFor([-0.3, 1.1, 2.5], 'right'));
  r = (await reach(page))!;
  expect(r.result!.result).toBe('Reached');
  expect(r.result!.hand).toBe('Right');
  expect(r.handErrorMm!).toBeLessThan(10);
});

test('FABRIK step by step: forward passes put the hand on the target, backward passes the root back', async ({ page }) => {
  await openWithGraph(page);
  await page.evaluate(() => window.__walkreach!.reachFor([0.5, 1.2, 3.0]));
  const r = (await reach(page))!;
  expect(r.result!.result).toBe('Reached');
  const trace = r.result!.trace;
  expect(trace.length).toBeGreaterThanOrEqual(2);
  expect(trace[0]!.label).toBe('start');
  await expect(page.getByTestId('reach-teach')).toBeVisible();
  await expect(page.getByTestId('reach-step')).toContainText(`${trace.length} steps`);
  // Step through the first passes with the buttons; the page shows each step's label.
  const root = trace[0]!.points[0]!;
  const target = r.target;
  const clicks = Math.min(trace.length, 4);
  for (let k = 0; k < clicks; k++) {
    await page.getByTestId('reach-next').click();
    await expect(page.getByTestId('reach-step')).toContainText(`${k + 1}/${trace.length}: ${trace[k]!.label}`);
    expect((await reach(page))!.step).toBe(k);
  }
  await page.getByTestId('reach-prev').click();
  await expect(page.getByTestId('reach-step')).toContainText(`${clicks - 1}/${trace.length}`);
  // Every step keeps FABRIK's invariants.
  for (const s of trace) {
    const hand = s.points.at(-1)!;
    if (s.kind === 'Forward') expect(Math.hypot(hand[0] - target[0], hand[1] - target[1], hand[2] - target[2])).toBeLessThan(1e-6);
    if (s.kind === 'Backward') expect(Math.hypot(s.points[0]![0] - root[0], s.points[0]![1] - root[1], s.points[0]![2] - root[2])).toBeLessThan(1e-9);
  }
  // The last step is the solution the character holds.
  expect(trace.at(-1)!.error_mm).toBeLessThan(1);
  await page.screenshot({ path: 'test-results/reach-teach.png' });
});

test('candidate placements refused for leaning are drawn apart from those that count', async ({ page }) => {
  await openWithGraph(page);
  // A low target near the start: some placements converge only by bending the thorax past the
  // core's limit, and are refused.
  await page.evaluate(() => window.__walkreach!.reachFor([0.3, 0.7, 2.5]));
  const r = (await reach(page))!;
  expect(r.result!.result, r.result!.message).toBe('Reached');
  const c = r.result!.candidates;
  const refused = c.filter((x) => x.status === 'Converged' && !x.accepted).length;
  expect(refused).toBeGreaterThan(0);
  expect(r.dots).toEqual({
    accepted: c.filter((x) => x.accepted).length,
    refused,
    failed: c.filter((x) => x.status !== 'Converged').length,
  });
  await expect(page.getByTestId('reach-stats')).toContainText(`${refused} of them refused for leaning`);
});
