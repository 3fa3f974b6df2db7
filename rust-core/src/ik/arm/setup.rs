//! Setting the chain up: reading it from a skeleton and a pose, the start, the ranges and
//! cone of a solve, and placing bones from their dof angles.

use super::*;

impl ArmChain {
    /// Reads the chain of `side` from `skeleton` and frame `frame` of `poses`, its bones found
    /// by role ([`crate::roles::arm`]). Fails when the skeleton has no such arm, or its elbow
    /// has neither one dof (a hinge, ASF) nor three (BVH: a hinge is set in the plane the arm
    /// bends in, see [`Link::twist`]).
    pub fn from_pose(
        skeleton: &Skeleton,
        poses: &LocalPoses,
        frame: usize,
        side: Side,
    ) -> Result<ArmChain, IkError> {
        if frame >= poses.frames || poses.joints != skeleton.joint_count() {
            return Err(IkError::Frame {
                frame,
                frames: poses.frames,
            });
        }
        let roles = crate::roles::arm(skeleton, side)?;
        let base = frame * poses.joints;
        let local_of = |j: usize| poses.local[base + j].normalize();
        let mut links = Vec::with_capacity(ARM_BONES);
        for j in roles.joints() {
            links.push(Link::of(skeleton, j - 1));
        }
        while links.len() < ARM_BONES {
            // An arm that ends early (at a BVH End Site, or at the wrist point): the hand is a
            // point at its end.
            let mut point = links.last().expect("the forearm").clone();
            point.length = 0.0;
            point.ndof = 0;
            point.twist = DQuat::IDENTITY;
            point.hinge_set = false;
            point.phantom = true;
            links.push(point);
        }
        let mut links: [Link; ARM_BONES] = links.try_into().expect("eight links");
        match links[RADIUS].ndof {
            1 => {}
            3 => links[RADIUS].set_hinge(local_of(roles.radius)),
            dofs => {
                return Err(IkError::HingeDofs {
                    bone: skeleton.bones[roles.radius - 1].name.clone(),
                    dofs,
                })
            }
        }
        // Where the chain starts and how its base is turned: the root, or the end of the bones
        // below the spine's three (which keep the frame's pose).
        let chain_base = skeleton.bones[roles.spine[0] - 1].parent;
        let mut below = Vec::new();
        let mut j = chain_base;
        while j != 0 {
            below.push(j);
            j = skeleton.bones[j - 1].parent;
        }
        let (mut root_g, mut root_p) = (local_of(0), poses.root[frame]);
        for &j in below.iter().rev() {
            let bone = &skeleton.bones[j - 1];
            root_g = (root_g * local_of(j)).normalize();
            root_p += bone.length * (root_g * bone.direction);
        }
        let mut start = State {
            p: [root_p; ARM_POINTS],
            g: [DQuat::IDENTITY; ARM_BONES],
            local: [DQuat::IDENTITY; ARM_BONES],
            angles: [[0.0; 3]; ARM_BONES],
        };
        let hinge = links[RADIUS].dofs[0];
        let mut chain = ArmChain {
            side,
            base_joint: chain_base,
            reach: links.iter().map(|l| l.length).sum(),
            cone: None,
            active_cone: None,
            prepared_for: None,
            start_read: start,
            start_clamped: start,
            root_g,
            start,
            state: start,
            best: start,
            fwd: [DVec3::ZERO; ARM_POINTS],
            lo: [[0.0; 3]; ARM_BONES],
            hi: [[0.0; 3]; ARM_BONES],
            effector: DVec3::ZERO,
            hinge,
            links,
        };
        // The starting pose: the solved bones' angles read from the frame, the wrist and hand
        // as given; and the same with the angles clamped into the limits. A set hinge's twist
        // moves from the radius to the wrist (the same globals from the wrist on).
        let mut clamped = start;
        for k in 0..ARM_BONES {
            let link = &chain.links[k];
            let read = if link.phantom {
                DQuat::IDENTITY
            } else {
                local_of(link.bone + 1)
            };
            let before = if k > 0 {
                chain.links[k - 1].twist
            } else {
                DQuat::IDENTITY
            };
            let local = twisted(before, read, link.twist.inverse());
            if k < ARM_SOLVED_BONES {
                let mut a = [0.0; 3];
                decompose_into(link.c_inv * local * link.c, link.dofs(), &mut a);
                chain.set_angles(&mut start, k, a);
                for (i, v) in a.iter_mut().enumerate().take(link.ndof) {
                    *v = v.clamp(link.limit_lo[i], link.limit_hi[i]);
                }
                chain.set_angles(&mut clamped, k, a);
            } else {
                chain.set_local(&mut start, k, local);
                chain.set_local(&mut clamped, k, local);
            }
        }
        chain.start_read = start;
        chain.start_clamped = clamped;
        chain.start = clamped;
        chain.state = clamped;
        chain.best = clamped;
        let l = &chain.links;
        // P8 − P5 in the radius frame: radius, wrist and hand with their fixed locals.
        chain.effector = l[RADIUS].length * l[RADIUS].dir
            + start.local[WRIST]
                * (l[WRIST].length * l[WRIST].dir
                    + start.local[HAND] * (l[HAND].length * l[HAND].dir));
        let h = &chain.links[HUMERUS];
        // A file's limits give the cone (ASF); without limits, a human shoulder's where the
        // axis frame is the rest frame (BVH).
        chain.cone = if h.unlimited() && h.c == DQuat::IDENTITY {
            Some(human_shoulder_cone(side))
        } else {
            Cone::from_limits(h.c_inv * h.dir, h.dofs(), &h.limit_lo, &h.limit_hi)
        };
        chain.prepare(&IkOptions::default());
        Ok(chain)
    }

    /// The skeleton's local rotations of the chain's bones after the last solve (a set hinge's
    /// twist given back to the radius), for writing into a motion.
    pub fn bone_locals(&self) -> [DQuat; ARM_BONES] {
        std::array::from_fn(|k| {
            let before = if k > 0 {
                self.links[k - 1].twist
            } else {
                DQuat::IDENTITY
            };
            twisted(before.inverse(), self.state.local[k], self.links[k].twist)
        })
    }

    /// The skeleton's global rotations of the chain's bones after the last solve.
    pub fn bone_globals(&self) -> [DQuat; ARM_BONES] {
        std::array::from_fn(|k| twisted(DQuat::IDENTITY, self.state.g[k], self.links[k].twist))
    }

    /// Whether chain bone `k` stands for no skeleton bone (the hand point of a wrist that ends
    /// the arm).
    pub fn is_phantom(&self, k: usize) -> bool {
        self.links[k].phantom
    }

    /// Whether the chain's angles of bone `k` are its skeleton dofs' as they stand (a set
    /// hinge's are not, nor those of the wrist after it).
    pub fn angles_are_dofs(&self, k: usize) -> bool {
        let twisted = |k: usize| self.links[k].twist != DQuat::IDENTITY;
        !(self.links[k].hinge_set || twisted(k) || (k > 0 && twisted(k - 1)))
    }

    pub(super) fn start_for(&self, options: &IkOptions) -> &State {
        if options.widen_limits_to_start {
            &self.start_read
        } else {
            &self.start_clamped
        }
    }

    /// Sets up a solve: its start, ranges and cone.
    pub(super) fn prepare(&mut self, options: &IkOptions) {
        if self.prepared_for.as_ref() == Some(options) {
            return;
        }
        self.start = *self.start_for(options);
        let (lo, hi) = self.ranges(options);
        self.lo = lo;
        self.hi = hi;
        let start_dir = self.humerus_axis_direction(&self.start.angles[HUMERUS]);
        self.active_cone = self
            .cone
            .filter(|c| options.shoulder_cone && c.excess(start_dir) <= 0.0);
        self.prepared_for = Some(*options);
    }

    /// Sets bone `k`'s angles and places it (its parent must be placed).
    pub(super) fn set_angles(&self, s: &mut State, k: usize, a: [f64; 3]) {
        s.angles[k] = a;
        self.set_local(s, k, self.links[k].local(&a));
    }

    pub(super) fn set_local(&self, s: &mut State, k: usize, local: DQuat) {
        let link = &self.links[k];
        let parent = if k == 0 { self.root_g } else { s.g[k - 1] };
        s.local[k] = local;
        s.g[k] = (parent * local).normalize();
        s.p[k + 1] = s.p[k] + link.length * (s.g[k] * link.dir);
    }

    /// Places the radius at angle `theta` and the wrist and hand after it.
    pub(super) fn set_elbow(&self, s: &mut State, theta: f64) {
        self.set_angles(s, RADIUS, [theta, 0.0, 0.0]);
        self.set_local(s, WRIST, s.local[WRIST]);
        self.set_local(s, HAND, s.local[HAND]);
    }

    /// The dof angles closest to a wanted local rotation, inside the solve's ranges: the
    /// exact Euler angles for three dofs; for fewer, those angles refined so the bone points
    /// where the wanted rotation points it (dropping the missing components alone would not).
    pub(super) fn project_local(&self, k: usize, want: DQuat, reference: &[f64; 3]) -> [f64; 3] {
        let link = &self.links[k];
        let mut a = [0.0; 3];
        decompose_into(link.c_inv * want * link.c, link.dofs(), &mut a);
        for i in 0..link.ndof {
            a[i] = unwrap_near(a[i], reference[i]).clamp(self.lo[k][i], self.hi[k][i]);
        }
        if link.ndof > 0 && link.ndof < 3 {
            let goal = link.c_inv * (want * link.dir);
            self.fit_direction(k, goal, &mut a);
        }
        a
    }

    /// Damped Gauss–Newton on the dof angles of bone `k` so that M·u (its direction in the
    /// axis frame) meets `goal`, each step clamped to the ranges.
    pub(super) fn fit_direction(&self, k: usize, goal: DVec3, a: &mut [f64; 3]) {
        let link = &self.links[k];
        let u = link.c_inv * link.dir;
        let n = link.ndof;
        for _ in 0..4 {
            let mu = compose_dofs(link.dofs(), a) * u;
            let r = mu - goal;
            // ∂(M·u)/∂a_j = (R_n⋯R_{j+1}·e_j) × M·u.
            let mut jac = [DVec3::ZERO; 3];
            let mut after = DQuat::IDENTITY;
            for j in (0..n).rev() {
                jac[j] = (after * channel_axis(link.dofs[j])).cross(mu);
                after *= axis_rotation(link.dofs[j], a[j]);
            }
            let mut m = DMat3::IDENTITY;
            let mut g = DVec3::ZERO;
            for i in 0..n {
                for j in 0..n {
                    let v = jac[i].dot(jac[j]) + if i == j { 1e-6 } else { 0.0 };
                    m.col_mut(j)[i] = v;
                }
                g[i] = jac[i].dot(r);
            }
            let step = -(m.inverse() * g);
            if !step.is_finite() {
                return;
            }
            for i in 0..n {
                a[i] = (a[i] + step[i]).clamp(self.lo[k][i], self.hi[k][i]);
            }
            if step.length_squared() < 1e-20 {
                return;
            }
        }
    }

    /// A random pose the solver's model allows (spine and clavicle within their caps, the
    /// humerus inside its box and cone, the elbow in range; wrist and hand as in the start):
    /// angles for the first [`ARM_SOLVED_BONES`] bones. Its hand is reachable by construction.
    pub fn random_angles<R: rand::Rng>(
        &self,
        rng: &mut R,
        options: &IkOptions,
    ) -> [[f64; 3]; ARM_SOLVED_BONES] {
        let (lo, hi) = self.ranges(options);
        let mut out = [[0.0; 3]; ARM_SOLVED_BONES];
        for (k, a) in out.iter_mut().enumerate() {
            let link = &self.links[k];
            for _ in 0..10_000 {
                for i in 0..link.ndof {
                    let (l, h) = (
                        lo[k][i].max(-std::f64::consts::PI),
                        hi[k][i].min(std::f64::consts::PI),
                    );
                    a[i] = l + (h - l) * rng.random::<f64>();
                }
                let inside = k != HUMERUS
                    || !options.shoulder_cone
                    || self
                        .cone
                        .is_none_or(|c| c.contains(self.humerus_axis_direction(a), 0.0));
                if inside {
                    break;
                }
            }
        }
        out
    }

    /// Forward kinematics of the chain for solved-bone angles (wrist and hand as in the
    /// start): the nine joint positions.
    pub fn positions_for(&self, angles: &[[f64; 3]; ARM_SOLVED_BONES]) -> [DVec3; ARM_POINTS] {
        let mut s = self.start;
        for (k, a) in angles.iter().enumerate() {
            self.set_angles(&mut s, k, *a);
        }
        let (wrist, hand) = (s.local[WRIST], s.local[HAND]);
        self.set_local(&mut s, WRIST, wrist);
        self.set_local(&mut s, HAND, hand);
        s.p
    }
}

/// `before · q · after`, normalised; `q` itself (to the bit) where both are the identity, as
/// on every bone but a set hinge and the one after it.
fn twisted(before: DQuat, q: DQuat, after: DQuat) -> DQuat {
    if before == DQuat::IDENTITY && after == DQuat::IDENTITY {
        q
    } else {
        (before * q * after).normalize()
    }
}
