//! The solve: FABRIK's forward and backward passes with the model's constraints, the spine
//! bending as one, and the observer that traces each pass.

use super::*;

impl ArmChain {
    /// Solves for `target` (metres, world) from the starting pose. The result stays in the
    /// chain (positions, rotations, angles); the outcome says how it went.
    pub fn solve(&mut self, target: DVec3, options: &IkOptions) -> Outcome {
        self.solve_observed(target, options, &mut |_, _, _| {})
    }

    /// [`ArmChain::solve`], recording the chain's nine points as it goes, so that a page
    /// can step through FABRIK one pass at a time: the start, after each forward pass (the
    /// hand on the target, the root pulled off its place), after each backward pass (the
    /// root back in place, every joint inside its limits), the best pose when the last pass
    /// was not it, and after each step of the least-squares finish. The first step is the
    /// start pose and the last is the solution the chain now holds. Allocates (the labels
    /// and the list); [`ArmChain::solve`] does not, and gives the same answer.
    pub fn solve_traced(
        &mut self,
        target: DVec3,
        options: &IkOptions,
    ) -> (Outcome, Vec<TraceStep>) {
        let mut seen = Vec::new();
        let outcome = self.solve_observed(target, options, &mut |event, p, pose| {
            seen.push((event, *p, pose.copied()));
        });
        let steps = seen
            .into_iter()
            .map(|(event, points, pose)| {
                let (kind, iteration, label) = match event {
                    Event::Start => (TraceKind::Start, 0, "start".to_string()),
                    Event::Forward(n) => (TraceKind::Forward, n, format!("forward {n}")),
                    Event::Backward(1) => (TraceKind::Backward, 1, "backward 1 (arm alone)".into()),
                    Event::Backward(n) => (TraceKind::Backward, n, format!("backward {n}")),
                    Event::Best(Some(n)) => {
                        (TraceKind::Best, n, format!("best pose (backward {n})"))
                    }
                    Event::Best(None) => (TraceKind::Best, 0, "best pose (least squares)".into()),
                    Event::LeastLean => (TraceKind::Best, 0, "least lean".into()),
                    Event::LeastSquares(n) => {
                        (TraceKind::LeastSquares, n, format!("least squares {n}"))
                    }
                };
                TraceStep {
                    kind,
                    iteration,
                    label,
                    points,
                    error_m: points[TIP].distance(target),
                    constraints: pose.map(|s| self.constraints_at(&s)),
                }
            })
            .collect();
        (outcome, steps)
    }

    /// The solve, telling `observe` (kind, iteration or step number, the nine points, and the
    /// pose they are when they are one: not after a forward pass) what it does. [`ArmChain::solve`] passes a closure that does nothing, which compiles away.
    pub(super) fn solve_observed(
        &mut self,
        target: DVec3,
        options: &IkOptions,
        observe: &mut impl FnMut(Event, &[DVec3; ARM_POINTS], Option<&State>),
    ) -> Outcome {
        self.prepare(options);
        self.state = self.start;
        observe(Event::Start, &self.state.p, Some(&self.state));
        if !target.is_finite() {
            return Outcome::invalid_target(0);
        }
        let unreachable = target.distance(self.start.p[ROOT]) > self.reach;
        let error = self.state.p[TIP].distance(target);
        if error < options.tolerance_m && !unreachable {
            return Outcome {
                status: ReachStatus::Converged,
                iterations: 0,
                polish_steps: 0,
                error_m: error,
            };
        }
        // Iteration 1 is a backward pass of the arm alone, from where the shoulder is: the
        // spine and clavicle move only when that does not reach (a person reaches with the
        // arm before leaning), and its closed form is exact when the target is in reach of
        // the starting shoulder.
        self.fwd[ELBOW] = self.state.p[ELBOW];
        let mut s = self.state;
        self.place_arm(&mut s, target, options);
        if s.p[TIP].distance(target) < error {
            self.state = s;
        }
        observe(Event::Backward(1), &self.state.p, Some(&self.state));
        let mut best = self.state.p[TIP].distance(target);
        self.best = self.state;
        // Where the best pose came from (a backward pass, or None: the finish), and whether
        // it is the last one observed.
        let mut best_from = Some(1);
        let mut best_is_last = true;
        let mut iterations = 1;
        let mut polish_steps = 0;
        // FABRIK hands over to the least-squares finish when it crawls; if the finish does
        // not get there either, FABRIK resumes from the finish's pose (without handing over
        // again) until it stalls or reaches the cap, and the finish has a last go.
        let mut crawl = options.polish_steps > 0;
        let status = loop {
            let mut stalls = 0;
            let mut crawled = false;
            let mut status = loop {
                if best < options.tolerance_m {
                    break ReachStatus::Converged;
                }
                if iterations >= options.max_iterations {
                    break ReachStatus::Capped;
                }
                iterations += 1;
                self.forward(target);
                observe(Event::Forward(iterations), &self.fwd, None);
                self.backward(target, options);
                observe(
                    Event::Backward(iterations),
                    &self.state.p,
                    Some(&self.state),
                );
                let e = self.state.p[TIP].distance(target);
                if !e.is_finite() {
                    // Cannot happen with finite input; keep the best finite pose.
                    break ReachStatus::Stalled;
                }
                let before = best;
                best_is_last = e < best;
                if e < best {
                    best = e;
                    self.best = self.state;
                    best_from = Some(iterations);
                }
                if best < options.tolerance_m {
                    continue;
                }
                stalls = if e < before * (1.0 - options.stall_fraction) {
                    0
                } else {
                    stalls + 1
                };
                if stalls >= options.stall_iterations {
                    break ReachStatus::Stalled;
                }
                // Crawling: FABRIK converges linearly, and slowly where the limits bind
                // (the spine and clavicle at their caps, the humerus at its twist limit);
                // the least-squares finish gets there in far fewer steps for the work.
                if crawl
                    && options.crawl_fraction > 0.0
                    && e >= before * (1.0 - options.crawl_fraction)
                {
                    crawled = true;
                    break ReachStatus::Stalled;
                }
            };
            self.state = self.best;
            if !best_is_last {
                observe(Event::Best(best_from), &self.state.p, Some(&self.state));
                best_is_last = true;
            }
            if status != ReachStatus::Converged && options.polish_steps > 0 {
                let mut s = self.state;
                let mut step = polish_steps;
                polish_steps += self.polish(
                    &mut s,
                    target,
                    options,
                    true,
                    options.polish_steps,
                    &mut |pose| {
                        step += 1;
                        observe(Event::LeastSquares(step), &pose.p, Some(pose));
                    },
                );
                let e = s.p[TIP].distance(target);
                if e < best {
                    best = e;
                    self.state = s;
                    self.best = s;
                    best_from = None;
                    if e < options.tolerance_m {
                        status = ReachStatus::Converged;
                    }
                }
            }
            if !crawled || status == ReachStatus::Converged {
                break status;
            }
            crawl = false;
        };
        if options.least_lean && status == ReachStatus::Converged && !unreachable {
            if let Some(s) = self.least_lean(target, options) {
                best = s.p[TIP].distance(target);
                self.state = s;
                self.best = s;
                observe(Event::LeastLean, &self.state.p, Some(&self.state));
            }
        }
        Outcome {
            status: if unreachable {
                ReachStatus::Unreachable
            } else {
                status
            },
            iterations,
            polish_steps,
            error_m: best,
        }
    }

    /// The solution (the chain's state) with its spine taken back to the least bend that
    /// reaches: none if a whole solve with the spine held (the clavicle and arm alone)
    /// converges; else the least share t of its bend from the start (each spine dof at
    /// start + t·(solved − start)) at which the arm, the clavicle as solved and the humerus
    /// and elbow placed in closed form (and finished by a few least-squares steps on the arm
    /// alone), still reaches, by bisection on t (t = 1 is the solution itself). `None` when
    /// the spine did not bend or no smaller share reaches.
    pub(super) fn least_lean(&mut self, target: DVec3, options: &IkOptions) -> Option<State> {
        let solved = self.state;
        if solved.angles[..SPINE] == self.start.angles[..SPINE] {
            return None;
        }
        // The spine held: a whole solve of the clavicle and arm alone.
        let upright = IkOptions {
            spine_cap_deg: 0.0,
            least_lean: false,
            ..*options
        };
        let alone = self.solve(target, &upright).status.is_success();
        let upright_state = self.state;
        self.prepare(options);
        self.state = solved;
        if alone {
            return Some(upright_state);
        }
        // The swivel the closed form prefers: the solution's elbow.
        self.fwd[ELBOW] = solved.p[ELBOW];
        let arm = self.links[HUMERUS].length + self.effector.length();
        let reaches = |t: f64| -> Option<State> {
            let mut s = solved;
            for k in 0..SPINE {
                let mut a = self.start.angles[k];
                for (i, v) in a.iter_mut().enumerate().take(self.links[k].ndof) {
                    *v += t * (solved.angles[k][i] - *v);
                }
                self.set_angles(&mut s, k, a);
            }
            for k in SPINE..=RADIUS {
                self.set_angles(&mut s, k, solved.angles[k]);
            }
            self.set_local(&mut s, WRIST, solved.local[WRIST]);
            self.set_local(&mut s, HAND, solved.local[HAND]);
            // Out of the arm's length from this shoulder: no need to place it.
            if s.p[SHOULDER].distance(target) > arm + options.tolerance_m {
                return None;
            }
            self.place_arm(&mut s, target, options);
            if s.p[TIP].distance(target) >= options.tolerance_m {
                self.polish(&mut s, target, options, false, REFINE_STEPS, &mut |_| {});
            }
            (s.p[TIP].distance(target) < options.tolerance_m).then_some(s)
        };
        let (mut lo, mut hi) = (0.0, 1.0);
        let mut found = None;
        for _ in 0..LEAN_BISECTIONS {
            let mid = 0.5 * (lo + hi);
            match reaches(mid) {
                Some(s) => {
                    hi = mid;
                    found = Some(s);
                }
                None => lo = mid,
            }
        }
        found
    }

    /// FABRIK's forward pass, from the hand to the root. The arm (shoulder to hand) was
    /// left by the last backward pass as close to the target as its limits allow from that
    /// shoulder, so the forward pass moves it as a whole: translated until the hand is on
    /// the target. The shoulder's proposal then says where the arm, as it can be, would
    /// need its root. From there the clavicle and spine are pulled point by point.
    pub(super) fn forward(&mut self, target: DVec3) {
        let s = &self.state;
        let f = &mut self.fwd;
        let shift = target - s.p[TIP];
        for (f, p) in f[HUMERUS..].iter_mut().zip(&s.p[HUMERUS..]) {
            *f = *p + shift;
        }
        for i in (0..HUMERUS).rev() {
            let link = &self.links[i];
            let fallback = -(s.g[i] * link.dir);
            f[i] = f[i + 1] + link.length * unit_or(s.p[i] - f[i + 1], fallback);
        }
    }

    /// FABRIK's backward pass, from the root out, with each joint projected into its allowed
    /// region as it is placed. Every bone is placed from its dof angles, so the pose this
    /// pass leaves is exactly what forward kinematics of those angles gives.
    pub(super) fn backward(&mut self, target: DVec3, options: &IkOptions) {
        let mut s = self.state;
        s.p[ROOT] = self.start.p[ROOT];
        match options.spine {
            SpineMode::Coherent => self.spine_coherent(&mut s),
            SpineMode::PerBone => {
                for k in 0..SPINE {
                    let want = self.fwd[k + 1] - s.p[k];
                    self.point_bone(&mut s, k, want);
                }
            }
        }
        let want = self.fwd[SHOULDER] - s.p[SPINE_TOP];
        self.point_bone(&mut s, CLAVICLE, want);
        self.place_arm(&mut s, target, options);
        self.state = s;
    }

    /// The spine bends as one: the turn about the root that takes the thorax's end toward
    /// its forward-pass place is shared evenly by lowerback, upperback and thorax (the same
    /// world rotation at each joint), so the three cannot bend against each other — the
    /// zig-zag that per-bone FABRIK makes near a fixed root.
    pub(super) fn spine_coherent(&self, s: &mut State) {
        let p0 = s.p[ROOT];
        let v_old = s.p[SPINE_TOP] - p0;
        let (axis, phi) = arc(v_old, self.fwd[SPINE_TOP] - p0).to_axis_angle();
        // Turning every joint by α moves the thorax's end by α·axis × (l1 + 2·l2 + 3·l3)
        // (to first order); pick α so that matches the wanted turn φ·axis × v_old.
        let w = (s.p[LOWERBACK_END] - p0)
            + 2.0 * (s.p[UPPERBACK_END] - s.p[LOWERBACK_END])
            + 3.0 * (s.p[SPINE_TOP] - s.p[UPPERBACK_END]);
        let den = axis.cross(w).length();
        let alpha = if den > 1e-12 && phi.is_finite() {
            phi * axis.cross(v_old).length() / den
        } else {
            0.0
        };
        let r = DQuat::from_axis_angle(unit_or(axis, DVec3::X), alpha);
        self.bend_spine(s, r);
    }

    /// Turns each spine joint by the world rotation `r` (new globals R^(k+1)·G_k, so the new
    /// locals are G_(k−1)⁻¹·R·G_k), each read back inside its range; the clavicle and the
    /// rest follow with their locals.
    pub(super) fn bend_spine(&self, s: &mut State, r: DQuat) {
        let mut parent_old = self.root_g;
        for k in 0..SPINE {
            let g_old = s.g[k];
            let want = parent_old.inverse() * r * g_old;
            parent_old = g_old;
            let a = self.project_local(k, want, &s.angles[k]);
            self.set_angles(s, k, a);
        }
    }

    /// Points bone `k` along `want` (world): its new global rotation is the shortest arc from
    /// its old direction to `want` times its old global rotation (keeping its twist), read
    /// back as angles inside the ranges.
    pub(super) fn point_bone(&self, s: &mut State, k: usize, want: DVec3) {
        let link = &self.links[k];
        let g_old = s.g[k];
        let g_new = arc(g_old * link.dir, want) * g_old;
        let parent = if k == 0 { self.root_g } else { s.g[k - 1] };
        let a = self.project_local(k, parent.inverse() * g_new, &s.angles[k]);
        self.set_angles(s, k, a);
    }
}
