// The follow camera (web/src/follow-camera.ts) as a student meets it: a planned walk is watched
// at a useful size through its whole playback, on a long path and on one running up the screen
// (where the floor view leaves the character a few pixels tall under the tool bar); the
// "Follow camera" switch off leaves the camera where it was; orbiting makes it yield, and it
// follows again after a pause; in a drawing tool a walk that plays by itself leaves the view
// where the user draws; at a reach the hand and the target are both on screen, seen from the
// reaching arm's side. Assertions read `window.__walkreach.camera` (web/src/testing.ts): the
// mannequin's meshes projected with the real camera.
import type { Page } from '@playwright/test';
import { expect, openWithGraph, test } from './fixtures';

type P = [number, number];
type V3 = [number, number, number];

// Software WebGL, and walks play in real time.
test.describe.configure({ timeout: 120_000 });

/** One look at the view: the playback (frame, playing, its time in s) and the camera. */
const look = (page: Page) =>
  page.evaluate(() => {
    const h = window.__walkreach!;
    const w = h.walk!;
    const c = h.camera;
    const fps = w.result?.fps ?? 30;
    return {
      frame: w.frame,
      frames: w.frames,
      playing: w.playing,
      t: w.frame / fps,
      following: c.following,
      yielding: c.yielding,
      position: c.position,
      target: c.target,
      view: c.view,
      character: c.character,
      reach: c.reach,
    };
  });
type Look = Awaited<ReturnType<typeof look>>;

const range = (page: Page) => page.evaluate(() => window.__walkreach!.camera.range);

/** Looks at the view every `everyMs` until the walk stops playing (or `maxMs` pass). */
async function watchPlayback(page: Page, everyMs = 200, maxMs = 40_000): Promise<Look[]> {
  const looks: Look[] = [];
  const start = Date.now();
  for (;;) {
    const l = await look(page);
    looks.push(l);
    if (!l.playing || Date.now() - start > maxMs) return looks;
    await page.waitForTimeout(everyMs);
  }
}

const moved = (a: Look, b: Look) =>
  Math.max(...a.position.map((v, i) => Math.abs(v - b.position[i]!)), ...a.target.map((v, i) => Math.abs(v - b.target[i]!)));

/** The camera's angle around its target on the floor (rad). */
const azimuth = (l: Look) => Math.atan2(l.position[0] - l.target[0], l.position[2] - l.target[2]);

/** A screen point is inside the view and in its free band (not under the tool bar or legend). */
function expectInFreeBand(p: { x: number; y: number } | null, view: Look['view'], what: string): void {
  expect(p, what).not.toBeNull();
  expect(p!.x, `${what}: x`).toBeGreaterThan(view.left);
  expect(p!.x, `${what}: x`).toBeLessThan(view.right);
  expect(p!.y, `${what}: y below the tool bar`).toBeGreaterThan(view.freeTop);
  expect(p!.y, `${what}: y above the legend`).toBeLessThan(view.freeBottom);
}

/** The character's height stays within the range for the whole playback once settled; it is
 *  inside the view all along, and the camera follows without jumps. */
async function expectFramed(page: Page, looks: Look[], label: string): Promise<void> {
  const r = await range(page);
  const settled = looks.filter((l) => l.t >= r.settleS && l.frame > 0);
  expect(settled.length, `${label}: looks after the camera settled`).toBeGreaterThanOrEqual(8);
  const shares = settled.map((l) => l.character?.share ?? 0);
  console.log(
    `${label}: ${looks.length} looks, character height ${(Math.min(...shares) * 100).toFixed(0)}–${(Math.max(...shares) * 100).toFixed(0)} % of the view ` +
      `(range ${r.min * 100}–${r.max * 100} %)`,
  );
  for (const l of settled) {
    const c = l.character;
    expect(c, `${label}: character at frame ${l.frame}`).not.toBeNull();
    expect(c!.share, `${label}: character height at frame ${l.frame}`).toBeGreaterThanOrEqual(r.min);
    expect(c!.share, `${label}: character height at frame ${l.frame}`).toBeLessThanOrEqual(r.max);
    // All of the character in the view, its middle in the free band.
    expect(c!.left).toBeGreaterThan(l.view.left);
    expect(c!.right).toBeLessThan(l.view.right);
    expect(c!.top).toBeGreaterThan(l.view.top);
    expect(c!.bottom).toBeLessThan(l.view.bottom);
    expectInFreeBand({ x: (c!.left + c!.right) / 2, y: (c!.top + c!.bottom) / 2 }, l.view, `${label}: character's middle at frame ${l.frame}`);
  }
  // No jumps: between two looks the camera moves no faster than a brisk walk and its swing
  // around the character (about 70° a second at most, at about 6 m).
  for (let i = 1; i < settled.length; i++) {
    const a = settled[i - 1]!;
    const b = settled[i]!;
    expect(moved(a, b), `${label}: camera step between frames ${a.frame} and ${b.frame}`).toBeLessThan(0.3 + 9 * Math.max(0, b.t - a.t));
  }
}

test('the follow camera keeps the character at a useful height through a walk: up the screen, and a long winding path', async ({ page }) => {
  await openWithGraph(page);
  await page.getByTestId('walk-toggle').click();
  await expect(page.getByTestId('follow-camera')).toBeChecked();
  await page.getByRole('button', { name: 'Move view', exact: true }).click();
  // From the planner's floor view, a 10 m path runs up the screen toward the tool bar.
  const up: P[] = [[0, 0], [0, 10]];
  const [near, far] = await page.evaluate((pts) => pts.map(([x, z]) => window.__walkreach!.floorToScreen(x, z)!), up);
  expect(far!.y).toBeLessThan(near!.y - 100);
  const before = await look(page);
  console.log(`floor view: character ${((before.character?.share ?? 0) * 100).toFixed(0)} % of the view; the path's end ${(far!.y - before.view.freeTop).toFixed(0)} px below the tool bar`);

  await page.evaluate((pts) => window.__walkreach!.drawPath(pts), up);
  const upLooks = await watchPlayback(page);
  expect(upLooks.slice(0, -1).every((l) => l.following)).toBe(true);
  await expectFramed(page, upLooks, 'up the screen');

  // A long path that winds: it turns left, right, and doubles back.
  const winding: P[] = [[0, 10], [0, 13], [3, 15], [6, 14], [6, 10.5], [3, 9]];
  await page.evaluate((pts) => window.__walkreach!.drawPath(pts), winding);
  const windingLooks = await watchPlayback(page);
  expect(windingLooks.slice(0, -1).every((l) => l.following)).toBe(true);
  await expectFramed(page, windingLooks, 'winding');
  // Once the walk has arrived the camera stays where it is.
  const end = await look(page);
  await page.waitForTimeout(500);
  expect(moved(end, await look(page))).toBeLessThan(1e-3);
});

test('the switch off leaves the camera where it was; orbiting makes it yield, and it follows again after a pause', async ({ page }) => {
  await openWithGraph(page);
  await page.getByTestId('walk-toggle').click();
  await page.getByRole('button', { name: 'Move view', exact: true }).click();
  // Half speed: time for each step while the walk plays.
  await page.getByRole('combobox', { name: 'Speed' }).selectOption('0.5');
  const { resumeS, settleS } = await range(page);
  await page.evaluate(() => window.__walkreach!.drawPath([[0, 0], [0, 12]]));
  await expect.poll(async () => (await look(page)).following).toBe(true);

  // Off: the camera stays where it was while the character walks on.
  await page.getByTestId('follow-camera').uncheck();
  const off = await look(page);
  expect(off.following).toBe(false);
  await page.waitForTimeout(1200);
  const stillOff = await look(page);
  expect(stillOff.playing).toBe(true);
  expect(stillOff.frame).toBeGreaterThan(off.frame);
  expect(moved(off, stillOff)).toBeLessThan(1e-3);
  expect(await page.evaluate(() => window.__walkreach!.camera.follow)).toBe(false);

  // On again: it follows the walk from there.
  await page.getByTestId('follow-camera').check();
  await expect.poll(async () => (await look(page)).following).toBe(true);
  await page.waitForTimeout(settleS * 1000 * 2);

  // Orbit by hand: it yields at once and leaves the camera where the user turned it.
  const box = (await page.locator('#viewport canvas').boundingBox())!;
  const from = { x: box.x + box.width * 0.5, y: box.y + box.height * 0.6 };
  const beforeOrbit = await look(page);
  await page.mouse.move(from.x, from.y);
  await page.mouse.down();
  for (let k = 1; k <= 6; k++) await page.mouse.move(from.x + 30 * k, from.y);
  const during = await look(page);
  expect(during.following).toBe(false);
  expect(during.yielding).toBe(true);
  await page.mouse.up();
  const released = Date.now();
  const turned = await look(page);
  expect(Math.abs(azimuth(turned) - azimuth(beforeOrbit))).toBeGreaterThan(0.3);
  // Until the pause is over, the camera is the user's (OrbitControls' own damping may carry
  // the turn on a little, but the follow camera does not move it).
  for (let k = 0; k < 3; k++) {
    await page.waitForTimeout(300);
    if (Date.now() - released > resumeS * 1000 * 0.8) break;
    const l = await look(page);
    expect(l.following).toBe(false);
    expect(l.yielding).toBe(true);
    expect(Math.abs(l.target[0] - turned.target[0]) + Math.abs(l.target[2] - turned.target[2])).toBeLessThan(0.05);
  }
  // Then it follows again, from the side the user turned it to.
  await expect.poll(async () => (await look(page)).following, { timeout: 10_000 }).toBe(true);
  expect((await look(page)).playing).toBe(true);
  await page.waitForTimeout(settleS * 1000 * 1.5);
  const again = await look(page);
  expect(again.character!.share).toBeGreaterThanOrEqual((await range(page)).min);
  expect(again.character!.share).toBeLessThanOrEqual((await range(page)).max);
});

test('in a drawing tool a walk that plays by itself leaves the camera where it is; Play and Move view follow it; a press on the view stops it', async ({ page }) => {
  await openWithGraph(page);
  await page.getByTestId('walk-toggle').click();
  await page.getByRole('combobox', { name: 'Speed' }).selectOption('0.5');
  expect((await page.evaluate(() => window.__walkreach!.walk))!.mode).toBe('draw');
  await page.evaluate(() => window.__walkreach!.drawPath([[0, 0], [0, 10]]));
  // The walk plays, the camera stays (the path stays under the pointer for the next edit).
  const a = await look(page);
  expect(a.playing).toBe(true);
  await page.waitForTimeout(1000);
  const b = await look(page);
  expect(b.frame).toBeGreaterThan(a.frame);
  expect(b.following).toBe(false);
  expect(moved(a, b)).toBeLessThan(1e-3);

  // Move view while it plays: the camera follows.
  await page.getByRole('button', { name: 'Move view', exact: true }).click();
  await expect.poll(async () => (await look(page)).following).toBe(true);
  // Back to Draw: it stays again.
  await page.getByRole('button', { name: 'Draw', exact: true }).click();
  const c = await look(page);
  expect(c.following).toBe(false);
  await page.waitForTimeout(600);
  expect(moved(c, await look(page))).toBeLessThan(1e-3);

  // Play (pause, then play) in Draw: the user asked to watch it.
  await page.getByRole('button', { name: 'Pause' }).click();
  await page.getByRole('button', { name: 'Play', exact: true }).click();
  await expect.poll(async () => (await look(page)).following).toBe(true);
  // A press on the view draws: the camera stops where it is (a click of one point: the walk and
  // its path stay, with a message).
  const box = (await page.locator('#viewport canvas').boundingBox())!;
  await page.mouse.click(box.x + box.width * 0.85, box.y + box.height * 0.8);
  const d = await look(page);
  expect(d.following).toBe(false);
  await page.waitForTimeout(800);
  const e = await look(page);
  expect(e.following).toBe(false);
  expect(moved(d, e)).toBeLessThan(1e-3);
});

test('at a reach the hand and the target are both on screen, seen from the reaching arm\'s side', async ({ page }) => {
  await openWithGraph(page);
  await page.getByTestId('walk-toggle').click();
  // A path up the screen (Draw, the default tool), the target beside its far end: typed, then
  // "Walk and reach".
  await page.evaluate(() => window.__walkreach!.drawPath([[0, 0], [0, 8]]));
  const target: V3 = [0.35, 1.05, 8.3];
  const onFloorView = await page.evaluate((t) => window.__walkreach!.camera.project(t), target);
  const view = (await look(page)).view;
  console.log(`floor view: the target ${(onFloorView!.y - view.freeTop).toFixed(0)} px below the tool bar`);
  for (const [axis, v] of [['x', target[0]], ['y', target[1]], ['z', target[2]]] as const) {
    await page.getByTestId(`reach-${axis}`).fill(String(v));
    await page.getByTestId(`reach-${axis}`).dispatchEvent('change');
  }
  const plans = (await page.evaluate(() => window.__walkreach!.walk))!.plans;
  await page.getByTestId('reach-go').click();
  await expect.poll(async () => (await page.evaluate(() => window.__walkreach!.walk))!.plans, { timeout: 30_000 }).toBe(plans + 1);
  const r = (await page.evaluate(() => window.__walkreach!.reach))!.result!;
  expect(r.result, r.message).toBe('Reached');
  const looks = await watchPlayback(page, 150);
  expect(looks.slice(0, -1).every((l) => l.following)).toBe(true);
  // At the reach: the hold frames (the walk stops on the last of them).
  const hold = looks.filter((l) => l.frame >= r.hold_from);
  expect(hold.length).toBeGreaterThan(0);
  const { min, max } = await range(page);
  const chain = r.chain!;
  for (const l of hold) {
    expect(l.reach).not.toBeNull();
    expectInFreeBand(l.reach!.hand, l.view, `hand at frame ${l.frame}`);
    expectInFreeBand(l.reach!.target, l.view, `target at frame ${l.frame}`);
    expect(l.character!.share).toBeGreaterThanOrEqual(min);
    expect(l.character!.share).toBeLessThanOrEqual(max);
    // From the reaching arm's side, in profile: across the line from the chain's root to the
    // target, on the side the clavicle points to (spine top → shoulder: the chain's points 3
    // and 4).
    const root = chain[0]!;
    const tl = Math.hypot(r.target[0] - root[0], r.target[2] - root[2]);
    const fx = (r.target[0] - root[0]) / tl;
    const fz = (r.target[2] - root[2]) / tl;
    const lateral = -(chain[4]![0] - chain[3]![0]) * fz + (chain[4]![2] - chain[3]![2]) * fx;
    expect(Math.abs(lateral), 'the clavicle says which side the arm is on').toBeGreaterThan(0.03);
    const cx = l.position[0] - root[0];
    const cz = l.position[2] - root[2];
    const camSide = (-cx * fz + cz * fx) * Math.sign(lateral);
    // Settled into the profile by the hold's end (within 35°).
    if (l === hold.at(-1)) expect(camSide / Math.hypot(cx, cz), 'camera in profile').toBeGreaterThan(Math.cos((35 * Math.PI) / 180));
    expect(camSide, `camera on the ${r.hand} arm's side`).toBeGreaterThan(0);
  }
  const last = looks.at(-1)!;
  console.log(
    `reach with the ${r.hand} hand: ${hold.length} looks at the hold; character ${(last.character!.share * 100).toFixed(0)} % of the view; ` +
      `hand at (${last.reach!.hand!.x.toFixed(0)}, ${last.reach!.hand!.y.toFixed(0)}), target at (${last.reach!.target!.x.toFixed(0)}, ${last.reach!.target!.y.toFixed(0)}), free band ${last.view.freeTop.toFixed(0)}–${last.view.freeBottom.toFixed(0)} px`,
  );
});
