// BVH files in the page (issue 12 §1): dropped like ASF/AMC, one skeleton shared by the files of
// one hierarchy, the length unit guessed and said (or chosen), a bad file refused in words with
// the library kept. The fixtures are the core's test files (rust-core/tests/data/bvh).
import fs from 'node:fs';
import path from 'node:path';
import type { Page } from '@playwright/test';
import { clips, dropFiles, errors, expect, openPage, test } from './fixtures';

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
