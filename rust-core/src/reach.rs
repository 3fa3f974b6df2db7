//! The manipulation planner's coordination with the locomotion planner (the paper's §4.2):
//! walk, then reach.
//!
//! 1. The approach: along the user's floor path if there is one, else a straight path from
//!    the start toward the target's floor point that ends `standoff_m` short of it.
//! 2. The locomotion planner ([`crate::plan`]) plans the walk along it.
//! 3. Every frame of the walk that puts the arm chain's root (the skeleton root) within the
//!    chain's length Σd of the target is a candidate placement, for each hand asked for. FABRIK
//!    ([`crate::ik`]) is tried at each; a failure lets the next candidate be tried. Of the
//!    placements where it converges, the slowest moment (the root's floor speed) is taken, the
//!    earliest on a tie, so the walk stops where the library lets it slow or stop; `auto`
//!    takes the hand with the smaller error there.
//! 4. The whole-body motion: the walk up to the placement, then the body holds that frame while
//!    the chain's AMC angles ease (smoothstep) from the walk's to the solution's over `ease_s`,
//!    hold for `hold_s`, and, if asked, ease back. Angles are interpolated dof by dof, so every
//!    frame stays inside the ASF's box limits wherever both ends are.
//!
//! The search is not re-entered for each candidate: the candidates are the frames of the walk
//! the branch and bound chose, tried in walk order.

use crate::fk::LocalPoses;
use crate::graph::{Analysis, MotionGraph, Observer};
use crate::ik::{self, ArmChain, IkError, IkOptions, ReachSolution, ReachStatus, Side};
use crate::plan::{self, FloorPath, Plan, PlanError, PlanGraph, PlanParams};
use crate::skeleton::{compose, decompose, Skeleton};
use glam::DVec3;
use serde::Serialize;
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
    /// Ease-in (and ease-out) time of the reach (s).
    pub ease_s: f64,
    /// How long the hand holds the target (s).
    pub hold_s: f64,
    /// Ease the arm back to the walk's pose at the end.
    pub give_back: bool,
}

impl Default for ReachParams {
    fn default() -> Self {
        ReachParams {
            plan: PlanParams::default(),
            ik: IkOptions::default(),
            hand: Hand::Auto,
            from: (0.0, 0.0),
            standoff_m: 0.45,
            ease_s: 0.7,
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
    /// Frame of the walk.
    pub frame: usize,
    pub side: Side,
    /// The chain root's world position there.
    pub root: [f64; 3],
    pub status: ReachStatus,
    pub error_m: f64,
    pub iterations: usize,
}

/// How the reach ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum ReachResult {
    /// FABRIK converged at a placement; the motion ends with the hand on the target.
    Reached,
    /// No frame of the walk brings the chain root within reach of the target.
    OutOfReach,
    /// Placements were within reach but FABRIK failed at all of them (limits, or a target
    /// inside the body).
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
    /// Time spent placing the hand (all FABRIK solves), ms.
    pub ik_ms: f64,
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

fn smoothstep(x: f64) -> f64 {
    let x = x.clamp(0.0, 1.0);
    x * x * (3.0 - 2.0 * x)
}

/// Plans a walk along `path` (or a direct approach) and a reach of the target at the end of it.
/// `pg` is the search's view of `mg` ([`PlanGraph::new`], or a thinned one).
#[allow(clippy::too_many_arguments)]
pub fn plan_reach(
    skeleton: &Skeleton,
    analysis: &Analysis,
    mg: &MotionGraph,
    pg: &PlanGraph,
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
    for (name, v, hi) in [("ease", p.ease_s, 5.0), ("hold", p.hold_s, 30.0)] {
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
    let walk = plan::plan(pg, &path, &p.plan, obs)?;
    let mut motion = plan::synthesize(analysis, mg, pg, &walk);
    let t_ik = obs.now_ms();
    let mut candidates = Vec::new();
    let mut reach_m = Vec::new();
    let mut best: Option<(f64, usize, ReachSolution)> = None;
    for &side in p.hand.sides() {
        let reach = ArmChain::from_pose(skeleton, &motion, 0, side)?.reach();
        reach_m.push((side, reach));
        for k in 0..motion.frames {
            let root = motion.root[k];
            if root.distance(target) > reach {
                continue;
            }
            let s = ik::solve_reach(skeleton, &motion, k, target, side, &p.ik)?;
            candidates.push(Candidate {
                frame: k,
                side,
                root: root.to_array(),
                status: s.status,
                error_m: s.error_m,
                iterations: s.iterations,
            });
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
    let ik_ms = obs.now_ms() - t_ik;
    candidates.sort_by_key(|c| (c.frame, c.side == Side::Right));
    let mut notes = walk.notes.clone();
    let Some((_, at, solution)) = best else {
        let (result, message) =
            if candidates.is_empty() {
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
                let inside = target.distance(DVec3::from_array(c.root)) < 0.25;
                (
                    ReachResult::Failed,
                    format!(
                    "FABRIK failed at all {} placements within reach{}: best {:?} with the {:?} \
                     hand at frame {}, {:.0} mm short",
                    candidates.len(),
                    if inside { " (the target is inside the body)" } else { "" },
                    c.status,
                    c.side,
                    c.frame,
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
        .map(|b| {
            let bone = &skeleton.bones[b.bone];
            let c = bone.axis_rotation;
            decompose(c.inverse() * base[b.bone + 1] * c, &bone.dofs)
        })
        .collect();
    let ease = ((p.ease_s * fps).round() as usize).max(1);
    let hold = (p.hold_s * fps).round() as usize;
    let push = |motion: &mut LocalPoses, w: f64| {
        let mut frame = base.clone();
        for (b, a0) in solution.bones.iter().zip(&start) {
            let bone = &skeleton.bones[b.bone];
            let vals: Vec<f64> = a0
                .iter()
                .zip(&b.amc)
                .map(|(x0, x1)| x0 + (x1 - x0) * w)
                .collect();
            let m = compose(bone.dofs.iter().copied().zip(vals.iter().copied()));
            frame[b.bone + 1] = if w >= 1.0 {
                b.local
            } else {
                bone.axis_rotation * m * bone.axis_rotation.inverse()
            };
        }
        motion.local.extend(frame);
        motion.root.push(motion.root[at]);
        motion.frames += 1;
    };
    for i in 1..=ease {
        push(&mut motion, smoothstep(i as f64 / ease as f64));
    }
    let hold_from = motion.frames - 1;
    for _ in 0..hold {
        push(&mut motion, 1.0);
    }
    let hold_to = motion.frames;
    if p.give_back {
        for i in 1..=ease {
            push(&mut motion, 1.0 - smoothstep(i as f64 / ease as f64));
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
        message,
        notes,
    })
}
