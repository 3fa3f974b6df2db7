//! The locomotion planner (the paper's §4.1, eq. 1–2): the graph walk whose root path best
//! follows a path drawn on the floor, found by branch and bound.
//!
//! A walk w = [e1 … en] is scored f(w) = Σ g(w, e), where g sums over the frames of e the
//! floor distance |p′(s) − p(s)| between the walk's root p′ and the target path's point p(s) at
//! the same arc length s (the root's travelled floor distance by that frame). g ≥ 0, so f only
//! grows along a walk: a partial walk whose f plus a lower bound on what must follow already
//! reaches the best complete walk's f is cut.
//!
//! As Kovar et al. did, the search looks a horizon ahead (`horizon_s` of frames), commits the
//! first `commit_s` of the best walk found, and searches again from there, until the walk's
//! arc length reaches the path's length. Expansions and time are capped; at a cap the best
//! walk so far is returned with a note.
//!
//! ```text
//! path ─► Target (eq. 2, pace floor) ─┐
//! PlanGraph ─► Reach (once per graph)  ├─► one horizon: tasks, branch and bound ─► commit ─┐
//!                                      └──────────────── next horizon ◄─────────────────────┘
//! ```
//!
//! What makes it fast: a lower bound on the deviation still to come, from where the
//! graph can take the root in the frames left (its reachable sets, tabulated per node once per
//! graph) and where the path can put the compared point. It is admissible, so exact search
//! with it finds the same walks as without, with 10–40× fewer expansions. The default search
//! adds a tolerance with a stated [`Guarantee`], and splits each horizon into
//! tasks that any number of threads run with the same result.
//!
//! Two departures from the letter of eq. 2, both measured on the default library, where eq. 2
//! alone planned a 6 m path as a ten-minute walk that stood, stopped and started again:
//! * a pace floor ([`Target`]): the compared path point moves with the root but never slower
//!   than `min_speed`, so standing still costs; walks faster than it are scored by eq. 2;
//! * no stopping mid-path: once a walk has set off, it takes an edge that ends standing only
//!   where the stand is within [`STOP_NEAR_END`] of the path's end (a short horizon cannot see
//!   that a walk which stops at a corner it cannot yet turn will have to start again).
//!
//! The search runs on a [`PlanGraph`]: the pruned motion graph reduced to what the search
//! needs (each edge's root track on the floor and the floor transform it applies), so tests can
//! also build small graphs by hand.
//!
//! The formulas and conventions, in words: `docs/algorithms.md` §9–§10.

mod arrival;
mod bound;
mod exec;
mod graph;
mod path;
pub mod report;
mod run;
mod search;
pub mod suite;
mod synthesis;
mod target;
pub mod trace;
mod walk;

pub use arrival::{
    settle, turn_between, Arrival, Arrived, Stand, ARRIVE_FACING_DEG, ARRIVE_RADIUS_M, SETTLE_S,
    SETTLE_SPEED,
};
pub use graph::{heading_of, PlanEdge, PlanGraph};
pub use path::{dist, parse_path_file, FloorPath, MAX_PATH_M};
pub use synthesis::{
    evaluate, frame_fits, source_edges, synthesize, synthesize_walk, walk_edges, Ending, FrameFit,
    Synthesized, DOUBLE_SUPPORT_WITHIN_S, END_M,
};
pub use target::{Goal, GoalRegion, Target, SET_OFF, STANDING_SPEED, STOP_NEAR_END};

use crate::graph::distance::FloorTransform;
use crate::graph::Observer;
pub use bound::Reach;
use run::Run;
pub use run::{Session, Wave, Worker};
use search::{Budget, Ready, Search};
pub use search::{Executor, Found, Serial, Tolerance, TASKS};
use serde::Serialize;
use thiserror::Error;
pub use walk::Continue;
pub use walk::Horizon;
use walk::{start_state, step, State};

#[derive(Debug, Clone, PartialEq, Error)]
pub enum PlanError {
    #[error("the path is empty: draw a path on the floor (at least two points)")]
    Empty,
    #[error("the path has one point: it needs at least two distinct points")]
    OnePoint,
    #[error("path point {index} is not a finite number ({x}, {z})")]
    NotFinite { index: usize, x: f64, z: f64 },
    #[error("the path is {length:.0} m long; walkreach plans paths up to {max:.0} m", max = MAX_PATH_M)]
    TooLong { length: f64 },
    #[error("the path has {points} points; walkreach reads paths of at most {max}", max = crate::limits::MAX_PATH_POINTS)]
    TooManyPoints { points: usize },
    #[error("the motion graph has no walk to search: build a graph with transitions first")]
    NoGraph,
    #[error("{what}")]
    BadParameter { what: String },
    /// Bytes that should hold a plan's task, result or graph do not (a worker out of step).
    #[error("the planner's {what} could not be read: {why}")]
    Wire { what: &'static str, why: String },
}
impl From<crate::wire::WireError> for PlanError {
    fn from(e: crate::wire::WireError) -> PlanError {
        PlanError::Wire {
            what: e.what,
            why: e.why,
        }
    }
}

/// Options of the search.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub struct PlanParams {
    /// Frame rate of the graph's edges.
    pub fps: f64,
    /// How far each search looks ahead (s).
    pub horizon_s: f64,
    /// How much of each search's best walk is kept (s).
    pub commit_s: f64,
    /// Cap on expansions over the whole plan.
    pub max_expansions: u64,
    /// Cap on time (ms, by the observer's clock) over the whole plan.
    pub max_ms: f64,
    /// The pace floor of [`Target`] (m/s): the compared path point moves at least this fast.
    /// 0 scores by eq. 2 alone.
    pub min_speed: f64,
    /// How much worse than the best walk of each horizon the search may settle for: as mean
    /// deviation over the horizon (cm) and as a share of the best walk's f; both 0: exact
    /// branch and bound.
    pub tolerance_cm: f64,
    pub tolerance_share: f64,
    /// Threads the search runs on (0: every core; 1: the calling thread). The walk is the same
    /// whatever the number; a walk toward a goal always runs on one.
    pub threads: usize,
    /// Cut with the reachable-set bound (false: only the simple one, to see what the bound
    /// saves; the walks are the same in exact mode, the search many times longer).
    pub reach_bound: bool,
    /// In the default search, a task of a horizon stops after this many expansions and ends
    /// its horizon with a weaker guarantee, stated in [`Guarantee`] (0: no cap; exact branch
    /// and bound has none). See [`DEFAULT_TASK_CAP`].
    pub task_cap: u64,
    /// Where the library can stand, a plain walk ends standing at the path's end, facing the
    /// way it ends ([`Arrival`]); false: it ends where its arc length reaches the path's.
    pub arrive: bool,
    /// Record the search ([`trace`]), each horizon up to this many walks (0: not recorded).
    /// The walk is the same either way.
    #[serde(default)]
    pub trace_walks: u32,
    /// The walk goes on from another on the same graph (a scene's next task): its first edge
    /// leaves where that one's last edge ends, placed there. `None`: any start edge, placed on
    /// the path's start facing along it.
    #[serde(default)]
    pub start: Option<Continue>,
}

impl PlanParams {
    /// Frames of one horizon.
    pub fn horizon_frames(&self) -> usize {
        ((self.horizon_s * self.fps).round() as usize).max(1)
    }

    /// The search's tolerance.
    pub fn tolerance(&self) -> Tolerance {
        Tolerance {
            per_frame: self.tolerance_cm / 100.0,
            relative: self.tolerance_share,
        }
    }

    /// The task cap the search applies (`u64::MAX`: none; exact branch and bound has none).
    pub fn task_cap(&self) -> u64 {
        if self.task_cap == 0 || self.tolerance() == Tolerance::EXACT {
            u64::MAX
        } else {
            self.task_cap
        }
    }

    /// Exact branch and bound (the test oracle, and a mode a student can switch on).
    pub fn exact(self) -> PlanParams {
        PlanParams {
            tolerance_cm: 0.0,
            tolerance_share: 0.0,
            ..self
        }
    }
}

impl Default for PlanParams {
    fn default() -> Self {
        PlanParams {
            fps: 30.0,
            horizon_s: DEFAULT_HORIZON_S,
            commit_s: 1.0,
            max_expansions: 2_000_000,
            max_ms: 10_000.0,
            min_speed: 0.5,
            tolerance_cm: DEFAULT_TOLERANCE_CM,
            tolerance_share: DEFAULT_TOLERANCE_SHARE,
            threads: 1,
            reach_bound: true,
            task_cap: DEFAULT_TASK_CAP,
            arrive: true,
            trace_walks: 0,
            start: None,
        }
    }
}

/// The default horizon (s): at 2 s, 19 of 50 random drawn paths on the default library and
/// 26 of 50 on CMU 16_11 … 16_32 strayed (mean over 10 cm or max over 50 cm) where the walk
/// committed to a turn it could not finish; at 3 s, 4 and 0 (see the README).
pub const DEFAULT_HORIZON_S: f64 = 3.0;
/// The default tolerance (cm of mean deviation per frame of a horizon): see [`Guarantee`].
pub const DEFAULT_TOLERANCE_CM: f64 = 0.5;
/// The default relative tolerance (a share of a horizon's best f): see [`Guarantee`].
pub const DEFAULT_TOLERANCE_SHARE: f64 = 0.0;
/// The default task cap (expansions of one task of a horizon; see [`PlanParams::task_cap`]).
/// On the default library, over the README's paths, the corner drawn through the page and 50
/// random paths: without a cap the worst plan took 1.6× its walk's duration (one horizon of the
/// page's corner: 920,000 expansions, its walk found by the first task); at 5,000 the worst is
/// 23× real time, 44 of the 50 random paths fit (43 without), the README's corner keeps its
/// walk and 17 of the 55 plans have a horizon stopped at the cap (a median 1.8 cm from its best
/// walk, as stated). At 3,000 the corner's walk is 6 % worse than exact search's; at 20,000 the
/// worst plan is back to 1.8×.
pub const DEFAULT_TASK_CAP: u64 = 5_000;

/// What the search promises about each horizon's walk: its f is at most `tolerance_cm` × the
/// horizon's frames (in cm), or a share `tolerance_share` of the best, above the best walk of
/// that horizon (the least f over every walk of the horizon from where the last one committed).
/// Both 0: exact branch and bound, the best walk of each horizon. (The incremental horizon
/// scheme as a whole is not a global optimum in either mode.)
///
/// A horizon of the default search that stopped at the task cap
/// ([`PlanParams::task_cap`]) has a weaker guarantee, computed from what the search proved: its
/// walk is within `capped_cm` of mean deviation of that horizon's best (the worst over the
/// `capped` horizons that stopped so).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct Guarantee {
    pub tolerance_cm: f64,
    pub tolerance_share: f64,
    /// The task cap (expansions; 0: none).
    #[cfg_attr(feature = "ts", ts(type = "number"))]
    pub task_cap: u64,
    /// Horizons that stopped at the task cap, and the largest gap among them (cm of mean
    /// deviation over the horizon).
    pub capped: u32,
    pub capped_cm: f64,
}

impl Guarantee {
    pub fn is_exact(&self) -> bool {
        self.tolerance_cm == 0.0 && self.tolerance_share == 0.0
    }

    /// Counts a horizon stopped at the task cap, `gap` m of mean deviation from its best.
    pub(crate) fn add_capped(&mut self, gap: f64) {
        self.capped += 1;
        self.capped_cm = self.capped_cm.max(gap * 100.0);
    }
}

impl std::fmt::Display for Guarantee {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.is_exact() {
            return write!(
                f,
                "exact: each horizon's walk is the best walk of that horizon"
            );
        }
        write!(f, "each horizon's walk is within ")?;
        match (self.tolerance_cm > 0.0, self.tolerance_share > 0.0) {
            (true, true) => write!(
                f,
                "{} cm of mean deviation or {} % of f",
                self.tolerance_cm,
                self.tolerance_share * 100.0
            )?,
            (true, false) => write!(f, "{} cm of mean deviation", self.tolerance_cm)?,
            _ => write!(f, "{} % of f", self.tolerance_share * 100.0)?,
        }
        write!(f, " of the best walk of that horizon")?;
        match self.capped {
            0 => Ok(()),
            n => write!(
                f,
                ", except {n} horizon{s} stopped at the cap of {cap} expansions a task: within {gap:.1} cm",
                s = if n == 1 { "" } else { "s" },
                cap = self.task_cap,
                gap = self.capped_cm
            ),
        }
    }
}

/// Search statistics.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct SearchStats {
    /// Walks extended by one edge (children evaluated).
    #[cfg_attr(feature = "ts", ts(type = "number"))]
    pub expanded: u64,
    /// Walks abandoned because their f, plus the bound on what must follow, reached the cut
    /// line.
    #[cfg_attr(feature = "ts", ts(type = "number"))]
    pub cut: u64,
    /// Horizon searches whose prefix was committed.
    #[cfg_attr(feature = "ts", ts(type = "number"))]
    pub committed_steps: u64,
    pub ms: f64,
    /// Threads the search ran on.
    pub threads: usize,
    pub guarantee: Guarantee,
}

/// The planned walk.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    pub edges: Vec<usize>,
    /// Places the first edge's coordinates in the world.
    pub start: FloorTransform,
    /// f(w) over the frames up to the path's end.
    pub f: f64,
    pub mean_deviation_cm: f64,
    pub max_deviation_cm: f64,
    /// Mean and max deviation over the frames compared with the path's last [`END_M`].
    pub end_mean_deviation_cm: f64,
    pub end_max_deviation_cm: f64,
    /// Arc length the root travels over the frames kept.
    pub arc_length: f64,
    /// Frames of the walk up to where it reaches the path's end.
    pub frames: usize,
    pub stats: SearchStats,
    pub notes: Vec<String>,
    /// Whether the walk ends at its [`Goal`] (false for a plain walk, which ends at the
    /// path's end).
    pub reached_goal: bool,
    /// A plain walk that arrived ([`Arrival`]): where to, and how its last edge stands. `None`:
    /// it ends where its arc length reaches the path's length (arriving was not asked, the
    /// graph cannot stand, or no walk arrives: the notes say which).
    pub arrived: Option<Arrived>,
    /// The search as recorded, where [`PlanParams::trace_walks`] asked for it.
    pub trace: Option<Box<trace::SearchTrace>>,
}

/// Plans a walk along `path` on `g`. The observer's clock enforces `max_ms`.
pub fn plan(
    g: &PlanGraph,
    path: &FloorPath,
    p: &PlanParams,
    obs: &mut dyn Observer,
) -> Result<Plan, PlanError> {
    plan_to(g, path, p, None, obs)
}

/// A walk may pass the path's end by this much (m) looking for its [`Goal`].
pub const GOAL_OVERSHOOT_M: f64 = 1.5;

/// [`plan`] toward a [`Goal`]: the walk follows `path` until the goal says it is complete
/// (or, with no goal, until the path's end).
pub fn plan_to(
    g: &PlanGraph,
    path: &FloorPath,
    p: &PlanParams,
    goal: Option<&dyn Goal>,
    obs: &mut dyn Observer,
) -> Result<Plan, PlanError> {
    let reach = Reach::new(g, p.horizon_frames());
    plan_with(g, &reach, path, p, goal, obs)
}

/// [`plan_to`] with the graph's reachable sets already made ([`Reach::new`] for
/// [`PlanParams::horizon_frames`], once per graph: tables for a shorter horizon give a weaker
/// bound, never a wrong walk).
///
/// A plain walk (no `goal`) arrives ([`Arrival`]) where the options ask it to and the graph
/// can stand; if no walk arrives, its approach is planned again to the path's end, with a note
/// ([`NO_STAND`]). It is planned as a [`Session`] whose waves run on `p.threads` threads.
pub fn plan_with(
    g: &PlanGraph,
    reach: &Reach,
    path: &FloorPath,
    p: &PlanParams,
    goal: Option<&dyn Goal>,
    obs: &mut dyn Observer,
) -> Result<Plan, PlanError> {
    check(g, p)?;
    // A recorded search runs one task at a time (see `trace`).
    let threads = if p.trace_walks > 0 { 1 } else { p.threads };
    let Some(goal) = goal else {
        let pool = exec::Threads::new(threads);
        let exec: &dyn Executor = match &pool {
            Some(pool) => pool,
            None => &Serial,
        };
        let waves = PlanParams {
            threads: exec.width(),
            ..p.clone()
        };
        let mut session = Session::new(g, path.clone(), &waves, obs)?;
        while let Some(wave) = session.next(g, reach, obs) {
            let worker = session.worker();
            let found = exec.run(wave.len(), &|i| worker.run(g, reach, &wave, i));
            session.feed(found);
        }
        return Ok(session.finish(g, reach, obs));
    };
    let target = Target::of(path, p, Some(goal));
    let ready = Ready::new(g, &target);
    let mut search = Search::new(g, &target, reach, &ready, p.tolerance());
    search.reach_bound = p.reach_bound;
    search.task_cap = p.task_cap();
    let threads = if goal.pure() { threads } else { 1 };
    let pool = exec::Threads::new(threads);
    let exec: &dyn Executor = match &pool {
        Some(pool) => pool,
        None => &Serial,
    };
    let mut run = Run::new(p, path, true, obs.now_ms());
    while let Some(wave) = run.next(&search, exec.width(), obs) {
        let found = exec.run(wave.len(), &|i| run.run_task(&search, wave.start + i));
        run.feed(found);
    }
    Ok(run.finish(&search, exec.width(), obs))
}

/// The note of a walk that could have arrived standing and did not.
pub const NO_STAND: &str =
    "no walk found that comes to a stand at the path's end, facing the way it \
     ends, within 10 cm mean and 50 cm max deviation: the walk was planned again to end where it \
     reaches the path's end";

impl Plan {
    /// How the walk's last edge ends against `a`.
    pub fn arrival_stand(&self, g: &PlanGraph, a: &Arrival) -> Stand {
        match Continue::after_walk(g, &self.edges, self.start) {
            Some(end) => a.stand_of(g, end.after, &end.place),
            None => Stand {
                distance: f64::INFINITY,
                turned: std::f64::consts::PI,
                standing: false,
            },
        }
    }
}

/// Checks a plan's options, and that `g` has a walk to search.
fn check(g: &PlanGraph, p: &PlanParams) -> Result<(), PlanError> {
    let bad = |what: String| Err(PlanError::BadParameter { what });
    if !(p.fps.is_finite() && p.fps > 0.0) {
        return bad(format!("the frame rate must be above 0, not {}", p.fps));
    }
    if !(p.horizon_s.is_finite() && p.horizon_s > 0.0 && p.horizon_s <= 30.0) {
        return bad(format!(
            "the horizon must be above 0 and at most 30 s, not {}",
            p.horizon_s
        ));
    }
    if !(p.commit_s.is_finite() && p.commit_s > 0.0 && p.commit_s <= p.horizon_s) {
        return bad(format!(
            "the commit time must be above 0 and at most the horizon, not {}",
            p.commit_s
        ));
    }
    for (what, v, hi, unit) in [
        ("the pace floor", p.min_speed, 5.0, " m/s"),
        ("the tolerance", p.tolerance_cm, 100.0, " cm"),
        ("the tolerance share", p.tolerance_share, 1.0, ""),
    ] {
        if !(v.is_finite() && (0.0..=hi).contains(&v)) {
            return bad(format!("{what} must be between 0 and {hi}{unit}, not {v}"));
        }
    }
    if p.max_expansions == 0 {
        return bad(
            "the search needs at least one expansion (max_expansions 0 searches nothing)".into(),
        );
    }
    if g.starts.is_empty() {
        return Err(PlanError::NoGraph);
    }
    if let Some(c) = &p.start {
        let finite = [c.place.theta, c.place.x0, c.place.z0]
            .iter()
            .all(|v| v.is_finite());
        if c.after >= g.edges.len() || c.edges(g).is_empty() || !finite {
            return bad(format!(
                "the walk cannot go on from edge {} of this graph (it has {} edges)",
                c.after,
                g.edges.len()
            ));
        }
    }
    Ok(())
}

/// Walks played edge by edge with the search's own scoring and rules: for tests that check the
/// search against brute force, and for views that step through a search.
pub struct Walks<'a> {
    g: &'a PlanGraph,
    t: &'a Target<'a>,
}

/// Where a walk played by [`Walks`] stands.
#[derive(Debug, Clone, Copy)]
pub struct WalkAt(State);

impl WalkAt {
    /// f so far (frames up to the horizon, or the path's end).
    pub fn f(&self) -> f64 {
        self.0.f
    }
    pub fn frames(&self) -> usize {
        self.0.frames
    }
}

impl<'a> Walks<'a> {
    pub fn new(g: &'a PlanGraph, t: &'a Target<'a>) -> Walks<'a> {
        Walks { g, t }
    }

    /// A walk that starts with edge `e` at the path's start, facing along it.
    pub fn start(&self, e: usize, h: Horizon) -> WalkAt {
        WalkAt(step(self.g, self.t, &start_state(self.g, self.t, e), e, h))
    }

    /// The edges the walk may take next.
    pub fn next_edges(&self, at: &WalkAt) -> Vec<usize> {
        self.g.out[at.0.node]
            .iter()
            .copied()
            .filter(|&e| self.t.allows(self.g, &at.0, e))
            .collect()
    }

    /// The walk after edge `e` (one of [`Walks::next_edges`]).
    pub fn play(&self, at: &WalkAt, e: usize, h: Horizon) -> WalkAt {
        WalkAt(step(self.g, self.t, &at.0, e, h))
    }

    /// Whether the walk has reached the horizon (or its end).
    pub fn complete(&self, at: &WalkAt, h: Horizon) -> bool {
        h.reached(&at.0)
    }
}

/// The walk the search finds for the first horizon `h` from any start, to within `tolerance`,
/// with tasks stopped after `task_cap` expansions (`u64::MAX`: none): its f and edges (the
/// first step of a plan), and where a task stopped at the cap, the slack the search then
/// states (how far above the horizon's best walk its f may be).
pub fn first_horizon(
    g: &PlanGraph,
    t: &Target,
    h: Horizon,
    tolerance: Tolerance,
    task_cap: u64,
) -> Option<(f64, Vec<usize>, Option<f64>)> {
    let reach = Reach::new(g, h.frames);
    let ready = Ready::new(g, t);
    let mut search = Search::new(g, t, &reach, &ready, tolerance);
    search.task_cap = task_cap;
    let mut stats = SearchStats::default();
    let run = search.horizon(
        None,
        h,
        &Serial,
        &mut stats,
        &Budget::new(u64::MAX),
        &mut || true,
    );
    let slack = run.capped_slack();
    run.result().map(|(w, st)| (st.f, w, slack))
}
