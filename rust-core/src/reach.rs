//! The manipulation planner's coordination with the locomotion planner (the paper's §4.2):
//! walk, then reach.
//!
//! 1. The approach: along the user's floor path if there is one, else a straight path from
//!    the start toward the target's floor point that ends `standoff_m` short of it.
//! 2. The locomotion planner ([`crate::plan`]) searches for the walk along it with a
//!    [`plan::Goal`]: during the branch and bound, the end of every branch that puts the arm
//!    chain's root (the skeleton root) within the chain's length Σd of the target is a
//!    candidate placement, and FABRIK ([`crate::ik`]) is tried there for each hand asked for.
//!    Where it converges the walk is complete; where it fails the branch goes on, and so does
//!    the search, with other branches and so other placements. When the library can stand
//!    (it has edges that end standing), only branch ends where the body stands are placements,
//!    and a walk may stop wherever it is within reach, so the character walks up, stops and
//!    reaches; otherwise (a library of walks) it reaches from the stride it is in. The path's
//!    end does not end the walk: the search may go past it (costing more with every frame)
//!    looking for a placement.
//! 3. If the search finds none, the walk is planned plainly along the path and each of its
//!    frames within reach is tried, the slowest converged one kept (reaching on the move),
//!    with a note; if none converges, the result says why.
//! 4. The whole-body motion: the walk up to the placement, then the body holds that frame while
//!    the chain's AMC angles ease from the walk's to the solution's on a minimum-jerk profile
//!    (Flash & Hogan 1985: s ↦ 10s³ − 15s⁴ + 6s⁵, whose speed is bell-shaped) over
//!    [`reach_duration`] of the hand's distance to the target (or `ease_s` if set); the head
//!    turns to the target first ([`GAZE_S`], the hand setting off [`GAZE_LEAD_S`] after it),
//!    the turn spread over lowerneck, upperneck and head within their limits,
//!    hold for `hold_s`, and, if asked, ease back. Angles are interpolated dof by dof, so every
//!    frame stays inside the ASF's box limits wherever both ends are. `auto` takes the hand
//!    with the smaller error at the placement.

use crate::fk::{LocalPoses, Poses};
use crate::graph::distance::FloorTransform;
use crate::graph::{append_placed, Analysis, MotionGraph, Observer};
use crate::ik::{self, ArmChain, IkError, IkOptions, ReachSolution, ReachStatus, Side};
use crate::plan::{self, FloorPath, Plan, PlanError, PlanGraph, PlanParams};
use crate::skeleton::Skeleton;
use glam::DVec3;
use serde::Serialize;
use std::collections::HashMap;
use std::sync::atomic::{AtomicUsize, Ordering::Relaxed};
use std::sync::Mutex;
use thiserror::Error;

/// Which hand reaches.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Hand {
    Left,
    Right,
    /// Both are tried at every candidate; the better (smaller error) is taken.
    Auto,
}

impl Hand {
    fn sides(self) -> &'static [Side] {
        match self {
            Hand::Left => &[Side::Left],
            Hand::Right => &[Side::Right],
            Hand::Auto => &[Side::Left, Side::Right],
        }
    }
}

/// The spine may bend this far (degrees per dof, from the walk's pose) when the hand reaches
/// from a placement: a person leans into a reach. (FABRIK's own default, 5°, keeps a standing
/// pose upright; with it a hand at table height is out of reach beyond about 0.45 m of the hips.)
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
    /// How long the hand holds the target (s).
    pub hold_s: f64,
    /// Ease the arm back to the walk's pose at the end.
    pub give_back: bool,
}

/// The search horizon of a walk-and-reach (s). Shorter than a plain walk's: toward a goal the
/// bound knows only where a walk may end, not when, so a search costs more per second of
/// horizon (on the default library, eight direct approaches took 5–6 ms each at 2 s and up to
/// 6 s at 3 s, every one stopping to reach either way), and approaches are short.
pub const REACH_HORIZON_S: f64 = 2.0;

impl Default for ReachParams {
    fn default() -> Self {
        ReachParams {
            plan: PlanParams {
                horizon_s: REACH_HORIZON_S,
                ..PlanParams::default()
            },
            ik: IkOptions {
                spine_cap_deg: REACH_SPINE_CAP_DEG,
                ..IkOptions::default()
            },
            hand: Hand::Auto,
            from: (0.0, 0.0),
            standoff_m: 0.6,
            ease_s: None,
            hold_s: 0.5,
            give_back: false,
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
}

impl Candidate {
    fn of(frame: Option<usize>, root: DVec3, s: &ReachSolution) -> Candidate {
        Candidate {
            frame,
            side: s.side,
            root: root.to_array(),
            status: s.status,
            error_m: s.error_m,
            iterations: s.iterations,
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
    (target.x - root.x).hypot(target.z - root.z) < BODY_RADIUS_M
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

/// The manipulation planner's [`plan::Goal`]: the end of a branch is a placement when it puts
/// the chain root within reach of the target (and, if the library can stand, the body
/// stands there); the walk is complete there when FABRIK converges.
#[derive(Debug)]
struct ReachGoal<'a> {
    skeleton: &'a Skeleton,
    target: DVec3,
    sides: &'static [Side],
    ik: &'a IkOptions,
    /// Σd of each hand's chain, and the longest.
    reach: Vec<(Side, f64)>,
    longest: f64,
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
    /// Placements within reach refused because the target is inside the body there.
    inside: AtomicUsize,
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
        let mut reach = Vec::new();
        if let Some(pose) = ends.iter().flatten().next() {
            for &side in p.hand.sides() {
                reach.push((side, ArmChain::from_pose(skeleton, pose, 0, side)?.reach()));
            }
        }
        let longest = reach.iter().map(|r| r.1).fold(0.0, f64::max);
        let stand = plan::STANDING_SPEED / p.plan.fps;
        let can_stand = pg.edges.iter().any(|e| e.end_step < stand);
        Ok(ReachGoal {
            skeleton,
            target,
            sides: p.hand.sides(),
            ik: &p.ik,
            reach,
            longest,
            ends,
            stand: if can_stand { stand } else { 0.0 },
            verdicts: Mutex::new(HashMap::new()),
            candidates: Mutex::new((Vec::new(), HashMap::new())),
            tried: AtomicUsize::new(0),
            inside: AtomicUsize::new(0),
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

    fn may_stop(&self, _: &PlanGraph, e: usize, place: &FloorTransform) -> bool {
        self.root_at(e, place).is_some_and(|r| {
            r.distance(self.target) <= self.longest && !inside_body(r, self.target)
        })
    }

    fn reached(&self, g: &PlanGraph, e: usize, place: &FloorTransform) -> bool {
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
            self.inside.fetch_add(1, Relaxed);
            return false;
        }
        let key = (
            e,
            [
                place.theta.to_bits(),
                place.x0.to_bits(),
                place.z0.to_bits(),
            ],
        );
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
        let mut ok = false;
        for &side in self.sides {
            let reach = reach_of(&self.reach, side);
            if root.distance(self.target) > reach {
                continue;
            }
            let Ok(s) = ik::solve_reach(self.skeleton, &pose, 0, self.target, side, self.ik) else {
                continue;
            };
            self.tried.fetch_add(1, Relaxed);
            ok |= s.status.is_success();
            let cell = (
                side == Side::Right,
                (root.x / 0.02).floor() as i64,
                (root.z / 0.02).floor() as i64,
            );
            let c = Candidate::of(None, root, &s);
            let mut guard = lock(&self.candidates);
            let (cands, cells) = &mut *guard;
            match cells.get(&cell) {
                // A converged placement shows over a failed one in the same cell.
                Some(&i) if s.status.is_success() && !cands[i].status.is_success() => cands[i] = c,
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

/// A lock's contents (a poisoned lock is still the records so far: nothing panics holding it
/// halfway through an update).
fn lock<T>(m: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|e| e.into_inner())
}

/// How the reach ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum ReachResult {
    /// FABRIK converged at a placement; the motion ends with the hand on the target.
    Reached,
    /// No frame of the walk brings the chain root within reach of the target.
    OutOfReach,
    /// Placements were within reach but FABRIK failed at all of them (limits), or the target
    /// was inside the body at each ([`inside_body`]).
    Failed,
}

/// A planned walk-and-reach.
#[derive(Debug, Clone)]
pub struct ReachPlan {
    pub result: ReachResult,
    pub walk: Plan,
    /// The approach path that was walked.
    pub path: FloorPath,
    /// Walk frame where the reach happens.
    pub placement: Option<usize>,
    pub solution: Option<ReachSolution>,
    pub candidates: Vec<Candidate>,
    /// The whole-body motion (world coordinates).
    pub motion: LocalPoses,
    /// Frames of `motion`: the walk is [0, walk_frames), the reach eases in over
    /// [walk_frames, hold_from), holds over [hold_from, hold_to), then eases back if asked.
    pub walk_frames: usize,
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
    let (dx, dz) = (target.x - from.0, target.z - from.1);
    let distance = dx.hypot(dz);
    let need = standoff + 0.5;
    if distance < need {
        return Err(ReachError::TooClose { distance, need });
    }
    let k = (distance - standoff) / distance;
    Ok(FloorPath::new(&[from, (from.0 + dx * k, from.1 + dz * k)])?)
}

/// How long the head takes to turn to the target, and how much sooner than the hand it sets
/// off (s): people look at what they reach for first.
pub const GAZE_S: f64 = 0.4;
pub const GAZE_LEAD_S: f64 = 0.15;
/// The most the neck turns the head (radians).
const GAZE_MAX: f64 = 70.0 * std::f64::consts::PI / 180.0;

/// The floor direction a walk's root was last going (over its last half metre or so), as a 3D
/// unit vector; +z for a root that never moved.
fn travel_direction(root: &[DVec3]) -> DVec3 {
    let last = *root.last().expect("a frame");
    for p in root.iter().rev() {
        let d = DVec3::new(last.x - p.x, 0.0, last.z - p.z);
        if d.length() > 0.3 {
            return d.normalize();
        }
    }
    DVec3::Z
}

/// The neck bones' dof angles that turn the head from facing `facing` (the walk's heading)
/// toward `target`, spread evenly over lowerneck, upperneck and head, within their limits:
/// (bone, angles in `base`, angles to turn to). `reached`: the frame's locals with the reach
/// applied (the spine's bend moves the head too); `before` and `poses`: the two frames' world
/// poses. Empty on a skeleton without those bones.
fn gaze(
    skeleton: &Skeleton,
    (base, before): (&[glam::DQuat], &Poses),
    (reached, poses): (&[glam::DQuat], &Poses),
    facing: DVec3,
    target: DVec3,
) -> Vec<(usize, Vec<f64>, Vec<f64>)> {
    let bones: Vec<usize> = ["lowerneck", "upperneck", "head"]
        .iter()
        .filter_map(|n| skeleton.joint_index(n).map(|j| j - 1))
        .collect();
    if bones.len() != 3 {
        return Vec::new();
    }
    let at = |j: usize| poses.position(0, j).as_dvec3();
    // The head faced the walk's heading; the reach's spine has turned it since.
    let head = bones[2] + 1;
    let facing =
        (poses.rotations[head].as_dquat() * before.rotations[head].as_dquat().inverse()) * facing;
    let (neck_top, head_top) = (at(bones[1] + 1), at(bones[2] + 1));
    let eye = neck_top + 0.5 * (head_top - neck_top);
    let Some(look) = (target - eye).try_normalize() else {
        return Vec::new();
    };
    let turn = glam::DQuat::from_rotation_arc(facing, look);
    let (axis, angle) = turn.to_axis_angle();
    let turn = glam::DQuat::from_axis_angle(axis, angle.min(GAZE_MAX));
    let step = glam::DQuat::IDENTITY.slerp(turn, 1.0 / 3.0);
    bones
        .into_iter()
        .map(|bone| {
            let b = &skeleton.bones[bone];
            let parent = poses.rotations[b.parent].as_dquat();
            let local = (parent.inverse() * step * parent * reached[bone + 1]).normalize();
            let to: Vec<f64> = b
                .dof_angles(local)
                .into_iter()
                .zip(&b.limits)
                .map(|(a, &(lo, hi))| a.clamp(lo, hi))
                .collect();
            (bone, b.dof_angles(base[bone + 1]), to)
        })
        .collect()
}

/// Dof angles `w` of the way from `a0` to `a1`, dof by dof.
fn blend_angles(a0: &[f64], a1: &[f64], w: f64) -> Vec<f64> {
    a0.iter()
        .zip(a1)
        .map(|(x0, x1)| x0 + (x1 - x0) * w)
        .collect()
}

/// The minimum-jerk profile of a point-to-point movement (Flash & Hogan 1985): the share of the
/// way covered at time share s.
fn minimum_jerk(s: f64) -> f64 {
    let s = s.clamp(0.0, 1.0);
    s * s * s * (10.0 - 15.0 * s + 6.0 * s * s)
}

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
    let path = match path {
        Some(p) => p.clone(),
        None => direct_approach(p.from, target, p.standoff_m)?,
    };
    let goal = ReachGoal::new(skeleton, analysis, mg, pg, target, p)?;
    let reach_m = goal.reach.clone();
    let mut walk = plan::plan_with(pg, reach, &path, &p.plan, Some(&goal), obs)?;
    let mut notes = walk.notes.clone();
    let mut candidates = std::mem::take(&mut lock(&goal.candidates).0);
    let mut tried = goal.tried.load(Relaxed);
    let mut inside = goal.inside.load(Relaxed);
    let mut motion = plan::synthesize(analysis, mg, pg, &walk);
    let t_ik = obs.now_ms();
    // The placement: the searched walk's last frame, or (none found) the slowest frame of a
    // plain walk along the path where FABRIK converges.
    let mut best: Option<(f64, usize, ReachSolution)> = None;
    if walk.reached_goal && motion.frames > 0 {
        let at = motion.frames - 1;
        for &side in p.hand.sides() {
            let s = ik::solve_reach(skeleton, &motion, at, target, side, &p.ik)?;
            tried += 1;
            candidates.push(Candidate::of(Some(at), motion.root[at], &s));
            if s.status.is_success() && best.as_ref().is_none_or(|b| s.error_m < b.2.error_m) {
                best = Some((0.0, at, s));
            }
        }
    }
    if best.is_none() {
        // (The search's own notes are about the walk it gives up.)
        notes = vec![if walk.reached_goal {
            "FABRIK did not converge again on the synthesized walk's last frame: the hand \
             reaches on the move"
                .to_string()
        } else if goal.stand > 0.0 {
            format!(
                "the search found no placement where the body stands and FABRIK converges \
                 ({tried} tried): the walk follows the path and the hand reaches on the move"
            )
        } else {
            format!(
                "the search found no placement where FABRIK converges ({tried} tried): the \
                 walk follows the path and every frame of it within reach is tried"
            )
        }];
        walk = plan::plan_with(pg, reach, &path, &p.plan, None, obs)?;
        notes.extend(walk.notes.iter().cloned());
        motion = plan::synthesize(analysis, mg, pg, &walk);
        for &side in p.hand.sides() {
            let reach = reach_of(&reach_m, side);
            for k in 0..motion.frames {
                let root = motion.root[k];
                if root.distance(target) > reach {
                    continue;
                }
                if inside_body(root, target) {
                    inside += 1;
                    continue;
                }
                let s = ik::solve_reach(skeleton, &motion, k, target, side, &p.ik)?;
                tried += 1;
                candidates.push(Candidate::of(Some(k), root, &s));
                if !s.status.is_success() {
                    continue;
                }
                let prev = motion.root[k.saturating_sub(1)];
                let speed = (root.x - prev.x).hypot(root.z - prev.z);
                let better = match &best {
                    None => true,
                    Some((bs, bk, b)) => {
                        (speed, k).partial_cmp(&(*bs, *bk)) == Some(std::cmp::Ordering::Less)
                            || (k == *bk && s.error_m < b.error_m)
                    }
                };
                if better {
                    best = Some((speed, k, s));
                }
            }
        }
    }
    let ik_ms = obs.now_ms() - t_ik;
    let Some((_, at, solution)) = best else {
        let (result, message) = if candidates.is_empty() && inside > 0 {
            (
                ReachResult::Failed,
                format!(
                    "the target is inside the body wherever the walk brings it within reach \
                     (within {BODY_RADIUS_M:.2} m of the hips' vertical axis, below the head): \
                     move it off the path's end"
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
            (
                ReachResult::Failed,
                format!(
                    "FABRIK failed at all {tried} placements within reach{}: best {:?} with the \
                     {:?} hand, {:.0} mm short",
                    if inside > 0 {
                        format!(" ({inside} more had the target inside the body)")
                    } else {
                        String::new()
                    },
                    c.status,
                    c.side,
                    c.error_m * 1000.0
                ),
            )
        };
        notes.push(message.clone());
        let walk_frames = motion.frames;
        return Ok(ReachPlan {
            result,
            walk,
            path,
            placement: None,
            solution: None,
            candidates,
            motion,
            walk_frames,
            hold_from: walk_frames,
            hold_to: walk_frames,
            reach_m,
            ik_ms,
            tried,
            message,
            notes,
        });
    };
    // The walk up to the placement, then the reach on that frame's body.
    let j = motion.joints;
    let fps = motion.fps;
    let walk_frames = at + 1;
    motion.frames = walk_frames;
    motion.root.truncate(walk_frames);
    motion.local.truncate(walk_frames * j);
    let base: Vec<_> = motion.local[at * j..(at + 1) * j].to_vec();
    let start: Vec<Vec<f64>> = solution
        .bones
        .iter()
        .map(|b| skeleton.bones[b.bone].dof_angles(base[b.bone + 1]))
        .collect();
    // The placement frame's world pose, as walked and as reached.
    let root_at = motion.root[at];
    let pose_of = |local: &[glam::DQuat]| {
        crate::fk::forward(
            skeleton,
            &LocalPoses {
                fps,
                frames: 1,
                joints: j,
                root: vec![root_at],
                local: local.to_vec(),
            },
        )
    };
    let walked = pose_of(&base);
    let hand_from = walked
        .position(0, solution.joints[solution.joints.len() - 1])
        .as_dvec3();
    let ease_s = p
        .ease_s
        .unwrap_or_else(|| reach_duration(hand_from.distance(solution.target)));
    let ease = ((ease_s * fps).round() as usize).max(1);
    let hold = (p.hold_s * fps).round() as usize;
    // The gaze leads: the head turns to the target over GAZE_S, the hand sets off GAZE_LEAD_S
    // after it.
    let facing = travel_direction(&motion.root[..=at]);
    let mut reached = base.clone();
    for b in &solution.bones {
        reached[b.bone + 1] = b.local;
    }
    let neck = gaze(
        skeleton,
        (&base, &walked),
        (&reached, &pose_of(&reached)),
        facing,
        solution.target,
    );
    let gaze_frames = ((GAZE_S * fps).round() as usize).max(1);
    let lead = if neck.is_empty() {
        0
    } else {
        (GAZE_LEAD_S * fps).round() as usize
    };
    let push = |motion: &mut LocalPoses, w: f64, wg: f64| {
        let mut frame = base.clone();
        for (bone, a0, a1) in &neck {
            frame[bone + 1] = skeleton.bones[*bone].local_rotation(&blend_angles(a0, a1, wg));
        }
        for (b, a0) in solution.bones.iter().zip(&start) {
            frame[b.bone + 1] = if w >= 1.0 {
                b.local
            } else {
                skeleton.bones[b.bone].local_rotation(&blend_angles(a0, &b.amc, w))
            };
        }
        motion.local.extend(frame);
        motion.root.push(motion.root[at]);
        motion.frames += 1;
    };
    for i in 1..=lead + ease {
        let w = minimum_jerk(i.saturating_sub(lead) as f64 / ease as f64);
        push(&mut motion, w, minimum_jerk(i as f64 / gaze_frames as f64));
    }
    let hold_from = motion.frames - 1;
    for _ in 0..hold {
        push(&mut motion, 1.0, 1.0);
    }
    let hold_to = motion.frames;
    if p.give_back {
        for i in 1..=ease {
            let w = 1.0 - minimum_jerk(i as f64 / ease as f64);
            push(&mut motion, w, w);
        }
    }
    let message = format!(
        "reached with the {:?} hand at walk frame {at} ({:.2} s): {:.2} mm off after {} \
         iterations",
        solution.side,
        at as f64 / fps,
        solution.error_m * 1000.0,
        solution.iterations
    );
    Ok(ReachPlan {
        result: ReachResult::Reached,
        walk,
        path,
        placement: Some(at),
        solution: Some(solution),
        candidates,
        motion,
        walk_frames,
        hold_from,
        hold_to,
        reach_m,
        ik_ms,
        tried,
        message,
        notes,
    })
}
