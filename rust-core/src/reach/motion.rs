//! The whole-body motion of a reach: the timing of human reaching on a walk that stops, or
//! on one that walks on.
//!
//! Stopped (the body holds the placement frame):
//!
//! ```text
//! placement ─┬─ head and neck turn to the target (GAZE_S) ─────────┐
//!            └─ GAZE_LEAD_S ─┬─ hand, minimum jerk (reach_duration) ─┬─ hold ─┬─ give back
//!                            └─ the other arm settles by the side ───┘        │  (if asked)
//! ```
//!
//! On the move (no stop possible) the legs and root play the walk on throughout: the hand
//! comes to rest on the target at the contact frame on the same profile, in the world (FABRIK
//! at each frame toward the point that share of the way from where the walk's swing has the
//! hand), holds while FABRIK from each next frame still reaches with that shoulder facing the
//! target, lets go where the body has passed, and, if asked, goes back into the walk's swing
//! the same way.

use super::placement::{attempt, global_rotation, Attempt, Tried};
use super::{reach_duration, ReachParams, GAZE_LEAD_S, GAZE_S};
use crate::fk::{LocalPoses, Poses};
use crate::ik::{ArmChain, IkError, ReachSolution, Side, ARM_SHOULDER};
use crate::num::Det;
use crate::skeleton::Skeleton;
use glam::{DQuat, DVec3};

/// The most the neck turns the head (radians).
const GAZE_MAX: f64 = 70.0 * std::f64::consts::PI / 180.0;

/// The other arm hangs by the side: its upper arm within this angle (degrees) of straight
/// down, in the world (kept as it was if it already is: the library's standing pose), …
pub const RELAX_CONE_DEG: f64 = 10.0;
/// … with the elbow a little bent: its hinge angle (CMU's `radius rx`, positive bends it)
/// held between these (degrees).
pub const RELAX_ELBOW_DEG: (f64, f64) = (8.0, 25.0);

/// The frames of a reach's motion (see [`super::ReachPlan`]).
pub(super) struct Built {
    pub motion: LocalPoses,
    pub walk_frames: usize,
    pub reach_from: usize,
    pub hold_from: usize,
    pub hold_to: usize,
}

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

/// A bone's turn: (bone, dof angles from, dof angles to).
type Turn = (usize, Vec<f64>, Vec<f64>);

/// The neck bones' dof angles that turn the head from facing `facing` (the walk's heading)
/// toward `target`, spread evenly over the bones that turn the head ([`crate::roles::head`]:
/// lowerneck, upperneck and head in an ASF), within their limits: (bone, angles in `base`,
/// angles to turn to). `reached`: the frame's locals with the reach applied (the spine's bend
/// moves the head too); `before` and `poses`: the two frames' world poses. Empty on a
/// skeleton without a neck and a head.
fn gaze(
    skeleton: &Skeleton,
    (base, before): (&[DQuat], &Poses),
    (reached, poses): (&[DQuat], &Poses),
    facing: DVec3,
    target: DVec3,
) -> Vec<Turn> {
    let Some(joints) = crate::roles::head(skeleton).filter(|h| !h.is_empty()) else {
        return Vec::new();
    };
    let bones: Vec<usize> = joints.iter().map(|j| j - 1).collect();
    let at = |j: usize| poses.position(0, j).as_dvec3();
    // The head faced the walk's heading; the reach's spine has turned it since.
    let head = *joints.last().expect("a head bone");
    let facing =
        (poses.rotations[head].as_dquat() * before.rotations[head].as_dquat().inverse()) * facing;
    // The eyes: halfway along the head's bone.
    let (neck_top, head_top) = (at(skeleton.bones[head - 1].parent), at(head));
    let eye = neck_top + 0.5 * (head_top - neck_top);
    let Some(look) = (target - eye).try_normalize() else {
        return Vec::new();
    };
    let turn = DQuat::from_rotation_arc(facing, look);
    let (axis, angle) = turn.to_axis_angle();
    let turn = DQuat::from_axis_angle(axis, angle.min(GAZE_MAX));
    let step = DQuat::IDENTITY.slerp(turn, 1.0 / bones.len() as f64);
    bones
        .into_iter()
        .map(|bone| {
            let b = &skeleton.bones[bone];
            let parent = poses.rotations[b.parent].as_dquat();
            let local = (parent.inverse() * step * parent * reached[bone + 1]).normalize();
            let from = b.dof_angles(base[bone + 1]);
            let to = in_limits(b, &from, b.dof_angles(local));
            (bone, from, to)
        })
        .collect()
}

/// Dof angles `to`, each unwrapped to within half a turn of `near` and clamped to the bone's
/// limits (so interpolating from `near` never swings the long way round).
fn in_limits(b: &crate::skeleton::Bone, near: &[f64], to: Vec<f64>) -> Vec<f64> {
    use std::f64::consts::{PI, TAU};
    to.into_iter()
        .zip(near)
        .zip(&b.limits)
        .map(|((a, &n), &(lo, hi))| (n + (a - n + PI).rem_euclid(TAU) - PI).clamp(lo, hi))
        .collect()
}

/// The other arm hanging by the side on the reached frame: its humerus turned (by the
/// shortest arc, keeping its twist) so the upper arm points within [`RELAX_CONE_DEG`] of
/// straight down in the world, and its elbow bent within [`RELAX_ELBOW_DEG`]. `base`, `walked`:
/// the walk's frame (locals, world poses); `reached`: its locals with the reach applied (the
/// spine leant: an arm that kept its locals would swing out with the thorax). Empty on a
/// skeleton without that arm.
fn relaxed_arm(
    skeleton: &Skeleton,
    (base, walked): (&[DQuat], &Poses),
    reached: &[DQuat],
    side: Side,
) -> Vec<Turn> {
    let Ok(arm) = crate::roles::arm(skeleton, side) else {
        return Vec::new();
    };
    let (clavicle, humerus, radius) = (arm.clavicle - 1, arm.humerus - 1, arm.radius - 1);
    let hb = &skeleton.bones[humerus];
    let g = walked.rotations[humerus + 1].as_dquat();
    let dir = g * hb.direction.normalize();
    let down = DVec3::NEG_Y;
    let off = dir.angle_between(down);
    let cone = RELAX_CONE_DEG.to_radians();
    let hang = if off <= cone {
        dir
    } else {
        let axis = dir.cross(down).try_normalize().unwrap_or(DVec3::X);
        DQuat::from_axis_angle(axis, off - cone) * dir
    };
    let g = DQuat::from_rotation_arc(dir, hang) * g;
    let parent = global_rotation(skeleton, reached, clavicle + 1);
    let from = hb.dof_angles(base[humerus + 1]);
    let to = in_limits(hb, &from, hb.dof_angles(parent.inverse() * g));
    let rb = &skeleton.bones[radius];
    if rb.dofs.len() != 1 {
        // A BVH elbow turns about three axes: its bend is not one angle to clamp.
        return vec![(humerus, from, to)];
    }
    let elbow_from = rb.dof_angles(base[radius + 1]);
    let (lo, hi) = (
        RELAX_ELBOW_DEG.0.to_radians(),
        RELAX_ELBOW_DEG.1.to_radians(),
    );
    let elbow_to = elbow_from
        .iter()
        .zip(&rb.limits)
        .map(|(&a, &(l, h))| a.clamp(lo, hi).clamp(l, h))
        .collect();
    vec![(humerus, from, to), (radius, elbow_from, elbow_to)]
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
pub(super) fn minimum_jerk(s: f64) -> f64 {
    let s = s.clamp(0.0, 1.0);
    s * s * s * (10.0 - 15.0 * s + 6.0 * s * s)
}

/// How softly the hand's way on the move is held within the arm's reach (m): distances
/// from the shoulder up to this much short of the sphere are kept.
const KNEE_M: f64 = 0.1;

/// A distance `d` eased onto at most `r`: kept up to `r` − [`KNEE_M`], beyond it approaching
/// `r` exponentially (continuous with its first derivative, so a hand held by it moves
/// without a jolt).
fn soft_clamp(d: f64, r: f64) -> f64 {
    let knee = r - KNEE_M;
    if d <= knee {
        d
    } else {
        r - KNEE_M * (-(d - knee) / KNEE_M).dexp()
    }
}

/// One frame's world poses.
fn pose_of(skeleton: &Skeleton, fps: f64, root: DVec3, local: &[DQuat]) -> Poses {
    crate::fk::forward(
        skeleton,
        &LocalPoses {
            fps,
            frames: 1,
            joints: local.len(),
            root: vec![root],
            local: local.to_vec(),
        },
    )
}

/// Sets each turn's bone `w` of the way in `frame`.
fn turn(skeleton: &Skeleton, frame: &mut [DQuat], turns: &[Turn], w: f64) {
    for (bone, a0, a1) in turns {
        frame[bone + 1] = skeleton.bones[*bone].local_rotation(&blend_angles(a0, a1, w));
    }
    skeleton.share_rotations(frame, turns.iter().map(|t| t.0));
}

/// The chain's bones `w` of the way from `frame`'s angles to the solution's.
fn toward(skeleton: &Skeleton, frame: &mut [DQuat], s: &ReachSolution, w: f64) {
    for b in &s.bones {
        frame[b.bone + 1] = if w >= 1.0 {
            b.local
        } else {
            let bone = &skeleton.bones[b.bone];
            bone.local_rotation(&blend_angles(
                &bone.dof_angles(frame[b.bone + 1]),
                &b.amc,
                w,
            ))
        };
    }
    skeleton.share_rotations(frame, s.bones.iter().map(|b| b.bone));
}

/// The reach on a body that has stopped: `motion` is the walk up to and including the
/// placement frame `at`; the body holds that frame while the head turns, the hand reaches,
/// holds and (if asked) gives back, and the other arm settles by the side.
pub(super) fn stopped(
    skeleton: &Skeleton,
    mut motion: LocalPoses,
    at: usize,
    solution: &ReachSolution,
    p: &ReachParams,
) -> Built {
    let j = motion.joints;
    let fps = motion.fps;
    let walk_frames = at + 1;
    motion.frames = walk_frames;
    motion.root.truncate(walk_frames);
    motion.local.truncate(walk_frames * j);
    let root = motion.root[at];
    let base: Vec<DQuat> = motion.local[at * j..(at + 1) * j].to_vec();
    let walked = pose_of(skeleton, fps, root, &base);
    let hand_from = walked
        .position(0, solution.joints[solution.joints.len() - 1])
        .as_dvec3();
    let ease_s = p
        .ease_s
        .unwrap_or_else(|| reach_duration(hand_from.distance(solution.target)));
    let ease = ((ease_s * fps).round() as usize).max(1);
    let hold = (p.hold_s * fps).round() as usize;
    let mut reached = base.clone();
    for b in &solution.bones {
        reached[b.bone + 1] = b.local;
    }
    skeleton.share_rotations(&mut reached, solution.bones.iter().map(|b| b.bone));
    let facing = travel_direction(&motion.root[..=at]);
    let neck = gaze(
        skeleton,
        (&base, &walked),
        (&reached, &pose_of(skeleton, fps, root, &reached)),
        facing,
        solution.target,
    );
    let other = match solution.side {
        Side::Left => Side::Right,
        Side::Right => Side::Left,
    };
    let arm = relaxed_arm(skeleton, (&base, &walked), &reached, other);
    let gaze_frames = ((GAZE_S * fps).round() as usize).max(1);
    let lead = if neck.is_empty() {
        0
    } else {
        (GAZE_LEAD_S * fps).round() as usize
    };
    let push = |motion: &mut LocalPoses, w: f64, wg: f64| {
        let mut frame = base.clone();
        turn(skeleton, &mut frame, &neck, wg);
        turn(skeleton, &mut frame, &arm, w);
        toward(skeleton, &mut frame, solution, w);
        motion.local.extend(frame);
        motion.root.push(root);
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
    Built {
        motion,
        walk_frames,
        reach_from: walk_frames,
        hold_from,
        hold_to,
    }
}

/// The reach on a walk that goes on: `walk` is the whole walk (the legs and root play it
/// throughout), `first` the hand that reaches from its frame `at` (the contact). The hand
/// moves in the world on the minimum-jerk profile, from where the walk's swing has it at
/// each frame to the target (FABRIK at each frame toward the point that share of the way),
/// so it comes to rest on the target as the body walks on; it holds while FABRIK from each
/// next frame still reaches with that shoulder facing the target, then lets go (and, if
/// asked, goes back into the walk's swing the same way). Returns the motion (cut where the
/// reach ends) and the last solution the hand held.
pub(super) fn on_the_move(
    skeleton: &Skeleton,
    mut walk: LocalPoses,
    at: usize,
    first: Attempt,
    p: &ReachParams,
) -> Result<(Built, ReachSolution), IkError> {
    let j = walk.joints;
    let fps = walk.fps;
    let side = first.solution.side;
    let target = first.solution.target;
    let hand = first.solution.joints[first.solution.joints.len() - 1];
    let frame_of = |walk: &LocalPoses, f: usize| walk.local[f * j..(f + 1) * j].to_vec();
    let walked =
        |walk: &LocalPoses, f: usize| pose_of(skeleton, fps, walk.root[f], &frame_of(walk, f));
    let hand_at = |walk: &LocalPoses, f: usize| walked(walk, f).position(0, hand).as_dvec3();
    // The duration by the hand's way in the world: from where the walk has it when it sets
    // off (which depends on the duration: twice round).
    let mut ease_s = p.ease_s.unwrap_or(0.0);
    if p.ease_s.is_none() {
        for _ in 0..2 {
            let from = at.saturating_sub((ease_s * fps).round() as usize);
            ease_s = reach_duration(hand_at(&walk, from).distance(target));
        }
    }
    let ease = ((ease_s * fps).round() as usize).max(1);
    let hold = (p.hold_s * fps).round() as usize;
    let has_neck = crate::roles::head(skeleton).is_some_and(|h| !h.is_empty());
    let lead = if has_neck {
        (GAZE_LEAD_S * fps).round() as usize
    } else {
        0
    };
    let gaze_frames = ((GAZE_S * fps).round() as usize).max(1);
    let ease_from = at.saturating_sub(ease);
    let reach_from = ease_from.saturating_sub(lead);
    // The hold: FABRIK at each next frame, while that shoulder faces the target and reaches.
    let mut held = vec![first.solution];
    while held.len() <= hold && at + held.len() < walk.frames {
        let f = at + held.len();
        match attempt(skeleton, &walk, f, target, side, &p.ik)? {
            Tried::Solved(a) if a.accepted => held.push(a.solution),
            _ => break,
        }
    }
    let hold_to = at + held.len();
    let back = if p.give_back { ease } else { 0 };
    let end = (hold_to + back).min(walk.frames);
    let last = held.last().expect("a solution").clone();
    // The hand's way there and back: FABRIK at each frame toward the point `w` of the way
    // from the walk's hand to the target.
    // While the body is still far, that point can be out of the arm's reach: its distance
    // from the shoulder is eased onto a sphere the arm reaches (and the contact needed:
    // `soft_clamp`, smooth, so the hand stretches toward the target ahead of the body and
    // then settles on it, instead of FABRIK failing frame by frame).
    let radius = {
        let chain = ArmChain::from_pose(skeleton, &walk, at, side)?;
        let contact = chain.start_positions()[ARM_SHOULDER].distance(target);
        (0.98 * chain.arm_reach()).max(contact + KNEE_M)
    };
    let toward_share = |walk: &LocalPoses, f: usize, w: f64| -> Result<ReachSolution, IkError> {
        let from = hand_at(walk, f);
        let mut chain = ArmChain::from_pose(skeleton, walk, f, side)?;
        let shoulder = chain.start_positions()[ARM_SHOULDER];
        let goal = from + w * (target - from);
        let d = goal.distance(shoulder);
        let goal = if d > 1e-9 {
            shoulder + soft_clamp(d, radius) / d * (goal - shoulder)
        } else {
            goal
        };
        let outcome = chain.solve(goal, &p.ik);
        Ok(crate::ik::solution(skeleton, &chain, outcome, goal))
    };
    let mut frames = Vec::with_capacity(end - reach_from);
    for f in reach_from..end {
        let base = frame_of(&walk, f);
        let mut frame = base.clone();
        let wg = if f < at {
            minimum_jerk((f - reach_from + 1) as f64 / gaze_frames as f64)
        } else if f < hold_to {
            1.0
        } else {
            1.0 - minimum_jerk((f - hold_to + 1) as f64 / ease as f64)
        };
        let s = if f < ease_from {
            None
        } else if f < at {
            let w = minimum_jerk((f - ease_from) as f64 / (at - ease_from) as f64);
            Some(toward_share(&walk, f, w)?)
        } else if f < hold_to {
            Some(held[f - at].clone())
        } else {
            Some(toward_share(&walk, f, wg)?)
        };
        if let Some(s) = &s {
            s.apply_to_frame(&mut frame);
            skeleton.share_rotations(&mut frame, s.bones.iter().map(|b| b.bone));
        }
        if has_neck {
            let root = walk.root[f];
            let before = pose_of(skeleton, fps, root, &base);
            let after = pose_of(skeleton, fps, root, &frame);
            let facing = travel_direction(&walk.root[..=f]);
            let reached = frame.clone();
            let neck = gaze(
                skeleton,
                (&base, &before),
                (&reached, &after),
                facing,
                target,
            );
            turn(skeleton, &mut frame, &neck, wg);
        }
        frames.push(frame);
    }
    for (k, frame) in frames.into_iter().enumerate() {
        let f = reach_from + k;
        walk.local[f * j..(f + 1) * j].copy_from_slice(&frame);
    }
    walk.frames = end;
    walk.root.truncate(end);
    walk.local.truncate(end * j);
    Ok((
        Built {
            motion: walk,
            walk_frames: at + 1,
            reach_from,
            hold_from: at,
            hold_to,
        },
        last,
    ))
}
