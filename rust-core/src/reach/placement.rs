//! What makes a placement one a person would reach from: the reaching shoulder faces the
//! target, the hand is the one on the target's side, and the reach leans no more than
//! [`LEAN_MAX_DEG`].
//!
//! ```text
//!              target ◎
//!                    ╲  ≤ FACING_MAX_DEG from the facing, seen from the shoulder
//!        facing ▲     ╲
//!               │      ╲
//!     left  ● ──■── ● right shoulder        (a hand reaches across the midline ■
//!     shoulder  root                          by at most MIDLINE_M)
//! ```

use super::Hand;
use crate::fk::LocalPoses;
use crate::ik::{self, ArmChain, IkError, IkOptions, ReachSolution, Side, ARM_SHOULDER};
use crate::num::Det;
use crate::skeleton::Skeleton;
use glam::{DQuat, DVec3};

/// A placement is refused when the reach there turns the thorax more than this from the
/// walk's pose (degrees): the walk goes on, nearer. Standing reaches a little beyond arm's
/// length bring in the trunk by up to some 30° of flexion; a person who would have to lean
/// further steps closer instead. (With FABRIK's bend uncapped in total, the three spine bones
/// at 15° a dof turned the thorax 66° for a target at table height.)
pub const LEAN_MAX_DEG: f64 = 30.0;
/// The reaching shoulder faces the target: seen from that shoulder, the target's floor
/// direction is within this angle (degrees) of the body's facing.
pub const FACING_MAX_DEG: f64 = 45.0;
/// A hand reaches across the body's midline by at most this (m, on the floor).
pub const MIDLINE_M: f64 = 0.05;
/// The target is at least this far in front of the reaching shoulder (m, on the floor,
/// along the facing): a body that has walked up beside its target (or past it) would reach
/// back with a folded arm.
pub const AHEAD_MIN_M: f64 = 0.2;

/// The body's facing on the floor (unit, y = 0) for a root rotation: its forward axis (+z).
pub fn facing_of(root_rotation: DQuat) -> DVec3 {
    let h = crate::plan::heading_of(root_rotation);
    DVec3::new(h.dsin(), 0.0, h.dcos())
}

/// How far `target` lies to the body's left (m, negative: to its right) of a root at `root`
/// facing `facing` (+x is the left of a body facing +z).
pub fn lateral_of(root: DVec3, facing: DVec3, target: DVec3) -> f64 {
    DVec3::Y.cross(facing).dot(target - root)
}

/// The hands to try at a placement, the one on the target's side first.
pub(super) fn sides_for(hand: Hand, root: DVec3, facing: DVec3, target: DVec3) -> &'static [Side] {
    match hand {
        Hand::Left => &[Side::Left],
        Hand::Right => &[Side::Right],
        Hand::Auto if lateral_of(root, facing, target) >= 0.0 => &[Side::Left, Side::Right],
        Hand::Auto => &[Side::Right, Side::Left],
    }
}

/// The angle (degrees) between the body's facing and the target's floor direction seen from
/// the shoulder (0 for a target straight above it).
pub fn shoulder_angle_deg(shoulder: DVec3, facing: DVec3, target: DVec3) -> f64 {
    let v = DVec3::new(target.x - shoulder.x, 0.0, target.z - shoulder.z);
    if v.length() < 1e-9 {
        0.0
    } else {
        facing.angle_between(v).to_degrees()
    }
}

/// Whether the `side` hand of a body at `root` facing `facing`, that shoulder at `shoulder`,
/// may reach `target`: the target in front of the shoulder (at least [`AHEAD_MIN_M`] ahead,
/// within [`FACING_MAX_DEG`]) and not across the midline (by more than [`MIDLINE_M`]).
pub fn shoulder_faces(
    side: Side,
    root: DVec3,
    shoulder: DVec3,
    facing: DVec3,
    target: DVec3,
) -> bool {
    let lateral = lateral_of(root, facing, target);
    let across = match side {
        Side::Left => -lateral,
        Side::Right => lateral,
    };
    across <= MIDLINE_M
        && facing.dot(target - shoulder) >= AHEAD_MIN_M
        && shoulder_angle_deg(shoulder, facing, target) <= FACING_MAX_DEG
}

/// The world rotation of joint `joint` for one frame's local rotations.
pub(super) fn global_rotation(skeleton: &Skeleton, locals: &[DQuat], joint: usize) -> DQuat {
    let mut q = locals[joint];
    let mut j = joint;
    while j > 0 {
        j = skeleton.bones[j - 1].parent;
        q = locals[j] * q;
    }
    q.normalize()
}

/// How far (degrees) a reach turns the spine's top (the thorax) from the pose `base` (one
/// frame's local rotations) it was solved from.
pub fn lean_deg(skeleton: &Skeleton, base: &[DQuat], s: &ReachSolution) -> f64 {
    // The spine's bones are the solution's first three; the thorax is the third.
    let top = &s.bones[2];
    let before = global_rotation(skeleton, base, top.bone + 1);
    (top.global * before.inverse())
        .to_axis_angle()
        .1
        .to_degrees()
}

/// A hand tried at a placement whose shoulder faces the target.
#[derive(Debug, Clone)]
pub(super) struct Attempt {
    pub solution: ReachSolution,
    /// How far the reach turns the thorax from the placement's pose (degrees).
    pub lean_deg: f64,
    /// Converged, leaning at most [`LEAN_MAX_DEG`].
    pub accepted: bool,
}

/// What trying a hand at a placement gave.
#[derive(Debug, Clone)]
pub(super) enum Tried {
    /// The shoulder does not face the target (nothing solved).
    NotFacing,
    /// The target is farther from the shoulder than the arm reaches with the most the spine
    /// may lean (nothing solved).
    TooFar,
    Solved(Box<Attempt>),
}

/// How far (m) the shoulder can move when the spine leans [`LEAN_MAX_DEG`] and the clavicle
/// turns `clavicle_cap_deg` a dof: each spine joint turns a third of the lean (the solver
/// bends the spine as one), moving the shoulder by at most its distance from that joint
/// times the angle; the clavicle by at most its length times its turn.
fn shoulder_travel(chain: &ArmChain, clavicle_cap_deg: f64) -> f64 {
    let p = chain.start_positions();
    let shoulder = p[ARM_SHOULDER];
    let per_joint = (LEAN_MAX_DEG / 3.0).to_radians();
    let spine: f64 = p[..3].iter().map(|q| q.distance(shoulder)).sum();
    spine * per_joint + chain.clavicle_length() * (clavicle_cap_deg * 2f64.sqrt()).to_radians()
}

/// Tries the `side` hand at frame `frame` of `poses` (FABRIK from the chain as it is there).
pub(super) fn attempt(
    skeleton: &Skeleton,
    poses: &LocalPoses,
    frame: usize,
    target: DVec3,
    side: Side,
    options: &IkOptions,
) -> Result<Tried, IkError> {
    let j = poses.joints;
    let base = &poses.local[frame * j..(frame + 1) * j];
    let root = poses.root[frame];
    let facing = facing_of(base[0]);
    let mut chain = ArmChain::from_pose(skeleton, poses, frame, side)?;
    let shoulder = chain.start_positions()[ARM_SHOULDER];
    if !shoulder_faces(side, root, shoulder, facing, target) {
        return Ok(Tried::NotFacing);
    }
    if shoulder.distance(target)
        > chain.arm_reach() + shoulder_travel(&chain, options.clavicle_cap_deg)
    {
        return Ok(Tried::TooFar);
    }
    let outcome = chain.solve(target, options);
    let solution = ik::solution(skeleton, &chain, outcome, target);
    let lean = lean_deg(skeleton, base, &solution);
    Ok(Tried::Solved(Box::new(Attempt {
        accepted: solution.status.is_success() && lean <= LEAN_MAX_DEG,
        lean_deg: lean,
        solution,
    })))
}
