/**
 * Checks of the `IkArm` wasm API in the browser (the page reports them; the benchmark test
 * asserts them): the answer shapes of `solve` and `trace`, the trace's invariants, and that
 * bad input gives a status or a thrown Error with a message, never a trap.
 */
import type { IkSolve } from '../core/generated/ik';
import { IkArm } from '../wasm/pkg/walkreach_wasm.js';

export interface ApiCheck {
  name: string;
  ok: boolean;
  detail: string;
}

type V3 = [number, number, number];

/** `solve` and `trace` answer this (generated from rust-core/src/ik/report.rs). */
type SolveJson = IkSolve;
type TraceJson = IkSolve & { steps: NonNullable<IkSolve['steps']> };

const dist = (a: V3, b: V3): number => Math.hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);

function throwsMessage(f: () => unknown): string | null {
  try {
    f();
    return null;
  } catch (e) {
    return e instanceof Error ? e.message : String(e);
  }
}

/** `start`: the chain's start points (`chain_json().startPoints`). */
export function checkApi(arm: IkArm, asfText: string, targets: Float64Array, start: V3[]): ApiCheck[] {
  const checks: ApiCheck[] = [];
  const check = (name: string, ok: boolean, detail = ''): void => {
    checks.push({ name, ok, detail });
  };

  // solve: the shape, the hand where the error says.
  const t: V3 = [targets[0]!, targets[1]!, targets[2]!];
  const s = JSON.parse(arm.solve(...t)) as SolveJson;
  check(
    'solve answers status, nine points and eight bones',
    s.status === 'converged' && s.success && s.points.length === 9 && s.bones?.length === 8 &&
      s.bones.every((b) => b.local.length === 4 && b.global.length === 4),
    `status ${s.status}, ${s.points.length} points, ${s.bones?.length} bones`,
  );
  check('solve: the hand is errorM from the target', Math.abs(dist(s.points[8]!, t) - (s.errorM ?? NaN)) < 1e-12);
  check('solve_error agrees with solve', arm.solve_error(...t) === s.errorM);
  const pts = arm.points();
  check('points() is the last solve\'s chain', pts.length === 27 && s.points.every((p, k) => dist(p, [pts[3 * k]!, pts[3 * k + 1]!, pts[3 * k + 2]!]) === 0));

  // trace: first the start, last the solution; forward passes put the hand on the target,
  // backward passes the root back in place.
  let traced = 0;
  let forward = 0;
  let ok = true;
  let why = '';
  for (let i = 0; i < 200; i++) {
    const target: V3 = [targets[3 * i]!, targets[3 * i + 1]!, targets[3 * i + 2]!];
    const tr = JSON.parse(arm.trace(...target)) as TraceJson;
    const sol = JSON.parse(arm.solve(...target)) as SolveJson;
    const first = tr.steps[0]!;
    const last = tr.steps[tr.steps.length - 1]!;
    const same = (a: V3[], b: V3[]): boolean => a.every((p, k) => dist(p, b[k]!) === 0);
    if (first.kind !== 'start' || !same(first.points, start)) [ok, why] = [false, `target ${i}: first step`];
    if (!same(last.points, sol.points) || tr.status !== sol.status) [ok, why] = [false, `target ${i}: last step`];
    for (const step of tr.steps) {
      if (step.kind === 'forward') {
        forward++;
        if (dist(step.points[8]!, target) > 1e-12) [ok, why] = [false, `target ${i}: ${step.label}`];
      }
      if (step.kind === 'backward' && dist(step.points[0]!, start[0]!) !== 0) [ok, why] = [false, `target ${i}: ${step.label}`];
    }
    if (tr.steps.filter((x) => x.kind === 'backward').length !== tr.iterations) [ok, why] = [false, `target ${i}: passes`];
    traced++;
  }
  check('trace: start first, solution last, forward on the target, backward at the root', ok && forward > 0, why || `${traced} traces, ${forward} forward passes`);

  // Bad input: a status, or an Error with a message.
  const nan = JSON.parse(arm.solve(NaN, 0, 0)) as SolveJson;
  check('a NaN target is the status invalid-target', nan.status === 'invalid-target' && !nan.success && nan.errorM === null);
  check('solve_error of an infinite target is NaN', Number.isNaN(arm.solve_error(Infinity, 0, 0)));
  const bad: [string, () => unknown, RegExp][] = [
    ['an unknown option', () => arm.set_options('{"tolerance": 1}'), /unknown field `tolerance`/],
    ['a bad option value', () => arm.set_options('{"tolerance_m": -1}'), /tolerance_m must be/],
    ['targets not in threes', () => arm.bench_targets(new Float64Array(4), 0), /multiple of 3/],
    ['too many targets', () => arm.random_targets(4_000_000_000, 1), /more than 1000000/],
    ['a bad side', () => IkArm.from_values('walker.asf', asfText, new Float64Array(0), 'middle'), /side must be/],
    ['a pose of the wrong length', () => IkArm.from_values('walker.asf', asfText, new Float64Array(3), 'left'), /channels/],
    ['a broken ASF', () => IkArm.from_values('bad.asf', ':bonedata\n  begin\n  nonsense', new Float64Array(0), 'left'), /bad\.asf/],
  ];
  for (const [name, f, want] of bad) {
    const message = throwsMessage(f);
    check(`${name} throws a message`, message !== null && want.test(message), message ?? 'did not throw');
  }
  // Options round trip; the default answer is unchanged afterwards.
  arm.set_options('{"polish_steps": 0}');
  const noFinish = JSON.parse(arm.options()) as { polish_steps: number };
  arm.set_options('{"polish_steps": 20}');
  check('set_options changes options', noFinish.polish_steps === 0 && (JSON.parse(arm.options()) as { polish_steps: number }).polish_steps === 20);
  check('after the checks the arm answers as before', arm.solve_error(...t) === s.errorM);
  const rest = IkArm.from_values('walker.asf', asfText, new Float64Array(0), 'right');
  check('from_values: the rest pose of the right arm', rest.reach() > 0 && JSON.parse(rest.solve(...t)).points.length === 9);
  rest.free();
  return checks;
}
