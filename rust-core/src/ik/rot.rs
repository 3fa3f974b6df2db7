//! Small rotation helpers for the solver. Nothing here allocates: the solve loop calls them
//! every iteration.

use crate::num::Det;
use crate::skeleton::{axis_rotation, Channel};
use glam::{DQuat, DVec3, EulerRot};
use std::f64::consts::TAU;

/// Squared lengths below this are treated as "no direction" (1e-12 m).
const TINY2: f64 = 1e-24;

/// `v / |v|`, or `fallback` when `v` is (nearly) zero or not finite. FABRIK divides by
/// distances between points that can coincide; this is the one place that is guarded.
#[inline]
pub(crate) fn unit_or(v: DVec3, fallback: DVec3) -> DVec3 {
    let len2 = v.length_squared();
    if len2 > TINY2 && len2.is_finite() {
        v / len2.sqrt()
    } else {
        fallback
    }
}

/// The shortest-arc rotation taking the direction of `from` to that of `to` (any lengths);
/// the identity when either is (nearly) zero. Antiparallel vectors turn about a stable
/// perpendicular (glam's `any_orthonormal_vector`).
#[inline]
pub(crate) fn arc(from: DVec3, to: DVec3) -> DQuat {
    let a = unit_or(from, DVec3::ZERO);
    let b = unit_or(to, DVec3::ZERO);
    if a == DVec3::ZERO || b == DVec3::ZERO {
        DQuat::IDENTITY
    } else {
        DQuat::from_rotation_arc(a, b)
    }
}

/// The coordinate axis a rotation channel turns about.
#[inline]
pub(crate) fn channel_axis(c: Channel) -> DVec3 {
    match c {
        Channel::Rx => DVec3::X,
        Channel::Ry => DVec3::Y,
        _ => DVec3::Z,
    }
}

/// M from dof angles, as [`crate::skeleton::compose`] builds it (first dof applied first),
/// without the iterator.
#[inline]
pub(crate) fn compose_dofs(dofs: &[Channel], angles: &[f64; 3]) -> DQuat {
    let mut q = DQuat::IDENTITY;
    for (k, c) in dofs.iter().enumerate() {
        q = axis_rotation(*c, angles[k]) * q;
    }
    q
}

/// The dof angles of `q` in `dofs` order: the same answer as [`crate::skeleton::decompose`]
/// (exact for three dofs; for fewer, the components about the missing axes are dropped),
/// written into `out` instead of a new `Vec`.
pub(crate) fn decompose_into(q: DQuat, dofs: &[Channel], out: &mut [f64; 3]) {
    match dofs {
        [] => {}
        [c] => {
            let q = if q.w < 0.0 { -q } else { q };
            out[0] = 2.0 * q.xyz().dot(channel_axis(*c)).datan2(q.w);
        }
        [a, b] => {
            let third = [Channel::Rx, Channel::Ry, Channel::Rz]
                .into_iter()
                .find(|c| c != a && c != b)
                .unwrap_or(Channel::Rz);
            let mut full = [0.0; 3];
            decompose_into(q, &[*a, *b, third], &mut full);
            out[0] = full[0];
            out[1] = full[1];
        }
        [a, b, c, ..] => {
            let l = |c: &Channel| match c {
                Channel::Rx => 0u8,
                Channel::Ry => 1,
                _ => 2,
            };
            // Extrinsic order = first listed applied first, as `compose` composes.
            let rot = match (l(a), l(b), l(c)) {
                (0, 1, _) => EulerRot::XYZEx,
                (0, 2, _) => EulerRot::XZYEx,
                (1, 0, _) => EulerRot::YXZEx,
                (1, 2, _) => EulerRot::YZXEx,
                (2, 0, _) => EulerRot::ZXYEx,
                _ => EulerRot::ZYXEx,
            };
            let (x, y, z) = q.to_euler(rot);
            out[0] = x;
            out[1] = y;
            out[2] = z;
        }
    }
}

/// `angle` shifted by whole turns to lie within half a turn of `reference`.
#[inline]
pub(crate) fn unwrap_near(angle: f64, reference: f64) -> f64 {
    angle - TAU * ((angle - reference) / TAU).round()
}

/// The best angle in `[lo, hi]` for an objective `cos(θ − best)`: `best` itself (shifted by
/// whole turns) when it lies inside, otherwise the end of the range nearer to it around the
/// circle. This is how the hinge avoids snapping: an out-of-range optimum goes to the limit
/// it is closest to, never through the forbidden arc.
pub(crate) fn best_in_range(best: f64, lo: f64, hi: f64) -> f64 {
    let mid = 0.5 * (lo + hi);
    let b = unwrap_near(best, mid);
    if b >= lo && b <= hi {
        b
    } else if (b - lo).dcos() >= (b - hi).dcos() {
        lo
    } else {
        hi
    }
}

/// An elliptical cone of directions ("irregular cone" of Aristidou et al. 2016): around the
/// rest direction `u`, the allowed swing angle toward ±`t1` is `a_pos`/`a_neg` and toward
/// ±`t2` is `b_pos`/`b_neg`; in between, the boundary is the ellipse through those four
/// semi-axes in the (swing angle, azimuth) map. All vectors are in the bone's axis frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cone {
    pub u: DVec3,
    pub t1: DVec3,
    pub t2: DVec3,
    /// Radians, each in (0, π].
    pub a_pos: f64,
    pub a_neg: f64,
    pub b_pos: f64,
    pub b_neg: f64,
}

impl Cone {
    /// The cone a three-dof bone's limits imply: the dof whose axis is most nearly along
    /// the bone (in its axis frame) is the twist; each of the other two swings the bone
    /// toward `axis × u` by its angle, so its limits are the cone's semi-axes in that
    /// direction. `None` when the rest direction is not strictly inside the limits (a
    /// lower limit ≥ 0 or an upper ≤ 0), where a cone about it means nothing.
    pub fn from_limits(u: DVec3, dofs: &[Channel], lo: &[f64; 3], hi: &[f64; 3]) -> Option<Cone> {
        if dofs.len() != 3 {
            return None;
        }
        let u = u.try_normalize()?;
        let twist = (0..3)
            .max_by(|&i, &j| {
                let a = channel_axis(dofs[i]).dot(u).abs();
                let b = channel_axis(dofs[j]).dot(u).abs();
                a.total_cmp(&b)
            })
            .unwrap_or(0);
        let mut swing = (0..3).filter(|&k| k != twist);
        let (j, k) = (swing.next()?, swing.next()?);
        let t1 = channel_axis(dofs[j]).cross(u).try_normalize()?;
        let t2 = channel_axis(dofs[k]).cross(u).reject_from_normalized(t1);
        let t2 = t2.try_normalize()?;
        let cap = |v: f64| v.min(std::f64::consts::PI);
        let (a_pos, a_neg, b_pos, b_neg) = (cap(hi[j]), cap(-lo[j]), cap(hi[k]), cap(-lo[k]));
        if a_pos > 0.0 && a_neg > 0.0 && b_pos > 0.0 && b_neg > 0.0 {
            Some(Cone {
                u,
                t1,
                t2,
                a_pos,
                a_neg,
                b_pos,
                b_neg,
            })
        } else {
            None
        }
    }

    /// Swing angle of `v` from `u`, and the boundary's swing angle at `v`'s azimuth, with the
    /// azimuth's unit tangent.
    fn measure(&self, v: DVec3) -> (f64, f64, DVec3) {
        let x = v.dot(self.t1);
        let y = v.dot(self.t2);
        let r = x.dhypot(y);
        let theta = r.datan2(v.dot(self.u));
        let (c, s) = if r > 1e-12 {
            (x / r, y / r)
        } else {
            (1.0, 0.0)
        };
        let a = if c >= 0.0 { self.a_pos } else { self.a_neg };
        let b = if s >= 0.0 { self.b_pos } else { self.b_neg };
        let bound = 1.0 / ((c / a).dpowi(2) + (s / b).dpowi(2)).sqrt();
        (theta, bound, self.t1 * c + self.t2 * s)
    }

    /// The unit direction on the cone's boundary at azimuth `phi` (radians from `t1`, toward
    /// `t2`): swung from `u` by the ellipse's semi-axis blend at that azimuth (the same bound
    /// [`Cone::contains`] tests against).
    pub fn boundary(&self, phi: f64) -> DVec3 {
        let (s, c) = phi.dsin_cos();
        let (_, bound, tangent) = self.measure(self.t1 * c + self.t2 * s);
        let (sb, cb) = bound.dsin_cos();
        self.u * cb + tangent * sb
    }

    /// Whether the unit direction `v` lies inside the cone (with `slack` radians).
    pub fn contains(&self, v: DVec3, slack: f64) -> bool {
        let (theta, bound, _) = self.measure(v);
        theta <= bound + slack
    }

    /// Radians by which the unit direction `v` lies outside the cone (0 inside).
    pub fn excess(&self, v: DVec3) -> f64 {
        let (theta, bound, _) = self.measure(v);
        (theta - bound).max(0.0)
    }

    /// Radians by which the unit direction `v` lies outside the cone, negative inside (how
    /// far inside, along its azimuth).
    pub fn signed_excess(&self, v: DVec3) -> f64 {
        let (theta, bound, _) = self.measure(v);
        theta - bound
    }

    /// `v` (unit) moved radially (same azimuth) onto the cone's boundary when it lies outside.
    /// Radial projection, not the closest point on the sphere: cheaper, and the same for a
    /// circular cone.
    pub fn project(&self, v: DVec3) -> DVec3 {
        let (theta, bound, tangent) = self.measure(v);
        if theta <= bound {
            v
        } else {
            let (s, c) = bound.dsin_cos();
            self.u * c + tangent * s
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::skeleton::decompose;

    #[test]
    fn decompose_into_matches_skeleton_decompose() {
        use Channel::*;
        let orders: [&[Channel]; 6] = [&[Rx], &[Ry], &[Rz], &[Ry, Rz], &[Rx, Rz], &[Rx, Ry, Rz]];
        let q = DQuat::from_euler(EulerRot::ZYX, 0.4, -0.3, 1.1).normalize();
        for dofs in orders {
            let want = decompose(q, dofs);
            let mut got = [0.0; 3];
            decompose_into(q, dofs, &mut got);
            for (k, w) in want.iter().enumerate() {
                assert_eq!(got[k].to_bits(), w.to_bits(), "{dofs:?}");
            }
        }
        // Three dofs: exact inverse of compose.
        let a = [0.3, -0.7, 1.2];
        let mut got = [0.0; 3];
        decompose_into(compose_dofs(&[Rx, Ry, Rz], &a), &[Rx, Ry, Rz], &mut got);
        for k in 0..3 {
            assert!((got[k] - a[k]).abs() < 1e-12);
        }
    }

    #[test]
    fn best_in_range_picks_the_nearer_limit_around_the_circle() {
        let (lo, hi) = ((-10f64).to_radians(), 170f64.to_radians());
        let d = f64::to_radians;
        assert!((best_in_range(d(90.0), lo, hi) - d(90.0)).abs() < 1e-12);
        assert_eq!(best_in_range(d(-60.0), lo, hi), lo);
        assert_eq!(best_in_range(d(-120.0), lo, hi), hi);
        assert_eq!(best_in_range(d(185.0), lo, hi), hi);
        // Whole turns do not matter.
        assert!((best_in_range(d(90.0 + 720.0), lo, hi) - d(90.0)).abs() < 1e-9);
    }

    #[test]
    fn cone_semi_axes_and_projection() {
        // Bone along x, swings about y (toward −z for positive angles) and z (toward +y).
        use Channel::*;
        let d = f64::to_radians;
        let lo = [d(-90.0), d(-30.0), d(-60.0)];
        let hi = [d(90.0), d(40.0), d(20.0)];
        let cone = Cone::from_limits(DVec3::X, &[Rx, Ry, Rz], &lo, &hi).unwrap();
        let rot = |c: Channel, a: f64| axis_rotation(c, a) * DVec3::X;
        // On the four semi-axes: just inside is inside, just outside is outside.
        for (c, lim) in [(Ry, d(40.0)), (Ry, d(-30.0)), (Rz, d(20.0)), (Rz, d(-60.0))] {
            assert!(cone.contains(rot(c, lim * 0.99), 0.0), "{c:?} {lim}");
            assert!(!cone.contains(rot(c, lim * 1.01), 0.0), "{c:?} {lim}");
            // Projection from outside lands on the limit.
            let p = cone.project(rot(c, lim * 1.5));
            assert!((p.angle_between(DVec3::X) - lim.abs()).abs() < 1e-9);
        }
        // Twist is free: the rest direction stays inside under any rx.
        assert!(cone.contains(rot(Rx, 1.0), 0.0));
        // The boundary sampler lands on the bound contains() tests, at every azimuth.
        for k in 0..64 {
            let v = cone.boundary(k as f64 * std::f64::consts::TAU / 64.0);
            assert!((v.length() - 1.0).abs() < 1e-12);
            assert!(cone.signed_excess(v).abs() < 1e-9, "azimuth {k}");
        }
        let top = cone.boundary(0.0);
        assert!((top.angle_between(DVec3::X) - cone.a_pos).abs() < 1e-9);
        // Rest strictly outside → no cone.
        let lo2 = [d(-90.0), d(5.0), d(-60.0)];
        assert!(Cone::from_limits(DVec3::X, &[Rx, Ry, Rz], &lo2, &hi).is_none());
    }
}
