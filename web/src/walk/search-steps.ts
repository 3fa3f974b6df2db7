/**
 * The search's step-through, as data: one horizon's recorded log (the core's own record of its
 * branch and bound, rust-core/src/plan/trace.rs; docs/algorithms.md §10) replayed up to a
 * cursor. No search happens here: the page only reads what the core did, event by event.
 *
 * A "step" is one expansion (a walk extended by one edge: its children scored): the cursor moves
 * from one expansion event to the next, taking the cuts, incumbents and tasks between with it.
 * Going back replays the log from its start (a horizon's log is at most the record's cap).
 */

/** Numbers per event and per walk, as `walkreach::plan::trace::{EVENT, WALK}`. */
export const EVENT = 7;
export const WALK = 6;
/** The parent of a walk from the horizon's root (2³² − 1). */
export const ROOT = 4294967295;

/** Event kinds, as `Event::record` numbers them. */
export const Kind = { Expand: 0, Cut: 1, Best: 2, Seed: 3, Dive: 4, Task: 5, Stop: 6 } as const;

/** What has happened to a walk by the cursor: unmade; open (scored, waiting on its level or
 *  the frontier); expanded; cut; complete (an incumbent, or a dive's end). */
export const WalkState = { Unmade: 0, Open: 1, Expanded: 2, Cut: 3, Complete: 4 } as const;
export type WalkState = (typeof WalkState)[keyof typeof WalkState];

/** One horizon's log, as paged from the worker. */
export interface HorizonLog {
  /** EVENT numbers per event. */
  events: Float64Array;
  /** WALK numbers per walk: parent, edge, f, first point, point count, and where the search
   *  tried a placement at its end (the manipulation planner's FABRIK): 0 not, 1 failed, 2
   *  converged. */
  walks: Float64Array;
  /** x, z pairs of every walk's placed root track. */
  points: Float32Array;
}

/** The replayed state at the cursor. */
export interface StepState {
  /** Events applied (the cursor), and steps taken (expansions and dives). */
  cursor: number;
  stepped: number;
  /** Expansions and counted cuts so far. */
  expanded: number;
  cut: number;
  /** The incumbent (best complete walk so far) and its f, or null. */
  incumbent: number | null;
  incumbentF: number | null;
  /** The kept dive's walk and f (the first horizon's greedy bound), or null. */
  dive: number | null;
  diveF: number | null;
  /** The task in progress (its index), its line, or null before the tasks. */
  task: number | null;
  line: number | null;
  /** The last walk expanded, or null. */
  last: number | null;
  /** Walks made so far (the walks 0 .. made − 1 have a state). */
  made: number;
}

export class SearchSteps {
  readonly events: number;
  readonly walks: number;
  /** Per walk: its WalkState at the cursor. */
  readonly states: Uint8Array;
  private state: StepState;
  /** Walks whose state changed since `takeChanges` (first, count), or null when every walk
   *  may have (after a seek). */
  private changes: number[] | null = null;
  /** Event indices of the steps (expansions and dives), in order. */
  private readonly expansions: number[] = [];
  /** Placements tried at the ends of walks 0 … w − 1, and how many converged (w = 0 … walks). */
  private readonly triedBefore: Uint32Array;
  private readonly convergedBefore: Uint32Array;

  constructor(readonly log: HorizonLog) {
    this.events = log.events.length / EVENT;
    this.walks = log.walks.length / WALK;
    this.states = new Uint8Array(this.walks);
    for (let i = 0; i < this.events; i++) {
      if (this.isStep(i)) this.expansions.push(i);
    }
    this.triedBefore = new Uint32Array(this.walks + 1);
    this.convergedBefore = new Uint32Array(this.walks + 1);
    for (let w = 0; w < this.walks; w++) {
      const t = log.walks[w * WALK + 5]!;
      this.triedBefore[w + 1] = this.triedBefore[w]! + (t > 0 ? 1 : 0);
      this.convergedBefore[w + 1] = this.convergedBefore[w]! + (t === 2 ? 1 : 0);
    }
    this.state = SearchSteps.start();
  }

  private static start(): StepState {
    return {
      cursor: 0,
      stepped: 0,
      expanded: 0,
      cut: 0,
      incumbent: null,
      incumbentF: null,
      dive: null,
      diveF: null,
      task: null,
      line: null,
      last: null,
      made: 0,
    };
  }

  get now(): Readonly<StepState> {
    return this.state;
  }

  /** Steps in the log: each expansion, and each dive (a greedy walk of many). */
  get steps(): number {
    return this.expansions.length;
  }

  /** The steps taken so far. */
  get step(): number {
    return this.state.stepped;
  }

  /** A walk's parent (ROOT for one from the horizon's root), edge, f, points and placement. */
  walk(w: number): { parent: number; edge: number; f: number; first: number; count: number; tried: number } {
    const r = this.log.walks;
    const o = w * WALK;
    return { parent: r[o]!, edge: r[o + 1]!, f: r[o + 2]!, first: r[o + 3]!, count: r[o + 4]!, tried: r[o + 5]! };
  }

  /** Placements tried at the ends of walks made so far, and how many converged. */
  tried(): { tried: number; converged: number } {
    const made = this.state.made;
    return { tried: this.triedBefore[made]!, converged: this.convergedBefore[made]! };
  }

  /** The walks from the root to `w`, root first. */
  chain(w: number): number[] {
    const out: number[] = [];
    for (let at = w; at !== ROOT && out.length <= this.walks; at = this.log.walks[at * WALK]!) out.push(at);
    return out.reverse();
  }

  /** Takes one more step (or returns false at the log's end), with what follows it up to the
   *  next step (its cuts, incumbents and tasks). */
  forward(): boolean {
    if (this.state.cursor >= this.events) return false;
    this.apply(this.state.cursor);
    this.upToStep();
    return true;
  }

  /** The walks changed since the last call (first, count pairs), or null for all of them. */
  takeChanges(): number[] | null {
    const c = this.changes;
    this.changes = [];
    return c;
  }

  /** Goes back one step. */
  back(): void {
    this.seek(Math.max(0, this.state.stepped - 1));
  }

  /** Replays from the start to `step` steps. */
  seek(step: number): void {
    this.states.fill(WalkState.Unmade);
    this.state = SearchSteps.start();
    const target = Math.max(0, Math.min(step, this.steps));
    // The events before the first step come with step 0.
    this.upToStep();
    while (this.state.stepped < target && this.forward());
    this.changes = null;
  }

  private upToStep(): void {
    while (this.state.cursor < this.events && !this.isStep(this.state.cursor)) this.apply(this.state.cursor);
  }

  private isStep(i: number): boolean {
    const k = this.log.events[i * EVENT];
    return k === Kind.Expand || k === Kind.Dive;
  }

  /** To the log's end. */
  end(): void {
    while (this.state.cursor < this.events) this.apply(this.state.cursor);
  }

  private set(first: number, count: number, state: WalkState): void {
    for (let w = first; w < first + count && w < this.walks; w++) this.states[w] = state;
    this.changes?.push(first, count);
  }

  private make(first: number, count: number, state: WalkState): void {
    this.set(first, count, state);
    this.state.made = Math.max(this.state.made, Math.min(this.walks, first + count));
  }

  private apply(i: number): void {
    const e = this.log.events;
    const o = i * EVENT;
    const s = this.state;
    s.cursor = i + 1;
    switch (e[o]) {
      case Kind.Expand: {
        const walk = e[o + 1]!;
        if (walk !== ROOT) this.set(walk, 1, WalkState.Expanded);
        this.make(e[o + 2]!, e[o + 3]!, WalkState.Open);
        s.expanded += 1;
        s.stepped += 1;
        s.last = walk === ROOT ? null : walk;
        return;
      }
      case Kind.Cut: {
        const first = e[o + 1]!;
        const count = e[o + 2]!;
        this.set(first, count, WalkState.Cut);
        if (e[o + 4] !== 2) s.cut += count;
        return;
      }
      case Kind.Best:
        s.incumbent = e[o + 1]!;
        s.incumbentF = e[o + 2]!;
        this.set(s.incumbent, 1, WalkState.Complete);
        return;
      case Kind.Seed: {
        const first = e[o + 1]!;
        const count = e[o + 2]!;
        this.make(first, count, WalkState.Expanded);
        if (count > 0) {
          s.incumbent = first + count - 1;
          s.incumbentF = e[o + 3]!;
          this.set(s.incumbent, 1, WalkState.Complete);
        }
        return;
      }
      case Kind.Dive: {
        const first = e[o + 2]!;
        const count = e[o + 3]!;
        this.make(first, count, WalkState.Expanded);
        s.expanded += e[o + 6]!;
        s.stepped += 1;
        if (count > 0) this.set(first + count - 1, 1, WalkState.Complete);
        if (e[o + 5] === 1 && count > 0) {
          s.dive = first + count - 1;
          s.diveF = e[o + 4]!;
        }
        return;
      }
      case Kind.Task:
        s.task = e[o + 1]!;
        s.line = Number.isFinite(e[o + 4]!) ? e[o + 4]! : null;
        return;
      default:
        return;
    }
  }
}
