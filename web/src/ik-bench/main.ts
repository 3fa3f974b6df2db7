/**
 * walkreach's FABRIK arm solver against three.js's CCDIKSolver, side by side in one page:
 * the same arm chain of the default skeleton (public/clips/walker.asf, idle frame 0), the
 * same random reachable targets (made by the core from a fixed seed: forward kinematics of
 * random in-limit arm poses), success = the hand within 1 mm of the target, time per solve
 * = performance.now() around the whole batch divided by the targets (each solve starting
 * from the same start pose, the reset included, for both).
 *
 * Results: the table on the page and `window.__ikBench` (read by e2e/bench/ik.bench.ts).
 */
import type { IkBenchReport } from '../core/generated/ik';
import init, { IkArm } from '../wasm/pkg/walkreach_wasm.js';
import { Vector3 } from 'three';
import { type ApiCheck, checkApi } from './api-check';
import { buildRig, ccdSolver, type ChainJson } from './rig';

const TARGETS = 1000;
const SEED = 1;
const SIDE = 'left';
/** Passes over the batch per solver; the median pass is reported. */
const PASSES = 3;
const CCD_ITERATIONS = [10, 50];
/** The in-wasm per-target timing solves each target until this many µs have passed (the
 *  browser's clock is coarse: 100 µs steps without cross-origin isolation). */
const WASM_MIN_US = 1000;

export interface SolverResult {
  solver: string;
  /** Targets within 1 mm. */
  successRate: number;
  solved: number;
  /** Median over the passes of (batch time / targets), microseconds. */
  usPerSolve: number;
  passesUs: number[];
  medianErrorMm: number;
  meanErrorMm: number;
  maxErrorMm: number;
}

export interface IkBenchResults {
  targets: number;
  seed: number;
  side: string;
  toleranceM: number;
  skeleton: string;
  /** How closely the three.js rig reproduces the core's start pose. */
  rig: { startErrorM: number; angleErrorRad: number; links: number; ccdLinks: number };
  walkreach: SolverResult;
  /** walkreach timed inside wasm (`IkArm.bench_targets`): batch and per-target numbers. */
  walkreachWasm: IkBenchReport;
  ccd: (SolverResult & { iteration: number })[];
  /** Checks of the wasm API's answers and errors (api-check.ts). */
  api: ApiCheck[];
  userAgent: string;
  hardwareConcurrency: number;
}

declare global {
  interface Window {
    __ikBench?: { status: 'running' | 'done' | 'error'; stage: string; results?: IkBenchResults; error?: string };
  }
}

const state: NonNullable<Window['__ikBench']> = { status: 'running', stage: 'loading' };
window.__ikBench = state;

const $ = (id: string): HTMLElement => {
  const el = document.getElementById(id);
  if (!el) throw new Error(`#${id} is missing from ik-bench/index.html`);
  return el;
};

function stage(text: string): Promise<void> {
  state.stage = text;
  $('stage').textContent = text;
  // Let the page paint between stages.
  return new Promise((resolve) => setTimeout(resolve, 0));
}

async function fetchText(path: string): Promise<string> {
  const response = await fetch(new URL(path, document.baseURI));
  if (!response.ok) throw new Error(`${path}: HTTP ${response.status}`);
  return response.text();
}

const median = (values: number[]): number => {
  const s = [...values].sort((a, b) => a - b);
  const m = Math.floor(s.length / 2);
  return s.length % 2 ? s[m]! : (s[m - 1]! + s[m]!) / 2;
};

/** Runs `solve` over every target `PASSES` times; returns the errors (metres) of the last
 *  pass and each pass's time per solve (µs). (A warm-up is one call with its errors unused.) */
function timeBatch(targets: Float64Array, solve: (x: number, y: number, z: number) => number): { errors: number[]; passesUs: number[] } {
  const n = targets.length / 3;
  const errors = new Array<number>(n);
  const passesUs: number[] = [];
  for (let pass = 0; pass < PASSES; pass++) {
    const t0 = performance.now();
    for (let i = 0; i < n; i++) errors[i] = solve(targets[3 * i]!, targets[3 * i + 1]!, targets[3 * i + 2]!);
    passesUs.push(((performance.now() - t0) * 1000) / n);
  }
  return { errors, passesUs };
}

function summarize(solver: string, errors: number[], passesUs: number[], tolerance: number): SolverResult {
  const finite = errors.map((e) => (Number.isFinite(e) ? e : Infinity));
  const solved = finite.filter((e) => e < tolerance).length;
  const mm = finite.map((e) => e * 1000);
  return {
    solver,
    successRate: solved / errors.length,
    solved,
    usPerSolve: median(passesUs),
    passesUs,
    medianErrorMm: median(mm),
    meanErrorMm: mm.reduce((a, b) => a + b, 0) / mm.length,
    maxErrorMm: Math.max(...mm),
  };
}

function render(r: IkBenchResults): void {
  const row = (name: string, s: SolverResult, note: string): string =>
    `<tr><td>${name}</td><td>${(100 * s.successRate).toFixed(1)} % (${s.solved}/${r.targets})</td>` +
    `<td>${s.usPerSolve.toFixed(2)}</td><td>${s.medianErrorMm.toFixed(3)}</td><td>${s.maxErrorMm.toFixed(1)}</td><td>${note}</td></tr>`;
  $('results').innerHTML =
    `<table data-testid="ik-bench-table"><thead><tr><th>solver</th><th>success (hand ≤ 1 mm)</th><th>µs / solve</th>` +
    `<th>median error (mm)</th><th>max error (mm)</th><th></th></tr></thead><tbody>` +
    row('walkreach FABRIK (wasm)', r.walkreach, `in wasm: ${r.walkreachWasm.batch_mean_us.toFixed(2)} µs batch, median ${r.walkreachWasm.median_us.toFixed(2)} µs`) +
    r.ccd.map((c) => row(`three.js CCDIKSolver, iteration ${c.iteration}`, c, '')).join('') +
    `</tbody></table>` +
    `<p>${r.targets} targets (seed ${r.seed}), ${r.side} arm of ${r.skeleton}; the rig reproduces the core's start pose to ` +
    `${(r.rig.startErrorM * 1000).toExponential(1)} mm; ${r.rig.ccdLinks} CCD links. ${r.userAgent}, ${r.hardwareConcurrency} threads.</p>` +
    `<h2>wasm API checks</h2><ul data-testid="ik-bench-api">` +
    r.api.map((c) => `<li>${c.ok ? '✓' : '✗'} ${c.name}${c.detail ? ` — ${c.detail}` : ''}</li>`).join('') +
    `</ul>`;
}

async function run(): Promise<void> {
  await init();
  await stage('loading the skeleton');
  const [asf, amc] = await Promise.all([fetchText('clips/walker.asf'), fetchText('clips/idle.amc')]);
  const arm = IkArm.from_texts('walker.asf', asf, 'idle.amc', amc, 0, SIDE);
  const chain = JSON.parse(arm.chain_json()) as ChainJson;
  const tolerance = chain.tolerance_m;
  const targets = arm.random_targets(TARGETS, SEED);

  await stage('walkreach');
  // A warm-up pass (the browser compiles wasm and JS in tiers: let both reach their
  // optimizing tier), then the timed passes.
  timeBatch(targets, (x, y, z) => arm.solve_error(x, y, z));
  const w = timeBatch(targets, (x, y, z) => arm.solve_error(x, y, z));
  const walkreach = summarize('walkreach', w.errors, w.passesUs, tolerance);
  const walkreachWasm = JSON.parse(arm.bench_targets(targets, WASM_MIN_US)) as IkBenchResults['walkreachWasm'];

  const rig = buildRig(chain);
  const ccd: IkBenchResults['ccd'] = [];
  const effector = new Vector3();
  for (const iteration of CCD_ITERATIONS) {
    await stage(`three.js CCDIKSolver, iteration ${iteration}`);
    const solver = ccdSolver(rig, iteration);
    const solve = (x: number, y: number, z: number): number => {
      rig.reset();
      rig.target.position.set(x, y, z);
      rig.target.updateMatrixWorld(true);
      solver.update();
      return effector.setFromMatrixPosition(rig.effector.matrixWorld).distanceTo(rig.target.position);
    };
    timeBatch(targets, solve);
    const c = timeBatch(targets, solve);
    ccd.push({ ...summarize(`CCDIKSolver ${iteration}`, c.errors, c.passesUs, tolerance), iteration });
  }
  rig.reset();

  await stage('checking the wasm API');
  const api = checkApi(arm, asf, targets, chain.startPoints);

  const results: IkBenchResults = {
    targets: TARGETS,
    seed: SEED,
    side: SIDE,
    toleranceM: tolerance,
    skeleton: 'walker.asf (idle.amc frame 0)',
    rig: {
      startErrorM: rig.startError,
      angleErrorRad: rig.angleError,
      links: rig.links.length,
      ccdLinks: rig.ikFor(1).links.length,
    },
    walkreach,
    walkreachWasm,
    ccd,
    api,
    userAgent: navigator.userAgent,
    hardwareConcurrency: navigator.hardwareConcurrency,
  };
  arm.free();
  render(results);
  state.results = results;
  state.status = 'done';
  await stage('done');
}

run().catch((e: unknown) => {
  state.status = 'error';
  state.error = e instanceof Error ? e.message : String(e);
  $('stage').textContent = `error: ${state.error}`;
});
