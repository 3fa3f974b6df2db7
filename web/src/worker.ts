/**
 * The core worker: owns the one wasm instance and its one `Library`, and answers the page's
 * batches (see protocol.ts). Parsing and forward kinematics run here so the page never freezes.
 *
 * Every message is handled to the end before the next one starts (messages wait in one
 * queue; a graph build and a plain walk, which use the worker pool, pool.ts, take more than
 * one turn of the event loop, and only the helpers' replies run meanwhile), so batches never
 * interleave.
 */

import { Core, CoreCrash } from './core';
import type { BvhAdded, GraphTableArrays } from './core/types';
import type { AddedClip, AddedSkeleton, FromWorker, PlanDebug, ToWorker } from './protocol';
import { Pool, buildWorkersFor, workersFor } from './pool';
import { messageOf } from './util';

/** The slice of the worker global scope used here (the DOM lib types `self` as a Window). */
interface WorkerScope {
  postMessage(message: FromWorker, transfer?: Transferable[]): void;
  onmessage: ((event: MessageEvent<ToWorker>) => void) | null;
}
const scope = self as unknown as WorkerScope;

function post(message: FromWorker, transfer: Transferable[] = []): void {
  scope.postMessage(message, transfer);
}


let crashed = false;
/** Search workers for plain walks. */
const pool = new Pool();

function handle(core: Core, message: ToWorker): void | Promise<void> {
  if (crashed) return; // the page replaces a crashed worker; ignore stragglers
  switch (message.type) {
    case 'add':
      addBatch(core, message);
      return;
    case 'roles':
      try {
        const { skeleton, picked } = message;
        const report = picked ? core.setSkeletonRoles(skeleton, picked) : core.skeletonRoles(skeleton);
        post({ type: 'roles', requestId: message.requestId, report });
      } catch (thrown) {
        failed(message.requestId, thrown);
      }
      return;
    case 'remove':
    case 'census':
      try {
        if (message.type === 'remove') {
          for (const id of message.clips) core.removeClip(id);
          for (const id of message.skeletons) core.removeSkeleton(id);
        }
        post({ type: 'census', requestId: message.requestId, census: core.census() });
      } catch (thrown) {
        failed(message.requestId, thrown);
      }
      return;
    case 'buildGraph':
      return buildRequest(core, message);
    case 'setThreshold':
    case 'pair':
    case 'distanceCell':
    case 'transition':
    case 'walkAmc':
      graphRequest(core, message);
      return;
    case 'planWalk':
      return planRequest(core, message);
    case 'traceSearch':
      return pooled(core, message.requestId, undefined, 'plan', async (progress, started) => {
        const { workers: _, ...params } = message.params;
        const summary = core.traceSearch(message.points, params, progress);
        post({ type: 'trace', requestId: message.requestId, summary, workerMs: performance.now() - started });
      });
    case 'planScene':
      return pooled(core, message.requestId, undefined, 'plan', async (progress, started) => {
        const { summary, poses } = core.planScene(message.file.name, message.file.text, progress);
        post({ type: 'scene', requestId: message.requestId, summary, poses, workerMs: performance.now() - started }, [poses.buffer]);
      });
    case 'readScene':
      try {
        post({ type: 'sceneFile', requestId: message.requestId, text: core.readScene(message.file.name, message.file.text) });
      } catch (thrown) {
        failed(message.requestId, thrown);
      }
      return;
    case 'tracePage':
      try {
        const page = core.tracePage(message.horizon, message.events, message.walks);
        post({ type: 'tracePage', requestId: message.requestId, ...page }, [
          page.events.buffer,
          page.walks.buffer,
          page.points.buffer,
        ]);
      } catch (thrown) {
        failed(message.requestId, thrown);
      }
      return;
    case 'debugPanic':
      try {
        core.debugPanic();
      } catch (thrown) {
        crashed = true;
        post({ type: 'crashed', message: messageOf(thrown), requestId: null });
      }
      return;
  }
}

function addBatch(core: Core, request: Extract<ToWorker, { type: 'add' }>): void {
  const { requestId } = request;
  const total = request.skeletons.length + request.clips.length + request.bvh.length;
  let done = 0;
  const skeletons: AddedSkeleton[] = [];
  const clips: AddedClip[] = [];
  const bvh: BvhAdded[] = [];
  try {
    for (const file of request.skeletons) {
      post({ type: 'progress', requestId, done, total, file: file.name });
      skeletons.push(core.addSkeleton(file.name, file.text));
      done += 1;
    }
    for (const clip of request.clips) {
      post({ type: 'progress', requestId, done, total, file: clip.file.name });
      const skeletonId =
        'batch' in clip.skeleton ? skeletons[clip.skeleton.batch]?.id : clip.skeleton.id;
      if (skeletonId === undefined) {
        throw new Error(`${clip.file.name}: no skeleton to read it with`);
      }
      clips.push(core.addClip(skeletonId, clip.file.name, clip.file.text, clip.fps));
      done += 1;
    }
    for (const b of request.bvh) {
      post({ type: 'progress', requestId, done, total, file: b.file.name });
      bvh.push(core.addBvh(b.file.name, b.file.text, b.units));
      done += 1;
    }
  } catch (thrown) {
    // The batch is rejected whole: take back what it added before the failure.
    if (!(thrown instanceof CoreCrash)) {
      try {
        for (const clip of clips) core.removeClip(clip.id);
        for (const b of bvh) core.removeClip(b.clip.id);
        for (const b of bvh) if (b.skeleton.isNew) core.removeSkeleton(b.skeleton.id);
        for (const skeleton of skeletons) core.removeSkeleton(skeleton.id);
      } catch (undo) {
        failed(requestId, undo);
        return;
      }
    }
    failed(requestId, thrown);
    return;
  }
  post(
    { type: 'added', requestId, skeletons, clips, bvh },
    [...clips.map((clip) => clip.poses.buffer), ...bvh.map((b) => b.clip.poses.buffer)],
  );
}

type GraphRequest = Extract<ToWorker, { type: 'setThreshold' | 'pair' | 'distanceCell' | 'transition' | 'walkAmc' }>;

/** The buffers of a graph's tables, to transfer. */
function tableBuffers(tables: GraphTableArrays | null): ArrayBuffer[] {
  return tables ? [tables.nodes.buffer, tables.edges.buffer, tables.transitions.buffer, tables.rmsCm.buffer] as ArrayBuffer[] : [];
}

/** Reports a failed request: a crash ends this worker, anything else is the request's error. */
function failed(requestId: number, thrown: unknown): void {
  if (thrown instanceof CoreCrash) {
    crashed = true;
    post({ type: 'crashed', message: thrown.message, requestId });
  } else {
    post({ type: 'error', requestId, message: messageOf(thrown) });
  }
}

/** A long request on the worker pool: progress messages, the tests' panic at its start
 *  (`firstStage`), a failure reported as the request's. `body` gets the progress callback and
 *  when the request started. */
async function pooled(
  core: Core,
  requestId: number,
  debug: PlanDebug | undefined,
  firstStage: string,
  body: (progress: (stage: string, fraction: number) => void, started: number) => Promise<void>,
): Promise<void> {
  const started = performance.now();
  const progress = (stage: string, fraction: number): void =>
    post({ type: 'graphProgress', requestId, stage, fraction });
  try {
    if (debug === 'panic') {
      progress(firstStage, 0);
      core.debugPanic();
    }
    await body(progress, started);
  } catch (thrown) {
    failed(requestId, thrown);
  }
}

/** A walk: a plain one on the worker pool (as many workers as the request asks, or one per
 *  core but one), a walk-and-reach in this worker. */
function planRequest(core: Core, request: Extract<ToWorker, { type: 'planWalk' }>): Promise<void> {
  return pooled(core, request.requestId, request.debug, 'plan', async (progress, started) => {
    const { workers, ...params } = request.params;
    const n = workersFor(workers, navigator.hardwareConcurrency);
    const failHelpers = request.debug === 'failHelpers';
    const { plan, poses } = await pool.plan(core, request.points, params, n, progress, failHelpers);
    post({ type: 'walk', requestId: request.requestId, plan, poses, workerMs: performance.now() - started }, [poses.buffer]);
  });
}

/** A graph build: its distance pass shared by the pool (as many workers as the request asks,
 *  or one per core). */
function buildRequest(core: Core, request: Extract<ToWorker, { type: 'buildGraph' }>): Promise<void> {
  return pooled(core, request.requestId, request.debug, 'fk', async (progress, started) => {
    const n = buildWorkersFor(request.workers, navigator.hardwareConcurrency);
    const failHelpers = request.debug === 'failHelpers';
    const { graph, tables, overview } = await pool.build(core, request.clipIds, request.params, n, progress, failHelpers);
    const workerMs = performance.now() - started;
    post(
      { type: 'graph', requestId: request.requestId, graph, tables, overview, workerMs },
      [overview.buffer, ...tableBuffers(tables)],
    );
  });
}

/** The motion-graph and planner requests: one core call each, the reply's buffers transferred. */
function graphRequest(core: Core, request: GraphRequest): void {
  const { requestId } = request;
  const started = performance.now();
  try {
    switch (request.type) {
      case 'setThreshold': {
        const { graph, tables } = core.setThreshold(request.thresholdCm);
        post({ type: 'graph', requestId, graph, tables, overview: null, workerMs: performance.now() - started }, tableBuffers(tables));
        return;
      }
      case 'pair': {
        const { values, shape, minima } = core.pair(request.a, request.b);
        post({ type: 'pair', requestId, a: request.a, b: request.b, values, shape, minima }, [values.buffer]);
        return;
      }
      case 'transition': {
        const { info, poses } = core.transition(request.index, request.context);
        post({ type: 'transition', requestId, index: request.index, info, poses }, [poses.buffer]);
        return;
      }
      case 'walkAmc': {
        post({ type: 'walkAmc', requestId, text: core.walkFile(request.name, request.format) });
        return;
      }
      case 'distanceCell': {
        post({ type: 'distanceCell', requestId, cell: core.distanceCell(request.a, request.b, request.i, request.j) });
        return;
      }
    }
  } catch (thrown) {
    failed(requestId, thrown);
  }
}

// Messages that arrive while the wasm module loads wait in order for it.
// Once loaded, each message waits for the one before it to be handled to the end.
const pending: ToWorker[] = [];
let core: Core | null = null;
let queue: Promise<void> = Promise.resolve();
function enqueue(loaded: Core, message: ToWorker): void {
  queue = queue
    .then(() => handle(loaded, message))
    .catch((thrown: unknown) => {
      // The handlers report their own failures: this is a bug in the worker itself.
      crashed = true;
      post({ type: 'crashed', message: `the core worker failed: ${messageOf(thrown)}`, requestId: null });
    });
}
scope.onmessage = (event) => {
  if (core) enqueue(core, event.data);
  else pending.push(event.data);
};

Core.load().then(
  (loaded) => {
    core = loaded;
    post({ type: 'ready', coreVersion: loaded.version });
    for (const message of pending.splice(0)) enqueue(loaded, message);
  },
  (thrown: unknown) => {
    crashed = true;
    post({ type: 'crashed', message: `could not start the core: ${messageOf(thrown)}`, requestId: null });
  },
);
