//! What a walk is scored against: eq. 2 with a pace floor, the rules on standing, and the
//! goal a walk may have instead of the path's end.
//!
//! The formulas and conventions, in words: `docs/algorithms.md` §9.

use super::walk::State;
use super::{FloorPath, PlanEdge, PlanGraph};
use crate::graph::distance::FloorTransform;

/// What a walk is scored against: eq. 2 with a pace floor. Frame k of the walk is compared with
/// the path's point at arc length s*_k = max(s_k, s*_{k−1} + pace) (s*_0 = −∞, so the first
/// frame, at the path's start, is compared with it), where s_k is the arc length the root has
/// travelled: the compared point moves along the path with the root, but never
/// slower than `pace`. With `pace` 0, s* = s and this is the paper's g exactly.
///
/// Why: eq. 2 has no clock. A root that stands still on the path has deviation 0 for as long as
/// it stands, so on a library with idle, start and stop clips the cheapest horizon is the one
/// that does not move (a 6 m path gave a 10-minute walk), and a root that stands a little off
/// the path (at a corner it cannot yet turn) pays less per horizon than any way of turning.
/// With the floor, a root that stops falls behind its compared point at once; a root that
/// walks faster than `pace` catches up and is scored by eq. 2 again. The floor carries no
/// credit: walking fast earlier does not buy standing later.
#[derive(Debug, Clone, Copy)]
pub struct Target<'a> {
    pub path: &'a FloorPath,
    /// The slowest the compared point moves along the path (m per frame).
    pub pace: f64,
    /// Root steps below this (m per frame) are standing: a walk that has set off
    /// ([`SET_OFF`]) takes an edge that ends standing only where the stand is within
    /// [`STOP_NEAR_END`] of the path's end. 0 turns the rule off.
    pub stand: f64,
    /// A place to get to instead of the path's end ([`Goal`]); `None` for a plain walk.
    pub goal: Option<&'a dyn Goal>,
    /// The walk this one goes on from ([`PlanParams::start`](super::PlanParams::start)).
    pub start: Option<super::Continue>,
}

/// Where a walk ends when it is not the path's end: the manipulation planner's placements.
/// The search asks at the end of every branch it plays whole; a walk is complete only where
/// [`Goal::reached`] says so (not at the path's end, which it may pass: the compared point
/// stays at the end, so passing it costs more with every frame), and it may stop wherever
/// [`Goal::may_stop`] allows (not near the path's end, as a plain walk does), and after such a
/// stop it sets off again rather than stand on. (Methods take `&self`: a goal that keeps
/// records does so in a cell.)
pub trait Goal: std::fmt::Debug + Sync {
    /// Whether a walk that has just played all of edge `edge`, placed by `place`, its last
    /// frame compared with the path's point at arc length `along` (s* of [`Target`]), is
    /// complete there (for the manipulation planner: FABRIK converged at that placement).
    /// Called with the same arguments again when the walk is replayed.
    fn reached(&self, g: &PlanGraph, edge: usize, place: &FloorTransform, along: f64) -> bool;
    /// Whether a walk may come to a stand at the end of edge `edge` placed by `place`, where
    /// `along` is at least the s* its last frame will be compared at.
    fn may_stop(&self, g: &PlanGraph, edge: usize, place: &FloorTransform, along: f64) -> bool;
    /// Where on the floor a walk can be complete: within `radius` (m) of `centre`, and only at
    /// the end of an edge that ends standing if `standing` (so the search's bound knows how soon
    /// a walk could end). The default: anywhere.
    fn region(&self) -> GoalRegion {
        GoalRegion {
            centre: (0.0, 0.0),
            radius: f64::INFINITY,
            standing: false,
        }
    }
    /// What a walk complete at the end of edge `edge` placed by `place` still owes (added to
    /// its f where the search compares walks; ≥ 0, so every bound stays a lower bound): the
    /// default, nothing.
    fn owed(&self, _g: &PlanGraph, _edge: usize, _place: &FloorTransform) -> f64 {
        0.0
    }
    /// Whether the goal's answers depend on nothing but their arguments and cost little: the
    /// search may then ask them from any thread and in greedy dives. The default: no (the
    /// manipulation planner's goal runs FABRIK and keeps records).
    fn pure(&self) -> bool {
        false
    }
    /// What [`Goal::reached`] decided at the end of edge `edge` placed by `place`, if it tried
    /// there (for the manipulation planner: FABRIK was run, and converged or not), for the
    /// search's record ([`super::trace`]); `None` where it did not try. Asked only when the
    /// search is recorded, after `reached`. The default: never tried.
    fn verdict(&self, _g: &PlanGraph, _edge: usize, _place: &FloorTransform) -> Option<bool> {
        None
    }
}

/// Where a [`Goal`] can be reached (see [`Goal::region`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GoalRegion {
    pub centre: (f64, f64),
    pub radius: f64,
    pub standing: bool,
}

impl<'a> Target<'a> {
    /// What a plan with options `p` scores against.
    pub fn of(
        path: &'a FloorPath,
        p: &super::PlanParams,
        goal: Option<&'a dyn Goal>,
    ) -> Target<'a> {
        Target {
            path,
            pace: p.min_speed / p.fps,
            stand: STANDING_SPEED / p.fps,
            goal,
            start: p.start,
        }
    }

    /// Scoring by eq. 2 alone.
    pub fn exact(path: &'a FloorPath) -> Target<'a> {
        Target {
            path,
            pace: 0.0,
            stand: 0.0,
            goal: None,
            start: None,
        }
    }

    /// Whether a walk whose arc is `arc` after all of `edge` has come to its end: it set off and
    /// has come to a stand within [`STOP_NEAR_END`] of the path's end (it would not set off
    /// again to cover the last few centimetres).
    pub(super) fn stops_here(&self, edge: &PlanEdge, arc: f64) -> bool {
        edge.end_step < self.stand && arc >= SET_OFF && self.path.length() - arc <= STOP_NEAR_END
    }

    /// Whether a walk in state `st` may go on with edge `e`: no stopping mid-path (except
    /// where the goal allows it).
    pub(super) fn allows(&self, g: &PlanGraph, st: &State, e: usize) -> bool {
        let edge = &g.edges[e];
        if edge.end_step >= self.stand || st.arc < SET_OFF {
            return true;
        }
        match self.goal {
            None => self.path.length() - st.arc <= edge.length + STOP_NEAR_END,
            // Toward a goal, a walk stops only where the goal allows, and does not stand on
            // where it stopped (a placement that failed): it sets off again.
            Some(goal) => {
                // s* grows each frame by the larger of the root's step and the pace floor.
                let along = st.ahead.max(st.arc)
                    + edge.length
                    + self.pace * edge.track.len() as f64
                    + MAX_JUNCTION_M;
                !st.standing && goal.may_stop(g, e, &st.place, along)
            }
        }
    }

    /// The compared arc length after a frame that brought the root's arc to `arc`, when the
    /// previous frame's compared arc was `ahead`.
    pub fn advance(&self, ahead: f64, arc: f64) -> f64 {
        arc.max(ahead + self.pace)
    }
}
/// A bound on the floor step from one edge's last frame into the next's first (m), for
/// [`Goal::may_stop`]'s `along` (the step is not known before the edge is placed).
const MAX_JUNCTION_M: f64 = 0.1;
/// Root floor speeds below this (m/s) count as standing.
pub const STANDING_SPEED: f64 = 0.25;
/// A walk counts as set off once its root has travelled this far (m).
pub const SET_OFF: f64 = 0.3;
/// A walk may come to a stand only where that leaves it within this of the path's end (m).
pub const STOP_NEAR_END: f64 = 0.5;
