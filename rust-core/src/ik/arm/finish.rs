//! The damped least-squares finish on the same in-limit angles, for the solves where FABRIK
//! crawls at a limit.

use super::numeric::solve_dense;
use super::*;

impl ArmChain {
    /// Damped least squares (Levenberg–Marquardt) on the solved dof angles, each step
    /// clamped to the ranges, the humerus kept in its cone and the spine bent as one (a
    /// shared world rotation at its three joints, so no zig-zag). With `shoulder` false only
    /// the arm moves (humerus, elbow): the fallback when no swivel keeps the humerus inside
    /// its limits, where the projected pose can be far from the best the arm can do from
    /// this shoulder. With `shoulder` true the spine and clavicle join: the finish for
    /// targets at the edge of the limits, where FABRIK's shoulder updates crawl. Returns the
    /// steps taken.
    pub(super) fn polish(
        &self,
        s: &mut State,
        target: DVec3,
        options: &IkOptions,
        shoulder: bool,
        steps: usize,
        on_step: &mut impl FnMut(&State),
    ) -> usize {
        let first = if shoulder { 0 } else { POLISH_ARM };
        let n = POLISH_DOFS - first;
        let mut error = s.p[TIP].distance(target);
        let mut lambda = 1e-3;
        let mut taken = 0;
        while taken < steps && error >= options.tolerance_m * 0.5 {
            let mut jac = self.polish_jacobian(s);
            let r = s.p[TIP] - target;
            self.freeze_bound_dofs(s, &mut jac, r);
            let mut m = [[0.0; POLISH_DOFS]; POLISH_DOFS];
            let mut g = [0.0; POLISH_DOFS];
            for i in 0..n {
                for j in 0..n {
                    m[i][j] = jac[first + i].dot(jac[first + j]);
                }
                g[i] = jac[first + i].dot(r);
            }
            let mut accepted = None;
            for _ in 0..4 {
                let mut damped = m;
                let mut rhs = [0.0; POLISH_DOFS];
                for i in 0..n {
                    damped[i][i] += lambda * (m[i][i] + 1e-6);
                    rhs[i] = -g[i];
                }
                if !solve_dense(&mut damped, &mut rhs, n) {
                    break;
                }
                let mut step = [0.0; POLISH_DOFS];
                step[first..].copy_from_slice(&rhs[..n]);
                let trial = self.polish_apply(s, &step, shoulder);
                let e = trial.p[TIP].distance(target);
                if e < error {
                    accepted = Some((trial, e));
                    lambda = (lambda * 0.3).max(1e-9);
                    break;
                }
                lambda *= 10.0;
            }
            let Some((trial, e)) = accepted else {
                break;
            };
            *s = trial;
            error = e;
            taken += 1;
            on_step(s);
        }
        taken
    }

    /// Active set: a dof at a limit of its range whose descent direction (−∂½|r|²/∂a)
    /// points out of the range is frozen for the step (its column zeroed), so the step is
    /// spent on the dofs that can move instead of being clamped away.
    pub(super) fn freeze_bound_dofs(&self, s: &State, jac: &mut [DVec3; POLISH_DOFS], r: DVec3) {
        let slots = [
            (3, CLAVICLE, 0),
            (4, CLAVICLE, 1),
            (POLISH_ARM, HUMERUS, 0),
            (POLISH_ARM + 1, HUMERUS, 1),
            (POLISH_ARM + 2, HUMERUS, 2),
            (POLISH_DOFS - 1, RADIUS, 0),
        ];
        for (slot, k, i) in slots {
            if i >= self.links[k].ndof {
                continue;
            }
            let a = s.angles[k][i];
            let descent = -jac[slot].dot(r);
            let at_lo = a <= self.lo[k][i] + 1e-9 && descent < 0.0;
            let at_hi = a >= self.hi[k][i] - 1e-9 && descent > 0.0;
            if at_lo || at_hi {
                jac[slot] = DVec3::ZERO;
            }
        }
    }

    /// ∂hand/∂dof for the polish's dofs: the spine's shared bend (a world rotation vector
    /// applied at its three joints), the clavicle's and humerus's dofs about their world
    /// axes through their joints, the elbow about the hinge.
    pub(super) fn polish_jacobian(&self, s: &State) -> [DVec3; POLISH_DOFS] {
        let hand = s.p[TIP];
        let mut jac = [DVec3::ZERO; POLISH_DOFS];
        let lever = 3.0 * hand - s.p[ROOT] - s.p[LOWERBACK_END] - s.p[UPPERBACK_END];
        for (i, axis) in [DVec3::X, DVec3::Y, DVec3::Z].into_iter().enumerate() {
            jac[i] = axis.cross(lever);
        }
        // Slots: the clavicle's first two dofs at 3, the humerus's three at 5.
        for (k, at, slots) in [(CLAVICLE, 3, 2), (HUMERUS, POLISH_ARM, 3)] {
            let link = &self.links[k];
            let frame = s.g[k - 1] * link.c;
            let mut after = DQuat::IDENTITY;
            for j in (0..link.ndof).rev() {
                let axis = frame * (after * channel_axis(link.dofs[j]));
                if j < slots {
                    jac[at + j] = axis.cross(hand - s.p[k]);
                }
                after *= axis_rotation(link.dofs[j], s.angles[k][j]);
            }
        }
        let rad = &self.links[RADIUS];
        let hinge = s.g[HUMERUS] * (rad.c * channel_axis(self.hinge));
        jac[POLISH_DOFS - 1] = hinge.cross(hand - s.p[ELBOW]);
        jac
    }

    /// The state after a polish step (inside the ranges and the cone).
    pub(super) fn polish_apply(
        &self,
        s: &State,
        step: &[f64; POLISH_DOFS],
        shoulder: bool,
    ) -> State {
        let mut t = *s;
        if shoulder {
            let bend = DQuat::from_scaled_axis(DVec3::new(step[0], step[1], step[2]));
            self.bend_spine(&mut t, bend);
            let link = &self.links[CLAVICLE];
            let mut a = t.angles[CLAVICLE];
            for i in 0..link.ndof.min(2) {
                a[i] = (a[i] + step[3 + i]).clamp(self.lo[CLAVICLE][i], self.hi[CLAVICLE][i]);
            }
            self.set_angles(&mut t, CLAVICLE, a);
        }
        let hum = &self.links[HUMERUS];
        let mut a = t.angles[HUMERUS];
        for i in 0..hum.ndof {
            a[i] = (a[i] + step[POLISH_ARM + i]).clamp(self.lo[HUMERUS][i], self.hi[HUMERUS][i]);
        }
        if let Some(cone) = self.active_cone {
            if cone.excess(self.humerus_axis_direction(&a)) > 0.0 {
                let local = hum.local(&a);
                let dir = local * hum.dir;
                let inside = hum.c * cone.project(hum.c_inv * dir);
                a = self.project_local(HUMERUS, arc(dir, inside) * local, &a);
            }
        }
        self.set_angles(&mut t, HUMERUS, a);
        let theta = (t.angles[RADIUS][0] + step[POLISH_DOFS - 1])
            .clamp(self.lo[RADIUS][0], self.hi[RADIUS][0]);
        self.set_elbow(&mut t, theta);
        t
    }
}
