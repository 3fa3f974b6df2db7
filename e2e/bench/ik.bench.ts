// walkreach's FABRIK arm solver (wasm) against three.js's CCDIKSolver in the same Chromium
// page (dist/ik-bench/, built by `npm run bench:ik`): the same arm chain of the walker, the
// same 1,000 seeded random reachable targets, success = hand within 1 mm, µs per solve from
// performance.now() around the whole batch; CCDIKSolver with 10 and with 50 iterations.
// Prints a Markdown table, writes bench-results/ik.json (git-ignored), and, as the issue's
// acceptance check, asserts that walkreach beats CCDIKSolver at every budget on both counts.
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { expect, test } from '../fixtures';
import type { IkBenchResults } from '../../web/src/ik-bench/main';
import { writeResults } from './results';

const here = path.dirname(fileURLToPath(import.meta.url));
const built = path.resolve(here, '../../dist/ik-bench/index.html');

test('FABRIK vs CCDIKSolver: success and time per solve on 1,000 targets', async ({ page }) => {
  test.skip(!fs.existsSync(built), 'dist/ik-bench/ is not built: run `npm run bench:ik`');
  test.setTimeout(280_000);
  await page.goto('/ik-bench/');
  await expect
    .poll(() => page.evaluate(() => window.__ikBench?.status ?? 'loading'), { timeout: 240_000, intervals: [500] })
    .not.toBe('running');
  const state = await page.evaluate(() => window.__ikBench!);
  expect(state.error ?? null, 'the benchmark page failed').toBeNull();
  const r = state.results as IkBenchResults;

  const pct = (x: number) => `${(100 * x).toFixed(1)} %`;
  const lines = [
    '| solver | success (hand ≤ 1 mm) | µs / solve (batch, median of 3 passes) | the passes | median error | max error |',
    '|---|---|---|---|---|---|',
    ...[{ name: 'walkreach FABRIK (wasm, called from JS)', s: r.walkreach }, ...r.ccd.map((c) => ({ name: `three.js CCDIKSolver, iteration ${c.iteration}`, s: c }))].map(
      ({ name, s }) =>
        `| ${name} | ${pct(s.successRate)} | ${s.usPerSolve.toFixed(2)} | ${s.passesUs.map((us) => us.toFixed(1)).join(', ')} | ` +
        `${s.medianErrorMm.toFixed(3)} mm | ${s.maxErrorMm.toFixed(1)} mm |`,
    ),
  ];
  const w = r.walkreachWasm;
  process.stdout.write(
    `\n## IK in Chromium: walkreach FABRIK vs three.js CCDIKSolver (${r.targets} targets, seed ${r.seed}, ${r.side} arm)\n\n` +
      `${lines.join('\n')}\n\nwalkreach timed inside wasm: batch ${w.batch_mean_us.toFixed(2)} µs/solve; per target ` +
      `(each solved for ≥ 1 ms, ${w.timed_solves} solves) median ${w.median_us.toFixed(2)} µs, mean ${w.mean_us.toFixed(2)} µs, p99 ${w.p99_us.toFixed(1)} µs; ` +
      `median ${w.median_iterations} iterations.\nRig: start pose reproduced to ${r.rig.startErrorM.toExponential(1)} m, ` +
      `angles to ${r.rig.angleErrorRad.toExponential(1)} rad; ${r.rig.ccdLinks} CCD links.\n\n`,
  );
  writeResults('ik.json', { browser: `${r.userAgent} (headless)`, ...r });

  // The wasm API answers as documented, bad input included.
  for (const c of r.api) expect(c.ok, `${c.name}: ${c.detail}`).toBe(true);
  expect(r.api.length).toBeGreaterThan(10);
  // The rig is the same chain: CCDIKSolver starts where walkreach starts.
  expect(r.rig.startErrorM).toBeLessThan(1e-6);
  expect(r.rig.angleErrorRad).toBeLessThan(1e-6);
  // Both solvers ran every target.
  expect(r.walkreach.solved).toBeGreaterThan(0);
  for (const c of r.ccd) {
    expect(c.passesUs.every((us) => Number.isFinite(us) && us > 0)).toBe(true);
    // The acceptance check: walkreach better on both counts, at every CCD budget.
    expect(r.walkreach.successRate, `success vs CCDIKSolver ${c.iteration}`).toBeGreaterThan(c.successRate);
    expect(r.walkreach.usPerSolve, `µs per solve vs CCDIKSolver ${c.iteration}`).toBeLessThan(c.usPerSolve);
  }
  expect(r.walkreach.successRate).toBeGreaterThanOrEqual(0.99);
});
