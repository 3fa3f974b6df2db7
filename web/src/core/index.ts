/**
 * The hand-written TypeScript layer over the wasm-bindgen glue (web/src/wasm/pkg/, built by
 * scripts/build-wasm.sh). Only the worker imports this module; the page talks to the worker.
 *
 * Ownership: `Core` owns one wasm `Library` for the life of the worker and never frees it
 * (the worker lives as long as the page, or until the core crashes and the page replaces the
 * worker, which drops the whole instance). Pose buffers returned here are copies owned by the
 * caller, free to transfer to the page.
 *
 * Errors: parse errors come back from the core as thrown JS errors whose message names the file
 * and line; `CoreError` carries that message. A Rust panic surfaces as a
 * `WebAssembly.RuntimeError`; `CoreCrash` carries the panic message, and after it this
 * `Core` must not be used again.
 *
 * A graph built by a pool of workers: `Core.graphStart` gives a `GraphJob` that this `Core` owns
 * until `graphFinish` consumes it (or `graphAbandon` frees it); its distance batches run here or
 * in helper workers, each of which owns one `DistanceCore` (see pool.ts).
 *
 * A walk planned by a pool of workers: `Core.planStart` gives a `PlanJob` that this `Core`
 * owns until `planFinish` consumes it (or `planAbandon` frees it); each wave's tasks run here
 * or in helper workers, each of which owns one `SearchCore` (see pool.ts).
 */

import init, {
  DistanceWorker,
  GraphJob,
  Library,
  PlanJob,
  SearchWorker,
  core_version,
  debug_panic,
  install_panic_hook,
  read_scene,
  take_panic_message,
} from '../wasm/pkg/walkreach_wasm.js';
import type {
  BvhReply,
  RoleJoints,
  RolesReport,
  BvhAdded,
  Census,
  DistanceCell,
  WalkFormat,
  ClipInfo,
  Footprint,
  GraphJson,
  GraphParamsIn,
  GraphTableArrays,
  PairMinimum,
  PoseBuffer,
  SkeletonInfo,
  SceneSummary,
  TraceSummary,
  TransitionInfo,
  WalkParamsIn,
  WalkPlan, PairShape } from './types';
// wasm-bindgen may throw Errors or plain strings: messageOf reads both.
import { messageOf } from '../util';

export type {
  Census,
  ClipInfo,
  Footprint,
  GraphJson,
  GraphParamsIn,
  GraphTableArrays,
  PairMinimum,
  PoseBuffer,
  SkeletonInfo,
  TransitionInfo,
  WalkEdge,
  WalkParamsIn,
  WalkPlan,
} from './types';
export { POSE_STRIDE } from './types';

/** How far a recorded walk's track drawn in the step-through may stray from the walk (m): a
 *  centimetre is under a pixel at the fan's zoom, and leaves most edges one or two segments
 *  (a horizon's fan is up to 200,000 walks; drawn a point every few frames, it was over a
 *  million vertices, a second a frame in a software renderer). */
const TRACK_TOLERANCE_M = 0.01;

/** A file the core could not parse. `message` is the core's own, e.g. "16.asf, line 12: …". */
export class CoreError extends Error {
  override name = 'CoreError';
}

/** The core panicked; the wasm instance is unusable from now on. */
export class CoreCrash extends Error {
  override name = 'CoreCrash';
}

/** A build as the worker sends it: the report, its tables (null: no graph at this
 *  threshold) and the overview image. */
export interface BuiltGraph {
  graph: GraphJson;
  tables: GraphTableArrays | null;
  overview: Float32Array;
}

export class Core {
  private readonly library: Library;
  private crashed = false;

  private constructor() {
    this.library = new Library();
  }

  /** Fetches and instantiates the wasm module (once per worker) and installs the panic hook. */
  static async load(): Promise<Core> {
    await init();
    install_panic_hook();
    return new Core();
  }

  get version(): string {
    return core_version();
  }

  /** Parses an ASF. */
  addSkeleton(fileName: string, text: string): { id: number; info: SkeletonInfo } {
    return this.call(() => {
      const id = this.library.add_skeleton(fileName, text);
      const info = JSON.parse(this.library.skeleton_info(id)) as SkeletonInfo;
      return { id, info };
    });
  }

  /** Reads a BVH file: its skeleton (an earlier BVH skeleton's when the hierarchy is the same)
   *  and its clip, at the file's own frame rate. `units` "cm" | "m" | "in" | "cmu", or null to
   *  guess from the standing height. */
  addBvh(fileName: string, text: string, units: string | null): BvhAdded {
    return this.call(() => {
      const r = JSON.parse(this.library.add_bvh(fileName, text, units ?? undefined)) as BvhReply;
      const skeletonInfo = JSON.parse(this.library.skeleton_info(r.skeleton)) as SkeletonInfo;
      const clipInfo = JSON.parse(this.library.clip_info(r.clip)) as ClipInfo;
      return {
        skeleton: { id: r.skeleton, info: skeletonInfo, isNew: r.new_skeleton },
        clip: {
          id: r.clip,
          info: clipInfo,
          poses: this.library.clip_pose_buffer(r.clip),
          footprints: JSON.parse(this.library.clip_footprints(r.clip)) as Footprint[],
        },
        units: r.units,
        unitsReason: r.units_reason,
        warnings: r.warnings,
      };
    });
  }

  /** Parses an AMC against a skeleton and runs forward kinematics over every frame. */
  addClip(
    skeleton: number,
    fileName: string,
    text: string,
    fps: number,
  ): { id: number; info: ClipInfo; poses: PoseBuffer; footprints: Footprint[] } {
    return this.call(() => {
      const id = this.library.add_clip(skeleton, fileName, text, fps);
      const info = JSON.parse(this.library.clip_info(id)) as ClipInfo;
      const poses = this.library.clip_pose_buffer(id);
      const footprints = JSON.parse(this.library.clip_footprints(id)) as Footprint[];
      return { id, info, poses, footprints };
    });
  }

  /** Removes a clip (its motion and poses are freed; a graph built with it keeps its own copy
   *  until the next build). */
  removeClip(id: number): void {
    this.call(() => this.library.remove_clip(id));
  }

  /** Removes a skeleton that no clip and no built graph uses. */
  removeSkeleton(id: number): void {
    this.call(() => this.library.remove_skeleton(id));
  }

  /** The roles the planners find on skeleton `id` (legs, arms, head), and the joints picked. */
  skeletonRoles(id: number): RolesReport {
    return this.call(() => JSON.parse(this.library.skeleton_roles(id)) as RolesReport);
  }

  /** Sets the joints picked by hand for skeleton `id`'s roles (null: found from the names and
   *  the rest pose) and returns the roles found with them. Throws `CoreError`, changing
   *  nothing, for a joint the skeleton does not have. */
  setSkeletonRoles(id: number, picked: RoleJoints): RolesReport {
    return this.call(() => JSON.parse(this.library.set_skeleton_roles(id, JSON.stringify(picked))) as RolesReport);
  }

  /** How many skeletons and clips the core holds now. */
  census(): Census {
    return this.call(() => JSON.parse(this.library.census()) as Census);
  }

  /**
   * Builds the motion graph over `clipIds` (one skeleton) and returns it with the overview image
   * of the whole distance matrix (`graph.overview.size`² RMS metres, NaN = no window).
   * Bad input (different skeletons, zero weights, every clip shorter than the window…) throws
   * `CoreError`; a threshold that gives no graph does not: `graph.error` says why.
   */
  buildGraph(
    clipIds: number[],
    params: GraphParamsIn,
    progress: (stage: string, fraction: number) => void,
  ): BuiltGraph {
    return this.call(() => {
      const json = this.library.build_graph(Uint32Array.from(clipIds), JSON.stringify(params), progress);
      return { ...this.graphOf(json), overview: this.library.graph_overview() };
    });
  }

  /** A build's or re-threshold's report and its tables (null: no graph at this threshold). */
  private graphOf(json: string): { graph: GraphJson; tables: GraphTableArrays | null } {
    const out = this.library.graph_tables();
    if (out === undefined) return { graph: JSON.parse(json) as GraphJson, tables: null };
    try {
      const tables = { nodes: out.take_nodes(), edges: out.take_edges(), transitions: out.take_transitions(), rmsCm: out.take_rms_cm() };
      return { graph: JSON.parse(json) as GraphJson, tables };
    } finally {
      out.free();
    }
  }

  /**
   * Starts a build whose distance pass runs a batch at a time, here or elsewhere: the clips
   * checked, resampled and through FK. Throws `CoreError` as `buildGraph` does.
   */
  graphStart(clipIds: number[], params: GraphParamsIn, progress: (stage: string, fraction: number) => void): GraphJob {
    return this.call(() => this.library.graph_start(Uint32Array.from(clipIds), JSON.stringify(params), progress));
  }

  /** The job's distance pass, for `DistanceCore.of` in helper workers. */
  graphPassBytes(job: GraphJob): Uint8Array {
    return this.call(() => job.pass_bytes());
  }

  /** Batches of the job's distance pass, and the entries of D in each (for progress). */
  graphBatches(job: GraphJob): number[] {
    return this.call(() => Array.from({ length: job.batches() }, (_, b) => job.batch_entries(b)));
  }

  /** Runs batch `b` here. */
  graphRunBatch(job: GraphJob, b: number): void {
    this.call(() => job.run_batch(b));
  }

  /** A batch's result from a helper. */
  graphFeed(job: GraphJob, bytes: Uint8Array): void {
    this.call(() => job.feed(bytes));
  }

  /** Whether batch `b` has its result. */
  graphHas(job: GraphJob, b: number): boolean {
    return this.call(() => job.has(b));
  }

  /** Adds a note to the build's report. */
  graphNote(job: GraphJob, text: string): void {
    this.call(() => job.note(text));
  }

  /** The graph, as `buildGraph` returns it, once every batch has its result; consumes the job. */
  graphFinish(job: GraphJob, progress: (stage: string, fraction: number) => void): BuiltGraph {
    return this.call(() => {
      const json = this.library.graph_finish(job, progress);
      return { ...this.graphOf(json), overview: this.library.graph_overview() };
    });
  }

  /** Frees a job that will not be finished (as `abandon`). */
  graphAbandon(job: GraphJob): void {
    this.abandon(job);
  }

  /** Re-thresholds the last build (no distances recomputed). */
  setThreshold(thresholdCm: number): { graph: GraphJson; tables: GraphTableArrays | null } {
    return this.call(() => this.graphOf(this.library.set_threshold(thresholdCm)));
  }

  /** D between graph clips `a` (rows) and `b` (columns): a.frames × b.frames RMS metres, and
   *  that pair's local minima. */
  pair(a: number, b: number): { values: Float32Array; shape: PairShape; minima: PairMinimum[] } {
    return this.call(() => ({
      values: this.library.pair_matrix(a, b),
      shape: Array.from(this.library.pair_matrix_shape(a, b)) as PairShape,
      minima: JSON.parse(this.library.pair_minima(a, b)) as PairMinimum[],
    }));
  }

  /** Transition `index` as one motion: `context` source frames, the blend, `context` target frames. */
  transition(index: number, context: number): { info: TransitionInfo; poses: PoseBuffer } {
    return this.call(() => ({
      info: JSON.parse(this.library.transition_info(index, context)) as TransitionInfo,
      poses: this.library.transition_poses(index, context),
    }));
  }

  /**
   * Plans a walk on the last built graph along a floor path (`points`: x0, z0, x1, z1, … metres)
   * and returns the plan with the walk's poses (a pose buffer at `plan.fps`, world coordinates).
   * A bad path ("the path is empty: …") or no graph ("no motion graph to walk on: …") throws
   * `CoreError`; the core then keeps its previous walk.
   */
  planWalk(
    points: Float64Array,
    params: WalkParamsIn,
    progress: (stage: string, fraction: number) => void,
  ): { plan: WalkPlan; poses: PoseBuffer } {
    return this.call(() => this.lastWalk(this.library.plan_walk(points, JSON.stringify(params), progress)));
  }

  /** Cell (i, j) of the pair (a, b) of graph clips, explained; throws `CoreError` for a cell
   *  with no window pair. */
  distanceCell(a: number, b: number, i: number, j: number): DistanceCell {
    return this.call(() => JSON.parse(this.library.distance_cell(a, b, i, j)) as DistanceCell);
  }

  /**
   * Plans the walk along `points` again with its search recorded (the step-through; the walk
   * is the one `planWalk` plans, the motion is not made) and returns the record's summary; the
   * core keeps the record for `tracePage` until the next record or graph. Throws `CoreError`
   * as `planWalk` does.
   */
  traceSearch(
    points: Float64Array,
    params: WalkParamsIn,
    progress: (stage: string, fraction: number) => void,
  ): TraceSummary {
    return this.call(
      () => JSON.parse(this.library.trace_search(points, JSON.stringify(params), progress)) as TraceSummary,
    );
  }

  /** Events and walks of horizon `horizon` of the record, from the given ones (fewer at the
   *  log's end); each walk's track simplified to within `TRACK_TOLERANCE_M` (its first and
   *  last frames kept). The arrays are the caller's. */
  tracePage(
    horizon: number,
    events: [from: number, count: number],
    walks: [from: number, count: number],
  ): { events: Float64Array; walks: Float64Array; points: Float32Array } {
    return this.call(() => {
      const e = this.library.trace_events(horizon, events[0], events[1]);
      const out = this.library.trace_walks(horizon, walks[0], walks[1], TRACK_TOLERANCE_M);
      try {
        return { events: e, walks: out.take_records(), points: out.take_points() };
      } finally {
        out.free();
      }
    });
  }

  /**
   * Plans the scene file `text` (`file` names it in errors) on the built graph with the default
   * search (rust-core/src/scene/): its summary — per task its frames, search numbers, deviation
   * and reach, and the motion's digest — and the motion's poses (the core's last walk, as
   * `planWalk`'s). Throws `CoreError` in words for a file that is not a scene, a newer one, or a
   * task that cannot be done.
   */
  planScene(
    file: string,
    text: string,
    progress: (stage: string, fraction: number) => void,
  ): { summary: SceneSummary; poses: PoseBuffer } {
    return this.call(() => {
      const summary = JSON.parse(this.library.plan_scene(file, text, progress)) as SceneSummary;
      return { summary, poses: this.library.walk_poses() };
    });
  }

  /**
   * Reads the scene file `text` (`file` names it in errors) as `walkreach scene` reads it — its
   * format and version, its limits, the hashes of the clips it carries — and gives it back as
   * this version writes it (an older file comes back in the newest version). Throws
   * `CoreError` in words, naming the line and column or the task.
   */
  readScene(file: string, text: string): string {
    return this.call(() => read_scene(file, text));
  }

  /** The walk the core just planned, from its reply: the plan with its footprints, and its poses. */
  private lastWalk(reply: string): { plan: WalkPlan; poses: PoseBuffer } {
    const plan = JSON.parse(reply) as WalkPlan;
    plan.footprints = JSON.parse(this.library.walk_footprints()) as Footprint[];
    return { plan, poses: this.library.walk_poses() };
  }

  /**
   * Starts a plain walk (no `reach`) to be planned `width` tasks at a time: the same walk
   * `planWalk` gives, whoever runs the tasks. Throws `CoreError` as `planWalk` does.
   */
  planStart(points: Float64Array, params: WalkParamsIn, width: number): PlanJob {
    return this.call(() => this.library.plan_start(points, JSON.stringify(params), width));
  }

  /** Counts the core's graph changes (each build or re-threshold gives a new search graph). */
  graphGeneration(): number {
    return this.call(() => this.library.graph_generation());
  }

  /** The search graph and its table length, for `SearchCore`s in helper workers. */
  searchGraph(): { bytes: Uint8Array; frames: number } {
    return this.call(() => ({ bytes: this.library.search_graph_bytes(), frames: this.library.search_frames() }));
  }

  /** The job's plan, for `SearchCore.begin`. */
  planWorkerBytes(job: PlanJob): Uint8Array {
    return this.call(() => this.library.plan_worker_bytes(job));
  }

  /** The next wave of tasks and how many it holds, or `undefined` once the plan is complete. */
  planNext(
    job: PlanJob,
    progress: (stage: string, fraction: number) => void,
  ): { wave: Uint8Array; tasks: number } | undefined {
    return this.call(() => {
      const wave = this.library.plan_next(job, progress);
      return wave === undefined ? undefined : { wave, tasks: Library.wave_len(wave) };
    });
  }

  /** Task `i` of `wave` run here. */
  planRunTask(job: PlanJob, wave: Uint8Array, i: number): Uint8Array {
    return this.call(() => this.library.plan_run_task(job, wave, i));
  }

  /** The wave's results, in task order. */
  planFeed(job: PlanJob, found: Uint8Array[]): void {
    this.call(() => this.library.plan_feed(job, found));
  }

  /** The walk, as `planWalk` returns it; consumes the job. */
  planFinish(job: PlanJob): { plan: WalkPlan; poses: PoseBuffer } {
    return this.call(() => this.lastWalk(this.library.plan_finish(job)));
  }

  /** Frees a job that will not be finished (as `abandon`). */
  planAbandon(job: PlanJob): void {
    this.abandon(job);
  }

  /** Frees a job that will not be finished: nothing to do once the core has crashed (its
   *  memory is gone with it); a job a failed call consumed or still holds is left to the
   *  instance, never a reason to hide that call's error. */
  private abandon(job: { free(): void }): void {
    if (this.crashed) return;
    try {
      job.free();
    } catch {
      // Consumed or still borrowed by the call that failed.
    }
  }

  /** The last planned walk as text on the graph's skeleton, at the plan's fps: AMC, or BVH on
   *  the hierarchy of its skeleton's first BVH file (throws for an ASF skeleton). */
  walkFile(name: string, format: WalkFormat): string {
    return this.call(() => (format === 'bvh' ? this.library.walk_bvh(name) : this.library.walk_amc(name)));
  }

  /** Panics inside the core on purpose (tests of the crash path). Always throws `CoreCrash`. */
  debugPanic(): never {
    this.call(() => debug_panic());
    throw new CoreCrash('debug_panic returned without panicking');
  }

  /**
   * Runs one call into the core, sorting what it throws: a trap becomes `CoreCrash` (with the
   * Rust panic message), anything else `CoreError`.
   */
  private call<T>(body: () => T): T {
    if (this.crashed) throw new CoreCrash('the core already crashed');
    try {
      return guard(body);
    } catch (thrown) {
      if (thrown instanceof CoreCrash) this.crashed = true;
      throw thrown;
    }
  }
}

/**
 * A helper worker's side of a pooled plan: the search graph (from `Core.searchGraph`) and its
 * tables, and the plan whose tasks it runs. Owns its wasm `SearchWorker` until `free`.
 */
export class SearchCore {
  private constructor(private readonly worker: SearchWorker) {}

  /** Instantiates the wasm module in this (helper) worker. */
  static async load(): Promise<void> {
    await init();
    install_panic_hook();
  }

  /** Throws `CoreError` on bytes that are not a search graph. */
  static of(graph: Uint8Array, frames: number): SearchCore {
    return new SearchCore(guard(() => new SearchWorker(graph, frames)));
  }

  begin(plan: Uint8Array): void {
    guard(() => this.worker.begin(plan));
  }

  run(wave: Uint8Array, i: number): Uint8Array {
    return guard(() => this.worker.run(wave, i));
  }

  free(): void {
    this.worker.free();
  }
}

/**
 * A helper worker's side of a pooled graph build: the distance pass made again from
 * `Core.graphPassBytes`. Owns its wasm `DistanceWorker` until `free`.
 */
export class DistanceCore {
  private constructor(private readonly worker: DistanceWorker) {}

  /** Throws `CoreError` on bytes that are not a distance pass. */
  static of(bytes: Uint8Array): DistanceCore {
    return new DistanceCore(guard(() => new DistanceWorker(bytes)));
  }

  /** Batch `b`'s result, as bytes for `Core.graphFeed`. */
  run(b: number): Uint8Array {
    return guard(() => this.worker.run(b));
  }

  free(): void {
    this.worker.free();
  }
}

/** One call into a helper's core: a trap becomes `CoreCrash`, anything else `CoreError`. */
function guard<T>(body: () => T): T {
  try {
    return body();
  } catch (thrown) {
    if (thrown instanceof WebAssembly.RuntimeError) {
      let panic: string | undefined;
      try {
        panic = take_panic_message();
      } catch {
        panic = undefined;
      }
      throw new CoreCrash(panic ?? thrown.message);
    }
    throw new CoreError(messageOf(thrown));
  }
}
