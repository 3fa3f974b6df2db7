/**
 * The locomotion planner's page: the user draws a path on the floor of the 3D view, the worker
 * searches the motion graph for the walk whose root follows it (branch and bound, the paper's
 * §4.1), and the character walks it beside the path.
 *
 * Tools (the bar over the 3D view):
 * - Draw: press, drag, release. The stroke (raycast onto y = 0) is smoothed and resampled every
 *   15 cm (walk/path.ts), and planned at once.
 * - Points: click points of a polyline; double-click or Enter finishes it (Backspace removes
 *   the last point, Escape cancels).
 * - Move view: the left button turns the camera. In the two drawing tools the left button
 *   belongs to the tool; the camera still pans with the right button and zooms with the wheel.
 * In both drawing tools, pressing on the path (a white handle or any point of its ribbon) drags
 * it instead: a polyline's corner moves alone, a freehand path bends smoothly around the point.
 * Dragging the path re-plans while the drag goes on (the newest path wins: a plan for an older
 * one is shown while dragging, dropped after), and once more when it is let go.
 *
 * Bad input keeps the page: a stroke or polyline with fewer than two distinct points leaves the
 * previous path and walk in place and shows the core's words; a refused plan (no graph, a path
 * too long) keeps the walk shown. Plans run through the page's queue, after any graph build
 * queued before them, so a plan always walks on the graph the inspector shows.
 */

import { CrashError, type CoreClient } from '../core-client';
import type { Ending, ReachParamsIn, Skate, WalkFormat, WalkParamsIn, WalkPlan } from '../core/types';
import { POSE_STRIDE } from '../core/types';
import type { ClipEntry, SkeletonEntry } from '../library';
import type { PlanDebug } from '../protocol';
import type { Playable } from '../player';
import type { Viewer } from '../viewer';
import {
  bounds,
  dedupe,
  distance,
  distinctPoints,
  pathLength,
  polylineToPath,
  resample,
  SAMPLE_STEP,
  softMove,
  standingShare,
  strokeToPath,
  type FloorPoint,
} from './path';
import { PathLayer } from './path-layer';
import { byId, messageOf } from '../util';

export type WalkToolMode = 'draw' | 'points' | 'view';

/** What the reach tool plugs in (see reach/reach-tool.ts). */
export interface ReachHook {
  /** The reach to plan with the walk, or null for a plain walk. */
  request(): ReachParamsIn | null;
  /** A plan came back and is shown (its poses: frames × joints × 7). */
  result(plan: WalkPlan, poses: Float32Array, joints: number): void;
}

/** A walk ready to play: its motion and the skeleton its poses are on. */
export interface WalkPlayback {
  playable: Playable;
  skeleton: SkeletonEntry;
}

export interface WalkHost {
  readonly client: CoreClient;
  readonly viewer: Viewer;
  /** Runs `op` after every library change and graph build queued before it. */
  enqueue(op: () => Promise<void>): void;
  /** Whether the core is running (not restarting, not given up). */
  coreUp(): boolean;
  /** The skeleton of the graph the worker holds (the walk's poses are on it), or null. */
  graphSkeleton(): SkeletonEntry | null;
  /** The library clips of that graph. */
  graphClips(): ClipEntry[];
  /** Rebuilds the inspector's graph over these clips (names) with its other settings. */
  rebuildGraph(clipNames: string[]): Promise<unknown>;
  /** Plays the walk in the 3D view (player and transport). */
  showWalk(walk: WalkPlayback): void;
  /** Whether `playable` is the motion shown now, and the character's root and frame. */
  playback(playable: Playable | null): { shown: boolean; playing: boolean; frame: number; root: FloorPoint | null };
}

/** The state the browser tests read (`window.__walkreach.walk`, see testing.ts). */
export interface WalkStateView {
  open: boolean;
  mode: WalkToolMode;
  planning: boolean;
  plans: number;
  error: string | null;
  messages: string[];
  result: WalkPlan | null;
  path: FloorPoint[];
  stale: boolean;
  playing: boolean;
  frame: number;
  frames: number;
  rootNow: FloorPoint | null;
  progress: number | null;
  roundTripMs: number | null;
  /** Time of the plan's core call inside the worker (search, motion, reply), ms. */
  workerMs: number | null;
  drawing: boolean;
  /** The walk's mean floor speed is under 0.6 m/s and the graph has clips that stand: the
   *  names of those clips (the panel offers to plan without them); null otherwise. */
  dawdling: string[] | null;
  /** Walks shown while a drag of the path went on (planned for the path as it was then, or a
   *  moment before when the hand moved on meanwhile; the plan of the path let go is shown
   *  after). */
  livePlans: number;
  /** Walks planned while a drag went on that arrived standing (none should: those plans skip
   *  the arrival). */
  liveStands: number;
  /** A checksum of the walk's pose buffer (the sum of its floats, in order), to tell two
   *  motions apart; 0 before a walk. */
  poseChecksum: number;
}

/** The path as the user made it. */
interface PathModel {
  kind: 'draw' | 'points';
  /** draw: the smoothed, resampled stroke; points: the clicked corners. */
  control: FloorPoint[];
}

type Gesture =
  | { kind: 'stroke'; pointerId: number; raw: FloorPoint[] }
  | { kind: 'edit'; pointerId: number; index: number; from: FloorPoint; original: PathModel; moved: boolean }
  | { kind: 'click'; pointerId: number; x: number; y: number };

/** Pixels within which a press picks the path (to drag it) rather than starting a new one. */
const PICK_PX = 11;
/** Freehand edits bend the path over about this much arc either side (Gaussian σ, m). */
const EDIT_SIGMA = 0.55;
/** A freehand path shows a drag handle about every this many metres. */
const HANDLE_SPACING = 1.0;
const REPLAN_DELAY_MS = 300;
/** A walk slower than this on average (m/s) dawdles: the slowest walking clip does 0.9 m/s. */
const DAWDLE_SPEED = 0.6;
/** A clip whose root stands still (under 0.3 m/s) this share of its time is a standing clip. */
const STANDING_SHARE = 0.1;
/** Default area framed when there is no path yet (the floor ahead of the origin). */
const DEFAULT_AREA = { minX: -2.5, maxX: 2.5, minZ: -1, maxZ: 5 };

const HINTS: Record<WalkToolMode, string> = {
  draw: 'Draw: press and drag on the floor, release to plan. Drag a white handle (or any point of the path) to bend it. Right-drag pans, the wheel zooms.',
  points: 'Points: click points on the floor; double-click or Enter finishes (Backspace removes the last, Esc cancels). Drag a handle to move a corner.',
  view: 'Move view: drag to turn the camera, right-drag to pan, wheel to zoom. Pick Draw or Points to draw a path.',
};



function capitalize(text: string): string {
  return text.charAt(0).toUpperCase() + text.slice(1);
}

/** The core's words for a refused plan, with what to do about it. */
function explain(message: string): string {
  if (/^no motion graph|motion graph has no walk/.test(message)) {
    return `Build a graph first: ${message}. (The inspector's "Build graph", or a higher threshold.)`;
  }
  if (/path (is empty|has one point)/.test(message)) {
    return `${capitalize(message)}. Draw at least two points: press and drag on the floor (Draw), or click two or more points and double-click (Points).`;
  }
  return capitalize(message);
}

const number = new Intl.NumberFormat('en-US');

/** How much the feet skate (the core's `quality::skate`), as the panels say it: held, with
 *  the motion as the graph plays it beside. */
export function feetText(skate: Skate, raw: Skate, held: boolean): string {
  const text = (s: Skate): string => `${s.contact_speed_cm_s.toFixed(2)} cm/s · sliding ${(100 * s.sliding_share).toFixed(1)} %`;
  return held ? `${text(skate)} (as the graph plays it: ${text(raw)})` : text(skate);
}

export class WalkTool {
  private readonly ui = {
    bar: byId<HTMLDivElement>('walk-bar'),
    tools: Array.from(document.querySelectorAll<HTMLButtonElement>('#walk-bar [data-tool]')),
    hint: byId<HTMLParagraphElement>('walk-tool-hint'),
    clear: byId<HTMLButtonElement>('walk-clear'),
    fit: byId<HTMLButtonElement>('walk-fit'),
    legend: byId<HTMLDivElement>('walk-legend'),
    panel: byId<HTMLElement>('walk-panel'),
    plan: byId<HTMLButtonElement>('walk-plan'),
    status: byId<HTMLDivElement>('walk-status'),
    statusText: byId<HTMLSpanElement>('walk-status-text'),
    progress: byId<HTMLProgressElement>('walk-progress'),
    message: byId<HTMLDivElement>('walk-message'),
    stats: byId<HTMLDListElement>('walk-stats'),
    notes: byId<HTMLUListElement>('walk-notes'),
    download: byId<HTMLButtonElement>('walk-download'),
    downloadBvh: byId<HTMLButtonElement>('walk-download-bvh'),
    downloadNote: byId<HTMLSpanElement>('walk-download-note'),
    horizon: byId<HTMLInputElement>('walk-horizon'),
    advice: byId<HTMLDivElement>('walk-advice'),
    adviceText: byId<HTMLParagraphElement>('walk-advice-text'),
    adviceButton: byId<HTMLButtonElement>('walk-advice-button'),
    commit: byId<HTMLInputElement>('walk-commit'),
    tolerance: byId<HTMLInputElement>('walk-tolerance'),
    taskCap: byId<HTMLInputElement>('walk-task-cap'),
    exact: byId<HTMLInputElement>('walk-exact'),
    workers: byId<HTMLInputElement>('walk-workers'),
    plantFeet: byId<HTMLInputElement>('walk-plant-feet'),
    arrive: byId<HTMLInputElement>('walk-arrive'),
  };
  private readonly layer = new PathLayer();
  private open = false;
  private opened = false;
  private mode: WalkToolMode = 'draw';
  private model: PathModel | null = null;
  /** Corners of a polyline being clicked (Points), before it is finished. */
  private clicking: FloorPoint[] | null = null;
  private gesture: Gesture | null = null;
  private hover: FloorPoint | null = null;

  private planning = false;
  /** A newer path came while a plan ran: plan again when it returns (the newest path wins). */
  private dirty = false;
  private livePlans = 0;
  private liveStands = 0;
  private timer: number | null = null;
  private plans = 0;
  private error: string | null = null;
  private readonly messages: string[] = [];
  private progress: number | null = null;
  private result: WalkPlan | null = null;
  /** The path `result` was planned for (as sent). */
  private resultPath: FloorPoint[] = [];
  private roundTripMs: number | null = null;
  private workerMs: number | null = null;
  private walk: WalkPlayback | null = null;
  private skeletonFile = '';
  private waiters: (() => void)[] = [];
  /** Bumped whenever the path changes: a plan that returns for an older version is dropped. */
  private version = 0;
  private debugNext: PlanDebug | null = null;
  /** Standing clips of the graph when the walk shown dawdles (see WalkStateView.dawdling). */
  private dawdling: string[] | null = null;
  private readonly standing = new Map<number, number>();
  private reachHook: ReachHook | null = null;
  private readonly pathListeners: ((path: FloorPoint[]) => void)[] = [];

  constructor(private readonly host: WalkHost) {
    this.layer.group.visible = false;
    host.viewer.add(this.layer.group);
    const ui = this.ui;
    for (const button of ui.tools) {
      button.addEventListener('click', () => this.setMode(button.dataset['tool'] as WalkToolMode));
    }
    ui.clear.addEventListener('click', () => this.clear());
    ui.fit.addEventListener('click', () => this.frame());
    ui.plan.addEventListener('click', () => this.requestPlan(true));
    ui.download.addEventListener('click', () => void this.download(this.walkFormat()));
    ui.downloadBvh.addEventListener('click', () => void this.download('bvh'));
    ui.adviceButton.addEventListener('click', () => void this.planWithoutStanding());
    for (const input of [ui.horizon, ui.commit, ui.tolerance, ui.taskCap, ui.exact, ui.workers, ui.plantFeet, ui.arrive]) {
      input.addEventListener('change', () => {
        ui.tolerance.disabled = ui.exact.checked;
        ui.taskCap.disabled = ui.exact.checked;
        if (this.model) this.requestPlan(false);
      });
    }

    const canvas = host.viewer.canvas;
    canvas.addEventListener('pointerdown', (e) => this.onPointerDown(e));
    canvas.addEventListener('pointermove', (e) => this.onPointerMove(e));
    canvas.addEventListener('pointerup', (e) => this.onPointerUp(e));
    canvas.addEventListener('pointercancel', (e) => this.onPointerCancel(e));
    canvas.addEventListener('pointerleave', () => this.setHover(null));
    canvas.addEventListener('dblclick', (e) => {
      if (this.open && this.mode === 'points') {
        e.preventDefault();
        this.finishPolyline();
      }
    });
    document.addEventListener('keydown', (e) => this.onKey(e));
    this.render();
  }

  // -------------------------------------------------------------------------------------------
  // Public

  get isOpen(): boolean {
    return this.open;
  }

  /** Whether the planner has been opened since the page loaded. */
  get everOpened(): boolean {
    return this.opened;
  }

  /** Shows or hides the planner (bar, panel, floor drawings) and sets up the camera for it. */
  setOpen(open: boolean): void {
    if (open === this.open) return;
    this.open = open;
    if (open) this.opened = true;
    this.cancelGesture();
    const viewer = this.host.viewer;
    viewer.setFloorView(open);
    viewer.setLeftButton(open && this.mode !== 'view' ? 'tool' : 'orbit');
    this.layer.group.visible = open;
    if (open) {
      this.frame();
      if (this.walk) this.host.showWalk(this.walk);
    }
    this.render();
  }

  setMode(mode: WalkToolMode): void {
    this.cancelGesture();
    this.mode = mode;
    this.host.viewer.setLeftButton(this.open && mode !== 'view' ? 'tool' : 'orbit');
    this.render();
  }

  get state(): WalkStateView {
    const shown = this.host.playback(this.walk?.playable ?? null);
    return {
      open: this.open,
      mode: this.mode,
      planning: this.planning || this.timer !== null,
      plans: this.plans,
      error: this.error,
      messages: [...this.messages],
      result: this.result ? (JSON.parse(JSON.stringify(this.result)) as WalkPlan) : null,
      path: this.sentPath().map((p) => [p[0], p[1]] as FloorPoint),
      stale: this.isStale(),
      livePlans: this.livePlans,
      liveStands: this.liveStands,
      playing: shown.shown && shown.playing,
      frame: shown.shown ? shown.frame : 0,
      frames: this.walk?.playable.info.frames ?? 0,
      rootNow: shown.root,
      progress: this.progress,
      roundTripMs: this.roundTripMs,
      workerMs: this.workerMs,
      drawing: this.gesture !== null || this.clicking !== null,
      dawdling: this.dawdling ? [...this.dawdling] : null,
      poseChecksum: this.walk ? this.walk.playable.poses.reduce((sum, v) => sum + v, 0) : 0,
    };
  }

  /** Sets the path as if drawn (tests, the console) and plans it; resolves when planning settles.
   *  `smooth`: treat the points as a freehand stroke (smoothed); otherwise as polyline corners. */
  drawPath(points: readonly FloorPoint[], smooth = false): Promise<void> {
    if (!this.open) this.setOpen(true);
    this.cancelGesture();
    const pts = points.map((p) => [Number(p[0]), Number(p[1])] as FloorPoint);
    const model: PathModel = smooth
      ? { kind: 'draw', control: strokeToPath(pts) }
      : { kind: 'points', control: pts };
    this.submit(model);
    return this.settled();
  }

  /** Plans the path now (the Walk button); resolves when planning settles. `debug` (tests): a
   *  fault the plan meets (see protocol.ts). */
  plan(debug: PlanDebug | null = null): Promise<void> {
    this.debugNext = debug;
    this.requestPlan(true);
    return this.settled();
  }

  /** Resolves once no plan is running or waiting. */
  settled(): Promise<void> {
    if (!this.planning && this.timer === null) return Promise.resolve();
    return new Promise((resolve) => this.waiters.push(resolve));
  }

  /** The core was restarted after a crash: the new worker holds no walk (the page keeps its). */
  coreRestarted(): void {
    this.render();
  }

  // -------------------------------------------------------------------------------------------
  // The path

  /** The path as the planner gets it (resampled), or [] when there is none. */
  private sentPath(): FloorPoint[] {
    const m = this.model;
    if (!m) return [];
    return m.kind === 'points' ? polylineToPath(m.control) : m.control.map((p) => [p[0], p[1]] as FloorPoint);
  }

  private isStale(): boolean {
    const now = this.sentPath();
    const then = this.resultPath;
    if (!this.result) return now.length > 0;
    return now.length !== then.length || now.some((p, i) => distance(p, then[i]!) > 1e-9);
  }

  /** A finished stroke, polyline or programmatic path: becomes the path if it has two distinct
   *  points, else the previous path stays and the core's words say why. */
  private submit(model: PathModel): void {
    if (distinctPoints(model.control) < 2) {
      // Ask the core anyway: its words say what is wrong; it keeps its walk, the page its path.
      this.planRejected(model.control.length === 0 ? [] : dedupe(model.control));
      this.drawLayer();
      return;
    }
    this.model = model;
    this.version += 1;
    this.drawLayer();
    this.requestPlan(true);
    const control = model.control.map((p) => [p[0], p[1]] as FloorPoint);
    for (const listener of this.pathListeners) listener(control);
  }

  /** Calls `listener` with the path's control points (a polyline's corners, a stroke's
   *  smoothed points) each time a path is made or edited (the scene's task list follows the
   *  task being edited). */
  onPathChange(listener: (path: FloorPoint[]) => void): void {
    this.pathListeners.push(listener);
  }

  /** Takes the path and the walk off the floor (as Clear does). */
  clearPath(): void {
    this.clear();
  }

  /** The path's control points now ([] without one). */
  get controlPoints(): FloorPoint[] {
    return (this.model?.control ?? []).map((p) => [p[0], p[1]] as FloorPoint);
  }

  /** Puts `points` up for editing as they are (a few corners as a polyline, a dense path as a
   *  stroke) and plans them; resolves when planning settles. */
  editPath(points: readonly FloorPoint[]): Promise<void> {
    if (!this.open) this.setOpen(true);
    this.cancelGesture();
    const control = points.map((p) => [p[0], p[1]] as FloorPoint);
    const dense = control.length > 2 && pathLength(control) / (control.length - 1) < 2 * SAMPLE_STEP;
    this.submit({ kind: dense ? 'draw' : 'points', control });
    return this.settled();
  }

  private clear(): void {
    this.cancelGesture();
    this.model = null;
    this.version += 1;
    this.result = null;
    this.resultPath = [];
    this.dawdling = null;
    this.error = null;
    this.clearTimer();
    this.drawLayer();
    this.render();
    this.settle();
  }

  /** Handles: a polyline's corners; a freehand path's ends and a point about every metre. */
  private handleIndices(): number[] {
    const m = this.model;
    if (!m) return [];
    if (m.kind === 'points') return m.control.map((_, i) => i);
    const n = m.control.length;
    const every = Math.max(1, Math.round(HANDLE_SPACING / 0.15));
    const out: number[] = [];
    for (let i = 0; i < n - 1; i += every) out.push(i);
    if (n > 0) out.push(n - 1);
    return out;
  }

  private drawLayer(): void {
    const g = this.gesture;
    if (g?.kind === 'stroke') {
      this.layer.setTarget([]);
      this.layer.setPreview(g.raw);
      this.layer.setHandles([], []);
    } else if (this.clicking) {
      const preview = this.hover ? [...this.clicking, this.hover] : this.clicking;
      this.layer.setTarget([]);
      this.layer.setPreview(preview);
      this.layer.setHandles(this.clicking, this.clicking.map((_, i) => i));
    } else {
      this.layer.setPreview([]);
      this.layer.setTarget(this.sentPath());
      this.layer.setHandles(this.model?.control ?? [], this.handleIndices());
    }
    this.layer.setPlanned(this.result && !(g?.kind === 'stroke') && !this.clicking ? this.rootTrack() : null);
  }

  /** The walk's root on the floor, frame by frame. */
  private rootTrack(): FloorPoint[] {
    const walk = this.walk;
    if (!walk) return [];
    const joints = walk.skeleton.info.joints.length;
    const poses = walk.playable.poses;
    const out: FloorPoint[] = [];
    for (let f = 0; f < walk.playable.info.frames; f++) {
      const i = f * joints * POSE_STRIDE;
      out.push([poses[i] ?? 0, poses[i + 2] ?? 0]);
    }
    return out;
  }

  /** Frames the path and the walk (or the floor ahead of the origin when there is none). */
  private frame(): void {
    // A walk-and-reach: the target with its reach range (about the arm chain's length) too.
    const t = this.result?.reach?.target;
    const around: FloorPoint[] = t
      ? [
          [t[0] - 1.3, t[2] - 1.3],
          [t[0] + 1.3, t[2] + 1.3],
        ]
      : [];
    const b = bounds(this.sentPath(), this.result ? this.rootTrack() : [], around);
    this.host.viewer.frameFloor(b ?? DEFAULT_AREA);
  }

  // -------------------------------------------------------------------------------------------
  // Pointer input

  private floorAt(e: PointerEvent | MouseEvent): FloorPoint | null {
    return this.host.viewer.floorPoint(e.clientX, e.clientY);
  }

  /** The path point (index into the model's control points) within PICK_PX of the pointer. */
  private pick(e: PointerEvent): number | null {
    const m = this.model;
    if (!m) return null;
    const viewer = this.host.viewer;
    let best: number | null = null;
    let bestD = PICK_PX;
    // Handles first (a polyline's corners are all handles; a freehand path's every point counts).
    const consider = (i: number, slack: number): void => {
      const p = m.control[i];
      if (!p) return;
      const s = viewer.floorToScreen(p[0], p[1]);
      if (!s) return;
      const d = Math.hypot(s.x - e.clientX, s.y - e.clientY) - slack;
      if (d < bestD) {
        bestD = d;
        best = i;
      }
    };
    for (const i of this.handleIndices()) consider(i, 4);
    if (m.kind === 'draw') m.control.forEach((_, i) => consider(i, 0));
    return best;
  }

  private onPointerDown(e: PointerEvent): void {
    if (!this.open || this.mode === 'view' || e.button !== 0 || this.gesture) return;
    const at = this.floorAt(e);
    if (!at) return;
    e.preventDefault();
    this.host.viewer.canvas.setPointerCapture(e.pointerId);
    const picked = this.clicking ? null : this.pick(e);
    if (picked !== null && this.model) {
      const original: PathModel = { kind: this.model.kind, control: this.model.control.map((p) => [p[0], p[1]] as FloorPoint) };
      this.gesture = { kind: 'edit', pointerId: e.pointerId, index: picked, from: at, original, moved: false };
    } else if (this.mode === 'draw') {
      this.gesture = { kind: 'stroke', pointerId: e.pointerId, raw: [at] };
    } else {
      this.gesture = { kind: 'click', pointerId: e.pointerId, x: e.clientX, y: e.clientY };
    }
    this.drawLayer();
    this.render();
  }

  private onPointerMove(e: PointerEvent): void {
    if (!this.open) return;
    const g = this.gesture;
    const at = this.floorAt(e);
    if (!g) {
      if (this.mode === 'view') return;
      // Hovering: light the path point a press would pick; rubber-band a polyline in progress.
      const picked = this.clicking ? null : this.pick(e);
      this.layer.setHot(picked ?? -1);
      this.host.viewer.canvas.style.cursor = picked !== null ? 'grab' : 'crosshair';
      if (this.clicking) this.setHover(at);
      return;
    }
    if (e.pointerId !== g.pointerId || !at) return;
    if (g.kind === 'stroke') {
      const last = g.raw.at(-1)!;
      if (distance(last, at) >= 0.02) {
        g.raw.push(at);
        this.layer.setPreview(g.raw);
      }
    } else if (g.kind === 'edit') {
      const dx = at[0] - g.from[0];
      const dz = at[1] - g.from[1];
      g.moved = g.moved || Math.hypot(dx, dz) > 0.01;
      this.version += 1;
      this.model =
        g.original.kind === 'points'
          ? { kind: 'points', control: g.original.control.map((p, i) => (i === g.index ? [p[0] + dx, p[1] + dz] : p)) }
          : { kind: 'draw', control: softMove(g.original.control, g.index, dx, dz, EDIT_SIGMA) };
      this.host.viewer.canvas.style.cursor = 'grabbing';
      this.drawLayer();
      // Re-plan while dragging: the newest path is planned as soon as the worker is free.
      this.requestPlan(true);
    } else if (this.clicking) {
      this.setHover(at);
    }
  }

  private onPointerUp(e: PointerEvent): void {
    const g = this.gesture;
    if (!g || e.pointerId !== g.pointerId) return;
    this.gesture = null;
    const at = this.floorAt(e);
    if (g.kind === 'stroke') {
      if (at && distance(g.raw.at(-1)!, at) >= 0.005) g.raw.push(at);
      this.submit({ kind: 'draw', control: strokeToPath(g.raw) });
    } else if (g.kind === 'edit') {
      if (g.moved && this.model) {
        if (this.model.kind === 'draw') {
          this.model = { kind: 'draw', control: resample(this.model.control) };
          this.version += 1;
        }
        this.requestPlan(true);
      }
      this.drawLayer();
    } else if (g.kind === 'click') {
      // A click (not a drag) adds a corner to the polyline.
      if (at && Math.hypot(e.clientX - g.x, e.clientY - g.y) < 6) {
        this.clicking = dedupe([...(this.clicking ?? []), at]);
        this.hover = at;
      }
      this.drawLayer();
    }
    this.render();
  }

  private onPointerCancel(e: PointerEvent): void {
    if (this.gesture && e.pointerId === this.gesture.pointerId) this.cancelGesture();
  }

  private onKey(e: KeyboardEvent): void {
    if (!this.open) return;
    const target = e.target as HTMLElement | null;
    if (target?.closest('input, select, textarea')) return;
    if (this.clicking) {
      if (e.key === 'Enter') {
        e.preventDefault();
        this.finishPolyline();
      } else if (e.key === 'Escape') {
        e.preventDefault();
        this.cancelGesture();
      } else if (e.key === 'Backspace' || e.key === 'Delete') {
        e.preventDefault();
        this.clicking.pop();
        if (this.clicking.length === 0) this.clicking = null;
        this.drawLayer();
        this.render();
      }
    } else if (e.key === 'Escape' && this.gesture) {
      e.preventDefault();
      this.cancelGesture();
    }
  }

  private finishPolyline(): void {
    const corners = this.clicking;
    if (!corners) return;
    this.clicking = null;
    this.hover = null;
    this.submit({ kind: 'points', control: corners });
    this.render();
  }

  /** Drops a stroke, edit or polyline in progress (an edit goes back to the path before it). */
  private cancelGesture(): void {
    const g = this.gesture;
    if (g?.kind === 'edit' && g.moved) {
      this.model = g.original;
      this.version += 1;
    }
    this.gesture = null;
    this.clicking = null;
    this.hover = null;
    this.host.viewer.canvas.style.cursor = '';
    this.drawLayer();
    this.render();
  }

  private setHover(at: FloorPoint | null): void {
    this.hover = at;
    if (this.clicking) this.drawLayer();
    else this.layer.setHot(-1);
  }

  // -------------------------------------------------------------------------------------------
  // Planning

  private clearTimer(): void {
    if (this.timer !== null) window.clearTimeout(this.timer);
    this.timer = null;
  }

  /** The search settings as the panel has them; `live`: for a plan while a drag goes on, which
   *  does not arrive standing (the approach to a stand costs two to three times the plain walk:
   *  see the README), so that the walk keeps up with the hand; the plan once it is let go does. */
  private params(live: boolean): WalkParamsIn {
    const commit = Number(this.ui.commit.value);
    const search = {
      exact: this.ui.exact.checked,
      tolerance_cm: Number(this.ui.tolerance.value),
      task_cap: Number(this.ui.taskCap.value),
      workers: Number(this.ui.workers.value),
      plant_feet: this.ui.plantFeet.checked,
      arrive: this.ui.arrive.checked && !live,
    };
    // Sent as typed: the core checks them and says what is wrong. A walk to a target keeps the
    // core's own (shorter) horizon.
    const reach = this.reachHook?.request() ?? null;
    if (reach) return { commit_s: commit, ...search, reach };
    return { horizon_s: Number(this.ui.horizon.value), commit_s: commit, ...search };
  }

  /** The path and the settings as the panel has them, with the reach target if the reach
   *  tool has one (for the search's step-through), or why there is nothing to search. */
  searchInput(): { points: FloorPoint[]; params: WalkParamsIn } | string {
    const points = this.state.path;
    const { workers: _, ...params } = this.params(false);
    if (points.length < 2 && !params.reach) return 'draw a path on the floor first (or set a target to reach): the search is recorded along it';
    return { points, params };
  }

  /** Lets the reach tool add its target to every plan and see every result. */
  attachReach(hook: ReachHook): void {
    this.reachHook = hook;
  }

  /** Plans now (the reach tool's button: the path may be empty for a direct approach). */
  planNow(): Promise<void> {
    if (!this.open) this.setOpen(true);
    this.requestPlan(true);
    return this.settled();
  }

  /** Plans the current path now (`immediate`) or after a short pause (edits). */
  private requestPlan(immediate: boolean): void {
    this.clearTimer();
    if (!immediate) {
      this.timer = window.setTimeout(() => {
        this.timer = null;
        this.requestPlan(true);
      }, REPLAN_DELAY_MS);
      this.render();
      return;
    }
    if (this.planning) {
      this.dirty = true;
      return;
    }
    this.runPlan(this.sentPath(), true);
  }

  /** A path with fewer than two points: sent for the core's words; nothing else changes. */
  private planRejected(points: FloorPoint[]): void {
    if (this.planning) {
      // The core's words for this are known without asking twice.
      this.fail(
        explain(
          points.length === 0
            ? 'the path is empty: draw a path on the floor (at least two points)'
            : 'the path has one point: it needs at least two distinct points',
        ),
        true,
      );
      return;
    }
    this.runPlan(points, false);
  }

  private runPlan(points: FloorPoint[], adopt: boolean): void {
    this.planning = true;
    this.progress = 0;
    const debug = this.debugNext;
    this.debugNext = null;
    const version = this.version;
    const live = this.gesture?.kind === 'edit';
    this.render();
    this.host.enqueue(async () => {
      try {
        if (!this.host.coreUp()) {
          this.fail('the core is not running (it is restarting or stopped): plan again in a moment');
          return;
        }
        const result = await this.host.client.planWalk(
          points,
          this.params(live),
          (_stage, fraction) => {
            this.progress = fraction;
            this.renderStatus();
          },
          debug,
        );
        const skeleton = this.host.graphSkeleton();
        if (!adopt || !skeleton) {
          if (!skeleton) this.fail('the walk came back for a graph the page no longer shows: plan again');
          return;
        }
        // The path changed meanwhile (edited, redrawn, cleared): this walk is for an old one.
        // While a drag goes on it is shown all the same (the walk follows the hand); the plan
        // of the newest path follows.
        const dragging = this.gesture?.kind === 'edit';
        if ((this.dirty || version !== this.version) && !dragging) return;
        if (dragging) this.livePlans += 1;
        if (live && result.plan.ending?.kind === 'standing') this.liveStands += 1;
        this.plans += 1;
        this.error = null;
        this.result = result.plan;
        this.resultPath = points;
        this.roundTripMs = result.roundTripMs;
        this.workerMs = result.workerMs;
        this.skeletonFile = skeleton.file.name;
        const fps = result.plan.fps;
        const frames = Math.max(1, Math.floor(result.poses.length / (skeleton.info.joints.length * POSE_STRIDE)));
        this.walk = {
          skeleton,
          playable: {
            key: -2,
            name: 'Walk',
            poses: result.poses,
            fps,
            info: { frames, duration: frames / fps },
            loop: false,
            footprints: result.plan.footprints,
          },
        };
        this.dawdling = result.plan.reach ? null : this.standingClipsIfDawdling(result.plan);
        this.reachHook?.result(result.plan, result.poses, skeleton.info.joints.length);
        this.drawLayer();
        // A direct walk-and-reach has no drawn path to frame: frame the walk.
        if (result.plan.reach && !this.model && this.open) this.frame();
        if (this.open) this.host.showWalk(this.walk);
      } catch (thrown) {
        if (thrown instanceof CrashError) {
          this.fail(`the core crashed while planning (${thrown.message}). The walk shown is kept; plan again once the core is back`);
        } else {
          this.fail(explain(messageOf(thrown)), true);
        }
      } finally {
        this.planning = false;
        this.progress = null;
        if (this.dirty) {
          this.dirty = false;
          this.requestPlan(true);
        }
        this.render();
        this.settle();
      }
    });
  }

  /** The graph's standing clips, if the walk dawdles (slower than DAWDLE_SPEED on average). */
  private standingClipsIfDawdling(plan: WalkPlan): string[] | null {
    const seconds = plan.frames / plan.fps;
    if (!(seconds > 0) || plan.arc_length_m / seconds >= DAWDLE_SPEED) return null;
    const names = this.host.graphClips().filter((c) => this.standingShareOf(c) > STANDING_SHARE).map((c) => c.name);
    return names.length > 0 ? names : null;
  }

  private standingShareOf(clip: ClipEntry): number {
    let share = this.standing.get(clip.key);
    if (share === undefined) {
      const joints = this.host.graphSkeleton()?.info.joints.length ?? 1;
      share = standingShare(clip.poses, joints, clip.fps);
      this.standing.set(clip.key, share);
    }
    return share;
  }

  /** Rebuilds the graph without its standing clips, then plans the path again. */
  private async planWithoutStanding(): Promise<void> {
    const standing = this.dawdling;
    if (!standing) return;
    const keep = this.host.graphClips().map((c) => c.name).filter((n) => !standing.includes(n));
    if (keep.length === 0) return;
    this.dawdling = null;
    this.planning = true; // shown as busy through the build
    this.render();
    try {
      await this.host.rebuildGraph(keep);
    } catch (thrown) {
      this.fail(`could not rebuild the graph: ${messageOf(thrown)}`);
    } finally {
      this.planning = false;
    }
    this.requestPlan(true);
  }

  private fail(message: string, explained = false): void {
    this.error = explained ? message : capitalize(message) + (message.endsWith('.') ? '' : '.');
    this.messages.push(this.error);
    this.render();
  }

  private settle(): void {
    if (this.planning || this.timer !== null) return;
    for (const resolve of this.waiters.splice(0)) resolve();
  }

  /** The walk downloads as BVH when its skeleton came from BVH files, else as AMC (and, from
   *  the second button, as BVH with a joint per ASF bone). */
  private walkFormat(): WalkFormat {
    return this.host.graphSkeleton()?.bvhUnits ? 'bvh' : 'amc';
  }

  private async download(format: WalkFormat): Promise<void> {
    const plan = this.result;
    if (!plan) return;
    try {
      const text = await this.host.client.walkFile('walk', format);
      const url = URL.createObjectURL(new Blob([text], { type: 'text/plain' }));
      const a = document.createElement('a');
      a.href = url;
      a.download = `walk.${format}`;
      document.body.append(a);
      a.click();
      a.remove();
      window.setTimeout(() => URL.revokeObjectURL(url), 10_000);
    } catch (thrown) {
      if (thrown instanceof CrashError) return;
      this.fail(`could not write the walk as ${format.toUpperCase()}: ${messageOf(thrown)} (plan the walk again)`);
    }
  }

  // -------------------------------------------------------------------------------------------
  // Rendering the panel

  private render(): void {
    const ui = this.ui;
    ui.bar.hidden = !this.open;
    ui.legend.hidden = !this.open;
    ui.panel.hidden = !this.open;
    for (const button of ui.tools) button.setAttribute('aria-pressed', String(button.dataset['tool'] === this.mode));
    ui.hint.textContent = HINTS[this.mode];
    const canvas = this.host.viewer.canvas;
    if (!this.gesture) canvas.style.cursor = this.open && this.mode !== 'view' ? 'crosshair' : '';
    ui.clear.disabled = !this.model && !this.clicking;
    ui.plan.disabled = false;
    ui.download.disabled = !this.result;
    const format = this.walkFormat();
    ui.download.textContent = `Download walk.${format}`;
    // From an ASF, BVH too: the core writes a joint per bone, in metres.
    ui.downloadBvh.hidden = format === 'bvh';
    ui.downloadBvh.disabled = !this.result;
    ui.downloadNote.textContent = this.result
      ? format === 'bvh'
        ? `at ${this.result.fps} fps, on ${this.skeletonFile}'s hierarchy and units`
        : `at ${this.result.fps} fps (stated in the file), on ${this.skeletonFile}; the BVH has a joint per bone, in metres`
      : 'Plan a walk first.';
    const d = this.dawdling;
    ui.advice.hidden = !d || !this.result;
    if (d && this.result) {
      const seconds = this.result.frames / this.result.fps;
      ui.adviceText.textContent =
        `The walk dawdles: ${seconds.toFixed(0)} s for ${this.result.path_length_m.toFixed(1)} m. Standing still costs ` +
        `almost nothing in f(w) (the root stays on the path's point for the arc length it has walked), so the ` +
        `search waits in place, using the clips that stand: ${d.join(', ')}.`;
      ui.adviceButton.textContent = `Plan without ${d.join(', ')}`;
    }
    ui.message.hidden = this.error === null;
    ui.message.textContent = this.error ?? '';
    this.renderStatus();
    this.renderStats();
  }

  private renderStatus(): void {
    const ui = this.ui;
    const busy = this.planning;
    ui.status.classList.toggle('busy', busy);
    ui.progress.hidden = !busy;
    ui.progress.value = this.progress ?? 0;
    let text: string;
    if (busy) text = `Searching the graph… ${Math.round((this.progress ?? 0) * 100)} % of the path`;
    else if (this.timer !== null) text = 'Path changed: planning again…';
    else if (this.clicking) text = `${this.clicking.length} point${this.clicking.length === 1 ? '' : 's'}: double-click or Enter to finish.`;
    else if (!this.model && this.result?.reach) text = `Walked straight toward the target and reached for it: ${(this.result.frames / this.result.fps).toFixed(2)} s.`;
    else if (!this.model) text = 'No path yet: draw one on the floor.';
    else if (this.result && !this.isStale()) text = `Walk planned: ${(this.result.frames / this.result.fps).toFixed(2)} s along ${pathLength(this.resultPath).toFixed(2)} m.`;
    else text = 'Press Walk to plan this path.';
    ui.statusText.textContent = text;
  }

  private renderStats(): void {
    const ui = this.ui;
    const r = this.result;
    ui.stats.hidden = !r;
    ui.notes.hidden = !r || r.notes.length === 0;
    if (!r) {
      ui.stats.replaceChildren();
      ui.notes.replaceChildren();
      return;
    }
    const seconds = r.frames / r.fps;
    const transitions = r.edges.filter((e) => e.kind === 'transition').length;
    const pieces = r.edges.length - transitions;
    const faster = r.stats.ms > 0 ? seconds / (r.stats.ms / 1000) : Infinity;
    const rows: [string, string, string?, string?][] = [
      ['Deviation', `mean ${r.mean_deviation_cm.toFixed(1)} cm · max ${r.max_deviation_cm.toFixed(1)} cm`, 'walk-deviation',
        'Floor distance between the root and the path point at the same arc length, over the frames'],
      ['Last 2 m', `mean ${r.end_mean_deviation_cm.toFixed(1)} cm · max ${r.end_max_deviation_cm.toFixed(1)} cm`, 'walk-end-deviation',
        "The same over the frames compared with the path's last 2 m: the end of the path is part of the path"],
      ['Distance', `path ${r.path_length_m.toFixed(2)} m · root ${r.arc_length_m.toFixed(2)} m`],
      ['Walk', `${r.frames} frames = ${seconds.toFixed(2)} s at ${r.fps} fps; ${pieces} clip piece${pieces === 1 ? '' : 's'}, ${transitions} transition${transitions === 1 ? '' : 's'}`],
      ['Search', `${number.format(r.stats.expanded)} expanded · ${number.format(r.stats.cut)} cut · ${r.stats.committed_steps} commits · ${r.stats.ms.toFixed(0)} ms · ${r.stats.threads} worker${r.stats.threads === 1 ? '' : 's'}`, 'walk-search',
        'Expanded: walks extended by one edge. Cut: walks abandoned because their f, plus a lower bound on what the rest must cost, reached the best complete walk (less the tolerance). Commits: horizon searches whose first part was kept. Workers: how many searched the tasks of each horizon side by side. Time measured by the core in the worker' +
          (r.timings_ms.tables !== null ? `; the search's tables for this graph took ${r.timings_ms.tables.toFixed(0)} ms, once` : '') + '.'],
      ['Guarantee', capitalize(r.guarantee), 'walk-guarantee',
        r.stats.guarantee.tolerance_cm === 0 && r.stats.guarantee.tolerance_share === 0
          ? 'Exact branch and bound: no walk of any horizon is better than the one kept'
          : "The default search: no walk of a horizon is better than the one kept by more than this (the horizon scheme itself, exact or not, is not a global optimum)"],
      ['Speed', `${Number.isFinite(faster) ? faster.toFixed(faster < 10 ? 1 : 0) : '∞'}× faster than real time`, 'walk-speed',
        `${seconds.toFixed(2)} s of walk planned in ${r.stats.ms.toFixed(0)} ms${this.roundTripMs !== null ? `; the worker's call ${(this.workerMs ?? 0).toFixed(0)} ms, the page's round trip ${this.roundTripMs.toFixed(0)} ms` : ''}`],
      ['f(w)', `${r.f.toFixed(2)} m`, '', 'Σ g(w, e): the deviations of all frames added up (m)'],
    ];
    if (r.skate && r.raw_skate) {
      rows.push(['Feet', feetText(r.skate, r.raw_skate, r.cleanup !== null), 'walk-feet',
        'How much the feet skate: the weighted contact speed (Zhang et al. 2018: each foot joint\'s floor speed, weighted by how near the floor it is) and the share of frames in which a foot on the floor slides faster than 10 cm/s' +
          (r.cleanup ? `. The cleanup moved a foot by up to ${(100 * r.cleanup.max_offset_m).toFixed(1)} cm and lowered the hips by up to ${(100 * r.cleanup.max_root_drop_m).toFixed(1)} cm` : '')]);
    }
    if (r.ending) rows.push(endRow(r.ending, r.fps));
    ui.stats.replaceChildren(
      ...rows.flatMap(([label, value, testid, title]) => {
        const dt = document.createElement('dt');
        dt.textContent = label;
        const dd = document.createElement('dd');
        dd.textContent = value;
        if (testid) dd.dataset['testid'] = testid;
        if (title) dt.title = dd.title = title;
        return [dt, dd];
      }),
    );
    ui.stats.classList.toggle('stale', this.isStale());
    ui.notes.replaceChildren(
      ...r.notes.map((n) => {
        const li = document.createElement('li');
        li.textContent = capitalize(n);
        return li;
      }),
    );
  }
}

/** The panel's End row: how the walk's motion ends. */
function endRow(e: Ending, fps: number): [string, string, string, string] {
  switch (e.kind) {
    case 'standing':
      return ['End', 'standing at the path\'s end', 'walk-end',
        `The search planned the approach to a stand (a clip that stops) near the path's end, facing ${e.turned_deg.toFixed(0)}° from the way it ends; the walk's last ${e.settle_s.toFixed(1)} s were then shifted ${(100 * e.moved_m).toFixed(0)} cm onto the end, the feet held where they land`];
    case 'double_support': {
      const s = Math.abs(e.shift) / fps;
      return ['End', `both feet on the floor, ${s.toFixed(2)} s ${e.shift < 0 ? 'before' : 'after'} the path's end`, 'walk-end',
        "The walk does not stand at the end (arriving is off, the library has no clip that stops, or no stand fits the path: the notes say which), so it ends at the double support nearest where it reaches the path's end, not mid-stride"];
    }
    case 'goal':
      return ['End', 'at the reach', 'walk-end', 'The walk ends where the hand reaches'];
    case 'path_end':
      return ['End', "where the walk reaches the path's end", 'walk-end', 'No double support was found near the end'];
  }
}
