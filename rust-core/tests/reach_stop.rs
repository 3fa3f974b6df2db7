//! A reach a person would make (issue 11): on seeded targets 2–5 m from the start at
//! 0.7–1.6 m height, reached directly and at a path's end, the character stops to reach where
//! the library can stand (≥ 90 %), with the reaching shoulder toward the target, leaning no
//! more than the reach needs, the other arm hanging by the side; with no stop possible it
//! reaches on the move with the legs walking on; and `walkreach reach --out` exports all of it.
#![allow(clippy::disallowed_methods)] // native-only test code: the standard library's math is fine here

mod common;
use common::*;
use glam::{DQuat, DVec3};
use std::sync::OnceLock;
use walkreach::graph::{Analysis, MotionGraph, Silent};
use walkreach::ik::{ArmChain, Side};
use walkreach::plan::{FloorPath, PlanGraph};
use walkreach::reach::{self, ReachParams, ReachPlan, ReachResult};
use walkreach::{fk, Poses, Skeleton};

// ---------------------------------------------------------------- the seeded targets

/// SplitMix64: the suite's own seeded generator (the same targets on every platform).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// A target, and the path that ends at it (`None`: a direct approach).
#[derive(Debug, Clone)]
struct Case {
    target: DVec3,
    path: Option<FloorPath>,
}

/// `n` targets from `seed`: 2–5 m from the start in any direction, 0.7–1.6 m high; every
/// other one at the end of a path that bends (halfway out, up to 1.2 m to one side, then on
/// to 0.6 m short of the target).
/// The case was reached (its message says why not).
fn assert_reached(c: &Case, r: &ReachPlan) {
    assert_eq!(
        r.result,
        ReachResult::Reached,
        "{}: {}",
        c.target,
        r.message
    );
}

fn cases(n: usize, seed: u64) -> Vec<Case> {
    let mut rng = Rng(seed);
    (0..n)
        .map(|i| {
            let d = rng.uniform(2.0, 5.0);
            let a = rng.uniform(-std::f64::consts::PI, std::f64::consts::PI);
            let y = rng.uniform(0.7, 1.6);
            let target = DVec3::new(d * a.sin(), y, d * a.cos());
            let path = (i % 2 == 1).then(|| {
                let off = rng.uniform(-1.2, 1.2);
                let (ux, uz) = (a.sin(), a.cos());
                let mid = (0.5 * d * ux + off * uz, 0.5 * d * uz - off * ux);
                let (dx, dz) = (target.x - mid.0, target.z - mid.1);
                let l = dx.hypot(dz);
                let k = (l - 0.6) / l;
                FloorPath::new(&[(0.0, 0.0), mid, (mid.0 + dx * k, mid.1 + dz * k)]).unwrap()
            });
            Case { target, path }
        })
        .collect()
}

struct Library {
    s: Skeleton,
    an: Analysis,
    mg: MotionGraph,
    pg: PlanGraph,
    tables: walkreach::plan::Reach,
}

impl Library {
    fn of(s: Skeleton, ms: &[walkreach::Motion]) -> Library {
        let (an, mg) = graph_of(&s, ms);
        let pg = PlanGraph::new(&an, &mg);
        let tables = walkreach::plan::Reach::new(&pg, ReachParams::default().plan.horizon_frames());
        Library {
            s,
            an,
            mg,
            pg,
            tables,
        }
    }

    fn reach(&self, c: &Case, p: &ReachParams) -> ReachPlan {
        reach::plan_reach(
            &self.s,
            &self.an,
            &self.mg,
            &self.pg,
            &self.tables,
            c.target,
            c.path.as_ref(),
            p,
            &mut Silent,
        )
        .unwrap()
    }
}

/// The default library without its clips that stand (idle, start, stop): walks only.
fn walks_only() -> (Skeleton, Vec<walkreach::Motion>) {
    let (s, ms) = default_library();
    let ms = ms
        .into_iter()
        .zip(LIBRARY_CLIPS)
        .filter(|(_, n)| !["idle", "start", "stop"].contains(n))
        .map(|(m, _)| m)
        .collect();
    (s, ms)
}

/// Targets in the suite: 16 direct approaches and 16 at a path's end.
const SUITE: usize = 32;
const SEED: u64 = 11;

/// The suite on the default library, planned once for every test here.
fn suite() -> &'static (Library, Vec<(Case, ReachPlan)>) {
    static S: OnceLock<(Library, Vec<(Case, ReachPlan)>)> = OnceLock::new();
    S.get_or_init(|| {
        let (s, ms) = default_library();
        let lib = Library::of(s, &ms);
        let p = ReachParams::default();
        let plans = cases(SUITE, SEED)
            .into_iter()
            .map(|c| {
                let r = lib.reach(&c, &p);
                (c, r)
            })
            .collect();
        (lib, plans)
    })
}

// ---------------------------------------------------------------- measures

fn joint(s: &Skeleton, name: &str) -> usize {
    s.joint_index(name)
        .unwrap_or_else(|| panic!("no joint {name}"))
}

fn side_prefix(side: Side) -> &'static str {
    match side {
        Side::Left => "l",
        Side::Right => "r",
    }
}

fn other(side: Side) -> Side {
    match side {
        Side::Left => Side::Right,
        Side::Right => Side::Left,
    }
}

/// Whether frame `at` of `p` (root floor positions `root`) stands: the root nearly still
/// (below the planner's standing speed) and both feet on the floor and still: for each, its
/// heel (the ankle), ball or toe tip within 2.5 cm of that point's lowest in the motion (as
/// `quality::plants` measures heights: capture puts a resting foot a little above where a
/// rolling toe gets) and its heel slower than 0.2 m/s.
fn stands(s: &Skeleton, p: &Poses, root: &[DVec3], at: usize) -> bool {
    let fps = 30.0;
    let (a, b) = (root[at.saturating_sub(1)], root[at]);
    if (b.x - a.x).hypot(b.z - a.z) * fps >= walkreach::plan::STANDING_SPEED {
        return false;
    }
    let feet = walkreach::quality::FootPoints::of(s).unwrap();
    let y = |f: usize, j: usize| p.position(f, j).y as f64;
    let lowest = |j: usize| (0..p.frames).map(|f| y(f, j)).fold(f64::INFINITY, f64::min);
    [feet.left, feet.right].iter().all(|pts| {
        let heel = |f: usize| p.position(f, pts[0]).as_dvec3();
        pts.iter().any(|&j| y(at, j) - lowest(j) < 0.025)
            && heel(at).distance(heel(at.saturating_sub(1))) * fps < 0.2
    })
}

/// Whether the reach stopped to reach: reached, not on the move, the placement a standing
/// frame, and the body holding it (the root and legs as at the placement to the end).
fn stopped(s: &Skeleton, r: &ReachPlan) -> bool {
    let Some(at) = r.placement else {
        return false;
    };
    if r.result != ReachResult::Reached || r.on_the_move {
        return false;
    }
    let p = fk::forward(s, &r.motion);
    let j = r.motion.joints;
    let legs: Vec<usize> = ["lfemur", "ltibia", "lfoot", "rfemur", "rtibia", "rfoot"]
        .iter()
        .map(|n| joint(s, n))
        .collect();
    let holds = (at..r.motion.frames).all(|f| {
        r.motion.root[f] == r.motion.root[at]
            && legs
                .iter()
                .all(|&k| r.motion.local[f * j + k] == r.motion.local[at * j + k])
    });
    holds && stands(s, &p, &r.motion.root, at)
}

/// The body's facing on the floor at frame `f` (its root's forward axis).
fn facing(r: &ReachPlan, f: usize) -> DVec3 {
    let q = r.motion.local[f * r.motion.joints];
    let h = walkreach::plan::heading_of(q);
    DVec3::new(h.sin(), 0.0, h.cos())
}

/// Where the reaching hand stands to the target at the placement: the angle (degrees)
/// between the body's facing and the floor direction from the reaching shoulder to the
/// target, how far ahead of the shoulder the target is (m), and how far it lies to the
/// body's left of the root (m).
fn stance(s: &Skeleton, r: &ReachPlan, target: DVec3) -> (f64, f64, f64) {
    let at = r.placement.unwrap();
    let side = r.solution.as_ref().unwrap().side;
    let p = fk::forward(s, &r.motion);
    let shoulder = p
        .position(at, joint(s, &format!("{}clavicle", side_prefix(side))))
        .as_dvec3();
    let f = facing(r, at);
    let to = DVec3::new(target.x - shoulder.x, 0.0, target.z - shoulder.z);
    let left = DVec3::Y.cross(f);
    (
        f.angle_between(to).to_degrees(),
        f.dot(to),
        left.dot(target - r.motion.root[at]),
    )
}

/// The angle (degrees) between two frames' world rotations of joint `j`.
fn turn_between(p: &Poses, j: usize, f0: usize, f1: usize) -> f64 {
    let q0: DQuat = p.rotations[f0 * p.joints + j].as_dquat();
    let q1: DQuat = p.rotations[f1 * p.joints + j].as_dquat();
    (q1 * q0.inverse()).to_axis_angle().1.to_degrees()
}

/// The `side` arm at frame `f`: its upper arm's angle from straight down and its elbow's
/// bend (degrees, between the upper arm and the forearm).
fn arm_pose(s: &Skeleton, p: &Poses, side: Side, f: usize) -> (f64, f64) {
    let x = side_prefix(side);
    let at = |n: &str| p.position(f, joint(s, &format!("{x}{n}"))).as_dvec3();
    let (shoulder, elbow, wrist) = (at("clavicle"), at("humerus"), at("radius"));
    let upper = (elbow - shoulder).normalize();
    let fore = (wrist - elbow).normalize();
    (
        upper.angle_between(DVec3::NEG_Y).to_degrees(),
        upper.angle_between(fore).to_degrees(),
    )
}

// ---------------------------------------------------------------- 1. it stops to reach

/// Where the library can stand (the default library has idle, start and stop clips), the
/// character stops to reach: on the seeded suite, in at least 90 % of the cases, the
/// placement is a standing frame (root nearly still, both feet on the floor) and the body
/// holds it while the arm reaches.
#[test]
fn the_character_stops_to_reach_in_at_least_90_percent_of_seeded_targets() {
    let (lib, plans) = suite();
    let mut stops = [0usize; 2];
    let mut all = [0usize; 2];
    for (c, r) in plans {
        assert_reached(c, r);
        let family = usize::from(c.path.is_some());
        all[family] += 1;
        if stopped(&lib.s, r) {
            stops[family] += 1;
        } else {
            println!("on the move: {} ({:?})", c.target, r.notes);
        }
    }
    let rate = (stops[0] + stops[1]) as f64 / plans.len() as f64;
    println!(
        "stopped to reach: {}/{} direct, {}/{} at a path's end, {:.0} % in all",
        stops[0],
        all[0],
        stops[1],
        all[1],
        100.0 * rate
    );
    assert!(rate >= 0.9, "stopped in {:.0} % of cases", 100.0 * rate);
}

// ---------------------------------------------------------------- 2. facing

/// It stops with the reaching shoulder toward the target: seen from that shoulder, the
/// target is in front (at least 0.2 m ahead, within 45° of the facing), and the hand is the
/// one on the target's side of the body (a target near the midline may take either).
#[test]
fn it_stops_with_the_reaching_shoulder_toward_the_target() {
    let (lib, plans) = suite();
    let mut worst: f64 = 0.0;
    for (c, r) in plans.iter().filter(|(_, r)| stopped(&lib.s, r)) {
        let (angle, ahead, lateral) = stance(&lib.s, r, c.target);
        let side = r.solution.as_ref().unwrap().side;
        worst = worst.max(angle);
        assert!(
            angle <= reach::FACING_MAX_DEG + 1e-6,
            "{}: the target is {angle:.0}° off the facing from the {side:?} shoulder",
            c.target
        );
        assert!(
            ahead >= reach::AHEAD_MIN_M - 1e-6,
            "{}: {ahead:.2} m ahead",
            c.target
        );
        let across = match side {
            Side::Left => -lateral,
            Side::Right => lateral,
        };
        assert!(
            across <= reach::MIDLINE_M + 1e-6,
            "{}: the {side:?} hand reaches {across:.2} m across the body",
            c.target
        );
    }
    println!("the target is at most {worst:.0}° off the facing from the reaching shoulder");
}

// ---------------------------------------------------------------- 3. lean

/// The spine leans as much as needed and no more: no reach turns the thorax more than
/// [`reach::LEAN_MAX_DEG`] (30°) from the walk's pose; one the arm and clavicle reach from
/// the standing shoulder turns it not at all; and the reach the viewer saw stoop 66° (a
/// target at 1 m, the spine's 15° a dof bending as one) stands upright.
#[test]
fn the_spine_leans_as_much_as_needed_and_no_more() {
    let (lib, plans) = suite();
    let s = &lib.s;
    let thorax = joint(s, "thorax");
    let upright = walkreach::ik::IkOptions {
        spine_cap_deg: 0.0,
        ..ReachParams::default().ik
    };
    let (mut within, mut leaning) = (0, 0);
    for (c, r) in plans.iter().filter(|(_, r)| stopped(s, r)) {
        let at = r.placement.unwrap();
        let p = fk::forward(s, &r.motion);
        let lean = turn_between(&p, thorax, at, r.hold_from);
        assert!(
            lean <= reach::LEAN_MAX_DEG + 0.01,
            "{}: the thorax turns {lean:.1}°",
            c.target
        );
        assert!((lean - r.lean_deg).abs() < 0.01, "{lean} vs {}", r.lean_deg);
        let side = r.solution.as_ref().unwrap().side;
        let mut chain = ArmChain::from_pose(s, &r.motion, at, side).unwrap();
        if chain.solve(c.target, &upright).status.is_success() {
            within += 1;
            assert!(
                lean < 1e-6,
                "{}: within arm's reach, leans {lean:.2}°",
                c.target
            );
        } else {
            leaning += 1;
        }
    }
    println!("{within} stops reached without leaning, {leaning} leaning at most 30°");
    assert!(within > 0 && leaning > 0);
    // The viewer's reach.
    let c = Case {
        target: DVec3::new(0.4, 1.0, 3.0),
        path: None,
    };
    let r = lib.reach(&c, &ReachParams::default());
    assert!(stopped(s, &r), "{}", r.message);
    let p = fk::forward(s, &r.motion);
    let lean = turn_between(&p, thorax, r.placement.unwrap(), r.hold_from);
    println!("(0.4, 1, 3): the thorax turns {lean:.1}° ({})", r.message);
    assert!(lean <= 10.0, "(0.4, 1, 3): the thorax turns {lean:.1}°");
}

// ---------------------------------------------------------------- 4. the other arm

/// The other arm settles by the side over the ease: at the hold its upper arm hangs within
/// [`reach::RELAX_CONE_DEG`] of straight down with the elbow a little bent, however far the
/// spine leans (an arm that kept its angles would swing out with the thorax), and it is
/// still through the hold.
#[test]
fn the_other_arm_settles_by_the_side() {
    let (lib, plans) = suite();
    let s = &lib.s;
    let mut leant = 0;
    for (c, r) in plans.iter().filter(|(_, r)| stopped(s, r)) {
        let side = other(r.solution.as_ref().unwrap().side);
        let p = fk::forward(s, &r.motion);
        let (down, bend) = arm_pose(s, &p, side, r.hold_from);
        if r.lean_deg >= 10.0 {
            leant += 1;
        }
        assert!(
            down <= reach::RELAX_CONE_DEG + 0.5,
            "{}: the {side:?} upper arm is {down:.1}° from straight down (lean {:.0}°)",
            c.target,
            r.lean_deg
        );
        assert!(
            (5.0..=30.0).contains(&bend),
            "{}: the {side:?} elbow bends {bend:.1}°",
            c.target
        );
        assert_eq!(
            arm_pose(s, &p, side, r.hold_to - 1),
            (down, bend),
            "{}: the arm moves in the hold",
            c.target
        );
    }
    assert!(
        leant > 0,
        "no stop leant 10° or more: the test shows nothing"
    );
}

// ---------------------------------------------------------------- 5. on the move

/// With no stop possible (a library of walks only), the hand reaches on the move and the
/// legs keep walking: through the reach the root and legs play the walk as planned (the
/// walk's own synthesized frames), the root moves at walking speed, the hand holds the target
/// while the body passes and moves without a jolt; the spine leans at most 30°.
#[test]
fn with_no_stop_possible_the_legs_walk_on_while_the_hand_reaches() {
    let (s, ms) = walks_only();
    let lib = Library::of(s, &ms);
    let s = &lib.s;
    let legs: Vec<usize> = [
        "lhipjoint",
        "lfemur",
        "ltibia",
        "lfoot",
        "ltoes",
        "rhipjoint",
        "rfemur",
        "rtibia",
        "rfoot",
        "rtoes",
    ]
    .iter()
    .map(|n| joint(s, n))
    .collect();
    let thorax = joint(s, "thorax");
    for c in cases(6, SEED) {
        let r = lib.reach(&c, &ReachParams::default());
        assert_reached(&c, &r);
        assert!(r.on_the_move, "{}: {}", c.target, r.message);
        let at = r.placement.unwrap();
        assert!(r.reach_from < at && at == r.hold_from && r.hold_to > r.hold_from);
        // (The walk as the reach plays it: its feet held, as a plain walk's are.)
        let feet =
            walkreach::footskate::FootCleanup::new(&lib.s, &lib.an, Default::default()).unwrap();
        let walk = walkreach::plan::synthesize_walk(
            &lib.an,
            &lib.mg,
            &lib.pg,
            &r.walk,
            &lib.s,
            Some(&feet),
        )
        .motion;
        assert!(walk.frames >= r.motion.frames);
        let j = r.motion.joints;
        let fps = r.motion.fps;
        for f in 0..r.motion.frames {
            assert_eq!(r.motion.root[f], walk.root[f], "{}: root at {f}", c.target);
            assert_eq!(r.motion.local[f * j], walk.local[f * j]);
            for &k in &legs {
                assert_eq!(r.motion.local[f * j + k], walk.local[f * j + k]);
            }
        }
        for f in r.reach_from + 1..r.motion.frames {
            let (a, b) = (r.motion.root[f - 1], r.motion.root[f]);
            let speed = (b.x - a.x).hypot(b.z - a.z) * fps;
            assert!(
                speed > 0.5,
                "{}: the root moves at {speed:.2} m/s at {f}",
                c.target
            );
        }
        // Not frozen mid-step: the legs move frame to frame through the reach.
        let moving = (r.reach_from + 1..r.motion.frames)
            .filter(|&f| r.motion.local[f * j + legs[2]] != r.motion.local[(f - 1) * j + legs[2]])
            .count();
        assert_eq!(moving, r.motion.frames - r.reach_from - 1);
        let p = fk::forward(s, &r.motion);
        let sol = r.solution.as_ref().unwrap();
        let hand = sol.joints[sol.joints.len() - 1];
        let h = |f: usize| p.position(f, hand).as_dvec3();
        for f in r.hold_from..r.hold_to {
            assert!(
                h(f).distance(c.target) < 1.5e-3,
                "{}: hand off at {f}",
                c.target
            );
        }
        let jolt = (r.reach_from.max(1)..r.motion.frames - 1)
            .map(|f| (h(f + 1) - 2.0 * h(f) + h(f - 1)).length())
            .fold(0.0, f64::max);
        assert!(
            jolt < 0.05,
            "{}: the hand jolts {jolt:.3} m/frame²",
            c.target
        );
        let wp = fk::forward(s, &walk);
        for f in r.hold_from..r.hold_to {
            let q0 = wp.rotations[f * wp.joints + thorax].as_dquat();
            let q1 = p.rotations[f * p.joints + thorax].as_dquat();
            let lean = (q1 * q0.inverse()).to_axis_angle().1.to_degrees();
            assert!(
                lean <= reach::LEAN_MAX_DEG + 0.01,
                "{}: leans {lean:.1}°",
                c.target
            );
        }
        if c.path.is_none() && c.target == cases(1, SEED)[0].target {
            // Deterministic: the same inputs, the same motion to the bit.
            let again = lib.reach(&c, &ReachParams::default());
            assert_eq!(again.motion.local, r.motion.local);
            assert_eq!(again.motion.root, r.motion.root);
        }
        println!(
            "{}: {} (the hand holds {:.2} s on the move)",
            c.target,
            r.message,
            (r.hold_to - r.hold_from) as f64 / fps
        );
    }
}

// ---------------------------------------------------------------- 6. the export

fn tmp(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("walkreach-reach-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn library_args(clips: &[&str]) -> Vec<String> {
    let dir = library_dir();
    let mut a = vec![
        "--asf".to_string(),
        dir.join("walker.asf").display().to_string(),
    ];
    for n in clips {
        a.push("--amc".into());
        a.push(dir.join(format!("{n}.amc")).display().to_string());
    }
    a
}

/// `walkreach reach … --out` and the AMC read back.
fn cli_reach(
    clips: &[&str],
    target: &str,
    extra: &[&str],
) -> (serde_json::Value, walkreach::LocalPoses) {
    let out = tmp(&target.replace(',', "_")).join("reach.amc");
    let mut args = vec!["reach".to_string()];
    args.extend(library_args(clips));
    args.extend(["--target", target, "--json", "--out"].map(String::from));
    args.push(out.display().to_string());
    args.extend(extra.iter().map(|x| x.to_string()));
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_walkreach"))
        .args(&args)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let (s, _) = default_library();
    let text = std::fs::read_to_string(&out).unwrap();
    let m = walkreach::parse_amc("reach.amc", &text, &s, 30.0).unwrap();
    (j, walkreach::local_poses(&s, &m))
}

/// The walk-and-reach exported as AMC holds all of it: read back, the walk stops at a
/// standing frame, the head turns before the hand sets off, the hand speeds up once and
/// slows down once onto the target and holds it, the thorax leans at most 30°, the other arm
/// hangs by the side, and the arm gives back; and on a library of walks the legs walk on.
#[test]
fn the_exported_amc_holds_the_whole_reach() {
    let (s, _) = default_library();
    let (j, lp) = cli_reach(&LIBRARY_CLIPS, "0.4,1,3", &["--give-back"]);
    assert_eq!(j["reach"]["result"], "Reached", "{j}");
    assert_eq!(j["reach"]["on_the_move"], false);
    let at = j["reach"]["placement"].as_u64().unwrap() as usize;
    let hold_from = j["reach"]["hold_from"].as_u64().unwrap() as usize;
    let hold_to = j["reach"]["hold_to"].as_u64().unwrap() as usize;
    let side = if j["reach"]["hand"] == "Left" {
        Side::Left
    } else {
        Side::Right
    };
    let target = DVec3::new(0.4, 1.0, 3.0);
    let p = fk::forward(&s, &lp);
    // It stops, feet on the floor, and holds still.
    assert!(stands(&s, &p, &lp.root, at));
    assert!((at..lp.frames).all(|f| lp.root[f].distance(lp.root[at]) < 1e-6));
    // The head turns first; the hand waits, then moves on one bell-shaped speed profile.
    let hand = joint(&s, &format!("{}hand", side_prefix(side)));
    let h = |f: usize| p.position(f, hand).as_dvec3();
    let lead = (reach::GAZE_LEAD_S * 30.0).round() as usize;
    let head = joint(&s, "head");
    assert!(turn_between(&p, head, at, at + lead) > 0.5);
    for f in at..at + lead {
        assert!(h(f).distance(h(f + 1)) < 1e-4, "the hand moves at {f}");
    }
    let speeds: Vec<f64> = (at + lead..hold_from)
        .map(|f| h(f).distance(h(f + 1)))
        .collect();
    let peak = (0..speeds.len())
        .max_by(|&a, &b| speeds[a].total_cmp(&speeds[b]))
        .unwrap();
    for k in 1..speeds.len() {
        let (a, b) = (speeds[k - 1], speeds[k]);
        // (AMC keeps angles to a few decimals: a hundredth of a millimetre more slack.)
        assert!(
            if k <= peak {
                b >= a - 1e-4
            } else {
                b <= a + 1e-4
            },
            "speed profile at {k}: {speeds:?}"
        );
    }
    for f in hold_from..hold_to {
        assert!(h(f).distance(target) < 0.01, "hand at {f}: {}", h(f));
    }
    // Upright, the other arm by the side.
    let lean = turn_between(&p, joint(&s, "thorax"), at, hold_from);
    assert!(lean <= reach::LEAN_MAX_DEG + 0.05, "leans {lean}°");
    let (down, bend) = arm_pose(&s, &p, other(side), hold_from);
    assert!(down <= reach::RELAX_CONE_DEG + 0.5 && (5.0..=30.0).contains(&bend));
    // Given back: the motion ends in the placement's pose.
    let last = lp.frames - 1;
    for k in 0..lp.joints {
        let (q0, q1) = (lp.local[at * lp.joints + k], lp.local[last * lp.joints + k]);
        assert!(q0.dot(q1).abs() > 1.0 - 1e-6, "joint {k} not given back");
    }
    // Walks only: on the move, the root walks on through the reach, the hand on the target.
    let walks: Vec<&str> = LIBRARY_CLIPS
        .into_iter()
        .filter(|n| !["idle", "start", "stop"].contains(n))
        .collect();
    let (j, lp) = cli_reach(&walks, "3,1,2", &[]);
    assert_eq!(j["reach"]["result"], "Reached", "{j}");
    assert_eq!(j["reach"]["on_the_move"], true);
    let reach_from = j["reach"]["reach_from"].as_u64().unwrap() as usize;
    let hold_from = j["reach"]["hold_from"].as_u64().unwrap() as usize;
    let p = fk::forward(&s, &lp);
    for f in reach_from + 1..lp.frames {
        let (a, b) = (lp.root[f - 1], lp.root[f]);
        assert!(
            (b.x - a.x).hypot(b.z - a.z) * 30.0 > 0.5,
            "the root stops at {f}"
        );
    }
    let side = if j["reach"]["hand"] == "Left" {
        Side::Left
    } else {
        Side::Right
    };
    let hand = joint(&s, &format!("{}hand", side_prefix(side)));
    let at_hold = p.position(hold_from, hand).as_dvec3();
    assert!(
        at_hold.distance(DVec3::new(3.0, 1.0, 2.0)) < 0.01,
        "{at_hold}"
    );
}

// ---------------------------------------------------------------- the measurement

/// The stop rate on more targets, and on CMU subject 16's walks and stops if present (the
/// README's numbers): `cargo test --release -p walkreach --test reach_stop -- --ignored
/// --nocapture`.
#[test]
#[ignore]
fn stop_rate_report() {
    let p = ReachParams::default();
    let report = |name: &str, lib: &Library, n: usize| {
        let t0 = std::time::Instant::now();
        let (mut stops, mut all, mut lean, mut worst) = ([0usize; 2], [0usize; 2], 0.0f64, 0.0f64);
        let (mut moving, mut held, mut upright) = (0, 0.0, 0);
        let mut ms: Vec<f64> = Vec::new();
        for c in cases(n, 5) {
            let t = std::time::Instant::now();
            let r = lib.reach(&c, &p);
            ms.push(t.elapsed().as_secs_f64() * 1000.0);
            let family = usize::from(c.path.is_some());
            all[family] += 1;
            if stopped(&lib.s, &r) {
                stops[family] += 1;
                upright += usize::from(r.lean_deg < 1e-6);
                lean = lean.max(r.lean_deg);
                worst = worst.max(stance(&lib.s, &r, c.target).0);
            } else if r.result == ReachResult::Reached && r.on_the_move {
                moving += 1;
                held += (r.hold_to - r.hold_from) as f64 / r.motion.fps;
            }
        }
        ms.sort_by(f64::total_cmp);
        println!(
            "{name}: stopped {}/{} direct, {}/{} at a path's end ({:.1} %); {upright} of the \
             stops upright, most lean {lean:.0}°, shoulder angle at most {worst:.0}°; {moving} \
             reached on the move (held {:.2} s on average); ms a reach: median {:.0}, max {:.0} \
             ({:.1} s in all)",
            stops[0],
            all[0],
            stops[1],
            all[1],
            100.0 * (stops[0] + stops[1]) as f64 / n as f64,
            held / moving.max(1) as f64,
            ms[ms.len() / 2],
            ms[ms.len() - 1],
            t0.elapsed().as_secs_f64()
        );
    };
    let (s, ms) = default_library();
    report("default library", &Library::of(s, &ms), 80);
    if let Some(dir) = cmu_dir() {
        let (s, ms) = cmu_walks(&dir, 11..=32);
        report(
            "CMU 16_11 … 16_32 (walks: no stop possible)",
            &Library::of(s, &ms),
            20,
        );
        let (s, ms) = cmu_walks(&dir, 11..=34);
        report(
            "CMU 16_11 … 16_34 (walks, and 16_33, 16_34 stop)",
            &Library::of(s, &ms),
            20,
        );
    }
}
