//! FABRIK reaching (Aristidou & Lasenby 2011) with model constraints (Aristidou, Chrysanthou
//! & Lasenby 2016), on the arm chain of the paper: root → lowerback → upperback → thorax →
//! clavicle → humerus → radius → wrist → hand (CMU's ASF names; on any skeleton the bones
//! with those roles, [`crate::roles::arm`]).
//!
//! On a BVH skeleton the chain may start above rigid bones (its P1 is the first spine bone's
//! start), a hand that ends at an End Site or at the wrist is a point, the limits are the
//! file's (none) but for the elbow: its three dofs are solved as a hinge in the plane the arm
//! bends in, within the human flexion range [`HUMAN_ELBOW_DEG`] (its twist about the forearm
//! carried by the wrist, so the hand's orientation is kept); the upper arm swings inside a
//! human shoulder's cone, [`HUMAN_SHOULDER_DEG`] about the arm held out to the side; the
//! spine and clavicle keep their caps around the start.
//!
//! # The chain
//!
//! Joints sit at bone *end* points (as everywhere in this crate), so the chain's nine points
//! are the root (P1, joint 0, fixed) and the ends of the eight bones; segment i is bone i.
//!
//! ```text
//!                  P5 shoulder          P6 elbow            P7 wrist    P9 hand ◎ target
//!   P4 ●━━━━━━━━━━━━━━━●━━━━━━━━━━━━━━━━━━━━●━━━━━━━━━━━━━━━━━━━━●━━━━●━━━━●
//!      ┃   clavicle     │  humerus           ╰ radius: hinge      ╰──┬──╯ wrist, hand:
//!      ┃   ry rz,       │  box + elliptical    (its one dof,         rigid with the
//!   P3 ●   ±10° cap     │  cone, its twist     ASF range)            forearm (their
//!      ┃ thorax         │  aims the hinge                            locals are kept)
//!   P2 ●            spine: ±5° per dof
//!      ┃ upperback  from the start,
//!   P1 ■ lowerback  bends as one
//!      root (fixed)
//! ```
//!
//! # The model, and why it is not plain FABRIK everywhere
//!
//! Every bone is placed *from its dof angles*, read back from a wanted rotation as AMC
//! angles (C⁻¹·local·C in the bone's dof order) and clamped to its range — the ASF's limits
//! are a box in exactly those angles. So every pose the solver holds is forward kinematics
//! of in-limit AMC angles, and writing the answer as AMC loses nothing (the round trip
//! through AMC and FK is exact to rounding).
//!
//! * Spine (lowerback, upperback, thorax): ASF limits narrowed to the start ±
//!   `spine_cap_deg`. It bends as one: the same world rotation at each of its three joints,
//!   so the three cannot turn against each other — per-bone FABRIK zig-zags near the fixed
//!   root ([`SpineMode::PerBone`] is kept to show it).
//! * Clavicle (`ry rz`): limits ∩ start ± `clavicle_cap_deg`. Pointed by the shortest arc
//!   from its old direction (keeping twist); two dofs cannot take every rotation, so damped
//!   Gauss–Newton steps on its angles point it where the rotation wanted.
//! * Shoulder and elbow are placed together, in closed form: from the shoulder, the distance
//!   to the target fixes the elbow angle (law of cosines on the upper arm and the forearm
//!   body, whose hand may sit off the hinge plane); the humerus then turns the shoulder→hand
//!   vector onto the target line, leaving one freedom, the swivel about that line. FABRIK's
//!   proposal picks it (the elbow nearest the forward pass's elbow); if the humerus rotation
//!   there is outside its box or its elliptical cone (semi-axes = the limits of its two
//!   swing dofs) the nearest swivel inside is used. The swivel sets the humerus's twist and
//!   with it the hinge axis — the radius's rx axis in world, which the humerus carries —
//!   so the elbow's hinge plane is the bone's real one, and the elbow angle is then solved
//!   about that axis toward the target, inside its range (outside it, the nearer limit
//!   around the circle: never through the forbidden, hyperextended arc).
//!   How each step of this was measured while it was built: `docs/ik-tuning.md`.
//!
//! # One solve
//!
//! 1. A non-finite target → [`ReachStatus::InvalidTarget`], start pose kept. Farther from the
//!    root than Σd → the answer will say [`ReachStatus::Unreachable`] (the solver still
//!    straightens toward it as far as the limits allow).
//! 2. Iteration 1, the arm alone: the backward pass's shoulder-and-elbow step from the
//!    starting shoulder (a person reaches with the arm before leaning). Most reachable
//!    targets converge here.
//! 3. FABRIK iterations. Forward pass: the arm, left by the last backward pass as near the
//!    target as its limits allow, is translated until the hand is on the target (so the
//!    shoulder's proposal respects the arm's limits), then the thorax, upperback, lowerback
//!    and root points are pulled as in the paper, P_i = P_(i+1) + d_i·unit(P_i − P_(i+1)).
//!    Backward pass: the root back in place, then spine, clavicle, shoulder and elbow as
//!    above. Stop at |hand − target| < `tolerance_m` (1 mm), at `max_iterations` (50), when
//!    the best error has shrunk by less than `stall_fraction` for `stall_iterations`
//!    passes, or — FABRIK *crawls* — when one pass shrank it by less than `crawl_fraction`
//!    (10 %): then step 4 at once. The best pose seen is kept.
//! 4. If not converged, a damped least-squares finish (`polish_steps`, 20) on the same
//!    in-limit angles (spine bend, clavicle, humerus, elbow) — FABRIK's shoulder updates
//!    crawl when the spine and clavicle sit at their caps. A dof at a limit that the step
//!    would push further out is held for that step (an active set), so the step goes to
//!    the dofs that can move instead of being clamped away. If the finish after a crawl
//!    does not converge either, FABRIK resumes from its pose (handing over no more) to a
//!    stall or the cap, and the finish has one more go. The elbow step also falls back to
//!    a few (4) such steps on the arm alone when no swivel is inside the humerus's limits.
//! 5. With [`IkOptions::least_lean`], a converged solve that bent the spine is taken back to
//!    the least share of that bend from which the arm still reaches (a person leans as much
//!    as the reach needs, no more).
//!
//! # Speed
//!
//! [`ArmChain::solve`] allocates nothing; the measurements that shaped its speed are in
//! `docs/ik-tuning.md`, and the solver's figures in the README.
//!
//! # Teaching trace
//!
//! [`ArmChain::solve_traced`] records the nine points after the start, each forward pass,
//! each backward pass and each least-squares step ([`TraceStep`]), so a page can step
//! through FABRIK one pass at a time; it returns what [`ArmChain::solve`] returns. Every step
//! that is a pose (all but the forward passes) carries the joint constraints at that pose in
//! world coordinates ([`ArmConstraints`]): the shoulder's cone and the elbow's hinge with its
//! range, as the step view draws them.
//!
//! Degenerate cases: coincident points fall back to the segment's old direction; a target on
//! the shoulder keeps the humerus as it is. The bare [`Chain`] (the 2011 algorithm on
//! points, no constraints, the reference for the analytic tests) bends a straight chain
//! whose target lies on its own line, which FABRIK alone never would.
//!
//! The formulas and conventions, in words: `docs/algorithms.md` §16–§17.

mod arm;
mod chain;
pub mod report;
mod rot;

pub use arm::{
    ArmChain, ArmConstraints, ElbowHinge, ShoulderCone, ARM_BONES, ARM_POINTS, ARM_SHOULDER,
    ARM_SOLVED_BONES, CONE_SAMPLES, HINGE_SAMPLES, HUMAN_ELBOW_DEG, HUMAN_SHOULDER_DEG,
};
pub use chain::{Chain, ChainError};
/// The vector and quaternion types of the API (glam's), for callers without glam.
pub use glam::{DQuat, DVec3};
pub use rot::Cone;

use crate::amc::Motion;
use crate::fk::LocalPoses;
use crate::skeleton::Skeleton;

/// Which arm.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub enum Side {
    Left,
    Right,
}

/// How a solve ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub enum ReachStatus {
    /// The hand is within the tolerance of the target.
    Converged,
    /// The target is farther from the root than the chain is long (Σd); the chain was
    /// straightened toward it as far as it can go.
    Unreachable,
    /// The error stopped shrinking before reaching the tolerance: a limit is in the way, or
    /// the target is nearer the root than the chain can fold.
    Stalled,
    /// The iteration cap was reached while still improving.
    Capped,
    /// The target was NaN or infinite; nothing was solved (the start pose is returned).
    InvalidTarget,
}

impl ReachStatus {
    pub fn is_success(self) -> bool {
        self == ReachStatus::Converged
    }
}

/// How a solve went.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Outcome {
    pub status: ReachStatus,
    /// FABRIK iterations run. For the arm, the first is the backward pass of the arm alone
    /// (no forward pass); each later one is a forward and a backward pass.
    pub iterations: usize,
    /// Steps of the damped least-squares finish that followed (arm only; 0 when FABRIK
    /// converged by itself).
    pub polish_steps: usize,
    /// Final |end − target|, metres (NaN for an invalid target).
    pub error_m: f64,
}

impl Outcome {
    /// A non-finite target after `iterations` iterations: nothing solved, no error to measure.
    pub fn invalid_target(iterations: usize) -> Outcome {
        Outcome {
            status: ReachStatus::InvalidTarget,
            iterations,
            polish_steps: 0,
            error_m: f64::NAN,
        }
    }
}

/// What a step of [`ArmChain::solve_traced`] shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub enum TraceKind {
    /// The starting pose (iteration 0).
    Start,
    /// After a forward pass: the hand on the target, the points pulled back toward the
    /// root, the root itself off its place.
    Forward,
    /// After a backward pass: the root back in place and every joint inside its limits.
    /// Iteration 1 is the arm alone (no forward pass before it).
    Backward,
    /// The best backward pose, kept when the last pass was worse; or (label "least lean")
    /// the solution with the spine taken back to the least bend that reaches
    /// ([`IkOptions::least_lean`]).
    Best,
    /// After a step of the least-squares finish (numbered from 1).
    LeastSquares,
}

/// One recorded step of a traced solve.
#[derive(Debug, Clone, PartialEq)]
pub struct TraceStep {
    pub kind: TraceKind,
    /// The FABRIK iteration (0 for the start; the least-squares step for that kind).
    pub iteration: usize,
    /// "start", "backward 1 (arm alone)", "forward 2", "backward 2", …, "best pose
    /// (backward k)", "least squares 1", …
    pub label: String,
    /// The chain's nine points (root first), metres.
    pub points: [DVec3; ARM_POINTS],
    /// |hand − target| at this step, metres (NaN for a non-finite target).
    pub error_m: f64,
    /// The shoulder's cone and the elbow's hinge at this step's pose; `None` after a forward
    /// pass (its points are no pose: the constraints are applied on the way back).
    pub constraints: Option<ArmConstraints>,
}

/// How the spine follows the forward pass.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub enum SpineMode {
    /// One shared bend for lowerback, upperback and thorax (the default; no zig-zag).
    Coherent,
    /// Plain FABRIK: each spine bone points at its own forward-pass point (kept to show the
    /// zig-zag it makes).
    PerBone,
}

/// Solver settings. [`Chain`] uses only the first four.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct IkOptions {
    /// Converged when |hand − target| is below this (metres; default 1 mm).
    pub tolerance_m: f64,
    /// Iteration cap (default 50).
    pub max_iterations: usize,
    /// "No progress": the best error shrank by less than this fraction in an iteration…
    pub stall_fraction: f64,
    /// … this many iterations in a row.
    pub stall_iterations: usize,
    /// Most each spine dof may move from the start, degrees (default 5).
    pub spine_cap_deg: f64,
    /// Most each clavicle dof may move from the start, degrees (default 10).
    pub clavicle_cap_deg: f64,
    /// Keep the humerus inside its elliptical cone (default true; the ASF box always holds).
    pub shoulder_cone: bool,
    pub spine: SpineMode,
    /// Real capture often sits outside its own ASF limits (CMU frames do). False (default):
    /// the start is clamped into the limits first, so every solution respects them (the
    /// chain may jump there). True: each range is widened just enough to hold the start, so
    /// the pose does not jump and no dof moves farther outside than it began.
    pub widen_limits_to_start: bool,
    /// Steps of the damped least-squares finish when FABRIK stalls, crawls or caps (0: none).
    pub polish_steps: usize,
    /// "Crawling": a FABRIK pass that shrinks the best error by less than this fraction
    /// (default 0.1) hands over to the least-squares finish at once (when `polish_steps` >
    /// 0; 0 turns the handover off). Near binding limits FABRIK converges linearly and
    /// slowly: on 10,000 random walker targets, the 5 % of solves that took three or more
    /// iterations took more than half of the time, and the finish solves them sooner.
    pub crawl_fraction: f64,
    /// Lean no more than needed (default false): after a converged solve that bent the
    /// spine, the spine is taken back toward the start to the least share of its bend from
    /// which the arm (humerus and elbow, the clavicle as solved) still reaches the target
    /// (bisection on the share, [`LEAN_BISECTIONS`] halvings). FABRIK's forward pass pulls
    /// the spine as far as the points say, which is more than a person leans.
    pub least_lean: bool,
}

/// Halvings of the least-lean search (see [`IkOptions::least_lean`]): the spine ends within
/// 1/2⁸ of its FABRIK bend above the least that reaches.
pub const LEAN_BISECTIONS: usize = 8;

impl Default for IkOptions {
    fn default() -> Self {
        IkOptions {
            tolerance_m: 1e-3,
            max_iterations: 50,
            stall_fraction: 0.01,
            stall_iterations: 4,
            spine_cap_deg: 5.0,
            clavicle_cap_deg: 10.0,
            shoulder_cone: true,
            spine: SpineMode::Coherent,
            widen_limits_to_start: false,
            polish_steps: 20,
            crawl_fraction: 0.1,
            least_lean: false,
        }
    }
}

/// Why a reach could not even be set up.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum IkError {
    #[error(transparent)]
    Roles(#[from] crate::roles::ArmRoleError),
    #[error(
        "bone '{bone}' has {dofs} rotational dofs; the elbow must be a one-dof hinge (ASF) or \
         turn about three axes (BVH)"
    )]
    HingeDofs { bone: String, dofs: usize },
    #[error("frame {frame} is not in the poses ({frames} frames, or another skeleton's)")]
    Frame { frame: usize, frames: usize },
}

/// One bone of a solved chain.
#[derive(Debug, Clone, PartialEq)]
pub struct ReachBone {
    /// Skeleton bone index (its joint is `bone + 1`).
    pub bone: usize,
    pub name: String,
    /// New local rotation L = G_parent⁻¹·G (what [`LocalPoses`] holds).
    pub local: DQuat,
    /// New global rotation.
    pub global: DQuat,
    /// AMC values in the bone's dof order, radians (as [`Motion`] holds them).
    pub amc: Vec<f64>,
}

/// The result of [`solve_reach`].
#[derive(Debug, Clone, PartialEq)]
pub struct ReachSolution {
    pub status: ReachStatus,
    /// FABRIK iterations and least-squares finishing steps (see [`Outcome`]).
    pub iterations: usize,
    pub polish_steps: usize,
    /// |hand − target|, metres.
    pub error_m: f64,
    pub side: Side,
    pub target: DVec3,
    /// Joint indices of the chain's points (root first).
    pub joints: [usize; ARM_POINTS],
    /// World positions of those joints (metres): forward kinematics of `bones`' angles.
    pub positions: [DVec3; ARM_POINTS],
    /// The chain's bones, root side first (the wrist and hand unchanged).
    pub bones: Vec<ReachBone>,
}

impl ReachSolution {
    /// Writes the chain's local rotations into frame `frame` of `poses` (a whole-body frame:
    /// the other joints keep theirs).
    pub fn apply_to_poses(&self, poses: &mut LocalPoses, frame: usize) {
        for b in &self.bones {
            poses.local[frame * poses.joints + b.bone + 1] = b.local;
        }
    }

    /// Writes the chain's local rotations into one whole-body frame's locals (joint-indexed).
    pub fn apply_to_frame(&self, locals: &mut [DQuat]) {
        for b in &self.bones {
            locals[b.bone + 1] = b.local;
        }
    }

    /// Writes the chain's AMC values into frame `frame` of `motion`.
    pub fn apply_to_motion(&self, skeleton: &Skeleton, motion: &mut Motion, frame: usize) {
        let offsets = skeleton.channel_offsets();
        let row = &mut motion.values[frame * motion.channels..(frame + 1) * motion.channels];
        for b in &self.bones {
            let at = offsets[b.bone];
            row[at..at + b.amc.len()].copy_from_slice(&b.amc);
        }
    }

    /// The hand's world position.
    pub fn hand(&self) -> DVec3 {
        self.positions[ARM_POINTS - 1]
    }
}

/// Solves a reach of the `side` hand to `target` from frame `frame` of `poses`: FABRIK on the
/// arm chain with its constraints, answered as positions, local rotations and AMC values.
pub fn solve_reach(
    skeleton: &Skeleton,
    poses: &LocalPoses,
    frame: usize,
    target: DVec3,
    side: Side,
    options: &IkOptions,
) -> Result<ReachSolution, IkError> {
    let mut chain = ArmChain::from_pose(skeleton, poses, frame, side)?;
    let outcome = chain.solve(target, options);
    Ok(solution(skeleton, &chain, outcome, target))
}

/// Packs a solved chain as a [`ReachSolution`].
pub fn solution(
    skeleton: &Skeleton,
    chain: &ArmChain,
    outcome: Outcome,
    target: DVec3,
) -> ReachSolution {
    let (locals, globals) = (chain.bone_locals(), chain.bone_globals());
    let bones = chain
        .bones()
        .iter()
        .enumerate()
        .filter(|&(k, _)| !chain.is_phantom(k))
        .map(|(k, &b)| {
            let bone = &skeleton.bones[b];
            let amc = if k < ARM_SOLVED_BONES && chain.angles_are_dofs(k) {
                chain.angles()[k][..bone.dofs.len()].to_vec()
            } else {
                bone.dof_angles(locals[k])
            };
            ReachBone {
                bone: b,
                name: bone.name.clone(),
                local: locals[k],
                global: globals[k],
                amc,
            }
        })
        .collect();
    ReachSolution {
        status: outcome.status,
        iterations: outcome.iterations,
        polish_steps: outcome.polish_steps,
        error_m: outcome.error_m,
        side: chain.side(),
        target,
        joints: chain.joints(),
        positions: *chain.positions(),
        bones,
    }
}

/// What [`bench_solves`] or [`bench_chain`] measured.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[cfg_attr(feature = "ts", ts(rename = "IkBenchReport"))]
pub struct BenchReport {
    pub solves: usize,
    /// Median, mean and 99th-percentile wall time of one [`ArmChain::solve`], microseconds,
    /// over the targets (each target's time: its solves repeated back to back until the
    /// clock has advanced by the minimum asked for, divided by their number).
    pub median_us: f64,
    pub mean_us: f64,
    pub p99_us: f64,
    /// Solves run for those per-target times (one a target with no minimum).
    pub timed_solves: usize,
    /// The first pass over all targets, timed as one batch, divided by the solves: the
    /// number a caller looping over the targets sees (microseconds).
    pub batch_mean_us: f64,
    /// Fraction of solves that converged within the tolerance.
    pub success_rate: f64,
    pub median_iterations: f64,
    /// Largest error among the converged solves, metres.
    pub max_converged_error_m: f64,
}

/// `n` random reachable targets, seeded: the hand positions of random poses inside the
/// solver's model ([`ArmChain::random_angles`], by [`ArmChain::positions_for`]), ChaCha8
/// from `seed`, so the same on every platform.
pub fn random_targets(chain: &ArmChain, n: usize, seed: u64, options: &IkOptions) -> Vec<DVec3> {
    use rand::SeedableRng;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|_| chain.positions_for(&chain.random_angles(&mut rng, options))[ARM_POINTS - 1])
        .collect()
}

/// Solves `targets` with `chain` and times the solves with `now_us` (any clock in
/// microseconds: `Instant` natively, `performance.now()` in a browser). First one pass over
/// all targets timed as a batch (and checked: success, iterations, errors); then each
/// target timed alone: solved once, or, with `min_us` > 0 (for a coarse clock: browsers
/// round `performance.now()` to 5–100 µs), solved again and again until `min_us` have
/// passed (at most 100,000 times), its time the mean of those solves.
pub fn bench_chain(
    chain: &mut ArmChain,
    targets: &[DVec3],
    options: &IkOptions,
    min_us: f64,
    mut now_us: impl FnMut() -> f64,
) -> BenchReport {
    let n = targets.len();
    let mut iterations = Vec::with_capacity(n);
    let mut ok = 0;
    let mut max_err: f64 = 0.0;
    let batch_start = now_us();
    for t in targets {
        let out = chain.solve(std::hint::black_box(*t), options);
        iterations.push(out.iterations as f64);
        if out.status.is_success() {
            ok += 1;
            max_err = max_err.max(out.error_m);
        }
    }
    let batch = now_us() - batch_start;
    let mut times = Vec::with_capacity(n);
    let mut timed_solves = 0;
    for t in targets {
        let start = now_us();
        let mut runs = 0usize;
        let elapsed = loop {
            std::hint::black_box(chain.solve(std::hint::black_box(*t), options));
            runs += 1;
            let elapsed = now_us() - start;
            // A clock that is not a number, or does not advance, ends the loop too.
            if elapsed.is_nan() || elapsed >= min_us || runs >= 100_000 {
                break elapsed;
            }
        };
        timed_solves += runs;
        times.push(elapsed / runs as f64);
    }
    let median = |v: &mut Vec<f64>| {
        if v.is_empty() {
            return f64::NAN;
        }
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let per = |total: f64| if n == 0 { f64::NAN } else { total / n as f64 };
    let mean = per(times.iter().sum::<f64>());
    let p99 = {
        times.sort_by(f64::total_cmp);
        times
            .get(((times.len() as f64) * 0.99) as usize)
            .or(times.last())
            .copied()
            .unwrap_or(f64::NAN)
    };
    BenchReport {
        solves: n,
        median_us: median(&mut times),
        mean_us: mean,
        p99_us: p99,
        timed_solves,
        batch_mean_us: per(batch),
        success_rate: per(ok as f64),
        median_iterations: median(&mut iterations),
        max_converged_error_m: max_err,
    }
}

/// Solves `n` random reachable targets ([`random_targets`], seeded) from frame `frame` of
/// `poses` with `options` (the defaults, or e.g. `polish_steps: 0` for FABRIK's passes alone)
/// and times each solve. Not available in WebAssembly (no clock there: use [`bench_chain`]
/// with the page's).
#[cfg(not(target_arch = "wasm32"))]
pub fn bench_solves(
    skeleton: &Skeleton,
    poses: &LocalPoses,
    frame: usize,
    side: Side,
    n: usize,
    seed: u64,
    options: &IkOptions,
) -> Result<BenchReport, IkError> {
    let options = *options;
    let mut chain = ArmChain::from_pose(skeleton, poses, frame, side)?;
    let targets = random_targets(&chain, n, seed, &options);
    let clock = std::time::Instant::now();
    Ok(bench_chain(&mut chain, &targets, &options, 0.0, || {
        clock.elapsed().as_secs_f64() * 1e6
    }))
}
