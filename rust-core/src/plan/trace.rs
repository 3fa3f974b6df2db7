//! The search, recorded: what each horizon's branch and bound did, step by step, for a student
//! to replay (`docs/algorithms.md` §10). The log is written by the search itself as it runs
//! ([`super::search`]: the frontier, the dives, each task's expansions and cuts), not by a
//! second search, so replaying it gives the walk and the counts the search reports.
//!
//! **Walks.** Every partial walk the search scores is a [`TraceWalk`]: its parent walk (or
//! none: a walk from the horizon's root), its last edge, its f beyond the root, and where that
//! edge is placed on the floor. Walks are numbered in the order they were made, per horizon.
//!
//! **Events.** [`Event`]s in the order the search did them: a walk expanded (its children made),
//! children cut (by the sorted order or by the bound), a new incumbent, a greedy dive, a task
//! begun, a task stopped. The expansions of a horizon's events add up to its `expanded`,
//! its counted cuts to its `cut`, and both, over the horizons, to the plan's
//! [`super::SearchStats`].
//!
//! **The cap.** A horizon records at most [`PlanParams::trace_walks`](super::PlanParams) walks:
//! once an event would pass it, that event and every one after it in the horizon go unrecorded
//! (the horizon's counts still count them, and `complete` says so). The same rule cuts a task's
//! log where it runs (given the room the horizon's log has left) and again where its horizon
//! takes it.
//!
//! **One thread.** A recorded search runs its tasks one at a time: with several at once, a task
//! run under an older line is counted and would be recorded though its result is thrown away
//! (or run again), so the record would depend on the number of threads. The walk does not.

use crate::graph::distance::FloorTransform;
use serde::{Deserialize, Serialize};

/// No walk: the parent of a walk from the horizon's root.
pub const ROOT: u32 = u32::MAX;
/// In a task's own log, the task's walk (numbered by the horizon, not the task).
pub(super) const TASK: u32 = u32::MAX - 1;

/// One partial walk the search scored.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TraceWalk {
    /// The walk it extends ([`ROOT`]: the horizon's root).
    pub parent: u32,
    /// Its last edge (of the plan graph).
    pub edge: u32,
    /// f beyond the horizon's root: for a walk scored only until it reached the cut line, at
    /// least that.
    pub f: f64,
    /// Where its last edge starts on the floor (the edge's track is placed by it).
    pub place: FloorTransform,
    /// Where the search has a goal that tries placements (the manipulation planner: FABRIK at
    /// the edge's end), what it decided there: `Some(true)` converged (the walk is complete),
    /// `Some(false)` failed (the search goes on past it); `None`: not tried.
    pub tried: Option<bool>,
}

/// Why children were cut.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum CutBy {
    /// Their f reached the line (children are sorted by f: the rest of the level with it).
    Line,
    /// f plus a lower bound on what the rest of the horizon adds (`bound`) reached the line.
    Bound { bound: f64 },
    /// A partial walk of the frontier whose lower bound reached the line: dropped before the
    /// tasks (not counted among the search's cuts).
    Frontier,
}

/// Why a horizon's search ended.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum EndBy {
    /// Every task was searched.
    Searched,
    /// The next task's lower bound reached the line: it and every task after it are cut.
    Settled { tasks_left: u32 },
    /// A task stopped at the task cap (the horizon's guarantee is weaker, and stated).
    TaskCap,
    /// The plan's budget of expansions or time ran out.
    Budget,
}

/// One step of a horizon's search.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Event {
    /// Walk `walk` ([`ROOT`]: the horizon's root) extended by one edge: its children, scored
    /// and sorted by f, are walks `first .. first + count`. One expansion.
    Expand { walk: u32, first: u32, count: u32 },
    /// Walks `first .. first + count` (siblings) cut under the line `line`.
    Cut {
        first: u32,
        count: u32,
        line: f64,
        by: CutBy,
    },
    /// A complete walk better than any before: the incumbent, with its f.
    Best { walk: u32, f: f64 },
    /// The previous horizon's walk beyond what it committed, played on and finished greedily
    /// (walks `first .. first + count`, each extending the one before): the first incumbent.
    Seed { first: u32, count: u32, f: f64 },
    /// From walk `from`, a greedy dive (or, toward a stand, the best of its stand dives) of
    /// `count` edges, walks `first ..`: complete, with f `f`; `kept` if it bounds the horizon
    /// from then on. `tried`: the expansions it took.
    Dive {
        from: u32,
        first: u32,
        count: u32,
        f: f64,
        kept: bool,
        tried: u32,
    },
    /// Task `index` begun: walk `walk`, whose lower bound is `key`, searched under `line`.
    Task {
        index: u32,
        walk: u32,
        key: f64,
        line: f64,
    },
    /// A task stopped: at the task cap (`capped`) or the plan's budget.
    Stop { capped: bool },
}

impl Event {
    /// The walks the event makes.
    fn new_walks(&self) -> u32 {
        match *self {
            Event::Expand { count, .. } | Event::Seed { count, .. } | Event::Dive { count, .. } => {
                count
            }
            _ => 0,
        }
    }

    /// The expansions it stands for.
    pub fn expansions(&self) -> u64 {
        match *self {
            Event::Expand { .. } => 1,
            Event::Dive { tried, .. } => tried as u64,
            _ => 0,
        }
    }

    /// The walks it cuts that the search counts among its cuts.
    pub fn cuts(&self) -> u64 {
        match *self {
            Event::Cut { count, by, .. } if by != CutBy::Frontier => count as u64,
            _ => 0,
        }
    }

    /// The event with its walk numbers `w` mapped through `f`.
    fn map(self, f: impl Fn(u32) -> u32) -> Event {
        match self {
            Event::Expand { walk, first, count } => Event::Expand {
                walk: f(walk),
                first: f(first),
                count,
            },
            Event::Cut {
                first,
                count,
                line,
                by,
            } => Event::Cut {
                first: f(first),
                count,
                line,
                by,
            },
            Event::Best { walk, f: v } => Event::Best {
                walk: f(walk),
                f: v,
            },
            Event::Seed { first, count, f: v } => Event::Seed {
                first: f(first),
                count,
                f: v,
            },
            Event::Dive {
                from,
                first,
                count,
                f: v,
                kept,
                tried,
            } => Event::Dive {
                from: f(from),
                first: f(first),
                count,
                f: v,
                kept,
                tried,
            },
            Event::Task {
                index,
                walk,
                key,
                line,
            } => Event::Task {
                index,
                walk: f(walk),
                key,
                line,
            },
            e => e,
        }
    }
}

/// A log being written: walks and events, up to a cap on walks (see the module docs).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Log {
    pub walks: Vec<TraceWalk>,
    pub events: Vec<Event>,
    /// Walks it may hold.
    cap: u32,
    /// An event was left out for the cap: so is every one after it.
    pub full: bool,
}

impl Log {
    pub(super) fn new(cap: u32) -> Log {
        Log {
            cap,
            ..Log::default()
        }
    }

    /// How many walks a task may record for this log: the room left (at least 1, where the
    /// log's own cap then decides), 0 once full.
    pub(super) fn room(&self) -> u32 {
        if self.full {
            0
        } else {
            self.cap.saturating_sub(self.walks.len() as u32).max(1)
        }
    }

    /// The number the next walk made gets.
    pub(super) fn next_walk(&self) -> u32 {
        self.walks.len() as u32
    }

    /// Whether an event making `n` walks still fits (false from the first that did not).
    pub(super) fn fits(&mut self, n: u32) -> bool {
        if !self.full && self.walks.len() as u64 + n as u64 > self.cap as u64 {
            self.full = true;
        }
        !self.full
    }

    /// Records `e`, whose new walks are `walks` (as many as it says), if it fits.
    pub(super) fn push(&mut self, e: Event, walks: impl IntoIterator<Item = TraceWalk>) {
        if self.fits(e.new_walks()) {
            self.walks.extend(walks);
            self.events.push(e);
        }
    }

    /// A task's log, recorded from walk `task` (its [`TASK`]), appended under this log's cap.
    pub(super) fn absorb(&mut self, log: Log, task: u32) {
        if self.full {
            return;
        }
        let offset = self.walks.len() as u32;
        let map = |w: u32| match w {
            TASK => task,
            ROOT => ROOT,
            w => w + offset,
        };
        let mut walks = log.walks.into_iter();
        for e in log.events {
            let n = e.new_walks() as usize;
            let made: Vec<TraceWalk> = walks
                .by_ref()
                .take(n)
                .map(|w| TraceWalk {
                    parent: map(w.parent),
                    ..w
                })
                .collect();
            self.push(e.map(map), made);
        }
        if log.full {
            self.full = true;
        }
    }
}

/// One horizon's search, recorded.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HorizonTrace {
    /// Which search of the plan it belongs to (0; a plan that searches its approach to an
    /// arrival again, or again to the path's end, starts a new search: 1, 2, …).
    pub search: u32,
    /// The horizon: walks are complete at this many frames (counted from the plan's start).
    pub frames: usize,
    /// f of the horizon's root (the walk committed before it), and the frames it adds.
    pub base: f64,
    pub root_frames: usize,
    /// The walk's edges committed before this horizon (in its search), and what it committed.
    pub edges_before: usize,
    pub committed: Vec<u32>,
    /// The horizon's walk (its best), whose first edges were committed; its f beyond the
    /// root.
    pub walk: Vec<u32>,
    pub f: Option<f64>,
    /// What the horizon's search counted (every expansion and cut, recorded or not).
    pub expanded: u64,
    pub cut: u64,
    /// The tasks its walks were split into.
    pub tasks: u32,
    /// The cut line when it ended, and why it ended.
    pub line: f64,
    pub end: EndBy,
    pub log: Log,
}

impl HorizonTrace {
    /// Every step was recorded (none left out for the cap).
    pub fn complete(&self) -> bool {
        !self.log.full
    }
}

/// A plan's search, recorded: its horizons in the order searched.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct SearchTrace {
    /// Walks each horizon records at most.
    pub cap: u32,
    pub horizons: Vec<HorizonTrace>,
}

impl SearchTrace {
    /// The committed walk, replayed from the horizons: each appends what it committed to the
    /// walk as its search had it when it began.
    pub fn committed_walk(&self) -> Vec<u32> {
        let mut walk = Vec::new();
        for h in &self.horizons {
            walk.truncate(h.edges_before);
            walk.extend(&h.committed);
        }
        walk
    }
}

/// Numbers per event in [`Event::record`].
pub const EVENT: usize = 7;
/// Numbers per walk in [`walk_records`]: parent, edge, f, first point, points, tried.
pub const WALK: usize = 6;

impl Event {
    /// The event as numbers for a view (walk numbers as they are; [`ROOT`] is 2³² − 1):
    /// `[kind, …]` with kind 0 expand `[walk, first, count]`; 1 cut `[first, count, line,
    /// by (0 line, 1 bound, 2 frontier), bound]`; 2 best `[walk, f]`; 3 seed `[first, count,
    /// f]`; 4 dive `[from, first, count, f, kept, tried]`; 5 task `[index, walk, key, line]`;
    /// 6 stop `[capped]`. Unused places are 0.
    pub fn record(&self) -> [f64; EVENT] {
        let n = |v: u32| v as f64;
        let b = |v: bool| if v { 1.0 } else { 0.0 };
        match *self {
            Event::Expand { walk, first, count } => {
                [0.0, n(walk), n(first), n(count), 0.0, 0.0, 0.0]
            }
            Event::Cut {
                first,
                count,
                line,
                by,
            } => {
                let (k, bound) = match by {
                    CutBy::Line => (0.0, 0.0),
                    CutBy::Bound { bound } => (1.0, bound),
                    CutBy::Frontier => (2.0, 0.0),
                };
                [1.0, n(first), n(count), line, k, bound, 0.0]
            }
            Event::Best { walk, f } => [2.0, n(walk), f, 0.0, 0.0, 0.0, 0.0],
            Event::Seed { first, count, f } => [3.0, n(first), n(count), f, 0.0, 0.0, 0.0],
            Event::Dive {
                from,
                first,
                count,
                f,
                kept,
                tried,
            } => [4.0, n(from), n(first), n(count), f, b(kept), n(tried)],
            Event::Task {
                index,
                walk,
                key,
                line,
            } => [5.0, n(index), n(walk), key, line, 0.0, 0.0],
            Event::Stop { capped } => [6.0, b(capped), 0.0, 0.0, 0.0, 0.0, 0.0],
        }
    }
}

/// Walks `range` of a horizon's log for a view: [`WALK`] numbers each (parent, edge, f, where
/// its points start in `points` and how many, and [`TraceWalk::tried`] as 0 not tried, 1
/// failed, 2 converged), and its last edge's root track placed on the floor (x, z pairs),
/// simplified to within `tolerance` metres by [`simplify`] (0, negative or not a number: every
/// frame's point but those exactly on the segment replacing them). A view draws hundreds of
/// thousands of walks: at 1 cm most edges' tracks are one or two segments, not one a frame.
pub fn walk_records(
    g: &super::PlanGraph,
    log: &Log,
    range: std::ops::Range<usize>,
    tolerance: f64,
) -> (Vec<f64>, Vec<f32>) {
    let mut records = Vec::with_capacity(range.len() * WALK);
    let mut points = Vec::new();
    let mut placed = Vec::new();
    let mut keep = Vec::new();
    for w in &log.walks[range] {
        let track = &g.edges[w.edge as usize].track;
        let place = w.place.applier();
        let start = points.len() / 2;
        placed.clear();
        placed.extend(track.iter().map(|&(x, z)| place.apply(x, z)));
        simplify(&placed, tolerance, &mut keep);
        for &k in &keep {
            let (px, pz) = placed[k];
            points.extend([px as f32, pz as f32]);
        }
        let count = points.len() / 2 - start;
        records.extend([
            w.parent as f64,
            w.edge as f64,
            w.f,
            start as f64,
            count as f64,
            match w.tried {
                None => 0.0,
                Some(false) => 1.0,
                Some(true) => 2.0,
            },
        ]);
    }
    (records, points)
}

/// The points of the polyline `line` to keep (their indices, in order, into `keep`) so that
/// every point left out lies within `tolerance` of the segment that replaces it: Douglas and
/// Peucker's simplification (1973) — the span's farthest point from its chord is kept while it
/// is farther than `tolerance`, and the two halves are simplified in turn. The first and last
/// points are always kept. Spans are taken from a stack, not by recursion (a track may be
/// thousands of frames), and ties go to the first farthest point, so the result is the same
/// everywhere.
pub fn simplify(line: &[(f64, f64)], tolerance: f64, keep: &mut Vec<usize>) {
    keep.clear();
    let n = line.len();
    if n <= 2 {
        keep.extend(0..n);
        return;
    }
    // Squared distances, compared with the squared tolerance (IEEE-exact on every target).
    let tolerance2 = if tolerance > 0.0 {
        tolerance * tolerance
    } else {
        0.0
    };
    let mut kept = vec![false; n];
    kept[0] = true;
    kept[n - 1] = true;
    let mut spans = vec![(0, n - 1)];
    while let Some((a, b)) = spans.pop() {
        let mut far = (0.0, a);
        for k in a + 1..b {
            let d = segment_distance2(line[k], line[a], line[b]);
            if d > far.0 {
                far = (d, k);
            }
        }
        if far.0 > tolerance2 {
            kept[far.1] = true;
            spans.push((far.1, b));
            spans.push((a, far.1));
        }
    }
    keep.extend((0..n).filter(|&k| kept[k]));
}

/// The squared distance from `p` to the segment `a`–`b` (to `a` where the segment is a point).
fn segment_distance2(p: (f64, f64), a: (f64, f64), b: (f64, f64)) -> f64 {
    let (dx, dz) = (b.0 - a.0, b.1 - a.1);
    let len2 = dx * dx + dz * dz;
    let t = if len2 > 0.0 {
        (((p.0 - a.0) * dx + (p.1 - a.1) * dz) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let (ex, ez) = (p.0 - a.0 - t * dx, p.1 - a.1 - t * dz);
    ex * ex + ez * ez
}

/// What a view shows of a trace before it pages through a horizon's log.
#[derive(Debug, Clone, Serialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct TraceSummary {
    /// Walks each horizon records at most.
    pub cap: u32,
    /// The plan's walk (its edges) and its counts, as the search reported them.
    pub edges: Vec<u32>,
    #[cfg_attr(feature = "ts", ts(type = "number"))]
    pub expanded: u64,
    #[cfg_attr(feature = "ts", ts(type = "number"))]
    pub cut: u64,
    pub exact: bool,
    pub horizons: Vec<HorizonSummary>,
}

/// One horizon of a [`TraceSummary`] (see [`HorizonTrace`]; non-finite numbers are null).
#[derive(Debug, Clone, Serialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct HorizonSummary {
    pub search: u32,
    pub frames: u32,
    pub root_frames: u32,
    pub base: f64,
    pub edges_before: u32,
    pub committed: Vec<u32>,
    pub walk: Vec<u32>,
    pub f: Option<f64>,
    #[cfg_attr(feature = "ts", ts(type = "number"))]
    pub expanded: u64,
    #[cfg_attr(feature = "ts", ts(type = "number"))]
    pub cut: u64,
    pub tasks: u32,
    pub line: Option<f64>,
    /// Why it ended: "searched", "settled" (with `tasks_left` cut by the line), "task cap" or
    /// "budget".
    pub end: String,
    pub tasks_left: u32,
    /// What its log holds.
    pub events: u32,
    pub walks: u32,
    pub complete: bool,
}

impl SearchTrace {
    /// The summary for a view of the plan `edges` with counts `expanded` and `cut`.
    pub fn summary(&self, edges: &[usize], stats: &super::SearchStats) -> TraceSummary {
        let finite = |v: f64| v.is_finite().then_some(v);
        TraceSummary {
            cap: self.cap,
            edges: edges.iter().map(|&e| e as u32).collect(),
            expanded: stats.expanded,
            cut: stats.cut,
            exact: stats.guarantee.is_exact(),
            horizons: self
                .horizons
                .iter()
                .map(|h| {
                    let (end, tasks_left) = match h.end {
                        EndBy::Searched => ("searched", 0),
                        EndBy::Settled { tasks_left } => ("settled", tasks_left),
                        EndBy::TaskCap => ("task cap", 0),
                        EndBy::Budget => ("budget", 0),
                    };
                    HorizonSummary {
                        search: h.search,
                        frames: h.frames as u32,
                        root_frames: h.root_frames as u32,
                        base: h.base,
                        edges_before: h.edges_before as u32,
                        committed: h.committed.clone(),
                        walk: h.walk.clone(),
                        f: h.f.and_then(finite),
                        expanded: h.expanded,
                        cut: h.cut,
                        tasks: h.tasks,
                        line: finite(h.line),
                        end: end.into(),
                        tasks_left,
                        events: h.log.events.len() as u32,
                        walks: h.log.walks.len() as u32,
                        complete: h.complete(),
                    }
                })
                .collect(),
        }
    }
}
