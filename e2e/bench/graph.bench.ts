// Graph construction in the browser: build_graph in the worker, timed by the core
// (timings_ms.total) and by the page (post → reply round trip), for
//   B8:  the eight CMU subject-16 walks (16_15 16_16 16_21 16_22 16_31 16_32 16_47 16_58), 30 fps,
//        window 10, median of 5 builds (target ≤ 250 ms);
//   all: every 16_*.amc in ../shared/clips/cmu (49 clips), median of 3 (target ≤ 2 s).
// Targets are reported, not enforced. Results: a Markdown table on stdout, bench-results/web.json.
import fs from 'node:fs';
import path from 'node:path';
import type { Page } from '@playwright/test';
import { NO_CMU, cmuDir, dropFiles, expect, hasCmu, openPage, test } from '../fixtures';
import { median, writeResults } from './results';

const B8 = ['16_15', '16_16', '16_21', '16_22', '16_31', '16_32', '16_47', '16_58'];

interface Row {
  set: string;
  clips: number;
  frames: number;
  transitions: number;
  runs: number;
  workerTotalMs: number;
  roundTripMs: number;
  workerTotalsMs: number[];
  roundTripsMs: number[];
  stagesMs: Record<string, number>;
  targetMs: number;
}

const rows: Row[] = [];

async function measure(page: Page, set: string, files: string[], runs: number, targetMs: number): Promise<void> {
  await openPage(page);
  await expect.poll(() => page.evaluate(() => window.__walkreach!.graph?.builds ?? 0), { timeout: 60_000 }).toBeGreaterThan(0);
  const builds = await page.evaluate(() => window.__walkreach!.graph!.builds);
  const texts = ['16.asf', ...files].map((name) => ({ name, text: fs.readFileSync(path.join(cmuDir, name), 'utf8') }));
  await dropFiles(page, texts);
  // The drop's own build is the warm-up.
  await expect.poll(() => page.evaluate(() => window.__walkreach!.graph!.builds), { timeout: 120_000 }).toBeGreaterThan(builds);
  await expect.poll(() => page.evaluate(() => window.__walkreach!.graph!.building)).toBe(false);
  const names = files.map((f) => f.replace(/\.amc$/, ''));
  expect(await page.evaluate(() => window.__walkreach!.graph!.clipNames)).toEqual(names);
  const totals: number[] = [];
  const trips: number[] = [];
  const stages: Record<string, number[]> = {};
  for (let n = 0; n < runs; n++) {
    const t = await page.evaluate(() => window.__walkreach!.buildGraph({ fps: 30, window: 10, thresholdCm: 5 }));
    totals.push(t.total);
    trips.push(t.roundTrip);
    for (const k of ['fk', 'distance', 'minima', 'blend', 'prune'] as const) (stages[k] ??= []).push(t[k]);
  }
  const g = await page.evaluate(() => window.__walkreach!.graph!);
  rows.push({
    set,
    clips: g.clipNames.length,
    frames: g.stats?.frames ?? 0,
    transitions: g.stats?.transitions ?? 0,
    runs,
    workerTotalMs: median(totals),
    roundTripMs: median(trips),
    workerTotalsMs: totals,
    roundTripsMs: trips,
    stagesMs: Object.fromEntries(Object.entries(stages).map(([k, v]) => [k, median(v)])),
    targetMs,
  });
}

test.describe.configure({ mode: 'serial' });

test('B8: eight subject-16 walks, 30 fps, window 10, median of 5', async ({ page }) => {
  test.skip(!hasCmu, NO_CMU);
  await measure(page, 'B8', B8.map((n) => `${n}.amc`), 5, 250);
});

test('all subject-16 clips, median of 3', async ({ page }) => {
  test.skip(!hasCmu, NO_CMU);
  const all = fs.readdirSync(cmuDir).filter((f) => /^16_\d+\.amc$/.test(f)).sort();
  await measure(page, `all ${all.length}`, all, 3, 2000);
});

test.afterAll(() => {
  if (rows.length === 0) return;
  const ms = (v: number) => `${v.toFixed(0)} ms`;
  const lines = [
    '| set | clips | frames (30 fps) | transitions | runs | worker build_graph (median) | page round trip (median) | stages fk / distance / minima / blend / prune | target |',
    '|---|---|---|---|---|---|---|---|---|',
    ...rows.map(
      (r) =>
        `| ${r.set} | ${r.clips} | ${r.frames} | ${r.transitions} | ${r.runs} | ${ms(r.workerTotalMs)} | ${ms(r.roundTripMs)} | ` +
        `${['fk', 'distance', 'minima', 'blend', 'prune'].map((k) => (r.stagesMs[k] ?? 0).toFixed(0)).join(' / ')} ms | ` +
        `≤ ${r.targetMs >= 1000 ? `${r.targetMs / 1000} s` : `${r.targetMs} ms`} ${r.workerTotalMs <= r.targetMs ? '(met)' : '(missed)'} |`,
    ),
  ];
  process.stdout.write(`\n## Graph construction in Chromium (worker, wasm)\n\n${lines.join('\n')}\n\n`);
  writeResults('web.json', { browser: 'chromium (headless, SwiftShader WebGL)', rows });
});
