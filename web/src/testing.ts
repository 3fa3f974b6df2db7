/**
 * `window.__walkreach`: a small, read-only view of the page's state for the Playwright tests
 * (and for curious students in the devtools console). Tests assert on this, not on pixels.
 */

import type { BuildOptions, BuildTimings, GraphStateView } from './inspector/inspector';
import type { ClipSource } from './library';

/** The motion graph as the inspector shows it (see inspector/inspector.ts). */
export interface GraphHooks extends GraphStateView {
  // From GraphStateView:
  //   building: a build is running in the worker;  builds: builds finished so far (a build whose
  //   threshold gives no graph counts; a rejected one does not);  error: the message the
  //   inspector shows (a rejected build, "no transitions under … raise the threshold", a crash),
  //   null when none;  messages: every such message so far, oldest first;  notes: clips left out (shorter than the window);  stats: the current
  //   graph's counts (null when the threshold gives no graph);  timings: the last build's ms per
  //   stage inside the worker (fk, distance, minima, blend, prune, total), `worker` (the whole
  //   core call) and `roundTrip` (page-observed);  threshold: the slider's value, cm;
  //   clipNames: the graph's clips (page names);  progress: {stage, fraction} while building;
  //   playing: the index of the transition playing now in the current graph.
  /** A point on transition arc `index` in the graph canvas (`[data-testid=graph-canvas]`), CSS px
   *  from its top-left corner, where a click selects exactly that arc; null if it is hidden. */
  arcPoint(index: number): { x: number; y: number } | null;
}

export interface WalkreachTestHooks {
  /** The core is up and the default library has been loaded (or failed to load). False while a
   *  crashed core restarts. */
  readonly ready: boolean;
  /** The library, in list order. `source`: 'default' (public/clips/) or 'user' (dropped/picked). */
  readonly clips: { name: string; frames: number; fps: number; source: ClipSource }[];
  /** The clip shown now (`clip` is its name; null before any), the whole frame shown, and
   *  whether it plays. */
  readonly current: { clip: string | null; frame: number; playing: boolean };
  /** Joint world positions of the current frame, flat: joints × (x, y, z), metres, Y up. */
  pose(): number[];
  /** Every error message shown in the error panel since the page loaded, oldest first. */
  readonly errors: string[];
  /** The panic message of the last core crash, or null if the core has not crashed. */
  readonly crashed: string | null;
  /** Asks the worker to call the core's `debug_panic()` (the crash path). */
  debugPanic(): void;
  /** The motion graph; null before the first build has started. */
  readonly graph: GraphHooks | null;
  /** The transition playing in the 3D view (its index when it started, the whole frame shown of
   *  its `frames`, whether that frame is a blended one, the blended frames [start, end)), or null. */
  readonly playingTransition: {
    index: number;
    frame: number;
    frames: number;
    inBlend: boolean;
    blend: [start: number, end: number];
  } | null;
  /** Moves the threshold as the slider does; resolves when the graph shows it. */
  setThreshold(cm: number): Promise<void>;
  /** Builds the graph (after applying `options` to the inspector's settings: clip names, fps,
   *  window, thresholdCm, weights or a preset 'all' | 'legs' | 'noHands', debugPanic). Resolves
   *  with the timings; rejects with the core's message for bad input. */
  buildGraph(options?: BuildOptions): Promise<BuildTimings>;
  /** Plays transition `index` as a click on its arc does (prefer real clicks; see arcPoint). */
  clickTransition(index: number): Promise<void>;
  /** Shows the inspector panel (it starts hidden in windows under 1100 px). */
  openInspector(): void;
}

declare global {
  interface Window {
    __walkreach?: WalkreachTestHooks;
  }
}

export function expose(hooks: WalkreachTestHooks): void {
  window.__walkreach = hooks;
}
