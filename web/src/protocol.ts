/**
 * Messages between the page (main thread) and the core worker (web/src/worker.ts).
 *
 * The worker owns the one wasm instance and its one `Library`. The page sends whole batches
 * ("these skeletons, then these clips") and gets whole results back; nothing crosses the
 * boundary per joint or per frame. Pose buffers come back as transferred `Float32Array`s, so
 * after a reply the worker no longer holds them.
 *
 * A batch is all-or-nothing for the page: if any file in it fails to parse, the reply is one
 * `error` and the page adds none of the batch. (The core's `Library` has no removal, so clips
 * parsed before the failing file stay in the worker's library, unreferenced and harmless.)
 *
 * The motion graph: the worker holds the last build (its distances and minima). `buildGraph`
 * replaces it (unless the build is rejected: then the previous one stays), `setThreshold`
 * re-thresholds it without recomputing distances, `pair` and `transition` read from it.
 * Float32Arrays in replies (overview, pair matrix, transition poses) are transferred.
 *
 * The locomotion planner: `planWalk` searches the worker's last build (as it is at that
 * moment: a later `setThreshold` or `buildGraph` changes what the next plan walks on) and
 * replies `walk` with the plan and the walk's poses; the core keeps that walk for `walkAmc`.
 * A rejected plan (bad path, no graph) replies `error` and the core keeps its previous walk.
 */

import type {
  BvhAdded,
  Census,
  DistanceCell,
  WalkFormat,
  ClipInfo,
  Footprint,
  GraphJson,
  GraphTableArrays,
  GraphParamsIn,
  PairMinimum,
  RoleJoints,
  RolesReport,
  SkeletonInfo,
  SceneSummary,
  TraceSummary,
  TransitionInfo,
  WalkParamsIn,
  WalkPlan, PairShape } from './core/types';

/** One text file handed to the core. */
export interface TextFile {
  name: string;
  text: string;
}

/** Which skeleton a clip in a batch is parsed against. */
export type SkeletonRef =
  /** The n-th skeleton of the same batch. */
  | { batch: number }
  /** A skeleton the worker already holds, by its core id. */
  | { id: number };

/** A BVH file to read: a skeleton and a clip in one. */
export interface BvhRequest {
  file: TextFile;
  /** "cm" | "m" | "in" | "cmu", or null: guessed from the standing height (a file of a skeleton
   *  read before takes that one's). */
  units: string | null;
}

export interface ClipRequest {
  file: TextFile;
  skeleton: SkeletonRef;
  /** Capture rate in frames per second (AMC files do not store it). */
  fps: number;
}

/** Test-only faults a plan can be asked to meet (see `planWalk`). */
export type PlanDebug = 'panic' | 'failHelpers';
/** Test switches of a graph build (see `buildGraph`). */
export type BuildDebug = PlanDebug;

export type ToWorker =
  /** Parses a batch; a file that fails rejects it whole, and what the batch had added by then
   *  is removed again (the core keeps nothing of a rejected drop). Replies `added`. */
  | { type: 'add'; requestId: number; skeletons: TextFile[]; clips: ClipRequest[]; bvh: BvhRequest[] }
  /** Removes clips, then skeletons (core ids). Replies `census`. */
  | { type: 'remove'; requestId: number; clips: number[]; skeletons: number[] }
  /** Replies `census`: how many skeletons and clips the core holds. */
  | { type: 'census'; requestId: number }
  /** The roles of skeleton `skeleton` (core id), after setting `picked` if given (a joint the
   *  skeleton lacks replies `error`, nothing changed). Replies `roles`. */
  | { type: 'roles'; requestId: number; skeleton: number; picked: RoleJoints | null }
  /** Builds the motion graph over these core clip ids (one skeleton) on `workers` workers (the
   *  core worker and helpers sharing the distance pass; absent or 0: one per core). Replies
   *  `graph`, with `graphProgress` messages before. `debug` (tests): 'panic', the core panics
   *  once the build has started (the crash path of a build); 'failHelpers', the helpers fail at
   *  their first batch (the fallback). */
  | { type: 'buildGraph'; requestId: number; clipIds: number[]; params: GraphParamsIn; workers?: number; debug?: BuildDebug }
  /** Re-thresholds the last build. Replies `graph` (with `overview: null`). */
  | { type: 'setThreshold'; requestId: number; thresholdCm: number }
  /** The distance matrix of graph clips a (rows) × b (columns), with its minima. Replies `pair`. */
  | { type: 'pair'; requestId: number; a: number; b: number }
  /** One cell of a pair's distance matrix, explained (the windows' points, alignment, terms). */
  | { type: 'distanceCell'; requestId: number; a: number; b: number; i: number; j: number }
  /** Transition `index` as one motion with `context` frames either side. Replies `transition`. */
  | { type: 'transition'; requestId: number; index: number; context: number }
  /** Plans a walk on the last build along `points` (x0, z0, x1, z1, … metres on the floor).
   *  Replies `walk`, with `graphProgress` messages (stage "plan") before. `debug` (tests):
   *  'panic', the core panics once the plan has started; 'failHelpers', the pool's helper
   *  workers fail at their first task. */
  | { type: 'planWalk'; requestId: number; points: Float64Array; params: WalkParamsIn; debug?: PlanDebug }
  /** Plans the walk along `points` again with its search recorded (the step-through), in the
   *  core worker alone; the walk shown is not replaced. */
  | { type: 'traceSearch'; requestId: number; points: Float64Array; params: WalkParamsIn }
  /** Plans a scene file on the last build. Replies `scene`, with `graphProgress` before. */
  | { type: 'planScene'; requestId: number; file: TextFile }
  /** Reads a scene file with the core's reader (its version, limits, the hashes of the clips
   *  it carries) and replies `sceneFile` with it as this version writes it. */
  | { type: 'readScene'; requestId: number; file: TextFile }
  /** A page of the recorded search's horizon: its events and walks from the given ones. */
  | { type: 'tracePage'; requestId: number; horizon: number; events: [from: number, count: number]; walks: [from: number, count: number] }
  /** The last planned walk as AMC or BVH text named `name`. Replies `walkAmc`. */
  | { type: 'walkAmc'; requestId: number; name: string; format: WalkFormat }
  /** Makes the core panic on purpose: exercises the crash path. */
  | { type: 'debugPanic' };

export interface AddedSkeleton {
  /** The core's skeleton id (valid for this worker instance only). */
  id: number;
  info: SkeletonInfo;
}

export interface AddedClip {
  /** The core's clip id (valid for this worker instance only). */
  id: number;
  info: ClipInfo;
  /** frames × joints × 7 floats; see `PoseBuffer` in core/types.ts. Transferred. */
  poses: Float32Array;
  /** Where its feet are planted. */
  footprints: Footprint[];
}

export type FromWorker =
  /** The wasm instance is initialised and the panic hook installed. */
  | { type: 'ready'; coreVersion: string }
  /** Sent before each file of a batch is parsed. `done` files of `total` are finished. */
  | { type: 'progress'; requestId: number; done: number; total: number; file: string }
  | { type: 'added'; requestId: number; skeletons: AddedSkeleton[]; clips: AddedClip[]; bvh: BvhAdded[] }
  /** A parse error (the core's message names file and line); the batch is rejected whole.
   *  For graph requests: the core's message (bad options, no graph built yet…). */
  | { type: 'error'; requestId: number; message: string }
  /** During a build: `fraction` (0…1) of `stage` ("fk", "distance", "blend", "prune") done.
   *  During a plan: stage "plan", `fraction` of the path's length covered by committed steps. */
  | { type: 'graphProgress'; requestId: number; stage: string; fraction: number }
  /** A build or re-threshold: the graph, and for a build the overview image (size² RMS metres,
   *  NaN = no window; transferred). `workerMs`: the call's time inside the worker. */
  | {
      type: 'graph';
      requestId: number;
      graph: GraphJson;
      /** The graph's nodes, edges and transitions (transferred); null: no graph at this threshold. */
      tables: GraphTableArrays | null;
      overview: Float32Array | null;
      workerMs: number;
    }
  /** `values`: a.frames × b.frames RMS metres, row-major (row = frame of a), NaN = no window. */
  | { type: 'pair'; requestId: number; a: number; b: number; values: Float32Array; shape: PairShape; minima: PairMinimum[] }
  /** `poses`: frames × joints × 7 (see core/types.ts `PoseBuffer`); transferred. */
  | { type: 'transition'; requestId: number; index: number; info: TransitionInfo; poses: Float32Array }
  /** A plan: the core's result, and the walk's poses (frames × joints × 7 at `plan.fps`, world
   *  coordinates; transferred). `workerMs`: the call's time inside the worker. */
  | { type: 'walk'; requestId: number; plan: WalkPlan; poses: Float32Array; workerMs: number }
  | { type: 'trace'; requestId: number; summary: TraceSummary; workerMs: number }
  | { type: 'scene'; requestId: number; summary: SceneSummary; poses: Float32Array; workerMs: number }
  | { type: 'sceneFile'; requestId: number; text: string }
  /** Events (7 numbers each), walks (5 each) and their tracks (x, z pairs; a walk's first
   *  point counts from this page's first). Transferred. */
  | { type: 'tracePage'; requestId: number; events: Float64Array; walks: Float64Array; points: Float32Array }
  | { type: 'walkAmc'; requestId: number; text: string }
  | { type: 'distanceCell'; requestId: number; cell: DistanceCell }
  | { type: 'census'; requestId: number; census: Census }
  | { type: 'roles'; requestId: number; report: RolesReport }
  /** The core trapped (a Rust panic). The instance is unusable: the page must start a new worker. */
  | { type: 'crashed'; message: string; requestId: number | null };
