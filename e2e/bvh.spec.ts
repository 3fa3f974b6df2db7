// BVH files in the page (issue 12 §1): dropped like ASF/AMC, one skeleton shared by the files of
// one hierarchy, the length unit guessed and said (or chosen), a bad file refused in words with
// the library kept. The fixtures are the core's test files (rust-core/tests/data/bvh).
import fs from 'node:fs';
import path from 'node:path';
import type { Page } from '@playwright/test';
import { clips, downloaded, dropFiles, errors, expect, openPage, test, walkState } from './fixtures';

const fixture = (name: string, as = name) => ({
  name: as,
  text: fs.readFileSync(path.resolve(import.meta.dirname, '../rust-core/tests/data/bvh', name), 'utf8'),
});

/** The height of the pose shown now (highest joint minus lowest), metres. */
const poseHeight = (page: Page) =>
  page.evaluate(() => {
    const p = window.__walkreach!.pose();
    const ys = p.filter((_, i) => i % 3 === 1);
    return Math.max(...ys) - Math.min(...ys);
  });

test('two BVH files of one skeleton add two clips on it, at their rate, in guessed units', async ({ page }) => {
  await openPage(page);
  const before = (await clips(page)).length;
  await dropFiles(page, [fixture('cmu_style.bvh', 'run_a.bvh'), fixture('cmu_style.bvh', 'run_b.bvh')]);
  await expect.poll(async () => (await clips(page)).length).toBe(before + 2);
  const added = (await clips(page)).slice(-2);
  expect(added).toEqual([
    { name: 'run_a', frames: 6, fps: 120, source: 'user' },
    { name: 'run_b', frames: 6, fps: 120, source: 'user' },
  ]);
  const status = page.getByTestId('status');
  await expect(status).toContainText('Added 2 clips.');
  await expect(status).toContainText('BVH lengths in standing height');
  await expect(status).toContainText('as CMU conversion units');
  // One skeleton for both: the inspector offers the default library's and this one.
  await expect(page.locator('#g-skeleton option')).toHaveCount(2);
  await expect(page.locator('#g-skeleton')).toContainText('run_a.bvh');
  // The clip shown is in metres: a person's height.
  const h = await poseHeight(page);
  expect(h).toBeGreaterThan(1.2);
  expect(h).toBeLessThan(2.0);
  expect(await errors(page)).toEqual([]);
});

test('the BVH unit chosen in the page is used instead of the guess', async ({ page }) => {
  await openPage(page);
  await page.getByTestId('bvh-units').selectOption('m');
  await dropFiles(page, [fixture('mixamo_style.bvh')]);
  await expect(page.getByTestId('status')).toContainText('BVH lengths in metres as given');
  // Centimetres read as metres: a giant, as asked.
  expect(await poseHeight(page)).toBeGreaterThan(100);
  // Another file of that skeleton, units left to the page: it joins the skeleton, in its units.
  await page.getByTestId('bvh-units').selectOption('');
  await dropFiles(page, [fixture('mixamo_style.bvh', 'again.bvh')]);
  await expect(page.getByTestId('status')).toContainText('BVH lengths in metres as mixamo_style.bvh was read');
  expect(await poseHeight(page)).toBeGreaterThan(100);
  // A file of another skeleton gets its own guess.
  await dropFiles(page, [fixture('lafan1_style.bvh')]);
  await expect(page.getByTestId('status')).toContainText('as centimetres that is 1.74 m');
  expect(await poseHeight(page)).toBeLessThan(2.0);
});

test('a malformed BVH is refused naming the file and line, and the library is kept', async ({ page }) => {
  await openPage(page);
  const before = await clips(page);
  const good = fixture('cmu_style.bvh');
  const bad = { name: 'broken.bvh', text: good.text.replace('OFFSET 2.500000', 'OFFSET two') };
  await dropFiles(page, [bad]);
  await expect.poll(async () => (await errors(page)).length).toBe(1);
  const [message] = await errors(page);
  expect(message).toContain("broken.bvh, line 16: expected a number for the OFFSET of 'LeftLeg'");
  await expect(page.getByTestId('error-panel')).toContainText('broken.bvh');
  expect(await clips(page)).toEqual(before);
  // A good one afterwards is read as usual.
  await dropFiles(page, [good]);
  await expect.poll(async () => (await clips(page)).length).toBe(before.length + 1);
});

/** The CMU-style fixture's hierarchy with `seconds` of a periodic gait-like motion at 120 fps,
 *  moving along +Z at 1.3 m/s: long and repetitive enough for a motion graph. */
function gait(seconds: number): { name: string; text: string } {
  const text = fixture('cmu_style.bvh').text;
  const head = text.slice(0, text.indexOf('MOTION'));
  const channels = [...head.matchAll(/CHANNELS (\d+)/g)].reduce((n, m) => n + Number(m[1]), 0);
  const frames = Math.round(seconds * 120);
  const rows: string[] = [];
  for (let f = 0; f < frames; f++) {
    const t = f / 120;
    const row = [0, 17, t * 23];
    for (let k = 3; k < channels; k++) row.push(15 * Math.sin((2 * Math.PI * t) / 1.1 + 0.7 * k));
    rows.push(row.map((v) => v.toFixed(4)).join(' '));
  }
  return { name: 'gait.bvh', text: `${head}MOTION\nFrames: ${frames}\nFrame Time: 0.008333\n${rows.join('\n')}\n` };
}

test('a walk planned on BVH clips downloads as BVH on their hierarchy', async ({ page }) => {
  await openPage(page);
  const builds = (await page.evaluate(() => window.__walkreach!.graph))?.builds ?? 0;
  const clip = gait(4);
  await dropFiles(page, [clip]);
  await expect
    .poll(async () => (await page.evaluate(() => window.__walkreach!.graph))?.builds ?? 0, { timeout: 30_000 })
    .toBeGreaterThan(builds);
  await expect.poll(async () => (await page.evaluate(() => window.__walkreach!.graph))?.building).toBe(false);
  expect((await page.evaluate(() => window.__walkreach!.graph))!.clipNames).toEqual(['gait']);
  await page.getByTestId('walk-toggle').click();
  await page.evaluate(() => window.__walkreach!.drawPath([[0, 0], [0, 2]]));
  const w = (await walkState(page))!;
  expect(w.error).toBeNull();
  const button = page.getByTestId('walk-download');
  await expect(button).toHaveText('Download walk.bvh');
  await expect(page.getByTestId('walk-download-note')).toContainText("on gait.bvh's hierarchy and units");
  const { name, text } = await downloaded(page, 'walk-download');
  expect(name).toBe('walk.bvh');
  // The hierarchy as dropped (names and channel orders), the walk's frames at its rate.
  const hierarchy = (t: string) => [...t.matchAll(/^\s*(ROOT|JOINT) (\S+)|CHANNELS .*$/gm)].map((m) => m[0].trim());
  expect(hierarchy(text)).toEqual(hierarchy(clip.text));
  expect(text).toContain(`Frames: ${w.result!.frames}`);
  expect(text).toContain('Frame Time: 0.0333333');
});
