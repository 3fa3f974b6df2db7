//! The skeleton's arm as a FABRIK chain with the model constraints of Aristidou,
//! Chrysanthou & Lasenby (2016). See the module docs of [`super`] for the model.

use super::rot::{
    arc, best_in_range, channel_axis, compose_dofs, decompose_into, unit_or, unwrap_near, Cone,
};
use super::{IkError, IkOptions, Outcome, ReachStatus, Side, SpineMode, TraceKind, TraceStep};
use crate::fk::LocalPoses;
use crate::skeleton::{axis_rotation, Channel, Skeleton};
use glam::{DMat3, DQuat, DVec3};

/// Points of the arm chain: the root, then the end points of [`ARM_BONES`] bones.
pub const ARM_POINTS: usize = 9;
/// Bones of the arm chain, root side first.
pub const ARM_BONES: usize = 8;

const CLAVICLE: usize = 3;
const HUMERUS: usize = 4;
const RADIUS: usize = 5;
const WRIST: usize = 6;
const HAND: usize = 7;
/// Bones 0..SPINE are lowerback, upperback, thorax.
const SPINE: usize = 3;
/// The swivel search's coarse step, and the precision of the boundary after it: 15°/2⁶ ≈
/// 0.2° (what six bisections gave; `boundary` gets there in two or three checks, and stops
/// after at most six rounds). A 5° step solved no more of the test targets and cost a third
/// more time; 30° or 45° steps saved little and lost targets.
const SWIVEL_STEP_DEG: f64 = 15.0;
const SWIVEL_BISECTIONS: usize = 6;
/// Most least-squares steps of the arm's fallback when no swivel is inside the limits (8
/// solved no more targets once the finish had its active set and the crawl handover, and
/// cost a fifth more time).
const REFINE_STEPS: usize = 4;
/// The polish's dofs: spine bend (3), clavicle (2), humerus (3), elbow (1); the arm's
/// start at `POLISH_ARM`.
const POLISH_DOFS: usize = 9;
const POLISH_ARM: usize = 5;
/// Bones whose angles the solver changes (spine, clavicle, humerus, radius); the wrist and
/// hand keep the caller's local rotations.
pub const ARM_SOLVED_BONES: usize = 6;

/// What the solve tells its observer (see [`ArmChain::solve_traced`]).
#[derive(Debug, Clone, Copy)]
enum Event {
    Start,
    Forward(usize),
    Backward(usize),
    /// Back to the best pose: that of a backward pass, or (None) of the finish.
    Best(Option<usize>),
    LeastSquares(usize),
}

/// The chain's bone names for a side: the spine is shared, the arm is `l*` or `r*`.
pub fn arm_bone_names(side: Side) -> [String; ARM_BONES] {
    let s = match side {
        Side::Left => "l",
        Side::Right => "r",
    };
    [
        "lowerback".to_string(),
        "upperback".to_string(),
        "thorax".to_string(),
        format!("{s}clavicle"),
        format!("{s}humerus"),
        format!("{s}radius"),
        format!("{s}wrist"),
        format!("{s}hand"),
    ]
}

/// What the solver needs of one skeleton bone.
#[derive(Debug, Clone, PartialEq)]
struct Link {
    bone: usize,
    /// Unit direction in the global rest frame, and length (metres).
    dir: DVec3,
    length: f64,
    /// C and C⁻¹ (the bone's `axis` frame).
    c: DQuat,
    c_inv: DQuat,
    dofs: [Channel; 3],
    ndof: usize,
    /// ASF limits, radians (infinite where the file says so).
    limit_lo: [f64; 3],
    limit_hi: [f64; 3],
}

impl Link {
    fn dofs(&self) -> &[Channel] {
        &self.dofs[..self.ndof]
    }
    /// L = C·M·C⁻¹ for dof angles.
    fn local(&self, angles: &[f64; 3]) -> DQuat {
        (self.c * compose_dofs(self.dofs(), angles) * self.c_inv).normalize()
    }
}

/// One configuration of the chain: positions, global and local rotations, dof angles.
#[derive(Debug, Clone, Copy, PartialEq)]
struct State {
    p: [DVec3; ARM_POINTS],
    g: [DQuat; ARM_BONES],
    local: [DQuat; ARM_BONES],
    angles: [[f64; 3]; ARM_BONES],
}

/// The chain root → lowerback → upperback → thorax → clavicle → humerus → radius → wrist →
/// hand of one side, read from a skeleton and one frame of local poses, with the scratch
/// space its solves reuse (no allocation per solve).
#[derive(Debug, Clone)]
pub struct ArmChain {
    side: Side,
    links: [Link; ARM_BONES],
    /// The root's global rotation (the chain's root does not move or turn).
    root_g: DQuat,
    /// Σd, metres.
    reach: f64,
    /// The starting pose as read (solved bones' angles decomposed from the frame's locals,
    /// possibly outside their limits), and with those angles clamped into the limits.
    start_read: State,
    start_clamped: State,
    /// The one the current solve starts from (chosen by the options).
    start: State,
    state: State,
    best: State,
    /// Forward-pass positions.
    fwd: [DVec3; ARM_POINTS],
    /// Ranges of the current solve: ASF limits, narrowed around the start for the spine
    /// and clavicle.
    lo: [[f64; 3]; ARM_BONES],
    hi: [[f64; 3]; ARM_BONES],
    /// The hand's end relative to the elbow, in the radius's frame: P8 − P5 = G_radius · e.
    /// Constant because the wrist and hand keep their local rotations.
    effector: DVec3,
    /// The elbow hinge: the radius's one dof.
    hinge: Channel,
    /// The humerus's elliptical cone, in its axis frame, when its limits define one.
    cone: Option<Cone>,
    /// The cone the current solve uses (none when turned off, or when widened limits must
    /// admit a start outside it).
    active_cone: Option<Cone>,
    /// The options the start, ranges and cone above were set up for (a solve with the same
    /// options skips setting them up again).
    prepared_for: Option<IkOptions>,
}

impl ArmChain {
    /// Reads the chain of `side` from `skeleton` and frame `frame` of `poses`. Fails when a
    /// bone is missing, the bones do not form that path, or the radius is not a one-dof hinge.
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
        let names = arm_bone_names(side);
        let mut links = Vec::with_capacity(ARM_BONES);
        let mut parent_joint = 0;
        for name in &names {
            let b = skeleton
                .bone_index(name)
                .ok_or_else(|| IkError::MissingBone { name: name.clone() })?;
            let bone = &skeleton.bones[b];
            if bone.parent != parent_joint {
                return Err(IkError::NotAChain { bone: name.clone() });
            }
            parent_joint = b + 1;
            let mut dofs = [Channel::Rx; 3];
            let mut lo = [0.0; 3];
            let mut hi = [0.0; 3];
            let rot: Vec<usize> = (0..bone.dofs.len())
                .filter(|&k| bone.dofs[k].is_rotation())
                .take(3)
                .collect();
            for (i, &k) in rot.iter().enumerate() {
                dofs[i] = bone.dofs[k];
                let (l, h) = bone
                    .limits
                    .get(k)
                    .copied()
                    .unwrap_or((-f64::INFINITY, f64::INFINITY));
                lo[i] = l.min(h);
                hi[i] = h.max(l);
            }
            let dir = bone.direction.try_normalize().unwrap_or(DVec3::X);
            links.push(Link {
                bone: b,
                dir,
                length: bone.length.max(0.0),
                c: bone.axis_rotation,
                c_inv: bone.axis_rotation.inverse(),
                dofs,
                ndof: rot.len(),
                limit_lo: lo,
                limit_hi: hi,
            });
        }
        let links: [Link; ARM_BONES] = links.try_into().expect("eight links");
        if links[RADIUS].ndof != 1 {
            return Err(IkError::HingeDofs {
                bone: names[RADIUS].clone(),
                dofs: links[RADIUS].ndof,
            });
        }
        let base = frame * poses.joints;
        let root_g = poses.local[base].normalize();
        let mut start = State {
            p: [poses.root[frame]; ARM_POINTS],
            g: [DQuat::IDENTITY; ARM_BONES],
            local: [DQuat::IDENTITY; ARM_BONES],
            angles: [[0.0; 3]; ARM_BONES],
        };
        let hinge = links[RADIUS].dofs[0];
        let mut chain = ArmChain {
            side,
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
        // as given; and the same with the angles clamped into the limits.
        let mut clamped = start;
        for k in 0..ARM_BONES {
            let link = &chain.links[k];
            let local = poses.local[base + link.bone + 1].normalize();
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
        chain.cone = Cone::from_limits(h.c_inv * h.dir, h.dofs(), &h.limit_lo, &h.limit_hi);
        chain.prepare(&IkOptions::default());
        Ok(chain)
    }

    pub fn side(&self) -> Side {
        self.side
    }
    /// Σd: the chain's length from the root to the hand's end, metres.
    pub fn reach(&self) -> f64 {
        self.reach
    }
    /// Skeleton bone indices of the chain, root side first.
    pub fn bones(&self) -> [usize; ARM_BONES] {
        std::array::from_fn(|k| self.links[k].bone)
    }
    /// Joint indices of the chain's points: the root (0), then each bone's end.
    pub fn joints(&self) -> [usize; ARM_POINTS] {
        std::array::from_fn(|k| {
            if k == 0 {
                0
            } else {
                self.links[k - 1].bone + 1
            }
        })
    }
    /// Segment lengths d1 … d8.
    pub fn lengths(&self) -> [f64; ARM_BONES] {
        std::array::from_fn(|k| self.links[k].length)
    }
    /// Joint positions of the last solve (or of the start before any).
    pub fn positions(&self) -> &[DVec3; ARM_POINTS] {
        &self.state.p
    }
    /// Joint positions of the starting pose.
    pub fn start_positions(&self) -> &[DVec3; ARM_POINTS] {
        &self.start.p
    }
    /// Local rotations of the chain's bones after the last solve.
    pub fn locals(&self) -> &[DQuat; ARM_BONES] {
        &self.state.local
    }
    /// Global rotations of the chain's bones after the last solve.
    pub fn globals(&self) -> &[DQuat; ARM_BONES] {
        &self.state.g
    }
    /// Dof angles (radians, in each bone's dof order; unused slots 0) after the last solve.
    pub fn angles(&self) -> &[[f64; 3]; ARM_BONES] {
        &self.state.angles
    }
    /// Dof angles of the starting pose.
    pub fn start_angles(&self) -> &[[f64; 3]; ARM_BONES] {
        &self.start.angles
    }
    /// Local rotations of the chain's bones in the starting pose.
    pub fn start_locals(&self) -> &[DQuat; ARM_BONES] {
        &self.start.local
    }
    /// Global rotations of the chain's bones in the starting pose.
    pub fn start_globals(&self) -> &[DQuat; ARM_BONES] {
        &self.start.g
    }
    /// The root's global rotation (fixed: the chain's root neither moves nor turns).
    pub fn root_rotation(&self) -> DQuat {
        self.root_g
    }
    /// The elbow angle (radius dof, radians) after the last solve.
    pub fn elbow_angle(&self) -> f64 {
        self.state.angles[RADIUS][0]
    }
    /// The ASF range of the elbow hinge, radians.
    pub fn elbow_limits(&self) -> (f64, f64) {
        (
            self.links[RADIUS].limit_lo[0],
            self.links[RADIUS].limit_hi[0],
        )
    }
    /// The range each solved dof is held to under `options`: the ASF limits (widened to
    /// include the start when `options.widen_limits_to_start`), the spine and clavicle
    /// narrowed to the start ± their caps. `(lo, hi)`, radians, `[bone][dof]`.
    pub fn ranges(&self, options: &IkOptions) -> ([[f64; 3]; ARM_BONES], [[f64; 3]; ARM_BONES]) {
        let start = self.start_for(options);
        let mut lo = [[0.0; 3]; ARM_BONES];
        let mut hi = [[0.0; 3]; ARM_BONES];
        for (k, link) in self.links.iter().enumerate() {
            let cap = if k < SPINE {
                options.spine_cap_deg.to_radians()
            } else if k == CLAVICLE {
                options.clavicle_cap_deg.to_radians()
            } else {
                f64::INFINITY
            };
            for i in 0..link.ndof {
                let s = start.angles[k][i];
                let (l, h) = (link.limit_lo[i].min(s), link.limit_hi[i].max(s));
                lo[k][i] = l.max(s - cap);
                hi[k][i] = h.min(s + cap);
            }
        }
        (lo, hi)
    }

    /// Whether the frame's pose has a solved dof outside its ASF limits.
    pub fn start_outside_limits(&self) -> bool {
        self.start_read.angles != self.start_clamped.angles
    }

    fn start_for(&self, options: &IkOptions) -> &State {
        if options.widen_limits_to_start {
            &self.start_read
        } else {
            &self.start_clamped
        }
    }

    /// The humerus's cone (axis frame), if its limits give one.
    pub fn shoulder_cone(&self) -> Option<Cone> {
        self.cone
    }
    /// Direction of the humerus in its axis frame for dof angles `a` (what the cone bounds).
    pub fn humerus_axis_direction(&self, a: &[f64; 3]) -> DVec3 {
        let h = &self.links[HUMERUS];
        compose_dofs(h.dofs(), a) * (h.c_inv * h.dir)
    }

    /// Sets up a solve: its start, ranges and cone.
    fn prepare(&mut self, options: &IkOptions) {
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
    fn set_angles(&self, s: &mut State, k: usize, a: [f64; 3]) {
        s.angles[k] = a;
        self.set_local(s, k, self.links[k].local(&a));
    }

    fn set_local(&self, s: &mut State, k: usize, local: DQuat) {
        let link = &self.links[k];
        let parent = if k == 0 { self.root_g } else { s.g[k - 1] };
        s.local[k] = local;
        s.g[k] = (parent * local).normalize();
        s.p[k + 1] = s.p[k] + link.length * (s.g[k] * link.dir);
    }

    /// Places the radius at angle `theta` and the wrist and hand after it.
    fn set_elbow(&self, s: &mut State, theta: f64) {
        self.set_angles(s, RADIUS, [theta, 0.0, 0.0]);
        self.set_local(s, WRIST, s.local[WRIST]);
        self.set_local(s, HAND, s.local[HAND]);
    }

    /// The dof angles closest to a wanted local rotation, inside the solve's ranges: the
    /// exact Euler angles for three dofs; for fewer, those angles refined so the bone points
    /// where the wanted rotation points it (dropping the missing components alone would not).
    fn project_local(&self, k: usize, want: DQuat, reference: &[f64; 3]) -> [f64; 3] {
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
    fn fit_direction(&self, k: usize, goal: DVec3, a: &mut [f64; 3]) {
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

    /// Solves for `target` (metres, world) from the starting pose. The result stays in the
    /// chain (positions, rotations, angles); the outcome says how it went.
    pub fn solve(&mut self, target: DVec3, options: &IkOptions) -> Outcome {
        self.solve_observed(target, options, &mut |_, _| {})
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
        let mut steps = Vec::new();
        let outcome = self.solve_observed(target, options, &mut |event, p| {
            let (kind, iteration, label) = match event {
                Event::Start => (TraceKind::Start, 0, "start".to_string()),
                Event::Forward(n) => (TraceKind::Forward, n, format!("forward {n}")),
                Event::Backward(1) => (TraceKind::Backward, 1, "backward 1 (arm alone)".into()),
                Event::Backward(n) => (TraceKind::Backward, n, format!("backward {n}")),
                Event::Best(Some(n)) => (TraceKind::Best, n, format!("best pose (backward {n})")),
                Event::Best(None) => (TraceKind::Best, 0, "best pose (least squares)".into()),
                Event::LeastSquares(n) => {
                    (TraceKind::LeastSquares, n, format!("least squares {n}"))
                }
            };
            steps.push(TraceStep {
                kind,
                iteration,
                label,
                points: *p,
                error_m: p[ARM_POINTS - 1].distance(target),
            });
        });
        (outcome, steps)
    }

    /// The solve, telling `observe` (kind, iteration or step number, the nine points) what
    /// it does. [`ArmChain::solve`] passes a closure that does nothing, which compiles away.
    fn solve_observed(
        &mut self,
        target: DVec3,
        options: &IkOptions,
        observe: &mut impl FnMut(Event, &[DVec3; ARM_POINTS]),
    ) -> Outcome {
        self.prepare(options);
        self.state = self.start;
        observe(Event::Start, &self.state.p);
        if !target.is_finite() {
            return Outcome::invalid_target(0);
        }
        let unreachable = target.distance(self.start.p[0]) > self.reach;
        let error = self.state.p[ARM_POINTS - 1].distance(target);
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
        self.fwd[5] = self.state.p[5];
        let mut s = self.state;
        self.place_arm(&mut s, target, options);
        if s.p[ARM_POINTS - 1].distance(target) < error {
            self.state = s;
        }
        observe(Event::Backward(1), &self.state.p);
        let mut best = self.state.p[ARM_POINTS - 1].distance(target);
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
                observe(Event::Forward(iterations), &self.fwd);
                self.backward(target, options);
                observe(Event::Backward(iterations), &self.state.p);
                let e = self.state.p[ARM_POINTS - 1].distance(target);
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
                observe(Event::Best(best_from), &self.state.p);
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
                    &mut |p| {
                        step += 1;
                        observe(Event::LeastSquares(step), p);
                    },
                );
                let e = s.p[ARM_POINTS - 1].distance(target);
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

    /// FABRIK's forward pass, from the hand to the root. The arm (shoulder to hand) was
    /// left by the last backward pass as close to the target as its limits allow from that
    /// shoulder, so the forward pass moves it as a whole: translated until the hand is on
    /// the target. The shoulder's proposal then says where the arm, as it can be, would
    /// need its root. From there the clavicle and spine are pulled point by point.
    fn forward(&mut self, target: DVec3) {
        let s = &self.state;
        let f = &mut self.fwd;
        let shift = target - s.p[8];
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
    fn backward(&mut self, target: DVec3, options: &IkOptions) {
        let mut s = self.state;
        s.p[0] = self.start.p[0];
        match options.spine {
            SpineMode::Coherent => self.spine_coherent(&mut s),
            SpineMode::PerBone => {
                for k in 0..SPINE {
                    let want = self.fwd[k + 1] - s.p[k];
                    self.point_bone(&mut s, k, want);
                }
            }
        }
        let want = self.fwd[4] - s.p[3];
        self.point_bone(&mut s, CLAVICLE, want);
        self.place_arm(&mut s, target, options);
        self.state = s;
    }

    /// The spine bends as one: the turn about the root that takes the thorax's end toward
    /// its forward-pass place is shared evenly by lowerback, upperback and thorax (the same
    /// world rotation at each joint), so the three cannot bend against each other — the
    /// zig-zag that per-bone FABRIK makes near a fixed root.
    fn spine_coherent(&self, s: &mut State) {
        let p0 = s.p[0];
        let v_old = s.p[3] - p0;
        let (axis, phi) = arc(v_old, self.fwd[3] - p0).to_axis_angle();
        // Turning every joint by α moves the thorax's end by α·axis × (l1 + 2·l2 + 3·l3)
        // (to first order); pick α so that matches the wanted turn φ·axis × v_old.
        let w = (s.p[1] - p0) + 2.0 * (s.p[2] - s.p[1]) + 3.0 * (s.p[3] - s.p[2]);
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
    fn bend_spine(&self, s: &mut State, r: DQuat) {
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
    fn point_bone(&self, s: &mut State, k: usize, want: DVec3) {
        let link = &self.links[k];
        let g_old = s.g[k];
        let g_new = arc(g_old * link.dir, want) * g_old;
        let parent = if k == 0 { self.root_g } else { s.g[k - 1] };
        let a = self.project_local(k, parent.inverse() * g_new, &s.angles[k]);
        self.set_angles(s, k, a);
    }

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
    fn place_arm(&self, s: &mut State, target: DVec3, options: &IkOptions) {
        let link = &self.links[HUMERUS];
        let parent = s.g[CLAVICLE];
        let g_old = s.g[HUMERUS];
        let reference = s.angles[HUMERUS];
        let to_target = target - s.p[4];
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
            let wanted = (self.fwd[5] - s.p[4]).reject_from_normalized(axis);
            let psi0 = if elbow0.length_squared() > 1e-18 && wanted.length_squared() > 1e-18 {
                axis.dot(elbow0.cross(wanted)).atan2(elbow0.dot(wanted))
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
        if !inside_limits && s.p[ARM_POINTS - 1].distance(target) >= options.tolerance_m {
            self.polish(s, target, options, false, REFINE_STEPS, &mut |_| {});
        }
    }

    /// The elbow angle inside its range at which the hand is `distance` from the shoulder
    /// (the nearest achievable when none is): |L1·u + L_r(θ)·e| = distance is
    /// A + B·cos(θ + δ) = distance², two roots, the one nearer `current` when both are in
    /// range.
    fn elbow_for_distance(&self, distance: f64, current: f64) -> f64 {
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
        let length_at = |t: f64| (a + b * (t + d).cos()).max(0.0).sqrt();
        if b.abs() < 1e-12 {
            return current.clamp(lo, hi);
        }
        let c = ((distance * distance - a) / b).clamp(-1.0, 1.0);
        let root = c.acos();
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

    /// Damped least squares (Levenberg–Marquardt) on the solved dof angles, each step
    /// clamped to the ranges, the humerus kept in its cone and the spine bent as one (a
    /// shared world rotation at its three joints, so no zig-zag). With `shoulder` false only
    /// the arm moves (humerus, elbow): the fallback when no swivel keeps the humerus inside
    /// its limits, where the projected pose can be far from the best the arm can do from
    /// this shoulder. With `shoulder` true the spine and clavicle join: the finish for
    /// targets at the edge of the limits, where FABRIK's shoulder updates crawl. Returns the
    /// steps taken.
    fn polish(
        &self,
        s: &mut State,
        target: DVec3,
        options: &IkOptions,
        shoulder: bool,
        steps: usize,
        on_step: &mut impl FnMut(&[DVec3; ARM_POINTS]),
    ) -> usize {
        let first = if shoulder { 0 } else { POLISH_ARM };
        let n = POLISH_DOFS - first;
        let mut error = s.p[ARM_POINTS - 1].distance(target);
        let mut lambda = 1e-3;
        let mut taken = 0;
        while taken < steps && error >= options.tolerance_m * 0.5 {
            let mut jac = self.polish_jacobian(s);
            let r = s.p[ARM_POINTS - 1] - target;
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
                let e = trial.p[ARM_POINTS - 1].distance(target);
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
            on_step(&s.p);
        }
        taken
    }

    /// Active set: a dof at a limit of its range whose descent direction (−∂½|r|²/∂a)
    /// points out of the range is frozen for the step (its column zeroed), so the step is
    /// spent on the dofs that can move instead of being clamped away.
    fn freeze_bound_dofs(&self, s: &State, jac: &mut [DVec3; POLISH_DOFS], r: DVec3) {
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
    fn polish_jacobian(&self, s: &State) -> [DVec3; POLISH_DOFS] {
        let hand = s.p[ARM_POINTS - 1];
        let mut jac = [DVec3::ZERO; POLISH_DOFS];
        let lever = 3.0 * hand - s.p[0] - s.p[1] - s.p[2];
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
        jac[POLISH_DOFS - 1] = hinge.cross(hand - s.p[5]);
        jac
    }

    /// The state after a polish step (inside the ranges and the cone).
    fn polish_apply(&self, s: &State, step: &[f64; POLISH_DOFS], shoulder: bool) -> State {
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

    /// How far a humerus rotation M (its dof rotation, in its axis frame: C⁻¹·local·C) is
    /// outside its limits, two ways: the violation (radians beyond the box, summed over the
    /// dofs, plus beyond the cone when it is on; 0 inside) and the signed margin (the
    /// largest signed excess over the limits: ≤ 0 exactly when inside, and continuous
    /// across the boundary, so a root finder can find where it crosses).
    fn humerus_limits_axis(&self, m: DQuat, reference: &[f64; 3]) -> (f64, f64) {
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
    fn place_elbow(&self, s: &mut State, target: DVec3) {
        let rad = &self.links[RADIUS];
        let frame = s.g[HUMERUS] * rad.c;
        let tau = frame.inverse() * (target - s.p[5]);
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

/// A vector in polar coordinates about a rotation channel's axis: (angle in the plane the
/// channel turns, distance from the axis, component along it). Turning about the channel
/// by θ adds θ to the angle.
fn plane_coords(channel: Channel, v: DVec3) -> (f64, f64, f64) {
    match channel {
        Channel::Rx => (v.z.atan2(v.y), v.y.hypot(v.z), v.x),
        Channel::Ry => (v.x.atan2(v.z), v.z.hypot(v.x), v.y),
        _ => (v.y.atan2(v.x), v.x.hypot(v.y), v.z),
    }
}

/// The limit boundary between swivels `outside` (margin `m_out` > 0) and `inside` (margin
/// `m_in` ≤ 0), to within the bisection's precision (`SWIVEL_STEP_DEG`/2^`SWIVEL_BISECTIONS`);
/// returns the inside end. Regula falsi on the signed margin, each interpolated point
/// followed by a probe one tolerance toward the far end of the bracket: the margin is
/// smooth near the boundary, so the first interpolation usually lands within the tolerance
/// and the probe closes the bracket — two evaluations where bisection took six. Bisects
/// when interpolation would not shrink the bracket; never more evaluations than bisection's
/// twice over.
fn boundary(outside: f64, m_out: f64, inside: f64, m_in: f64, margin: impl Fn(f64) -> f64) -> f64 {
    let (mut out, mut inn) = ((outside, m_out), (inside, m_in));
    let tolerance = SWIVEL_STEP_DEG.to_radians() / (1u32 << SWIVEL_BISECTIONS) as f64;
    // A new point replaces the end of the bracket on its side.
    let place = |x: f64, m: f64, out: &mut (f64, f64), inn: &mut (f64, f64)| {
        if m <= 0.0 {
            *inn = (x, m);
        } else {
            *out = (x, m);
        }
    };
    for _ in 0..SWIVEL_BISECTIONS {
        let ((xo, mo), (xi, mi)) = (out, inn);
        if (xi - xo).abs() <= tolerance {
            break;
        }
        let (lo, hi) = (xo.min(xi), xo.max(xi));
        let mut x = if mo - mi > 0.0 {
            xi + (xo - xi) * mi / (mi - mo)
        } else {
            f64::NAN
        };
        if !(x > lo + 0.5 * tolerance && x < hi - 0.5 * tolerance) {
            x = 0.5 * (lo + hi);
        }
        let m = margin(x);
        place(x, m, &mut out, &mut inn);
        // The probe: one tolerance from x toward the other end, if that is still inside
        // the bracket.
        let other = if m <= 0.0 { out.0 } else { inn.0 };
        if (other - x).abs() > tolerance {
            let probe = x + tolerance.copysign(other - x);
            place(probe, margin(probe), &mut out, &mut inn);
        }
    }
    inn.0
}

/// Solves `m·x = b` for the leading `n`×`n` block in place (Gaussian elimination with
/// partial pivoting; `b` becomes x). False when the matrix is singular.
fn solve_dense<const N: usize>(m: &mut [[f64; N]; N], b: &mut [f64; N], n: usize) -> bool {
    for col in 0..n {
        let pivot = (col..n)
            .max_by(|&i, &j| m[i][col].abs().total_cmp(&m[j][col].abs()))
            .unwrap_or(col);
        let p = m[pivot][col].abs();
        if p.is_nan() || p <= 1e-300 {
            return false;
        }
        m.swap(col, pivot);
        b.swap(col, pivot);
        let pivot_row = m[col];
        for row in col + 1..n {
            let f = m[row][col] / pivot_row[col];
            for (x, y) in m[row][col..n].iter_mut().zip(&pivot_row[col..n]) {
                *x -= f * y;
            }
            b[row] -= f * b[col];
        }
    }
    for col in (0..n).rev() {
        let mut v = b[col];
        for k in col + 1..n {
            v -= m[col][k] * b[k];
        }
        b[col] = v / m[col][col];
    }
    b[..n].iter().all(|v| v.is_finite())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{local_poses, parse_amc, parse_asf};

    fn walker_chain() -> ArmChain {
        let dir = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../public/clips");
        let read = |f: &str| std::fs::read_to_string(dir.join(f)).unwrap();
        let s = parse_asf("walker.asf", &read("walker.asf")).unwrap();
        let mut m = parse_amc("idle.amc", &read("idle.amc"), &s, 120.0).unwrap();
        m.frames = 1;
        m.values.truncate(m.channels);
        ArmChain::from_pose(&s, &local_poses(&s, &m), 0, Side::Left).unwrap()
    }

    #[test]
    fn elbow_for_distance_inverts_the_arm_length() {
        // Hand offset off the hinge plane included: for every elbow angle in range, the
        // shoulder–hand distance forward kinematics gives maps back to that angle (or to the
        // other root with the same distance).
        let chain = walker_chain();
        let (lo, hi) = (chain.lo[RADIUS][0], chain.hi[RADIUS][0]);
        let mut angles = [[0.0; 3]; ARM_SOLVED_BONES];
        angles.copy_from_slice(&chain.start.angles[..ARM_SOLVED_BONES]);
        for k in 0..=40 {
            let theta = lo + (hi - lo) * k as f64 / 40.0;
            angles[RADIUS][0] = theta;
            let p = chain.positions_for(&angles);
            let d = p[4].distance(p[8]);
            let got = chain.elbow_for_distance(d, theta);
            angles[RADIUS][0] = got;
            let q = chain.positions_for(&angles);
            assert!((q[4].distance(q[8]) - d).abs() < 1e-9, "θ = {theta}");
            assert!((got - theta).abs() < 1e-6, "θ = {theta}, got {got}");
        }
        // Out of reach either way: the angle of the longest (straight) or shortest arm.
        let length = |theta: f64| {
            let mut a = angles;
            a[RADIUS][0] = theta;
            let p = chain.positions_for(&a);
            p[4].distance(p[8])
        };
        let grid: Vec<f64> = (0..=40).map(|k| lo + (hi - lo) * k as f64 / 40.0).collect();
        let far = length(chain.elbow_for_distance(10.0, 1.0));
        assert!(grid.iter().all(|&t| length(t) <= far + 1e-12));
        assert!(far.is_finite());
        assert_eq!(chain.elbow_for_distance(0.0, 1.0), hi);
    }

    #[test]
    fn solve_dense_solves_and_refuses_singular() {
        let mut m = [[4.0, 1.0, 0.0], [1.0, 3.0, 1.0], [0.0, 1.0, 2.0]];
        let x = [1.0, -2.0, 0.5];
        let mut b = [0.0; 3];
        for i in 0..3 {
            b[i] = (0..3).map(|j| m[i][j] * x[j]).sum();
        }
        assert!(solve_dense(&mut m, &mut b, 3));
        for i in 0..3 {
            assert!((b[i] - x[i]).abs() < 1e-12);
        }
        let mut z = [[1.0, 2.0, 0.0], [2.0, 4.0, 0.0], [0.0, 0.0, 0.0]];
        assert!(!solve_dense(&mut z, &mut [1.0, 1.0, 0.0], 2));
    }
}
