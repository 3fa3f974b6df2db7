//! Analytic leg inverse kinematics.
//!
//! Hip → knee → ankle is a two-bone chain: the distance hip–ankle fixes the knee angle (law
//! of cosines) and leaves one freedom, the swivel of the knee about the hip–ankle line. The
//! walker's foot has only `rx rz` relative to the shank (no twist), so the swivel is not
//! free: the shank must be turned so that the foot's lateral axis lies in the plane of the
//! knee hinge and the shank. That plane is found by a 1-D Newton solve starting from the
//! knee pointing where the foot points, which is within a few degrees of the answer.

use glam::{DMat3, DQuat, DVec3};

#[derive(Debug, Clone, Copy)]
pub(crate) struct LegSolution {
    /// World rotations of the femur and tibia (rest: bone along −y, hinge along x).
    pub femur: DQuat,
    pub tibia: DQuat,
    /// Knee position.
    #[cfg_attr(not(test), allow(dead_code))]
    pub knee: DVec3,
    /// Knee flexion (radians, positive bends the shank back).
    pub knee_angle: f64,
    /// Hip–ankle distance over the leg length, before clamping.
    pub reach: f64,
}

/// Largest hip–ankle distance allowed, as a fraction of thigh + shank: keeps the knee
/// slightly bent (about 2.3°), away from the straight-leg singularity.
pub(crate) const MAX_REACH: f64 = 0.9998;

/// Solves the leg for an ankle target and the foot's world rotation `foot` (whose x axis is
/// the foot's lateral axis and z its forward direction).
pub(crate) fn solve_leg(
    hip: DVec3,
    ankle: DVec3,
    foot: DQuat,
    thigh: f64,
    shank: f64,
) -> LegSolution {
    let to_ankle = ankle - hip;
    let dist = to_ankle.length();
    let reach = dist / (thigh + shank);
    let d = dist.clamp((thigh - shank).abs() + 1e-6, (thigh + shank) * MAX_REACH);
    let axis = to_ankle / dist;
    let ankle = hip + axis * d;
    // Angle at the hip between the hip–ankle line and the thigh.
    let cos_a = ((thigh * thigh + d * d - shank * shank) / (2.0 * thigh * d)).clamp(-1.0, 1.0);
    let (sin_a, cos_a) = (cos_a.acos().sin(), cos_a);
    let lateral = foot * DVec3::X;
    let fwd = foot * DVec3::Z;
    // Knee direction candidates: perpendicular to the hip–ankle line, swivelled by `phi`
    // from the foot's forward direction.
    let base = (fwd - axis * fwd.dot(axis)).normalize();
    let side = axis.cross(base);
    let frames = |phi: f64| {
        let (s, c) = phi.sin_cos();
        let u = base * c + side * s;
        let knee = hip + thigh * (axis * cos_a + u * sin_a);
        let hinge = u.cross(axis).normalize();
        let shank_up = (knee - ankle).normalize();
        let tibia_fwd = hinge.cross(shank_up);
        (knee, hinge, shank_up, tibia_fwd)
    };
    // The shank's forward axis must be perpendicular to the foot's lateral axis.
    let residual = |phi: f64| frames(phi).3.dot(lateral);
    let mut phi = 0.0;
    for _ in 0..12 {
        let r = residual(phi);
        if r.abs() < 1e-13 {
            break;
        }
        let h = 1e-6;
        let slope = (residual(phi + h) - residual(phi - h)) / (2.0 * h);
        if slope.abs() < 1e-12 {
            break;
        }
        phi = (phi - r / slope).clamp(-1.0, 1.0);
    }
    let (knee, hinge, shank_up, tibia_fwd) = frames(phi);
    let thigh_up = (hip - knee).normalize();
    let femur =
        DQuat::from_mat3(&DMat3::from_cols(hinge, thigh_up, hinge.cross(thigh_up))).normalize();
    let tibia = DQuat::from_mat3(&DMat3::from_cols(hinge, shank_up, tibia_fwd)).normalize();
    let knee_angle = thigh_up.angle_between(shank_up);
    LegSolution {
        femur,
        tibia,
        knee,
        knee_angle,
        reach,
    }
}
