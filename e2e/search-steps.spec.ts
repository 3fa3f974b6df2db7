// The search's step-through (issue 13 §3): the planner's own branch and bound on a drawn path,
// recorded by the core and replayed horizon by horizon. Opened from its control, stepped forward
// and back with the buttons, played to a horizon's end; its numbers match the core's: each
// horizon's steps replayed give the counts the core reports for it, the horizons' counts add up
// to the plan's, the incumbent at a horizon's end is the horizon's walk, and the horizons'
// committed edges are the walk planned. Exact and default mode both, the difference shown.
import type { Page } from '@playwright/test';
import { expect, openPage, test, walkState } from './fixtures';

// Four horizons of up to 200,000 recorded walks each, stepped and played in a software renderer.
test.describe.configure({ timeout: 180_000 });

const search = (page: Page) => page.evaluate(() => window.__walkreach!.search.state);

async function openWithWalk(page: Page, points: [number, number][]): Promise<void> {
  await openPage(page);
  await expect
    .poll(async () => page.evaluate(() => window.__walkreach!.graph?.builds ?? 0), { timeout: 30_000 })
    .toBeGreaterThan(0);
  await page.evaluate(() => window.__walkreach!.openWalk());
  await page.getByText('Search settings').click();
  await page.getByTestId('walk-workers').fill('1');
  await page.evaluate((p) => window.__walkreach!.drawPath(p), points);
  await expect.poll(async () => (await walkState(page))?.result?.edges.length ?? 0, { timeout: 30_000 }).toBeGreaterThan(0);
  await expect.poll(async () => (await walkState(page))!.planning).toBe(false);
}

/** A bend to the left: the first horizon's record stops at the default cap (200,000 walks), the
 *  other three are whole, so the test meets both kinds. */
const CORNER: [number, number][] = [
  [0, 0],
  [1, 3],
  [3, 4],
];

test('the step-through opens from its control, steps forward and back, and its counts are the core\'s', async ({ page }) => {
  await openWithWalk(page, CORNER);
  const walk = (await walkState(page))!.result!;
  await page.getByText('Step through the search').click();
  await page.getByTestId('steps-record').click();
  await expect.poll(async () => (await search(page)).summary !== null, { timeout: 60_000 }).toBe(true);
  await expect(page.getByTestId('steps-body')).toBeVisible();
  let s = await search(page);
  const summary = s.summary!;
  expect(s.error).toBeNull();
  expect(summary.exact).toBe(false);
  // The record is the plan shown (one worker, so no work done in vain beside another's): the
  // same counts, one walk committed per horizon searched.
  expect(summary.expanded).toBe(walk.stats.expanded);
  expect(summary.cut).toBe(walk.stats.cut);
  expect(summary.horizons.filter((h) => h.walk.length > 0).length).toBe(walk.stats.committed_steps);
  // The horizons' counts add up to the search's totals.
  expect(summary.horizons.reduce((a, h) => a + h.expanded, 0)).toBe(summary.expanded);
  expect(summary.horizons.reduce((a, h) => a + h.cut, 0)).toBe(summary.cut);
  // The horizons' committed edges are the walk.
  const committed: number[] = [];
  for (const h of summary.horizons) committed.splice(h.edges_before, Infinity, ...h.committed);
  expect(committed).toEqual(summary.edges);

  // Horizon 1 at its first step; step on with the button, and back.
  expect(s.horizon).toBe(0);
  expect(s.steps).toBeGreaterThan(3);
  const start = s;
  await page.getByTestId('steps-forward').click();
  await page.getByTestId('steps-forward').click();
  s = await search(page);
  expect(s.step).toBe(start.step + 2);
  expect(s.expanded).toBeGreaterThan(start.expanded);
  expect(s.drawn).toBeGreaterThan(start.drawn);
  const two = s;
  await page.getByTestId('steps-back').click();
  await page.getByTestId('steps-forward').click();
  expect(await search(page)).toEqual(two);
  await page.getByTestId('steps-back').click();
  await page.getByTestId('steps-back').click();
  expect(await search(page)).toEqual(start);

  // Played to the horizon's end: the core's counts for it (a horizon recorded whole), its walk
  // the incumbent, cut walks drawn differently. Every horizon in turn, with the arrow.
  let whole = 0;
  for (let i = 0; i < summary.horizons.length; i++) {
    if (i > 0) {
      await page.getByTestId('steps-next-horizon').click();
      await expect.poll(async () => (await search(page)).horizon).toBe(i);
    }
    await page.getByTestId('steps-horizon-end').click();
    s = await search(page);
    const h = summary.horizons[i]!;
    expect(s.step).toBe(s.steps);
    expect(s.drawn).toBe(h.walks);
    expect(h.walks).toBeLessThanOrEqual(summary.cap);
    if (h.complete) {
      whole += 1;
      expect([s.expanded, s.cut, s.incumbentF, s.incumbentWalk]).toEqual([h.expanded, h.cut, h.f, h.walk]);
      await expect(page.getByTestId('steps-caption')).toContainText('Horizon over');
    } else {
      // Cut short at the cap: what was recorded, no more (the counts beside it are whole).
      expect(s.expanded).toBeLessThan(h.expanded);
      await expect(page.getByTestId('steps-compare')).toContainText('stops at the cap');
      await expect(page.getByTestId('steps-caption')).toContainText('The record of this horizon stops here');
    }
    if (h.cut > 0) expect(s.drawnCut).toBeGreaterThan(0);
  }
  expect(whole).toBeGreaterThan(0);

  // Play: the step advances by itself, a step a frame (not to the horizon's end at once: a
  // horizon of tens of thousands of steps takes minutes at that rate), and a click stops it
  // where it is.
  await page.evaluate(() => window.__walkreach!.search.showHorizon(0));
  expect(summary.horizons[0]!.expanded).toBeGreaterThan(5_000);
  await page.getByTestId('steps-play').click();
  await expect.poll(async () => (await search(page)).step, { timeout: 10_000 }).toBeGreaterThan(3);
  s = await search(page);
  expect(s.playing).toBe('slow');
  expect(s.step).toBeLessThan(s.steps / 4);
  await page.getByTestId('steps-play').click();
  s = await search(page);
  expect(s.playing).toBeNull();
  const stopped = s.step;
  expect(stopped).toBeLessThan(s.steps / 4);
  expect((await search(page)).step).toBe(stopped);
  // Fast: to the horizon's end in a few seconds, passing through the steps between.
  await page.getByTestId('steps-fast').click();
  let midway = stopped;
  await expect.poll(async () => (midway = (await search(page)).step), { timeout: 10_000 }).toBeGreaterThan(stopped);
  await expect.poll(async () => { const v = await search(page); return v.step === v.steps; }, { timeout: 60_000 }).toBe(true);
  expect(midway).toBeLessThan((await search(page)).steps);
  await page.screenshot({ path: test.info().outputPath('search-steps.png') });
});

test('exact branch and bound is recorded too, and the difference is shown', async ({ page }) => {
  await openWithWalk(page, CORNER);
  await page.getByText('Step through the search').click();
  await page.getByTestId('steps-record').click();
  await expect.poll(async () => (await search(page)).summary?.exact, { timeout: 60_000 }).toBe(false);
  const fast = (await search(page)).summary!;
  await page.getByTestId('steps-record-exact').click();
  await expect.poll(async () => (await search(page)).summary?.exact, { timeout: 90_000 }).toBe(true);
  const exact = (await search(page)).summary!;
  // Exact search proves each horizon's walk best: it expands more.
  expect(exact.expanded).toBeGreaterThan(fast.expanded);
  expect(exact.horizons.reduce((a, h) => a + h.expanded, 0)).toBe(exact.expanded);
  await expect(page.getByTestId('steps-compare')).toContainText('exact:');
  await expect(page.getByTestId('steps-compare')).toContainText('default:');
  // A cap on what is recorded: each horizon keeps at most that many walks, its counts whole.
  await page.getByTestId('steps-cap').fill('300');
  await page.getByTestId('steps-record').click();
  await expect.poll(async () => (await search(page)).summary?.cap, { timeout: 60_000 }).toBe(300);
  const capped = (await search(page)).summary!;
  expect(capped.exact).toBe(false);
  expect(capped.expanded).toBe(fast.expanded);
  expect(capped.horizons.every((h) => h.walks <= 300)).toBe(true);
  expect(capped.horizons.some((h) => !h.complete)).toBe(true);
  await page.getByTestId('steps-cap').fill('200000');
  await page.getByTestId('steps-record-exact').click();
  await expect.poll(async () => (await search(page)).summary?.exact, { timeout: 90_000 }).toBe(true);
  // Its first horizon replays to its counts and walk as well.
  await page.getByTestId('steps-horizon-end').click();
  const s = await search(page);
  const h0 = exact.horizons[0]!;
  if (h0.complete) {
    expect([s.expanded, s.cut, s.incumbentWalk]).toEqual([h0.expanded, h0.cut, h0.walk]);
  }
});

test('without a path the step-through says so in words', async ({ page }) => {
  await openPage(page);
  await expect
    .poll(async () => page.evaluate(() => window.__walkreach!.graph?.builds ?? 0), { timeout: 30_000 })
    .toBeGreaterThan(0);
  await page.evaluate(() => window.__walkreach!.openWalk());
  await page.getByText('Step through the search').click();
  await page.getByTestId('steps-record').click();
  await expect(page.getByTestId('steps-message')).toContainText('draw a path on the floor first');
  expect((await search(page)).summary).toBeNull();
});

test('a walk-and-reach is stepped through with the placements where FABRIK was tried', async ({ page }) => {
  await openPage(page);
  await expect
    .poll(async () => page.evaluate(() => window.__walkreach!.graph?.builds ?? 0), { timeout: 30_000 })
    .toBeGreaterThan(0);
  await page.evaluate(() => window.__walkreach!.reachFor([0.4, 1.0, 3.0]));
  const reach = await page.evaluate(() => window.__walkreach!.reach!);
  expect(reach.result?.result, reach.result?.message).toBe('Reached');
  await page.getByText('Step through the search').click();
  await page.getByTestId('steps-record').click();
  await expect.poll(async () => (await search(page)).summary !== null, { timeout: 60_000 }).toBe(true);
  const summary = (await search(page)).summary!;
  // The placements appear as the walks that meet them are made; the last horizon's walk ends
  // at one where FABRIK converged, and the counts are the core's.
  await page.getByTestId('steps-end').click();
  await expect.poll(async () => (await search(page)).horizon).toBe(summary.horizons.length - 1);
  const s = await search(page);
  const last = summary.horizons.at(-1)!;
  expect(last.complete).toBe(true);
  expect([s.expanded, s.cut, s.incumbentWalk]).toEqual([last.expanded, last.cut, last.walk]);
  expect(s.placementsConverged).toBeGreaterThan(0);
  expect(s.placementsTried).toBeGreaterThanOrEqual(s.placementsConverged);
  await expect(page.getByTestId('steps-caption')).toContainText('FABRIK has been tried at');
  await expect(page.getByTestId('steps-counts')).toContainText('FABRIK tried');
  // Back at the horizon's start, only the placements on the walk it starts from (the last
  // horizon's, played on) have been met.
  await page.getByTestId('steps-scrub').fill('0');
  const start = await search(page);
  expect(start.step).toBe(0);
  expect(start.placementsTried).toBeLessThanOrEqual(s.placementsTried);
  expect(start.drawn).toBeLessThan(s.drawn);
  await page.screenshot({ path: test.info().outputPath('search-steps-reach.png') });
});
