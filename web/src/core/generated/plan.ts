// Generated from rust-core/src/plan/report.rs, rust-core/src/reach/report.rs and rust-core/src/scene/ by ts-rs: do not edit. To rewrite it:
// WALKREACH_WRITE_TS=1 cargo test -p walkreach --test ts_types

import type { GraphParamsIn } from './library';

export type WalkReport = { edges: Array<WalkEdge>, 
/**
 * f(w) = Σ g(w, e): the summed floor distance (m) between the walk's root and the path.
 */
f: number, mean_deviation_cm: number, max_deviation_cm: number, 
/**
 * The same over the frames compared with the path's last 2 m.
 */
end_mean_deviation_cm: number, end_max_deviation_cm: number, 
/**
 * Floor distance the walk's root travels (m).
 */
arc_length_m: number, 
/**
 * Length of the target path (m).
 */
path_length_m: number, 
/**
 * Frames of the walk up to where it reaches the path's end, at `fps` (the working rate).
 */
frames: number, fps: number, stats: SearchStats, 
/**
 * The guarantee in words, e.g. "exact: each horizon's walk is the best walk of that
 * horizon".
 */
guarantee: string, timings_ms: PlanTimings, 
/**
 * E.g. "search capped (…): the walk is the best found so far".
 */
notes: Array<string>, 
/**
 * How much the feet of the motion shown skate, and of the walk as the graph plays it (the
 * same when the feet are not held); null on a skeleton without feet or for a
 * walk-and-reach.
 */
skate: Skate | null, raw_skate: Skate | null, 
/**
 * What the footskate cleanup did; null when it did not run.
 */
cleanup: CleanReport | null, 
/**
 * How the motion ends; null for a walk-and-reach (its reach says).
 */
ending: Ending | null, 
/**
 * Frames of the motion shown: a walk that ends at a double support ends a few frames
 * before or after `frames`, where it reaches the path's end.
 */
motion_frames: number, };

export type WalkEdge = { "kind": "clip", clip: number, clip_name: string, start: number, end: number, } | { "kind": "transition", 
/**
 * Index in the graph's transitions.
 */
transition: number, from: number, from_name: string, i: number, to: number, to_name: string, j: number, rms_cm: number, };

export type PlanTimings = { graph: number | null, tables: number | null, plan: number, };

export type SearchStats = { 
/**
 * Walks extended by one edge (children evaluated).
 */
expanded: number, 
/**
 * Walks abandoned because their f, plus the bound on what must follow, reached the cut
 * line.
 */
cut: number, 
/**
 * Horizon searches whose prefix was committed.
 */
committed_steps: number, ms: number, 
/**
 * Threads the search ran on.
 */
threads: number, guarantee: Guarantee, };

export type Guarantee = { tolerance_cm: number, tolerance_share: number, 
/**
 * The task cap (expansions; 0: none).
 */
task_cap: number, 
/**
 * Horizons that stopped at the task cap, and the largest gap among them (cm of mean
 * deviation over the horizon).
 */
capped: number, capped_cm: number, };

export type Skate = { 
/**
 * Weighted contact speed, cm/s.
 */
contact_speed_cm_s: number, 
/**
 * Share of the measured frames in which a foot on the floor slides (0 … 1).
 */
sliding_share: number, 
/**
 * Frames measured (the motion's frames less one).
 */
frames: number, };

export type CleanReport = { 
/**
 * Largest horizontal offset a foot was moved by (m).
 */
max_offset_m: number, 
/**
 * Largest lowering of the root (m).
 */
max_root_drop_m: number, 
/**
 * Leg solves (a frame's leg) where a dof was held at its limit.
 */
limited: number, 
/**
 * Leg solves whose target was beyond the straightened leg after the root lowering.
 */
short: number, };

export type Ending = { "kind": "standing", moved_m: number, turned_deg: number, settle_s: number, } | { "kind": "double_support", shift: number, } | { "kind": "goal" } | { "kind": "path_end" };

export type ReachPlan = { result: ReachResult, message: string, 
/**
 * x, y, z in metres.
 */
target: [number, number, number], 
/**
 * The approach walked (the path, or the direct approach), x/z pairs.
 */
path: Array<[number, number]>, 
/**
 * Walk frame of the placement (the motion's frames up to it are the walk).
 */
placement: number | null, 
/**
 * The placement's time (s) and the root's world position there.
 */
placement_s: number | null, placement_root: [number, number, number] | null, 
/**
 * Frames of the motion: the walk up to the placement is [0, walk_frames); the reach starts
 * at `reach_from` (the head turns first), the hand is on the target over
 * [hold_from, hold_to).
 */
walk_frames: number, reach_from: number, hold_from: number, hold_to: number, hand: Side | null, status: ReachStatus | null, iterations: number | null, error_mm: number | null, 
/**
 * The hand's solved world position.
 */
hand_position: [number, number, number] | null, 
/**
 * Joint indices of the arm chain, root first, and their solved world positions.
 */
chain_joints: Array<number> | null, chain: Array<[number, number, number]> | null, 
/**
 * Placements tried (one per hand and 2 cm of floor; converged ones shown over failed).
 */
candidates: Array<ReachCandidate>, 
/**
 * FABRIK solves at placements, during the search and after.
 */
tried: number, 
/**
 * Σd of each chain tried (m).
 */
reach_m: Array<[Side, number]>, 
/**
 * FABRIK after the search (at the placement, and a fallback's), ms; the search's own
 * solves are part of the walk's `stats.ms`.
 */
ik_ms: number, 
/**
 * Whether the legs walk on while the hand reaches.
 */
on_the_move: boolean, 
/**
 * How far the reach turns the thorax from the walk's pose at the placement (degrees).
 */
lean_deg: number, 
/**
 * FABRIK at the placement, pass by pass (the teaching view): the chain's nine points after
 * the start, each forward and each backward pass, and any least-squares finishing step.
 */
trace: Array<ReachTraceStep>, };

export type ReachTraceStep = { 
/**
 * "start", "backward 1 (arm alone)", "forward 2", "backward 2", …, "least squares 1", …
 */
label: string, kind: TraceKind, iteration: number, error_mm: number, points: Array<[number, number, number]>, 
/**
 * The shoulder's cone and the elbow's hinge at this step's pose (null after a forward
 * pass, whose points are no pose).
 */
constraints: StepConstraints | null, };

export type StepConstraints = { 
/**
 * Null when the upper arm's limits give no cone.
 */
shoulder: ShoulderConeStep | null, elbow: ElbowHingeStep, };

export type ShoulderConeStep = { axis: [number, number, number], 
/**
 * The boundary, evenly round from the first semi-axis.
 */
boundary: Array<[number, number, number]>, 
/**
 * Toward +t1, −t1, +t2, −t2.
 */
semi_axes_deg: [number, number, number, number], 
/**
 * Whether the solve holds the humerus to it.
 */
active: boolean, humerus: [number, number, number], 
/**
 * Outside the boundary by this much (negative: inside).
 */
excess_deg: number, };

export type ElbowHingeStep = { axis: [number, number, number], 
/**
 * The range; null where the file gives no limit.
 */
lo_deg: number | null, hi_deg: number | null, angle_deg: number, 
/**
 * The forearm's direction swung over the range (a whole turn where it is open).
 */
arc: Array<[number, number, number]>, forearm: [number, number, number], };

export type ReachCandidate = { 
/**
 * Frame of the planned walk, for placements on it (the chosen one, and every frame tried
 * when reaching on the move); `None` for the ends of branches the search left.
 */
frame: number | null, side: Side, 
/**
 * The chain root's world position there.
 */
root: [number, number, number], status: ReachStatus, error_m: number, iterations: number, 
/**
 * How far the solution turns the thorax from the placement's pose (degrees).
 */
lean_deg: number, 
/**
 * Whether the placement counts: converged, leaning at most [`LEAN_MAX_DEG`].
 */
accepted: boolean, };

export type ReachResult = "Reached" | "OutOfReach" | "Failed";

export type ReachStatus = "Converged" | "Unreachable" | "Stalled" | "Capped" | "InvalidTarget";

export type Side = "Left" | "Right";

export type TraceKind = "Start" | "Forward" | "Backward" | "Best" | "LeastSquares";

export type WalkParamsIn = { 
/**
 * How far each branch-and-bound search looks ahead (s; default 2, 4 for a reach).
 */
horizon_s?: number, 
/**
 * How much of each search's best walk is kept before searching again (s; default 1).
 */
commit_s?: number, 
/**
 * Cap on expansions over the whole plan.
 */
max_expansions?: number, 
/**
 * Cap on time over the whole plan (ms).
 */
max_ms?: number, 
/**
 * Pace floor (m/s): the compared path point moves at least this fast (default 0.5).
 */
min_speed?: number, 
/**
 * Exact branch and bound: the best walk of every horizon (default: within the tolerance).
 */
exact?: boolean, 
/**
 * How much worse than each horizon's best walk the search may settle for (cm of mean
 * deviation over the horizon; default 0.5).
 */
tolerance_cm?: number, 
/**
 * In the default search, a task of a horizon stops after this many expansions and ends
 * its horizon, with a weaker guarantee that is stated (0: no cap; default 5000).
 */
task_cap?: number, 
/**
 * Hold the feet where they land (footskate cleanup; default true).
 */
plant_feet?: boolean, 
/**
 * End standing at the path's end where the library can stand (default true).
 */
arrive?: boolean, 
/**
 * Walk, then reach this target (the path may then be empty: a direct approach).
 */
reach?: ReachParamsIn, 
/**
 * Workers that plan a plain walk (read by the page's core worker, not the core: the walk
 * is the same for any number; 0 or absent: one per core the browser reports but one, 1 to
 * 8).
 */
workers?: number, 
/**
 * Record the search, each horizon up to this many walks (the step-through's trace; 0 or
 * absent: not recorded).
 */
trace_walks?: number, };

export type ReachParamsIn = { 
/**
 * x, y, z in metres (y up, the floor at 0).
 */
target: [number, number, number], hand: Hand, 
/**
 * Give the hand back to rest after the hold.
 */
give_back?: boolean, };

export type Hand = "left" | "right" | "auto";

export type TraceSummary = { 
/**
 * Walks each horizon records at most.
 */
cap: number, 
/**
 * The plan's walk (its edges) and its counts, as the search reported them.
 */
edges: Array<number>, expanded: number, cut: number, exact: boolean, horizons: Array<HorizonSummary>, };

export type HorizonSummary = { search: number, frames: number, root_frames: number, base: number, edges_before: number, committed: Array<number>, walk: Array<number>, f: number | null, expanded: number, cut: number, tasks: number, line: number | null, 
/**
 * Why it ended: "searched", "settled" (with `tasks_left` cut by the line), "task cap" or
 * "budget".
 */
end: string, tasks_left: number, 
/**
 * What its log holds.
 */
events: number, walks: number, complete: boolean, };

export type SceneSummary = { fps: number, frames: number, seconds: number, motion_digest: string, tasks: Array<SceneTaskPlan>, 
/**
 * How much the feet of the motion skate, and of the motion as the graph plays it (the
 * same where the feet are not held); null on a skeleton without feet. As a plain walk's
 * report (`plan::WalkReport`).
 */
skate: Skate | null, raw_skate: Skate | null, 
/**
 * What the footskate cleanup did; null where the feet are not held (not asked, or not
 * kept under a reach on the move: its notes say why).
 */
cleanup: CleanReport | null, };

export type SceneTaskPlan = { kind: string, 
/**
 * The frames of the scene's motion that are this task's: [from, to).
 */
from: number, to: number, 
/**
 * The graph's edges its walk plays (a reach's walk up to its placement).
 */
edges: Array<number>, 
/**
 * Its search's numbers (none for a stand).
 */
stats: SearchStats | null, 
/**
 * How well its walk followed its path (none for a stand).
 */
mean_deviation_cm: number | null, max_deviation_cm: number | null, 
/**
 * A reach's outcome.
 */
reach: SceneTaskReach | null, notes: Array<string>, 
/**
 * What the task's frames play, in order: one piece per motion-graph edge its walk plays
 * (a clip's frames, or a transition's blend), and a reach's own frames as one last piece.
 * The pieces tile [from, to) exactly, for the page's timeline.
 */
pieces: Array<ScenePiece>, };

export type SceneTaskReach = { result: ReachResult, hand: Side | null, 
/**
 * The hand's distance from the target when it holds it (mm).
 */
error_mm: number | null, };

export type ScenePiece = { kind: ScenePieceKind, 
/**
 * In words: the clip's name, "A → B" for a transition from clip A to clip B, or
 * "reach (right hand)".
 */
label: string, from: number, to: number, 
/**
 * A clip piece's clip: its index among the graph's clips (`Analysis::clips`).
 */
clip: number | null, 
/**
 * A clip piece's frames of its clip, [start, end) at the working rate: the run of the
 * graph's clip edges it plays (the graph cuts a clip into an edge between each pair of
 * transition points, so one stretch of a clip is often many edges, one piece).
 */
source: [number, number] | null, 
/**
 * A transition piece's transition: its index into `MotionGraph::transitions`.
 */
transition: number | null, };

export type ScenePieceKind = "clip" | "transition" | "reach";

export type SceneFile = { 
/**
 * [`FORMAT`]: a JSON file that is not a scene is told apart from an old scene.
 */
format: string, 
/**
 * The version that wrote it (1 …); a newer file than this build reads is refused in words.
 */
version: number, 
/**
 * Held while read to ten times [`MAX_TASKS`] (a huge list stops there); the exact limit
 * is checked after, in words.
 */
tasks: Array<SceneTask>, 
/**
 * The graph the scene was planned on (version 2 on; absent: not said).
 */
graph?: SceneGraph, 
/**
 * The clip files the graph was built from (version 2 on; absent: not said). Held while
 * read to ten times [`MAX_CLIPS`], the exact limit checked after.
 */
clips?: Array<SceneClip>, };

export type SceneTask = { "walk": { path: Array<[number, number]>, } } | { "reach": { target: [number, number, number], hand: Hand, path: Array<[number, number]> | null, } } | { "stand": { seconds: number, } };

export type SceneGraph = { 
/**
 * The names of the clips the graph was built on, in order, as the page names them (a
 * clip file's name without its extension: `16_15` for `16_15.amc`).
 */
clips: Array<string>, 
/**
 * The build's settings (the core's defaults where a field is absent).
 */
options: GraphParamsIn, };

export type SceneClip = { 
/**
 * The file's name (`16_15.amc`), unique in the list.
 */
name: string, kind: SceneClipKind, 
/**
 * The SHA-256 of the file's text as UTF-8: 64 lowercase hex digits ([`sha256_hex`]).
 */
sha256: string, 
/**
 * An AMC's capture rate (fps), where it is not the reader's default.
 */
fps?: number, 
/**
 * A BVH's length unit: `cm`, `m`, `in` or `cmu` (absent: guessed from its height).
 */
units?: string, 
/**
 * An AMC's skeleton: the name of an ASF in the list (absent: the list's only ASF).
 */
skeleton?: string, 
/**
 * The file's whole text, where the scene carries it (a user's own clips); absent, the
 * clip is only referenced (the default library's), and whoever opens the scene gives it.
 */
embedded?: string, };

export type SceneClipKind = "asf" | "amc" | "bvh";
