// The scene editor as an author uses it (issue 14 §1, §2, §4): tasks made in the planner's panel
// from a path clicked on the floor, the reach target and a stand; planned as one motion with a
// timeline of its pieces; undo and redo of every edit; the scene and the user's files kept over
// a reload; saved and opened as a file; sent as a link; a corrupt file refused with the scene kept.
// web/src/scene/, rust-core/src/scene/.
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import type { Page } from '@playwright/test';
import { downloaded, dropFiles, expect, test } from './fixtures';

test.describe.configure({ timeout: 180_000 });

type P = [number, number];
const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..');
const clipsDir = path.join(root, 'public/clips');

const scene = (page: Page) => page.evaluate(() => window.__walkreach!.scene.state);
const roles = (page: Page) => page.evaluate(() => window.__walkreach!.roles);
const tasks = async (page: Page) => (await scene(page)).tasks;
const restored = (page: Page) => expect.poll(() => page.evaluate(() => window.__walkreach?.scene.restored ?? false), { timeout: 60_000 }).toBe(true);

/** Opens the page at `url` with its graph and the planner open, and waits for what the
 *  browser kept (and a link's scene) to be restored. */
async function openEditor(page: Page, url = '/'): Promise<void> {
  await page.goto(url);
  await expect.poll(() => page.evaluate(() => window.__walkreach?.ready ?? false)).toBe(true);
  await restored(page);
  await expect.poll(async () => (await page.evaluate(() => window.__walkreach!.graph))?.builds ?? 0, { timeout: 30_000 }).toBeGreaterThan(0);
  await expect.poll(async () => (await page.evaluate(() => window.__walkreach!.graph))?.building).toBe(false);
  if ((await page.getByTestId('walk-toggle').getAttribute('aria-pressed')) !== 'true') await page.getByTestId('walk-toggle').click();
  await expect(page.getByTestId('scene-section')).toBeVisible();
}

/** Clicks floor points with the Points tool (double-click on the last): a polyline path. */
async function clickPath(page: Page, pts: P[]): Promise<void> {
  await page.locator('[data-tool="points"]').click();
  const screen = await page.evaluate((p) => p.map(([x, z]) => window.__walkreach!.floorToScreen(x, z)), pts);
  for (const [i, s] of screen.entries()) {
    expect(s, `floor point ${pts[i]} is on screen`).not.toBeNull();
    if (i < screen.length - 1) await page.mouse.click(s!.x, s!.y);
    else await page.mouse.dblclick(s!.x, s!.y);
  }
  await expect.poll(async () => (await page.evaluate(() => window.__walkreach!.walk))!.planning, { timeout: 60_000 }).toBe(false);
}

/** A walk, a reach at the end of it and a stand, made with the panel's controls. */
async function authorThreeTasks(page: Page): Promise<void> {
  await clickPath(page, [[0, 0], [0, 2], [0.8, 3.5]]);
  await page.getByTestId('scene-add-walk').click();
  await page.getByTestId('reach-x').fill('1.4');
  await page.getByTestId('reach-x').dispatchEvent('change');
  await page.getByTestId('reach-y').fill('1.0');
  await page.getByTestId('reach-y').dispatchEvent('change');
  await page.getByTestId('reach-z').fill('5.5');
  await page.getByTestId('reach-z').dispatchEvent('change');
  await page.getByTestId('scene-add-reach').click();
  await page.getByTestId('scene-stand-seconds').fill('1');
  await page.getByTestId('scene-add-stand').click();
  await expect(page.getByTestId('scene-task')).toHaveCount(3);
}

test('a three-task scene authored in the panel plays as one motion with its timeline, and a reload finds it intact', async ({ page }) => {
  await openEditor(page);
  await expect(page.getByTestId('scene-task')).toHaveCount(0);
  await authorThreeTasks(page);
  const made = await tasks(page);
  expect(made.map((t) => Object.keys(t)[0])).toEqual(['walk', 'reach', 'stand']);
  expect('walk' in made[0]! && made[0].walk.path).toEqual([[0, 0], [0, 2], [0.8, 3.5]].map(([x, z]) => [expect.closeTo(x!, 1), expect.closeTo(z!, 1)]));
  expect('reach' in made[1]! && made[1].reach.target).toEqual([1.4, 1, 5.5]);
  expect('stand' in made[2]! && made[2].stand.seconds).toBe(1);

  await page.getByTestId('scene-play').click();
  await expect.poll(async () => (await scene(page)).summary !== null, { timeout: 120_000 }).toBe(true);
  const s = await scene(page);
  const summary = s.summary!;
  expect(summary.tasks.map((t) => t.kind)).toEqual(['walk', 'reach', 'stand']);
  expect(summary.tasks[1]!.reach!.result).toBe('Reached');
  // The feet: the core's skate of the motion and of the graph's, said in the panel.
  expect(summary.skate).not.toBeNull();
  expect(s.message).toContain(`Feet ${summary.cleanup ? 'held' : 'not held'}: ${summary.skate!.contact_speed_cm_s.toFixed(2)} cm/s`);
  if (summary.cleanup) expect(summary.skate!.contact_speed_cm_s).toBeLessThan(summary.raw_skate!.contact_speed_cm_s);
  expect(s.shown).toBe(true);
  // The timeline: a band per task as long as its frames, its pieces inside.
  expect(s.timeline!.tasks.map((t) => [t.kind, t.from, t.to])).toEqual(summary.tasks.map((t) => [t.kind, t.from, t.to]));
  await expect(page.getByTestId('timeline-task')).toHaveCount(3);
  const pieces = page.getByTestId('timeline-piece');
  expect(await pieces.count()).toBe(summary.tasks.reduce((n, t) => n + t.pieces.length, 0));
  // A click on a piece puts the player at its first frame.
  const last = summary.tasks[2]!.pieces.at(-1)!;
  await page.locator(`[data-testid="timeline-piece"][data-from="${last.from}"]`).last().click();
  await expect.poll(async () => (await scene(page)).frame).toBe(last.from);
  expect((await scene(page)).shown).toBe(true);
  // Each task's row says how it went.
  await expect(page.getByTestId('scene-task-result')).toHaveCount(3);

  // The graph's settings are kept with the scene: a threshold moved comes back.
  await page.evaluate(() => window.__walkreach!.setThreshold(7));
  await openEditor(page);
  expect(await tasks(page)).toEqual(made);
  await expect(page.getByTestId('scene-task')).toHaveCount(3);
  await expect.poll(async () => (await page.evaluate(() => window.__walkreach!.graph))!.threshold).toBe(7);
  console.log(`scene editor: 3 tasks, ${summary.frames} frames, ${await pieces.count()} pieces; kept over a reload`);
});

test('every edit of the scene is undone and redone with Ctrl+Z and Ctrl+Shift+Z: adds, a reorder by drag, a path edit', async ({ page }) => {
  await openEditor(page);
  await authorThreeTasks(page);
  const three = await tasks(page);
  await page.locator('body').click({ position: { x: 5, y: 5 } });
  await page.keyboard.press('Control+z');
  expect(await tasks(page)).toEqual(three.slice(0, 2));
  await page.keyboard.press('Control+Shift+z');
  expect(await tasks(page)).toEqual(three);

  // Drag the stand onto the first row: it goes first.
  const rows = page.getByTestId('scene-task');
  await rows.nth(2).dragTo(rows.nth(0));
  expect(await tasks(page)).toEqual([three[2], three[0], three[1]]);
  await page.getByTestId('scene-undo').click();
  expect(await tasks(page)).toEqual(three);

  // Choose the walk: its path is the walk tool's to edit; a new path replaces the task's.
  await rows.nth(0).click();
  expect((await scene(page)).selected).toBe(0);
  await clickPath(page, [[1.5, 0.5], [2, 2], [2.5, 3]]);
  const edited = await tasks(page);
  expect('walk' in edited[0]! && edited[0].walk.path.length).toBe(3);
  expect(edited[0]).not.toEqual(three[0]);
  await page.keyboard.press('Control+z');
  expect(await tasks(page)).toEqual(three);
  await page.keyboard.press('Control+Shift+z');
  expect(await tasks(page)).toEqual(edited);
  // Removing is a step too.
  await rows.nth(1).getByTestId('scene-task-remove').click();
  expect(await tasks(page)).toHaveLength(2);
  await page.keyboard.press('Control+z');
  expect(await tasks(page)).toEqual(edited);
});

test('a saved scene file opens again, with its clips and graph; a link opens the scene; a corrupt file is refused with the scene kept', async ({ page, browser }) => {
  await openEditor(page);
  await authorThreeTasks(page);
  const made = await tasks(page);
  const saved = await downloaded(page, 'scene-save');
  expect(saved.name).toBe('scene.walkreach.json');
  const file = JSON.parse(saved.text) as { format: string; version: number; graph: { clips: string[] }; clips: { name: string; sha256: string; embedded?: string }[] };
  expect([file.format, file.version]).toEqual(['walkreach scene', 2]);
  expect(file.graph.clips.length).toBeGreaterThan(0);
  expect(file.clips.every((c) => /^[0-9a-f]{64}$/.test(c.sha256) && c.embedded === undefined)).toBe(true);

  // Corrupt, foreign and newer files are refused in words; the scene stays.
  const input = page.getByTestId('scene-file-input');
  const refusals: [string, string, string][] = [
    ['cut.walkreach.json', saved.text.slice(0, saved.text.length / 2), 'cut.walkreach.json is not opened: cut.walkreach.json'],
    ['path.json', '{"points": [[0, 0], [0, 2]]}', 'not a walkreach scene'],
    ['new.walkreach.json', saved.text.replace('"version":2', '"version":7'), 'written by a newer walkreach'],
    ['other.walkreach.json', saved.text.replace(file.clips[1]!.sha256, 'ab'.repeat(32)), 'which it does not carry'],
  ];
  for (const [name, text, words] of refusals) {
    await input.setInputFiles({ name, mimeType: 'application/json', buffer: Buffer.from(text) });
    await expect.poll(async () => (await scene(page)).message ?? '').toContain(words);
    expect((await scene(page)).message).toContain('Your scene is as it was');
    expect(await tasks(page)).toEqual(made);
  }

  // Empty the scene, then open the file: the same tasks (one step: undo gives the empty scene).
  for (let i = 0; i < 3; i++) await page.getByTestId('scene-task-remove').first().click();
  expect(await tasks(page)).toEqual([]);
  await input.setInputFiles({ name: 'scene.walkreach.json', mimeType: 'application/json', buffer: Buffer.from(saved.text) });
  await expect.poll(() => tasks(page)).toEqual(made);
  await page.keyboard.press('Control+z');
  expect(await tasks(page)).toEqual([]);
  await page.keyboard.press('Control+Shift+z');

  // A link: the same scene in a fresh browser (nothing kept there).
  await page.getByTestId('scene-link').click();
  await expect.poll(async () => (await scene(page)).link).not.toBeNull();
  const link = (await scene(page)).link!;
  expect(new URL(link).hash).toMatch(/^#scene=[A-Za-z0-9_-]+$/);
  expect(link.length).toBeLessThan(8000);
  const other = await browser.newContext({ viewport: { width: 800, height: 500 } });
  const fresh = await other.newPage();
  await fresh.addInitScript(() => localStorage.setItem('walkreach.tour', 'seen'));
  await openEditor(fresh, link);
  await expect.poll(() => tasks(fresh), { timeout: 60_000 }).toEqual(made);
  // The link has been opened: the address no longer carries it (a reload shows the scene kept).
  expect(new URL(fresh.url()).hash).toBe('');
  // A damaged link is refused in words, the scene kept.
  await openEditor(fresh, link.slice(0, -12) + '!!');
  await expect.poll(async () => (await scene(fresh)).message ?? '').toContain("The link's scene is not opened");
  expect(await tasks(fresh)).toEqual(made);
  await other.close();
});

test('the user\'s dropped clips are kept over a reload, carried in the saved scene, and "Start fresh" forgets them', async ({ page }) => {
  await openEditor(page);
  const asf = fs.readFileSync(path.join(clipsDir, 'walker.asf'), 'utf8');
  const amc = fs.readFileSync(path.join(clipsDir, 'walk_fast.amc'), 'utf8');
  await dropFiles(page, [{ name: 'mine.asf', text: asf }, { name: 'mine.amc', text: amc }]);
  await expect.poll(async () => (await page.evaluate(() => window.__walkreach!.clips)).some((c) => c.name === 'mine' && c.source === 'user')).toBe(true);
  await expect.poll(async () => (await page.evaluate(() => window.__walkreach!.graph))?.building).toBe(false);
  // A role picked by hand on the user's skeleton (shown: its clip plays) is kept too.
  await expect.poll(async () => (await roles(page)).report !== null).toBe(true);
  const key = (await roles(page)).report!.left_arm.key;
  expect(key).not.toBeNull();
  await page.evaluate((k) => window.__walkreach!.pickRole('left_wrist', k), key);
  await expect.poll(async () => (await roles(page)).report!.picked.left_wrist).toBe(key);

  await openEditor(page);
  const after = await page.evaluate(() => window.__walkreach!.clips);
  expect(after.filter((c) => c.source === 'user').map((c) => c.name)).toEqual(['mine']);
  await page.getByTestId('walk-toggle').click();
  await page.locator('button.clip', { hasText: 'mine' }).click();
  await expect.poll(async () => (await roles(page)).report?.picked.left_wrist ?? null).toBe(key);
  await page.getByTestId('walk-toggle').click();

  // A scene on the user's clip carries it whole, and cannot go in a link.
  await page.evaluate(() => window.__walkreach!.buildGraph({ clips: ['mine'] }));
  await clickPath(page, [[0, 0], [0, 3]]);
  await page.getByTestId('scene-add-walk').click();
  const saved = JSON.parse((await downloaded(page, 'scene-save')).text) as { clips: { name: string; kind: string; embedded?: string }[] };
  expect(saved.clips.map((c) => [c.name, c.kind, c.embedded !== undefined])).toEqual([
    ['mine.asf', 'asf', true],
    ['mine.amc', 'amc', true],
  ]);
  await page.getByTestId('scene-link').click();
  await expect.poll(async () => (await scene(page)).message ?? '').toContain('a link cannot carry');

  page.once('dialog', (d) => void d.accept());
  await page.getByTestId('scene-fresh').click();
  await expect.poll(async () => (await page.evaluate(() => window.__walkreach!.clips)).some((c) => c.source === 'user')).toBe(false);
  await expect.poll(() => tasks(page)).toEqual([]);
  await openEditor(page);
  expect((await page.evaluate(() => window.__walkreach!.clips)).some((c) => c.source === 'user')).toBe(false);
  expect(await tasks(page)).toEqual([]);
});

/** Writes `text` as the scene this browser keeps (web/src/scene/store.ts's database and key). */
async function keepSceneText(page: Page, text: string): Promise<void> {
  await page.evaluate(
    (value) =>
      new Promise<void>((resolve, reject) => {
        const open = indexedDB.open('walkreach');
        open.onerror = () => reject(new Error('the page\'s database did not open'));
        open.onsuccess = () => {
          const tx = open.result.transaction('page', 'readwrite');
          tx.objectStore('page').put(value, 'scene');
          tx.oncomplete = () => {
            open.result.close();
            resolve();
          };
          tx.onerror = () => reject(new Error('the scene was not written'));
        };
      }),
    text,
  );
}

test('a kept scene the core cannot read is said on reload, the page starts empty, and the next edit is kept', async ({ page }) => {
  await openEditor(page);
  await clickPath(page, [[0, 0], [0, 3]]);
  await page.getByTestId('scene-add-walk').click();
  await expect.poll(() => tasks(page)).toHaveLength(1);
  // A kept scene from a newer page: read by the core's reader on the next load, refused.
  const kept = JSON.parse((await downloaded(page, 'scene-save')).text) as { version: number };
  await keepSceneText(page, JSON.stringify({ ...kept, version: kept.version + 1 }));
  await openEditor(page);
  expect(await tasks(page)).toEqual([]);
  const message = (await scene(page)).message ?? '';
  expect(message).toContain('The scene kept in this browser could not be read');
  expect(message).toContain('starting with an empty scene');
  await page.getByTestId('scene-add-stand').click();
  await expect.poll(() => tasks(page)).toHaveLength(1);
  await openEditor(page);
  expect((await tasks(page)).map((t) => Object.keys(t))).toEqual([['stand']]);
});

test('the whole scene\'s motion and its summary are exported from the page', async ({ page }) => {
  await openEditor(page);
  await authorThreeTasks(page);
  await page.evaluate(() => window.__walkreach!.scene.play());
  const summary = (await scene(page)).summary!;
  const amc = await downloaded(page, 'scene-export-amc');
  expect(amc.name).toBe('scene.amc');
  const frames = amc.text.split('\n').filter((l) => /^\d+\s*$/.test(l)).length;
  expect(frames).toBe(summary.frames);
  // A plain walk planned since replaces the core's last walk: the export plans the scene again.
  await clickPath(page, [[0, 0], [0, 2]]);
  const again = await downloaded(page, 'scene-export-amc');
  expect(again.text).toBe(amc.text);
  const bvh = await downloaded(page, 'scene-export-bvh');
  expect(bvh.text).toMatch(/^HIERARCHY/);
  expect(Number(/Frames:\s*(\d+)/.exec(bvh.text)![1])).toBe(summary.frames);
  const exported = JSON.parse((await downloaded(page, 'scene-export-summary')).text) as typeof summary;
  expect(exported).toEqual((await scene(page)).summary);
});
