/**
 * Plain data types of the walkreach core, as they cross the wasm boundary (docs/wasm-api.md).
 * This file has no runtime code, so the page can import it without pulling in the wasm glue.
 */

// The library's descriptions (`Library.skeleton_info`, `clip_info`, `census`,
// `transition_info`, `add_bvh`, `clip_footprints`) and the graph build's options: generated
// from the core's structs, see rust-core/src/info.rs.
export type {
  BvhReply,
  Census,
  ClipInfo,
  Footprint,
  GraphParamsIn,
  RoleFound,
  RoleJoints,
  RolesReport,
  SkeletonInfo,
  TransitionInfo,
} from './generated/library';
import type { ClipInfo, Footprint, SkeletonInfo } from './generated/library';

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

// The graph report (`Library.graph_json`): generated from the core's structs, see
// rust-core/src/graph/report.rs. Its nodes, edges and transitions: graph-tables.ts.
export type {
  DistanceCell,
  DistanceTerms,
  GraphClip,
  GraphJson,
  GraphOverview,
  GraphParams,
  GraphStats,
  PruneCounts,
  GraphTimings,
} from './generated/graph';
export type { GraphEdge, GraphNode, GraphTableArrays, GraphTransition } from '../graph-tables';

/** Shape of a pair matrix: rows, columns, and frames per row and per column (1 unless a clip
 *  is longer than 4096 frames, when the core min-pools the matrix to at most 1024 a side). */
export type PairShape = [rows: number, cols: number, framesPerRow: number, framesPerCol: number];

/** A local minimum of one pair's D: frame i of A, frame j of B, RMS cm. */
export type PairMinimum = [i: number, j: number, rmsCm: number];

// ---------------------------------------------------------------------------------------------
// The locomotion planner (Library.plan_walk / walk_poses / walk_amc, docs/wasm-api.md)

// The plan reports and options (`Library.plan_walk`): generated from the core's structs, see
// rust-core/src/plan/report.rs and rust-core/src/reach/report.rs.
export type {
  CleanReport,
  Ending,
  Guarantee,
  Hand,
  PlanTimings,
  ReachCandidate,
  ReachParamsIn,
  ReachPlan,
  ReachResult,
  ReachStatus,
  ReachTraceStep,
  SceneClip,
  SceneClipKind,
  SceneFile,
  SceneGraph,
  ScenePiece,
  SceneSummary,
  SceneTask,
  SceneTaskPlan,
  SceneTaskReach,
  SearchStats,
  Side,
  Skate,
  TraceKind,
  TraceSummary,
  HorizonSummary,
  WalkEdge,
  WalkParamsIn,
  WalkReport,
} from './generated/plan';
import type { ReachPlan, WalkReport } from './generated/plan';

/** `Library.plan_walk` parsed, with the walk's footprints added by the core boundary (from
 *  `walk_footprints`); `reach` is there for a walk-and-reach. */
export type WalkPlan = WalkReport & {
  footprints: Footprint[];
  reach?: ReachPlan;
};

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
