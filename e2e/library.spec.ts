// Libraries of many minutes and clip removal (issue 12 §5): five minutes of synthetic capture
// dropped on the page build their graph in the worker with the progress bar moving; clips can
// be removed, freeing them in the worker; a rejected drop leaves nothing behind there; the
// distance pass shared by helper workers gives the graph of one worker, bit for bit.
// The capture is made by the project's own synthesizer (`walkreach synth --minutes`), built
// by scripts/test.sh before the browser tests.
import { execFileSync } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import type { Page } from '@playwright/test';
import { clips, dropFiles, errors, expect, openWithGraph, test } from './fixtures';

const cli = path.resolve(import.meta.dirname, '../target/release/walkreach');

/** `minutes` of seeded synthetic walking as ASF/AMC text files (30 fps, rate in each file). */
function synthetic(minutes: number, seed: number): { name: string; text: string }[] {
  const dir = fs.mkdtempSync(path.join(os.tmpdir(), 'walkreach-long-'));
  try {
    execFileSync(cli, ['synth', '--minutes', String(minutes), '--seed', String(seed), '--out', dir]);
    return fs
      .readdirSync(dir)
      .filter((f) => f.endsWith('.asf') || f.endsWith('.amc'))
      .sort()
      .map((name) => ({ name, text: fs.readFileSync(path.join(dir, name), 'utf8') }));
  } finally {
    fs.rmSync(dir, { recursive: true, force: true });
  }
}

const graphState = (page: Page) => page.evaluate(() => window.__walkreach!.graph);

test('five minutes of capture build a graph in the worker, the progress bar moving', async ({ page }) => {
  test.setTimeout(240_000);
  const files = synthetic(5, 3);
  const names = files.filter((f) => f.name.endsWith('.amc')).map((f) => f.name.replace(/\.amc$/, ''));
  await openWithGraph(page);
  const defaults = (await graphState(page))!.clipNames;
  const builds = (await graphState(page))!.builds;
  await page.evaluate(() => window.__walkreach!.openInspector());
  // Sample the progress bar in the page while the build runs (the page must stay responsive
  // to do so: the samples are taken by a timer on its main thread).
  await page.evaluate(() => {
    const seen: number[] = [];
    (window as unknown as { seenProgress: number[] }).seenProgress = seen;
    setInterval(() => {
      const p = document.getElementById('g-progress') as HTMLProgressElement | null;
      const bar = p && !p.hidden ? p.value : null;
      // The distance stage's (the bar shows each stage's fraction in turn).
      if (window.__walkreach!.graph?.progress?.stage !== 'distance') return;
      if (bar !== null && bar > 0 && bar < 1 && seen.at(-1) !== bar) seen.push(bar);
    }, 20);
  });
  await dropFiles(page, files);
  await expect.poll(async () => (await graphState(page))!.builds, { timeout: 200_000 }).toBeGreaterThan(builds);
  await expect.poll(async () => (await graphState(page))!.building).toBe(false);
  const seen = await page.evaluate(() => (window as unknown as { seenProgress: number[] }).seenProgress);
  const g = (await graphState(page))!;
  expect(g.builds).toBeGreaterThan(builds);
  expect(g.error).toBeNull();
  // The synthesizer's skeleton is the default library's: one graph over both.
  expect(g.clipNames).toEqual([...defaults, ...names]);
  // About 9,000 frames at 30 fps and the default library's 1,800, most of them in the graph.
  expect(g.frames).toBeGreaterThan(10_700);
  expect(g.stats!.frames_after).toBeGreaterThan(g.frames! / 2);
  // The bar moved: several distinct values between 0 and 1, rising.
  expect(seen.length).toBeGreaterThanOrEqual(3);
  expect([...seen].sort((a, b) => a - b)).toEqual(seen);
  console.log(`five minutes: worker ${g.timings!.worker.toFixed(0)} ms (distance ${g.timings!.distance.toFixed(0)} ms)`);
  expect(await errors(page)).toEqual([]);
});

test('a clip removed from the library is freed in the worker and leaves the graph', async ({ page }) => {
  await openWithGraph(page);
  const before = await clips(page);
  const census = await page.evaluate(() => window.__walkreach!.census());
  expect(census.clips).toBe(before.length);
  const builds = (await graphState(page))!.builds;
  const victim = before[1]!.name;
  expect((await graphState(page))!.clipNames).toContain(victim);
  await page.getByRole('button', { name: `Remove ${victim}` }).click();
  await expect.poll(async () => (await clips(page)).map((c) => c.name)).toEqual(before.filter((c) => c.name !== victim).map((c) => c.name));
  await expect(page.getByTestId('status')).toContainText(`Removed ${victim}.`);
  expect(await page.evaluate(() => window.__walkreach!.census())).toMatchObject({ skeletons: census.skeletons, clips: census.clips - 1 });
  // The graph that held it is built again without it.
  await expect.poll(async () => (await graphState(page))!.builds, { timeout: 30_000 }).toBeGreaterThan(builds);
  await expect.poll(async () => (await graphState(page))!.building).toBe(false);
  expect((await graphState(page))!.clipNames).not.toContain(victim);
  expect(await errors(page)).toEqual([]);
});

test('a rejected drop leaves nothing behind in the worker, its heap as it was', async ({ page }) => {
  await openWithGraph(page);
  const before = await clips(page);
  const census = await page.evaluate(() => window.__walkreach!.census());
  expect(census.heap_bytes).toBeGreaterThan(1_000_000);
  const files = synthetic(0.5, 4);
  const asf = files.find((f) => f.name.endsWith('.asf'))!;
  const [good, other] = files.filter((f) => f.name.endsWith('.amc'));
  const bad = { name: 'zz_broken.amc', text: other!.text.replace(/\n1\n/, '\n1\nroot x y z 0 0 0\n') };
  expect(bad.text).not.toBe(other!.text);
  // The skeleton and a good clip are read first; the bad clip then rejects the whole drop.
  await dropFiles(page, [asf, good!, bad]);
  await expect.poll(async () => (await errors(page)).length).toBe(1);
  expect((await errors(page))[0]).toContain('zz_broken.amc, line');
  expect(await clips(page)).toEqual(before);
  // The same clips, and the allocator holds the same bytes: what the drop read was freed.
  const after = await page.evaluate(() => window.__walkreach!.census());
  console.log(`rejected drop: worker heap ${census.heap_bytes} bytes before, ${after.heap_bytes} after (drop ${(asf.text.length + good!.text.length + bad.text.length)} bytes)`);
  expect(after).toEqual(census);
});

test('the distance pass shared by helper workers gives the graph of one worker, also when they fail', async ({ page }) => {
  test.setTimeout(240_000);
  const files = synthetic(2, 5);
  await openWithGraph(page);
  const builds = (await graphState(page))!.builds;
  await dropFiles(page, files);
  await expect.poll(async () => (await graphState(page))!.builds, { timeout: 120_000 }).toBeGreaterThan(builds);
  await expect.poll(async () => (await graphState(page))!.building).toBe(false);
  const build = async (options: { workers: number; failHelpers?: boolean }) => {
    await page.evaluate((o) => window.__walkreach!.buildGraph(o), options);
    const g = (await graphState(page))!;
    const digest = await page.evaluate(() => window.__walkreach!.graph!.digest());
    return { stats: g.stats, notes: g.notes, digest };
  };
  const alone = await build({ workers: 1 });
  // About 5,400 frames with the default library's: many transitions, and the pass cut into
  // enough batches (over 20) for two helpers.
  expect(alone.stats!.transitions).toBeGreaterThan(1000);
  expect(alone.digest).toMatch(/^[0-9a-f]{8}$/);
  const three = await build({ workers: 3 });
  expect(three.digest).toBe(alone.digest);
  expect(three.stats).toEqual(alone.stats);
  expect(three.notes).toEqual(alone.notes);
  // Helpers that fail at their first batch: the batches they held are run in the core
  // worker, the graph is the same, and the notes say so.
  const failed = await build({ workers: 3, failHelpers: true });
  expect(failed.digest).toBe(alone.digest);
  expect(failed.stats).toEqual(alone.stats);
  const note = failed.notes.find((n) => n.startsWith('the distance workers failed'));
  expect(note, failed.notes.join('\n')).toMatch(/failed on purpose .*: \d+ of \d+ batches computed in one worker/);
  // A threshold that keeps fewer transitions changes the fingerprint (it reads the tables).
  await page.evaluate(() => window.__walkreach!.setThreshold(3));
  expect(await page.evaluate(() => window.__walkreach!.graph!.digest())).not.toBe(alone.digest);
  expect(await errors(page)).toEqual([]);
});
