// The locomotion planner in the browser (issue 10's page target: a 10 s walk in ≤ 300 ms, 33×
// real time, in the page's worker): the README's four paths (tools/paths/) planned on the
// default library (the page's own graph, 5 cm) through the page (window.__walkreach.drawPath →
// the worker's plan_walk), with the default search (median of RUNS) and with the panel's
// "Exact branch and bound" switch (once), on one worker (the target's figure) and with the
// default search on one worker per core the browser reports (the pool, reported
// separately). Reported: the core's search time inside wasm
// (stats.ms), the worker's whole call (search, motion, reply), the page's round trip, × real
// time on the round trip, f default / exact, and the
// search tables' one-off time. Targets are reported, not enforced. Results: a Markdown table
// on stdout, bench-results/web-plan.json.
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import type { Page } from '@playwright/test';
import { expect, openPage, test } from '../fixtures';
import { median, writeResults } from './results';

const here = path.dirname(fileURLToPath(import.meta.url));
const pathsDir = path.resolve(here, '../../tools/paths');
const PATHS = ['line', 'corner', 's', 'circle'];
const RUNS = 5;

interface Run {
  walkS: number;
  meanCm: number;
  maxCm: number;
  f: number;
  expanded: number;
  searchMs: number[];
  workerMs: number[];
  roundTripMs: number[];
}

interface Row {
  path: string;
  default: Run;
  pooled: Run;
  exact: Run;
}

async function planRuns(page: Page, points: [number, number][], runs: number, shift: number): Promise<Run> {
  const run: Run = { walkS: 0, meanCm: 0, maxCm: 0, f: 0, expanded: 0, searchMs: [], workerMs: [], roundTripMs: [] };
  for (let n = 0; n < runs; n++) {
    // A path that differs from the last one, so the page plans again (the same points would
    // not count as an edit): alternate a 1 mm shift.
    const k = shift + n;
    const shifted = points.map(([x, z]) => [x + (k % 2) * 1e-3, z] as [number, number]);
    await page.evaluate((p) => window.__walkreach!.drawPath(p), shifted);
    const w = (await page.evaluate(() => window.__walkreach!.walk))!;
    expect(w.error, w.error ?? '').toBeNull();
    const r = w.result!;
    run.walkS = r.frames / r.fps;
    run.meanCm = r.mean_deviation_cm;
    run.maxCm = r.max_deviation_cm;
    run.f = r.f;
    run.expanded = r.stats.expanded;
    run.searchMs.push(r.stats.ms);
    run.workerMs.push(w.workerMs ?? Number.NaN);
    run.roundTripMs.push(w.roundTripMs ?? Number.NaN);
  }
  return run;
}

test('the planner on the default library, four paths, default and exact', async ({ page }) => {
  test.setTimeout(600_000);
  await openPage(page);
  await expect.poll(() => page.evaluate(() => window.__walkreach!.graph?.builds ?? 0), { timeout: 60_000 }).toBeGreaterThan(0);
  await expect.poll(() => page.evaluate(() => window.__walkreach!.graph!.building)).toBe(false);
  // The first plan on a graph makes the search's tables: time it apart.
  await page.evaluate(() => window.__walkreach!.drawPath([[0, 0], [0, 1]]));
  const tablesMs = (await page.evaluate(() => window.__walkreach!.walk))!.result!.timings_ms.tables;
  await page.locator('.walk-settings summary').click();
  // Switching re-plans the path on the floor: wait for that before planning the next one.
  const settled = async (): Promise<void> => {
    await page.waitForTimeout(400);
    await expect.poll(() => page.evaluate(() => window.__walkreach!.walk!.planning), { timeout: 120_000 }).toBe(false);
  };
  const setExact = async (on: boolean): Promise<void> => {
    await page.getByTestId('walk-exact').setChecked(on);
    await settled();
  };
  const cores = await page.evaluate(() => navigator.hardwareConcurrency);
  const setWorkers = async (n: number): Promise<void> => {
    await page.getByTestId('walk-workers').fill(String(n));
    await page.getByTestId('walk-workers').dispatchEvent('change');
    await settled();
  };
  const rows: Row[] = [];
  for (const name of PATHS) {
    const points = (JSON.parse(fs.readFileSync(path.join(pathsDir, `${name}.json`), 'utf8')) as { points: [number, number][] }).points;
    await setExact(false);
    await setWorkers(1);
    const def = await planRuns(page, points, RUNS, 0);
    await setWorkers(cores);
    const pooled = await planRuns(page, points, RUNS, 0);
    await setWorkers(1);
    await setExact(true);
    const exact = await planRuns(page, points, 1, 1);
    rows.push({ path: name, default: def, pooled, exact });
  }
  await setExact(false);
  const lines = [
    `The search's tables for the graph: ${tablesMs?.toFixed(0)} ms once; ${cores} cores reported by the browser. One worker unless said; "${cores} workers": the pool, the same walks.`,
    '',
    `| path | walk s | mean / max cm | search in wasm (median) | worker's call (median) | page round trip (median) | × real time | 10 s walk in ≤ 300 ms | × real time, ${cores} workers | exact mean / max cm | exact round trip | f default / exact |`,
    '|---|---|---|---|---|---|---|---|---|---|---|---|',
    ...rows.map((r) => {
      const d = r.default;
      const ms = median(d.roundTripMs);
      const x = (d.walkS * 1000) / ms;
      return (
        `| ${r.path} | ${d.walkS.toFixed(1)} | ${d.meanCm.toFixed(1)} / ${d.maxCm.toFixed(1)} | ${median(d.searchMs).toFixed(0)} ms | ` +
        `${median(d.workerMs).toFixed(0)} ms | ` +
        `${ms.toFixed(0)} ms | ${x.toFixed(0)}× | ${x >= 1000 / 30 ? 'met' : 'missed'} | ` +
        `${((r.pooled.walkS * 1000) / median(r.pooled.roundTripMs)).toFixed(0)}× | ` +
        `${r.exact.meanCm.toFixed(1)} / ${r.exact.maxCm.toFixed(1)} | ${median(r.exact.roundTripMs).toFixed(0)} ms | ${(d.f / r.exact.f).toFixed(3)} |`
      );
    }),
  ];
  process.stdout.write(`\n## Locomotion planner in Chromium (worker, wasm), default library\n\n${lines.join('\n')}\n\n`);
  writeResults('web-plan.json', { tablesMs, cores, rows });
});
