//! The locomotion planner (the paper's §4.1, eq. 1–2): the graph walk whose root path best
//! follows a path drawn on the floor, found by branch and bound.
//!
//! A walk w = [e1 … en] is scored f(w) = Σ g(w, e), where g sums over the frames of e the
//! floor distance |p′(s) − p(s)| between the walk's root p′ and the target path's point p(s) at
//! the same arc length s (the root's travelled floor distance by that frame). g ≥ 0, so f only
//! grows along a walk: a partial walk whose f already reaches the best complete walk's f is
//! cut. Children are tried in order of their own g (greedy), so a good bound comes early.
//!
//! As Kovar et al. did, the search looks a horizon ahead (`horizon_s` of frames), commits the
//! first `commit_s` of the best walk found, and searches again from there, until the walk's
//! arc length reaches the path's length. Expansions and time are capped; at a cap the best
//! walk so far is returned with a note.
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

mod graph;
mod path;
mod search;
mod synthesis;
mod target;

pub use graph::{heading_of, PlanEdge, PlanGraph};
pub use path::{dist, FloorPath, MAX_PATH_M};
pub use search::{branch_and_bound_first_horizon, exhaustive_first_horizon, Horizon};
pub use synthesis::{evaluate, synthesize};
pub use target::{Goal, Target, SET_OFF, STANDING_SPEED, STOP_NEAR_END};

use crate::graph::distance::FloorTransform;
use crate::graph::Observer;
use search::{search_horizon, start_place, start_state, step, State};
use serde::Serialize;
use thiserror::Error;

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
    #[error("the motion graph has no walk to search: build a graph with transitions first")]
    NoGraph,
    #[error("{what}")]
    BadParameter { what: String },
}
/// Options of the search.
#[derive(Debug, Clone, PartialEq, Serialize)]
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
}

impl Default for PlanParams {
    fn default() -> Self {
        PlanParams {
            fps: 30.0,
            horizon_s: 2.0,
            commit_s: 1.0,
            max_expansions: 2_000_000,
            max_ms: 10_000.0,
            min_speed: 0.5,
        }
    }
}

/// Search statistics.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct SearchStats {
    /// Walks extended by one edge (children evaluated).
    pub expanded: u64,
    /// Walks abandoned because their f reached the best complete walk's.
    pub cut: u64,
    /// Horizon searches whose prefix was committed.
    pub committed_steps: u64,
    pub ms: f64,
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
    /// Arc length the root travels over the frames kept.
    pub arc_length: f64,
    /// Frames of the walk up to where it reaches the path's end.
    pub frames: usize,
    pub stats: SearchStats,
    pub notes: Vec<String>,
    /// Whether the walk ends at its [`Goal`] (false for a plain walk, which ends at the
    /// path's end).
    pub reached_goal: bool,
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
    if !(p.min_speed.is_finite() && (0.0..=5.0).contains(&p.min_speed)) {
        return bad(format!(
            "the pace floor must be between 0 and 5 m/s, not {}",
            p.min_speed
        ));
    }
    if g.starts.is_empty() {
        return Err(PlanError::NoGraph);
    }
    let target = Target {
        path,
        pace: p.min_speed / p.fps,
        stand: STANDING_SPEED / p.fps,
        goal,
    };
    let t = &target;
    let t0 = obs.now_ms();
    let horizon = ((p.horizon_s * p.fps).round() as usize).max(1);
    let commit = ((p.commit_s * p.fps).round() as usize).max(1);
    let mut stats = SearchStats::default();
    let mut notes = Vec::new();
    let mut capped = false;
    let mut edges: Vec<usize> = Vec::new();
    let mut state: Option<State> = None;
    let mut seed: Vec<usize> = Vec::new();
    let mut start = FloorTransform::IDENTITY;
    let max_step = g.max_step();
    // Frames and arc of the whole walk grow as prefixes are committed.
    // A walk that has not finished after this many frames makes no progress worth waiting
    // for (the path at a tenth of a slow walk's speed).
    // A walk toward a goal gives up sooner: once it could have walked the path and the
    // overshoot at the pace floor (or 0.25 m/s), and 2 s more.
    let max_frames = match goal {
        None => (path.length() / 0.1 * p.fps).ceil() as usize + horizon,
        Some(_) => ((path.length() + GOAL_OVERSHOOT_M) / p.min_speed.max(0.25) * p.fps
            + 2.0 * p.fps)
            .ceil() as usize,
    };
    let mut clock_check = 0u32;
    let mut reached_goal = false;
    loop {
        let counted = state.map_or(0, |s| s.frames);
        if counted > max_frames {
            notes.push(if goal.is_some() {
                format!(
                    "the walk found no goal after {:.0} s ({:.1} m walked of a {:.1} m path)",
                    counted as f64 / p.fps,
                    state.map_or(0.0, |s| s.arc),
                    path.length()
                )
            } else {
                format!(
                    "the walk makes no progress: {:.1} m of {:.1} m after {:.0} s",
                    state.map_or(0.0, |s| s.arc),
                    path.length(),
                    counted as f64 / p.fps
                )
            });
            break;
        }
        if stats.expanded >= p.max_expansions || obs.now_ms() - t0 > p.max_ms {
            notes.push(format!(
                "search capped ({} expansions, {:.0} ms): the walk stops short of the path's end",
                stats.expanded,
                obs.now_ms() - t0
            ));
            break;
        }
        let h = Horizon::frames(counted + horizon);
        let c = Horizon::frames(counted + commit);
        let mut over = false;
        let max_exp = p.max_expansions;
        let max_ms = p.max_ms;
        let mut budget = |st: &SearchStats| {
            if st.expanded >= max_exp {
                over = true;
                return false;
            }
            clock_check += 1;
            if clock_check.is_multiple_of(256) && obs.now_ms() - t0 > max_ms {
                over = true;
                return false;
            }
            true
        };
        let found = search_horizon(
            g,
            t,
            state.map(|s| (s, seed.as_slice())),
            h,
            max_step,
            &mut stats,
            &mut budget,
        );
        let Some((walk, end)) = found else {
            notes.push("the search found no walk within its budget".into());
            break;
        };
        if over && !capped {
            capped = true;
            notes.push(format!(
                "search capped ({} expansions, {:.0} ms): the walk is the best found so far",
                stats.expanded,
                obs.now_ms() - t0
            ));
        }
        // Replay the walk, committing its edges until the commit horizon is reached, but not
        // an edge whose tail runs past the frames this search scored (unless it is the first):
        // where such an edge leads was never looked at.
        let mut st = match state {
            Some(s) => s,
            None => {
                start = start_place(g, path, walk[0]);
                start_state(g, path, walk[0])
            }
        };
        let mut took = 0;
        for &e in &walk {
            let next = step(g, t, &st, e, Horizon::frames(usize::MAX));
            if took > 0 && !end.done && next.frames > end.frames {
                break;
            }
            st = next;
            edges.push(e);
            took += 1;
            if c.reached(&st) {
                break;
            }
        }
        stats.committed_steps += 1;
        obs.progress("plan", (st.arc / path.length()).min(1.0));
        if st.done {
            reached_goal = goal.is_some();
            break;
        }
        if goal.is_some() && st.arc > path.length() + GOAL_OVERSHOOT_M {
            notes.push(format!(
                "the walk passed the path's end by {GOAL_OVERSHOOT_M} m without reaching its goal"
            ));
            break;
        }
        if capped {
            // Out of budget: keep the rest of the best walk found, then stop.
            edges.extend(walk.iter().skip(took));
            notes.push("the walk stops short of the path's end".into());
            break;
        }
        seed = walk[took..].to_vec();
        state = Some(st);
    }
    stats.ms = obs.now_ms() - t0;
    let mut plan = Plan {
        edges,
        start,
        f: 0.0,
        mean_deviation_cm: 0.0,
        max_deviation_cm: 0.0,
        arc_length: 0.0,
        frames: 0,
        stats,
        notes,
        reached_goal,
    };
    evaluate(g, t, &mut plan);
    Ok(plan)
}
