/**
 * The page's handle on the core worker: sends batches, matches replies to requests, reports
 * progress, and turns a core crash into one callback. After a crash the worker is dead; call
 * `restart()` for a fresh one (a new wasm instance with an empty library).
 */

import type {
  GraphParamsIn,
  PairMinimum,
  PoseBuffer,
  TransitionInfo,
  WalkParamsIn,
  WalkPlan, PairShape } from './core/types';
import type { BvhAdded, Census, DistanceCell, RoleJoints, RolesReport, SceneSummary, TraceSummary, WalkFormat } from './core/types';
import { GraphTables, type PageGraph } from './graph-tables';
export type { PageGraph } from './graph-tables';
import type { AddedClip, AddedSkeleton, BvhRequest, ClipRequest, FromWorker, BuildDebug, PlanDebug, TextFile, ToWorker } from './protocol';

/** The core rejected a file; `message` is the core's own and names file and line. */
export class ParseError extends Error {
  override name = 'ParseError';
}

/** The core refused a graph request (bad options, no graph built yet…); `message` is its own. */
export class GraphRequestError extends Error {
  override name = 'GraphRequestError';
}

/** The core crashed while (or before) answering. */
export class CrashError extends Error {
  override name = 'CrashError';
}

export interface BatchResult {
  skeletons: AddedSkeleton[];
  clips: AddedClip[];
  bvh: BvhAdded[];
}

export interface Progress {
  done: number;
  total: number;
  file: string;
}

export interface CoreClientEvents {
  onReady(coreVersion: string): void;
  onProgress(progress: Progress): void;
  /** Called once per dead worker, with the Rust panic message (or what went wrong). */
  onCrash(message: string): void;
}

/** A graph build or re-threshold as the page receives it. */
export interface GraphResult {
  graph: PageGraph;
  /** Only for builds: the overview image, `graph.overview.size`² RMS metres. */
  overview: Float32Array | null;
  /** Time of the core call inside the worker, ms. */
  workerMs: number;
  /** Page-observed round trip (post → reply), ms. */
  roundTripMs: number;
}

export interface PairResult {
  a: number;
  b: number;
  values: Float32Array;
  /** rows, cols, frames per row, frames per column (see PairShape). */
  shape: PairShape;
  minima: PairMinimum[];
}

export interface TransitionResult {
  index: number;
  info: TransitionInfo;
  poses: PoseBuffer;
}

/** A planned walk as the page receives it. */
export interface WalkResult {
  plan: WalkPlan;
  /** frames × joints × 7 at `plan.fps`, world coordinates (the graph's skeleton). */
  poses: PoseBuffer;
  /** Time of the core call inside the worker, ms. */
  workerMs: number;
  /** Page-observed round trip (post → reply), ms. */
  roundTripMs: number;
}

/** One request waiting for its reply. `accept` turns the reply into the result (or refuses it). */
interface Pending {
  accept(message: FromWorker): void;
  reject(error: Error): void;
  /** What an `error` reply becomes. */
  failure: (message: string) => Error;
  onProgress: ((progress: Progress) => void) | undefined;
  onGraphProgress: ((stage: string, fraction: number) => void) | undefined;
}

export class CoreClient {
  private worker: Worker;
  private readonly pending = new Map<number, Pending>();
  private nextRequestId = 1;
  private dead = false;
  /** Whether the current worker got as far as a loaded core. */
  private started = false;

  constructor(private readonly events: CoreClientEvents) {
    this.worker = this.spawn();
  }

  /** Whether the current worker's core has loaded at least once (a crash after that is a panic). */
  get hasStarted(): boolean {
    return this.started;
  }

  /**
   * Parses a batch: all skeletons first, then all clips, then the BVH files. Rejects with
   * `ParseError` if any file fails (the batch then counts as not added), or `CrashError` if the
   * core crashed.
   */
  add(
    skeletons: TextFile[],
    clips: ClipRequest[],
    onProgress?: (progress: Progress) => void,
    bvh: BvhRequest[] = [],
  ): Promise<BatchResult> {
    if (this.dead) return Promise.reject(new CrashError('the core is not running'));
    return this.request<BatchResult>(
      (requestId) => ({ type: 'add', requestId, skeletons, clips, bvh }),
      (message) =>
        message.type === 'added'
          ? { skeletons: message.skeletons, clips: message.clips, bvh: message.bvh }
          : undefined,
      { failure: (m) => new ParseError(m), onProgress },
    );
  }

  /** Removes clips, then skeletons (core ids), and says what the core holds after. */
  remove(clips: number[], skeletons: number[] = []): Promise<Census> {
    if (this.dead) return Promise.reject(new CrashError('the core is not running'));
    return this.request<Census>(
      (requestId) => ({ type: 'remove', requestId, clips, skeletons }),
      (message) => (message.type === 'census' ? message.census : undefined),
    );
  }

  /** How many skeletons and clips the core holds. */
  /** The roles of skeleton `skeleton` (core id), after setting `picked` if given. Rejects with
   *  the core's words for a joint the skeleton lacks (nothing changed). */
  roles(skeleton: number, picked: RoleJoints | null = null): Promise<RolesReport> {
    return this.request<RolesReport>(
      (requestId) => ({ type: 'roles', requestId, skeleton, picked }),
      (message) => (message.type === 'roles' ? message.report : undefined),
    );
  }

  census(): Promise<Census> {
    if (this.dead) return Promise.reject(new CrashError('the core is not running'));
    return this.request<Census>(
      (requestId) => ({ type: 'census', requestId }),
      (message) => (message.type === 'census' ? message.census : undefined),
    );
  }

  /**
   * Builds the motion graph over core clip ids (one skeleton). Rejects with
   * `GraphRequestError` for bad input (the worker then keeps its previous graph), `CrashError`
   * if the core crashed. `workers`: how many share the distance pass (absent: one per core);
   * `debug` (tests): see the protocol's `buildGraph`.
   */
  buildGraph(
    clipIds: number[],
    params: GraphParamsIn,
    onProgress?: (stage: string, fraction: number) => void,
    options: { workers?: number; debug?: BuildDebug } = {},
  ): Promise<GraphResult> {
    const sent = performance.now();
    return this.request<GraphResult>(
      (requestId) => ({ type: 'buildGraph', requestId, clipIds, params, ...options }),
      (message) =>
        message.type === 'graph'
          ? { graph: pageGraph(message), overview: message.overview, workerMs: message.workerMs, roundTripMs: performance.now() - sent }
          : undefined,
      { onGraphProgress: onProgress },
    );
  }

  /** Re-thresholds the worker's last build (cheap: no distances are recomputed). */
  setThreshold(thresholdCm: number): Promise<GraphResult> {
    const sent = performance.now();
    return this.request<GraphResult>(
      (requestId) => ({ type: 'setThreshold', requestId, thresholdCm }),
      (message) =>
        message.type === 'graph'
          ? { graph: pageGraph(message), overview: null, workerMs: message.workerMs, roundTripMs: performance.now() - sent }
          : undefined,
    );
  }

  /** The distance matrix between graph clips a (rows) and b (columns), with its minima. */
  pair(a: number, b: number): Promise<PairResult> {
    return this.request<PairResult>(
      (requestId) => ({ type: 'pair', requestId, a, b }),
      (message) =>
        message.type === 'pair'
          ? { a: message.a, b: message.b, values: message.values, shape: message.shape, minima: message.minima }
          : undefined,
    );
  }

  /** Cell (i, j) of the pair (a, b) of the worker's graph clips, explained. */
  distanceCell(a: number, b: number, i: number, j: number): Promise<DistanceCell> {
    return this.request<DistanceCell>(
      (requestId) => ({ type: 'distanceCell', requestId, a, b, i, j }),
      (message) => (message.type === 'distanceCell' ? message.cell : undefined),
    );
  }

  /** Transition `index` of the worker's graph as one motion, `context` frames either side. */
  transition(index: number, context: number): Promise<TransitionResult> {
    return this.request<TransitionResult>(
      (requestId) => ({ type: 'transition', requestId, index, context }),
      (message) =>
        message.type === 'transition' ? { index: message.index, info: message.info, poses: message.poses } : undefined,
    );
  }

  /**
   * Plans a walk on the worker's last build along `points` (x, z pairs, metres). Rejects with
   * `GraphRequestError` carrying the core's words for a bad path or no graph (the core keeps its
   * previous walk), `CrashError` if the core crashed. `debug` (tests): a fault to meet (see
   * protocol.ts).
   */
  planWalk(
    points: readonly (readonly [number, number])[],
    params: WalkParamsIn,
    onProgress?: (stage: string, fraction: number) => void,
    debug: PlanDebug | null = null,
  ): Promise<WalkResult> {
    const sent = performance.now();
    const flat = new Float64Array(points.length * 2);
    points.forEach(([x, z], i) => {
      flat[i * 2] = x;
      flat[i * 2 + 1] = z;
    });
    return this.request<WalkResult>(
      (requestId) => ({ type: 'planWalk', requestId, points: flat, params, ...(debug ? { debug } : {}) }),
      (message) =>
        message.type === 'walk'
          ? { plan: message.plan, poses: message.poses, workerMs: message.workerMs, roundTripMs: performance.now() - sent }
          : undefined,
      { onGraphProgress: onProgress },
    );
  }

  /** Plans the walk along `points` again with its search recorded (see `Core.traceSearch`):
   *  the record's summary. Rejects as `planWalk` does. */
  traceSearch(
    points: readonly (readonly [number, number])[],
    params: WalkParamsIn,
    onProgress?: (stage: string, fraction: number) => void,
  ): Promise<{ summary: TraceSummary; workerMs: number }> {
    const flat = Float64Array.from(points.flat());
    return this.request(
      (requestId) => ({ type: 'traceSearch', requestId, points: flat, params }),
      (message) => (message.type === 'trace' ? { summary: message.summary, workerMs: message.workerMs } : undefined),
      { onGraphProgress: onProgress },
    );
  }

  /** Plans a scene file on the worker's graph (see `Core.planScene`): its summary and poses.
   *  Rejects with the core's words for a file that is not a scene or a task that cannot be done. */
  planScene(
    file: TextFile,
    onProgress?: (stage: string, fraction: number) => void,
  ): Promise<{ summary: SceneSummary; poses: Float32Array; workerMs: number }> {
    return this.request(
      (requestId) => ({ type: 'planScene', requestId, file }),
      (message) =>
        message.type === 'scene' ? { summary: message.summary, poses: message.poses, workerMs: message.workerMs } : undefined,
      { onGraphProgress: onProgress },
    );
  }

  /** A scene file read by the core (see `Core.readScene`): its text as this version writes
   *  it. Rejects with the core's words for a file that is not a scene, a newer one, or bad. */
  readScene(file: TextFile): Promise<string> {
    return this.request(
      (requestId) => ({ type: 'readScene', requestId, file }),
      (message) => (message.type === 'sceneFile' ? message.text : undefined),
    );
  }

  /** A page of horizon `horizon` of the worker's recorded search (see `Core.tracePage`). */
  tracePage(
    horizon: number,
    events: [from: number, count: number],
    walks: [from: number, count: number],
  ): Promise<{ events: Float64Array; walks: Float64Array; points: Float32Array }> {
    return this.request(
      (requestId) => ({ type: 'tracePage', requestId, horizon, events, walks }),
      (message) =>
        message.type === 'tracePage' ? { events: message.events, walks: message.walks, points: message.points } : undefined,
    );
  }

  /** The worker's last planned walk as AMC or BVH text (rejects with the core's words if there
   *  is none). */
  walkFile(name: string, format: WalkFormat = 'amc'): Promise<string> {
    return this.request<string>(
      (requestId) => ({ type: 'walkAmc', requestId, name, format }),
      (message) => (message.type === 'walkAmc' ? message.text : undefined),
    );
  }

  private request<T>(
    build: (requestId: number) => ToWorker,
    read: (message: FromWorker) => T | undefined,
    options: {
      failure?: (message: string) => Error;
      onProgress?: ((progress: Progress) => void) | undefined;
      onGraphProgress?: ((stage: string, fraction: number) => void) | undefined;
    } = {},
  ): Promise<T> {
    if (this.dead) return Promise.reject(new CrashError('the core is not running'));
    const requestId = this.nextRequestId++;
    return new Promise<T>((resolve, reject) => {
      this.pending.set(requestId, {
        accept: (message) => {
          const result = read(message);
          if (result === undefined) reject(new Error(`unexpected reply '${message.type}' from the core worker`));
          else resolve(result);
        },
        reject,
        failure: options.failure ?? ((m) => new GraphRequestError(m)),
        onProgress: options.onProgress,
        onGraphProgress: options.onGraphProgress,
      });
      this.send(build(requestId));
    });
  }

  /** Asks the core to panic on purpose. The crash arrives through `onCrash`. */
  debugPanic(): void {
    if (!this.dead) this.send({ type: 'debugPanic' });
  }

  /** Replaces a crashed worker with a fresh one (empty library: the caller re-adds its files). */
  restart(): void {
    this.kill('the core was restarted');
    this.dead = false;
    this.started = false;
    this.worker = this.spawn();
  }

  private spawn(): Worker {
    const worker = new Worker(new URL('./worker.ts', import.meta.url), { type: 'module' });
    worker.onmessage = (event: MessageEvent<FromWorker>) => this.receive(event.data);
    worker.onerror = (event: ErrorEvent) => {
      // Report through the page, not the console: a failed worker is a crash of the core.
      event.preventDefault();
      this.crash(`the core worker failed: ${event.message || 'it could not be loaded'}`);
    };
    worker.onmessageerror = () => this.crash('a message from the core worker could not be read');
    return worker;
  }

  private send(message: ToWorker): void {
    this.worker.postMessage(message);
  }

  private receive(message: FromWorker): void {
    if (this.dead) return;
    switch (message.type) {
      case 'ready':
        this.started = true;
        this.events.onReady(message.coreVersion);
        return;
      case 'progress': {
        const progress = { done: message.done, total: message.total, file: message.file };
        this.pending.get(message.requestId)?.onProgress?.(progress);
        this.events.onProgress(progress);
        return;
      }
      case 'graphProgress':
        this.pending.get(message.requestId)?.onGraphProgress?.(message.stage, message.fraction);
        return;
      case 'added':
      case 'graph':
      case 'pair':
      case 'transition':
      case 'walk':
      case 'trace':
      case 'scene':
      case 'sceneFile':
      case 'tracePage':
      case 'distanceCell':
      case 'walkAmc':
      case 'census':
      case 'roles':
        this.settle(message.requestId)?.accept(message);
        return;
      case 'error': {
        const pending = this.settle(message.requestId);
        pending?.reject(pending.failure(message.message));
        return;
      }
      case 'crashed':
        this.crash(message.message);
        return;
    }
  }

  private settle(requestId: number): Pending | undefined {
    const pending = this.pending.get(requestId);
    this.pending.delete(requestId);
    return pending;
  }

  private crash(message: string): void {
    if (this.dead) return;
    this.kill(message);
    this.events.onCrash(message);
  }

  private kill(reason: string): void {
    this.dead = true;
    this.worker.terminate();
    for (const pending of this.pending.values()) pending.reject(new CrashError(reason));
    this.pending.clear();
  }
}

/** The page's graph from a `graph` reply. */
function pageGraph(message: Extract<FromWorker, { type: 'graph' }>): PageGraph {
  return { ...message.graph, tables: message.tables ? new GraphTables(message.tables) : GraphTables.empty() };
}
