//! Walk, then reach (the manipulation planner's coordination): on the default library, the
//! hand ends on the target, the exported AMC puts it there too, the reach eases in on a still
//! body within the ASF limits, and bad targets get words.
#![allow(clippy::disallowed_methods)] // native-only test code: the standard library's math is fine here

mod common;
use common::*;
use glam::DVec3;
use walkreach::graph::{Analysis, MotionGraph, Silent};
use walkreach::ik::{ReachStatus, Side};
use walkreach::plan::PlanGraph;
use walkreach::reach::{self, Hand, ReachError, ReachParams, ReachResult};
use walkreach::{fk, parse_amc, write_amc, Skeleton};

fn library() -> (Skeleton, Analysis, MotionGraph) {
    let (s, ms) = default_library();
    let (an, mg) = graph_of(&s, &ms);
    (s, an, mg)
}

/// A walk and reach of `target` by a direct approach with the default options.
fn reach_direct(s: &Skeleton, an: &Analysis, mg: &MotionGraph, target: DVec3) -> reach::ReachPlan {
    let pg = PlanGraph::new(an, mg);
    let p = ReachParams::default();
    reach::plan_reach(s, an, mg, &pg, &tables(&pg), target, None, &p, &mut Silent).unwrap()
}

fn hand_at(s: &Skeleton, lp: &fk::LocalPoses, frame: usize, joint: usize) -> DVec3 {
    fk::forward(s, lp).position(frame, joint).as_dvec3()
}

#[test]
fn walks_then_reaches_and_the_exported_amc_holds_the_hand_on_the_target() {
    let (s, an, mg) = library();
    let target = DVec3::new(0.4, 1.0, 3.0);
    let r = reach_direct(&s, &an, &mg, target);
    assert_eq!(r.result, ReachResult::Reached, "{}", r.message);
    let sol = r.solution.as_ref().unwrap();
    assert_eq!(sol.status, ReachStatus::Converged);
    let hand = sol.joints[sol.joints.len() - 1];
    let last = r.motion.frames - 1;
    // The motion's last frame, by forward kinematics, has the hand on the target.
    let h = hand_at(&s, &r.motion, last, hand);
    assert!(h.distance(target) < 1.5e-3, "hand {h} vs target {target}");
    // It walked first: the placement is within reach and came after a walk.
    let at = r.placement.unwrap();
    assert!(at > 30, "placement at walk frame {at}");
    assert!(r.motion.root[at].distance(target) <= r.reach_m[0].1.max(r.reach_m[1].1));
    // The body holds still while the arm eases in, from the walk's pose.
    for k in at..r.motion.frames {
        assert_eq!(r.motion.root[k], r.motion.root[at]);
    }
    let h0 = hand_at(&s, &r.motion, at, hand);
    let h1 = hand_at(&s, &r.motion, at + 1, hand);
    assert!(
        h0.distance(h1) < 0.02,
        "the reach jumps {} m",
        h0.distance(h1)
    );
    assert!(r.hold_from > at && r.hold_to > r.hold_from);
    // Exported as AMC and read back, the hand is within 1 cm of the target.
    let m = fk::to_motion(&s, &r.motion, "reach");
    let back = parse_amc("reach.amc", &write_amc(&s, &m), &s, 30.0).unwrap();
    let lp = walkreach::local_poses(&s, &back);
    let hb = hand_at(&s, &lp, last, hand);
    assert!(hb.distance(target) < 0.01, "read back: hand {hb}");
    // Every reach frame's chain angles lie inside the ASF limits.
    let offsets = s.channel_offsets();
    for f in at..back.frames {
        for b in &sol.bones {
            let bone = &s.bones[b.bone];
            for (d, &(lo, hi)) in bone.limits.iter().enumerate() {
                let v = back.frame(f)[offsets[b.bone] + d];
                assert!(
                    v >= lo - 1e-6 && v <= hi + 1e-6,
                    "frame {f}: {} dof {d} = {v} outside [{lo}, {hi}]",
                    bone.name
                );
            }
        }
    }
}

#[test]
fn a_hand_can_be_chosen_and_planning_is_deterministic() {
    let (s, an, mg) = library();
    let pg = PlanGraph::new(&an, &mg);
    let target = DVec3::new(-0.3, 1.1, 2.5);
    let p = ReachParams {
        hand: Hand::Right,
        give_back: true,
        ..ReachParams::default()
    };
    let tables = tables(&pg);
    let plan =
        || reach::plan_reach(&s, &an, &mg, &pg, &tables, target, None, &p, &mut Silent).unwrap();
    let (a, b) = (plan(), plan());
    assert_eq!(a.result, ReachResult::Reached, "{}", a.message);
    assert_eq!(a.solution.as_ref().unwrap().side, Side::Right);
    assert!(a.candidates.iter().all(|c| c.side == Side::Right));
    assert_eq!(a.motion.local, b.motion.local);
    assert_eq!(a.motion.root, b.motion.root);
    // Given back: the arm ends where the walk left it.
    let at = a.placement.unwrap();
    let j = a.motion.joints;
    let last = a.motion.frames - 1;
    for k in 0..j {
        let (q0, q1) = (a.motion.local[at * j + k], a.motion.local[last * j + k]);
        assert!(q0.dot(q1).abs() > 1.0 - 1e-9, "joint {k} not given back");
    }
}

#[test]
fn bad_targets_get_a_status_or_words() {
    let (s, an, mg) = library();
    let pg = PlanGraph::new(&an, &mg);
    let p = ReachParams::default();
    let go =
        |t: DVec3| reach::plan_reach(&s, &an, &mg, &pg, &tables(&pg), t, None, &p, &mut Silent);
    // Far above the head: no frame brings the chain root within reach.
    let r = go(DVec3::new(0.0, 4.0, 3.0)).unwrap();
    assert_eq!(r.result, ReachResult::OutOfReach);
    assert!(r.message.contains("out of reach"), "{}", r.message);
    assert!(r.solution.is_none());
    assert!(matches!(
        go(DVec3::new(f64::NAN, 1.0, 2.0)).unwrap_err(),
        ReachError::NotFinite { .. }
    ));
    let e = go(DVec3::new(0.0, -0.2, 3.0)).unwrap_err();
    assert!(e.to_string().contains("below the floor"), "{e}");
    let e = go(DVec3::new(0.0, 1.0, 0.2)).unwrap_err();
    assert!(matches!(e, ReachError::TooClose { .. }), "{e}");
}

/// A library of walks only (CMU subject 16's), which cannot stand: the search's placement is
/// the end of a branch in mid-stride, and the hand still ends on the target.
#[test]
fn with_walks_only_the_hand_reaches_from_the_stride() {
    let Some(dir) = cmu_or_skip("with_walks_only_the_hand_reaches_from_the_stride") else {
        return;
    };
    let (s, ms) = cmu_walks(&dir, 11..=20);
    let (an, mg) = graph_of(&s, &ms);
    let target = DVec3::new(1.0, 1.0, 3.0);
    let r = reach_direct(&s, &an, &mg, target);
    assert_eq!(r.result, ReachResult::Reached, "{}", r.message);
    assert!(r.walk.reached_goal, "{:?}", r.notes);
    let at = r.placement.unwrap();
    assert_eq!(at, r.walk_frames - 1);
    let sol = r.solution.as_ref().unwrap();
    let h = hand_at(
        &s,
        &r.motion,
        r.motion.frames - 1,
        sol.joints[sol.joints.len() - 1],
    );
    assert!(h.distance(target) < 1e-2, "hand {h} vs target {target}");
}

/// A path that ends on the target would put it inside the hips: no placement may, so the hand
/// reaches from one where the target is in front of the body, or the result says why.
#[test]
fn a_target_inside_the_body_is_not_a_placement() {
    assert!(reach::inside_body(
        DVec3::new(0.0, 0.95, 3.0),
        DVec3::new(0.05, 1.1, 3.05)
    ));
    assert!(!reach::inside_body(
        DVec3::new(0.0, 0.95, 3.0),
        DVec3::new(0.0, 1.1, 3.3)
    ));
    // Above the head is not inside the body (it may be out of reach, which is another answer).
    assert!(!reach::inside_body(
        DVec3::new(0.0, 0.95, 3.0),
        DVec3::new(0.0, 1.9, 3.0)
    ));
    let (s, an, mg) = library();
    let pg = PlanGraph::new(&an, &mg);
    let path = walkreach::plan::FloorPath::new(&[(0.0, 0.0), (0.0, 3.0)]).unwrap();
    let target = DVec3::new(0.0, 0.95, 3.0);
    let p = ReachParams::default();
    let r = reach::plan_reach(
        &s,
        &an,
        &mg,
        &pg,
        &tables(&pg),
        target,
        Some(&path),
        &p,
        &mut Silent,
    )
    .unwrap();
    match r.result {
        ReachResult::Reached => {
            let root = r.motion.root[r.placement.unwrap()];
            assert!(
                !reach::inside_body(root, target),
                "placed with the hips at {root}"
            );
        }
        ReachResult::Failed => assert!(r.message.contains("inside the body"), "{}", r.message),
        ReachResult::OutOfReach => panic!("{}", r.message),
    }
}

/// Where the library lets the walk stop within reach (the default library has a stop clip),
/// the search's placement is a stop: the character walks up, stops and reaches. The placement
/// ends the searched walk, found among other branch ends the search tried.
#[test]
fn where_the_library_can_stop_the_walk_stops_to_reach() {
    let (s, an, mg) = library();
    let target = DVec3::new(3.0, 1.0, 2.0);
    let r = reach_direct(&s, &an, &mg, target);
    assert_eq!(r.result, ReachResult::Reached, "{}", r.message);
    assert!(r.walk.reached_goal, "{:?}", r.notes);
    let at = r.placement.unwrap();
    assert_eq!(at, r.walk_frames - 1);
    let (a, b) = (r.motion.root[at - 1], r.motion.root[at]);
    let speed = (b.x - a.x).hypot(b.z - a.z) * r.motion.fps;
    assert!(
        speed < walkreach::plan::STANDING_SPEED,
        "the root moves at {speed:.2} m/s at the placement"
    );
    assert!(!reach::inside_body(b, target));
    assert!(r.tried >= r.candidates.len() && !r.candidates.is_empty());
    assert!(r.candidates.iter().any(|c| c.frame.is_none()));
}

/// The search's tables for a walk-and-reach's horizon.
fn tables(pg: &PlanGraph) -> walkreach::plan::Reach {
    walkreach::plan::Reach::new(pg, ReachParams::default().plan.horizon_frames())
}

/// The head turns to the target first; then the hand reaches on a bell-shaped speed profile
/// (minimum jerk: its speed rises to one peak and falls), for 0.5–1 s, longer when the hand
/// has farther to go (issue 11).
#[test]
fn the_hand_speeds_up_once_and_slows_down_once_taking_longer_for_farther_targets() {
    let (s, an, mg) = library();
    let mut seen = Vec::new();
    for target in [
        DVec3::new(0.4, 1.0, 3.0),
        DVec3::new(3.0, 1.0, 2.0),
        DVec3::new(-2.0, 1.4, 2.5),
        DVec3::new(1.5, 0.8, -2.0),
        DVec3::new(2.5, 1.5, 0.5),
    ] {
        let r = reach_direct(&s, &an, &mg, target);
        assert_eq!(r.result, ReachResult::Reached, "{target}: {}", r.message);
        let sol = r.solution.as_ref().unwrap();
        let hand = sol.joints[sol.joints.len() - 1];
        let at = r.placement.unwrap();
        let p = fk::forward(&s, &r.motion);
        let h = |f: usize| p.position(f, hand).as_dvec3();
        // The gaze's lead: the head turns, the hand waits.
        let lead = (reach::GAZE_LEAD_S * r.motion.fps).round() as usize;
        assert!(lead > 0);
        for f in at..at + lead {
            assert!(
                h(f).distance(h(f + 1)) < 1e-9,
                "{target}: the hand moves at {f}, before the gaze"
            );
        }
        let head = s.joint_index("head").unwrap();
        let neck = s.joint_index("upperneck").unwrap();
        let turned = |f: usize| {
            let q0 = p.rotations[at * p.joints + head].as_dquat();
            let q = p.rotations[f * p.joints + head].as_dquat();
            (q * q0.inverse()).to_axis_angle().1
        };
        assert!(
            turned(at + lead) > 0.0,
            "{target}: the head has not begun to turn"
        );
        // At the hold the head faces the target: the walk's heading, turned as the head turned,
        // points within 20° of it (the neck turns at most 70°).
        let heading = {
            let d = r.motion.root[at] - r.motion.root[at.saturating_sub(20)];
            DVec3::new(d.x, 0.0, d.z).normalize()
        };
        let q0 = p.rotations[at * p.joints + head].as_dquat();
        let q1 = p.rotations[r.hold_from * p.joints + head].as_dquat();
        let eye = 0.5
            * (p.position(r.hold_from, neck).as_dvec3() + p.position(r.hold_from, head).as_dvec3());
        let look = (target - eye).normalize();
        let face = (q1 * q0.inverse()) * heading;
        let off = face.angle_between(look).to_degrees();
        let needed = heading.angle_between(look).to_degrees();
        eprintln!("{target}: the head faces {off:.0}° off the target ({needed:.0}° needed)");
        if needed < 70.0 {
            assert!(
                off < 20.0,
                "{target}: the head faces {off:.0}° off the target ({needed:.0}° needed)"
            );
        }
        let speeds: Vec<f64> = (at + lead..r.hold_from)
            .map(|f| h(f).distance(h(f + 1)))
            .collect();
        let seconds = speeds.len() as f64 / r.motion.fps;
        let distance = h(at).distance(target);
        assert!(
            (0.5..=1.0 + 1e-9).contains(&seconds),
            "{target}: {seconds} s"
        );
        assert!(
            (seconds - reach::reach_duration(distance)).abs() <= 0.5 / r.motion.fps,
            "{target}: {seconds} s for {distance} m"
        );
        let peak = (0..speeds.len())
            .max_by(|&a, &b| speeds[a].total_cmp(&speeds[b]))
            .unwrap();
        assert!(
            peak > 0 && peak + 1 < speeds.len(),
            "{target}: peak at {peak} of {}",
            speeds.len()
        );
        // Up to the peak and down after it (to a hundredth of a millimetre a frame).
        for k in 1..speeds.len() {
            let (a, b) = (speeds[k - 1], speeds[k]);
            if k <= peak {
                assert!(
                    b >= a - 1e-5,
                    "{target}: speed falls before the peak at {k}: {speeds:?}"
                );
            } else {
                assert!(
                    b <= a + 1e-5,
                    "{target}: speed rises after the peak at {k}: {speeds:?}"
                );
            }
        }
        seen.push((distance, seconds));
    }
    // Farther reaches take no less time.
    seen.sort_by(|a, b| a.0.total_cmp(&b.0));
    for w in seen.windows(2) {
        assert!(w[1].1 >= w[0].1, "{seen:?}");
    }
}
