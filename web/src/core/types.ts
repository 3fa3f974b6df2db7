/**
 * Plain data types of the walkreach core, as they cross the wasm boundary (docs/wasm-api.md).
 * This file has no runtime code, so the page can import it without pulling in the wasm glue.
 */

/** `Library.skeleton_info` parsed. Lengths are in metres. */
export interface SkeletonInfo {
  name: string;
  /** The ASF file it came from. */
  file: string;
  /** Joint names: "root", then the ASF's bones in file order. */
  joints: string[];
  /** Parent joint index of each joint; -1 for the root. Parents come before children. */
  parents: number[];
  /** Length of the bone that ends at each joint, in metres (0 for the root). */
  lengths: number[];
}

/** `Library.census` parsed: what the core holds now. */
export interface Census {
  skeletons: number;
  clips: number;
}

/** `Library.clip_info` parsed. */
export interface ClipInfo {
  name: string;
  /** The AMC file it came from. */
  file: string;
  /** The core id of the skeleton it was parsed against. */
  skeleton: number;
  frames: number;
  fps: number;
  /** Seconds. */
  duration: number;
}

/**
 * A clip's poses, `Library.clip_pose_buffer`: frames × joints × 7 floats.
 *
 * For frame `f` and joint `j`, at offset `(f * joints + j) * 7`:
 * world position x, y, z (metres, Y up), then the world rotation quaternion x, y, z, w of the
 * bone that ends at that joint. Joint order as `SkeletonInfo.joints`.
 */
export type PoseBuffer = Float32Array;

/** Floats per joint per frame in a `PoseBuffer`. */
export const POSE_STRIDE = 7;

// ---------------------------------------------------------------------------------------------
// The motion graph (Library.build_graph / set_threshold / graph_json, docs/wasm-api.md)

/** Options of a graph build. Everything is optional on the core's side; the page sends all. */
export interface GraphParamsIn {
  /** Working rate in fps: clips are resampled to it before anything else. */
  fps: number;
  /** Window k in frames at the working rate (Kovar: about 1/3 s). */
  window: number;
  /** Transition threshold, RMS cm. */
  threshold_cm: number;
  /** One weight per joint, in `SkeletonInfo.joints` order (root first); null = all 1. */
  weights: number[] | null;
  /** Where `threshold_cm` keeps under a fifth of the frames, build at the smallest threshold
   *  that keeps half instead (`GraphJson.threshold_note` says so). */
  auto_threshold?: boolean;
}

// The graph report (`Library.graph_json`): generated from the core's structs, see
// rust-core/src/graph/report.rs.
export type {
  GraphClip,
  GraphEdge,
  GraphJson,
  GraphNode,
  GraphOverview,
  GraphParams,
  GraphStats,
  GraphTimings,
  GraphTransition,
} from './generated/graph';

/** Shape of a pair matrix: rows, columns, and frames per row and per column (1 unless a clip
 *  is longer than 4096 frames, when the core min-pools the matrix to at most 1024 a side). */
export type PairShape = [rows: number, cols: number, framesPerRow: number, framesPerCol: number];

/** A local minimum of one pair's D: frame i of A, frame j of B, RMS cm. */
export type PairMinimum = [i: number, j: number, rmsCm: number];

/** `Library.transition_info` parsed: where the blend lies in the transition's pose buffer. */
export interface TransitionInfo {
  fps: number;
  frames: number;
  /** First blended frame of the buffer; frames before it are the source clip. */
  blend_start: number;
  /** One past the last blended frame; frames from it on are the target clip. */
  blend_end: number;
  rms_cm: number;
  from: number;
  to: number;
  i: number;
  j: number;
}

// ---------------------------------------------------------------------------------------------
// The locomotion planner (Library.plan_walk / walk_poses / walk_amc, docs/wasm-api.md)

/** Options of a plan; every field is optional (the core's defaults: 2 s horizon, 1 s commit,
 *  2 000 000 expansions, 10 000 ms). */
export interface WalkParamsIn {
  /** How far each branch-and-bound search looks ahead (s). */
  horizon_s?: number;
  /** How much of each search's best walk is kept before searching again (s). */
  commit_s?: number;
  /** Cap on expansions over the whole plan. */
  max_expansions?: number;
  /** Cap on time over the whole plan (ms). */
  max_ms?: number;
  /** Pace floor (m/s): the compared path point moves at least this fast (default 0.5). */
  min_speed?: number;
  /** Exact branch and bound: the best walk of every horizon (default: within the tolerance). */
  exact?: boolean;
  /** How much worse than each horizon's best walk the search may settle for (cm of mean
   *  deviation over the horizon; default 0.5). */
  tolerance_cm?: number;
  /** In the default search, a task of a horizon stops after this many expansions and ends its
   *  horizon, with a weaker guarantee that is stated (0: no cap; default 5000). */
  task_cap?: number;
  /** Hold the feet where they land (footskate cleanup; default true). */
  plant_feet?: boolean;
  /** End standing at the path's end where the library can stand (default true). */
  arrive?: boolean;
  /** Walk, then reach this target (the path may then be empty: a direct approach). */
  reach?: ReachParamsIn;
  /** Workers that plan a plain walk (the core worker and its helpers; 0 or absent: one per
   *  core the browser reports but one, at least 1 and at most 8). The walk is the same for any number. Read by the
   *  core worker, not the core. */
  workers?: number;
}

export interface ReachParamsIn {
  /** x, y, z in metres (y up, the floor at 0). */
  target: [number, number, number];
  hand: 'left' | 'right' | 'auto';
  give_back?: boolean;
}

/** One placement FABRIK was tried at: the end of a branch of the locomotion search. */
export interface ReachCandidate {
  /** Frame of the planned walk, or null for a branch the search left. */
  frame: number | null;
  side: 'Left' | 'Right';
  root: [number, number, number];
  status: 'Converged' | 'Unreachable' | 'Stalled' | 'Capped' | 'InvalidTarget';
  error_m: number;
  iterations: number;
  /** How far the solution turns the thorax from the placement's pose (degrees). */
  lean_deg: number;
  /** Whether the placement counts: converged, leaning at most the core's limit (30°). */
  accepted: boolean;
}

/** The `reach` part of a walk-and-reach plan (`Library.plan_walk` with `reach`). */
export interface ReachPlan {
  result: 'Reached' | 'OutOfReach' | 'Failed';
  message: string;
  target: [number, number, number];
  /** The approach walked (the path, or the direct approach), x/z pairs. */
  path: [number, number][];
  /** Walk frame of the placement (the motion's frames up to it are the walk). */
  placement: number | null;
  walk_frames: number;
  hold_from: number;
  hold_to: number;
  hand: 'Left' | 'Right' | null;
  status: ReachCandidate['status'] | null;
  iterations: number | null;
  error_mm: number | null;
  /** Joint indices of the arm chain, root first, and their solved world positions. */
  chain_joints: number[] | null;
  chain: [number, number, number][] | null;
  /** Placements tried (one per hand and 2 cm of floor; converged ones shown over failed). */
  candidates: ReachCandidate[];
  /** FABRIK solves at placements, during the search and after. */
  tried: number;
  /** Σd of each chain tried (m). */
  reach_m: ['Left' | 'Right', number][];
  /** FABRIK after the search (at the placement, and a fallback's), ms; the search's own
   *  solves are part of the walk's stats.ms. */
  ik_ms: number;
  /** FABRIK at the placement, pass by pass (the teaching view): the chain's nine points after
   *  the start, each forward and each backward pass, and any least-squares finishing step. */
  trace: ReachTraceStep[];
}

export interface ReachTraceStep {
  /** "start", "backward 1 (arm alone)", "forward 2", "backward 2", …, "least squares 1", … */
  label: string;
  kind: 'Start' | 'Forward' | 'Backward' | 'Best' | 'LeastSquares';
  iteration: number;
  error_mm: number;
  points: [number, number, number][];
}

/** One graph edge of the planned walk. `clip`, `from`, `to` index `GraphJson.clips`; frames at
 *  the working rate. */
export type WalkEdge =
  | { kind: 'clip'; clip: number; start: number; end: number }
  | { kind: 'transition'; transition: number; from: number; i: number; to: number; j: number; rms_cm: number };

/** `Library.plan_walk` parsed. */
/** Where a foot was planted (walkreach::quality): its heel and toe tip on the floor (x, z) at
 *  the plant's middle frame, and the frames it stands. */
export interface Footprint {
  left: boolean;
  frames: { start: number; end: number };
  heel: [number, number];
  toe: [number, number];
}

export interface WalkPlan {
  /** The walk's footprints (added by the core boundary from `walk_footprints`). */
  footprints: Footprint[];
  /** Present for a walk-and-reach. */
  reach?: ReachPlan;
  edges: WalkEdge[];
  /** f(w) = Σ g(w, e): the summed floor distance (m) between the walk's root and the path. */
  f: number;
  mean_deviation_cm: number;
  max_deviation_cm: number;
  /** The same over the frames compared with the path's last 2 m. */
  end_mean_deviation_cm: number;
  end_max_deviation_cm: number;
  /** Floor distance the walk's root travels (m). */
  arc_length_m: number;
  /** Length of the target path (m). */
  path_length_m: number;
  /** Frames of the walk, at `fps` (the graph's working rate). */
  frames: number;
  fps: number;
  stats: {
    /** Walks extended by one edge. */
    expanded: number;
    /** Walks abandoned because their f reached the best complete walk's. */
    cut: number;
    /** Horizon searches whose first part was committed. */
    committed_steps: number;
    /** Time of the search, measured by the core in the worker. */
    ms: number;
    /** Threads the search ran on (1 in the page: the wasm build plans on its worker's thread). */
    threads: number;
    /** The search's tolerance (both 0: exact), its task cap (0: none), and the horizons that
     *  stopped at the cap with the largest gap the search could prove among them (cm). */
    guarantee: {
      tolerance_cm: number;
      tolerance_share: number;
      task_cap: number;
      capped: number;
      capped_cm: number;
    };
  };
  /** The guarantee in words, e.g. "exact: each horizon's walk is the best walk of that horizon". */
  guarantee: string;
  /** Time to make the search's tables (ms), on the first plan after a graph build; else null. */
  tables_ms: number | null;
  /** E.g. "search capped (…): the walk is the best found so far". */
  notes: string[];
  /** How much the feet of the motion shown skate, and of the walk as the graph plays it (the
   *  same when the feet are not held); null on a skeleton without feet. */
  skate: Skate | null;
  raw_skate: Skate | null;
  /** What the footskate cleanup did; null when it did not run. */
  cleanup: { max_offset_m: number; max_root_drop_m: number; limited: number; short: number } | null;
  /** How the motion ends (walkreach::plan::Ending); null for a walk-and-reach. */
  ending: Ending | null;
  /** Frames of the motion shown: a walk that ends at a double support ends a few frames
   *  before or after `frames`, where it reaches the path's end. */
  motion_frames: number;
}

/** How a planned walk's motion ends (walkreach::plan::Ending). */
export type Ending =
  /** Standing at the path's end, facing `turned_deg` from the way it ends; the walk's last
   *  `settle_s` were shifted `moved_m` onto the end. */
  | { kind: 'standing'; moved_m: number; turned_deg: number; settle_s: number }
  /** At the double support nearest where the walk reaches the path's end, `shift` frames
   *  after it (before it if negative). */
  | { kind: 'double_support'; shift: number }
  /** At the walk-and-reach's placement. */
  | { kind: 'goal' }
  /** Where the walk reaches the path's end (no double support near it). */
  | { kind: 'path_end' };

/** Foot skating (walkreach::quality::Skate). */
export interface Skate {
  /** Weighted contact speed (Zhang et al. 2018), cm/s. */
  contact_speed_cm_s: number;
  /** Share of frames in which a foot on the floor slides (0 … 1). */
  sliding_share: number;
  frames: number;
}

/** A BVH file read: its skeleton (new, or an earlier file's), its clip, the length unit used
 *  and why, and what the conversion approximated (in words). */
export interface BvhAdded {
  skeleton: { id: number; info: SkeletonInfo; isNew: boolean };
  clip: { id: number; info: ClipInfo; poses: PoseBuffer; footprints: Footprint[] };
  units: string;
  unitsReason: string;
  warnings: string[];
}

/** The file a planned walk is written as. */
export type WalkFormat = 'amc' | 'bvh';
