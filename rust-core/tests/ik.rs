//! FABRIK reaching: the bare chain against analytic answers, the arm chain on the walker and
//! CMU skeletons against its constraints, forward kinematics and the AMC round trip.
#![allow(clippy::disallowed_methods)] // native-only test code: the standard library's math is fine here

mod common;
use common::*;
use glam::DVec3;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::path::PathBuf;
use walkreach::ik::*;
use walkreach::skeleton::compose;
use walkreach::{fk, local_poses, parse_amc, parse_asf, write_amc, LocalPoses, Motion, Skeleton};

// ---------------------------------------------------------------- fixtures

/// Counts heap allocations made by the current thread while counting is on (tests run on
/// several threads; each counts only its own).
struct CountingAlloc;

thread_local! {
    static COUNTING: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
    static ALLOCATIONS: std::cell::Cell<usize> = const { std::cell::Cell::new(0) };
}

unsafe impl std::alloc::GlobalAlloc for CountingAlloc {
    unsafe fn alloc(&self, layout: std::alloc::Layout) -> *mut u8 {
        if COUNTING.with(|c| c.get()) {
            ALLOCATIONS.with(|n| n.set(n.get() + 1));
        }
        unsafe { std::alloc::System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: std::alloc::Layout) {
        unsafe { std::alloc::System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static ALLOCATOR: CountingAlloc = CountingAlloc;

/// Heap allocations `f` makes on this thread.
fn allocations(f: impl FnOnce()) -> usize {
    ALLOCATIONS.with(|n| n.set(0));
    COUNTING.with(|c| c.set(true));
    f();
    COUNTING.with(|c| c.set(false));
    ALLOCATIONS.with(|n| n.get())
}

fn clips() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../public/clips")
}

/// The walker skeleton and its idle clip (frame 0: standing, arms down, elbows bent 12°).
fn walker() -> (Skeleton, Motion) {
    let s = parse_asf("walker.asf", &read(&clips(), "walker.asf")).unwrap();
    let m = parse_amc("idle.amc", &read(&clips(), "idle.amc"), &s, 120.0).unwrap();
    (s, m)
}

fn cmu() -> Option<(Skeleton, Motion)> {
    let dir = cmu_or_skip("ik on the CMU skeleton")?;
    let s = parse_asf("16.asf", &read(&dir, "16.asf")).unwrap();
    let m = parse_amc("16_08.amc", &read(&dir, "16_08.amc"), &s, 120.0).unwrap();
    Some((s, m))
}

/// Frame `f` of a motion as one-frame local poses.
fn one_frame(s: &Skeleton, m: &Motion, f: usize) -> LocalPoses {
    let mut one = m.clone();
    one.values = m.frame(f).to_vec();
    one.frames = 1;
    local_poses(s, &one)
}

/// World positions (f64 from fk's f32) of one-frame poses.
fn world(s: &Skeleton, lp: &LocalPoses) -> Vec<DVec3> {
    let p = fk::forward(s, lp);
    (0..p.joints).map(|j| p.position(0, j).as_dvec3()).collect()
}

/// `lp` with the chain's solved bones set to `angles` (in each bone's dof order).
fn with_angles(
    s: &Skeleton,
    lp: &LocalPoses,
    chain: &ArmChain,
    angles: &[[f64; 3]; ARM_SOLVED_BONES],
) -> LocalPoses {
    let mut out = lp.clone();
    for (k, a) in angles.iter().enumerate() {
        let b = chain.bones()[k];
        let bone = &s.bones[b];
        let m = compose(bone.dofs.iter().copied().zip(a.iter().copied()));
        out.local[b + 1] = bone.axis_rotation * m * bone.axis_rotation.inverse();
    }
    out
}

/// Random reachable targets: hand positions, by this crate's forward kinematics (not the
/// solver's own), of random arm poses inside the solver's model.
fn targets(s: &Skeleton, lp: &LocalPoses, side: Side, n: usize, seed: u64) -> Vec<DVec3> {
    let chain = ArmChain::from_pose(s, lp, 0, side).unwrap();
    let hand = chain.joints()[ARM_POINTS - 1];
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let options = IkOptions::default();
    (0..n)
        .map(|_| {
            let a = chain.random_angles(&mut rng, &options);
            world(s, &with_angles(s, lp, &chain, &a))[hand]
        })
        .collect()
}

fn deg(x: f64) -> f64 {
    x.to_degrees()
}

/// Checks every invariant of one arm solution.
fn check_solution(chain: &ArmChain, options: &IkOptions, label: &str) {
    let p = chain.positions();
    assert_eq!(p[0], chain.start_positions()[0], "{label}: the root moved");
    for (i, d) in chain.lengths().iter().enumerate() {
        let got = p[i].distance(p[i + 1]);
        assert!(
            (got - d).abs() < 1e-9,
            "{label}: segment {i} is {got}, not {d}"
        );
    }
    let (lo, hi) = chain.ranges(options);
    for k in 0..ARM_SOLVED_BONES {
        for i in 0..3 {
            let a = chain.angles()[k][i];
            assert!(
                a >= lo[k][i] - 1e-12 && a <= hi[k][i] + 1e-12,
                "{label}: bone {k} dof {i} at {:.3}° outside [{:.3}, {:.3}]",
                deg(a),
                deg(lo[k][i]),
                deg(hi[k][i])
            );
        }
    }
    let (elo, ehi) = chain.elbow_limits();
    let e = chain.elbow_angle();
    assert!(
        e >= elo - 1e-12 && e <= ehi + 1e-12,
        "{label}: elbow {}°",
        deg(e)
    );
}

// ---------------------------------------------------------------- the bare chain

fn tight() -> IkOptions {
    IkOptions {
        tolerance_m: 1e-10,
        max_iterations: 10_000,
        stall_iterations: 10_000,
        ..IkOptions::default()
    }
}

#[test]
fn two_bone_planar_matches_the_law_of_cosines() {
    // Lengths 1 and 1, bent toward +y; target at (1.2, 0.6): the elbow is where the two
    // unit circles about the root and the target cross, on the +y side.
    let mut chain = Chain::new(vec![
        DVec3::ZERO,
        DVec3::new(0.6, 0.8, 0.0),
        DVec3::new(1.6, 0.8, 0.0),
    ])
    .unwrap();
    let t = DVec3::new(1.2, 0.6, 0.0);
    let out = chain.solve(t, &tight());
    assert_eq!(out.status, ReachStatus::Converged, "{out:?}");
    let half = t.length() / 2.0;
    let h = (1.0 - half * half).sqrt();
    let n = DVec3::new(-t.y, t.x, 0.0).normalize();
    let elbow = t / 2.0 + h * n;
    assert!(n.y > 0.0);
    let p = chain.points();
    assert!(p[1].distance(elbow) < 1e-8, "{:?} vs {elbow:?}", p[1]);
    assert!(p[2].distance(t) < 1e-9);
    assert_eq!(p[0], DVec3::ZERO);
}

#[test]
fn three_bone_planar_known_answers() {
    // One iteration worked by hand: a U of three unit bones, target (0, 2).
    let p = [
        DVec3::ZERO,
        DVec3::new(1.0, 0.0, 0.0),
        DVec3::new(1.0, 1.0, 0.0),
        DVec3::new(0.0, 1.0, 0.0),
    ];
    let t = DVec3::new(0.0, 2.0, 0.0);
    let u = |v: DVec3| v.normalize();
    // Forward: the end on the target, each point pulled toward its old place.
    let f3 = t;
    let f2 = f3 + u(p[2] - f3);
    let f1 = f2 + u(p[1] - f2);
    // Backward: the root back, each point pulled toward the forward pass's place.
    let b1 = u(f1);
    let b2 = b1 + u(f2 - b1);
    let b3 = b2 + u(f3 - b2);
    let mut chain = Chain::new(p.to_vec()).unwrap();
    let one = IkOptions {
        max_iterations: 1,
        ..IkOptions::default()
    };
    let out = chain.solve(t, &one);
    assert_eq!((out.status, out.iterations), (ReachStatus::Capped, 1));
    for (k, want) in [DVec3::ZERO, b1, b2, b3].iter().enumerate() {
        assert!(chain.points()[k].distance(*want) < 1e-12, "point {k}");
    }
    // Run on, it converges and stays in the plane with its lengths.
    let mut chain = Chain::new(p.to_vec()).unwrap();
    let out = chain.solve(t, &tight());
    assert_eq!(out.status, ReachStatus::Converged, "{out:?}");
    for w in chain.points().windows(2) {
        assert!((w[0].distance(w[1]) - 1.0).abs() < 1e-9);
        assert_eq!(w[1].z, 0.0);
    }
    assert!(chain.end().distance(t) < 1e-10);
}

#[test]
fn unreachable_straightens_toward_the_target() {
    let mut chain = Chain::new(vec![
        DVec3::ZERO,
        DVec3::new(0.3, 0.1, 0.2),
        DVec3::new(0.5, 0.4, 0.1),
        DVec3::new(0.9, 0.2, -0.3),
    ])
    .unwrap();
    let reach = chain.reach();
    let t = DVec3::new(-1.0, 2.0, 3.0);
    let out = chain.solve(t, &IkOptions::default());
    assert_eq!(out.status, ReachStatus::Unreachable);
    let u = t.normalize();
    let mut along = 0.0;
    for (k, p) in chain.points().iter().enumerate() {
        assert!(
            p.distance(along * u) < 1e-12,
            "point {k} off the line: {p:?}"
        );
        along += chain.lengths().get(k).copied().unwrap_or(0.0);
    }
    assert!((out.error_m - (t.length() - reach)).abs() < 1e-12);
}

#[test]
fn bad_targets_and_degenerate_chains_never_panic() {
    let pts = vec![DVec3::ZERO, DVec3::X, DVec3::new(2.0, 0.0, 0.0)];
    for t in [
        DVec3::NAN,
        DVec3::new(f64::INFINITY, 0.0, 0.0),
        DVec3::new(0.0, f64::NEG_INFINITY, 1.0),
    ] {
        let mut chain = Chain::new(pts.clone()).unwrap();
        let out = chain.solve(t, &IkOptions::default());
        assert_eq!(out.status, ReachStatus::InvalidTarget);
        assert!(out.error_m.is_nan());
        assert_eq!(chain.points(), &pts[..]);
    }
    assert_eq!(Chain::new(vec![]).unwrap_err(), ChainError::Empty);
    assert_eq!(
        Chain::new(vec![DVec3::ZERO, DVec3::NAN]).unwrap_err(),
        ChainError::NotFinite(1)
    );
    // Coincident points (a zero-length segment), a target on the root, a one-point chain.
    let mut chain = Chain::new(vec![DVec3::ZERO, DVec3::ZERO, DVec3::X, DVec3::X * 2.0]).unwrap();
    for t in [
        DVec3::ZERO,
        DVec3::new(0.5, 0.5, 0.0),
        DVec3::new(0.0, 0.0, 0.9),
    ] {
        let out = chain.solve(t, &IkOptions::default());
        assert!(
            chain.points().iter().all(|p| p.is_finite()),
            "{t:?}: {out:?}"
        );
        for (i, w) in chain.points().windows(2).enumerate() {
            assert!((w[0].distance(w[1]) - chain.lengths()[i]).abs() < 1e-9);
        }
        assert_eq!(out.status, ReachStatus::Converged, "{t:?}");
    }
    // Inside the inner edge (a 1 m bone from the root can never end nearer than 1 m): the
    // solver stops, says so, and keeps the lengths.
    let mut chain = Chain::new(vec![DVec3::ZERO, DVec3::ZERO, DVec3::X]).unwrap();
    let out = chain.solve(DVec3::new(0.2, 0.1, 0.0), &IkOptions::default());
    assert_eq!(out.status, ReachStatus::Stalled);
    assert!((chain.end().length() - 1.0).abs() < 1e-9);
    let mut dot = Chain::new(vec![DVec3::ONE]).unwrap();
    assert_eq!(
        dot.solve(DVec3::ONE, &IkOptions::default()).status,
        ReachStatus::Converged
    );
    assert_eq!(
        dot.solve(DVec3::ZERO, &IkOptions::default()).status,
        ReachStatus::Unreachable
    );
}

#[test]
fn a_straight_chain_bends_for_a_target_on_its_line() {
    // The 2011 algorithm's degenerate case: straight chain, target on its line, closer in.
    // Every pass would keep all points on the line and land back where it started.
    let mut chain = Chain::new((0..4).map(|k| DVec3::new(k as f64, 0.0, 0.0)).collect()).unwrap();
    let out = chain.solve(DVec3::new(2.5, 0.0, 0.0), &IkOptions::default());
    assert_eq!(out.status, ReachStatus::Converged, "{out:?}");
    assert!(
        chain.points()[1].y.abs() > 1e-3,
        "did not bend: {:?}",
        chain.points()
    );
}

// ---------------------------------------------------------------- the arm

#[test]
fn arm_chain_is_the_paper_chain() {
    let (s, m) = walker();
    let lp = one_frame(&s, &m, 0);
    let chain = ArmChain::from_pose(&s, &lp, 0, Side::Left).unwrap();
    let names: Vec<&str> = chain
        .bones()
        .iter()
        .map(|&b| s.bones[b].name.as_str())
        .collect();
    assert_eq!(
        names,
        [
            "lowerback",
            "upperback",
            "thorax",
            "lclavicle",
            "lhumerus",
            "lradius",
            "lwrist",
            "lhand"
        ]
    );
    // The points are the FK joint positions (root, then bone ends).
    let w = world(&s, &lp);
    for (k, j) in chain.joints().iter().enumerate() {
        assert!(
            chain.start_positions()[k].distance(w[*j]) < 1e-5,
            "point {k}"
        );
    }
    let sum: f64 = chain.lengths().iter().sum();
    assert!((chain.reach() - sum).abs() < 1e-12);
    // The walker's elbow range is read from its ASF.
    let (lo, hi) = chain.elbow_limits();
    assert!((deg(lo) + 5.0).abs() < 1e-9 && (deg(hi) - 150.0).abs() < 1e-9);
    // The shoulder cone's semi-axes are the limits of the humerus's swing dofs (ry −90…90
    // and rz −110…60; rx, along the bone, is its twist).
    let cone = chain.shoulder_cone().unwrap();
    let mut axes: Vec<f64> = [cone.a_pos, cone.a_neg, cone.b_pos, cone.b_neg]
        .iter()
        .map(|a| deg(*a).round())
        .collect();
    axes.sort_by(f64::total_cmp);
    assert_eq!(axes, [60.0, 90.0, 90.0, 110.0]);
    // A skeleton without the bones is refused in words.
    let tiny = parse_asf("tiny.asf", TINY_ASF).unwrap();
    let tiny_lp = local_poses(
        &tiny,
        &parse_amc("tiny.amc", TINY_AMC, &tiny, 120.0).unwrap(),
    );
    let err = ArmChain::from_pose(&tiny, &tiny_lp, 0, Side::Right).unwrap_err();
    assert!(matches!(err, IkError::Roles(_)), "{err:?}");
    let words = err.to_string();
    assert!(words.contains("right"), "{words}");
    assert!(matches!(
        ArmChain::from_pose(&s, &lp, 5, Side::Left),
        Err(IkError::Frame { .. })
    ));
}

/// The measured quality of solving random reachable targets.
struct Sweep {
    success: f64,
    median_iterations: usize,
    max_converged_error: f64,
    max_round_trip: f64,
}

/// Solves `targets`, checks every invariant on every solution, and measures.
fn sweep(s: &Skeleton, lp: &LocalPoses, side: Side, targets: &[DVec3]) -> Sweep {
    let options = IkOptions::default();
    let mut chain = ArmChain::from_pose(s, lp, 0, side).unwrap();
    let hand = chain.joints()[ARM_POINTS - 1];
    let mut converged = 0;
    let mut iterations = Vec::new();
    let mut max_err: f64 = 0.0;
    let mut max_trip: f64 = 0.0;
    let base = walkreach::fk::to_motion(s, lp, "base");
    for (i, t) in targets.iter().enumerate() {
        let out = chain.solve(*t, &options);
        check_solution(&chain, &options, &format!("{side:?} target {i}"));
        iterations.push(out.iterations + out.polish_steps);
        if out.status == ReachStatus::Converged {
            converged += 1;
            max_err = max_err.max(out.error_m);
            assert!(chain.positions()[ARM_POINTS - 1].distance(*t) < options.tolerance_m);
        }
        // Round trip: the solution's AMC values into a whole-body frame, back through
        // local poses and forward kinematics.
        let sol = solution(s, &chain, out, *t);
        let mut motion = base.clone();
        sol.apply_to_motion(s, &mut motion, 0);
        let back = world(s, &local_poses(s, &motion));
        max_trip = max_trip.max(back[hand].distance(sol.hand()));
    }
    iterations.sort();
    Sweep {
        success: converged as f64 / targets.len() as f64,
        median_iterations: iterations[iterations.len() / 2],
        max_converged_error: max_err,
        max_round_trip: max_trip,
    }
}

#[test]
fn random_reachable_targets_on_the_walker() {
    let (s, m) = walker();
    let lp = one_frame(&s, &m, 0);
    for (side, seed) in [(Side::Left, 1), (Side::Right, 2)] {
        let t = targets(&s, &lp, side, 1000, seed);
        let r = sweep(&s, &lp, side, &t);
        println!(
            "walker {side:?}: {:.1} % converged, median {} iterations, max error {:.2} mm, \
             AMC round trip max {:.2e} m",
            100.0 * r.success,
            r.median_iterations,
            1e3 * r.max_converged_error,
            r.max_round_trip
        );
        assert!(r.success >= 0.99, "{side:?}: {:.3}", r.success);
        assert!(r.median_iterations <= 10);
        assert!(r.max_round_trip < 0.01, "round trip {} m", r.max_round_trip);
    }
}

#[test]
fn random_reachable_targets_on_cmu() {
    let Some((s, m)) = cmu() else { return };
    let lp = one_frame(&s, &m, 0);
    for (side, seed) in [(Side::Left, 3), (Side::Right, 4)] {
        let chain = ArmChain::from_pose(&s, &lp, 0, side).unwrap();
        let (lo, hi) = chain.elbow_limits();
        assert!((deg(lo) + 10.0).abs() < 1e-9 && (deg(hi) - 170.0).abs() < 1e-9);
        let t = targets(&s, &lp, side, 1000, seed);
        let r = sweep(&s, &lp, side, &t);
        println!(
            "CMU 16 {side:?}: {:.1} % converged, median {} iterations, max error {:.2} mm, \
             AMC round trip max {:.2e} m",
            100.0 * r.success,
            r.median_iterations,
            1e3 * r.max_converged_error,
            r.max_round_trip
        );
        assert!(r.success >= 0.99, "{side:?}: {:.3}", r.success);
        assert!(r.median_iterations <= 10);
        assert!(r.max_round_trip < 0.01);
    }
}

#[test]
fn amc_text_round_trip_and_whole_body_frame() {
    let (s, m) = walker();
    let lp = one_frame(&s, &m, 0);
    let t = targets(&s, &lp, Side::Right, 20, 7);
    let mut worst: f64 = 0.0;
    for target in t {
        let sol = solve_reach(&s, &lp, 0, target, Side::Right, &IkOptions::default()).unwrap();
        assert_eq!(sol.status, ReachStatus::Converged);
        // Local rotations into the whole-body frame: FK puts the hand where the solver did,
        // and every joint off the chain where it was.
        let mut poses = lp.clone();
        sol.apply_to_poses(&mut poses, 0);
        let before = world(&s, &lp);
        let after = world(&s, &poses);
        let hand = sol.joints[ARM_POINTS - 1];
        assert!(after[hand].distance(sol.hand()) < 1e-5);
        // (The spine is part of the chain, so the other arm and the head move with it.)
        for j in ["lfoot", "rtoes", "ltibia"] {
            let j = s.joint_index(j).unwrap();
            assert!(
                after[j].distance(before[j]) < 1e-6,
                "{}",
                s.joint_names()[j]
            );
        }
        // Through AMC text (six decimals of a degree).
        let mut motion = fk::to_motion(&s, &lp, "reach");
        sol.apply_to_motion(&s, &mut motion, 0);
        let text = write_amc(&s, &motion);
        let back = parse_amc("reach.amc", &text, &s, 120.0).unwrap();
        let p = world(&s, &local_poses(&s, &back));
        worst = worst.max(p[hand].distance(sol.hand()));
        // The AMC values are the bones' dofs, in order, inside their limits.
        for b in &sol.bones {
            let bone = &s.bones[b.bone];
            assert_eq!(b.amc.len(), bone.dofs.len(), "{}", b.name);
            for (v, (lo, hi)) in b.amc.iter().zip(&bone.limits) {
                assert!(*v >= lo - 1e-9 && *v <= hi + 1e-9, "{} {v}", b.name);
            }
        }
    }
    println!("AMC text round trip: hand within {worst:.2e} m");
    assert!(worst < 1e-3);
}

#[test]
fn arm_limits_hold_for_any_target() {
    let (s, m) = walker();
    let lp = one_frame(&s, &m, 0);
    let options = IkOptions::default();
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    use rand::Rng;
    for side in [Side::Left, Side::Right] {
        let mut chain = ArmChain::from_pose(&s, &lp, 0, side).unwrap();
        let root = chain.start_positions()[0];
        // Anywhere in a 4 m box around the root: behind the back, through the body, far off.
        for i in 0..300 {
            let t = root
                + DVec3::new(
                    rng.random_range(-2.0..2.0),
                    rng.random_range(-2.0..2.0),
                    rng.random_range(-2.0..2.0),
                );
            let out = chain.solve(t, &options);
            assert_ne!(out.status, ReachStatus::InvalidTarget);
            check_solution(&chain, &options, &format!("{side:?} box target {i}"));
        }
    }
}

#[test]
fn arm_unreachable_target_straightens_the_arm_toward_it() {
    let (s, m) = walker();
    let lp = one_frame(&s, &m, 0);
    let options = IkOptions::default();
    let mut chain = ArmChain::from_pose(&s, &lp, 0, Side::Left).unwrap();
    let start = *chain.start_positions();
    let shoulder = start[4];
    // 2 m out to the side and forward at shoulder height: farther than the whole chain.
    let t = shoulder + DVec3::new(1.4, 0.0, 1.4);
    assert!(t.distance(start[0]) > chain.reach());
    let out = chain.solve(t, &options);
    assert_eq!(out.status, ReachStatus::Unreachable);
    check_solution(&chain, &options, "unreachable");
    let p = chain.positions();
    let upper = p[5] - p[4];
    let fore = p[6] - p[5];
    let bend = deg(upper.angle_between(fore));
    let aim = deg((p[8] - p[4]).angle_between(t - p[4]));
    println!("unreachable: elbow bent {bend:.2}°, arm {aim:.2}° off the target line");
    assert!(bend < 1.0, "elbow bent {bend}°");
    assert!(aim < 2.0, "arm {aim}° off the line to the target");
    // Nearer than the start, and as near as a straight chain could get, give or take the
    // spine's few degrees.
    assert!(out.error_m < start[8].distance(t));
    assert!(out.error_m < t.distance(start[0]) - chain.reach() + 0.45);
}

#[test]
fn arm_non_finite_target_is_an_error_status() {
    let (s, m) = walker();
    let lp = one_frame(&s, &m, 0);
    let mut chain = ArmChain::from_pose(&s, &lp, 0, Side::Right).unwrap();
    for t in [DVec3::NAN, DVec3::new(0.0, f64::INFINITY, 0.0)] {
        let out = chain.solve(t, &IkOptions::default());
        assert_eq!(out.status, ReachStatus::InvalidTarget);
        assert_eq!(chain.positions(), chain.start_positions());
        let sol = solve_reach(&s, &lp, 0, t, Side::Right, &IkOptions::default()).unwrap();
        assert_eq!(sol.status, ReachStatus::InvalidTarget);
        assert!(sol.error_m.is_nan());
    }
}

#[test]
fn capture_outside_its_own_limits() {
    // CMU frames often sit outside their ASF limits (here frame 0 of 16_08, whose left
    // humerus is past two of its limits).
    let Some((s, m)) = cmu() else { return };
    let lp = one_frame(&s, &m, 0);
    let mut chain = ArmChain::from_pose(&s, &lp, 0, Side::Left).unwrap();
    assert!(chain.start_outside_limits());
    let hand = chain.joints()[ARM_POINTS - 1];
    let captured = world(&s, &lp)[hand];
    // Strict (default): solved from the clamped pose, inside the limits.
    let strict = IkOptions::default();
    let out = chain.solve(captured, &strict);
    check_solution(&chain, &strict, "strict");
    println!("strict: reaching the captured hand took {out:?}");
    // Widened: the captured pose is its own answer — nothing moves.
    let wide = IkOptions {
        widen_limits_to_start: true,
        ..IkOptions::default()
    };
    let out = chain.solve(captured, &wide);
    assert_eq!((out.status, out.iterations), (ReachStatus::Converged, 0));
    assert!(chain.positions()[ARM_POINTS - 1].distance(captured) < 1e-5);
    // And no dof goes farther out than it started.
    for t in targets(&s, &lp, Side::Left, 100, 8) {
        chain.solve(t, &wide);
        check_solution(&chain, &wide, "widened");
    }
}

// ---------------------------------------------------------------- failure modes

/// Idle frame 0 with the left elbow straight.
fn straight_left_arm(s: &Skeleton, m: &Motion) -> LocalPoses {
    let mut straight = m.clone();
    let off = s.channel_offsets()[s.bone_index("lradius").unwrap()];
    straight.values[off] = 0.0;
    one_frame(s, &straight, 0)
}

#[test]
fn failure_mode_straight_arm_bends_for_a_nearer_target() {
    let (s, m) = walker();
    let lp = straight_left_arm(&s, &m);
    let mut chain = ArmChain::from_pose(&s, &lp, 0, Side::Left).unwrap();
    assert!(chain.elbow_angle().abs() < 1e-12);
    let p = *chain.start_positions();
    // On the shoulder–hand line, a fifth of the way in.
    let t = p[4] + 0.8 * (p[8] - p[4]);
    let out = chain.solve(t, &IkOptions::default());
    assert_eq!(out.status, ReachStatus::Converged, "{out:?}");
    println!(
        "straight arm: elbow bent to {:.1}°",
        deg(chain.elbow_angle())
    );
    assert!(deg(chain.elbow_angle()) > 20.0);
    // On the same straight arm as a bare point chain, the guard makes FABRIK bend too.
    let mut bare = Chain::new(p[4..].to_vec()).unwrap();
    assert_eq!(
        bare.solve(t, &IkOptions::default()).status,
        ReachStatus::Converged
    );
}

#[test]
fn failure_mode_elbow_never_snaps_across_its_limits() {
    let (s, m) = walker();
    let lp = one_frame(&s, &m, 0);
    let options = IkOptions::default();
    let mut chain = ArmChain::from_pose(&s, &lp, 0, Side::Left).unwrap();
    let (lo, hi) = chain.elbow_limits();
    let p = *chain.start_positions();
    // Hand on the shoulder: needs more flexion than the range has. The elbow must stop at
    // full flexion, not flip to the hyperextended end of the range.
    let out = chain.solve(p[4] + 0.02 * (p[5] - p[4]).normalize(), &options);
    assert_ne!(out.status, ReachStatus::Converged);
    assert!(
        (chain.elbow_angle() - hi).abs() < 1e-9,
        "{}",
        deg(chain.elbow_angle())
    );
    // A sweep of targets around the elbow's circle (the plane of the forearm's swing):
    // every answer in range; those wanting flexion beyond the range stay at full flexion.
    let upper = (p[5] - p[4]).normalize();
    let side = upper.any_orthonormal_vector();
    let mut at_hi = 0;
    for k in 0..72 {
        let a = (k as f64 * 5.0).to_radians();
        let dir = upper * a.cos() + side * a.sin();
        let t = p[5] + dir * (p[8] - p[5]).length();
        chain.solve(t, &options);
        let e = chain.elbow_angle();
        assert!(e >= lo - 1e-12 && e <= hi + 1e-12, "sweep {k}: {}", deg(e));
        if (e - hi).abs() < 1e-6 {
            at_hi += 1;
        }
    }
    assert!(at_hi < 72);
    // The elbow angle is never the hyperextended side of zero by more than the range allows,
    // even from a start at full flexion.
    let mut bent = m.clone();
    bent.values[s.channel_offsets()[s.bone_index("lradius").unwrap()]] = hi;
    let lp_bent = one_frame(&s, &bent, 0);
    let mut chain = ArmChain::from_pose(&s, &lp_bent, 0, Side::Left).unwrap();
    for t in targets(&s, &lp_bent, Side::Left, 200, 5) {
        chain.solve(t, &options);
        assert!(chain.elbow_angle() >= lo - 1e-12);
    }
}

/// Per-joint change of the three spine bones from the start, as world rotation vectors
/// (radians): what the zig-zag test compares.
fn spine_changes(chain: &ArmChain, start: &LocalPoses) -> [DVec3; 3] {
    let mut out = [DVec3::ZERO; 3];
    let mut parent = start.local[0];
    for (k, o) in out.iter_mut().enumerate() {
        let b = chain.bones()[k];
        let old = start.local[b + 1];
        let new = chain.locals()[k];
        // The change expressed about world axes at the joint: G_parent·(L_new·L_old⁻¹)·G_parent⁻¹.
        let delta = parent * (new * old.inverse()) * parent.inverse();
        *o = delta.to_scaled_axis();
        parent *= old;
    }
    out
}

#[test]
fn failure_mode_spine_does_not_zig_zag() {
    let (s, m) = walker();
    let lp = one_frame(&s, &m, 0);
    let root = lp.root[0];
    let mut rng = ChaCha8Rng::seed_from_u64(21);
    use rand::Rng;
    // Targets that make the spine work: farther than the arm reaches from the shoulder.
    let far: Vec<DVec3> = (0..300)
        .map(|_| {
            let d = DVec3::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-0.2..1.0),
                rng.random_range(-1.0..1.0),
            )
            .normalize();
            root + DVec3::new(0.0, 0.45, 0.0) + d * 0.75
        })
        .collect();
    let mut alternating = [0usize; 2];
    let mut moved = [0usize; 2];
    for (mode, spine) in [SpineMode::Coherent, SpineMode::PerBone]
        .into_iter()
        .enumerate()
    {
        let options = IkOptions {
            spine,
            ..IkOptions::default()
        };
        let mut chain = ArmChain::from_pose(&s, &lp, 0, Side::Left).unwrap();
        for t in &far {
            chain.solve(*t, &options);
            let c = spine_changes(&chain, &lp);
            let small = 0.2f64.to_radians();
            if c.iter().all(|v| v.length() > small) {
                moved[mode] += 1;
                // Alternating: a joint turning against its neighbour (the angle between
                // their turns over 90°).
                if c[0].dot(c[1]) < 0.0 || c[1].dot(c[2]) < 0.0 {
                    alternating[mode] += 1;
                }
            }
        }
    }
    println!(
        "spine: coherent {}/{} solves with all three joints moving alternate, per-bone {}/{}",
        alternating[0], moved[0], alternating[1], moved[1]
    );
    assert!(moved[0] > 100, "the targets did not make the spine move");
    assert_eq!(alternating[0], 0);
    // The measure does see the zig-zag: plain per-bone FABRIK makes it.
    assert!(alternating[1] > 0);
}

// ---------------------------------------------------------------- determinism, speed

#[test]
fn solving_is_deterministic() {
    let (s, m) = walker();
    let lp = one_frame(&s, &m, 0);
    let t = targets(&s, &lp, Side::Left, 50, 9);
    let run = || {
        let mut chain = ArmChain::from_pose(&s, &lp, 0, Side::Left).unwrap();
        let mut bits = Vec::new();
        for target in &t {
            let out = chain.solve(*target, &IkOptions::default());
            bits.push(out.error_m.to_bits());
            for p in chain.positions() {
                bits.extend(p.to_array().map(f64::to_bits));
            }
            for a in chain.angles() {
                bits.extend(a.map(f64::to_bits));
            }
        }
        bits
    };
    assert_eq!(run(), run());
    // A chain reused for many solves gives what a fresh one gives.
    let mut reused = ArmChain::from_pose(&s, &lp, 0, Side::Left).unwrap();
    for target in &t {
        reused.solve(*target, &IkOptions::default());
    }
    let mut fresh = ArmChain::from_pose(&s, &lp, 0, Side::Left).unwrap();
    fresh.solve(*t.last().unwrap(), &IkOptions::default());
    assert_eq!(reused.positions(), fresh.positions());
}

#[test]
fn solving_does_not_allocate() {
    let (s, m) = walker();
    let lp = one_frame(&s, &m, 0);
    let t = targets(&s, &lp, Side::Left, 300, 10);
    let mut chain = ArmChain::from_pose(&s, &lp, 0, Side::Left).unwrap();
    let options = IkOptions::default();
    let mut polished = 0;
    let n = allocations(|| {
        for target in &t {
            polished += usize::from(chain.solve(*target, &options).polish_steps > 0);
        }
        // Unreachable and invalid targets take the other paths.
        chain.solve(DVec3::new(5.0, 1.0, 0.0), &options);
        chain.solve(DVec3::NAN, &options);
    });
    assert_eq!(n, 0, "ArmChain::solve allocated");
    // The counter does count.
    assert_eq!(allocations(|| drop(std::hint::black_box(vec![1u8]))), 1);
    assert!(polished > 0, "no solve reached the least-squares finish");
    let mut bare = Chain::new(vec![DVec3::ZERO, DVec3::X, DVec3::new(1.0, 1.0, 0.0)]).unwrap();
    let n = allocations(|| {
        bare.solve(DVec3::new(0.5, 1.2, 0.3), &options);
        bare.solve(DVec3::new(9.0, 0.0, 0.0), &options);
    });
    assert_eq!(n, 0, "Chain::solve allocated");
}

/// Timing: `cargo test --release -p walkreach --test ik -- --ignored --nocapture`.
#[test]
#[ignore]
fn bench_release() {
    let (s, m) = walker();
    let lp = one_frame(&s, &m, 0);
    let report = |name: &str, s: &Skeleton, lp: &LocalPoses| {
        for side in [Side::Left, Side::Right] {
            for n in [1000, 10_000] {
                let r = bench_solves(s, lp, 0, side, n, 42, &IkOptions::default()).unwrap();
                println!(
                    "{name} {side:?}, {n} targets: mean {:.2} µs, median {:.2} µs, p99 {:.1} µs, \
                     {:.2} % converged, median {} iterations",
                    r.mean_us,
                    r.median_us,
                    r.p99_us,
                    100.0 * r.success_rate,
                    r.median_iterations
                );
            }
        }
    };
    report("walker", &s, &lp);
    // FABRIK's passes alone: no least-squares finish (and so no handover to it).
    let alone = IkOptions {
        polish_steps: 0,
        crawl_fraction: 0.0,
        ..IkOptions::default()
    };
    for side in [Side::Left, Side::Right] {
        let r = bench_solves(&s, &lp, 0, side, 10_000, 42, &alone).unwrap();
        println!(
            "walker {side:?}, FABRIK passes alone, 10000 targets: mean {:.2} µs, median {:.2} µs, \
             {:.2} % converged, median {} iterations",
            r.mean_us,
            r.median_us,
            100.0 * r.success_rate,
            r.median_iterations
        );
    }
    // The whole call, setup and answer included.
    let t = targets(&s, &lp, Side::Left, 2000, 43);
    let start = std::time::Instant::now();
    for target in &t {
        std::hint::black_box(solve_reach(
            &s,
            &lp,
            0,
            *target,
            Side::Left,
            &IkOptions::default(),
        ))
        .unwrap();
    }
    let us = start.elapsed().as_secs_f64() * 1e6 / t.len() as f64;
    println!("walker solve_reach (from_pose + solve + answer): mean {us:.2} µs");
    if let Some((s, m)) = cmu() {
        report("CMU 16", &s, &one_frame(&s, &m, 0));
    }
}

// ---------------------------------------------------------------- the teaching trace

#[test]
fn trace_steps_through_fabrik_pass_by_pass() {
    let (s, m) = walker();
    let lp = one_frame(&s, &m, 0);
    let options = IkOptions::default();
    let mut traced = ArmChain::from_pose(&s, &lp, 0, Side::Left).unwrap();
    let mut plain = ArmChain::from_pose(&s, &lp, 0, Side::Left).unwrap();
    let start = *traced.start_positions();
    let lengths = traced.lengths();
    let mut t = targets(&s, &lp, Side::Left, 300, 12);
    // And the other paths: out of reach, and a hand on the shoulder (past full flexion).
    t.push(start[4] + DVec3::new(1.4, 0.0, 1.4));
    t.push(start[4] + 0.02 * (start[5] - start[4]).normalize());
    let (mut forward, mut finish, mut best) = (0, 0, 0);
    for (i, target) in t.iter().enumerate() {
        let (out, steps) = traced.solve_traced(*target, &options);
        // The same answer as the untraced solve.
        assert_eq!(out, plain.solve(*target, &options), "target {i}");
        assert_eq!(traced.positions(), plain.positions(), "target {i}");
        // First the start pose, last the solution the chain holds.
        assert_eq!(steps[0].kind, TraceKind::Start);
        assert_eq!(steps[0].label, "start");
        assert_eq!(steps[0].points, start);
        assert_eq!(
            &steps.last().unwrap().points,
            traced.positions(),
            "target {i}"
        );
        let mut iteration = 0;
        let mut backward = 0;
        let mut squares = 0;
        for (k, step) in steps.iter().enumerate() {
            let p = &step.points;
            // Every recorded pose keeps the segment lengths.
            for (j, d) in lengths.iter().enumerate() {
                assert!(
                    (p[j].distance(p[j + 1]) - d).abs() < 1e-9,
                    "target {i} step {k}"
                );
            }
            assert_eq!(step.error_m, p[ARM_POINTS - 1].distance(*target));
            match step.kind {
                TraceKind::Start => assert_eq!(k, 0),
                TraceKind::Forward => {
                    // A forward pass puts the hand on the target.
                    assert!(
                        p[ARM_POINTS - 1].distance(*target) < 1e-12,
                        "target {i} step {k}"
                    );
                    assert_eq!(step.iteration, iteration + 1);
                    assert_eq!(step.label, format!("forward {}", step.iteration));
                    forward += 1;
                }
                TraceKind::Backward => {
                    // A backward pass puts the root back at its fixed place.
                    assert_eq!(p[0], start[0], "target {i} step {k}");
                    iteration = step.iteration;
                    backward += 1;
                    if iteration == 1 {
                        assert_eq!(step.label, "backward 1 (arm alone)");
                        assert_eq!(k, 1);
                    } else {
                        assert_eq!(steps[k - 1].kind, TraceKind::Forward);
                        assert_eq!(steps[k - 1].iteration, iteration);
                        assert_eq!(step.label, format!("backward {iteration}"));
                    }
                }
                TraceKind::Best => {
                    assert_eq!(p[0], start[0]);
                    best += 1;
                }
                TraceKind::LeastSquares => {
                    assert_eq!(p[0], start[0]);
                    squares += 1;
                    assert_eq!(step.iteration, squares);
                    assert_eq!(step.label, format!("least squares {squares}"));
                }
            }
        }
        // One backward step per FABRIK iteration, one per least-squares step.
        assert_eq!(backward, out.iterations, "target {i}: {out:?}");
        assert_eq!(squares, out.polish_steps, "target {i}: {out:?}");
        finish += usize::from(squares > 0);
    }
    println!("trace: {forward} forward passes, {finish} solves finished by least squares, {best} returns to a best pose");
    assert!(
        forward > 50 && finish > 0,
        "the targets did not exercise the passes"
    );
    // A non-finite target: the start alone, and the error status.
    let (out, steps) = traced.solve_traced(DVec3::new(f64::NAN, 0.0, 0.0), &options);
    assert_eq!(out.status, ReachStatus::InvalidTarget);
    assert_eq!(steps.len(), 1);
    assert_eq!(steps[0].points, start);
    assert!(steps[0].error_m.is_nan());
}

#[test]
fn crawling_fabrik_hands_over_to_least_squares() {
    // The same 1,000 targets with the handover on (default) and off: at least as many
    // solved, for about half the FABRIK passes after the first (the slow tail of the time).
    let (s, m) = walker();
    let lp = one_frame(&s, &m, 0);
    let t = targets(&s, &lp, Side::Right, 1000, 2);
    let on = IkOptions::default();
    let off = IkOptions {
        crawl_fraction: 0.0,
        ..IkOptions::default()
    };
    let mut chain = ArmChain::from_pose(&s, &lp, 0, Side::Right).unwrap();
    let mut run = |options: &IkOptions| {
        let (mut ok, mut passes, mut squares) = (0, 0, 0);
        for target in &t {
            let out = chain.solve(*target, options);
            check_solution(&chain, options, "handover");
            ok += usize::from(out.status.is_success());
            passes += out.iterations;
            squares += out.polish_steps;
        }
        (ok, passes, squares)
    };
    let (ok_on, passes_on, squares_on) = run(&on);
    let (ok_off, passes_off, squares_off) = run(&off);
    println!(
        "handover on: {ok_on} solved, {passes_on} passes, {squares_on} least-squares steps; \
         off: {ok_off} solved, {passes_off} passes, {squares_off} steps"
    );
    assert!(ok_on >= ok_off);
    // Every solve has iteration 1 (the arm alone); the passes after it are the tail.
    let n = t.len();
    assert!(((passes_on - n) as f64) < 0.6 * (passes_off - n) as f64);
}

#[test]
fn random_targets_are_seeded_and_reachable() {
    let (s, m) = walker();
    let lp = one_frame(&s, &m, 0);
    let options = IkOptions::default();
    let chain = ArmChain::from_pose(&s, &lp, 0, Side::Left).unwrap();
    let a = random_targets(&chain, 200, 7, &options);
    assert_eq!(a, random_targets(&chain, 200, 7, &options));
    assert_ne!(a, random_targets(&chain, 200, 8, &options));
    let root = chain.start_positions()[0];
    assert!(a
        .iter()
        .all(|t| t.is_finite() && t.distance(root) <= chain.reach()));
    // The hands of in-model poses by the crate's own forward kinematics, too.
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let hand = chain.joints()[ARM_POINTS - 1];
    for t in &a[..20] {
        let angles = chain.random_angles(&mut rng, &options);
        let fk_hand = world(&s, &with_angles(&s, &lp, &chain, &angles))[hand];
        assert!(fk_hand.distance(*t) < 1e-5);
    }
}

#[test]
fn bench_chain_with_any_clock() {
    // A fake clock that ticks one microsecond per reading: the report is exact.
    let (s, m) = walker();
    let lp = one_frame(&s, &m, 0);
    let options = IkOptions::default();
    let mut chain = ArmChain::from_pose(&s, &lp, 0, Side::Left).unwrap();
    let t = random_targets(&chain, 100, 3, &options);
    let mut tick = 0.0;
    let mut clock = || {
        tick += 1.0;
        tick
    };
    // At least 4 µs a target: four solves between the first reading and the fifth.
    let r = bench_chain(&mut chain, &t, &options, 4.0, &mut clock);
    assert_eq!((r.solves, r.timed_solves), (100, 400));
    assert_eq!((r.median_us, r.mean_us, r.p99_us), (1.0, 1.0, 1.0));
    // The batch: two readings around 100 solves.
    assert_eq!(r.batch_mean_us, 0.01);
    assert!(r.success_rate >= 0.99, "{r:?}");
    assert!(r.max_converged_error_m < options.tolerance_m);
    // No minimum: one solve a target.
    let r = bench_chain(&mut chain, &t, &options, 0.0, &mut clock);
    assert_eq!(r.timed_solves, 100);
    // A clock that never advances (or is NaN) does not hang it.
    let r = bench_chain(&mut chain, &t[..1], &options, 10.0, || 0.0);
    assert_eq!(r.timed_solves, 100_000);
    let r = bench_chain(&mut chain, &t[..3], &options, 10.0, || f64::NAN);
    assert_eq!(r.timed_solves, 3);
    let empty = bench_chain(&mut chain, &[], &options, 0.0, || 0.0);
    assert_eq!(empty.solves, 0);
    assert!(empty.mean_us.is_nan() && empty.success_rate.is_nan());
}

// ---------------------------------------------------------------- least lean (issue 11)

/// The thorax's world turn (degrees) of a solved chain from its start.
fn thorax_turn(chain: &ArmChain) -> f64 {
    (chain.globals()[2] * chain.start_globals()[2].inverse())
        .to_axis_angle()
        .1
        .to_degrees()
}

/// With `least_lean`, a reach leans as much as it needs and no more: targets the arm (and
/// clavicle) reach from the standing shoulder leave the spine as it was, farther ones (the
/// spine allowed 15° a dof, as a walk-and-reach allows it) are reached leaning less than
/// FABRIK's forward pass pulls it, and no solve that converged without it fails with it.
#[test]
fn least_lean_bends_the_spine_only_as_far_as_the_reach_needs() {
    let (s, m) = walker();
    let lp = one_frame(&s, &m, 0);
    let leaning = IkOptions {
        spine_cap_deg: 15.0,
        ..IkOptions::default()
    };
    let least = IkOptions {
        least_lean: true,
        ..leaning
    };
    let upright = IkOptions {
        spine_cap_deg: 0.0,
        ..leaning
    };
    for side in [Side::Left, Side::Right] {
        let mut chain = ArmChain::from_pose(&s, &lp, 0, side).unwrap();
        let (mut near, mut far, mut less, mut total) = (0, 0, 0, [0.0f64; 2]);
        let mut near_leant = 0;
        for t in random_targets(&chain, 2000, 11, &leaning) {
            let o_fabrik = chain.solve(t, &leaning);
            let fabrik = thorax_turn(&chain);
            let o_least = chain.solve(t, &least);
            let lean = thorax_turn(&chain);
            if o_fabrik.status.is_success() {
                assert!(
                    o_least.status.is_success(),
                    "{side:?} {t}: least lean lost the target"
                );
            }
            if !o_least.status.is_success() {
                continue;
            }
            assert!(
                lean <= fabrik + 1e-6,
                "{side:?} {t}: leans {lean:.2}° > {fabrik:.2}°"
            );
            // Within the arm's reach from the shoulder as it stands (the spine held: the
            // arm and clavicle alone converge), no lean at all.
            let alone = chain.solve(t, &upright).status.is_success();
            if alone {
                near += 1;
                if fabrik > 0.5 {
                    near_leant += 1;
                }
                assert!(
                    lean < 1e-9,
                    "{side:?} {t}: leans {lean:.3}° within arm's reach"
                );
            } else {
                far += 1;
                total[0] += fabrik;
                total[1] += lean;
                if lean < fabrik - 0.5 {
                    less += 1;
                }
            }
        }
        println!(
            "{side:?}: {near} targets within arm's reach (no lean; FABRIK leant for \
             {near_leant}), {far} beyond: mean thorax turn {:.1}° as FABRIK leans, {:.1}° with \
             least lean ({less} leaning less)",
            total[0] / far as f64,
            total[1] / far as f64
        );
        assert!(near > 100 && far > 100, "{near} near, {far} far");
        // (These targets are hand positions of random in-limit poses, leaning up to the cap:
        // most need the lean they get; where FABRIK overshoots, least lean takes it back.)
        assert!(less > 10, "least lean never leant less than FABRIK");
    }
}
