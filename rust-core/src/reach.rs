//! The manipulation planner's coordination with the locomotion planner (the paper's §4.2):
//! walk, then reach.
//!
//! 1. The approach: along the user's floor path if there is one, else a straight path from
//!    the start toward the target's floor point that ends `standoff_m` short of it and a
//!    shoulder's width to one side, so the body stops with the target in front of the
//!    reaching shoulder (the right one for [`Hand::Auto`]: most people reach with it).
//! 2. The locomotion planner ([`crate::plan`]) searches for the walk along it with a
//!    [`plan::Goal`]: during the branch and bound, the end of every branch that puts the arm
//!    chain's root (the skeleton root) within the chain's length Σd of the target is a
//!    candidate placement, and FABRIK ([`crate::ik`]) is tried there for the hand on the
//!    target's side of the body (then the other, for auto), if that shoulder faces the target
//!    (`reach/placement.rs`: [`AHEAD_MIN_M`] ahead, within [`FACING_MAX_DEG`], not across the
//!    midline). A placement counts where FABRIK converges leaning the thorax at most
//!    [`LEAN_MAX_DEG`] (the solver takes the spine back to the least bend that reaches:
//!    [`IkOptions::least_lean`]); elsewhere the
//!    branch goes on, and so does the search, with other branches and so other placements.
//!    When the library can stand (it has edges that end standing), only branch ends where the
//!    body stands are placements, and a walk may stop wherever it is within reach, so the
//!    character walks up, stops and reaches; if that search finds none, it is run again
//!    committing half as much of each horizon (a walk that commits a second of walking can
//!    no longer stop in time), then along an approach that ends [`FARTHER_M`] farther back
//!    (direct) or a path whose end is straightened toward the target (a walk cannot turn as
//!    it stops). On a library of walks the placement is a branch end in mid-stride, the walk
//!    goes on past it and the reach happens on the move. The path's end does not end the
//!    walk: the search may go past it (costing more with every frame) looking for a placement.
//! 3. If the search finds none, the walk is planned plainly along the path continued past the
//!    target ([`PAST_M`]) and each of its frames within reach is tried; the contact is where
//!    the hand can hold longest ([`ReachParams::hold_s`] at most), leaning least (reaching on
//!    the move), with a note; if none converges, the result says why.
//! 4. The whole-body motion (`reach/motion.rs`). Stopped: the walk up to the placement, then
//!    the body holds that frame while the chain's AMC angles ease from the walk's to the
//!    solution's on a minimum-jerk profile (Flash & Hogan 1985: s ↦ 10s³ − 15s⁴ + 6s⁵, whose
//!    speed is bell-shaped) over [`reach_duration`] of the hand's distance to the target (or
//!    `ease_s` if set); the head turns to the target first ([`GAZE_S`], the hand setting off
//!    [`GAZE_LEAD_S`] after it), the turn spread over lowerneck, upperneck and head within
//!    their limits; the other arm settles to hang by the side (the spine's lean would swing
//!    it out); hold for `hold_s`, and, if asked, ease back. On the move: the legs and root
//!    play the walk on throughout, the hand arrives at the contact frame on the same profile,
//!    holds while FABRIK still reaches from each frame, then lets go (and, if asked, swings
//!    back into the walk's arm). Angles are interpolated dof by dof, so every frame stays
//!    inside the ASF's box limits wherever both ends are.
//!
//! The formulas and conventions, in words: `docs/algorithms.md` §18–§19.

mod motion;
mod placement;
pub mod report;

pub use motion::{RELAX_CONE_DEG, RELAX_ELBOW_DEG};
pub use placement::{
    facing_of, lateral_of, lean_deg, shoulder_angle_deg, shoulder_faces, AHEAD_MIN_M,
    FACING_MAX_DEG, LEAN_MAX_DEG, MIDLINE_M,
};

use crate::fk::LocalPoses;
use crate::footskate::{CleanParams, FootCleanup};
use crate::graph::distance::FloorTransform;
use crate::graph::{append_placed, Analysis, MotionGraph, Observer};
use crate::ik::{ArmChain, IkError, IkOptions, ReachSolution, ReachStatus, Side, ARM_SHOULDER};
use crate::num::Det;
use crate::plan::{self, FloorPath, Plan, PlanError, PlanGraph, PlanParams};
use crate::skeleton::Skeleton;
use glam::DVec3;
use placement::{attempt, sides_for, Attempt, Tried};
use serde::Serialize;
use std::collections::HashMap;
use std::sync::atomic::{AtomicUsize, Ordering::Relaxed};
use std::sync::Mutex;
use thiserror::Error;

/// Which hand reaches.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub enum Hand {
    Left,
    Right,
    /// The hand on the target's side of the body at each placement (the other where the
    /// target is near the midline and that one does not reach).
    Auto,
}

/// The spine may bend this far (degrees per dof, from the walk's pose) when the hand reaches
/// from a placement: a person leans into a reach. (FABRIK's own default, 5°, keeps a standing
/// pose upright; with it a hand at table height is out of reach beyond about 0.45 m of the
/// hips.) The bend is then taken back to the least that reaches, and a placement that needs
/// more than [`LEAN_MAX_DEG`] at the thorax is refused.
pub const REACH_SPINE_CAP_DEG: f64 = 15.0;

/// Options of a walk-and-reach.
#[derive(Debug, Clone, PartialEq)]
pub struct ReachParams {
    pub plan: PlanParams,
    pub ik: IkOptions,
    pub hand: Hand,
    /// Where a direct approach starts (x, z) when there is no path.
    pub from: (f64, f64),
    /// A direct approach ends this far (m, on the floor) short of the target.
    pub standoff_m: f64,
    /// Ease-in (and ease-out) time of the reach (s); `None`: [`reach_duration`] of the hand's
    /// distance to the target.
    pub ease_s: Option<f64>,
    /// How long the hand holds the target (s; on the move, at most this).
    pub hold_s: f64,
    /// Ease the arm back to the walk's pose at the end.
    pub give_back: bool,
    /// Hold the walk's feet where they land (footskate cleanup).
    pub plant_feet: bool,
}

/// The search horizon of a walk-and-reach (s). Shorter than a plain walk's: toward a goal the
/// bound knows only where a walk may end, not when, so a search costs more per second of
/// horizon (on the default library, eight direct approaches took 5–6 ms each at 2 s and up to
/// 6 s at 3 s, every one stopping to reach either way), and approaches are short.
pub const REACH_HORIZON_S: f64 = 2.0;

/// When the search finds no placement, the walk on the move goes on this far (m) past the
/// path's end (or the target), so the hand can reach as the body passes.
pub const PAST_M: f64 = 2.0;

impl Default for ReachParams {
    fn default() -> Self {
        ReachParams {
            plan: PlanParams {
                horizon_s: REACH_HORIZON_S,
                ..PlanParams::default()
            },
            ik: IkOptions {
                spine_cap_deg: REACH_SPINE_CAP_DEG,
                least_lean: true,
                ..IkOptions::default()
            },
            hand: Hand::Auto,
            from: (0.0, 0.0),
            standoff_m: 0.6,
            ease_s: None,
            hold_s: 0.5,
            give_back: false,
            plant_feet: true,
        }
    }
}

#[derive(Debug, Clone, PartialEq, Error)]
pub enum ReachError {
    #[error("the target ({x}, {y}, {z}) is not a finite point")]
    NotFinite { x: f64, y: f64, z: f64 },
    #[error("the target is {depth:.2} m below the floor (y = {y}); place it above y = 0")]
    BelowFloor { y: f64, depth: f64 },
    #[error(
        "the target's floor point is {distance:.2} m from the start: a direct approach needs \
         at least {need:.2} m (move the target or draw a path)"
    )]
    TooClose { distance: f64, need: f64 },
    #[error("{what}")]
    BadParameter { what: String },
    #[error(transparent)]
    Plan(#[from] PlanError),
    #[error(transparent)]
    Ik(#[from] IkError),
}

/// One placement FABRIK was tried at.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[cfg_attr(feature = "ts", ts(rename = "ReachCandidate"))]
pub struct Candidate {
    /// Frame of the planned walk, for placements on it (the chosen one, and every frame tried
    /// when reaching on the move); `None` for the ends of branches the search left.
    pub frame: Option<usize>,
    pub side: Side,
    /// The chain root's world position there.
    pub root: [f64; 3],
    pub status: ReachStatus,
    pub error_m: f64,
    pub iterations: usize,
    /// How far the solution turns the thorax from the placement's pose (degrees).
    pub lean_deg: f64,
    /// Whether the placement counts: converged, leaning at most [`LEAN_MAX_DEG`].
    pub accepted: bool,
}

impl Candidate {
    fn of(frame: Option<usize>, root: DVec3, a: &Attempt) -> Candidate {
        let s = &a.solution;
        Candidate {
            frame,
            side: s.side,
            root: root.to_array(),
            status: s.status,
            error_m: s.error_m,
            iterations: s.iterations,
            lean_deg: a.lean_deg,
            accepted: a.accepted,
        }
    }
}

/// A target closer than this (m, on the floor) to the hips' vertical axis, and below the head,
/// is inside the body: no placement that puts it there counts, however FABRIK would answer (the
/// solver knows joints, not flesh).
pub const BODY_RADIUS_M: f64 = 0.15;
/// How far above the hips the head reaches (m), for [`inside_body`].
pub const HEAD_ABOVE_ROOT_M: f64 = 0.8;

/// Whether `target` is inside a body whose hips (the chain root) are at `root`.
pub fn inside_body(root: DVec3, target: DVec3) -> bool {
    (target.x - root.x).dhypot(target.z - root.z) < BODY_RADIUS_M
        && target.y < root.y + HEAD_ABOVE_ROOT_M
}

/// Σd of `side`'s chain among those measured (0 if it was not).
fn reach_of(reach: &[(Side, f64)], side: Side) -> f64 {
    reach.iter().find(|r| r.0 == side).map_or(0.0, |r| r.1)
}

/// The candidates, and floor cell (hand, 2 cm) → index in them.
type Candidates = (Vec<Candidate>, HashMap<(bool, i64, i64), usize>);

/// Candidates kept per hand and 2 cm floor cell, and at most this many.
const MAX_CANDIDATES: usize = 4000;

/// Placements refused, by why.
#[derive(Debug, Default)]
struct Refused {
    /// The target inside the body there.
    inside: AtomicUsize,
    /// Neither shoulder (of the hands asked for) faced the target.
    facing: AtomicUsize,
    /// FABRIK converged but leant more than [`LEAN_MAX_DEG`].
    lean: AtomicUsize,
    /// The target farther from the shoulder than the arm reaches leaning that much.
    far: AtomicUsize,
}

impl Refused {
    /// (inside, facing, lean, far).
    fn count(&self) -> (usize, usize, usize, usize) {
        (
            self.inside.load(Relaxed),
            self.facing.load(Relaxed),
            self.lean.load(Relaxed),
            self.far.load(Relaxed),
        )
    }
}

/// What trying the hands at one placement gave: the attempts made (those whose shoulder
/// faced the target), in the order tried, the last one accepted if any.
fn try_hands(
    skeleton: &Skeleton,
    poses: &LocalPoses,
    frame: usize,
    target: DVec3,
    p: &ReachParams,
    reach: &[(Side, f64)],
    refused: &Refused,
) -> Result<Vec<Attempt>, IkError> {
    let root = poses.root[frame];
    let facing = facing_of(poses.local[frame * poses.joints]);
    let mut out = Vec::new();
    let (mut far, mut not_facing) = (false, false);
    for &side in sides_for(p.hand, root, facing, target) {
        if root.distance(target) > reach_of(reach, side) {
            continue;
        }
        let a = match attempt(skeleton, poses, frame, target, side, &p.ik)? {
            Tried::Solved(a) => *a,
            Tried::TooFar => {
                far = true;
                continue;
            }
            Tried::NotFacing => {
                not_facing = true;
                continue;
            }
        };
        let accepted = a.accepted;
        if a.solution.status.is_success() && !accepted {
            refused.lean.fetch_add(1, Relaxed);
        }
        out.push(a);
        if accepted {
            break;
        }
    }
    if out.is_empty() && far {
        refused.far.fetch_add(1, Relaxed);
    } else if out.is_empty() && not_facing {
        refused.facing.fetch_add(1, Relaxed);
    }
    Ok(out)
}

/// The manipulation planner's [`plan::Goal`]: the end of a branch is a placement when it puts
/// the chain root within reach of the target (and, if the library can stand, the body
/// stands there); the walk is complete there when a hand whose shoulder faces the target
/// reaches it by FABRIK, leaning at most [`LEAN_MAX_DEG`].
#[derive(Debug)]
struct ReachGoal<'a> {
    skeleton: &'a Skeleton,
    target: DVec3,
    params: &'a ReachParams,
    /// Σd of each hand's chain, and the longest.
    reach: Vec<(Side, f64)>,
    longest: f64,
    /// How far a shoulder is from the body's midline (m), measured on a standing pose.
    shoulder_offset: f64,
    /// Each search edge's last frame in the edge's own coordinates (`None` for edges of a
    /// hand-built graph, which has no poses).
    ends: Vec<Option<LocalPoses>>,
    /// Placements must stand (edge's last step below this, m per frame); 0: any.
    stand: f64,
    /// FABRIK's verdict per (edge, placement bits), so a replayed walk is not solved again.
    /// (Locks, not cells, so that a goal is `Sync`; the planner asks a goal from one thread.)
    verdicts: Mutex<HashMap<(usize, [u64; 3]), bool>>,
    candidates: Mutex<Candidates>,
    tried: AtomicUsize,
    refused: Refused,
}

impl<'a> ReachGoal<'a> {
    fn new(
        skeleton: &'a Skeleton,
        analysis: &Analysis,
        mg: &MotionGraph,
        pg: &PlanGraph,
        target: DVec3,
        p: &'a ReachParams,
    ) -> Result<ReachGoal<'a>, ReachError> {
        let ends: Vec<Option<LocalPoses>> = pg
            .edges
            .iter()
            .map(|e| {
                let (&last, rest) = e.source.split_last()?;
                let mut place = FloorTransform::IDENTITY;
                for &s in rest {
                    place = mg.edge_transform(s).then(&place);
                }
                let f = mg.edge_last_frame(analysis, last);
                let mut out = LocalPoses {
                    fps: f.fps,
                    frames: 0,
                    joints: f.joints,
                    root: Vec::new(),
                    local: Vec::new(),
                };
                append_placed(&mut out, &f, &place);
                Some(out)
            })
            .collect();
        let stand = plan::STANDING_SPEED / p.plan.fps;
        let can_stand = pg.edges.iter().any(|e| e.end_step < stand);
        // A standing pose, if there is one, for the shoulders' width.
        let pose = pg
            .edges
            .iter()
            .zip(&ends)
            .find(|(e, f)| e.end_step < stand && f.is_some())
            .and_then(|(_, f)| f.as_ref())
            .or_else(|| ends.iter().flatten().next());
        let mut reach = Vec::new();
        let mut offsets = Vec::new();
        if let Some(pose) = pose {
            let sides: &[Side] = match p.hand {
                Hand::Left => &[Side::Left],
                Hand::Right => &[Side::Right],
                Hand::Auto => &[Side::Left, Side::Right],
            };
            // Either hand: a skeleton with one arm found reaches with that one.
            let mut missing = None;
            for &side in sides {
                let chain = match ArmChain::from_pose(skeleton, pose, 0, side) {
                    Ok(chain) => chain,
                    Err(e @ IkError::Roles(_)) if sides.len() > 1 => {
                        missing.get_or_insert(e);
                        continue;
                    }
                    Err(e) => return Err(e.into()),
                };
                reach.push((side, chain.reach()));
                let facing = facing_of(pose.local[0]);
                let shoulder = chain.start_positions()[ARM_SHOULDER];
                offsets.push(lateral_of(pose.root[0], facing, shoulder).abs());
            }
            if let (true, Some(e)) = (reach.is_empty(), missing) {
                return Err(e.into());
            }
        }
        let longest = reach.iter().map(|r| r.1).fold(0.0, f64::max);
        let shoulder_offset = offsets.iter().sum::<f64>() / offsets.len().max(1) as f64;
        Ok(ReachGoal {
            skeleton,
            target,
            params: p,
            reach,
            longest,
            shoulder_offset,
            ends,
            stand: if can_stand { stand } else { 0.0 },
            verdicts: Mutex::new(HashMap::new()),
            candidates: Mutex::new((Vec::new(), HashMap::new())),
            tried: AtomicUsize::new(0),
            refused: Refused::default(),
        })
    }

    /// The chain root's world position at the end of edge `e` placed by `place`.
    fn root_at(&self, e: usize, place: &FloorTransform) -> Option<DVec3> {
        let r = self.ends[e].as_ref()?.root[0];
        let (x, z) = place.apply(r.x, r.z);
        Some(DVec3::new(x, r.y, z))
    }
}

impl plan::Goal for ReachGoal<'_> {
    fn region(&self) -> plan::GoalRegion {
        plan::GoalRegion {
            centre: (self.target.x, self.target.z),
            radius: self.longest,
            standing: self.stand > 0.0,
        }
    }

    fn may_stop(&self, _: &PlanGraph, e: usize, place: &FloorTransform, _: f64) -> bool {
        self.root_at(e, place).is_some_and(|r| {
            r.distance(self.target) <= self.longest && !inside_body(r, self.target)
        })
    }

    fn verdict(&self, _: &PlanGraph, e: usize, place: &FloorTransform) -> Option<bool> {
        lock(&self.verdicts).get(&verdict_key(e, place)).copied()
    }

    fn reached(&self, g: &PlanGraph, e: usize, place: &FloorTransform, _: f64) -> bool {
        if g.edges[e].end_step >= self.stand && self.stand > 0.0 {
            return false;
        }
        let Some(root) = self.root_at(e, place) else {
            return false;
        };
        if root.distance(self.target) > self.longest {
            return false;
        }
        if inside_body(root, self.target) {
            self.refused.inside.fetch_add(1, Relaxed);
            return false;
        }
        let key = verdict_key(e, place);
        if let Some(&v) = lock(&self.verdicts).get(&key) {
            return v;
        }
        let Some(end) = self.ends[e].as_ref() else {
            return false;
        };
        let mut pose = LocalPoses {
            fps: end.fps,
            frames: 0,
            joints: end.joints,
            root: Vec::new(),
            local: Vec::new(),
        };
        append_placed(&mut pose, end, place);
        let Ok(attempts) = try_hands(
            self.skeleton,
            &pose,
            0,
            self.target,
            self.params,
            &self.reach,
            &self.refused,
        ) else {
            return false;
        };
        let mut ok = false;
        for a in &attempts {
            self.tried.fetch_add(1, Relaxed);
            ok |= a.accepted;
            let cell = (
                a.solution.side == Side::Right,
                (root.x / 0.02).floor() as i64,
                (root.z / 0.02).floor() as i64,
            );
            let c = Candidate::of(None, root, a);
            let mut guard = lock(&self.candidates);
            let (cands, cells) = &mut *guard;
            match cells.get(&cell) {
                // An accepted placement shows over a refused one in the same cell.
                Some(&i) if a.accepted && !cands[i].accepted => cands[i] = c,
                Some(_) => {}
                None if cands.len() < MAX_CANDIDATES => {
                    cells.insert(cell, cands.len());
                    cands.push(c);
                }
                None => {}
            }
        }
        lock(&self.verdicts).insert(key, ok);
        ok
    }
}

/// Where a verdict of [`ReachGoal`] is kept: the edge and its placement, to the bit.
fn verdict_key(e: usize, place: &FloorTransform) -> (usize, [u64; 3]) {
    (
        e,
        [
            place.theta.to_bits(),
            place.x0.to_bits(),
            place.z0.to_bits(),
        ],
    )
}

/// A lock's contents (a poisoned lock is still the records so far: nothing panics holding it
/// halfway through an update).
fn lock<T>(m: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|e| e.into_inner())
}

/// How the reach ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub enum ReachResult {
    /// FABRIK converged at a placement; the motion ends with the hand on the target.
    Reached,
    /// No frame of the walk brings the chain root within reach of the target.
    OutOfReach,
    /// Placements were within reach but FABRIK failed at all of them (limits), or the target
    /// was inside the body at each ([`inside_body`]), or no shoulder faced it, or the reach
    /// leant too far.
    Failed,
}

/// A planned walk-and-reach.
#[derive(Debug, Clone)]
pub struct ReachPlan {
    pub result: ReachResult,
    pub walk: Plan,
    /// The approach path that was walked.
    pub path: FloorPath,
    /// Walk frame where the reach happens: where the body stops, or (on the move) the contact
    /// frame, where the hand arrives.
    pub placement: Option<usize>,
    /// The solution at the placement (on the move, the last the hand held).
    pub solution: Option<ReachSolution>,
    /// The walk's own frame at the placement, before the reach (one frame): what FABRIK
    /// solved from there (on the move, `motion`'s frame there has the hand on the target).
    pub placement_pose: Option<LocalPoses>,
    pub candidates: Vec<Candidate>,
    /// The whole-body motion (world coordinates).
    pub motion: LocalPoses,
    /// Whether the legs walk on while the hand reaches (no placement where the body stands).
    pub on_the_move: bool,
    /// How far the reach turns the thorax from the walk's pose at the placement (degrees).
    pub lean_deg: f64,
    /// Frames of `motion`: the walk up to the placement is [0, walk_frames); the reach
    /// starts at `reach_from` (the head turns first), the hand is on the target over
    /// [hold_from, hold_to), then eases back if asked. Stopped, `reach_from` = `walk_frames`
    /// and the body holds the placement frame from there on; on the move, the reach eases in
    /// over the walk's own frames before the contact (`reach_from` < `walk_frames`,
    /// `hold_from` = the placement) and the walk goes on under it.
    pub walk_frames: usize,
    pub reach_from: usize,
    pub hold_from: usize,
    pub hold_to: usize,
    /// Σd of each chain tried, metres.
    pub reach_m: Vec<(Side, f64)>,
    /// Time of the FABRIK solves after the search (at the placement, and a fallback's), ms;
    /// those during the search are part of the walk's `stats.ms`.
    pub ik_ms: f64,
    /// FABRIK solves tried at placements (`candidates` keeps one per 2 cm of floor and hand).
    pub tried: usize,
    pub message: String,
    pub notes: Vec<String>,
}

/// The straight approach from `from` that ends `standoff` short of the target's floor point.
pub fn direct_approach(
    from: (f64, f64),
    target: DVec3,
    standoff: f64,
) -> Result<FloorPath, ReachError> {
    approach_beside(from, target, standoff, 0.0)
}

/// The straight approach from `from` that ends `standoff` short of the target's floor point
/// and `beside` (m) to its left (negative: to its right), as seen walking: a body that ends
/// there facing along the path has the target `beside` to its right (its right shoulder
/// toward it for `beside` = the shoulders' half width).
pub fn approach_beside(
    from: (f64, f64),
    target: DVec3,
    standoff: f64,
    beside: f64,
) -> Result<FloorPath, ReachError> {
    let (dx, dz) = (target.x - from.0, target.z - from.1);
    let distance = dx.dhypot(dz);
    let need = standoff + 0.5;
    if distance < need {
        return Err(ReachError::TooClose { distance, need });
    }
    // The end depends on the direction walked, which depends on the end: a few rounds.
    let (mut ux, mut uz) = (dx / distance, dz / distance);
    let mut end = (0.0, 0.0);
    for _ in 0..4 {
        // The walker's left of a heading (ux, uz) is (uz, −ux).
        end = (
            target.x - standoff * ux + beside * uz,
            target.z - standoff * uz - beside * ux,
        );
        let (ex, ez) = (end.0 - from.0, end.1 - from.1);
        let l = ex.dhypot(ez);
        (ux, uz) = (ex / l, ez / l);
    }
    Ok(FloorPath::new(&[from, end])?)
}

/// A direct approach that finds no stop is tried again ending this much farther back (m):
/// a short walk from a stand overshoots a near standoff (it cannot start and stop again in
/// less); with it every direct approach of the seeded suite stops.
pub const FARTHER_M: f64 = 0.4;

/// A stop needs this much straight walking before it (m): the stop clip's two slowing steps.
pub const STRAIGHT_M: f64 = 1.5;

/// `path` with its end straightened toward the target: cut at the last point (every 5 cm)
/// from which the target's floor point is at least `standoff` + [`STRAIGHT_M`] away, then
/// straight to where [`approach_beside`] would stand from there (from the path's start if it
/// is nowhere that far). `None` if the target is too near for that.
fn straightened(path: &FloorPath, target: DVec3, standoff: f64, beside: f64) -> Option<FloorPath> {
    let need = standoff + STRAIGHT_M;
    let floor = (target.x, target.z);
    let n = (path.length() / 0.05).ceil().max(1.0) as usize;
    let cut = (0..=n)
        .rev()
        .map(|i| path.length() * i as f64 / n as f64)
        .find(|&s| plan::dist(path.at(s), floor) >= need)
        .unwrap_or(0.0);
    let from = path.at(cut);
    let end = *approach_beside(from, target, standoff, beside)
        .ok()?
        .points
        .last()?;
    let mut points: Vec<(f64, f64)> = path
        .points
        .iter()
        .zip(&path.cum)
        .filter(|(_, &c)| c < cut)
        .map(|(q, _)| *q)
        .collect();
    points.extend([from, end]);
    FloorPath::new(&points).ok()
}

/// `path` with its last segment continued `by` metres.
fn continued(path: &FloorPath, by: f64) -> Result<FloorPath, PlanError> {
    let pts = &path.points;
    let (a, b) = (pts[pts.len() - 2], pts[pts.len() - 1]);
    let l = plan::dist(a, b);
    let mut out = pts.clone();
    out.push((b.0 + (b.0 - a.0) / l * by, b.1 + (b.1 - a.1) / l * by));
    FloorPath::new(&out)
}

/// Appends to a walk the edges that go on straightest (the least turn each, the first in the
/// graph's order on a tie) until it has `frames` more frames: the walk on after a placement
/// on the move.
fn walk_on(pg: &PlanGraph, walk: &mut Plan, frames: usize) {
    let mut added = 0;
    while added < frames {
        let Some(&last) = walk.edges.last() else {
            return;
        };
        let Some(&next) = pg.out[pg.edges[last].to].iter().min_by(|&&a, &&b| {
            let turn = |e: usize| pg.edges[e].after.theta.abs();
            turn(a).total_cmp(&turn(b))
        }) else {
            return;
        };
        walk.edges.push(next);
        walk.frames += pg.edges[next].track.len();
        added += pg.edges[next].track.len();
    }
}

/// How long the head takes to turn to the target, and how much sooner than the hand it sets
/// off (s): people look at what they reach for first.
pub const GAZE_S: f64 = 0.4;
pub const GAZE_LEAD_S: f64 = 0.15;

/// How long a reach of `distance` (m, hand to target) takes: 0.5 s for a short one, 0.6 s more
/// a metre, at most 1 s (issue 11: about 0.5–1 s depending on distance).
pub fn reach_duration(distance: f64) -> f64 {
    (0.5 + 0.6 * distance).clamp(0.5, 1.0)
}

/// Plans a walk along `path` (or a direct approach) and a reach of the target at the end of it.
/// `pg` is the search's view of `mg` ([`PlanGraph::new`], or a thinned one), `reach` its
/// tables ([`plan::Reach::new`]).
#[allow(clippy::too_many_arguments)]
pub fn plan_reach(
    skeleton: &Skeleton,
    analysis: &Analysis,
    mg: &MotionGraph,
    pg: &PlanGraph,
    reach: &plan::Reach,
    target: DVec3,
    path: Option<&FloorPath>,
    p: &ReachParams,
    obs: &mut dyn Observer,
) -> Result<ReachPlan, ReachError> {
    if !target.is_finite() {
        return Err(ReachError::NotFinite {
            x: target.x,
            y: target.y,
            z: target.z,
        });
    }
    if target.y < 0.0 {
        return Err(ReachError::BelowFloor {
            y: target.y,
            depth: -target.y,
        });
    }
    for (name, v, hi) in [
        ("ease", p.ease_s.unwrap_or(0.0), 5.0),
        ("hold", p.hold_s, 30.0),
    ] {
        if !(v.is_finite() && (0.0..=hi).contains(&v)) {
            return Err(ReachError::BadParameter {
                what: format!("the {name} time must be between 0 and {hi} s, not {v}"),
            });
        }
    }
    let goal = ReachGoal::new(skeleton, analysis, mg, pg, target, p)?;
    // A direct approach brings the reaching shoulder in front of the target: the body ends a
    // shoulder's half width to the target's other side.
    let beside = match p.hand {
        Hand::Left => -goal.shoulder_offset,
        Hand::Right | Hand::Auto => goal.shoulder_offset,
    };
    let direct = path.is_none();
    let path = match path {
        Some(p) => p.clone(),
        None => approach_beside(p.from, target, p.standoff_m, beside)?,
    };
    let reach_m = goal.reach.clone();
    let stands = goal.stand > 0.0;
    let mut walked_path = path.clone();
    // The search: along the path; if it finds no stop, committing half as much of each
    // horizon (a walk that has committed a second of walking at 1.3 m/s may already be too
    // near to stop within reach: on 80 seeded targets of the default library, committing
    // 1 s found a stop for 70, 0.5 s for 76, the two together 79); then, along a path, with
    // the path's end straightened toward the target (a walk cannot turn while it stops:
    // after a late bend it stops facing where it was going).
    let mut walk = plan::plan_with(pg, reach, &path, &p.plan, Some(&goal), obs)?;
    if stands && !walk.reached_goal {
        let mut ways = vec![path.clone()];
        if direct {
            // A short walk from a stand cannot stop in less than it takes to start and stop
            // again, and overshoots a near standoff: end the approach farther back.
            ways.extend(approach_beside(p.from, target, p.standoff_m + FARTHER_M, beside).ok());
        } else {
            ways.extend(straightened(&path, target, p.standoff_m, beside));
            ways.extend(straightened(
                &path,
                target,
                p.standoff_m + FARTHER_M,
                beside,
            ));
        }
        'ways: for (i, way) in ways.iter().enumerate() {
            for (j, commit_s) in [p.plan.commit_s, p.plan.commit_s / 2.0]
                .into_iter()
                .enumerate()
            {
                if i == 0 && j == 0 {
                    continue;
                }
                let params = PlanParams {
                    commit_s,
                    ..p.plan.clone()
                };
                let again = plan::plan_with(pg, reach, way, &params, Some(&goal), obs)?;
                if again.reached_goal {
                    walk = again;
                    walked_path = way.clone();
                    break 'ways;
                }
            }
        }
    }
    let mut notes = walk.notes.clone();
    if walked_path.points != path.points {
        notes.push(format!(
            "no stop facing the target along the path: its end was straightened toward the \
             target for the last {STRAIGHT_M} m of walking (a walk cannot turn as it stops)"
        ));
    }
    let mut candidates = std::mem::take(&mut lock(&goal.candidates).0);
    let mut tried = goal.tried.load(Relaxed);
    let refused = &goal.refused;
    // The frames up to the placement; a walk that cannot stop walks on past it.
    let placed = walk.frames;
    let hold_frames = (p.hold_s * p.plan.fps).round() as usize;
    if walk.reached_goal && !stands {
        walk_on(pg, &mut walk, hold_frames + 2 * p.plan.fps as usize);
    }
    // The walk's motion, its feet held where they land unless asked not to.
    let feet = p
        .plant_feet
        .then(|| FootCleanup::new(skeleton, analysis, CleanParams::default()).ok())
        .flatten();
    let synthesize =
        |walk: &Plan| plan::synthesize_walk(analysis, mg, pg, walk, skeleton, feet.as_ref()).motion;
    let mut motion = synthesize(&walk);
    let t_ik = obs.now_ms();
    let mut built = None;
    if walk.reached_goal && placed > 0 && placed <= motion.frames {
        // The searched walk's last frame, solved again on the synthesized walk.
        let at = placed - 1;
        let attempts = try_hands(skeleton, &motion, at, target, p, &reach_m, refused)?;
        tried += attempts.len();
        for a in &attempts {
            candidates.push(Candidate::of(Some(at), motion.root[at], a));
        }
        if let Some(a) = attempts.into_iter().find(|a| a.accepted) {
            let lean = a.lean_deg;
            built = Some(if stands {
                let b = motion::stopped(skeleton, motion.clone(), at, &a.solution, p);
                (b, a.solution, false, lean)
            } else {
                let (b, s) = motion::on_the_move(skeleton, motion.clone(), at, a, p)?;
                (b, s, true, lean)
            });
        }
    }
    if built.is_none() {
        // (The search's own notes are about the walk it gives up.)
        notes = vec![if walk.reached_goal {
            "FABRIK did not reach again on the synthesized walk's last frame: the hand \
             reaches on the move"
                .to_string()
        } else {
            let (inside, facing, leant, far) = refused.count();
            format!(
                "the search found no placement where {}a shoulder facing the target reaches \
                 it ({tried} FABRIK solves; refused: {facing} not facing it, {far} beyond the \
                 arm leaning {LEAN_MAX_DEG:.0}°, {leant} leaning more, {inside} inside the \
                 body): the walk goes on past the target and the hand reaches on the move",
                if stands { "the body stands and " } else { "" }
            )
        }];
        // On the move the walk passes beside the target (a direct approach) or goes on past
        // the path's end.
        let past = if direct {
            let by = 0.1 * beside.signum();
            continued(&approach_beside(p.from, target, 0.0, beside + by)?, PAST_M)?
        } else {
            continued(&path, PAST_M)?
        };
        // (Reaching on the move, the walk goes on past the target: it need not arrive.)
        let on = PlanParams {
            arrive: false,
            ..p.plan.clone()
        };
        walk = plan::plan_with(pg, reach, &past, &on, None, obs)?;
        walked_path = past;
        notes.extend(walk.notes.iter().cloned());
        motion = synthesize(&walk);
        // Each frame within reach: the first hand whose shoulder faces the target and reaches.
        let mut ok: Vec<Option<Attempt>> = vec![None; motion.frames];
        for (k, slot) in ok.iter_mut().enumerate() {
            let root = motion.root[k];
            if root.distance(target) > goal.longest {
                continue;
            }
            if inside_body(root, target) {
                refused.inside.fetch_add(1, Relaxed);
                continue;
            }
            let attempts = try_hands(skeleton, &motion, k, target, p, &reach_m, refused)?;
            tried += attempts.len();
            for a in &attempts {
                candidates.push(Candidate::of(Some(k), root, a));
            }
            *slot = attempts.into_iter().find(|a| a.accepted);
        }
        // The contact: where the hand can hold longest (up to the hold), leaning least,
        // soonest; where the reach has a second before it if any can.
        let lead = ((1.0 + GAZE_LEAD_S) * motion.fps).round() as usize;
        let score = |k: usize, a: &Attempt| {
            let side = a.solution.side;
            let run = ok[k + 1..]
                .iter()
                .take(hold_frames)
                .take_while(|b| b.as_ref().is_some_and(|b| b.solution.side == side))
                .count();
            (k >= lead, run, -a.lean_deg, std::cmp::Reverse(k))
        };
        let best = (0..ok.len())
            .filter_map(|k| ok[k].as_ref().map(|a| (k, score(k, a))))
            .max_by(|a, b| {
                let (x, y) = (&a.1, &b.1);
                (x.0, x.1)
                    .cmp(&(y.0, y.1))
                    .then(x.2.total_cmp(&y.2))
                    .then(x.3.cmp(&y.3))
            })
            .map(|(k, _)| k);
        if let Some(k) = best {
            let a = ok[k].take().expect("an accepted attempt");
            let lean = a.lean_deg;
            let (b, s) = motion::on_the_move(skeleton, motion.clone(), k, a, p)?;
            built = Some((b, s, true, lean));
        }
    }
    let ik_ms = obs.now_ms() - t_ik;
    let (inside, facing, leant, far) = refused.count();
    let Some((b, solution, on_the_move, lean)) = built else {
        let (result, message) = if candidates.is_empty() && inside > 0 && facing + far == 0 {
            (
                ReachResult::Failed,
                format!(
                    "the target is inside the body wherever the walk brings it within reach \
                     (within {BODY_RADIUS_M:.2} m of the hips' vertical axis, below the head): \
                     move it off the path's end"
                ),
            )
        } else if candidates.is_empty() && facing > 0 && far == 0 {
            (
                ReachResult::Failed,
                format!(
                    "no shoulder faces the target wherever the walk brings it within reach \
                     ({facing} placements: the target behind or beside the body, more than \
                     {FACING_MAX_DEG:.0}° off the facing seen from the shoulder): move it or \
                     draw a path that ends facing it"
                ),
            )
        } else if candidates.is_empty() {
            let nearest = (0..motion.frames)
                .map(|k| motion.root[k].distance(target))
                .fold(f64::INFINITY, f64::min);
            let longest = reach_m.iter().map(|r| r.1).fold(0.0, f64::max);
            (
                ReachResult::OutOfReach,
                format!(
                    "out of reach: the walk comes no nearer than {nearest:.2} m (chain root to \
                     target) and the arm chain is {longest:.2} m long"
                ),
            )
        } else {
            let c = candidates
                .iter()
                .min_by(|a, b| a.error_m.total_cmp(&b.error_m))
                .unwrap();
            let mut also = Vec::new();
            if inside > 0 {
                also.push(format!("{inside} had the target inside the body"));
            }
            if facing > 0 {
                also.push(format!("{facing} faced it with neither shoulder"));
            }
            if far > 0 {
                also.push(format!(
                    "{far} were beyond the arm's reach leaning at most {LEAN_MAX_DEG:.0}°"
                ));
            }
            if leant > 0 {
                also.push(format!(
                    "{leant} converged leaning more than {LEAN_MAX_DEG:.0}°"
                ));
            }
            (
                ReachResult::Failed,
                format!(
                    "no placement within reach counts ({tried} FABRIK solves{}): best {:?} \
                     with the {:?} hand, {:.0} mm short, leaning {:.0}°",
                    if also.is_empty() {
                        String::new()
                    } else {
                        format!("; {}", also.join(", "))
                    },
                    c.status,
                    c.side,
                    c.error_m * 1000.0,
                    c.lean_deg
                ),
            )
        };
        notes.push(message.clone());
        let walk_frames = motion.frames;
        return Ok(ReachPlan {
            result,
            walk,
            path: walked_path,
            placement: None,
            solution: None,
            placement_pose: None,
            candidates,
            motion,
            on_the_move: false,
            lean_deg: 0.0,
            walk_frames,
            reach_from: walk_frames,
            hold_from: walk_frames,
            hold_to: walk_frames,
            reach_m,
            ik_ms,
            tried,
            message,
            notes,
        });
    };
    let at = b.walk_frames - 1;
    let fps = b.motion.fps;
    let j = motion.joints;
    let pose = LocalPoses {
        fps,
        frames: 1,
        joints: j,
        root: vec![motion.root[at]],
        local: motion.local[at * j..(at + 1) * j].to_vec(),
    };
    let message = format!(
        "reached with the {:?} hand at walk frame {at} ({:.2} s){}: {:.2} mm off after {} \
         iterations, leaning {:.0}°",
        solution.side,
        at as f64 / fps,
        if on_the_move {
            format!(
                " on the move, held {:.2} s",
                (b.hold_to - b.hold_from) as f64 / fps
            )
        } else {
            String::new()
        },
        solution.error_m * 1000.0,
        solution.iterations,
        lean
    );
    Ok(ReachPlan {
        result: ReachResult::Reached,
        walk,
        path: walked_path,
        placement: Some(at),
        solution: Some(solution),
        placement_pose: Some(pose),
        candidates,
        motion: b.motion,
        on_the_move,
        lean_deg: lean,
        walk_frames: b.walk_frames,
        reach_from: b.reach_from,
        hold_from: b.hold_from,
        hold_to: b.hold_to,
        reach_m,
        ik_ms,
        tried,
        message,
        notes,
    })
}
