//! One horizon of the search: depth-first branch and bound over the walks of a horizon, cut by
//! the reachable-set bound ([`super::bound`]) and, in the default mode, by a tolerance with a
//! stated guarantee; split into tasks that any number of threads can run with the same result.
//!
//! **Tasks.** A horizon's walks are split at a frontier of at least [`TASKS`] partial walks
//! (the root's children, the most promising expanded until there are enough; for the first
//! horizon, every start), sorted by a lower bound on the f of every walk through each.
//!
//! **Cutting.** The tasks are searched in that order. With the best complete walk of the tasks
//! before at U, a task is searched under the cut line min(U − τ·F, U / (1 + ρ)) of a
//! [`Tolerance`] (F: the horizon's frames; U itself in exact mode), and inside the task by exact
//! branch and bound: a walk whose f, plus a lower bound on what the rest of the horizon must
//! add, reaches the line (or the task's own best walk) is abandoned. A walk abandoned could at
//! best have come τ·F (or a share ρ) under U, so the walk returned has
//! f ≤ f* + max(τ·F, ρ·f*/(1 + ρ)), where f* is the best walk of the horizon: that is the
//! guarantee [`super::Plan`] reports.
//!
//! **Dives.** The first horizon starts with no walk: before its tasks are searched, the most
//! promising [`DIVES`] are finished greedily, and the best such walk, of f D, caps the cut line
//! (min(line, D)) without the tolerance: the search settles, by τ, only for walks it found by
//! searching, and keeps the dive's walk only if no task finds a better one. A walk abandoned
//! under D is no better than the walk returned, so the guarantee stands.
//!
//! **The task cap.** Where every walk of a horizon is poor and nearly as poor as the next (a
//! walk that fell beside the path where the library cannot step back to it), the bound is far
//! below the best walk and proving the best walk best can take hundreds of thousands of
//! expansions, after the walk itself was found in the first task. So a task of the default
//! search stops after [`Search::task_cap`] expansions, with the best walk it found so far, and
//! its horizon ends there (once it has a walk at all: until then the search goes on to the next
//! task). The horizon then has a weaker guarantee, which is stated: every walk of that task and
//! of the tasks after it has f at least the first capped task's key k (the frontier is sorted),
//! so the walk returned is within max(τ·F, U − k) of the best. Exact mode has no cap.
//!
//! **Threads.** A task's result under a line is its best walk under that line, so its result
//! under a lower line is its result under a higher one if that lies below the lower line, and
//! none otherwise. An [`Executor`] may therefore run the next [`Executor::width`] tasks at once
//! under the line as it stands, and their results are committed in task order against the line
//! each would have had: the walk is bit-identical for one thread and for many (the executor
//! decides only where tasks run, and how much work is done in vain). A task that stopped at
//! its cap under an older line than its own would have stopped elsewhere: it is run again,
//! under its own line (under a lower line a task expands a subset of what it expanded under a
//! higher one, so one that did not reach its cap under an older line would not under its own).
//!
//! The formulas and conventions, in words: `docs/algorithms.md` §10.

use super::bound::{self, At, Ends, PathFrame, Reach};
use super::trace::{CutBy, EndBy, Event, Log, TraceWalk, ROOT, TASK};
use super::walk::{start_state, step, step_placed, Horizon, State};
use super::{dist, PlanGraph, SearchStats, Target};
use crate::graph::distance::FloorTransform;

/// A horizon is split into at least this many tasks where it can be.
pub const TASKS: usize = 32;

/// The first horizon's most promising tasks finished greedily before any is searched: the best
/// such walk bounds the horizon (see the module docs). The first horizon has no walk of a
/// horizon before it to start from, and without a bound its first task was searched to its own
/// best with no cut line at all: on the default library's line that was 12,393 of the horizon's
/// 13,825 expansions, for a walk a later task then beat by 40 %. 16 dives took 28 % of the
/// line's instructions off, 19 % of the corner's (70 % and 14 % on all 49 CMU subject-16
/// clips); 64 took off less. Not toward the manipulation planner's goal, whose placements are
/// tried (FABRIK) as walks reach them; toward an arrival, with stand dives besides.
pub const DIVES: usize = 16;

/// A stand dive ([`Search::stand_dives`]) gives up after this many edges past its turn.
const STAND_DIVE_EDGES: usize = 12;

/// How much worse than the best walk of a horizon the default search may settle for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerance {
    /// Per frame of the horizon (m of mean deviation).
    pub per_frame: f64,
    /// As a share of the best walk's f.
    pub relative: f64,
}

impl Tolerance {
    pub const EXACT: Tolerance = Tolerance {
        per_frame: 0.0,
        relative: 0.0,
    };

    /// The cut line for best-so-far `u` in a horizon of `frames` frames.
    #[inline]
    fn cut(&self, u: f64, frames: f64) -> f64 {
        (u - self.per_frame * frames).min(u / (1.0 + self.relative))
    }
}

/// Runs tasks (on any threads, in any order) and returns their results in task order.
pub trait Executor {
    /// How many tasks it runs at once (each further one under an older cut line: wasted work,
    /// never a different walk).
    fn width(&self) -> usize;
    fn run(&self, tasks: usize, task: &(dyn Fn(usize) -> Found + Sync)) -> Vec<Found>;
}

/// Every task on the calling thread, one at a time.
#[derive(Debug, Clone, Copy, Default)]
pub struct Serial;

impl Executor for Serial {
    fn width(&self) -> usize {
        1
    }
    fn run(&self, tasks: usize, task: &(dyn Fn(usize) -> Found + Sync)) -> Vec<Found> {
        (0..tasks).map(task).collect()
    }
}

/// A partial walk of the horizon: its edges from the horizon's root, where it stands, and a
/// lower bound on the f of every complete walk through it.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct Task {
    walk: Vec<usize>,
    state: State,
    key: f64,
    /// Its walk's number in the horizon's trace (where one is recorded).
    #[serde(default)]
    traced: u32,
}

/// What one task found: its best complete walk under the line it was searched under (f beyond
/// the horizon's root, edges from the root, end state), and what it cost.
#[derive(Debug, Clone, Default, serde::Serialize, serde::Deserialize)]
pub struct Found {
    best: Option<(f64, Vec<usize>, State)>,
    expanded: u64,
    cut: u64,
    /// The task stopped at the search's budget.
    pub(super) stopped: bool,
    /// The task stopped at the task cap, under the line `line`.
    capped: bool,
    line: f64,
    /// What the task did, where it was asked to record it ([`super::trace`]).
    #[serde(default)]
    log: Option<Log>,
}

impl State {
    /// Whether the state stands at a node of `g`, on a path of `points` points, with finite
    /// numbers (a state from another worker's bytes).
    pub(super) fn fits(&self, g: &PlanGraph, points: usize) -> bool {
        self.node < g.out.len()
            && self.seg < points.max(1)
            && [
                self.place.theta,
                self.place.x0,
                self.place.z0,
                self.last.0,
                self.last.1,
                self.arc,
                self.ahead,
                self.f,
            ]
            .iter()
            .all(|v| v.is_finite())
    }
}

impl Task {
    pub(super) fn fits(&self, g: &PlanGraph, points: usize) -> bool {
        self.walk.iter().all(|&e| e < g.edges.len())
            && self.state.fits(g, points)
            && !self.key.is_nan()
    }
}

impl Found {
    pub(super) fn fits(&self, g: &PlanGraph, points: usize) -> bool {
        self.best.as_ref().is_none_or(|(f, walk, s)| {
            !f.is_nan() && walk.iter().all(|&e| e < g.edges.len()) && s.fits(g, points)
        })
    }
}

/// One horizon in progress: its best walk so far and its tasks, searched in order a wave at a
/// time (see the module docs), by [`Search::horizon`] on an [`Executor`] or by a caller that
/// runs the tasks elsewhere ([`super::Session`]).
#[derive(Debug, Clone)]
pub(super) struct HorizonRun {
    h: Horizon,
    /// f of the horizon's root, and the frames the horizon adds beyond it.
    base: f64,
    frames: f64,
    tolerance: Tolerance,
    best: Option<(f64, Vec<usize>, State)>,
    /// The best greedy dive: a bound on the horizon's best walk, kept only if no task finds a
    /// better one (the search settles, by the tolerance, only for walks it searched).
    dive: Option<(f64, Vec<usize>, State)>,
    frontier: Vec<Task>,
    /// The first task not yet committed.
    next: usize,
    /// The key (beyond the root) of a task that stopped at the task cap and so ended the
    /// horizon: a lower bound on every walk not searched.
    capped_at: Option<f64>,
    /// No task left to search (or the budget ran out).
    over: bool,
    /// The horizon's search as recorded.
    log: Option<Log>,
}

impl HorizonRun {
    /// The best walk's f so far (beyond the root; ∞ before one).
    fn u(&self) -> f64 {
        self.best.as_ref().map_or(f64::INFINITY, |b| b.0)
    }

    /// The best dive's f (beyond the root; ∞ without one).
    fn d(&self) -> f64 {
        self.dive.as_ref().map_or(f64::INFINITY, |d| d.0)
    }

    /// The best f known, a task's or a dive's (∞ before either).
    fn known(&self) -> f64 {
        self.u().min(self.d())
    }

    /// Where the horizon was stopped at the task cap: how far the walk returned may be above
    /// the best walk of the horizon, in m of mean deviation over its frames (see the module
    /// docs).
    pub fn capped_gap(&self) -> Option<f64> {
        self.capped_slack().map(|s| s / self.frames)
    }

    /// [`HorizonRun::capped_gap`] in f (summed over the horizon's frames).
    pub fn capped_slack(&self) -> Option<f64> {
        let u = self.known();
        self.capped_at
            .map(|k| (u - k).max(u - self.tolerance.cut(u, self.frames)))
    }

    /// The cut line now.
    pub fn line(&self) -> f64 {
        self.tolerance.cut(self.u(), self.frames).min(self.d())
    }

    pub fn horizon(&self) -> Horizon {
        self.h
    }

    pub fn base(&self) -> f64 {
        self.base
    }

    pub fn task_at(&self, i: usize) -> &Task {
        &self.frontier[i]
    }

    /// The next tasks to search, up to `width` of them (all under [`HorizonRun::line`] as it
    /// stands), or `None` once the horizon is done.
    pub fn wave(&self, width: usize) -> Option<std::ops::Range<usize>> {
        let next = self.next;
        // Sorted: once one task is cut, every task after it is.
        if self.over
            || next >= self.frontier.len()
            || self.frontier[next].key - self.base >= self.line()
        {
            return None;
        }
        Some(next..(next + width.max(1)).min(self.frontier.len()))
    }

    /// Task `i` searched under the line as it stands.
    pub fn run_task(&self, s: &Search, i: usize, budget: &Budget) -> Found {
        s.task(
            &self.frontier[i],
            self.h,
            self.base,
            self.line(),
            budget,
            self.record(),
        )
    }

    /// How many walks a task of this horizon records: what the horizon's log has room for
    /// (0: none, or the log is full; its cap cuts the task's log again where it is taken).
    pub fn record(&self) -> u32 {
        self.log.as_ref().map_or(0, Log::room)
    }

    /// The tasks the horizon's walks were split into.
    pub fn tasks(&self) -> usize {
        self.frontier.len()
    }

    /// The horizon's log so far (`None` where it is not recorded).
    pub fn take_log(&mut self) -> Option<Log> {
        self.log.take()
    }

    /// Why the horizon's search ended (once it has), the budget being `spent` or not.
    pub fn ended_by(&self, spent: bool) -> EndBy {
        if self.capped_at.is_some() && self.known().is_finite() {
            EndBy::TaskCap
        } else if self.next < self.frontier.len()
            && self.frontier[self.next].key - self.base >= self.line()
        {
            EndBy::Settled {
                tasks_left: (self.frontier.len() - self.next) as u32,
            }
        } else if spent {
            EndBy::Budget
        } else {
            EndBy::Searched
        }
    }

    /// The results of the wave's tasks, in task order: each committed against the line it
    /// would have had had the tasks before it run first (see the module docs).
    pub fn commit(&mut self, found: Vec<Found>, stats: &mut SearchStats, budget: &Budget) {
        for mut f in found {
            stats.expanded += f.expanded;
            stats.cut += f.cut;
            if let (Some(log), Some(task)) = (&mut self.log, f.log.take()) {
                let t = &self.frontier[self.next];
                log.push(
                    Event::Task {
                        index: self.next as u32,
                        walk: t.traced,
                        key: t.key - self.base,
                        line: f.line,
                    },
                    [],
                );
                log.absorb(task, t.traced);
            }
            let line = self.line();
            if self.frontier[self.next].key - self.base >= line {
                self.over = true;
                return;
            }
            if f.capped && f.line != line {
                // Capped under an older line: the next wave runs it again under its own.
                return;
            }
            if let Some(b) = f.best {
                if b.0 < line {
                    self.best = Some(b);
                }
            }
            if f.capped {
                // The first task capped has the least key of all that were.
                let key = self.frontier[self.next].key - self.base;
                self.capped_at.get_or_insert(key);
                if self.known().is_finite() {
                    self.next += 1;
                    self.over = true;
                    return;
                }
                // No walk yet: the search goes on to the next task.
            }
            self.next += 1;
            if f.stopped || budget.is_spent() {
                self.over = true;
                return;
            }
        }
    }

    /// The horizon's walk as far as it has one: the best dive where it is better than every
    /// walk the tasks found (f beyond the root, edges, end state).
    fn chosen(&self) -> Option<&(f64, Vec<usize>, State)> {
        if self.d() < self.u() {
            self.dive.as_ref()
        } else {
            self.best.as_ref()
        }
    }

    /// The horizon's walk: its edges and end state.
    pub fn result(self) -> Option<(Vec<usize>, State)> {
        self.chosen().map(|(_, w, st)| (w.clone(), *st))
    }

    /// [`HorizonRun::result`] as far as it has one: its f beyond the root, and its edges.
    pub fn walk(&self) -> Option<(f64, Vec<u32>)> {
        self.chosen()
            .map(|(f, w, _)| (*f, w.iter().map(|&e| e as u32).collect()))
    }
}

/// What the search derives once per plan from the graph and the target: the path as the
/// bound reads it, where walks end, and the longest step.
#[derive(Debug, Clone)]
pub(super) struct Ready {
    frame: PathFrame,
    ends: Ends,
    /// The longest step of any walk (m), for the simple bound.
    max_step: f64,
}

impl Ready {
    pub fn new(g: &PlanGraph, t: &Target) -> Ready {
        Ready {
            frame: PathFrame::new(t.path),
            ends: Ends::new(g, t.path, t.stand, t.goal.map(|g| g.region())),
            max_step: g.max_step(),
        }
    }
}

/// What every horizon of one plan shares: the graph, the target, the reachable sets, where
/// walks end and the tolerance.
pub(super) struct Search<'a> {
    pub g: &'a PlanGraph,
    pub t: &'a Target<'a>,
    pub reach: &'a Reach,
    ready: &'a Ready,
    pub tolerance: Tolerance,
    /// Cut with the reachable-set bound (see [`super::PlanParams::reach_bound`]).
    pub reach_bound: bool,
    /// A task stops after this many expansions (see the module docs; `u64::MAX`: never).
    pub task_cap: u64,
}

/// A lower bound on the g still to come for a walk at deviation `d` with up to `frames`
/// counted frames left and `remaining` metres of path: each frame the root moves at most
/// `step` and its compared point at most `shrink − step`, so the deviation shrinks by at most
/// `shrink` a frame, and the walk cannot finish the path in fewer than remaining/step frames.
/// Cheap, and a first test before the reachable-set bound.
fn remaining_bound(d: f64, frames: usize, remaining: f64, step: f64, shrink: f64) -> f64 {
    let r = (frames as f64).min((remaining / step).floor()).max(0.0);
    let m = r.min((d / shrink).floor());
    m * d - shrink * m * (m + 1.0) / 2.0
}

/// The search's expansion budget, shared by every task of a plan (the clock is read between
/// batches of tasks, on the planning thread: [`Search::horizon`]'s `in_time`).
#[derive(Debug)]
pub(super) struct Budget {
    expanded: std::sync::atomic::AtomicU64,
    max_expansions: u64,
    over: std::sync::atomic::AtomicBool,
}

impl Budget {
    pub fn new(max_expansions: u64) -> Budget {
        Budget {
            expanded: Default::default(),
            max_expansions,
            over: Default::default(),
        }
    }

    /// Counts `n` expansions; false once the budget is spent.
    fn spend(&self, n: u64) -> bool {
        use std::sync::atomic::Ordering::Relaxed;
        let before = self.expanded.fetch_add(n, Relaxed);
        if before + n >= self.max_expansions {
            self.over.store(true, Relaxed);
        }
        !self.over.load(Relaxed)
    }

    /// Marks the budget spent (time is up).
    pub fn stop(&self) {
        self.over.store(true, std::sync::atomic::Ordering::Relaxed);
    }

    pub fn is_spent(&self) -> bool {
        self.over.load(std::sync::atomic::Ordering::Relaxed)
    }
}

impl<'a> Search<'a> {
    /// `ready`: [`Ready::new`] of `g` and `t`.
    pub fn new(
        g: &'a PlanGraph,
        t: &'a Target<'a>,
        reach: &'a Reach,
        ready: &'a Ready,
        tolerance: Tolerance,
    ) -> Search<'a> {
        Search {
            g,
            t,
            reach,
            ready,
            tolerance,
            reach_bound: true,
            task_cap: u64::MAX,
        }
    }

    /// The best walk of one horizon, to within the tolerance: edges from `from` (a state and
    /// the previous horizon's walk beyond it, a first bound) or from any start (`None`), until
    /// the horizon `h` is reached. A [`HorizonRun`] driven to its end on `exec` (its
    /// [`HorizonRun::result`] is the walk).
    pub fn horizon(
        &self,
        from: Option<(State, &[usize])>,
        h: Horizon,
        exec: &dyn Executor,
        stats: &mut SearchStats,
        budget: &Budget,
        in_time: &mut dyn FnMut() -> bool,
    ) -> HorizonRun {
        let mut run = self.begin(from, h, stats, 0);
        while let Some(wave) = run.wave(exec.width()) {
            if !in_time() {
                budget.stop();
                break;
            }
            let found = exec.run(wave.len(), &|i| run.run_task(self, wave.start + i, budget));
            run.commit(found, stats, budget);
        }
        run
    }

    /// Starts one horizon (see [`Search::horizon`]): its first bound and its tasks; recorded
    /// ([`super::trace`]) with up to `record` walks if that is above 0.
    pub fn begin(
        &self,
        from: Option<(State, &[usize])>,
        h: Horizon,
        stats: &mut SearchStats,
        record: u32,
    ) -> HorizonRun {
        let base = from.map_or(0.0, |s| s.0.f);
        let frames = (h.frames - from.map_or(0, |s| s.0.frames)) as f64;
        let mut log = (record > 0).then(|| Log::new(record));
        let seeded = from.and_then(|(st, seed)| self.seeded(st, seed, h));
        if let (Some(log), Some((st, _)), Some((w, end, after))) = (&mut log, from, &seeded) {
            let first = log.next_walk();
            let chain = self.chain(st, w, after, base, ROOT, first);
            let v = end.f - base;
            log.push(
                Event::Seed {
                    first,
                    count: chain.len() as u32,
                    f: v,
                },
                chain,
            );
        }
        let mut run = HorizonRun {
            h,
            base,
            frames,
            tolerance: self.tolerance,
            best: seeded.map(|(w, end, _)| (end.f - base, w, end)),
            dive: None,
            frontier: Vec::new(),
            next: 0,
            capped_at: None,
            over: false,
            log: None,
        };
        // The frontier: the root's children, the most promising expanded until there are
        // enough tasks.
        let mut frontier: Vec<Task> = match from {
            Some((st, _)) => self
                .children(&st, h, f64::INFINITY)
                .into_iter()
                .map(|(key, e, state)| Task {
                    walk: vec![e],
                    state,
                    key,
                    traced: 0,
                })
                .collect(),
            None => match &self.t.start {
                Some(c) => c.edges(self.g),
                None => &self.g.starts,
            }
            .iter()
            .map(|&e| {
                let state = step(self.g, self.t, &start_state(self.g, self.t, e), e, h);
                Task {
                    walk: vec![e],
                    state,
                    key: self.promise(&state, h),
                    traced: 0,
                }
            })
            .collect(),
        };
        if let Some(log) = &mut log {
            // Each start is placed by its own start; the root's children where the root stands.
            let place = |t: &Task| match from {
                Some((st, _)) => st.place,
                None => start_state(self.g, self.t, t.walk[0]).place,
            };
            self.log_children(log, ROOT, base, &mut frontier, place);
        }
        stats.expanded += 1;
        sort(&mut frontier);
        loop {
            // Complete walks on the frontier are candidates; cut ones go.
            let line = run.line();
            frontier.retain(|t| {
                let (keep, event) = if h.reached(&t.state) {
                    let v = t.state.f - base;
                    if v < run.u() {
                        run.best = Some((v, t.walk.clone(), t.state));
                        (
                            false,
                            Some(Event::Best {
                                walk: t.traced,
                                f: v,
                            }),
                        )
                    } else {
                        (false, None)
                    }
                } else {
                    (t.key - base < line, None)
                };
                if let Some(log) = &mut log {
                    let cut = Event::Cut {
                        first: t.traced,
                        count: 1,
                        line,
                        by: CutBy::Frontier,
                    };
                    match event {
                        Some(e) => log.push(e, []),
                        None if !keep => log.push(cut, []),
                        None => {}
                    }
                }
                keep
            });
            if frontier.len() >= TASKS || frontier.is_empty() {
                break;
            }
            // Expand the most promising (the frontier is sorted).
            let t = frontier.remove(0);
            stats.expanded += 1;
            let line = base + run.line();
            let mut children: Vec<Task> = self
                .children(&t.state, h, line)
                .into_iter()
                .map(|(key, e, state)| {
                    let mut walk = t.walk.clone();
                    walk.push(e);
                    Task {
                        walk,
                        state,
                        key,
                        traced: 0,
                    }
                })
                .collect();
            if let Some(log) = &mut log {
                self.log_children(log, t.traced, base, &mut children, |_| t.state.place);
            }
            frontier.extend(children);
            sort(&mut frontier);
        }
        // The first horizon's dives: its most promising tasks finished greedily (see `DIVES`).
        let dives = if from.is_none() && self.t.goal.is_none_or(|g| g.pure()) {
            DIVES
        } else {
            0
        };
        for t in frontier.iter().take(dives) {
            if let Some((w, end, after)) = self.seeded(t.state, &[], h) {
                stats.expanded += w.len() as u64;
                let v = end.f - base;
                let kept = v < run.d();
                if let Some(log) = &mut log {
                    self.log_dive(log, t, &w, &after, base, v, kept, w.len() as u64);
                }
                if kept {
                    let mut walk = t.walk.clone();
                    walk.extend(w);
                    run.dive = Some((v, walk, end));
                }
            }
        }
        // Toward a stand (an arrival): each task's greedy walk, with at each of its edge ends a
        // turn to the quickest stand from there; a walk that stands at the goal bounds the
        // horizon at once (such walks end early, so their f is low, but the task cap stops a
        // depth-first search long before it tries them).
        if self.t.goal.is_some_and(|g| g.pure() && g.region().standing) {
            for t in &frontier {
                let (w, end, tried) = self.stand_dives(t.state, h);
                stats.expanded += tried;
                let found = w.zip(end);
                let v = found
                    .as_ref()
                    .map_or(f64::INFINITY, |(_, end)| end.f - base);
                let kept = v < run.d();
                if let Some(log) = &mut log {
                    // (The goal is pure: playing the walk again to record it changes nothing.)
                    let w = found.as_ref().map_or(&[][..], |(w, _)| &w[..]);
                    let mut st = t.state;
                    let after: Vec<State> = w
                        .iter()
                        .map(|&e| {
                            st = step(self.g, self.t, &st, e, h);
                            st
                        })
                        .collect();
                    self.log_dive(log, t, w, &after, base, v, kept, tried);
                }
                if let (Some((w, end)), true) = (found, kept) {
                    let mut walk = t.walk.clone();
                    walk.extend(w);
                    run.dive = Some((v, walk, end));
                }
            }
        }
        run.frontier = frontier;
        run.log = log;
        run
    }

    /// The walks of `edges` played from `st0` (`after`: the state after each edge, as the
    /// search played them; the first extending walk `parent`), numbered from `first`, for a
    /// trace. (Nothing is played again: a goal's answers may have side effects.)
    fn chain(
        &self,
        st0: State,
        edges: &[usize],
        after: &[State],
        base: f64,
        parent: u32,
        first: u32,
    ) -> Vec<TraceWalk> {
        let mut place = st0.place;
        let mut parent = parent;
        edges
            .iter()
            .zip(after)
            .enumerate()
            .map(|(i, (&e, st))| {
                let w = TraceWalk {
                    parent,
                    edge: e as u32,
                    f: st.f - base,
                    place,
                    tried: self.tried(e, &place),
                };
                place = st.place;
                parent = first + i as u32;
                w
            })
            .collect()
    }

    /// What the goal decided at the end of edge `e` played from `place`, if it tried there
    /// (see [`super::Goal::verdict`]).
    fn tried(&self, e: usize, place: &FloorTransform) -> Option<bool> {
        self.t.goal.and_then(|g| g.verdict(self.g, e, place))
    }

    /// Records the expansion of walk `parent` into `children` (f beyond `base`; each placed by
    /// `place`), numbering them.
    fn log_children(
        &self,
        log: &mut Log,
        parent: u32,
        base: f64,
        children: &mut [Task],
        place: impl Fn(&Task) -> FloorTransform,
    ) {
        let first = log.next_walk();
        for (i, c) in children.iter_mut().enumerate() {
            c.traced = first + i as u32;
        }
        let walks = children.iter().map(|c| {
            let edge = *c.walk.last().expect("a task has an edge");
            let place = place(c);
            TraceWalk {
                parent,
                edge: edge as u32,
                f: c.state.f - base,
                place,
                tried: self.tried(edge, &place),
            }
        });
        log.push(
            Event::Expand {
                walk: parent,
                first,
                count: children.len() as u32,
            },
            walks,
        );
    }

    /// Records a dive from task `t` of edges `w` (f `v` beyond `base`; `kept` as the
    /// horizon's bound), which took `tried` expansions.
    #[allow(clippy::too_many_arguments)]
    fn log_dive(
        &self,
        log: &mut Log,
        t: &Task,
        w: &[usize],
        after: &[State],
        base: f64,
        v: f64,
        kept: bool,
        tried: u64,
    ) {
        let first = log.next_walk();
        let chain = self.chain(t.state, w, after, base, t.traced, first);
        log.push(
            Event::Dive {
                from: t.traced,
                first,
                count: chain.len() as u32,
                f: v,
                kept,
                tried: tried as u32,
            },
            chain,
        );
    }

    /// From `st0`: the greedy walk (as [`Search::seeded`] finishes one), turning at each of its
    /// edge ends to the quickest stand (by [`Ends`]' fewest frames to a standing end) that the
    /// goal accepts; the least f of those that stand at the goal within `h`, and the edges
    /// played.
    fn stand_dives(&self, st0: State, h: Horizon) -> (Option<Vec<usize>>, Option<State>, u64) {
        let (g, t) = (self.g, self.t);
        let soonest = &self.ready.ends.soonest_stand;
        let mut tried = 0u64;
        let mut best: Option<(Vec<usize>, State)> = None;
        let mut st = st0;
        let mut greedy: Vec<usize> = Vec::new();
        let max_step = self.ready.max_step;
        // Whether a walk at `s` could still get to the goal's region within the horizon.
        // (Both the floor distance to the region and the path left: a closed path ends where
        // it starts.)
        let in_reach = |s: &State| {
            let can = max_step * h.frames.saturating_sub(s.frames) as f64;
            self.ready.ends.to_goal(s.last) <= can && t.path.length() - s.ahead <= can
        };
        while !h.reached(&st) && in_reach(&st) {
            // The quickest stand from here.
            let (mut s, mut w) = (st, greedy.clone());
            while !h.reached(&s) && w.len() < greedy.len() + STAND_DIVE_EDGES {
                let Some(e) = g.out[s.node]
                    .iter()
                    .copied()
                    .filter(|&e| t.allows(g, &s, e))
                    .min_by_key(|&e| {
                        let edge = &g.edges[e];
                        let rest = if edge.end_step < t.stand {
                            0
                        } else {
                            soonest[edge.to]
                        };
                        (rest.saturating_add(edge.track.len() as u32), e)
                    })
                else {
                    break;
                };
                s = step(g, t, &s, e, h);
                w.push(e);
                tried += 1;
            }
            if s.done && best.as_ref().is_none_or(|b| s.f < b.1.f) {
                best = Some((w, s));
            }
            // One greedy edge on.
            let Some((_, n, e)) = g.out[st.node]
                .iter()
                .filter(|&&e| t.allows(g, &st, e))
                .map(|&e| {
                    let n = step(g, t, &st, e, h);
                    (self.promise(&n, h), n, e)
                })
                .min_by(|a, b| a.0.total_cmp(&b.0).then(a.2.cmp(&b.2)))
            else {
                break;
            };
            tried += 1;
            st = n;
            greedy.push(e);
        }
        match best {
            Some((w, s)) => (Some(w), Some(s), tried),
            None => (None, None, tried),
        }
    }

    /// The previous horizon's walk beyond what it committed (`seed`), played on from `st` and
    /// finished greedily: a first bound (the search still looks at every walk); its edges, end
    /// state and the state after each edge.
    fn seeded(
        &self,
        st0: State,
        seed: &[usize],
        h: Horizon,
    ) -> Option<(Vec<usize>, State, Vec<State>)> {
        let (g, t) = (self.g, self.t);
        let mut st = st0;
        let mut w = Vec::new();
        let mut after = Vec::new();
        // Not the seed's last edge: its tail ran past what the previous horizon scored.
        for &e in &seed[..seed.len().saturating_sub(1)] {
            if h.reached(&st) {
                break;
            }
            if g.edges[e].from != st.node || !t.allows(g, &st, e) {
                return None;
            }
            st = step(g, t, &st, e, h);
            w.push(e);
            after.push(st);
        }
        // Finishing: the child whose f plus the bound on the rest is least (by f alone, a
        // one-frame edge always looks cheapest).
        while !h.reached(&st) {
            let (_, n, e) = g.out[st.node]
                .iter()
                .filter(|&&e| t.allows(g, &st, e))
                .map(|&e| {
                    let n = step(g, t, &st, e, h);
                    (self.promise(&n, h), n, e)
                })
                .min_by(|a, b| a.0.total_cmp(&b.0).then(a.2.cmp(&b.2)))?;
            st = n;
            w.push(e);
            after.push(st);
        }
        (!w.is_empty()).then_some((w, st, after))
    }

    /// The children of a walk at `st` that may go on (with each's f as its key), sorted; each
    /// scored until its f reaches `cap`.
    fn children(&self, st: &State, h: Horizon, cap: f64) -> Vec<(f64, usize, State)> {
        let (g, t) = (self.g, self.t);
        let place = st.place.applier();
        let mut out: Vec<(f64, usize, State)> = g.out[st.node]
            .iter()
            .filter(|&&e| t.allows(g, st, e))
            .map(|&e| {
                let n = step_placed(g, t, st, &place, e, h, cap);
                (n.f, e, n)
            })
            .collect();
        out.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        out
    }

    /// Exact branch and bound under one task: its best walk with f (beyond `base`) under
    /// `line`, if any (the first found of the least f, in a fixed order); what it did recorded
    /// ([`super::trace`]) with up to `record` walks if that is above 0.
    pub fn task(
        &self,
        task: &Task,
        h: Horizon,
        base: f64,
        line: f64,
        budget: &Budget,
        record: u32,
    ) -> Found {
        let t = self.t;
        // The children of every walk on the stack, in one pool: each level is a range of it,
        // sorted by f, with a cursor, and (recorded) the trace's number of its first walk.
        struct Level {
            start: usize,
            next: usize,
            first: u32,
        }
        impl Level {
            /// The trace's number of the walk at `i` in the pool.
            fn walk(&self, i: usize) -> u32 {
                match self.first {
                    TASK => TASK,
                    first => first + (i - self.start) as u32,
                }
            }
        }
        let mut log = (record > 0).then(|| Log::new(record));
        let mut found = Found {
            line,
            ..Found::default()
        };
        let mut u = line;
        let path = t.path;
        let max_step = self.ready.max_step;
        let shrink = max_step + max_step.max(t.pace);
        let mut pool: Vec<(f64, usize, State)> = Vec::with_capacity(256);
        let mut stack: Vec<Level> = Vec::new();
        let mut walk = task.walk.clone();
        let mut expanded = 0u64;
        // The task's own root is the first child examined, at depth 0.
        let root_e = *walk.last().expect("tasks have an edge");
        walk.pop();
        pool.push((task.state.f, root_e, task.state));
        stack.push(Level {
            start: 0,
            next: 0,
            first: TASK,
        });
        while let Some(top) = stack.last_mut() {
            if top.next >= pool.len() {
                pool.truncate(top.start);
                stack.pop();
                walk.pop();
                continue;
            }
            let (key, e, child) = pool[top.next];
            let id = top.walk(top.next);
            top.next += 1;
            let line = u;
            if key - base >= line {
                // Children are sorted by f: the rest of the level is no better.
                let count = pool.len() - top.next + 1;
                found.cut += count as u64;
                top.next = pool.len();
                if let Some(log) = &mut log {
                    let by = CutBy::Line;
                    let count = count as u32;
                    log.push(
                        Event::Cut {
                            first: id,
                            count,
                            line,
                            by,
                        },
                        [],
                    );
                }
                continue;
            }
            if h.reached(&child) {
                let mut w = walk.clone();
                w.push(e);
                u = child.f - base;
                found.best = Some((u, w, child));
                if let Some(log) = &mut log {
                    log.push(Event::Best { walk: id, f: u }, []);
                }
                continue;
            }
            if line.is_finite() {
                // (Toward a goal, frames count until the walk is in the goal's region, no
                // sooner than it could get there.)
                let d = dist(child.last, path.at_from(child.ahead, child.seg).0);
                let left = h.frames - child.frames;
                let remaining = match t.goal {
                    Some(_) => self.ready.ends.to_goal(child.last),
                    None => path.length() - child.arc,
                };
                let lb = remaining_bound(d, left, remaining, max_step, shrink);
                let enough = line - (child.f - base);
                let bound = if lb >= enough {
                    lb
                } else {
                    self.bound(&child, h, enough)
                };
                if bound >= enough {
                    found.cut += 1;
                    if let Some(log) = &mut log {
                        let by = CutBy::Bound { bound };
                        let cut = Event::Cut {
                            first: id,
                            count: 1,
                            line,
                            by,
                        };
                        log.push(cut, []);
                    }
                    continue;
                }
            }
            if expanded >= self.task_cap {
                found.capped = true;
                if let Some(log) = &mut log {
                    log.push(Event::Stop { capped: true }, []);
                }
                break;
            }
            expanded += 1;
            if expanded.is_multiple_of(64) && !budget.spend(64) {
                found.stopped = true;
                if let Some(log) = &mut log {
                    let none = Event::Expand {
                        walk: id,
                        first: log.next_walk(),
                        count: 0,
                    };
                    log.push(none, []);
                    log.push(Event::Stop { capped: false }, []);
                }
                break;
            }
            let start = pool.len();
            pool.extend(self.children(&child, h, base + line));
            let first = match &mut log {
                Some(log) => {
                    let first = log.next_walk();
                    let place = child.place;
                    let walks = pool[start..].iter().map(|&(f, e, _)| TraceWalk {
                        parent: id,
                        edge: e as u32,
                        f: f - base,
                        place,
                        tried: self.tried(e, &place),
                    });
                    let count = (pool.len() - start) as u32;
                    let expand = Event::Expand {
                        walk: id,
                        first,
                        count,
                    };
                    log.push(expand, walks);
                    first
                }
                None => 0,
            };
            if pool.len() == start {
                continue;
            }
            walk.push(e);
            stack.push(Level {
                start,
                next: start,
                first,
            });
        }
        budget.spend(expanded % 64);
        found.expanded = expanded;
        found.log = log;
        found
    }

    /// A lower bound on the f of every complete walk of horizon `h` through `st`: its f, plus
    /// the reachable-set bound on the rest unless it is complete.
    fn promise(&self, st: &State, h: Horizon) -> f64 {
        if h.reached(st) {
            st.f
        } else {
            st.f + self.bound(st, h, f64::INFINITY)
        }
    }

    /// The reachable-set bound on what the rest of horizon `h` adds to a walk at `st`, or a
    /// number at least `enough` once it reaches that.
    fn bound(&self, st: &State, h: Horizon, enough: f64) -> f64 {
        if !self.reach_bound {
            return 0.0;
        }
        bound::bound(
            self.reach,
            self.t.path,
            &self.ready.frame,
            At {
                node: st.node,
                place: &st.place,
                last: st.last,
                arc: st.arc,
                ahead: st.ahead,
                seg: st.seg,
                frames: h.frames - st.frames,
            },
            self.t.pace,
            &self.ready.ends,
            enough,
        )
    }
}

/// Frontier order: by lower bound, then by the edges (so that ties fall the same way always).
fn sort(tasks: &mut [Task]) {
    tasks.sort_by(|a, b| a.key.total_cmp(&b.key).then_with(|| a.walk.cmp(&b.walk)));
}
