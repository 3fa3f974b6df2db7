//! One leg of one frame, solved in closed form: the knee bends about its hinge until the ankle is
//! as far from the hip as the target, then the thigh turns the ankle onto the target, and the
//! foot takes the world rotation asked of it.
//!
//! With u = knee − hip, v = ankle − knee and a the hinge (unit, world), turning the shank by φ
//! about a moves the ankle to knee + v∥ + cos φ·v⊥ + sin φ·(a × v⊥), so its squared distance
//! to the hip is |u|² + |v|² + 2u·v∥ + 2 cos φ (u·v⊥) + 2 sin φ (u·(a × v⊥)): setting it to d²
//! is α cos φ + β sin φ = γ, whose two roots are atan2(β, α) ± acos(γ / √(α² + β²)); the one
//! nearer the current knee is taken. The thigh then turns by the shortest arc that takes the new
//! hip→ankle direction onto hip→target, which keeps the knee's swivel; the foot is given its
//! world rotation.
//!
//! Every changed dof stays inside the bone's ASF limits, or (where the source is already
//! outside them) no further outside than the source.

use crate::num::Det;
use crate::skeleton::{Bone, Channel, Skeleton};
use glam::{DQuat, DVec3};

/// The joints of one leg: the femur, tibia and foot bones' joint indices (each bone's end).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Leg {
    pub femur: usize,
    pub tibia: usize,
    pub foot: usize,
}

/// The rotation asked of a foot: its world rotation, or partly its local one (the ankle's
/// angle as in the source) where that matters more than where the foot points.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FootAim {
    /// The world rotation to keep.
    pub world: DQuat,
    /// How much (0 … 1) the foot keeps its local rotation instead: 0 on the floor, where the
    /// foot must lie as it did; in the air the ankle's own motion reads better than the
    /// foot's heading, and keeping the world rotation there turns the ankle with every
    /// change made to the shank.
    pub local_share: f64,
}

impl FootAim {
    /// Keep the world rotation `q`.
    pub fn world(q: DQuat) -> FootAim {
        FootAim {
            world: q,
            local_share: 0.0,
        }
    }
}

/// What one leg of one frame is solved for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegGoal {
    /// Where the ankle should be.
    pub ankle: DVec3,
    pub foot: FootAim,
    /// The leg in the frame before, if it was solved.
    pub before: Option<Before>,
}

impl LegGoal {
    /// The ankle at `ankle`, the foot at world rotation `foot`, nothing solved before.
    pub fn new(ankle: DVec3, foot: DQuat) -> LegGoal {
        LegGoal {
            ankle,
            foot: FootAim::world(foot),
            before: None,
        }
    }
}

/// The leg as solved in the frame before, which the solve stays near. Solved frame by frame
/// on its own, a leg can flip between two nearly equal fits from one frame to the next: the
/// twist that best turns the foot from one end of its range to the other (where the foot's
/// dofs cannot hold its rotation; the thigh turned 40° in a frame), and the knee from bent to
/// overstretched where the source passes through straight (30° in a frame).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Before {
    /// The twist found then ([`LegFit::twist`]).
    pub twist: f64,
    /// The most the twist may change by now (radians).
    pub twist_step: f64,
    /// The tibia's local rotation then.
    pub tibia: DQuat,
}

/// What solving one leg did.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct LegFit {
    /// The target was beyond the straightened leg (the knee's limit or full extension).
    pub short: bool,
    /// A dof was held at its limit.
    pub limited: bool,
    /// The leg's turn about its hip → ankle line that best gives the foot its world rotation
    /// (radians; the one applied is less where the foot keeps its local rotation).
    pub twist: f64,
}

impl Leg {
    /// Solves the leg of one frame in place: `local` the frame's local rotations, `g` and `p`
    /// its world rotations and joint points (as [`crate::fk::world_frame`] gives them, not
    /// updated), `target` where the ankle should be and `foot` the foot's rotation.
    pub fn solve(
        &self,
        s: &Skeleton,
        local: &mut [DQuat],
        g: &[DQuat],
        p: &[DVec3],
        goal: &LegGoal,
    ) -> LegFit {
        let (target, foot_aim, before) = (goal.ankle, goal.foot, goal.before.as_ref());
        let femur = &s.bones[self.femur - 1];
        let tibia = &s.bones[self.tibia - 1];
        let foot = &s.bones[self.foot - 1];
        let hip = p[femur.parent];
        let (knee, ankle) = (p[self.femur], p[self.tibia]);
        let (u, v) = (knee - hip, ankle - knee);
        let mut fit = LegFit::default();
        // The knee: its hinge, and the turn φ about it.
        let hinge = match hinge_axis(tibia) {
            Some(a) => g[self.femur] * a,
            None => u.cross(v).normalize_or_zero(),
        };
        // The tibia's local rotation with the shank turned by φ about the hinge.
        let turned = |phi: f64| {
            let turn = DQuat::from_axis_angle(hinge, phi);
            g[self.femur].inverse() * turn * g[self.femur] * local[self.tibia]
        };
        let phi = if hinge == DVec3::ZERO {
            0.0
        } else {
            let d = target.distance(hip);
            let v_par = hinge * v.dot(hinge);
            let v_perp = v - v_par;
            let w = hinge.cross(v_perp);
            let (alpha, beta) = (u.dot(v_perp), u.dot(w));
            let gamma = (d * d - u.length_squared() - v.length_squared()) / 2.0 - u.dot(v_par);
            let r = alpha.dhypot(beta);
            if r < 1e-12 {
                0.0
            } else {
                let ratio = gamma / r;
                fit.short = ratio > 1.0;
                let base = beta.datan2(alpha);
                let spread = ratio.clamp(-1.0, 1.0).dacos();
                let (a, b) = (wrap(base + spread), wrap(base - spread));
                // The root nearer the knee of the frame before, or else the current knee.
                let off = |phi: f64| match before {
                    Some(bf) => turned(phi).angle_between(bf.tibia),
                    None => phi.abs(),
                };
                if off(a) <= off(b) {
                    a
                } else {
                    b
                }
            }
        };
        let (tibia_local, limited) = within_limits(tibia, local[self.tibia], turned(phi));
        fit.limited |= limited;
        // Where the ankle now is, and the thigh's turn onto the target.
        let g_tibia = g[self.femur] * tibia_local;
        let ankle = knee + g_tibia * (tibia.direction * tibia.length);
        let from = (ankle - hip).normalize_or_zero();
        let to = (target - hip).normalize_or_zero();
        let swing = if from == DVec3::ZERO || to == DVec3::ZERO {
            DQuat::IDENTITY
        } else {
            DQuat::from_rotation_arc(from, to)
        };
        let g_parent = g[femur.parent];
        // The leg turned about the hip → target line by `twist` (which keeps the ankle there),
        // the foot aimed at its world rotation slerped by `share` toward its local one: the
        // femur's and foot's local rotations, and how far (radians) the foot's rotation is
        // from the one asked (the foot's dofs may not hold it for every twist).
        let axis = to;
        let leg = |twist: f64, share: f64| {
            let g_femur = DQuat::from_axis_angle(axis, twist) * swing * g[self.femur];
            let (femur_local, l1) =
                within_limits(femur, local[self.femur], g_parent.inverse() * g_femur);
            let g_tibia = g_parent * femur_local * tibia_local;
            let foot_rotation = if share > 0.0 {
                foot_aim.world.slerp(g_tibia * local[self.foot], share)
            } else {
                foot_aim.world
            };
            let (foot_local, l2) =
                within_limits(foot, local[self.foot], g_tibia.inverse() * foot_rotation);
            let off = (g_tibia * foot_local).angle_between(foot_rotation);
            // A held femur moves the ankle off the target: never better than no twist.
            let off = if l1 && twist != 0.0 {
                f64::INFINITY
            } else {
                off
            };
            (femur_local, foot_local, l1 || l2, off)
        };
        // Golden-section search of the twist for the foot's world rotation, within ±MAX_TWIST
        // and, given the frame before's, within a step of it; kept only if better than that
        // one's (or no twist).
        let (start, (lo, hi)) = match before {
            Some(bf) => {
                let t = bf.twist.clamp(-MAX_TWIST, MAX_TWIST);
                let step = bf.twist_step;
                (t, ((t - step).max(-MAX_TWIST), (t + step).min(MAX_TWIST)))
            }
            None => (0.0, (-MAX_TWIST, MAX_TWIST)),
        };
        let mut twist = start;
        let at_start = leg(start, 0.0).3;
        if axis != DVec3::ZERO && at_start > 1e-6 && hi > lo {
            let r = (5f64.sqrt() - 1.0) / 2.0;
            let (mut lo, mut hi) = (lo, hi);
            let (mut a, mut b) = (hi - r * (hi - lo), lo + r * (hi - lo));
            let (mut fa, mut fb) = (leg(a, 0.0).3, leg(b, 0.0).3);
            for _ in 0..GOLDEN_STEPS {
                if fa <= fb {
                    hi = b;
                    (b, fb) = (a, fa);
                    a = hi - r * (hi - lo);
                    fa = leg(a, 0.0).3;
                } else {
                    lo = a;
                    (a, fa) = (b, fb);
                    b = lo + r * (hi - lo);
                    fb = leg(b, 0.0).3;
                }
            }
            let best = (lo + hi) / 2.0;
            if leg(best, 0.0).3 < at_start {
                twist = best;
            }
        }
        fit.twist = twist;
        // A foot keeping its local rotation needs no twist: the twist fades with the share.
        let share = foot_aim.local_share.clamp(0.0, 1.0);
        let solved = leg(twist * (1.0 - share), share);
        let (femur_local, foot_local, limited, _) = solved;
        fit.limited |= limited;
        local[self.femur] = femur_local;
        local[self.tibia] = tibia_local;
        local[self.foot] = foot_local;
        fit
    }

    /// Hip to ankle at full reach: thigh plus shank (m).
    pub fn length(&self, s: &Skeleton) -> f64 {
        s.bones[self.femur - 1].length + s.bones[self.tibia - 1].length
    }
}

/// The most the leg is turned about its hip → ankle line to give the foot its rotation (rad).
const MAX_TWIST: f64 = 0.35;
/// Golden-section steps of that search: the bracket shrinks to 2 × 0.35 × 0.618^30 ≈ 3 µrad.
const GOLDEN_STEPS: usize = 30;

/// A one-dof knee's hinge in its parent's frame (C·e for the dof's axis e), or `None`.
fn hinge_axis(tibia: &Bone) -> Option<DVec3> {
    let rotations: Vec<Channel> = tibia
        .dofs
        .iter()
        .copied()
        .filter(|c| c.is_rotation())
        .collect();
    match rotations[..] {
        [c] => Some(
            tibia.axis_rotation
                * match c {
                    Channel::Rx => DVec3::X,
                    Channel::Ry => DVec3::Y,
                    _ => DVec3::Z,
                },
        ),
        _ => None,
    }
}

/// `wanted` as the bone's dofs can hold it (through its dof angles), each angle kept inside
/// its limits or, where `source` is outside them, no further out than `source`; and whether
/// any angle was held.
fn within_limits(bone: &Bone, source: DQuat, wanted: DQuat) -> (DQuat, bool) {
    let was = bone.dof_angles(source);
    let mut angles = bone.dof_angles(wanted);
    let mut held = false;
    for (k, a) in angles.iter_mut().enumerate() {
        let Some(&(lo, hi)) = bone.limits.get(k) else {
            continue;
        };
        let (lo, hi) = (lo.min(was[k]), hi.max(was[k]));
        if *a < lo || *a > hi {
            *a = a.clamp(lo, hi);
            held = true;
        }
    }
    (bone.local_rotation(&angles), held)
}

/// An angle in (−π, π].
fn wrap(a: f64) -> f64 {
    let t = a.rem_euclid(std::f64::consts::TAU);
    if t > std::f64::consts::PI {
        t - std::f64::consts::TAU
    } else {
        t
    }
}
