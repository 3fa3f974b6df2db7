//! The joint constraints FABRIK's teaching trace draws at each step (issue 13 §4): the
//! shoulder's elliptical cone and the elbow's hinge with its range, in world coordinates, are
//! the limits the solver holds the arm to at that step's pose. Checked against the chain's own
//! cone and ranges and against the step's joint positions, on seeded targets, on the ASF walker
//! and on the BVH layouts (whose shoulder cone and elbow range are the human ones).
#![allow(clippy::disallowed_methods)] // native-only test code: the standard library's math is fine here

mod common;
use common::*;
use glam::DVec3;
use walkreach::ik::*;
use walkreach::{fk, Skeleton, Units};

/// Skeletons with one frame each: the walker's idle frame 0, and each BVH layout's rest pose
/// turned a little at every dof (a bent arm, a leant spine).
fn posed() -> Vec<(&'static str, Skeleton, walkreach::LocalPoses)> {
    let (walker, clips) = default_library();
    let idle = clips
        .iter()
        .find(|m| m.name == "idle")
        .expect("the idle clip");
    let mut one = idle.clone();
    one.values = idle.frame(0).to_vec();
    one.frames = 1;
    let lp = fk::local_poses(&walker, &one);
    let mut v = vec![("walker.asf", walker, lp)];
    for (file, units) in [
        ("cmu_style.bvh", Units::CmuConversion),
        ("mixamo_style.bvh", Units::Centimetres),
        ("lafan1_style.bvh", Units::Centimetres),
    ] {
        let s = bvh_skeleton(file, units);
        let m = turned_rest_pose(&s);
        let lp = fk::local_poses(&s, &m);
        v.push((file, s, lp));
    }
    v
}

/// The cone's bound at azimuth (c, s) from its semi-axes [+t1, −t1, +t2, −t2] (the ellipse of
/// Aristidou et al. 2016, written out here again rather than read from the core).
fn bound(semi: [f64; 4], c: f64, s: f64) -> f64 {
    let a = if c >= 0.0 { semi[0] } else { semi[1] };
    let b = if s >= 0.0 { semi[2] } else { semi[3] };
    1.0 / ((c / a).powi(2) + (s / b).powi(2)).sqrt()
}

/// The signed angle from `a` to `b` about the unit `axis`.
fn turn(axis: DVec3, a: DVec3, b: DVec3) -> f64 {
    let (a, b) = (a.reject_from(axis), b.reject_from(axis));
    axis.dot(a.cross(b)).atan2(a.dot(b))
}

/// An angle brought into (−π, π].
fn wrapped(a: f64) -> f64 {
    let t = std::f64::consts::TAU;
    a - t * ((a + std::f64::consts::PI) / t).floor()
}

#[test]
fn each_step_draws_the_limits_the_solver_holds_the_arm_to() {
    let options = IkOptions::default();
    let (mut posed_steps, mut held, mut bound_cone, mut at_limit) = (0, 0, 0, 0);
    for (file, s, lp) in posed() {
        for side in [Side::Left, Side::Right] {
            let mut chain = ArmChain::from_pose(&s, &lp, 0, side).unwrap();
            let cone = chain.shoulder_cone();
            let (lo, hi) = chain.ranges(&options);
            let start = *chain.start_positions();
            let mut targets = random_targets(&chain, 60, 7, &options);
            // Beyond the arm's reach, behind the back and overhead: the limits bind there.
            for d in [
                DVec3::new(0.0, 0.0, -0.7),
                DVec3::new(0.0, 0.8, 0.0),
                DVec3::new(0.0, -0.2, -0.5),
                DVec3::new(if side == Side::Left { -0.5 } else { 0.5 }, 0.0, 0.3),
            ] {
                targets.push(start[4] + d);
            }
            for (i, target) in targets.iter().enumerate() {
                let at = format!("{file} {side:?} target {i}");
                let (_, steps) = chain.solve_traced(*target, &options);
                for (k, step) in steps.iter().enumerate() {
                    let at = format!("{at} step {k} ({})", step.label);
                    let Some(c) = &step.constraints else {
                        // Only a forward pass's points are no pose.
                        assert_eq!(step.kind, TraceKind::Forward, "{at}");
                        continue;
                    };
                    assert_ne!(step.kind, TraceKind::Forward, "{at}");
                    posed_steps += 1;
                    let p = &step.points;
                    // The shoulder: the chain's own cone, drawn about the humerus's rest
                    // direction in the clavicle's frame at this pose.
                    let sc = c.shoulder.as_ref();
                    assert_eq!(sc.is_some(), cone.is_some(), "{at}");
                    if let (Some(sc), Some(cone)) = (sc, cone) {
                        assert_eq!(
                            sc.semi_axes,
                            [cone.a_pos, cone.a_neg, cone.b_pos, cone.b_neg],
                            "{at}"
                        );
                        let humerus = (p[5] - p[4]).normalize();
                        assert!(sc.humerus.distance(humerus) < 1e-9, "{at}");
                        assert_eq!(sc.boundary.len(), CONE_SAMPLES);
                        // Azimuth 0 is +t1, a quarter turn +t2: each sample swung from the
                        // axis by the ellipse's bound at its azimuth.
                        let t1 = sc.boundary[0].reject_from(sc.axis).normalize();
                        let t2 = sc.boundary[CONE_SAMPLES / 4]
                            .reject_from(sc.axis)
                            .normalize();
                        assert!(t1.dot(t2).abs() < 1e-9, "{at}");
                        for (j, b) in sc.boundary.iter().enumerate() {
                            let phi = j as f64 * std::f64::consts::TAU / CONE_SAMPLES as f64;
                            let want = bound(sc.semi_axes, phi.cos(), phi.sin());
                            assert!((b.angle_between(sc.axis) - want).abs() < 1e-9, "{at} {j}");
                            let r = b.reject_from(sc.axis).normalize();
                            assert!(
                                r.distance(t1 * phi.cos() + t2 * phi.sin()) < 1e-6,
                                "{at} {j}"
                            );
                        }
                        // The humerus from the step's points, measured in that drawn frame,
                        // lies outside (inside) the boundary by the excess the core says.
                        let (x, y) = (humerus.dot(t1), humerus.dot(t2));
                        let r = x.hypot(y);
                        let swing = r.atan2(humerus.dot(sc.axis));
                        let excess = swing - bound(sc.semi_axes, x / r, y / r);
                        assert!(
                            (excess - sc.excess).abs() < 1e-6,
                            "{at}: {excess} vs {}",
                            sc.excess
                        );
                        // Where the cone is in force, every pose the solver holds is inside it.
                        if sc.active {
                            assert!(sc.excess <= 1e-9, "{at}: {} outside", sc.excess);
                            held += 1;
                            bound_cone += usize::from(sc.excess > -0.01);
                        }
                    }
                    // The elbow: the radius's range, its angle, and the forearm swung about
                    // the hinge axis over that range.
                    let e = &c.elbow;
                    assert_eq!((e.lo, e.hi), (lo[5][0], hi[5][0]), "{at}");
                    assert!(e.angle >= e.lo - 1e-9 && e.angle <= e.hi + 1e-9, "{at}");
                    assert!((e.axis.length() - 1.0).abs() < 1e-9);
                    let forearm = (p[6] - p[5]).normalize();
                    assert!(e.forearm.distance(forearm) < 1e-9, "{at}");
                    assert_eq!(e.arc.len(), HINGE_SAMPLES);
                    let cone_angle = forearm.angle_between(e.axis);
                    for (j, a) in e.arc.iter().enumerate() {
                        assert!(
                            (a.angle_between(e.axis) - cone_angle).abs() < 1e-9,
                            "{at} {j}"
                        );
                        let want = (e.hi - e.lo) * j as f64 / (HINGE_SAMPLES - 1) as f64;
                        let got = turn(e.axis, e.arc[0], *a);
                        assert!(
                            wrapped(got - want).abs() < 1e-6,
                            "{at} {j}: {got} vs {want}"
                        );
                    }
                    let from_lo = turn(e.axis, e.arc[0], forearm);
                    assert!(
                        wrapped(from_lo - (e.angle - e.lo)).abs() < 1e-6,
                        "{at}: elbow"
                    );
                    at_limit += usize::from(e.hi - e.angle < 1e-6 || e.angle - e.lo < 1e-6);
                }
            }
        }
    }
    println!(
        "{posed_steps} posed steps; the cone in force at {held}, within 0.6° of its boundary at \
         {bound_cone}; the elbow at a limit at {at_limit}"
    );
    assert!(
        held > 100 && bound_cone > 0 && at_limit > 0,
        "the targets did not press the limits"
    );
}

#[test]
fn the_untraced_solve_is_unchanged_by_drawing_the_constraints() {
    for (file, s, lp) in posed() {
        let mut traced = ArmChain::from_pose(&s, &lp, 0, Side::Left).unwrap();
        let mut plain = traced.clone();
        let options = IkOptions::default();
        for t in random_targets(&plain, 40, 3, &options) {
            let (out, steps) = traced.solve_traced(t, &options);
            assert_eq!(out, plain.solve(t, &options), "{file}");
            assert_eq!(&steps.last().unwrap().points, plain.positions(), "{file}");
        }
    }
}
