// The clip page as a person uses it: the default library, playback, adding ASF/AMC files by drop
// and by file dialog, a file the core rejects, and a crash of the core.
import fs from 'node:fs';
import path from 'node:path';
import { NO_CMU, clips, cmuDir, dropFiles, errors, expect, hasCmu, openPage, test } from './fixtures';

const cmuFile = (name: string) => ({ name, text: fs.readFileSync(path.join(cmuDir, name), 'utf8') });

test('the page loads and lists the default clips', async ({ page }) => {
  await openPage(page);
  const list = await clips(page);
  expect(list.length).toBeGreaterThan(0);
  for (const clip of list) {
    expect(clip.source).toBe('default');
    expect(clip.frames).toBeGreaterThan(0);
    expect(clip.fps).toBeGreaterThan(0);
  }
  const items = page.getByTestId('clip-list').locator('button.clip');
  await expect(items).toHaveCount(list.length);
  await expect(items.first()).toContainText(list[0]!.name);
  expect(await errors(page)).toEqual([]);
});

test('a default clip plays: the pose changes over time', async ({ page }) => {
  await openPage(page);
  await expect.poll(() => page.evaluate(() => window.__walkreach!.current.playing)).toBe(true);
  const first = await page.evaluate(() => window.__walkreach!.pose());
  expect(first.length % 3).toBe(0);
  expect(first.length).toBeGreaterThan(3);
  expect(first.every(Number.isFinite)).toBe(true);
  await expect
    .poll(async () => {
      const now = await page.evaluate(() => window.__walkreach!.pose());
      return now.some((v, i) => Math.abs(v - first[i]!) > 1e-4);
    })
    .toBe(true);
  // Real time at the clip's fps: about `fps` frames per second of wall time (loose bounds: the
  // renderer is software and the machine may be busy; the cursor follows the clock, not frames).
  const sample = () =>
    page.evaluate(() => ({ frame: window.__walkreach!.current.frame, t: performance.now() }));
  const clip = (await clips(page))[0]!;
  const a = await sample();
  await page.waitForTimeout(1000);
  const b = await sample();
  const span = clip.frames - 1;
  const advanced = (b.frame - a.frame + span) % span;
  const expected = ((b.t - a.t) / 1000) * clip.fps;
  expect(advanced).toBeGreaterThan(expected * 0.6);
  expect(advanced).toBeLessThan(expected * 1.4);

  // Pausing holds the frame; the slider scrubs to a frame.
  await page.getByRole('button', { name: 'Pause' }).click();
  const held = await page.evaluate(() => window.__walkreach!.current.frame);
  await page.waitForTimeout(300);
  expect(await page.evaluate(() => window.__walkreach!.current)).toMatchObject({ frame: held, playing: false });
  await page.getByRole('slider', { name: 'Frame' }).fill('10');
  await expect.poll(() => page.evaluate(() => window.__walkreach!.current.frame)).toBe(10);
});

test('footprints mark where the feet are planted: two for idle, one a step for a walk; the switch hides them', async ({ page }) => {
  await openPage(page);
  const count = () => page.evaluate(() => window.__walkreach!.footprints);
  const pick = async (name: string) => {
    await page.getByTestId('clip-list').locator('button.clip', { hasText: name }).first().click();
    await expect.poll(() => page.evaluate(() => window.__walkreach!.current.clip)).toBe(name);
  };
  await pick('idle');
  // Standing: each foot one plant.
  await expect.poll(count).toBe(2);
  await pick('walk_normal');
  // 6 s at about 0.93 strides a second: five to seven steps a foot.
  const steps = await count();
  expect(steps).toBeGreaterThanOrEqual(10);
  expect(steps).toBeLessThanOrEqual(15);
  await page.getByTestId('footprints').uncheck();
  await expect.poll(count).toBe(0);
  await page.getByTestId('footprints').check();
  await expect.poll(count).toBe(steps);
  expect(await errors(page)).toEqual([]);
});

test('dropping 16.asf with 16_15.amc adds a clip of 471 frames', async ({ page }) => {
  test.skip(!hasCmu, NO_CMU);
  await openPage(page);
  const before = (await clips(page)).length;
  await dropFiles(page, [cmuFile('16.asf'), cmuFile('16_15.amc')]);
  await expect.poll(async () => (await clips(page)).length).toBe(before + 1);
  const added = (await clips(page)).at(-1)!;
  expect(added).toEqual({ name: '16_15', frames: 471, fps: 120, source: 'user' });
  await expect(page.getByTestId('clip-list')).toContainText('16_15');
  await expect.poll(() => page.evaluate(() => window.__walkreach!.current.clip)).toBe('16_15');
  expect(await errors(page)).toEqual([]);
});

test('picking 16.asf and 16_15.amc in the file dialog adds a clip of 471 frames', async ({ page }) => {
  test.skip(!hasCmu, NO_CMU);
  await openPage(page);
  const before = (await clips(page)).length;
  await page.getByTestId('file-input').setInputFiles([path.join(cmuDir, '16.asf'), path.join(cmuDir, '16_15.amc')]);
  await expect.poll(async () => (await clips(page)).length).toBe(before + 1);
  expect((await clips(page)).at(-1)).toEqual({ name: '16_15', frames: 471, fps: 120, source: 'user' });
});

test('a malformed AMC shows an error naming the file and line, and the library is unchanged', async ({ page }) => {
  test.skip(!hasCmu, NO_CMU);
  await openPage(page);
  const before = await clips(page);
  // Line 5 holds a word where the core expects a number.
  const bad = [':FULLY-SPECIFIED', ':DEGREES', '1', 'root 0 17 0 0 0 0', 'lowerback 1 two 3', ''].join('\n');
  await dropFiles(page, [cmuFile('16.asf'), { name: 'broken.amc', text: bad }]);
  await expect.poll(async () => (await errors(page)).length).toBeGreaterThan(0);
  const [message] = await errors(page);
  expect(message).toContain('broken.amc');
  expect(message).toMatch(/line 5\b/);
  const panel = page.getByTestId('error-panel');
  await expect(panel).toBeVisible();
  await expect(panel).toContainText('broken.amc');
  expect(await clips(page)).toEqual(before);
});

test('an AMC dropped on its own pairs with the skeleton added last', async ({ page }) => {
  test.skip(!hasCmu, NO_CMU);
  await openPage(page);
  const before = (await clips(page)).length;
  await dropFiles(page, [cmuFile('16.asf')]);
  await expect(page.getByTestId('status')).toContainText('16.asf');
  await dropFiles(page, [cmuFile('16_15.amc')]);
  await expect.poll(async () => (await clips(page)).length).toBe(before + 1);
  expect((await clips(page)).at(-1)).toMatchObject({ name: '16_15', frames: 471 });
  expect(await errors(page)).toEqual([]);
});

test('files that are neither .asf, .amc nor .bvh are refused in words', async ({ page }) => {
  await openPage(page);
  const before = await clips(page);
  await dropFiles(page, [{ name: 'notes.txt', text: 'hello' }]);
  await expect.poll(async () => (await errors(page)).length).toBe(1);
  expect((await errors(page))[0]).toMatch(/notes\.txt.*\.bvh.*\.asf.*\.amc/);
  await expect(page.getByTestId('error-panel')).toBeVisible();
  expect(await clips(page)).toEqual(before);
});

test('a file past the size limit is refused before it is read, in words, and the library stays', async ({ page }) => {
  await openPage(page);
  const before = await clips(page);
  // A real 512 MiB file (one 1 MiB part, repeated) dropped with a small good one: the big one is
  // refused by its size alone, the small one is read.
  const transfer = await page.evaluateHandle(() => {
    const part = new Uint8Array(1 << 20).fill(32);
    const dt = new DataTransfer();
    dt.items.add(new File(Array.from({ length: 512 }, () => part), 'huge.bvh'));
    dt.items.add(new File(['hello'], 'notes.txt'));
    return dt;
  });
  await page.dispatchEvent('#viewport', 'dragenter', { dataTransfer: transfer });
  await page.dispatchEvent('#viewport', 'drop', { dataTransfer: transfer });
  await expect.poll(async () => (await errors(page)).length).toBe(2);
  const words = await errors(page);
  expect(words[0]).toBe('huge.bvh: the file is 512.0 MiB; walkreach reads files of at most 256.0 MiB. Nothing of it was read.');
  expect(words[1]).toMatch(/notes\.txt/);
  expect(await clips(page)).toEqual(before);
  // Three files of 200 MiB each pass one by one but not together: the page's check, on sizes
  // alone (no such files are made), keeps two and refuses the third in words.
  const checked = await page.evaluate(() =>
    window.__walkreach!.checkSizes(['a.bvh', 'b.bvh', 'c.bvh'].map((name) => ({ name, size: 200 << 20 }))),
  );
  expect(checked.kept).toEqual(['a.bvh', 'b.bvh']);
  expect(checked.refused).toEqual(['c.bvh: with the files before it, the drop passes 512.0 MiB, the most walkreach reads at once. Drop it again on its own.']);
  expect(await clips(page)).toEqual(before);
  // The page goes on: the message is dismissed and a clip still plays.
  await page.getByRole('button', { name: 'Dismiss' }).click();
  const last = before.at(-1)!.name;
  await page.getByTestId('clip-list').locator('button.clip', { hasText: last }).first().click();
  await expect.poll(async () => (await page.evaluate(() => window.__walkreach!.current.clip))).toBe(last);
});

test('a core panic shows the crash banner, keeps the view, and the core comes back', async ({ page }) => {
  await openPage(page);
  const before = await clips(page);
  await page.evaluate(() => window.__walkreach!.debugPanic());
  await expect.poll(() => page.evaluate(() => window.__walkreach!.crashed)).toContain('debug_panic');
  const banner = page.getByTestId('crash-banner');
  await expect(banner).toBeVisible();
  await expect(banner).toContainText('The core crashed: ');
  await expect(banner).toContainText('debug_panic');
  // Not a blank page: the view and the library are still there.
  await expect(page.locator('#viewport canvas')).toBeVisible();
  expect(await clips(page)).toEqual(before);
  // The restarted core reads files again.
  await expect.poll(() => page.evaluate(() => window.__walkreach!.ready)).toBe(true);
  if (hasCmu) {
    await dropFiles(page, [cmuFile('16.asf'), cmuFile('16_15.amc')]);
    await expect.poll(async () => (await clips(page)).length).toBe(before.length + 1);
  }
});
