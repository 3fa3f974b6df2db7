// The locomotion planner in the browser (issue 4's page target: a 10 s walk in ≤ 300 ms): the
// four benchmark paths of tools/paths/ planned on the default library (the page's own graph,
// 5 cm), each three times through the page (window.__walkreach.drawPath → the worker's
// plan_walk). Reported: the core's search time inside wasm (stats.ms), the page's round trip,
// and × real time. Targets are reported, not enforced. Results: a Markdown table on stdout,
// bench-results/web-plan.json.
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { expect, openPage, test } from '../fixtures';
import { median, writeResults } from './results';

const here = path.dirname(fileURLToPath(import.meta.url));
const pathsDir = path.resolve(here, '../../tools/paths');
const PATHS = ['line', 'corner', 's', 'circle'];
const RUNS = 3;

interface Row {
  path: string;
  walkS: number;
  meanCm: number;
  maxCm: number;
  expanded: number;
  searchMs: number[];
  roundTripMs: number[];
}

test('the planner on the default library, four paths, median of 3', async ({ page }) => {
  test.setTimeout(300_000);
  await openPage(page);
  await expect.poll(() => page.evaluate(() => window.__walkreach!.graph?.builds ?? 0), { timeout: 60_000 }).toBeGreaterThan(0);
  await expect.poll(() => page.evaluate(() => window.__walkreach!.graph!.building)).toBe(false);
  const rows: Row[] = [];
  for (const name of PATHS) {
    const points = (JSON.parse(fs.readFileSync(path.join(pathsDir, `${name}.json`), 'utf8')) as { points: [number, number][] }).points;
    const row: Row = { path: name, walkS: 0, meanCm: 0, maxCm: 0, expanded: 0, searchMs: [], roundTripMs: [] };
    for (let n = 0; n < RUNS; n++) {
      // A path that differs from the last one, so the page plans again (the same points would
      // not count as an edit): alternate a 1 mm shift.
      const shifted = points.map(([x, z]) => [x + (n % 2) * 1e-3, z] as [number, number]);
      await page.evaluate((p) => window.__walkreach!.drawPath(p), shifted);
      const w = (await page.evaluate(() => window.__walkreach!.walk))!;
      expect(w.error, w.error ?? '').toBeNull();
      const r = w.result!;
      row.walkS = r.frames / r.fps;
      row.meanCm = r.mean_deviation_cm;
      row.maxCm = r.max_deviation_cm;
      row.expanded = r.stats.expanded;
      row.searchMs.push(r.stats.ms);
      row.roundTripMs.push(w.roundTripMs ?? Number.NaN);
    }
    rows.push(row);
  }
  const lines = [
    '| path | walk s | mean cm | max cm | expanded | search in wasm (median) | page round trip (median) | × real time | 10 s walk in ≤ 300 ms |',
    '|---|---|---|---|---|---|---|---|---|',
    ...rows.map((r) => {
      const ms = median(r.roundTripMs);
      const x = (r.walkS * 1000) / ms;
      return (
        `| ${r.path} | ${r.walkS.toFixed(1)} | ${r.meanCm.toFixed(1)} | ${r.maxCm.toFixed(1)} | ${r.expanded} | ` +
        `${median(r.searchMs).toFixed(0)} ms | ${ms.toFixed(0)} ms | ${x.toFixed(0)}× | ${x >= 1000 / 30 ? 'met' : 'missed'} |`
      );
    }),
  ];
  process.stdout.write(`\n## Locomotion planner in Chromium (worker, wasm), default library\n\n${lines.join('\n')}\n\n`);
  writeResults('web-plan.json', { rows });
});
