/**
 * `window.__walkreach`: a small, read-only view of the page's state for the Playwright tests
 * (and for curious students in the devtools console). Tests assert on this, not on pixels.
 */

import type { BuildOptions, BuildTimings, GraphStateView } from './inspector/inspector';
import type { ClipSource } from './library';
import type { WalkStateView } from './walk/walk-tool';
import type { ReachStateView } from './reach/reach-tool';
import type { SearchStepsView } from './walk/search-view';
import type { CellViewState } from './inspector/cell-view';
import type { TourState } from './tour';
import type { RolesStateView } from './roles-panel';
import type { Census, RoleJoints, SceneSummary } from './core/types';
import type { SceneStateView } from './scene/scene-tool';

/** The scene editor (scene/scene-tool.ts). */
export interface SceneHooks {
  /** tasks: the scene's tasks as its file holds them; selected: the task being edited;
   *  canUndo/canRedo; planning; summary: the last plan's (null when none or stale); stale;
   *  message(s): what the panel said; link: the last link made; timeline: the tasks and pieces
   *  drawn; shown/frame: the scene's motion is the one shown, at that frame; plans. */
  readonly state: SceneStateView;
  /** The page has restored what the browser kept (files, scene) and opened a link's scene. */
  readonly restored: boolean;
  /** Plans and plays the scene, as "Play scene" does; resolves when done. */
  play(): Promise<void>;
  /** Chooses task `index` for editing (null: none), as a click on its row does. */
  select(index: number | null): void;
}

/** The locomotion planner as the page shows it (see walk/walk-tool.ts). */
export interface WalkHooks extends WalkStateView {
  // From WalkStateView:
  //   open: the planner is shown (tool bar, panel, floor drawings);  mode: the tool,
  //   'draw' | 'points' | 'view';  planning: a plan is running in the worker, waits in the queue,
  //   or is due (300 ms after an edit);  plans: plans finished and shown (a refused one does not
  //   count);  error: the message the panel shows (the core's words with advice), null when
  //   none;  messages: every such message so far;  result: the plan JSON of the walk shown
  //   (Library.plan_walk: edges, f, mean_deviation_cm, max_deviation_cm, arc_length_m,
  //   path_length_m, frames, fps, stats {expanded, cut, committed_steps, ms}, notes), null
  //   before one or after Clear;  path: the target path on the floor now as the planner gets it
  //   ([x, z] metres, resampled every 15 cm; [] when there is none);  stale: `result` was planned
  //   for another path (the path changed since, or its plan was refused);  playing, frame,
  //   frames: the walk's playback (it plays once and stops on its last frame);  rootNow: the
  //   character's root [x, z] now (interpolated);  progress: 0…1 of the path covered while
  //   planning, else null;  roundTripMs: the last plan's page-observed round trip;  drawing: a
  //   stroke, an edit or a polyline is in progress;  livePlans: walks shown while a drag of the
  //   path went on (planned for its shape then, or of a moment before when the hand moved on);
  //   liveStands: those of them that arrived standing (none: plans during a drag skip it).
}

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
  //   playing: the index of the transition playing now in the current graph;  pruneStep,
  //   pruneCaption: the pruning step shown (null: closed) and its caption.
  /** A point on transition arc `index` in the graph canvas (`[data-testid=graph-canvas]`), CSS px
   *  from its top-left corner, where a click selects exactly that arc; null if it is hidden. */
  arcPoint(index: number): { x: number; y: number } | null;
  /** Where on screen (client px) the pair heat map shows frame i of A against frame j of B,
   *  for page.mouse; null without a pair shown. */
  pairCellPoint(i: number, j: number): { x: number; y: number } | null;
  /** A fingerprint of the build's nodes, edges and transitions (every number, to the bit);
   *  null before a build. */
  digest(): string | null;
  /** Shows pruning step `step` (0 as built, 1 dead ends, 2 sinks, 3 components, 4 kept; null
   *  closes), as the step-through's buttons do. */
  setPruneStep(step: number | null): void;
}

/** The 3D view's camera (see viewer.ts and follow-camera.ts). Screen positions are client (CSS)
 *  px, for page.mouse; computed from the camera and the mannequin as drawn now. */
export interface CameraHooks {
  /** The "Follow camera" switch. */
  readonly follow: boolean;
  /** The follow camera moves the camera now (a planned walk plays that it watches, and the
   *  user does not hold the camera). */
  readonly following: boolean;
  /** It watches a playback but yields to the user: the user holds the camera (orbit, pan,
   *  zoom, the reach gizmo), or let go less than `resumeS` ago. */
  readonly yielding: boolean;
  /** The character's screen height it keeps, as a share of the view's height ([min, max],
   *  aiming at `aim`), the playback seconds it may take to settle there when it takes over,
   *  and the seconds after the user lets go before it follows again. */
  readonly range: { min: number; max: number; aim: number; settleS: number; resumeS: number };
  /** The camera's position and orbit target (world metres). */
  readonly position: [number, number, number];
  readonly target: [number, number, number];
  /** The 3D view's canvas and the band of it that no overlay covers (between the planner's
   *  tool bar and its legend when they are shown). */
  readonly view: { left: number; top: number; right: number; bottom: number; freeTop: number; freeBottom: number };
  /** The mannequin's box on screen (every vertex of its meshes projected) and its height as a
   *  share of the view's height; null without a character or when part of it is behind the
   *  camera. */
  readonly character: { left: number; top: number; right: number; bottom: number; height: number; share: number } | null;
  /** The reach shown: the hand (the arm chain's last joint, in the pose shown) and the target
   *  on screen now (null where behind the camera); null without a reached target. */
  readonly reach: { hand: { x: number; y: number } | null; target: { x: number; y: number } | null } | null;
  /** World point `p` on screen now, or null when it is behind the camera. */
  project(p: [number, number, number]): { x: number; y: number } | null;
  /** Frames the 3D view has drawn since the page loaded (it draws on change, viewer.ts). */
  readonly drawnFrames: number;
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
    /** The source clip's weight α at the frame shown, as the overlay's curve draws it (1
     *  before the blend, 0 after), null without one; the curve (one α per frame); and the
     *  core's blend weights for the blended frames. */
    alpha: number | null;
    curve: number[];
    coreAlpha: number[];
    /** The transition's window pair (graph clips and frames), and the floor alignment the
     *  distance stage found for it. */
    ends: { from: number; i: number; to: number; j: number };
    alignment: { theta: number; x0: number; z0: number };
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
  /** The locomotion planner; null until it is first opened. */
  readonly walk: WalkHooks | null;
  /** Opens / closes the planner, as the "Locomotion planner" button does. */
  openWalk(): void;
  closeWalk(): void;
  /** Where floor point (x, 0, z) is on screen now, in client (CSS) pixels, for page.mouse;
   *  null when it is behind the camera. */
  floorToScreen(x: number, z: number): { x: number; y: number } | null;
  /** Footprints drawn on the floor now (0 when the Footprints switch is off). */
  readonly footprints: number;
  /** Sets the target path as if drawn (opening the planner) and plans it; resolves once
   *  planning has settled. Points are [x, z] metres: polyline corners, or with `smooth` a
   *  freehand stroke (smoothed like one). Fewer than two distinct points: refused in words,
   *  the previous path kept. Prefer drawing with the mouse (see floorToScreen). */
  drawPath(points: [number, number][], options?: { smooth?: boolean }): Promise<void>;
  /** Plans the path on the floor now, as the Walk button does (opening the planner; the follow
   *  camera watches the walk as one asked for); resolves once planning has settled. `debugPanic`: the core panics once the plan has started;
   *  `failHelpers`: the worker pool's helpers fail at their first task. */
  planWalk(options?: { debugPanic?: boolean; failHelpers?: boolean }): Promise<void>;
  /** The guided tour (tour.ts): open, the step shown and its title. */
  readonly tour: { readonly state: TourState };
  /** One distance cell explained (inspector/cell-view.ts): `state` (the core's DistanceCell,
   *  the share of the alignment drawn, the frame shown alone, the residual Σ w|a − T(b)|² the
   *  page sums for what it draws); `open` as a click on the pair's heat map does. */
  readonly cell: {
    readonly state: CellViewState;
    open(a: number, b: number, i: number, j: number): Promise<void>;
    setAlignment(t: number): void;
    setFrame(f: number | null): void;
  };
  /** The search's step-through (walk/search-view.ts). `state`: the record's summary (the core's
   *  per-horizon counts), the horizon shown, its step and the counts so far, the incumbent;
   *  `record(exact)`: as the Record buttons do, resolving once its first horizon is shown;
   *  `showHorizon(i)`: as the horizon arrows do. */
  readonly search: {
    readonly state: SearchStepsView;
    record(exact?: boolean): Promise<void>;
    showHorizon(index: number): Promise<void>;
  };
  /** The reach tool (walk/reach-tool.ts): null until the planner has been opened. */
  readonly reach: ReachStateView | null;
  /** Sets the reach target and plans the walk and reach (opening the planner), as typing the
   *  target and "Walk and reach" do. */
  reachFor(target: [number, number, number], hand?: 'left' | 'right' | 'auto'): Promise<void>;
  /** The camera and what is on screen. */
  readonly camera: CameraHooks;
  /** How many skeletons and clips the worker's core holds now, and the bytes its allocator
   *  holds (asked of the worker). */
  census(): Promise<Census>;
  /** Plans a scene file's text on the built graph in the core worker (no view yet): the
   *  core's summary (per task its frames and plan, the motion's digest); rejects with the
   *  core's words. */
  planScene(name: string, text: string): Promise<SceneSummary>;
  readonly scene: SceneHooks;
  /** The drop's size check (library.ts `checkSizes`) on names and sizes alone: the names kept
   *  and the messages of those refused. */
  checkSizes(files: { name: string; size: number }[]): { kept: string[]; refused: string[] };
  /** The roles panel: the skeleton shown, the core's roles report, the colouring. */
  readonly roles: RolesStateView;
  /** Picks `joint` for a limb (null: found again from the names and the rest pose). */
  pickRole(limb: keyof RoleJoints, joint: number | null): Promise<void>;
}

declare global {
  interface Window {
    __walkreach?: WalkreachTestHooks;
  }
}

export function expose(hooks: WalkreachTestHooks): void {
  window.__walkreach = hooks;
}
