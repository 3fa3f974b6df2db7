/**
 * The motion-graph inspector: builds Kovar's motion graph over the clips of one skeleton (in
 * the worker), draws it (clips as bars, transitions as arcs, what pruning removed in grey),
 * shows the distance matrix of a pair of clips and of all clips, and plays a clicked
 * transition in the 3D view.
 *
 * The worker holds the last build (distances and minima); the threshold slider re-thresholds it
 * there (no distances recomputed). Bad input never empties the panel: a rejected build keeps the
 * previous graph (the worker keeps it too) and says why; a threshold with no graph keeps the last
 * graph drawn faded under the core's message ("raise the threshold…").
 */

import { CrashError, type CoreClient, type GraphResult, type PageGraph } from '../core-client';
import type { GraphJson, GraphParamsIn, GraphStats, GraphTimings, PairMinimum, TransitionInfo } from '../core/types';
import type { ClipEntry, Library, SkeletonEntry } from '../library';
import type { BuildDebug } from '../protocol';
import { clipColor, drawLegend, formatCm, niceCeil } from './colors';
import { GraphView, type ArcColoring } from './graph-view';
import { HeatMap, scaleTop, type HeatMinimum } from './heatmap';
import { PruneSteps } from './prune-steps';
import { byId, messageOf } from '../util';

/** The slider's range (cm). The number field beside it goes lower, down to FIELD_MIN_CM. */
export const MIN_THRESHOLD_CM = 0.5;
export const MAX_THRESHOLD_CM = 50;
const FIELD_MIN_CM = 0.05;
/** The core's default threshold (graph::DEFAULT_THRESHOLD_CM), asked for until the user sets one. */
const DEFAULT_THRESHOLD_CM = 5;
const SLIDER_STEPS = 1000;
/** The paper's figure for the construction (Kovar et al. 2002, section 5). */
const PAPER = 'the paper: 40 s for 8 clips';

/** Slider position (0…1000) ↔ threshold in cm, on a log scale from 0.5 to 50 cm. */
export function sliderToCm(position: number): number {
  const t = Math.min(1, Math.max(0, position / SLIDER_STEPS));
  const cm = MIN_THRESHOLD_CM * (MAX_THRESHOLD_CM / MIN_THRESHOLD_CM) ** t;
  return Number(cm.toPrecision(cm < 10 ? 2 : 3));
}
export function cmToSlider(cm: number): number {
  const c = Math.min(MAX_THRESHOLD_CM, Math.max(MIN_THRESHOLD_CM, cm));
  return Math.round((Math.log(c / MIN_THRESHOLD_CM) / Math.log(MAX_THRESHOLD_CM / MIN_THRESHOLD_CM)) * SLIDER_STEPS);
}

/** What the page needs to play a transition in the 3D view. */
export interface TransitionPlayback {
  index: number;
  info: TransitionInfo;
  poses: Float32Array;
  skeleton: SkeletonEntry;
  fromName: string;
  toName: string;
  fromColor: string;
  toColor: string;
}

export interface InspectorHost {
  /** A build or a re-threshold is shown (the page keeps the scene's graph settings). */
  graphShown?(): void;
  readonly library: Library;
  readonly client: CoreClient;
  /** Runs `op` after every library change and build queued before it. */
  enqueue(op: () => Promise<void>): void;
  /** Whether the core is running (not restarting, not given up). */
  coreUp(): boolean;
  play(transition: TransitionPlayback): void;
  /** Shows what cell (i, j) of the pair (a, b) is made of (the distance's step view). */
  explainCell(a: number, b: number, i: number, j: number): void;
}

/** Options of `build` (the test hook `buildGraph(opts)` passes them on). */
export interface BuildOptions {
  /** Page names of the clips to include (of the skeleton chosen). */
  clips?: string[];
  fps?: number;
  window?: number;
  thresholdCm?: number;
  /** One per joint, or a preset of the weight table. */
  weights?: number[] | 'all' | 'legs' | 'noHands';
  /** Tests: the core panics once the build has started. */
  debugPanic?: boolean;
  /** Workers sharing the distance pass (absent: one per core). */
  workers?: number;
  /** Tests: the pool's helpers fail at their first batch. */
  failHelpers?: boolean;
}

export type BuildTimings = GraphTimings & { roundTrip: number; worker: number };

/** The state the browser tests read (`window.__walkreach.graph`). */
export interface GraphStateView {
  building: boolean;
  builds: number;
  error: string | null;
  /** Every message the inspector has shown, oldest first. */
  messages: string[];
  notes: string[];
  stats: GraphStats | null;
  timings: BuildTimings | null;
  threshold: number;
  /** The core chose the build's threshold for the one asked: what and why (else null). */
  thresholdNote: string | null;
  /** Frames of the build's clips at the working rate (also without a graph), or null. */
  frames: number | null;
  clipNames: string[];
  progress: { stage: string; fraction: number } | null;
  /** The index of the transition played now in the current graph, or null. */
  playing: number | null;
  /** The pruning step shown (0 as built … 4 kept; prune-steps.ts) and its caption, or null. */
  pruneStep: number | null;
  pruneCaption: string | null;
}

interface BuildRequest {
  /** Page clip keys, in graph order. */
  clipKeys: number[];
  params: GraphParamsIn;
  skeletonKey: number;
}

/** The worker's current build, as the page knows it. */
interface Built {
  json: PageGraph;
  /** Graph clip index → library entry. */
  entries: ClipEntry[];
  names: string[];
  skeleton: SkeletonEntry;
  overview: Float32Array | null;
  request: BuildRequest;
}

/** The last graph that had transitions (drawn faded while the threshold gives none). */
interface Shown {
  json: PageGraph;
  names: string[];
}



const LEGS = /^root$|hip|femur|tibia|foot|toe|thigh|leg|ankle/i;
const HANDS = /hand|finger|thumb|wrist/i;

export class Inspector {
  private readonly ui = {
    panel: byId<HTMLElement>('inspector'),
    status: byId<HTMLDivElement>('g-status'),
    statusText: byId<HTMLSpanElement>('g-status-text'),
    progress: byId<HTMLProgressElement>('g-progress'),
    message: byId<HTMLDivElement>('g-message'),
    notes: byId<HTMLDivElement>('g-notes'),
    timings: byId<HTMLParagraphElement>('g-timings'),
    threshold: byId<HTMLInputElement>('g-threshold'),
    thresholdCm: byId<HTMLInputElement>('g-threshold-cm'),
    counts: byId<HTMLDivElement>('g-counts'),
    canvas: byId<HTMLCanvasElement>('g-canvas'),
    tip: byId<HTMLDivElement>('g-tip'),
    coloring: byId<HTMLSelectElement>('g-coloring'),
    legend: byId<HTMLCanvasElement>('g-legend'),
    legendClips: byId<HTMLSpanElement>('g-legend-clips'),
    legendRms: byId<HTMLSpanElement>('g-legend-rms'),
    playing: byId<HTMLParagraphElement>('g-playing'),
    pairA: byId<HTMLSelectElement>('g-pair-a'),
    pairB: byId<HTMLSelectElement>('g-pair-b'),
    pair: byId<HTMLCanvasElement>('g-pair'),
    pairReadout: byId<HTMLParagraphElement>('g-pair-readout'),
    explainPlaying: byId<HTMLButtonElement>('g-explain-playing'),
    pairLegend: byId<HTMLCanvasElement>('g-pair-legend'),
    overview: byId<HTMLCanvasElement>('g-overview'),
    overviewReadout: byId<HTMLParagraphElement>('g-overview-readout'),
    overviewLegend: byId<HTMLCanvasElement>('g-overview-legend'),
    overviewKey: byId<HTMLOListElement>('g-overview-key'),
    skeleton: byId<HTMLSelectElement>('g-skeleton'),
    clips: byId<HTMLUListElement>('g-clips'),
    fps: byId<HTMLInputElement>('g-fps'),
    window: byId<HTMLInputElement>('g-window'),
    windowSeconds: byId<HTMLSpanElement>('g-window-s'),
    weights: byId<HTMLDivElement>('g-weights'),
    build: byId<HTMLButtonElement>('g-build'),
    buildHint: byId<HTMLSpanElement>('g-build-hint'),
  };
  private readonly view: GraphView;
  /** Pruning step by step, drawn on the graph view. */
  private readonly prune: PruneSteps;
  private readonly pairMap: HeatMap;
  private readonly overviewMap: HeatMap;

  private built: Built | null = null;
  private shown: Shown | null = null;
  /** The worker holds `built` (false after a crash until it is rebuilt). */
  private live = false;
  private building = false;
  private builds = 0;
  private error: string | null = null;
  private readonly messages: string[] = [];
  private progress: { stage: string; fraction: number } | null = null;
  private timings: BuildTimings | null = null;
  private lastGood: BuildRequest | null = null;
  /** The threshold asked for (slider); the graph follows it. */
  private threshold = DEFAULT_THRESHOLD_CM;
  /** The user set the threshold (slider, field or API) since clips last arrived: builds use it
   *  as it is. Otherwise a build lets the core choose one where it keeps too little. */
  private thresholdSetByUser = false;
  private thresholdInFlight = false;
  private thresholdWaiters: { cm: number; resolve(): void }[] = [];
  private reThreshold: { ms: number; worker: GraphTimings } | null = null;
  private coloring: ArcColoring = 'rms';
  /** Skeleton group shown in "which clips": the key of its first skeleton entry. */
  private groupKey: number | null = null;
  private readonly excluded = new Set<number>();
  private readonly weightsByGroup = new Map<number, number[]>();
  private pairSel: { a: number; b: number } = { a: 0, b: 0 };
  /** The shown pair; perRow/perCol: frames per heat-map cell (1 unless the core pooled it). */
  private pairData: { a: number; b: number; minima: PairMinimum[]; perRow: number; perCol: number } | null = null;
  private pairSeq = 0;
  /** The transition played now, by its ends (indices change with the threshold). */
  private playing: { from: number; i: number; to: number; j: number } | null = null;
  private settingsChanged = false;

  constructor(private readonly host: InspectorHost) {
    const ui = this.ui;
    this.view = new GraphView(ui.canvas, ui.tip);
    this.prune = new PruneSteps(byId<HTMLDivElement>('g-prune'));
    this.prune.onChange = () => this.drawGraph();
    this.view.onSelect = (index) => void this.playTransition(index).catch(() => undefined);
    this.pairMap = new HeatMap(ui.pair, ui.pairReadout, 280);
    this.overviewMap = new HeatMap(ui.overview, ui.overviewReadout, 250);
    this.pairMap.onPick = (row, col) => this.pickMinimum(row, col);
    ui.explainPlaying.addEventListener('click', () => this.explainPlaying());
    this.overviewMap.onPick = (row, col) => this.pickOverview(row, col);

    ui.threshold.min = '0';
    ui.threshold.max = String(SLIDER_STEPS);
    ui.threshold.value = String(cmToSlider(this.threshold));
    ui.thresholdCm.value = String(this.threshold);
    ui.threshold.addEventListener('input', () => void this.setThreshold(sliderToCm(Number(ui.threshold.value)), 'slider'));
    ui.thresholdCm.addEventListener('change', () => {
      const cm = Number(ui.thresholdCm.value);
      if (Number.isFinite(cm) && cm > 0) void this.setThreshold(Math.min(MAX_THRESHOLD_CM, Math.max(FIELD_MIN_CM, cm)), 'field');
      else ui.thresholdCm.value = String(this.threshold);
    });
    ui.coloring.addEventListener('change', () => {
      this.coloring = ui.coloring.value === 'clip' ? 'clip' : 'rms';
      this.drawGraph();
    });
    ui.pairA.addEventListener('change', () => this.selectPair(Number(ui.pairA.value), this.pairSel.b));
    ui.pairB.addEventListener('change', () => this.selectPair(this.pairSel.a, Number(ui.pairB.value)));
    ui.skeleton.addEventListener('change', () => {
      this.groupKey = Number(ui.skeleton.value);
      this.markChanged();
      this.renderClipChoice();
    });
    const changed = (): void => this.markChanged();
    ui.fps.addEventListener('input', () => {
      this.updateWindowSeconds();
      changed();
    });
    ui.window.addEventListener('input', () => {
      this.updateWindowSeconds();
      changed();
    });
    ui.build.addEventListener('click', () => void this.build().catch(() => undefined));
    for (const button of ui.panel.querySelectorAll<HTMLButtonElement>('button[data-preset]')) {
      button.addEventListener('click', () => {
        this.applyPreset(button.dataset['preset'] as 'all' | 'legs' | 'noHands');
        changed();
      });
    }
    this.updateWindowSeconds();
    this.renderCounts();
    this.renderStatus();
    this.renderMessage();
    new ResizeObserver(() => {
      this.drawLegends();
    }).observe(ui.panel);
  }

  // -------------------------------------------------------------------------------------------
  // State for tests

  get state(): GraphStateView {
    return {
      building: this.building,
      builds: this.builds,
      error: this.error,
      messages: [...this.messages],
      notes: [...(this.built?.json.notes ?? [])],
      stats: this.built?.json.stats ? { ...this.built.json.stats } : null,
      timings: this.timings ? { ...this.timings } : null,
      threshold: this.threshold,
      thresholdNote: this.built?.json.threshold_note ?? null,
      frames: this.built?.json.frames ?? null,
      clipNames: [...(this.built?.names ?? [])],
      progress: this.progress ? { ...this.progress } : null,
      playing: this.playingIndex(),
      pruneStep: this.prune.step,
      pruneCaption: this.prune.text,
    };
  }

  /** The skeleton of the graph the worker holds (a planned walk's poses are on it), or null. */
  graphSkeleton(): SkeletonEntry | null {
    return this.built?.skeleton ?? null;
  }

  /** The library clips of the graph the worker holds, in graph order ([] before a build). */
  graphClips(): ClipEntry[] {
    return [...(this.built?.entries ?? [])];
  }

  /** The graph the worker holds as a scene file records it (issue 14 §2): its clips' page
   *  names in graph order and the settings it was built with, the threshold as it is now (the
   *  number itself, so that the file builds the same graph whatever the core would choose).
   *  Null before a build. */
  sceneGraph(): { clips: string[]; options: GraphParamsIn } | null {
    const b = this.built;
    if (!b) return null;
    return { clips: [...b.names], options: { ...b.request.params, threshold_cm: this.threshold, auto_threshold: false } };
  }

  /** Builds finished so far (the planner notices a new graph by it). */
  get buildCount(): number {
    return this.builds;
  }

  /** Shows pruning step `step` (0 … 4; null closes the step-through), as its buttons do. */
  setPruneStep(step: number | null): void {
    this.prune.set(step);
  }

  /** The fingerprint of the current build's nodes, edges and transitions, or null. */
  digest(): string | null {
    return this.built?.json.tables.digest() ?? null;
  }

  /** A point on arc `index` of the graph canvas (CSS px from its top-left corner), or null. */
  arcPoint(index: number): { x: number; y: number } | null {
    return this.view.arcPoint(index);
  }

  /** The pair heat map's cell of frames (i, j) on screen (client px; frames past a clip's end:
   *  its last), or null. */
  pairCellPoint(i: number, j: number): { x: number; y: number } | null {
    const p = this.pairData;
    const clips = this.built?.json.clips;
    if (!p || !clips) return null;
    // (Frames past a clip's end: its last.)
    const [fi, fj] = [Math.min(i, (clips[p.a]?.frames ?? 1) - 1), Math.min(j, (clips[p.b]?.frames ?? 1) - 1)];
    const at = this.pairMap.cellPoint(Math.floor(fi / p.perRow), Math.floor(fj / p.perCol));
    const box = this.ui.pair.getBoundingClientRect();
    return { x: box.left + at.x, y: box.top + at.y };
  }

  // -------------------------------------------------------------------------------------------
  // The library and the core

  /** The library changed (clips added, core restarted): refresh the clip choice. */
  libraryChanged(): void {
    if (this.groupKey === null || !this.groups().some((g) => g.key === this.groupKey)) {
      this.groupKey = this.groups().at(-1)?.key ?? null;
    }
    this.renderClipChoice();
  }

  /** New clips arrived (the default library, a drop): build the graph over their skeleton. */
  clipsAdded(clips: ClipEntry[]): void {
    const first = clips[0];
    if (!first) {
      this.libraryChanged();
      return;
    }
    const group = this.groupOf(first.skeletonKey);
    this.groupKey = group;
    for (const c of clips) this.excluded.delete(c.key);
    if (!this.thresholdSetByUser) this.threshold = DEFAULT_THRESHOLD_CM;
    this.renderClipChoice();
    void this.build().catch(() => undefined);
  }

  /** Clips left the library: the clip choice loses them, and a graph built with one of them
   *  is built again without (it would otherwise offer walks through clips no longer listed). */
  clipsRemoved(keys: number[]): void {
    for (const key of keys) this.excluded.delete(key);
    this.libraryChanged();
    const hadOne = this.built?.entries.some((e) => keys.includes(e.key)) ?? false;
    if (hadOne && this.currentGroup()) void this.build().catch(() => undefined);
  }

  /** The user picked a role's joint on skeleton `skeletonKey`: a graph built on it found its
   *  feet plants with the old legs, so it is built again. */
  rolesChanged(skeletonKey: number): void {
    if (this.built?.skeleton.key === skeletonKey && this.currentGroup()) void this.build().catch(() => undefined);
  }

  /** The core was restarted (a crash): the new worker holds no graph. Rebuild the last good one. */
  coreRestarted(): void {
    this.live = false;
    this.renderClipChoice();
    const request = this.lastGood;
    if (!request) return;
    const entries = request.clipKeys.map((k) => this.host.library.clip(k));
    if (entries.some((e) => !e)) return;
    void this.runBuild(request, true).catch(() => undefined);
  }

  /** Builds with the settings in the panel (after applying `options`). Resolves with the
   *  timings; rejects with the reason when the core refuses the input. */
  build(options: BuildOptions = {}): Promise<BuildTimings> {
    this.applyOptions(options);
    const request = this.requestFromUi();
    if (typeof request === 'string') {
      this.error = request;
      this.renderMessage();
      return Promise.reject(new Error(request));
    }
    const debug: BuildDebug | undefined = options.debugPanic ? 'panic' : options.failHelpers ? 'failHelpers' : undefined;
    return this.runBuild(request, false, {
      ...(options.workers !== undefined ? { workers: options.workers } : {}),
      ...(debug ? { debug } : {}),
    });
  }

  /** Moves the threshold (as the slider does). Resolves when the graph shows it. */
  setThreshold(cm: number, from: 'slider' | 'field' | 'api' = 'api'): Promise<void> {
    this.thresholdSetByUser = true;
    this.threshold = cm;
    if (from !== 'slider') this.ui.threshold.value = String(cmToSlider(cm));
    if (from !== 'field') this.ui.thresholdCm.value = String(cm);
    const done = new Promise<void>((resolve) => this.thresholdWaiters.push({ cm, resolve }));
    this.syncThreshold();
    this.settleWaiters();
    return done;
  }

  /** Plays transition `index` of the current graph in the 3D view. */
  async playTransition(index: number): Promise<void> {
    const built = this.built;
    const t = built?.json.tables.transition(index);
    if (!built || !t || !this.live || built.json.error) {
      throw new Error(`transition ${index} is not in the current graph`);
    }
    const context = Math.round(built.json.params.fps);
    try {
      const result = await this.host.client.transition(index, context);
      if (this.built !== built) return; // a newer graph came in meanwhile
      this.playing = { from: t.from, i: t.i, to: t.to, j: t.j };
      this.view.highlight(index);
      this.host.play({
        index,
        info: result.info,
        poses: result.poses,
        skeleton: built.skeleton,
        fromName: built.names[t.from] ?? '?',
        toName: built.names[t.to] ?? '?',
        fromColor: clipColor(t.from),
        toColor: clipColor(t.to),
      });
      this.renderPlaying();
    } catch (thrown) {
      if (!(thrown instanceof CrashError)) {
        this.error = `Could not play transition ${index}: ${messageOf(thrown)}`;
        this.renderMessage();
      }
      throw thrown;
    }
  }

  /** The page stopped playing a transition (a library clip was chosen). */
  transitionStopped(): void {
    this.playing = null;
    this.view.highlight(null);
    this.renderPlaying();
  }

  /** The index of the transition played now in the current graph, or null. */
  playingIndex(): number | null {
    const p = this.playing;
    const tables = this.built?.json.tables;
    if (!p || !tables || this.built?.json.error) return null;
    return tables.findTransition((from, i, to, j) => from === p.from && i === p.i && to === p.to && j === p.j);
  }

  /** The inspector became visible: canvases get their size now. */
  shownAgain(): void {
    this.view.schedule();
    this.pairMap.draw();
    this.overviewMap.draw();
    this.drawLegends();
  }

  // -------------------------------------------------------------------------------------------
  // Building

  private runBuild(
    request: BuildRequest,
    isRestore: boolean,
    options: { workers?: number; debug?: BuildDebug } = {},
  ): Promise<BuildTimings> {
    return new Promise<BuildTimings>((resolve, reject) => {
      this.host.enqueue(async () => {
        if (!this.host.coreUp()) {
          const message = 'The core is not running: the graph cannot be built now.';
          if (!isRestore) {
            this.error = message;
            this.renderMessage();
          }
          reject(new Error(message));
          return;
        }
        const entries: ClipEntry[] = [];
        for (const key of request.clipKeys) {
          const entry = this.host.library.clip(key);
          if (entry) entries.push(entry);
        }
        const skeleton = this.host.library.skeleton(request.skeletonKey);
        if (!skeleton || entries.length === 0) {
          reject(new Error('the clips of that build are gone'));
          return;
        }
        this.building = true;
        this.progress = { stage: 'starting', fraction: 0 };
        this.renderStatus();
        try {
          const result = await this.host.client.buildGraph(
            entries.map((e) => e.coreId),
            request.params,
            (stage, fraction) => {
              this.progress = { stage, fraction };
              this.renderStatus();
            },
            options,
          );
          this.building = false;
          this.progress = null;
          this.builds += 1;
          this.live = true;
          const sameClips = this.built?.request.clipKeys.join(' ') === request.clipKeys.join(' ');
          if (!sameClips) this.pairChosenByUser = false;
          this.playing = null;
          this.view.highlight(null);
          this.lastGood = request;
          this.built = {
            json: result.graph,
            entries,
            names: this.namesFor(result.graph, entries),
            skeleton,
            overview: result.overview,
            request,
          };
          this.timings = { ...result.graph.timings_ms, roundTrip: result.roundTripMs, worker: result.workerMs };
          if (result.graph.threshold_note !== null && !result.graph.error) {
            // The core chose the threshold: the slider and field show it.
            this.threshold = result.graph.params.threshold_cm;
            this.ui.threshold.value = String(cmToSlider(this.threshold));
            this.ui.thresholdCm.value = String(this.threshold);
          }
          this.reThreshold = null;
          this.settingsChanged = false;
          this.error = null;
          this.applyGraph(result, true);
          resolve({ ...this.timings });
        } catch (thrown) {
          this.building = false;
          this.progress = null;
          if (thrown instanceof CrashError) {
            this.live = false;
            this.error = `The core crashed during the build (${thrown.message}). The graph shown is the previous one; it is rebuilt once the core is back.`;
          } else {
            this.error = `${messageOf(thrown)}${this.built ? ' The previous graph is kept.' : ''}`;
          }
          this.renderMessage();
          reject(thrown instanceof Error ? thrown : new Error(String(thrown)));
        } finally {
          this.renderStatus();
          this.syncThreshold();
        }
      });
    });
  }

  /** Names of the graph's clips: the page's (unique) names, by core id. */
  private namesFor(graph: GraphJson, entries: ClipEntry[]): string[] {
    return graph.clips.map((c) => entries.find((e) => e.coreId === c.id)?.name ?? c.name);
  }

  /** A graph reply (a build or a re-threshold) arrived. */
  private applyGraph(result: GraphResult, isBuild: boolean): void {
    const built = this.built;
    if (!built) return;
    built.json = result.graph;
    if (!isBuild) {
      this.reThreshold = { ms: result.roundTripMs, worker: result.graph.timings_ms };
    }
    const json = result.graph;
    if (json.error) {
      this.error = json.error;
    } else {
      this.shown = { json, names: built.names };
      if (!isBuild) this.error = null;
    }
    if (isBuild) {
      this.fillPairSelects();
      this.choosePair();
      this.renderOverview();
      this.requestPair();
    }
    this.renderMessage();
    this.renderCounts();
    this.drawGraph();
    this.updatePairMinima();
    this.drawLegends();
    this.renderPlaying();
    this.settleWaiters();
    this.host.graphShown?.();
  }

  private syncThreshold(): void {
    const built = this.built;
    if (!built || !this.live || this.building || this.thresholdInFlight) return;
    if (built.json.params.threshold_cm === this.threshold) return;
    if (!this.host.coreUp()) return;
    this.thresholdInFlight = true;
    const asked = this.threshold;
    this.host.client
      .setThreshold(asked)
      .then(
        (result) => {
          if (this.built === built) this.applyGraph(result, false);
        },
        (thrown: unknown) => {
          if (!(thrown instanceof CrashError)) {
            this.error = `Could not change the threshold: ${messageOf(thrown)}`;
            this.renderMessage();
          }
        },
      )
      .finally(() => {
        this.thresholdInFlight = false;
        this.syncThreshold();
      });
  }

  private settleWaiters(): void {
    const shownCm = this.built?.json.params.threshold_cm;
    this.thresholdWaiters = this.thresholdWaiters.filter((w) => {
      // A waiter for a value the slider has since left is settled too (it will not come).
      if (w.cm === shownCm || w.cm !== this.threshold) {
        w.resolve();
        return false;
      }
      return true;
    });
  }

  // -------------------------------------------------------------------------------------------
  // Which clips, and the settings

  /** Skeleton groups: skeletons with the same ASF text count as one (the core agrees). */
  private groups(): { key: number; skeleton: SkeletonEntry; members: number[]; clips: ClipEntry[] }[] {
    const groups: { key: number; skeleton: SkeletonEntry; members: number[]; clips: ClipEntry[] }[] = [];
    for (const s of this.host.library.skeletons) {
      const same = groups.find((g) => g.skeleton.file.text === s.file.text && g.skeleton.file.name === s.file.name);
      if (same) same.members.push(s.key);
      else groups.push({ key: s.key, skeleton: s, members: [s.key], clips: [] });
    }
    for (const c of this.host.library.clips) {
      groups.find((g) => g.members.includes(c.skeletonKey))?.clips.push(c);
    }
    return groups.filter((g) => g.clips.length > 0);
  }

  private groupOf(skeletonKey: number): number {
    const s = this.host.library.skeleton(skeletonKey);
    const same = this.host.library.skeletons.find((x) => x.file.text === s?.file.text && x.file.name === s?.file.name);
    return same?.key ?? skeletonKey;
  }

  private currentGroup(): ReturnType<Inspector['groups']>[number] | undefined {
    return this.groups().find((g) => g.key === this.groupKey);
  }

  private renderClipChoice(): void {
    const ui = this.ui;
    const groups = this.groups();
    ui.skeleton.replaceChildren(
      ...groups.map((g) => {
        const option = document.createElement('option');
        option.value = String(g.key);
        option.textContent = `${g.skeleton.file.name} (${g.clips.length} clip${g.clips.length === 1 ? '' : 's'})`;
        option.selected = g.key === this.groupKey;
        return option;
      }),
    );
    ui.skeleton.disabled = groups.length < 2;
    const group = this.currentGroup();
    if (!group) {
      const empty = document.createElement('li');
      empty.className = 'empty';
      empty.textContent = 'No clips yet.';
      ui.clips.replaceChildren(empty);
      ui.weights.replaceChildren();
      ui.build.disabled = true;
      return;
    }
    ui.build.disabled = false;
    const fps = Number(ui.fps.value) || 30;
    const windowFrames = Number(ui.window.value) || 10;
    ui.clips.replaceChildren(
      ...group.clips.map((clip) => {
        const item = document.createElement('li');
        const label = document.createElement('label');
        const box = document.createElement('input');
        box.type = 'checkbox';
        box.checked = !this.excluded.has(clip.key);
        box.dataset['clip'] = clip.name;
        box.addEventListener('change', () => {
          if (box.checked) this.excluded.delete(clip.key);
          else this.excluded.add(clip.key);
          this.markChanged();
        });
        const name = document.createElement('span');
        name.textContent = clip.name;
        const meta = document.createElement('small');
        const working = Math.round(clip.info.duration * fps);
        meta.textContent = `${clip.info.duration.toFixed(1)} s`;
        if (working < windowFrames + 2) {
          meta.textContent += ' · shorter than the window';
          meta.className = 'warn';
        }
        label.append(box, name, meta);
        item.append(label);
        return item;
      }),
    );
    this.renderWeights(group.skeleton);
  }

  private weights(skeleton: SkeletonEntry): number[] {
    const key = this.groupOf(skeleton.key);
    let w = this.weightsByGroup.get(key);
    if (!w || w.length !== skeleton.info.joints.length) {
      w = skeleton.info.joints.map(() => 1);
      this.weightsByGroup.set(key, w);
    }
    return w;
  }

  private renderWeights(skeleton: SkeletonEntry): void {
    const w = this.weights(skeleton);
    this.ui.weights.replaceChildren(
      ...skeleton.info.joints.map((joint, n) => {
        const label = document.createElement('label');
        label.className = 'weight';
        const name = document.createElement('span');
        name.textContent = joint;
        const input = document.createElement('input');
        input.type = 'number';
        input.min = '0';
        input.step = '0.1';
        input.value = String(w[n] ?? 1);
        input.dataset['joint'] = joint;
        input.setAttribute('aria-label', `weight of ${joint}`);
        input.addEventListener('input', () => {
          const v = Number(input.value);
          w[n] = Number.isFinite(v) ? v : Number.NaN;
          label.classList.toggle('zero', v === 0);
          this.markChanged();
        });
        label.classList.toggle('zero', (w[n] ?? 1) === 0);
        label.append(name, input);
        return label;
      }),
    );
  }

  private applyPreset(preset: 'all' | 'legs' | 'noHands'): void {
    const group = this.currentGroup();
    if (!group) return;
    const w = this.weights(group.skeleton);
    group.skeleton.info.joints.forEach((joint, n) => {
      w[n] = preset === 'all' ? 1 : preset === 'legs' ? (LEGS.test(joint) ? 1 : 0) : HANDS.test(joint) ? 0 : 1;
    });
    this.renderWeights(group.skeleton);
  }

  private applyOptions(options: BuildOptions): void {
    const ui = this.ui;
    // Clips named: the skeleton whose clips they are (a scene's graph names its clips).
    const names = options.clips;
    const holding = names ? this.groups().find((g) => names.every((n) => g.clips.some((c) => c.name === n))) : undefined;
    if (holding && holding.key !== this.groupKey) {
      this.groupKey = holding.key;
      this.renderClipChoice();
    }
    if (options.fps !== undefined) ui.fps.value = String(options.fps);
    if (options.window !== undefined) ui.window.value = String(options.window);
    if (options.thresholdCm !== undefined) {
      this.thresholdSetByUser = true;
      this.threshold = options.thresholdCm;
      ui.threshold.value = String(cmToSlider(options.thresholdCm));
      ui.thresholdCm.value = String(options.thresholdCm);
    }
    const group = this.currentGroup();
    if (options.clips && group) {
      const wanted = new Set(options.clips);
      for (const c of group.clips) {
        if (wanted.has(c.name)) this.excluded.delete(c.key);
        else this.excluded.add(c.key);
      }
    }
    if (options.weights !== undefined && group) {
      if (typeof options.weights === 'string') this.applyPreset(options.weights);
      else {
        const w = this.weights(group.skeleton);
        w.splice(0, w.length, ...options.weights);
      }
    }
    this.updateWindowSeconds();
    this.renderClipChoice();
  }

  private requestFromUi(): BuildRequest | string {
    const group = this.currentGroup();
    if (!group) return 'No clips to build a graph from: add clips first.';
    const clips = group.clips.filter((c) => !this.excluded.has(c.key));
    if (clips.length === 0) return 'Tick at least one clip to build a graph.';
    const fps = Number(this.ui.fps.value);
    const windowFrames = Number(this.ui.window.value);
    if (!(Number.isFinite(fps) && fps > 0)) return 'The working rate must be a positive number of frames per second.';
    if (!Number.isInteger(windowFrames) || windowFrames < 2) return 'The window must be a whole number of frames, 2 or more.';
    const w = this.weights(group.skeleton);
    if (w.some((v) => !Number.isFinite(v) || v < 0)) return 'Every joint weight must be a number, 0 or more.';
    return {
      clipKeys: clips.map((c) => c.key),
      params: {
        fps,
        window: windowFrames,
        threshold_cm: this.threshold,
        weights: [...w],
        auto_threshold: !this.thresholdSetByUser,
      },
      skeletonKey: group.skeleton.key,
    };
  }

  private markChanged(): void {
    this.settingsChanged = true;
    this.renderStatus();
  }

  private updateWindowSeconds(): void {
    const fps = Number(this.ui.fps.value);
    const windowFrames = Number(this.ui.window.value);
    this.ui.windowSeconds.textContent = fps > 0 && windowFrames > 0 ? `= ${(windowFrames / fps).toFixed(2)} s` : '';
  }

  // -------------------------------------------------------------------------------------------
  // Drawing

  private renderStatus(): void {
    const ui = this.ui;
    ui.status.classList.toggle('busy', this.building);
    ui.progress.hidden = !this.building;
    if (this.building) {
      const p = this.progress ?? { stage: 'starting', fraction: 0 };
      ui.progress.value = p.fraction;
      const stage = STAGE_NAMES[p.stage] ?? p.stage;
      ui.statusText.textContent = `Building… ${stage} ${Math.round(p.fraction * 100)} %`;
    } else if (this.built) {
      const n = this.built.names.length;
      const { frames, params } = this.built.json;
      ui.statusText.textContent = `${n} clip${n === 1 ? '' : 's'} of ${this.built.skeleton.file.name} · ${frames} frames (${(frames / params.fps).toFixed(1)} s) at ${params.fps} fps`;
    } else {
      ui.statusText.textContent = 'No graph yet.';
    }
    ui.build.disabled = this.building || !this.currentGroup();
    ui.buildHint.textContent = this.settingsChanged && !this.building ? 'Settings changed: build to apply them.' : '';

    const t = this.timings;
    if (t) {
      const parts = [
        `FK ${t.fk.toFixed(0)}`,
        `distance ${t.distance.toFixed(0)}`,
        `minima ${t.minima.toFixed(0)}`,
        `blend ${t.blend.toFixed(0)}`,
        `prune ${t.prune.toFixed(1)}`,
      ];
      ui.timings.replaceChildren();
      const total = document.createElement('strong');
      total.textContent = `Built in ${t.total.toFixed(0)} ms`;
      const stages = document.createElement('span');
      stages.textContent = ` (${parts.join(' · ')} ms; ${t.roundTrip.toFixed(0)} ms round trip from the page)`;
      const paper = document.createElement('span');
      paper.className = 'paper';
      paper.textContent = ` — ${PAPER}.`;
      ui.timings.append(total, stages, paper);
      if (this.reThreshold) {
        const re = document.createElement('span');
        re.className = 'rethreshold';
        re.textContent = ` Re-thresholded in ${this.reThreshold.ms.toFixed(0)} ms (blend ${this.reThreshold.worker.blend.toFixed(0)} · prune ${this.reThreshold.worker.prune.toFixed(1)} ms, no distances recomputed).`;
        ui.timings.append(re);
      }
    } else {
      ui.timings.textContent = `Build time appears here (${PAPER}).`;
    }
  }

  private renderMessage(): void {
    const ui = this.ui;
    if (this.error !== null && this.messages.at(-1) !== this.error) this.messages.push(this.error);
    ui.message.hidden = this.error === null;
    ui.message.textContent = this.error ?? '';
    const json = this.built?.json;
    const chosen = json?.threshold_note ? [`Threshold: ${json.threshold_note}.`] : [];
    const notes = [...chosen, ...(json?.notes ?? [])];
    const single = this.built && this.built.names.length === 1 ? ['One clip: transitions can only jump within it.'] : [];
    const all = [...single, ...notes];
    ui.notes.hidden = all.length === 0;
    ui.notes.replaceChildren(
      ...all.map((n) => {
        const p = document.createElement('p');
        p.textContent = n;
        return p;
      }),
    );
  }

  private renderCounts(): void {
    const json = this.built?.json;
    const s = json?.stats;
    const cm = json ? formatCm(json.params.threshold_cm) : formatCm(this.threshold);
    const cell = (text: string, tag: 'td' | 'th' = 'td'): HTMLElement => {
      const e = document.createElement(tag);
      e.textContent = text;
      return e;
    };
    const row = (label: string, before: string, after: string): HTMLTableRowElement => {
      const tr = document.createElement('tr');
      tr.append(cell(label, 'th'), cell(before), cell(after));
      return tr;
    };
    const table = document.createElement('table');
    const head = document.createElement('tr');
    head.append(cell('', 'th'), cell('before pruning', 'th'), cell('kept (largest SCC)', 'th'));
    const dash = '–';
    table.append(
      head,
      row('nodes', s ? String(s.nodes_before) : dash, s ? String(s.nodes_after) : dash),
      row('edges', s ? String(s.edges_before) : dash, s ? String(s.edges_after) : dash),
      row('transitions', s ? String(s.transitions) : dash, s ? String(s.transitions_after) : dash),
    );
    const line = document.createElement('p');
    line.className = 'count-line';
    const minima = json ? json.minima : null;
    const b = (text: string): HTMLElement => {
      const e = document.createElement('b');
      e.textContent = text;
      return e;
    };
    line.append(
      b(minima === null ? dash : String(minima)),
      ' local minima of the distance · ',
      b(s ? String(s.candidates) : json ? '0' : dash),
      ` candidates under ${cm} cm`,
    );
    this.ui.counts.replaceChildren(line, table);
  }

  private drawGraph(): void {
    const built = this.built;
    const current = built && !built.json.error ? { json: built.json, names: built.names } : null;
    const drawn = current ?? this.shown;
    this.prune.setStats(current?.json.stats ?? null);
    if (!drawn) {
      this.view.set(null);
      return;
    }
    this.view.set({
      graph: drawn.json,
      names: drawn.names,
      coloring: this.coloring,
      thresholdCm: drawn.json.params.threshold_cm,
      stale: current === null,
      pruneStep: current ? this.prune.step : null,
    });
    this.view.highlight(current ? this.playingIndex() : null);
    const clips = this.ui.legendClips;
    clips.replaceChildren(
      ...drawn.names.map((name, c) => {
        const item = document.createElement('span');
        item.className = 'swatch';
        item.style.setProperty('--c', clipColor(c));
        item.textContent = name;
        return item;
      }),
    );
    this.ui.legendRms.hidden = this.coloring !== 'rms';
  }

  private drawLegends(): void {
    const json = this.shown?.json ?? this.built?.json;
    if (json) drawLegend(this.ui.legend, json.params.threshold_cm, null);
    if (this.pairScale !== null) drawLegend(this.ui.pairLegend, this.pairScale, this.threshold);
    if (this.overviewScale !== null) drawLegend(this.ui.overviewLegend, this.overviewScale, this.threshold);
  }

  /** The window pair of the graph's first transition (the tour shows its distance), or null. */
  firstTransition(): { from: number; i: number; to: number; j: number } | null {
    const t = this.built?.json.tables.transition(0);
    return t ? { from: t.from, i: t.i, to: t.to, j: t.j } : null;
  }

  /** Explains the distance of the transition playing (its cell of the pair matrix). */
  explainPlaying(): void {
    const p = this.playing;
    if (p) this.host.explainCell(p.from, p.to, p.i, p.j);
  }

  private renderPlaying(): void {
    const p = this.playing;
    const built = this.built;
    const index = this.playingIndex();
    this.ui.explainPlaying.hidden = !p || !built;
    if (!p || !built) {
      this.ui.playing.textContent = 'Click an arc to play that transition in the 3D view.';
      return;
    }
    const t = index === null ? null : built.json.tables.transition(index);
    const name = (c: number): string => built.names[c] ?? '?';
    this.ui.playing.textContent = t
      ? `Playing transition #${index}: ${name(t.from)} frame ${t.i} → ${name(t.to)} frame ${t.j}, ${t.rms_cm.toFixed(2)} cm.`
      : 'The transition playing is not in the graph at this threshold.';
  }

  // -------------------------------------------------------------------------------------------
  // Distance matrices

  private pairScale: number | null = null;
  private overviewScale: number | null = null;

  private fillPairSelects(): void {
    const names = this.built?.names ?? [];
    for (const select of [this.ui.pairA, this.ui.pairB]) {
      select.replaceChildren(
        ...names.map((name, c) => {
          const option = document.createElement('option');
          option.value = String(c);
          option.textContent = name;
          return option;
        }),
      );
    }
  }

  /** The pair of clips with the most kept transitions between two different clips, or 0 × 0. */
  private choosePair(): void {
    const json = this.built?.json;
    const n = json?.clips.length ?? 0;
    if (n === 0) return;
    if (this.pairSel.a < n && this.pairSel.b < n && this.pairChosenByUser) {
      this.setPairSelects();
      return;
    }
    const counts = new Map<string, number>();
    json?.tables.forEachTransition((_n, from, _i, to, _j, kept) => {
      if (from === to || !kept) return;
      const key = `${from} ${to}`;
      counts.set(key, (counts.get(key) ?? 0) + 1);
    });
    let best = n > 1 ? '0 1' : '0 0';
    let most = -1;
    for (const [key, count] of counts) if (count > most) [best, most] = [key, count];
    const [a, b] = best.split(' ').map(Number);
    this.pairSel = { a: a ?? 0, b: b ?? 0 };
    this.setPairSelects();
  }

  private pairChosenByUser = false;

  private setPairSelects(): void {
    this.ui.pairA.value = String(this.pairSel.a);
    this.ui.pairB.value = String(this.pairSel.b);
  }

  /** Shows the pair (a, b) of graph clips in the heat map (the tour). */
  showPair(a: number, b: number): void {
    if (this.pairSel.a !== a || this.pairSel.b !== b) this.selectPair(a, b);
  }

  private selectPair(a: number, b: number): void {
    this.pairSel = { a, b };
    this.pairChosenByUser = true;
    this.setPairSelects();
    this.requestPair();
  }

  private requestPair(): void {
    const built = this.built;
    if (!built || !this.live) return;
    const { a, b } = this.pairSel;
    const seq = ++this.pairSeq;
    this.host.client.pair(a, b).then(
      (result) => {
        if (seq !== this.pairSeq || this.built !== built) return;
        const [rows, cols, perRow, perCol] = result.shape;
        this.pairData = { a, b, minima: result.minima, perRow, perCol };
        this.pairScale = niceCeil(Math.max(this.threshold * 2, scaleTop(result.values)));
        const fps = built.json.params.fps;
        const nameA = built.names[a] ?? '?';
        const nameB = built.names[b] ?? '?';
        this.ui.pairReadout.dataset['idle'] =
          `${result.minima.length} local minima; ${this.pairMinima().filter((m) => m.under).length} under ${formatCm(this.threshold)} cm. Hover for a value.`;
        this.ui.pairReadout.textContent = this.ui.pairReadout.dataset['idle'];
        this.pairMap.set({
          values: result.values,
          rows,
          cols,
          maxCm: this.pairScale,
          minima: this.pairMinima(),
          boundaries: null,
          describe: (row, col, cm) => {
            const i = Math.floor(row * perRow);
            const j = Math.floor(col * perCol);
            return Number.isNaN(cm)
              ? `${nameA} ${i} → ${nameB} ${j}: no window fits here`
              : `D(${nameA} ${i} → ${nameB} ${j}) = ${cm.toFixed(2)} cm (at ${(i / fps).toFixed(2)} s → ${(j / fps).toFixed(2)} s)`;
          },
        });
        this.drawLegends();
      },
      (thrown: unknown) => {
        if (thrown instanceof CrashError) return;
        this.ui.pairReadout.textContent = `Could not compute the matrix: ${messageOf(thrown)}`;
      },
    );
  }

  private pairMinima(): HeatMinimum[] {
    const p = this.pairData;
    if (!p) return [];
    const cm = this.built?.json.params.threshold_cm ?? this.threshold;
    return p.minima.map(([i, j, rms]) => ({ row: Math.floor(i / p.perRow), col: Math.floor(j / p.perCol), cm: rms, under: rms < cm }));
  }

  private updatePairMinima(): void {
    if (!this.pairData) return;
    const minima = this.pairMinima();
    this.pairMap.setMinima(minima);
    this.ui.pairReadout.dataset['idle'] =
      `${minima.length} local minima; ${minima.filter((m) => m.under).length} under ${formatCm(this.built?.json.params.threshold_cm ?? this.threshold)} cm. Hover for a value.`;
    this.ui.pairReadout.textContent = this.ui.pairReadout.dataset['idle'];
  }

  /** A click on the pair's heat map: play the transition at a highlighted minimum near it. */
  private pickMinimum(row: number, col: number): void {
    const built = this.built;
    const p = this.pairData;
    if (!built || !p || built.json.error) return;
    let best = -1;
    let bestD = 9;
    const near = { i: Math.round(row * p.perRow), j: Math.round(col * p.perCol) };
    built.json.tables.forEachTransition((n, from, i, to, j) => {
      if (from !== p.a || to !== p.b) return;
      const d = (i / p.perRow - row) ** 2 + (j / p.perCol - col) ** 2;
      if (d < bestD) [best, bestD, near.i, near.j] = [n, d, i, j];
    });
    if (best >= 0) {
      void this.playTransition(best).catch(() => undefined);
      return;
    }
    // Away from a transition: the cell clicked, inside the frames where windows fit.
    const k = built.json.params.window;
    const na = built.json.clips[p.a]?.frames ?? 0;
    const nb = built.json.clips[p.b]?.frames ?? 0;
    this.host.explainCell(p.a, p.b, Math.min(Math.max(0, na - k), near.i), Math.min(nb - 1, Math.max(k - 1, near.j)));
  }

  private renderOverview(): void {
    const built = this.built;
    if (!built?.overview) return;
    const { size, scale } = built.json.overview;
    let offset = 0;
    const boundaries = built.json.clips.map((c, n) => {
      const start = offset / scale;
      offset += c.frames;
      return { start, name: built.names[n] ?? c.name };
    });
    const clipAt = (cell: number): { clip: number; frame: number } => {
      const frame = cell * scale;
      let k = 0;
      while (k + 1 < boundaries.length && boundaries[k + 1]!.start * scale <= frame) k++;
      return { clip: k, frame: Math.round(frame - boundaries[k]!.start * scale) };
    };
    this.overviewScale = niceCeil(Math.max(this.threshold * 2, scaleTop(built.overview)));
    this.ui.overviewReadout.dataset['idle'] = `${built.names.length} clips, ${offset} frames; ${scale > 1 ? `each cell is the minimum of ${scale.toFixed(1)} × ${scale.toFixed(1)} frames. ` : ''}Click to inspect a pair.`;
    this.ui.overviewReadout.textContent = this.ui.overviewReadout.dataset['idle'];
    this.overviewMap.set({
      values: built.overview,
      rows: size,
      cols: size,
      maxCm: this.overviewScale,
      minima: [],
      boundaries,
      describe: (row, col, cm) => {
        const a = clipAt(row);
        const b = clipAt(col);
        const na = built.names[a.clip] ?? '?';
        const nb = built.names[b.clip] ?? '?';
        return Number.isNaN(cm)
          ? `${na} ${a.frame} × ${nb} ${b.frame}: no window`
          : `${na} ~${a.frame} → ${nb} ~${b.frame}: ${cm.toFixed(2)} cm`;
      },
    });
    this.ui.overviewKey.replaceChildren(
      ...built.names.map((name, c) => {
        const li = document.createElement('li');
        li.textContent = `${c + 1} ${name}`;
        li.style.setProperty('--c', clipColor(c));
        return li;
      }),
    );
    this.overviewClipAt = clipAt;
  }

  private overviewClipAt: ((cell: number) => { clip: number; frame: number }) | null = null;

  private pickOverview(row: number, col: number): void {
    const at = this.overviewClipAt;
    if (!at) return;
    this.selectPair(at(row).clip, at(col).clip);
  }
}

const STAGE_NAMES: Record<string, string> = {
  starting: 'starting',
  fk: 'forward kinematics',
  distance: 'distances',
  blend: 'blending transitions',
  prune: 'pruning',
};
