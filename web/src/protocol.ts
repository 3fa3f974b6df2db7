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
 */

import type { ClipInfo, SkeletonInfo } from './core/types';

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

export interface ClipRequest {
  file: TextFile;
  skeleton: SkeletonRef;
  /** Capture rate in frames per second (AMC files do not store it). */
  fps: number;
}

export type ToWorker =
  | { type: 'add'; requestId: number; skeletons: TextFile[]; clips: ClipRequest[] }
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
}

export type FromWorker =
  /** The wasm instance is initialised and the panic hook installed. */
  | { type: 'ready'; coreVersion: string }
  /** Sent before each file of a batch is parsed. `done` files of `total` are finished. */
  | { type: 'progress'; requestId: number; done: number; total: number; file: string }
  | { type: 'added'; requestId: number; skeletons: AddedSkeleton[]; clips: AddedClip[] }
  /** A parse error (the core's message names file and line); the batch is rejected whole. */
  | { type: 'error'; requestId: number; message: string }
  /** The core trapped (a Rust panic). The instance is unusable: the page must start a new worker. */
  | { type: 'crashed'; message: string; requestId: number | null };
