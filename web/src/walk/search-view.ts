/**
 * The search's step-through (issue 13 §3): the planner's branch and bound on the drawn path,
 * replayed from the core's own record (search-steps.ts), horizon by horizon, on the floor of
 * the 3D view. Every walk the search scored is drawn as its last edge's root track, fanning
 * out from where its parent ended: coloured by f (green low, red high), grey once cut; the
 * incumbent (the best complete walk so far) is a bold blue ribbon, the greedy dive that bounds
 * the first horizon an orange one, and at the horizon's end the prefix it commits a purple one.
 *
 * The record is made on request (a plan of the same path and settings with `trace_walks`, in
 * the core worker; the walk is the one planned, and the motion shown is not replaced) and
 * paged from the worker a horizon at a time, so a large search never crosses in one message.
 */

import * as THREE from 'three';
import type { CoreClient } from '../core-client';
import type { HorizonSummary, TraceSummary, WalkParamsIn } from '../core/types';
import type { Viewer } from '../viewer';
import type { FloorPoint } from './path';
import { flatMaterial, ribbonGeometry } from './path-layer';
import { SearchSteps, WALK, WalkState, type HorizonLog } from './search-steps';
import { byId, messageOf } from '../util';

/** Events and walks asked of the worker at a time. */
const PAGE = 20_000;
/** Steps a frame when playing; playing fast, the rest of a horizon takes this long (ms),
 *  however slowly frames come. */
const PLAY_STEPS = 1;
const FAST_MS = 4000;

const CUT = new THREE.Color(0xb9bcc4);
/** A placement where FABRIK was tried: failed, converged. */
const FAILED = new THREE.Color(0xd23c3c);
const CONVERGED = new THREE.Color(0x1f9d55);
const INCUMBENT = 0x2a6fdb;
const DIVE = 0xe07b1f;
const COMMITTED = 0x7a3fc2;

export interface SearchViewHost {
  readonly client: CoreClient;
  readonly viewer: Viewer;
  /** The path and plain-walk settings to record the search with, or why there are none. */
  input(): { points: FloorPoint[]; params: WalkParamsIn } | string;
  /** Runs `op` after the page's queued work (graph builds, plans). */
  enqueue(op: () => Promise<void>): void;
}

/** What the tests read (`window.__walkreach.search`). */
export interface SearchStepsView {
  recording: boolean;
  error: string | null;
  /** The record's summary (null before one, and while one is recorded and its first horizon
   *  loaded). */
  summary: TraceSummary | null;
  /** The horizon shown, its step and steps, the counts so far. */
  horizon: number | null;
  step: number;
  steps: number;
  expanded: number;
  cut: number;
  incumbentF: number | null;
  /** The incumbent's edges from the horizon's root (the walk it will return, at the end). */
  incumbentWalk: number[];
  /** Walks drawn, and how many of them are cut. */
  drawn: number;
  drawnCut: number;
  /** Placements the search tried FABRIK at so far (a walk-and-reach), and those that converged. */
  placementsTried: number;
  placementsConverged: number;
  caption: string;
  playing: 'slow' | 'fast' | null;
}

export class SearchView {
  private summary: TraceSummary | null = null;
  private horizon: number | null = null;
  private steps: SearchSteps | null = null;
  private error: string | null = null;
  private recording = false;
  private playing: 'slow' | 'fast' | null = null;
  /** Totals of the last record made in each mode, to compare them. */
  private readonly totals = new Map<boolean, { expanded: number; cut: number; f: number }>();
  private loadToken = 0;

  private readonly group = new THREE.Group();
  private fan: THREE.LineSegments | null = null;
  /** Per walk, its first vertex in the fan (walk w spans [start[w], start[w + 1])). */
  private vertexStart = new Uint32Array(1);
  private readonly incumbent = new THREE.Mesh(new THREE.BufferGeometry(), flatMaterial(INCUMBENT));
  private readonly dive = new THREE.Mesh(new THREE.BufferGeometry(), flatMaterial(DIVE, 0.8));
  private readonly committed = new THREE.Mesh(new THREE.BufferGeometry(), flatMaterial(COMMITTED));
  /** Rings at the placements tried, in walk order, and the walk of each. */
  private placements: THREE.InstancedMesh | null = null;
  private placementWalks: number[] = [];

  private readonly ui = {
    root: byId<HTMLDetailsElement>('search-steps'),
    record: byId<HTMLButtonElement>('steps-record'),
    recordExact: byId<HTMLButtonElement>('steps-record-exact'),
    cap: byId<HTMLInputElement>('steps-cap'),
    body: byId<HTMLDivElement>('steps-body'),
    horizonLabel: byId<HTMLSpanElement>('steps-horizon'),
    prevHorizon: byId<HTMLButtonElement>('steps-prev-horizon'),
    nextHorizon: byId<HTMLButtonElement>('steps-next-horizon'),
    back: byId<HTMLButtonElement>('steps-back'),
    forward: byId<HTMLButtonElement>('steps-forward'),
    play: byId<HTMLButtonElement>('steps-play'),
    fast: byId<HTMLButtonElement>('steps-fast'),
    horizonEnd: byId<HTMLButtonElement>('steps-horizon-end'),
    end: byId<HTMLButtonElement>('steps-end'),
    scrub: byId<HTMLInputElement>('steps-scrub'),
    counts: byId<HTMLDListElement>('steps-counts'),
    caption: byId<HTMLParagraphElement>('steps-caption'),
    compare: byId<HTMLParagraphElement>('steps-compare'),
    message: byId<HTMLDivElement>('steps-message'),
  };

  constructor(private readonly host: SearchViewHost) {
    this.group.name = 'search-steps';
    // Over the path layer's ribbons (the planned walk lies where the incumbent ends up).
    this.dive.renderOrder = 20;
    this.committed.renderOrder = 21;
    this.incumbent.renderOrder = 22;
    for (const m of [this.dive, this.committed, this.incumbent]) (m.material as THREE.Material).depthTest = false;
    this.group.add(this.incumbent, this.dive, this.committed);
    this.group.visible = false;
    host.viewer.add(this.group);
    this.ui.record.addEventListener('click', () => this.record(false));
    this.ui.recordExact.addEventListener('click', () => this.record(true));
    this.ui.prevHorizon.addEventListener('click', () => void this.showHorizon((this.horizon ?? 0) - 1));
    this.ui.nextHorizon.addEventListener('click', () => void this.showHorizon((this.horizon ?? 0) + 1));
    this.ui.back.addEventListener('click', () => this.stepBack());
    this.ui.forward.addEventListener('click', () => this.stepForward());
    this.ui.play.addEventListener('click', () => this.play('slow'));
    this.ui.fast.addEventListener('click', () => this.play('fast'));
    this.ui.horizonEnd.addEventListener('click', () => this.toHorizonEnd());
    this.ui.end.addEventListener('click', () => void this.toEnd());
    this.ui.scrub.addEventListener('input', () => {
      this.stop();
      this.steps?.seek(Number(this.ui.scrub.value));
      this.redraw();
    });
    this.ui.root.addEventListener('toggle', () => {
      this.group.visible = this.ui.root.open && this.steps !== null;
      if (!this.ui.root.open) this.stop();
    });
  }

  get state(): SearchStepsView {
    const s = this.steps;
    const now = s?.now;
    let drawnCut = 0;
    if (s && now) for (let w = 0; w < now.made; w++) if (s.states[w] === WalkState.Cut) drawnCut++;
    const incumbent = this.shownWalk();
    return {
      recording: this.recording,
      error: this.error,
      // A record counts as shown once its first horizon is loaded too.
      summary: this.recording ? null : this.summary,
      horizon: this.horizon,
      step: s?.step ?? 0,
      steps: s?.steps ?? 0,
      expanded: now?.expanded ?? 0,
      cut: now?.cut ?? 0,
      incumbentF: incumbent ? incumbent.f : null,
      incumbentWalk: incumbent && s ? s.chain(incumbent.walk).map((w) => s.walk(w).edge) : [],
      drawn: now?.made ?? 0,
      drawnCut,
      ...(() => {
        const t = s?.tried() ?? { tried: 0, converged: 0 };
        return { placementsTried: t.tried, placementsConverged: t.converged };
      })(),
      caption: this.ui.caption.textContent ?? '',
      playing: this.playing,
    };
  }

  /** Records the search on the current path and settings (`exact`: exact branch and bound),
   *  then shows its first horizon. Resolves once shown (or refused, with the words shown). */
  record(exact: boolean): Promise<void> {
    const input = this.host.input();
    if (typeof input === 'string') {
      this.fail(input);
      return Promise.resolve();
    }
    this.stop();
    this.recording = true;
    this.error = null;
    this.ui.message.hidden = true;
    this.setBusy(true);
    return new Promise<void>((resolve) => {
      this.host.enqueue(async () => {
        try {
          // The cap as typed: the core checks it (0 or absent: its default).
          const cap = Math.round(Number(this.ui.cap.value));
          const params = { ...input.params, exact, ...(Number.isFinite(cap) && cap > 0 ? { trace_walks: cap } : {}) };
          const { summary } = await this.host.client.traceSearch(input.points, params);
          this.summary = summary;
          this.totals.set(exact, {
            expanded: summary.expanded,
            cut: summary.cut,
            f: summary.horizons.reduce((a, h) => a + (h.f ?? 0), 0),
          });
          this.ui.body.hidden = false;
          this.ui.root.open = true;
          await this.showHorizon(0);
        } catch (thrown) {
          this.fail(messageOf(thrown));
        } finally {
          this.recording = false;
          this.setBusy(false);
          resolve();
        }
      });
    });
  }

  /** Shows horizon `index` of the record at its first step (its log paged from the worker). */
  async showHorizon(index: number): Promise<void> {
    const summary = this.summary;
    if (!summary || index < 0 || index >= summary.horizons.length) return;
    this.stop();
    const token = ++this.loadToken;
    const h = summary.horizons[index]!;
    const log = await this.load(index, h);
    if (token !== this.loadToken || this.summary !== summary) return;
    this.horizon = index;
    this.steps = new SearchSteps(log);
    this.steps.seek(0);
    this.buildFan(log);
    this.group.visible = this.ui.root.open;
    this.frame(log);
    this.redraw();
  }

  /** Looks at the horizon's walks: the middle nine tenths of their points (a few walks run
   *  far off, and would leave the rest a speck). */
  private frame(log: HorizonLog): void {
    const n = log.points.length / 2;
    if (n === 0) return;
    const xs: number[] = [];
    const zs: number[] = [];
    const stride = Math.max(1, Math.floor(n / 4000));
    for (let i = 0; i < n; i += stride) {
      xs.push(log.points[i * 2]!);
      zs.push(log.points[i * 2 + 1]!);
    }
    const q = (v: number[], p: number): number => v.sort((a, b) => a - b)[Math.floor(p * (v.length - 1))]!;
    const area = { minX: q(xs, 0.05), maxX: q(xs, 0.95), minZ: q(zs, 0.05), maxZ: q(zs, 0.95) };
    // At least 3 m across: a short horizon's fan is seen with the floor around it.
    const half = Math.hypot(area.maxX - area.minX, area.maxZ - area.minZ) / 2;
    this.host.viewer.frameFloor(area, Math.max(0.4, 1.5 - half));
  }

  stepForward(): void {
    this.stop();
    this.steps?.forward();
    this.redraw();
  }

  stepBack(): void {
    this.stop();
    this.steps?.back();
    this.redraw();
  }

  toHorizonEnd(): void {
    this.stop();
    this.steps?.end();
    this.redraw();
  }

  /** To the last horizon's end. */
  async toEnd(): Promise<void> {
    if (!this.summary) return;
    await this.showHorizon(this.summary.horizons.length - 1);
    this.toHorizonEnd();
  }

  /** Plays the horizon forward, a step (or many) a frame, until its end or a control. */
  play(speed: 'slow' | 'fast'): void {
    if (!this.steps) return;
    if (this.playing === speed) {
      this.stop();
      return;
    }
    this.playing = speed;
    this.ui.play.setAttribute('aria-pressed', String(speed === 'slow'));
    this.ui.fast.setAttribute('aria-pressed', String(speed === 'fast'));
    const started = performance.now();
    const from = this.steps.step;
    const tick = (now: number): void => {
      if (this.playing !== speed || !this.steps) return;
      let more = true;
      const s = this.steps;
      const want =
        speed === 'fast' ? from + Math.ceil(((s.steps - from) * (now - started)) / FAST_MS) : s.step + PLAY_STEPS;
      // At least one step a frame, fixed before stepping (read again each turn, it would never
      // be reached, and the horizon would be played to its end in one frame).
      const target = Math.max(want, s.step + 1);
      while (more && s.step < target) more = s.forward();
      this.redraw();
      if (more) requestAnimationFrame(tick);
      else this.stop();
    };
    requestAnimationFrame(tick);
  }

  private stop(): void {
    this.playing = null;
    this.ui.play.setAttribute('aria-pressed', 'false');
    this.ui.fast.setAttribute('aria-pressed', 'false');
  }

  /** Opens the step-through's section and brings it into view (the tour). */
  reveal(): void {
    this.ui.root.open = true;
    this.ui.root.scrollIntoView({ block: 'nearest' });
  }

  /** A graph or path changed: the record is of another search. */
  reset(): void {
    this.stop();
    this.loadToken++;
    this.summary = null;
    this.steps = null;
    this.horizon = null;
    this.ui.body.hidden = true;
    this.group.visible = false;
  }

  private fail(message: string): void {
    this.error = message;
    this.ui.message.textContent = message;
    this.ui.message.hidden = false;
  }

  private setBusy(busy: boolean): void {
    this.ui.record.disabled = busy;
    this.ui.recordExact.disabled = busy;
    this.ui.record.textContent = busy ? 'Recording…' : 'Record the search';
  }

  /** Horizon `index`'s whole log, a page at a time. */
  private async load(index: number, h: HorizonSummary): Promise<HorizonLog> {
    const events = new Float64Array(h.events * 7);
    const walks: Float64Array[] = [];
    const points: Float32Array[] = [];
    let [e, w, pointsSoFar] = [0, 0, 0];
    while (e < h.events || w < h.walks) {
      const page = await this.host.client.tracePage(index, [e, PAGE], [w, PAGE]);
      events.set(page.events, e * 7);
      // A walk's first point counts from its page's first: from the horizon's first here.
      for (let i = 3; i < page.walks.length; i += WALK) page.walks[i]! += pointsSoFar;
      walks.push(page.walks);
      points.push(page.points);
      pointsSoFar += page.points.length / 2;
      e += page.events.length / 7;
      w += page.walks.length / WALK;
      if (page.events.length === 0 && page.walks.length === 0) break;
    }
    return { events, walks: concat(walks, Float64Array), points: concat(points, Float32Array) };
  }

  /** The fan: every walk's track as line segments, drawn up to the walks made. */
  private buildFan(log: HorizonLog): void {
    if (this.fan) {
      this.group.remove(this.fan);
      this.fan.geometry.dispose();
    }
    const n = log.walks.length / WALK;
    this.vertexStart = new Uint32Array(n + 1);
    let vertices = 0;
    for (let w = 0; w < n; w++) {
      this.vertexStart[w] = vertices;
      vertices += Math.max(0, log.walks[w * WALK + 4]! - 1) * 2;
    }
    this.vertexStart[n] = vertices;
    const positions = new Float32Array(vertices * 3);
    for (let w = 0; w < n; w++) {
      const first = log.walks[w * WALK + 3]!;
      const count = log.walks[w * WALK + 4]!;
      let v = this.vertexStart[w]! * 3;
      for (let k = 0; k + 1 < count; k++) {
        const a = (first + k) * 2;
        positions.set([log.points[a]!, 0.012, log.points[a + 1]!, log.points[a + 2]!, 0.012, log.points[a + 3]!], v);
        v += 6;
      }
    }
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute('position', new THREE.BufferAttribute(positions, 3));
    geometry.setAttribute('color', new THREE.BufferAttribute(new Float32Array(vertices * 3), 3));
    this.fan = new THREE.LineSegments(
      geometry,
      new THREE.LineBasicMaterial({ vertexColors: true, transparent: true, opacity: 0.85, depthWrite: false }),
    );
    this.fan.renderOrder = 3;
    this.group.add(this.fan);
    // The placements FABRIK was tried at: a ring at the walk's end, green where it converged.
    if (this.placements) {
      this.group.remove(this.placements);
      this.placements.geometry.dispose();
    }
    this.placementWalks = [];
    for (let w = 0; w < n; w++) if (log.walks[w * WALK + 5]! > 0) this.placementWalks.push(w);
    const ring = new THREE.RingGeometry(0.035, 0.055, 16).rotateX(-Math.PI / 2);
    const material = flatMaterial(0xffffff);
    material.depthTest = false;
    this.placements = new THREE.InstancedMesh(ring, material, Math.max(1, this.placementWalks.length));
    const m = new THREE.Matrix4();
    this.placementWalks.forEach((w, i) => {
      const first = log.walks[w * WALK + 3]!;
      const last = (first + log.walks[w * WALK + 4]! - 1) * 2;
      m.makeTranslation(log.points[last]!, 0.026, log.points[last + 1]!);
      this.placements!.setMatrixAt(i, m);
      this.placements!.setColorAt(i, log.walks[w * WALK + 5] === 2 ? CONVERGED : FAILED);
    });
    this.placements.count = 0;
    this.placements.renderOrder = 23;
    this.group.add(this.placements);
  }

  /** The walk the horizon would return now: the incumbent, or the kept dive where better. */
  private shownWalk(): { walk: number; f: number } | null {
    const now = this.steps?.now;
    if (!now) return null;
    const inc = now.incumbent !== null ? { walk: now.incumbent, f: now.incumbentF! } : null;
    const dive = now.dive !== null ? { walk: now.dive, f: now.diveF! } : null;
    if (inc && dive) return dive.f < inc.f ? dive : inc;
    return inc ?? dive;
  }

  private redraw(): void {
    const s = this.steps;
    const summary = this.summary;
    if (!s || !summary || this.horizon === null || !this.fan) return;
    const h = summary.horizons[this.horizon]!;
    const now = s.now;
    // Colours: by f against the horizon's walk (its f is green, twice it red).
    const colors = this.fan.geometry.getAttribute('color') as THREE.BufferAttribute;
    const array = colors.array as Float32Array;
    const scale = Math.max(h.f ?? 1, 1e-6) * 2;
    const c = new THREE.Color();
    const paint = (w: number): void => {
      const state = s.states[w];
      if (state === WalkState.Cut) c.copy(CUT);
      else c.setHSL(0.33 * (1 - Math.min(1, Math.max(0, s.walk(w).f / scale))), 0.75, state === WalkState.Open ? 0.5 : 0.38);
      for (let v = this.vertexStart[w]!; v < this.vertexStart[w + 1]!; v++) {
        array[v * 3] = c.r;
        array[v * 3 + 1] = c.g;
        array[v * 3 + 2] = c.b;
      }
    };
    // Only the vertices repainted go to the GPU (the whole fan's colours are megabytes: sent
    // every frame while playing, they cost more than drawing it).
    let [lo, hi] = [Infinity, 0];
    const paintWalks = (first: number, end: number): void => {
      end = Math.min(end, s.walks);
      if (end <= first) return;
      for (let w = first; w < end; w++) paint(w);
      lo = Math.min(lo, this.vertexStart[first]!);
      hi = Math.max(hi, this.vertexStart[end]!);
    };
    const changes = s.takeChanges();
    if (changes === null) paintWalks(0, now.made);
    else for (let i = 0; i < changes.length; i += 2) paintWalks(changes[i]!, changes[i]! + changes[i + 1]!);
    if (hi > lo) {
      colors.addUpdateRange(lo * 3, (hi - lo) * 3);
      colors.needsUpdate = true;
    }
    this.fan.geometry.setDrawRange(0, this.vertexStart[now.made] ?? 0);
    this.ribbon(this.incumbent, now.incumbent, 0.05, 0.02);
    this.ribbon(this.dive, now.dive !== null && (now.incumbent === null || now.diveF! < now.incumbentF!) ? now.dive : null, 0.04, 0.018);
    // The committed prefix, once the horizon is over (a horizon cut short at the cap ends its
    // record before the search did: its walk lies past what was recorded).
    const recorded = now.cursor >= s.events;
    const over = recorded && h.complete;
    const shown = this.shownWalk();
    this.ribbon(this.committed, over && shown ? shown.walk : null, 0.07, 0.024, h.committed.length);
    // Rings for the walks made so far (instances in walk order, as made).
    if (this.placements) this.placements.count = s.tried().tried;
    this.ui.scrub.max = String(s.steps);
    this.ui.scrub.value = String(s.step);
    this.texts(h, over, recorded);
    this.host.viewer.invalidate();
  }

  /** Draws `mesh` along walk `walk`'s chain (its first `take` edges), or hides it. */
  private ribbon(mesh: THREE.Mesh, walk: number | null, width: number, y: number, take = Infinity): void {
    const s = this.steps;
    mesh.visible = walk !== null && s !== null;
    if (walk === null || !s) return;
    const pts: FloorPoint[] = [];
    const log = s.log;
    for (const w of s.chain(walk).slice(0, take)) {
      const { first, count } = s.walk(w);
      for (let k = 0; k < count; k++) pts.push([log.points[(first + k) * 2]!, log.points[(first + k) * 2 + 1]!]);
    }
    mesh.geometry.dispose();
    mesh.geometry = ribbonGeometry(pts, width, y);
  }

  private texts(h: HorizonSummary, over: boolean, recorded: boolean): void {
    const s = this.steps!;
    const now = s.now;
    const summary = this.summary!;
    const i = this.horizon!;
    this.ui.horizonLabel.textContent = `Horizon ${i + 1} of ${summary.horizons.length}${h.search > 0 ? ` (search ${h.search + 1})` : ''}`;
    this.ui.prevHorizon.disabled = i === 0;
    this.ui.nextHorizon.disabled = i + 1 >= summary.horizons.length;
    const fmt = (v: number | null): string => (v === null ? '—' : v.toFixed(2));
    const rows: [string, string][] = [
      ['expanded', `${now.expanded.toLocaleString('en')} of ${h.expanded.toLocaleString('en')}`],
      ['cut', `${now.cut.toLocaleString('en')} of ${h.cut.toLocaleString('en')}`],
      ['incumbent f', fmt(this.shownWalk()?.f ?? null)],
      ['cut line', now.line === null ? '—' : fmt(now.line)],
      ['task', now.task === null ? 'frontier' : `${now.task + 1} of ${h.tasks}`],
      ['step', `${s.step} of ${s.steps}`],
    ];
    if (this.placementWalks.length > 0) {
      const t = s.tried();
      rows.push(['FABRIK tried', `${t.tried} placements, ${t.converged} converged`]);
    }
    this.ui.counts.replaceChildren(
      ...rows.flatMap(([k, v]) => {
        const dt = document.createElement('dt');
        dt.textContent = k;
        const dd = document.createElement('dd');
        dd.textContent = v;
        return [dt, dd];
      }),
    );
    const caption = over
      ? this.endCaption(h)
      : recorded
        ? `The record of this horizon stops here, at the cap of ${summary.cap.toLocaleString('en')} walks; the search went on (its counts above are whole) to a walk of f ${h.f === null ? '—' : h.f.toFixed(2)}, not drawn.`
        : this.stepCaption();
    this.ui.caption.textContent = caption + this.placementCaption();
    const parts = [...this.totals].map(
      ([exact, t]) => `${exact ? 'exact' : 'default'}: ${t.expanded.toLocaleString('en')} expanded, ${t.cut.toLocaleString('en')} cut`,
    );
    this.ui.compare.textContent =
      `This record: ${summary.exact ? 'exact branch and bound' : 'the default search (within the tolerance)'}. ` +
      (parts.length > 1 ? `Records so far — ${parts.join('; ')}.` : 'Record the other mode to compare.') +
      (h.complete ? '' : ` This horizon's record stops at the cap of ${summary.cap.toLocaleString('en')} walks; its counts are whole.`);
  }

  private stepCaption(): string {
    const s = this.steps!;
    const now = s.now;
    if (now.stepped === 0) {
      return 'Before the first step: the horizon starts from where the last one committed (the first from every start of the graph).';
    }
    const last = now.last;
    const f = last !== null ? s.walk(last).f.toFixed(2) : null;
    if (now.task === null) {
      return `Building the frontier: the most promising partial walk${f ? ` (f ${f})` : ''} is expanded until there are enough tasks; then ${now.dive !== null ? 'a greedy dive bounds the horizon' : 'the tasks are searched in order'}.`;
    }
    return `Task ${now.task + 1}: depth-first, each walk's children sorted by f; a child whose f plus a lower bound on the rest reaches the cut line (${now.line === null ? 'none yet' : now.line.toFixed(2)}) is cut (grey)${f ? `; last expanded f ${f}` : ''}.`;
  }

  /** For a walk-and-reach: where FABRIK was tried, and what that did to the search. */
  private placementCaption(): string {
    if (this.placementWalks.length === 0) return '';
    const t = this.steps!.tried();
    if (t.tried === 0) return ' No walk has come within arm\'s reach of the target yet.';
    return (
      ` FABRIK has been tried at ${t.tried} placement${t.tried === 1 ? '' : 's'} (rings): ${t.converged} converged (green: the walk is complete there)` +
      (t.tried > t.converged ? `, ${t.tried - t.converged} failed (red: not an end, so the search goes on past them).` : '.')
    );
  }

  private endCaption(h: HorizonSummary): string {
    const why =
      h.end === 'settled'
        ? `the next task's lower bound reached the cut line, so its ${h.tasks_left} remaining tasks are cut unsearched`
        : h.end === 'task cap'
          ? 'a task stopped at the task cap (the guarantee of this horizon is weaker, and stated with the walk)'
          : h.end === 'budget'
            ? "the plan's budget of expansions or time ran out"
            : 'every task was searched';
    return `Horizon over: ${why}. Its walk (blue) has f ${h.f === null ? '—' : h.f.toFixed(2)}; the first ${h.committed.length} edges (purple) are committed, and the next horizon searches on from their end.`;
  }
}

function concat<T extends Float64Array | Float32Array>(parts: T[], Kind: { new (n: number): T }): T {
  const out = new Kind(parts.reduce((a, p) => a + p.length, 0));
  let at = 0;
  for (const p of parts) {
    out.set(p, at);
    at += p.length;
  }
  return out;
}
