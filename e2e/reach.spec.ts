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

test('FABRIK step by step draws the shoulder\'s cone and the elbow\'s hinge the core traced', async ({ page }) => {
  // Every one of some thirty steps is checked against the core's trace.
  test.setTimeout(180_000);
  await openWithGraph(page);
  // Low: FABRIK needs forward and backward passes (the arm alone does not reach it from the
  // first shoulder), and the body stops to reach.
  await page.evaluate(() => window.__walkreach!.reachFor([0.6, 0.8, 3.0]));
  const r = (await reach(page))!;
  expect(r.result!.result, r.result!.message).toBe('Reached');
  expect(r.result!.on_the_move).toBe(false);
  const trace = r.result!.trace;
  // The steps end at the chain the character holds.
  trace.at(-1)!.points.forEach((p, i) => expect(Math.hypot(...p.map((x, k) => x - r.result!.chain![i]![k]!))).toBeLessThan(1e-9));
  const dist = (a: readonly number[], b: readonly number[]) => Math.hypot(a[0]! - b[0]!, a[1]! - b[1]!, a[2]! - b[2]!);
  const unit = (a: readonly number[], b: readonly number[]) => {
    const d = dist(a, b);
    return [(b[0]! - a[0]!) / d, (b[1]! - a[1]!) / d, (b[2]! - a[2]!) / d];
  };
  let posed = 0;
  let forward = 0;
  for (let k = 0; k < trace.length; k++) {
    await page.getByTestId('reach-next').click();
    const st = (await reach(page))!;
    expect(st.step).toBe(k);
    const s = trace[k]!;
    const drawn = st.constraints;
    if (s.kind === 'Forward') {
      // No pose, no constraints: the caption says where they come in.
      expect(s.constraints).toBeNull();
      expect(drawn).toBeNull();
      expect(st.constraintsCaption).toContain('applied on the way back');
      forward++;
      continue;
    }
    posed++;
    const c = s.constraints!;
    expect(drawn, s.label).not.toBeNull();
    const [shoulder, elbow, wrist] = [s.points[4]!, s.points[5]!, s.points[6]!];
    // The cone: its apex at the step's shoulder, its rim the core's boundary directions, the
    // upper arm drawn to the step's elbow; where the solve holds it, the arm is inside.
    const cone = drawn!.cone!;
    expect(dist(cone.apex, shoulder)).toBeLessThan(1e-9);
    expect(cone.rim.length).toBe(c.shoulder!.boundary.length);
    cone.rim.forEach((p, i) => {
      const d = unit(shoulder, p);
      expect(dist(d, c.shoulder!.boundary[i]!)).toBeLessThan(1e-9);
    });
    expect(dist(cone.humerusTip, elbow)).toBeLessThan(1e-6);
    expect(cone.excessDeg).toBe(c.shoulder!.excess_deg);
    if (cone.active) expect(cone.excessDeg).toBeLessThanOrEqual(1e-6);
    // The arm's swing from the cone's axis is no more than the widest semi-axis.
    const swing = (Math.acos(Math.min(1, c.shoulder!.axis.reduce((a, x, i) => a + x * unit(shoulder, elbow)[i]!, 0))) * 180) / Math.PI;
    if (cone.active) expect(swing).toBeLessThanOrEqual(Math.max(...c.shoulder!.semi_axes_deg) + 1e-6);
    // The hinge: at the step's elbow, the sweep over the core's range, the angle inside it.
    const hinge = drawn!.hinge;
    expect(dist(hinge.pivot, elbow)).toBeLessThan(1e-9);
    expect(hinge.sweep.length).toBe(c.elbow.arc.length);
    hinge.sweep.forEach((p, i) => expect(dist(unit(elbow, p), c.elbow.arc[i]!)).toBeLessThan(1e-9));
    expect(dist(c.elbow.forearm, unit(elbow, wrist))).toBeLessThan(1e-6);
    expect(hinge.loDeg).toBe(c.elbow.lo_deg);
    expect(hinge.hiDeg).toBe(c.elbow.hi_deg);
    expect(hinge.angleDeg).toBeGreaterThanOrEqual(hinge.loDeg! - 1e-6);
    expect(hinge.angleDeg).toBeLessThanOrEqual(hinge.hiDeg! + 1e-6);
    // The caption gives the core's numbers, and the panel shows it.
    const deg = (a: number) => `${(Math.abs(a) < 0.05 ? 0 : a).toFixed(1)}°`;
    expect(st.constraintsCaption).toContain(`bent ${deg(c.elbow.angle_deg)}`);
    expect(st.constraintsCaption).toContain(`range ${deg(c.elbow.lo_deg!)} to ${deg(c.elbow.hi_deg!)}`);
    expect(st.constraintsCaption).toContain(`semi-axes ${deg(c.shoulder!.semi_axes_deg[0])}`);
    await expect(page.getByTestId('reach-constraints')).toHaveText(st.constraintsCaption);
    if (k === 0) {
      expect(st.characterGhosted).toBe(true);
      // The first step brings the camera close to the arm: shoulder, elbow and hand in view.
      const cam = await page.evaluate(() => window.__walkreach!.camera);
      expect(dist(cam.position, cam.target)).toBeLessThan(4);
      for (const p of [shoulder, elbow, s.points[8]!]) {
        const at = await page.evaluate((p) => window.__walkreach!.camera.project(p), p as [number, number, number]);
        expect(at).not.toBeNull();
        expect(at!.x).toBeGreaterThan(cam.view.left);
        expect(at!.x).toBeLessThan(cam.view.right);
        expect(at!.y).toBeGreaterThan(cam.view.freeTop);
        expect(at!.y).toBeLessThan(cam.view.freeBottom);
      }
      await page.screenshot({ path: 'test-results/reach-constraints-start.png' });
    }
  }
  expect(posed).toBeGreaterThanOrEqual(3);
  expect(forward).toBeGreaterThan(0);
  await page.screenshot({ path: 'test-results/reach-constraints.png' });
  // Back to the start and off: nothing drawn.
  await page.evaluate(() => window.__walkreach!.reachFor([0.4, 1.0, 3.0]));
  expect((await reach(page))!.constraints).toBeNull();
  expect((await reach(page))!.characterGhosted).toBe(false);
  console.log(`constraints drawn at ${posed} poses, ${forward} forward passes`);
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
