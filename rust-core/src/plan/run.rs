//! A plan as a computation that can stop between waves of tasks: the incremental horizon
//! scheme (search a horizon, commit the first `commit_s` of its walk, search again) with each
//! horizon's tasks handed out a wave at a time. [`super::plan_with`] drives it on an
//! [`Executor`]; [`Session`] lets a caller run each wave's tasks elsewhere (the page's worker
//! pool) and come back with the results. Both give the same walk: what a wave's tasks find is
//! committed in task order, whoever ran them.

use super::arrival::{APPROACH_MORE_S, APPROACH_TRIES, ARRIVE_MAX_CM, ARRIVE_MEAN_CM};
use super::search::{Budget, Found, HorizonRun, Ready, Search, Task};
use super::trace::{HorizonTrace, SearchTrace};
use super::walk::{start_of, start_state, step, Horizon, State};
use super::{
    evaluate, Arrival, FloorPath, Goal, Guarantee, Plan, PlanError, PlanGraph, PlanParams, Reach,
    SearchStats, Target, GOAL_OVERSHOOT_M,
};
use crate::graph::distance::FloorTransform;
use crate::graph::Observer;
use crate::wire::{decode, encode};
use serde::{Deserialize, Serialize};

/// The plan's state between waves. It holds no reference: each call is given the plan's
/// [`Search`] (the graph, target and tables it was started with).
#[derive(Debug)]
pub(super) struct Run {
    horizon: usize,
    commit: usize,
    /// A walk that has not finished after this many frames gives up.
    max_frames: usize,
    max_expansions: u64,
    max_ms: f64,
    fps: f64,
    toward_goal: bool,
    /// Toward an arrival: once the path's end is within this many metres of the walk's arc,
    /// each horizon looks this many frames further ([`super::arrival::APPROACH_S`]).
    approach: Option<(f64, usize)>,
    /// Where the approach began (the walk committed then), to search it again from there
    /// with a longer look ahead; and how many times it has been.
    approach_from: Option<Box<ApproachStart>>,
    approach_tries: usize,
    t0: f64,
    stats: SearchStats,
    notes: Vec<String>,
    capped: bool,
    edges: Vec<usize>,
    /// Where the committed walk stands (`None` before the first horizon), and the last
    /// horizon's walk beyond what was committed.
    state: Option<State>,
    seed: Vec<usize>,
    start: FloorTransform,
    reached_goal: bool,
    current: Option<HorizonRun>,
    done: bool,
    budget: Budget,
    /// The search as recorded (where the options ask for it), which search of the plan this
    /// is (see [`HorizonTrace::search`]), and the counts when the horizon in progress began.
    trace: Option<SearchTrace>,
    search: u32,
    counted: (u64, u64),
}

impl Run {
    /// A plan with (checked) options `p` along `path`, started at `t0` (ms, the observer's
    /// clock).
    pub fn new(p: &PlanParams, path: &FloorPath, toward_goal: bool, t0: f64) -> Run {
        let horizon = p.horizon_frames();
        // A walk that has not finished after this many frames makes no progress worth waiting
        // for (the path at a tenth of a slow walk's speed).
        // A walk toward a goal gives up sooner: once it could have walked the path and the
        // overshoot at the pace floor (or 0.25 m/s), and 2 s more.
        let max_frames = if toward_goal {
            ((path.length() + GOAL_OVERSHOOT_M) / p.min_speed.max(0.25) * p.fps + 2.0 * p.fps)
                .ceil() as usize
        } else {
            (path.length() / 0.1 * p.fps).ceil() as usize + horizon
        };
        Run {
            horizon,
            commit: ((p.commit_s * p.fps).round() as usize).max(1),
            max_frames,
            max_expansions: p.max_expansions,
            max_ms: p.max_ms,
            fps: p.fps,
            toward_goal,
            approach: None,
            approach_from: None,
            approach_tries: 0,
            t0,
            stats: SearchStats {
                guarantee: Guarantee {
                    tolerance_cm: p.tolerance_cm,
                    tolerance_share: p.tolerance_share,
                    task_cap: match p.task_cap() {
                        u64::MAX => 0,
                        cap => cap,
                    },
                    ..Guarantee::default()
                },
                ..SearchStats::default()
            },
            notes: Vec::new(),
            capped: false,
            edges: Vec::new(),
            state: None,
            seed: Vec::new(),
            start: FloorTransform::IDENTITY,
            reached_goal: false,
            current: None,
            done: false,
            budget: Budget::new(p.max_expansions),
            trace: (p.trace_walks > 0).then(|| SearchTrace {
                cap: p.trace_walks,
                horizons: Vec::new(),
            }),
            search: 0,
            counted: (0, 0),
        }
    }

    /// Plans the approach to an arrival: see [`super::arrival::APPROACH_S`].
    pub fn approaching(&mut self, p: &PlanParams) {
        let (within, extra) = super::arrival::approach(p);
        self.approach = Some((within, extra));
    }

    /// Searches the approach again from where it began, looking `more` frames further, if it
    /// was searched fewer than `tries` times: false if not (or there was no approach).
    pub fn approach_again(&mut self, more: usize, tries: usize) -> bool {
        let (Some(from), Some((within, extra))) = (&self.approach_from, self.approach) else {
            return false;
        };
        if self.approach_tries + 1 >= tries {
            return false;
        }
        self.approach_tries += 1;
        self.approach = Some((within, extra + more));
        self.edges.truncate(from.edges);
        self.state = from.state;
        self.seed = from.seed.clone();
        self.notes.truncate(from.notes);
        self.reached_goal = false;
        self.current = None;
        self.done = false;
        self.search += 1;
        true
    }

    /// Goes on from an earlier search of the same plan that ended with `before`: its counts
    /// add to this one's, its expansions to this one's budget.
    pub fn carry(&mut self, before: SearchStats) {
        self.stats.expanded += before.expanded;
        self.stats.cut += before.cut;
        self.stats.committed_steps += before.committed_steps;
        let g = &mut self.stats.guarantee;
        g.capped += before.guarantee.capped;
        g.capped_cm = g.capped_cm.max(before.guarantee.capped_cm);
        self.budget = Budget::new(self.max_expansions.saturating_sub(before.expanded));
    }

    /// Whether the plan stopped at a cap on its expansions or time.
    pub fn capped(&self) -> bool {
        self.capped
    }

    /// Whether the walk has reached its goal (once [`Run::next`] has returned `None`).
    pub fn reached_goal(&self) -> bool {
        self.reached_goal
    }

    /// A plain walk's search (no goal) after this one gave up arriving, going on from where
    /// its approach began: the walk committed before the approach is kept and only the
    /// approach is searched again, toward the path's end. (A horizon before the approach began
    /// more than a horizon at [`super::arrival::APPROACH_SPEED`] from the end, so only walks
    /// faster than that throughout reached the end in it, where the arrival scores them
    /// otherwise.) This one's counts and clock carry on; its notes from the approach on (about
    /// a walk given up) are replaced by `note`.
    pub fn again_plain(&mut self, p: &PlanParams, path: &FloorPath, note: &str) -> Run {
        let mut run = Run::new(p, path, false, self.t0);
        run.carry(self.stats);
        run.trace = self.trace.take();
        run.search = self.search + 1;
        // (An approach from the very start keeps nothing: no edges, no state.)
        if let Some(from) = self.approach_from.as_deref() {
            run.edges = self.edges[..from.edges].to_vec();
            run.state = from.state;
            run.seed = from.seed.clone();
            run.start = self.start;
            run.notes = self.notes[..from.notes].to_vec();
        }
        run.notes.push(note.into());
        run
    }

    /// The next wave: up to `width` tasks of the horizon in progress (by index, see
    /// [`Run::task`]) to search under [`Run::line`], starting the next horizon (or finishing
    /// the plan) as needed; `None` once the plan is complete.
    pub fn next(
        &mut self,
        s: &Search,
        width: usize,
        obs: &mut dyn Observer,
    ) -> Option<std::ops::Range<usize>> {
        loop {
            if self.done {
                return None;
            }
            match &self.current {
                None => self.begin(s, obs),
                Some(run) => match run.wave(width) {
                    Some(wave) => {
                        if obs.now_ms() - self.t0 <= self.max_ms {
                            return Some(wave);
                        }
                        self.budget.stop();
                        self.end_horizon(s, obs);
                    }
                    None => self.end_horizon(s, obs),
                },
            }
        }
    }

    /// Walks each task of the horizon in progress records (0: none).
    pub fn record(&self) -> u32 {
        self.current.as_ref().map_or(0, |r| r.record())
    }

    /// Task `i` of the horizon in progress.
    pub fn task(&self, i: usize) -> &Task {
        self.current.as_ref().expect("a wave is out").task_at(i)
    }

    /// The horizon in progress: where it stops, its root's f and its cut line now.
    pub fn horizon(&self) -> (Horizon, f64, f64) {
        let run = self.current.as_ref().expect("a wave is out");
        (run.horizon(), run.base(), run.line())
    }

    /// Task `i` searched here.
    pub fn run_task(&self, s: &Search, i: usize) -> Found {
        self.current
            .as_ref()
            .expect("a wave is out")
            .run_task(s, i, &self.budget)
    }

    /// What the last wave's tasks found, in task order.
    pub fn feed(&mut self, found: Vec<Found>) {
        // (A task run elsewhere spent a budget of its own.)
        if found.iter().any(|f| f.stopped) {
            self.budget.stop();
        }
        let run = self.current.as_mut().expect("a wave is out");
        run.commit(found, &mut self.stats, &self.budget);
    }

    /// Starts the next horizon, unless the walk has gone on too long or a cap is reached.
    fn begin(&mut self, s: &Search, obs: &mut dyn Observer) {
        let path = s.t.path;
        let counted = self.state.map_or(0, |st| st.frames);
        let arc = self.state.map_or(0.0, |st| st.arc);
        if counted > self.max_frames {
            let secs = counted as f64 / self.fps;
            self.notes.push(if self.toward_goal {
                format!(
                    "the walk found no goal after {secs:.0} s ({arc:.1} m walked of a {:.1} m path)",
                    path.length()
                )
            } else {
                format!(
                    "the walk makes no progress: {arc:.1} m of {:.1} m after {secs:.0} s",
                    path.length(),
                )
            });
            self.done = true;
            return;
        }
        let elapsed = obs.now_ms() - self.t0;
        if self.stats.expanded >= self.max_expansions || elapsed > self.max_ms {
            self.notes.push(format!(
                "search capped ({} expansions, {elapsed:.0} ms): the walk stops short of the path's end",
                self.stats.expanded,
            ));
            self.capped = true;
            self.done = true;
            return;
        }
        let extra = match self.approach {
            Some((within, extra)) if path.length() - arc <= within => {
                if self.approach_from.is_none() {
                    self.approach_from = Some(Box::new(ApproachStart {
                        edges: self.edges.len(),
                        state: self.state,
                        seed: self.seed.clone(),
                        notes: self.notes.len(),
                    }));
                }
                extra
            }
            _ => 0,
        };
        let h = Horizon::frames(counted + self.horizon + extra);
        let from = self.state.map(|st| (st, self.seed.as_slice()));
        let record = self.trace.as_ref().map_or(0, |t| t.cap);
        self.counted = (self.stats.expanded, self.stats.cut);
        self.current = Some(s.begin(from, h, &mut self.stats, record));
    }

    /// Commits the first part of the finished horizon's walk and decides whether to go on;
    /// records the horizon where the plan is traced.
    fn end_horizon(&mut self, s: &Search, obs: &mut dyn Observer) {
        let mut run = self.current.take().expect("a horizon in progress");
        let before = self.edges.len();
        let traced = self.trace.is_some().then(|| {
            let (frames, tasks, end) = (
                run.horizon().frames,
                run.tasks() as u32,
                run.ended_by(self.budget.is_spent()),
            );
            let walk = run.walk();
            HorizonTrace {
                search: self.search,
                frames,
                base: self.state.map_or(0.0, |st| st.f),
                root_frames: self.state.map_or(0, |st| st.frames),
                edges_before: before,
                committed: Vec::new(),
                f: walk.as_ref().map(|w| w.0),
                walk: walk.map_or_else(Vec::new, |w| w.1),
                expanded: self.stats.expanded - self.counted.0,
                cut: self.stats.cut - self.counted.1,
                tasks,
                line: run.line(),
                end,
                log: run.take_log().unwrap_or_default(),
            }
        });
        self.commit_horizon(run, s, obs);
        if let (Some(trace), Some(mut h)) = (&mut self.trace, traced) {
            h.committed = self.edges[before..].iter().map(|&e| e as u32).collect();
            trace.horizons.push(h);
        }
    }

    /// [`Run::end_horizon`] without the trace.
    fn commit_horizon(&mut self, run: HorizonRun, s: &Search, obs: &mut dyn Observer) {
        let (g, t) = (s.g, s.t);
        let path = t.path;
        if let Some(gap) = run.capped_gap().filter(|g| g.is_finite()) {
            self.stats.guarantee.add_capped(gap);
        }
        let found = run.result();
        let Some((walk, end)) = found else {
            self.notes
                .push("the search found no walk within its budget".into());
            self.done = true;
            return;
        };
        if self.budget.is_spent() && !self.capped {
            self.capped = true;
            self.notes.push(format!(
                "search capped ({} expansions, {:.0} ms): the walk is the best found so far",
                self.stats.expanded,
                obs.now_ms() - self.t0
            ));
        }
        // Replay the walk, committing its edges until the commit horizon is reached, but not
        // an edge whose tail runs past the frames this search scored (unless it is the first):
        // where such an edge leads was never looked at.
        let mut st = match self.state {
            Some(st) => st,
            None => {
                self.start = start_of(g, t, walk[0]);
                start_state(g, t, walk[0])
            }
        };
        let c = Horizon::frames(st.frames + self.commit);
        let mut took = 0;
        for &e in &walk {
            let next = step(g, t, &st, e, Horizon::frames(usize::MAX));
            if took > 0 && !end.done && next.frames > end.frames {
                break;
            }
            st = next;
            self.edges.push(e);
            took += 1;
            if c.reached(&st) {
                break;
            }
        }
        self.stats.committed_steps += 1;
        obs.progress("plan", (st.arc / path.length()).min(1.0));
        if st.done {
            self.reached_goal = self.toward_goal;
            self.done = true;
            return;
        }
        if self.toward_goal && st.arc > path.length() + GOAL_OVERSHOOT_M {
            self.notes.push(format!(
                "the walk passed the path's end by {GOAL_OVERSHOOT_M} m without reaching its goal"
            ));
            self.done = true;
            return;
        }
        if self.capped {
            // Out of budget: keep the rest of the best walk found, then stop.
            self.edges.extend(walk.iter().skip(took));
            self.notes
                .push("the walk stops short of the path's end".into());
            self.done = true;
            return;
        }
        self.seed = walk[took..].to_vec();
        self.state = Some(st);
    }

    /// Whether the walk's fit is within `mean_cm` and `max_cm` of deviation.
    pub fn fits(&self, s: &Search, mean_cm: f64, max_cm: f64) -> bool {
        let mut plan = self.plan(SearchStats::default());
        evaluate(s.g, s.t, &mut plan);
        plan.mean_deviation_cm <= mean_cm && plan.max_deviation_cm <= max_cm
    }

    /// The walk so far as a plan (not yet evaluated), with `stats`.
    fn plan(&self, stats: SearchStats) -> Plan {
        Plan {
            edges: self.edges.clone(),
            start: self.start,
            f: 0.0,
            mean_deviation_cm: 0.0,
            max_deviation_cm: 0.0,
            end_mean_deviation_cm: 0.0,
            end_max_deviation_cm: 0.0,
            arc_length: 0.0,
            frames: 0,
            stats,
            notes: self.notes.clone(),
            reached_goal: self.reached_goal,
            arrived: None,
            trace: None,
        }
    }

    /// The plan (once [`Run::next`] has returned `None`), its searches having run on
    /// `threads` threads.
    pub fn finish(self, s: &Search, threads: usize, obs: &mut dyn Observer) -> Plan {
        let mut stats = self.stats;
        stats.ms = obs.now_ms() - self.t0;
        stats.threads = threads;
        let mut plan = self.plan(stats);
        evaluate(s.g, s.t, &mut plan);
        plan.trace = self.trace.map(Box::new);
        plan
    }
}

/// Where a [`Run`]'s approach to an arrival began.
#[derive(Debug)]
struct ApproachStart {
    edges: usize,
    state: Option<State>,
    seed: Vec<usize>,
    notes: usize,
}

/// A plain walk (no goal but its [`Arrival`]) planned a wave of tasks at a time, the tasks run
/// by the caller: ask [`Session::next`] for a [`Wave`], have each of its tasks run by a
/// [`Worker`] (any number of them, anywhere: the page's worker pool), [`Session::feed`] the
/// results back in task order, until `next` says the plan is complete; then
/// [`Session::finish`]. The walk is the one [`super::plan_with`] finds, whatever the wave
/// width (the same path, options and graph; only a plan stopped by its caps may differ).
///
/// Where the walk is to arrive, the session searches toward the arrival first; if no walk
/// arrives, it searches again for a walk to the path's end ([`super::NO_STAND`]).
#[derive(Debug)]
pub struct Session {
    worker: Worker,
    run: Run,
    width: usize,
    /// The search in progress is toward the worker's arrival.
    arriving: bool,
}

/// One wave of a [`Session`]: the tasks to search and what they are searched against.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Wave {
    pub(super) tasks: Vec<Task>,
    pub(super) h: Horizon,
    pub(super) base: f64,
    pub(super) line: f64,
    /// Expansions the plan may still make.
    pub(super) budget: u64,
    /// The tasks search toward the path's arrival (else to its end).
    pub(super) arrive: bool,
    /// Walks each task records (0: none; see [`super::trace`]).
    #[serde(default)]
    pub(super) record: u32,
}

impl Wave {
    pub fn len(&self) -> usize {
        self.tasks.len()
    }

    pub fn is_empty(&self) -> bool {
        self.tasks.is_empty()
    }
}

/// Runs a [`Session`]'s tasks: the plan's path and options, and what the search derives from
/// them on the graph. Made wherever tasks run, from the same path and options.
#[derive(Debug, Clone)]
pub struct Worker {
    path: FloorPath,
    params: PlanParams,
    /// Where the walk arrives, if it is to, and what the search derives toward it.
    arrival: Option<(Arrival, Ready)>,
    /// What the search derives toward the path's end.
    ready: Ready,
}

impl Worker {
    /// A wave from another worker's bytes, checked against `g` and this worker's path: its
    /// tasks' walks are `g`'s edges and their states stand at `g`'s nodes on the path.
    pub fn wave_from_bytes(&self, g: &PlanGraph, bytes: &[u8]) -> Result<Wave, PlanError> {
        let wave = Wave::from_bytes(bytes)?;
        for (i, t) in wave.tasks.iter().enumerate() {
            if !t.fits(g, self.path.points.len()) {
                return Err(PlanError::Wire {
                    what: "wave",
                    why: format!("task {i} is not a walk on this graph along this path"),
                });
            }
        }
        Ok(wave)
    }

    /// A task's result from another worker's bytes, checked as [`Worker::wave_from_bytes`]
    /// checks a wave.
    pub fn found_from_bytes(&self, g: &PlanGraph, bytes: &[u8]) -> Result<Found, PlanError> {
        let found = Found::from_bytes(bytes)?;
        if !found.fits(g, self.path.points.len()) {
            return Err(PlanError::Wire {
                what: "task result",
                why: "its walk is not one on this graph along this path".into(),
            });
        }
        Ok(found)
    }

    /// Checks the options and path for a plain walk on `g` (as [`super::plan_with`] does).
    pub fn new(g: &PlanGraph, path: FloorPath, params: PlanParams) -> Result<Worker, PlanError> {
        super::check(g, &params)?;
        let ready = Ready::new(g, &Target::of(&path, &params, None));
        let arrival = Arrival::of(g, &path, &params)
            .map(|a| (a, Ready::new(g, &Target::of(&path, &params, Some(&a)))));
        Ok(Worker {
            path,
            params,
            arrival,
            ready,
        })
    }

    /// Task `i` of `wave` searched here.
    pub fn run(&self, g: &PlanGraph, reach: &Reach, wave: &Wave, i: usize) -> Found {
        self.with_search(g, reach, wave.arrive, |s| {
            s.task(
                &wave.tasks[i],
                wave.h,
                wave.base,
                wave.line,
                &Budget::new(wave.budget),
                wave.record,
            )
        })
    }

    /// `f` of the search toward the arrival (if `arrive` and there is one) or the path's end.
    fn with_search<R>(
        &self,
        g: &PlanGraph,
        reach: &Reach,
        arrive: bool,
        f: impl FnOnce(&Search) -> R,
    ) -> R {
        let (goal, ready): (Option<&dyn Goal>, &Ready) = match &self.arrival {
            Some((a, ready)) if arrive => (Some(a), ready),
            _ => (None, &self.ready),
        };
        let t = Target::of(&self.path, &self.params, goal);
        let mut s = Search::new(g, &t, reach, ready, self.params.tolerance());
        s.reach_bound = self.params.reach_bound;
        s.task_cap = self.params.task_cap();
        f(&s)
    }
}

impl Session {
    /// A plan along `path` with options `p` (its `threads`: how many tasks a wave holds),
    /// started now by `obs`'s clock.
    pub fn new(
        g: &PlanGraph,
        path: FloorPath,
        p: &PlanParams,
        obs: &mut dyn Observer,
    ) -> Result<Session, PlanError> {
        let worker = Worker::new(g, path, p.clone())?;
        let arriving = worker.arrival.is_some();
        let mut run = Run::new(p, &worker.path, arriving, obs.now_ms());
        if arriving {
            run.approaching(p);
        }
        Ok(Session {
            worker,
            run,
            // A recorded search runs one task at a time (see `super::trace`).
            width: if p.trace_walks > 0 {
                1
            } else {
                p.threads.max(1)
            },
            arriving,
        })
    }

    /// The next wave of tasks, or `None` once the plan is complete.
    pub fn next(&mut self, g: &PlanGraph, reach: &Reach, obs: &mut dyn Observer) -> Option<Wave> {
        loop {
            let (run, width) = (&mut self.run, self.width);
            let range = self
                .worker
                .with_search(g, reach, self.arriving, |s| run.next(s, width, obs));
            let Some(range) = range else {
                if self.arriving && !self.run.capped() {
                    let stood = self.run.reached_goal();
                    let fits = stood
                        && self.worker.with_search(g, reach, true, |s| {
                            self.run.fits(s, ARRIVE_MEAN_CM, ARRIVE_MAX_CM)
                        });
                    let more = (APPROACH_MORE_S * self.worker.params.fps).round() as usize;
                    // Only an approach that found no stand is searched again: one that stood
                    // but strayed did not come within the targets when it looked further
                    // (see APPROACH_TRIES).
                    if !fits && !stood && self.run.approach_again(more, APPROACH_TRIES) {
                        continue;
                    }
                    if !fits {
                        // No walk arrives within the fit targets: a walk to the path's end.
                        let w = &self.worker;
                        self.run = self.run.again_plain(&w.params, &w.path, super::NO_STAND);
                        self.arriving = false;
                        continue;
                    }
                }
                return None;
            };
            let (h, base, line) = self.run.horizon();
            return Some(Wave {
                tasks: range.map(|i| self.run.task(i).clone()).collect(),
                h,
                base,
                line,
                budget: self
                    .run
                    .max_expansions
                    .saturating_sub(self.run.stats.expanded),
                arrive: self.arriving,
                record: self.run.record(),
            });
        }
    }

    /// What the last wave's tasks found, in task order.
    pub fn feed(&mut self, found: Vec<Found>) {
        self.run.feed(found);
    }

    /// The worker side of this session, for running tasks on this thread.
    pub fn worker(&self) -> &Worker {
        &self.worker
    }

    /// The plan, once [`Session::next`] has returned `None`.
    pub fn finish(self, g: &PlanGraph, reach: &Reach, obs: &mut dyn Observer) -> Plan {
        let (run, width) = (self.run, self.width);
        let mut plan = self
            .worker
            .with_search(g, reach, self.arriving, |s| run.finish(s, width, obs));
        if let (Some((a, _)), true) = (&self.worker.arrival, self.arriving) {
            if plan.reached_goal {
                plan.arrived = Some(super::Arrived {
                    arrival: *a,
                    stand: plan.arrival_stand(g, a),
                });
            }
            plan.reached_goal = false;
        }
        plan
    }
}

impl Wave {
    pub fn to_bytes(&self) -> Result<Vec<u8>, PlanError> {
        encode("wave", self)
    }
    pub fn from_bytes(bytes: &[u8]) -> Result<Wave, PlanError> {
        decode("wave", bytes)
    }
}

impl Found {
    pub fn to_bytes(&self) -> Result<Vec<u8>, PlanError> {
        encode("task result", self)
    }
    pub fn from_bytes(bytes: &[u8]) -> Result<Found, PlanError> {
        decode("task result", bytes)
    }
}

impl PlanGraph {
    /// The graph for a worker that only searches (each edge's motion-graph `source` is left
    /// behind: synthesis happens where the plan began).
    pub fn to_bytes(&self) -> Result<Vec<u8>, PlanError> {
        encode("search graph", self)
    }
    /// The graph of [`PlanGraph::to_bytes`], checked: bytes from another worker must make a
    /// graph whose every index is in range and every number finite before it is searched.
    pub fn from_bytes(bytes: &[u8]) -> Result<PlanGraph, PlanError> {
        let g: PlanGraph = decode::<_, PlanError>("search graph", bytes)?;
        let bad = |why: String| PlanError::Wire {
            what: "search graph",
            why,
        };
        let (n, m) = (g.out.len(), g.edges.len());
        for (i, e) in g.edges.iter().enumerate() {
            let finite = e.track.iter().all(|p| p.0.is_finite() && p.1.is_finite())
                && [
                    e.heading,
                    e.end_heading,
                    e.after.theta,
                    e.after.x0,
                    e.after.z0,
                    e.length,
                ]
                .iter()
                .all(|v| v.is_finite())
                && !e.end_step.is_nan()
                && e.steps.iter().all(|v| v.is_finite());
            if e.from >= n || e.to >= n || e.track.is_empty() || e.steps.len() != e.track.len() {
                return Err(bad(format!(
                    "edge {i} does not join two of its {n} nodes with a track"
                )));
            }
            if !finite {
                return Err(bad(format!("edge {i} has a number that is not finite")));
            }
        }
        for (node, out) in g.out.iter().enumerate() {
            if let Some(&e) = out.iter().find(|&&e| e >= m || g.edges[e].from != node) {
                return Err(bad(format!(
                    "node {node} lists edge {e}, which does not leave it"
                )));
            }
        }
        if let Some(&e) = g.starts.iter().find(|&&e| e >= m) {
            return Err(bad(format!("start edge {e} is not one of its {m} edges")));
        }
        Ok(g)
    }
}

/// What a [`Worker`] is made from: the path's points and the options.
#[derive(Serialize, Deserialize)]
struct WorkerSpec {
    points: Vec<(f64, f64)>,
    params: PlanParams,
}

impl Worker {
    pub fn to_bytes(&self) -> Result<Vec<u8>, PlanError> {
        encode(
            "worker",
            &WorkerSpec {
                points: self.path.points.clone(),
                params: self.params.clone(),
            },
        )
    }
    /// The worker of [`Worker::to_bytes`], on the same graph.
    pub fn from_bytes(g: &PlanGraph, bytes: &[u8]) -> Result<Worker, PlanError> {
        let spec: WorkerSpec = decode::<_, PlanError>("worker", bytes)?;
        Worker::new(g, FloorPath::new(&spec.points)?, spec.params)
    }
}
