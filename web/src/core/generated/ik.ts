// Generated from rust-core/src/ik/report.rs by ts-rs: do not edit. To rewrite it:
// WALKREACH_WRITE_TS=1 cargo test -p walkreach --test ts_types

export type IkSolve = { status: IkStatus, success: boolean, iterations: number, polishSteps: number, 
/**
 * |hand − target| (m); null for an invalid target.
 */
errorM: number | null, target: [number, number, number], points: Array<[number, number, number]>, bones?: Array<IkBone>, 
/**
 * The traced solve's steps: the start, each forward and backward pass, the best pose
 * when the last pass was not it, each least-squares step; the last is the solution.
 */
steps?: Array<IkStep>, };

export type IkStep = { kind: IkStepKind, iteration: number, 
/**
 * "start", "backward 1 (arm alone)", "forward 2", …, "least squares 1", …
 */
label: string, errorM: number | null, points: Array<[number, number, number]>, };

export type IkBone = { name: string, bone: number, 
/**
 * Local and global rotations, x y z w.
 */
local: [number, number, number, number], global: [number, number, number, number], 
/**
 * Values in the bone's dof order, radians (as an AMC holds them).
 */
amc: Array<number>, };

export type IkStatus = "converged" | "unreachable" | "stalled" | "capped" | "invalid-target";

export type IkStepKind = "start" | "forward" | "backward" | "best" | "least-squares";

export type ChainJson = { side: "left" | "right", reach: number, rootPosition: [number, number, number], rootRotation: [number, number, number, number], startPoints: Array<[number, number, number]>, links: Array<ChainLink>, tolerance_m: number, };

export type ChainLink = { name: string, bone: number, length: number, 
/**
 * In the global rest frame.
 */
direction: [number, number, number], 
/**
 * The ASF axis frame C, x y z w.
 */
axis: [number, number, number, number], 
/**
 * The rotation dofs in the bone's order.
 */
dofs: Array<"rx" | "ry" | "rz">, 
/**
 * The ranges the solver holds each dof to, with these options (radians).
 */
lo: Array<number>, hi: Array<number>, startAngles: Array<number>, startLocal: [number, number, number, number], 
/**
 * Whether the solver turns it (the wrist and hand keep their start).
 */
solved: boolean, };

export type IkOptionsJson = { tolerance_m?: number, max_iterations?: number, stall_fraction?: number, stall_iterations?: number, spine_cap_deg?: number, clavicle_cap_deg?: number, shoulder_cone?: boolean, spine?: SpineName, widen_limits_to_start?: boolean, polish_steps?: number, crawl_fraction?: number, };

export type SpineName = "coherent" | "per-bone";

export type IkBenchReport = { solves: number, 
/**
 * Median, mean and 99th-percentile wall time of one [`ArmChain::solve`], microseconds,
 * over the targets (each target's time: its solves repeated back to back until the
 * clock has advanced by the minimum asked for, divided by their number).
 */
median_us: number, mean_us: number, p99_us: number, 
/**
 * Solves run for those per-target times (one a target with no minimum).
 */
timed_solves: number, 
/**
 * The first pass over all targets, timed as one batch, divided by the solves: the
 * number a caller looping over the targets sees (microseconds).
 */
batch_mean_us: number, 
/**
 * Fraction of solves that converged within the tolerance.
 */
success_rate: number, median_iterations: number, 
/**
 * Largest error among the converged solves, metres.
 */
max_converged_error_m: number, };
