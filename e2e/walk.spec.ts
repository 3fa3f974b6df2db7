// The locomotion planner as a student uses it: a path drawn on the floor with the mouse gives a
// walk that follows it and arrives at its end; a clicked polyline; dragging a corner re-plans;
// Clear; bad input in words (one click, an empty path, a path kilometres long, no graph); the
// walk as an AMC download; a graph with standing clips (the walk dawdles, the panel says why);
// a core panic while planning. Assertions read `window.__walkreach.walk` (web/src/testing.ts).
import type { Page } from '@playwright/test';
import { downloaded, expect, openPage, test, walkState } from './fixtures';

type P = [number, number];

// Software WebGL makes every mouse move wait for a frame, and walks play in real time.
test.describe.configure({ timeout: 90_000 });

/** The clips of the default library that stand still for part of their time. */
const STANDING = ['idle', 'start', 'stop'];

const walk = walkState;
const graphState = (page: Page) =>
  page.evaluate(() => {
    const g = window.__walkreach!.graph;
    return g ? { builds: g.builds, building: g.building, error: g.error } : null;
  });

/** Opens the page with the default library's graph (all ten clips, idle, start and stop too: the
 *  planner's pace floor keeps the walk walking); `walkingOnly`: rebuilt over the clips that
 *  always walk. */
async function openWithGraph(page: Page, walkingOnly = false): Promise<void> {
  await openPage(page);
  await expect.poll(async () => (await graphState(page))?.builds ?? 0, { timeout: 30_000 }).toBeGreaterThan(0);
  await expect.poll(async () => (await graphState(page))?.building).toBe(false);
  if (walkingOnly) {
    const names = (await page.evaluate(() => window.__walkreach!.clips)).map((c) => c.name).filter((n) => !STANDING.includes(n));
    await page.evaluate((clips) => window.__walkreach!.buildGraph({ clips }), names);
  }
}

/** Straight 3 m along +z from the origin, then a 90° turn to the right of radius 2 m (6.14 m). */
function cornerPath(step = 0.1): P[] {
  const pts: P[] = [];
  for (let z = 0; z < 3 - 1e-9; z += step) pts.push([0, z]);
  const r = 2;
  const n = Math.ceil((Math.PI / 2) * r / step);
  for (let k = 0; k <= n; k++) {
    const a = (k / n) * (Math.PI / 2);
    pts.push([-(r - r * Math.cos(a)), 3 + r * Math.sin(a)]);
  }
  return pts;
}

const near = (a: readonly number[], b: readonly number[]) => Math.hypot(a[0]! - b[0]!, a[1]! - b[1]!);

/** Screen points (client px) of floor points, checked to lie inside the 3D view. */
async function toScreen(page: Page, pts: P[]): Promise<{ x: number; y: number }[]> {
  const screen = await page.evaluate((p) => p.map(([x, z]) => window.__walkreach!.floorToScreen(x, z)), pts);
  const box = (await page.locator('#viewport canvas').boundingBox())!;
  for (const s of screen) {
    expect(s).not.toBeNull();
    expect(s!.x).toBeGreaterThan(box.x);
    expect(s!.x).toBeLessThan(box.x + box.width);
    expect(s!.y).toBeGreaterThan(box.y);
    expect(s!.y).toBeLessThan(box.y + box.height);
  }
  return screen as { x: number; y: number }[];
}

/** Press, drag through the points, release: a freehand stroke with the real mouse. */
async function drawWithMouse(page: Page, pts: P[]): Promise<void> {
  const screen = await toScreen(page, pts);
  await page.mouse.move(screen[0]!.x, screen[0]!.y);
  await page.mouse.down();
  for (const s of screen.slice(1)) await page.mouse.move(s.x, s.y);
  await page.mouse.up();
}

/** Waits until `plans` reaches n and nothing is planning. */
async function plansReach(page: Page, n: number): Promise<void> {
  await expect.poll(async () => (await walk(page))?.plans ?? 0, { timeout: 30_000 }).toBe(n);
  await expect.poll(async () => (await walk(page))!.planning).toBe(false);
}

test('a path drawn with the mouse gives a walk that follows it, and the character arrives', async ({ page }) => {
  await openWithGraph(page);
  await page.getByTestId('walk-toggle').click();
  await expect(page.getByTestId('walk-panel')).toBeVisible();
  await expect(page.getByTestId('walk-panel')).toContainText(
    'Draw a path on the floor: the planner searches the motion graph for the walk whose root follows it (branch and bound)',
  );
  await expect(page.getByTestId('walk-legend')).toContainText('target path');
  await expect(page.getByTestId('walk-legend')).toContainText('planned root');
  expect((await walk(page))!.mode).toBe('draw');

  // A point every 30 cm (each mouse move waits for a frame of the software-rendered page).
  const target = cornerPath(0.3);
  await drawWithMouse(page, target);
  await plansReach(page, 1);
  const w = (await walk(page))!;
  expect(w.error).toBeNull();
  const r = w.result!;
  // The path as sent: smoothed and resampled, from where the stroke began to where it ended.
  expect(near(w.path[0]!, target[0]!)).toBeLessThan(0.05);
  expect(near(w.path.at(-1)!, target.at(-1)!)).toBeLessThan(0.1);
  expect(r.path_length_m).toBeGreaterThan(5.8);
  expect(r.path_length_m).toBeLessThan(6.4);
  expect(r.max_deviation_cm).toBeLessThanOrEqual(50);
  expect(r.mean_deviation_cm).toBeLessThanOrEqual(15);
  expect(r.stats.expanded).toBeGreaterThan(0);
  expect(r.stats.committed_steps).toBeGreaterThan(0);
  // The motion shown: the plan's frames, or to the double support nearest the path's end.
  expect(r.motion_frames).toBe(w.frames);
  expect(w.stale).toBe(false);
  // The numbers are on screen.
  const stats = page.getByTestId('walk-stats');
  await expect(page.getByTestId('walk-deviation')).toContainText(`mean ${r.mean_deviation_cm.toFixed(1)} cm`);
  await expect(page.getByTestId('walk-deviation')).toContainText(`max ${r.max_deviation_cm.toFixed(1)} cm`);
  await expect(page.getByTestId('walk-search')).toContainText('expanded');
  await expect(page.getByTestId('walk-search')).toContainText('cut');
  await expect(page.getByTestId('walk-search')).toContainText(`${r.stats.committed_steps} commits`);
  await expect(page.getByTestId('walk-speed')).toContainText('faster than real time');
  await expect(stats).toContainText(`${r.frames} frames`);
  console.log(
    `walk: ${target.length} mouse points, ${r.path_length_m.toFixed(2)} m, plan ${r.stats.ms.toFixed(0)} ms in the core, ` +
      `${w.roundTripMs!.toFixed(0)} ms round trip; deviation mean ${r.mean_deviation_cm.toFixed(1)} cm, max ${r.max_deviation_cm.toFixed(1)} cm`,
  );

  // The character walks it once, from the path's start, and stops at its end.
  // (Where it stood when the plan came back: near the start, as far on as the frames shown allow.)
  expect(near(w.rootNow!, target[0]!)).toBeLessThan(0.2 + (w.frame / r.fps) * 2);
  // It arrives within the tolerance of the path (50 cm): standing at the end (the
  // library can stop), or, where no stand fits, with both feet down near where its arc length
  // reaches the path's.
  const arrival = 0.5;
  await expect
    .poll(async () => near((await walk(page))!.rootNow!, w.path.at(-1)!), { timeout: 30_000, intervals: [250] })
    .toBeLessThan(arrival);
  await expect.poll(async () => (await walk(page))!.playing).toBe(false);
  expect(await page.evaluate(() => window.__walkreach!.ready)).toBe(true);
});

test('a clicked polyline plans; dragging a corner re-plans; Clear removes path and walk', async ({ page }) => {
  await openWithGraph(page);
  await page.getByTestId('walk-toggle').click();
  await page.getByRole('button', { name: 'Points', exact: true }).click();
  expect((await walk(page))!.mode).toBe('points');
  const corners: P[] = [[0, 0], [0, 3], [-1.5, 5]];
  const [a, b, c] = await toScreen(page, corners);
  await page.mouse.click(a!.x, a!.y);
  await page.mouse.click(b!.x, b!.y);
  expect((await walk(page))!.drawing).toBe(true);
  await page.mouse.dblclick(c!.x, c!.y);
  await plansReach(page, 1);
  const first = (await walk(page))!;
  expect(first.error).toBeNull();
  expect(near(first.path[0]!, corners[0]!)).toBeLessThan(0.05);
  expect(near(first.path.at(-1)!, corners[2]!)).toBeLessThan(0.05);
  expect(first.result!.path_length_m).toBeCloseTo(3 + Math.hypot(1.5, 2), 1);

  // Drag the middle corner half a metre: the path bends there and the walk is planned again.
  const [from, to] = await toScreen(page, [corners[1]!, [0.5, 3.2]]);
  await page.mouse.move(from!.x, from!.y);
  await page.mouse.down();
  await page.mouse.move((from!.x + to!.x) / 2, (from!.y + to!.y) / 2);
  await page.mouse.move(to!.x, to!.y);
  await page.mouse.up();
  // (A walk may also be shown during the drag: at least one more plan, then settled.)
  await expect.poll(async () => (await walk(page))?.plans ?? 0, { timeout: 30_000 }).toBeGreaterThanOrEqual(2);
  await expect.poll(async () => { const w = (await walk(page))!; return !w.planning && !w.stale; }, { timeout: 30_000 }).toBe(true);
  const edited = (await walk(page))!;
  expect(edited.path.some((p) => near(p, [0.5, 3.2]) < 0.08)).toBe(true);
  expect(edited.path.some((p) => near(p, corners[1]!) < 0.05)).toBe(false);
  expect(near(edited.path[0]!, corners[0]!)).toBeLessThan(0.05);
  expect(edited.result!.path_length_m).not.toBeCloseTo(first.result!.path_length_m, 2);
  expect(edited.stale).toBe(false);

  // Clear: no path, no walk, nothing to download.
  await page.getByRole('button', { name: 'Clear' }).click();
  const cleared = (await walk(page))!;
  expect(cleared.path).toEqual([]);
  expect(cleared.result).toBeNull();
  await expect(page.getByTestId('walk-stats')).toBeHidden();
  await expect(page.getByTestId('walk-download')).toBeDisabled();
  await expect(page.getByTestId('walk-status')).toContainText('No path yet');
});

test('dragging the path re-plans while the drag goes on; the walk let go is the plan of the final path', async ({ page }) => {
  await openWithGraph(page);
  await page.getByTestId('walk-toggle').click();
  await page.getByRole('button', { name: 'Points', exact: true }).click();
  const corners: P[] = [[0, 0], [0, 3.5], [2, 5.5]];
  const [a, b, c] = await toScreen(page, corners);
  await page.mouse.click(a!.x, a!.y);
  await page.mouse.click(b!.x, b!.y);
  await page.mouse.dblclick(c!.x, c!.y);
  await plansReach(page, 1);
  // Drag the middle corner slowly, a step at a time, and hold the button down.
  const steps = await toScreen(page, Array.from({ length: 12 }, (_, k): P => [0.08 * (k + 1), 3.5 - 0.05 * (k + 1)]));
  await page.mouse.move(b!.x, b!.y);
  await page.mouse.down();
  for (const s of steps) {
    await page.mouse.move(s.x, s.y);
    await page.waitForTimeout(250);
  }
  // Walks came back and were shown while the button was still down: previews that do not
  // stop to stand (arriving is on, as by default).
  await expect(page.getByTestId('arrive')).toBeChecked();
  await expect.poll(async () => (await walk(page))!.livePlans, { timeout: 20_000 }).toBeGreaterThan(0);
  expect((await walk(page))!.drawing).toBe(true);
  expect((await walk(page))!.liveStands).toBe(0);
  expect((await walk(page))!.result!.ending!.kind).not.toBe('standing');
  await page.mouse.up();
  await expect.poll(async () => { const w = (await walk(page))!; return !w.planning && !w.stale; }, { timeout: 30_000 }).toBe(true);
  const dragged = (await walk(page))!;
  // The plan of the path let go arrives.
  expect(dragged.result!.ending!.kind).toBe('standing');
  expect(dragged.path.some((p) => near(p, [0.96, 2.9]) < 0.1)).toBe(true);
  // Planning the path on the floor afresh gives the walk shown, edge for edge.
  await page.evaluate(() => window.__walkreach!.planWalk());
  const fresh = (await walk(page))!;
  expect(fresh.stale).toBe(false);
  expect(fresh.result!.edges).toEqual(dragged.result!.edges);
  expect(fresh.result!.f).toBe(dragged.result!.f);
  expect(fresh.result!.guarantee).toContain('within 0.5 cm');
});

test('the search settings switch to exact branch and bound; both show f, expansions, cuts and the guarantee', async ({ page }) => {
  await openWithGraph(page);
  await page.evaluate(() => window.__walkreach!.drawPath([[0, 0], [0, 3], [2, 4.5]]));
  const tolerant = (await walk(page))!.result!;
  await expect(page.getByTestId('walk-guarantee')).toContainText('within 0.5 cm of mean deviation');
  await expect(page.getByTestId('walk-search')).toContainText('expanded');
  await expect(page.getByTestId('walk-search')).toContainText('cut');
  await page.locator('.walk-settings summary').click();
  await page.getByTestId('walk-exact').check();
  await expect(page.getByTestId('walk-tolerance')).toBeDisabled();
  await expect.poll(async () => (await walk(page))!.result!.stats.guarantee.tolerance_cm, { timeout: 30_000 }).toBe(0);
  await expect.poll(async () => (await walk(page))!.planning).toBe(false);
  const exact = (await walk(page))!.result!;
  await expect(page.getByTestId('walk-guarantee')).toContainText("Exact: each horizon's walk is the best walk of that horizon");
  // Exact finds each horizon's best walk: it is never worse there, and it looks at more walks.
  expect(exact.stats.expanded).toBeGreaterThan(tolerant.stats.expanded);
  expect(exact.stats.guarantee.tolerance_share).toBe(0);
});

test('the task cap is the core\'s by default; a small one stops horizons and the guarantee says by how much', async ({ page }) => {
  await openWithGraph(page);
  // (Walking to the path's end: a walk that arrives searches its approach again, and to the
  // end, when a tiny cap finds no stand, so it would expand more, not less.)
  await page.getByTestId('walk-toggle').click();
  await page.getByTestId('arrive').uncheck();
  await page.evaluate(() => window.__walkreach!.drawPath([[0, 0], [0, 4], [4, 4]]));
  const first = (await walk(page))!.result!;
  expect(first.ending?.kind).toBe('double_support');
  await page.locator('.walk-settings summary').click();
  // The page's setting is what the core planned with.
  expect(first.stats.guarantee.task_cap).toBe(Number(await page.getByTestId('walk-task-cap').inputValue()));
  await page.getByTestId('walk-task-cap').fill('40');
  await page.getByTestId('walk-task-cap').dispatchEvent('change');
  await expect.poll(async () => (await walk(page))!.result!.stats.guarantee.task_cap, { timeout: 30_000 }).toBe(40);
  await expect.poll(async () => (await walk(page))!.planning).toBe(false);
  const capped = (await walk(page))!.result!;
  expect(capped.stats.guarantee.capped).toBeGreaterThan(0);
  expect(capped.stats.guarantee.capped_cm).toBeGreaterThan(0);
  expect(capped.stats.expanded).toBeLessThan(first.stats.expanded);
  await expect(page.getByTestId('walk-guarantee')).toContainText('stopped at the cap of 40 expansions a task: within');
  // Exact branch and bound has no cap.
  await page.getByTestId('walk-exact').check();
  await expect(page.getByTestId('walk-task-cap')).toBeDisabled();
  await expect.poll(async () => (await walk(page))!.result!.stats.guarantee.tolerance_cm, { timeout: 30_000 }).toBe(0);
  expect((await walk(page))!.result!.stats.guarantee.capped).toBe(0);
});

test('one worker or several plan the same walk, bit for bit; the panel says how many searched', async ({ page }) => {
  await openWithGraph(page);
  await page.getByTestId('walk-toggle').click();
  await page.locator('.walk-settings summary').click();
  const plans: { workers: number; edges: unknown; f: number; threads: number; expanded: number; notes: string[]; ending: unknown }[] = [];
  for (const workers of [1, 2, 4]) {
    await page.getByTestId('walk-workers').fill(String(workers));
    await page.getByTestId('walk-workers').dispatchEvent('change');
    await page.evaluate(() => window.__walkreach!.drawPath([[0, 0], [0, 3], [2.5, 5], [2.5, 7]]));
    await expect.poll(async () => (await walk(page))!.result?.stats.threads, { timeout: 30_000 }).toBe(workers);
    await expect.poll(async () => (await walk(page))!.planning).toBe(false);
    const r = (await walk(page))!.result!;
    plans.push({ workers, edges: r.edges, f: r.f, threads: r.stats.threads, expanded: r.stats.expanded, notes: r.notes, ending: r.ending });
    await expect(page.getByTestId('walk-search')).toContainText(workers === 1 ? '1 worker' : `${workers} workers`);
  }
  for (const p of plans.slice(1)) {
    expect(p.edges, `${p.workers} workers`).toEqual(plans[0]!.edges);
    expect(p.f, `${p.workers} workers`).toBe(plans[0]!.f);
    expect(p.notes, `${p.workers} workers`).toEqual(plans[0]!.notes);
    expect(p.ending, `${p.workers} workers`).toEqual(plans[0]!.ending);
  }
  // Workers that search ahead under an older cut line do some work in vain, never less.
  expect(plans[2]!.expanded).toBeGreaterThanOrEqual(plans[0]!.expanded);
});

test('search workers that fail: the walk is planned in the worker alone, the same walk, and its notes say so', async ({ page }) => {
  await openWithGraph(page);
  await page.getByTestId('walk-toggle').click();
  await page.locator('.walk-settings summary').click();
  await page.getByTestId('walk-workers').fill('3');
  await page.getByTestId('walk-workers').dispatchEvent('change');
  await page.evaluate(() => window.__walkreach!.drawPath([[0, 0], [0, 4], [3, 6]]));
  await expect.poll(async () => (await walk(page))!.result?.stats.threads, { timeout: 30_000 }).toBe(3);
  const pooled = (await walk(page))!.result!;
  await page.evaluate(() => window.__walkreach!.planWalk({ failHelpers: true }));
  const alone = (await walk(page))!;
  expect(alone.error).toBeNull();
  expect(alone.result!.stats.threads).toBe(1);
  expect(alone.result!.notes.join(' ')).toContain('the search workers failed (failed on purpose');
  expect(alone.result!.edges).toEqual(pooled.edges);
  expect(alone.result!.f).toBe(pooled.f);
  // The pool stays closed: later plans run in the worker alone, and still plan.
  await page.evaluate(() => window.__walkreach!.drawPath([[0, 0], [0, 3]]));
  const later = (await walk(page))!.result!;
  expect(later.stats.threads).toBe(1);
  expect(later.notes).toEqual([]);
});

test('one click, an empty path, a path kilometres long: a message, and the page keeps its walk', async ({ page }) => {
  await openWithGraph(page);
  await page.getByTestId('walk-toggle').click();
  await page.evaluate(() => window.__walkreach!.drawPath([[0, 0], [0, 4]]));
  const before = (await walk(page))!;
  expect(before.plans).toBe(1);
  expect(before.error).toBeNull();

  // A click in Draw mode, away from the path, is a stroke of one point.
  const [spot] = await toScreen(page, [[2, 1]]);
  await page.mouse.click(spot!.x, spot!.y);
  await expect.poll(async () => (await walk(page))!.error ?? '').toContain('at least two points');
  await expect(page.getByTestId('walk-message')).toContainText('The path has one point');
  await expect(page.getByTestId('walk-message')).toContainText('Draw at least two points');
  let now = (await walk(page))!;
  expect(now.plans).toBe(1);
  expect(now.path).toEqual(before.path);
  expect(now.result).toEqual(before.result);
  await expect(page.getByTestId('walk-stats')).toBeVisible();

  // Far off: the core's own words.
  await page.evaluate(() => window.__walkreach!.drawPath([[0, 0], [2300, 0]]));
  now = (await walk(page))!;
  expect(now.error).toContain('walkreach plans paths up to 1000 m');
  await expect(page.getByTestId('walk-message')).toContainText('2300 m long');
  expect(now.plans).toBe(1);
  expect(now.result).toEqual(before.result);

  // Cleared, then Walk: nothing to plan.
  await page.getByRole('button', { name: 'Clear' }).click();
  await page.getByRole('button', { name: 'Walk', exact: true }).click();
  await expect.poll(async () => (await walk(page))!.error ?? '').toContain('The path is empty');
  await expect(page.getByTestId('walk-message')).toContainText('at least two points');
  expect(await page.evaluate(() => window.__walkreach!.ready)).toBe(true);
  expect(await page.evaluate(() => window.__walkreach!.errors)).toEqual([]);
});

test('the walk downloads as AMC: one frame block per frame, rate stated and skeleton named', async ({ page }) => {
  await openWithGraph(page);
  await page.getByTestId('walk-toggle').click();
  await page.evaluate(() => window.__walkreach!.drawPath([[0, 0], [0, 3], [1, 5]], { smooth: true }));
  const w = (await walk(page))!;
  expect(w.error).toBeNull();
  await expect(page.getByTestId('walk-download-note')).toContainText(`at ${w.result!.fps} fps (stated in the file), on walker.asf`);
  const { name, text } = await downloaded(page, 'walk-download');
  expect(name).toBe('walk.amc');
  expect(text.startsWith('#') || text.startsWith(':FULLY-SPECIFIED')).toBe(true);
  expect(text).toMatch(/^:(DEGREES|RADIANS)$/m);
  expect(text).toMatch(new RegExp(`^# fps: ${w.result!.fps}$`, 'm'));
  const blocks = text.split('\n').filter((line) => /^\d+\s*$/.test(line));
  expect(blocks.length).toBe(w.result!.frames);
  expect(blocks[0]!.trim()).toBe('1');
});

test('a walk on ASF clips downloads as BVH too: a joint per bone, every frame, at the working rate', async ({ page }) => {
  await openWithGraph(page);
  await page.getByTestId('walk-toggle').click();
  await expect(page.getByTestId('walk-download-bvh')).toBeDisabled();
  await page.evaluate(() => window.__walkreach!.drawPath([[0, 0], [0, 3], [1, 5]], { smooth: true }));
  const w = (await walk(page))!;
  expect(w.error).toBeNull();
  await expect(page.getByTestId('walk-download-note')).toContainText('the BVH has a joint per bone, in metres');
  const { name, text } = await downloaded(page, 'walk-download-bvh');
  expect(name).toBe('walk.bvh');
  const lines = text.split('\n');
  expect(lines[0]).toBe('HIERARCHY');
  expect(lines[1]).toBe('ROOT Hips');
  // The hierarchy's channel total is every frame line's length.
  const channels = lines
    .filter((l) => l.trim().startsWith('CHANNELS'))
    .reduce((n, l) => n + Number(l.trim().split(/\s+/)[1]), 0);
  expect(lines.some((l) => l.trim() === 'JOINT LeftUpLeg')).toBe(true);
  const motion = lines.indexOf('MOTION');
  expect(lines[motion + 1]).toBe(`Frames: ${w.result!.frames}`);
  expect(Number(lines[motion + 2]!.split(':')[1])).toBeCloseTo(1 / w.result!.fps, 6);
  const frames = lines.slice(motion + 3).filter((l) => l.trim() !== '');
  expect(frames.length).toBe(w.result!.frames);
  for (const f of frames) expect(f.trim().split(' ').length).toBe(channels);
});

test('without a graph (a threshold with no transitions) Walk says to build one first', async ({ page }) => {
  await openWithGraph(page, false);
  await page.evaluate(() => window.__walkreach!.setThreshold(0.1));
  await expect.poll(async () => (await graphState(page))!.error ?? '').toContain('raise the threshold');
  await page.evaluate(() => window.__walkreach!.drawPath([[0, 0], [0, 4]]));
  const w = (await walk(page))!;
  expect(w.plans).toBe(0);
  expect(w.error).toContain('Build a graph first');
  expect(w.error).toContain('no motion graph to walk on');
  await expect(page.getByTestId('walk-message')).toContainText('Build a graph first');
  // The path stays drawn; with a graph back, Walk plans it.
  expect(w.path.length).toBeGreaterThan(2);
  await page.evaluate(() => window.__walkreach!.setThreshold(5));
  await page.getByRole('button', { name: 'Walk', exact: true }).click();
  await plansReach(page, 1);
  expect((await walk(page))!.error).toBeNull();
});

test('standing clips let the walk dawdle: the panel says why and plans without them', async ({ page }) => {
  await openWithGraph(page, false);
  await page.evaluate(() => window.__walkreach!.drawPath([[0, 0], [0, 4]]));
  const w = (await walk(page))!;
  expect(w.plans).toBe(1);
  const seconds = w.result!.frames / w.result!.fps;
  if (!w.dawdling) {
    // The planner walks on the full default graph: nothing to explain.
    expect(w.result!.arc_length_m / seconds).toBeGreaterThanOrEqual(0.6);
    await expect(page.getByTestId('walk-advice')).toBeHidden();
    return;
  }
  expect(w.dawdling).toEqual(expect.arrayContaining(['idle']));
  await expect(page.getByTestId('walk-advice')).toContainText('The walk dawdles');
  await page.getByTestId('walk-advice').getByRole('button').click();
  await plansReach(page, 2);
  const after = (await walk(page))!;
  expect(after.dawdling).toBeNull();
  expect(after.result!.frames / after.result!.fps).toBeLessThan(seconds);
  expect(after.result!.max_deviation_cm).toBeLessThanOrEqual(50);
  const g = await page.evaluate(() => window.__walkreach!.graph!.clipNames);
  for (const name of w.dawdling) expect(g).not.toContain(name);
});

test('a core panic while planning shows the crash banner; after the restart the planner works', async ({ page }) => {
  await openWithGraph(page);
  await page.evaluate(() => window.__walkreach!.drawPath([[0, 0], [0, 4]]));
  const builds = (await graphState(page))!.builds;
  await page.evaluate(() => window.__walkreach!.planWalk({ debugPanic: true }));
  await expect(page.getByTestId('crash-banner')).toContainText('The core crashed: ');
  expect((await walk(page))!.error).toContain('crashed while planning');
  // The walk shown is kept; once the core is back (graph rebuilt), Walk plans again.
  expect((await walk(page))!.result).not.toBeNull();
  await expect.poll(async () => (await graphState(page))!.builds, { timeout: 30_000 }).toBe(builds + 1);
  await expect.poll(() => page.evaluate(() => window.__walkreach!.ready)).toBe(true);
  await page.getByRole('button', { name: 'Walk', exact: true }).click();
  await plansReach(page, 2);
  expect((await walk(page))!.error).toBeNull();
});
