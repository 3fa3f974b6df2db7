/**
 * The page's handle on the core worker: sends batches, matches replies to requests, reports
 * progress, and turns a core crash into one callback. After a crash the worker is dead; call
 * `restart()` for a fresh one (a new wasm instance with an empty library).
 */

import type { AddedClip, AddedSkeleton, ClipRequest, FromWorker, TextFile, ToWorker } from './protocol';

/** The core rejected a file; `message` is the core's own and names file and line. */
export class ParseError extends Error {
  override name = 'ParseError';
}

/** The core crashed while (or before) answering. */
export class CrashError extends Error {
  override name = 'CrashError';
}

export interface BatchResult {
  skeletons: AddedSkeleton[];
  clips: AddedClip[];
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

interface Pending {
  resolve(result: BatchResult): void;
  reject(error: Error): void;
  onProgress: ((progress: Progress) => void) | undefined;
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
   * Parses a batch: all skeletons first, then all clips. Rejects with `ParseError` if any file
   * fails (the batch then counts as not added), or `CrashError` if the core crashed.
   */
  add(
    skeletons: TextFile[],
    clips: ClipRequest[],
    onProgress?: (progress: Progress) => void,
  ): Promise<BatchResult> {
    if (this.dead) return Promise.reject(new CrashError('the core is not running'));
    const requestId = this.nextRequestId++;
    return new Promise<BatchResult>((resolve, reject) => {
      this.pending.set(requestId, { resolve, reject, onProgress });
      this.send({ type: 'add', requestId, skeletons, clips });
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
      case 'added':
        this.settle(message.requestId)?.resolve({
          skeletons: message.skeletons,
          clips: message.clips,
        });
        return;
      case 'error':
        this.settle(message.requestId)?.reject(new ParseError(message.message));
        return;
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
