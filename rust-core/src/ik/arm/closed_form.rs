//! Shoulder and elbow placed together in closed form: the elbow angle from the distance to
//! the target, the swivel about the shoulder→target line inside the humerus's limits, and
//! the hinge solved toward the target.

use super::numeric::{boundary, plane_coords};
use super::*;
use crate::num::Det;

impl ArmChain {
    /// Shoulder and elbow together, in closed form. From the shoulder S the backward pass
    /// has just placed, the distance to the target fixes the elbow angle (law of cosines on
    /// the upper arm and the forearm body, whose hand may sit off the hinge plane). The
    /// humerus must then turn the shoulder→hand vector onto S→target, which leaves one
    /// freedom: the swivel ψ of the arm about the line S–target. The preferred swivel puts
    /// the elbow nearest the forward pass's elbow (FABRIK's proposal); when the humerus
    /// rotation there is outside its limits (box and cone — its twist, mostly, because the
    /// hinge axis is carried by the humerus), the nearest swivel inside is used. What stays
    /// outside is projected (cone, then box), and the elbow is then solved about the hinge
    /// axis the humerus really has.
    pub(super) fn place_arm(&self, s: &mut State, target: DVec3, options: &IkOptions) {
        let link = &self.links[HUMERUS];
        let parent = s.g[CLAVICLE];
        let g_old = s.g[HUMERUS];
        let reference = s.angles[HUMERUS];
        let to_target = target - s.p[SHOULDER];
        let mut g_new = g_old;
        let mut inside_limits = true;
        if to_target.length_squared() > 1e-18 {
            let theta = self.elbow_for_distance(to_target.length(), s.angles[RADIUS][0]);
            // Shoulder → hand at that elbow angle, in the humerus's frame.
            let rad = &self.links[RADIUS];
            let v = link.length * link.dir
                + rad.c * (axis_rotation(self.hinge, theta) * (rad.c_inv * self.effector));
            let base = arc(g_old * v, to_target) * g_old;
            let axis = to_target.normalize();
            let elbow0 = (base * link.dir).reject_from_normalized(axis);
            let wanted = (self.fwd[ELBOW] - s.p[SHOULDER]).reject_from_normalized(axis);
            let psi0 = if elbow0.length_squared() > 1e-18 && wanted.length_squared() > 1e-18 {
                axis.dot(elbow0.cross(wanted)).datan2(elbow0.dot(wanted))
            } else {
                0.0
            };
            let swing = |psi: f64| DQuat::from_axis_angle(axis, psi) * base;
            // The search works in the humerus's axis frame, where the limits are: with
            // X = C⁻¹·G_parent⁻¹, X·R(axis, ψ)·base·C = R(X·axis, ψ)·(X·base·C), so each
            // candidate costs one rotation instead of a change of frame and a re-composition.
            let to_axis = link.c_inv * parent.inverse();
            let m0 = to_axis * base * link.c;
            let axis_m = to_axis * axis;
            // (violation, signed margin) of the swivel ψ: see `humerus_limits_axis`.
            let limits = |psi: f64| {
                self.humerus_limits_axis(DQuat::from_axis_angle(axis_m, psi) * m0, &reference)
            };
            let (v0, m0_margin) = limits(psi0);
            let psi = if v0 <= 0.0 {
                psi0
            } else {
                // Coarse search outward from the preferred swivel, both ways (ψ0 ± 180° is
                // one swivel, tried once); then the boundary nearest it.
                let step = SWIVEL_STEP_DEG.to_radians();
                let steps = (180.0 / SWIVEL_STEP_DEG) as i32;
                let mut best = (f64::INFINITY, psi0);
                let mut found = None;
                // The margin at the last swivel tried each way.
                let mut last = [m0_margin; 2];
                'search: for j in 1..=steps {
                    for (way, sign) in [1.0, -1.0].into_iter().enumerate() {
                        if j == steps && sign < 0.0 {
                            break;
                        }
                        let psi = psi0 + sign * step * j as f64;
                        let (v, m) = limits(psi);
                        if v <= 0.0 {
                            found = Some((psi - sign * step, last[way], psi, m));
                            break 'search;
                        }
                        last[way] = m;
                        if v < best.0 {
                            best = (v, psi);
                        }
                    }
                }
                match found {
                    Some((outside, m_out, inside, m_in)) => {
                        boundary(outside, m_out, inside, m_in, |psi| limits(psi).1)
                    }
                    None => {
                        inside_limits = false;
                        best.1
                    }
                }
            };
            g_new = swing(psi);
        }
        // Projection: the direction into the cone (keeping the twist), then the box.
        if let Some(cone) = self.active_cone {
            let dir = g_new * link.dir;
            let local_dir = link.c_inv * (parent.inverse() * dir);
            let inside = parent * (link.c * cone.project(local_dir));
            g_new = arc(dir, inside) * g_new;
        }
        let angles = self.project_local(HUMERUS, parent.inverse() * g_new, &reference);
        self.set_angles(s, HUMERUS, angles);
        self.place_elbow(s, target);
        if !inside_limits && s.p[TIP].distance(target) >= options.tolerance_m {
            self.polish(s, target, options, false, REFINE_STEPS, &mut |_| {});
        }
    }

    /// The elbow angle inside its range at which the hand is `distance` from the shoulder
    /// (the nearest achievable when none is): |L1·u + L_r(θ)·e| = distance is
    /// A + B·cos(θ + δ) = distance², two roots, the one nearer `current` when both are in
    /// range.
    pub(super) fn elbow_for_distance(&self, distance: f64, current: f64) -> f64 {
        let hum = &self.links[HUMERUS];
        let rad = &self.links[RADIUS];
        let (lo, hi) = (self.lo[RADIUS][0], self.hi[RADIUS][0]);
        let w = rad.c_inv * (hum.length * hum.dir);
        let q = rad.c_inv * self.effector;
        let (aw, rw, zw) = plane_coords(self.hinge, w);
        let (aq, rq, zq) = plane_coords(self.hinge, q);
        // |w + R(θ)q|² = |w|² + |q|² + 2(zw·zq + rw·rq·cos(θ + aq − aw)).
        let a = w.length_squared() + q.length_squared() + 2.0 * zw * zq;
        let b = 2.0 * rw * rq;
        let d = aq - aw;
        let length_at = |t: f64| (a + b * (t + d).dcos()).max(0.0).sqrt();
        if b.abs() < 1e-12 {
            return current.clamp(lo, hi);
        }
        let c = ((distance * distance - a) / b).clamp(-1.0, 1.0);
        let root = c.dacos();
        let mid = 0.5 * (lo + hi);
        let mut best: Option<f64> = None;
        for cand in [root - d, -root - d] {
            let cand = unwrap_near(cand, mid);
            if cand >= lo && cand <= hi {
                best = Some(match best {
                    Some(b0) if (b0 - current).abs() <= (cand - current).abs() => b0,
                    _ => cand,
                });
            }
        }
        best.unwrap_or_else(|| {
            if (length_at(lo) - distance).abs() <= (length_at(hi) - distance).abs() {
                lo
            } else {
                hi
            }
        })
    }

    /// How far a humerus rotation M (its dof rotation, in its axis frame: C⁻¹·local·C) is
    /// outside its limits, two ways: the violation (radians beyond the box, summed over the
    /// dofs, plus beyond the cone when it is on; 0 inside) and the signed margin (the
    /// largest signed excess over the limits: ≤ 0 exactly when inside, and continuous
    /// across the boundary, so a root finder can find where it crosses).
    pub(super) fn humerus_limits_axis(&self, m: DQuat, reference: &[f64; 3]) -> (f64, f64) {
        let link = &self.links[HUMERUS];
        let mut a = [0.0; 3];
        decompose_into(m, link.dofs(), &mut a);
        let mut v = 0.0;
        let mut margin = f64::NEG_INFINITY;
        for i in 0..link.ndof {
            let x = unwrap_near(a[i], reference[i]);
            let excess = (self.lo[HUMERUS][i] - x).max(x - self.hi[HUMERUS][i]);
            v += excess.max(0.0);
            margin = margin.max(excess);
        }
        if let Some(cone) = self.active_cone {
            // The cone exists only for three dofs, where M is exactly compose(decompose(M)).
            let excess = cone.signed_excess(m * (link.c_inv * link.dir));
            v += excess.max(0.0);
            margin = margin.max(excess);
        }
        (v, margin)
    }

    /// The elbow: one dof, solved in closed form — the hinge angle within its range that
    /// puts the hand nearest the target, about the hinge axis the humerus actually has.
    pub(super) fn place_elbow(&self, s: &mut State, target: DVec3) {
        let rad = &self.links[RADIUS];
        let frame = s.g[HUMERUS] * rad.c;
        let tau = frame.inverse() * (target - s.p[ELBOW]);
        let q = rad.c_inv * self.effector;
        // The hand sweeps a circle about the hinge axis: compare angles in its plane.
        let (at, rt, _) = plane_coords(self.hinge, tau);
        let (aq, rq, _) = plane_coords(self.hinge, q);
        let theta = if rt > 1e-12 && rq > 1e-12 {
            best_in_range(at - aq, self.lo[RADIUS][0], self.hi[RADIUS][0])
        } else {
            s.angles[RADIUS][0]
        };
        self.set_elbow(s, theta);
    }
}
