//! The two joint constraints the backward pass holds the arm to, as world geometry at one
//! pose (the teaching view draws them at each FABRIK step): the humerus's elliptical cone at
//! the shoulder and the radius's hinge at the elbow with its range.

use super::*;

/// Azimuths at which the shoulder's cone boundary is sampled.
pub const CONE_SAMPLES: usize = 48;
/// Angles at which the elbow's range is sampled (both limits included).
pub const HINGE_SAMPLES: usize = 33;

/// The arm's joint constraints at one pose, in world coordinates.
#[derive(Debug, Clone, PartialEq)]
pub struct ArmConstraints {
    /// The shoulder's cone; `None` when the humerus's limits give none (a lower limit ≥ 0 or
    /// an upper ≤ 0 on a swing dof, or fewer than three dofs).
    pub shoulder: Option<ShoulderCone>,
    pub elbow: ElbowHinge,
}

/// The humerus's elliptical cone (Aristidou, Chrysanthou & Lasenby 2016): its semi-axes are the
/// limits of the upper arm's two swing dofs, about its rest direction in the clavicle's frame.
#[derive(Debug, Clone, PartialEq)]
pub struct ShoulderCone {
    /// The cone's axis, world, unit: the humerus's rest direction for a cone from the file's
    /// limits (ASF); the arm held out to the side for the human cone of a BVH skeleton.
    pub axis: DVec3,
    /// Directions on its boundary, world, unit, at [`CONE_SAMPLES`] azimuths evenly round.
    pub boundary: Vec<DVec3>,
    /// Semi-axes, radians: toward +t1, −t1, +t2, −t2 (the two swing dofs' limits).
    pub semi_axes: [f64; 4],
    /// Whether this solve holds the humerus inside it (not when the option is off, or when
    /// the start lies outside it and the limits were widened to the start).
    pub active: bool,
    /// The humerus's direction at this pose (shoulder to elbow), world, unit.
    pub humerus: DVec3,
    /// How far outside the boundary the humerus lies along its azimuth, radians (negative:
    /// inside by that much).
    pub excess: f64,
}

/// The elbow's hinge: the one dof of the radius, about an axis the humerus carries.
#[derive(Debug, Clone, PartialEq)]
pub struct ElbowHinge {
    /// The hinge axis, world, unit.
    pub axis: DVec3,
    /// The range this solve holds the angle to, radians (infinite where the file gives none).
    pub lo: f64,
    pub hi: f64,
    /// The angle at this pose, radians.
    pub angle: f64,
    /// The forearm's (radius's) direction, world, unit, at [`HINGE_SAMPLES`] angles evenly
    /// from `lo` to `hi` (a whole turn centred on `angle` where the range is wider or open).
    pub arc: Vec<DVec3>,
    /// The forearm's direction at this pose (elbow to wrist), world, unit.
    pub forearm: DVec3,
}

impl ArmChain {
    /// The joint constraints of the current solve's options at pose `s`.
    pub(super) fn constraints_at(&self, s: &State) -> ArmConstraints {
        let h = &self.links[HUMERUS];
        // World of a vector in the humerus's axis frame: the clavicle's global times C.
        let frame = s.g[CLAVICLE] * h.c;
        let humerus = s.g[HUMERUS] * h.dir;
        let shoulder = self.cone.map(|cone| ShoulderCone {
            axis: frame * cone.u,
            boundary: (0..CONE_SAMPLES)
                .map(|k| {
                    let phi = k as f64 * std::f64::consts::TAU / CONE_SAMPLES as f64;
                    frame * cone.boundary(phi)
                })
                .collect(),
            semi_axes: [cone.a_pos, cone.a_neg, cone.b_pos, cone.b_neg],
            active: self.active_cone.is_some(),
            humerus,
            excess: cone.signed_excess(self.humerus_axis_direction(&s.angles[HUMERUS])),
        });
        let r = &self.links[RADIUS];
        let angle = s.angles[RADIUS][0];
        let (lo, hi) = (self.lo[RADIUS][0], self.hi[RADIUS][0]);
        let (from, to) = if hi - lo < std::f64::consts::TAU {
            (lo, hi)
        } else {
            (angle - std::f64::consts::PI, angle + std::f64::consts::PI)
        };
        let forearm_at = |theta: f64| s.g[HUMERUS] * (r.local(&[theta, 0.0, 0.0]) * r.dir);
        ArmConstraints {
            shoulder,
            elbow: ElbowHinge {
                axis: s.g[HUMERUS] * (r.c * channel_axis(self.hinge)),
                lo,
                hi,
                angle,
                arc: (0..HINGE_SAMPLES)
                    .map(|k| forearm_at(from + (to - from) * k as f64 / (HINGE_SAMPLES - 1) as f64))
                    .collect(),
                forearm: s.g[RADIUS] * r.dir,
            },
        }
    }
}
