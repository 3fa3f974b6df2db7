//! Arm and neck roles (issue 12 §2, the arms): the FABRIK chain and the head's bones found by
//! CMU's ASF names, by the BVH joint names of CMU's conversions, Mixamo and LAFAN1, and from the
//! rest pose when no name helps; the chain read on a BVH skeleton (three-dof elbows solved as a
//! hinge) places the hand where forward kinematics puts it, and the walk-and-reach works on BVH
//! clips.

mod common;
use common::*;
use glam::DVec3;
use walkreach::bvh::{read_library, write_skeleton_bvh, Units};
use walkreach::graph::Silent;
use walkreach::ik::{ArmChain, IkOptions, ReachStatus, Side, HUMAN_ELBOW_DEG, HUMAN_SHOULDER_DEG};
use walkreach::reach::{self, ReachParams, ReachResult};
use walkreach::roles::{arm, arm_by_name, arm_from_hierarchy, head, ArmRoles};
use walkreach::{fk, parse_bvh, Skeleton};

fn chain_names(s: &Skeleton, a: &ArmRoles) -> Vec<String> {
    a.joints()
        .into_iter()
        .map(|j| s.joint_names()[j].to_string())
        .collect()
}

/// The default library written as BVH (CMU's conversion layout, metres): the files' texts, and
/// the clips read back from them.
fn library_as_bvh() -> (Vec<(String, String)>, walkreach::bvh::BvhLibrary) {
    let (s, ms) = default_library();
    let texts: Vec<(String, String)> = ms
        .iter()
        .map(|m| {
            (
                format!("{}.bvh", m.name),
                write_skeleton_bvh(&s, Units::Metres, m),
            )
        })
        .collect();
    let files: Vec<(&str, &str)> = texts
        .iter()
        .map(|(n, t)| (n.as_str(), t.as_str()))
        .collect();
    let lib = read_library(&files, None).unwrap();
    (texts, lib)
}

/// A walk and reach of `target` on `b` by a direct approach.
fn reach_with(
    b: &WalkLibrary,
    target: DVec3,
    p: &ReachParams,
) -> Result<reach::ReachPlan, reach::ReachError> {
    let tables = walkreach::plan::Reach::new(&b.pg, p.plan.horizon_frames());
    reach::plan_reach(
        &b.s,
        &b.an,
        &b.mg,
        &b.pg,
        &tables,
        target,
        None,
        p,
        &mut Silent,
    )
}

fn layouts() -> Vec<(&'static str, Skeleton)> {
    let mut v = vec![
        ("walker.asf", default_library().0),
        (
            "cmu_style.bvh",
            bvh_skeleton("cmu_style.bvh", Units::CmuConversion),
        ),
        (
            "mixamo_style.bvh",
            bvh_skeleton("mixamo_style.bvh", Units::Centimetres),
        ),
        (
            "lafan1_style.bvh",
            bvh_skeleton("lafan1_style.bvh", Units::Centimetres),
        ),
    ];
    if let Some(dir) = cmu_or_skip("arm roles on CMU's 16.asf") {
        v.push((
            "16.asf",
            walkreach::parse_asf("16.asf", &read(&dir, "16.asf")).unwrap(),
        ));
    }
    v
}

#[test]
fn each_convention_names_the_same_chain() {
    let want: [(&str, Vec<&str>); 4] = [
        (
            "walker.asf",
            vec![
                "lowerback",
                "upperback",
                "thorax",
                "lclavicle",
                "lhumerus",
                "lradius",
                "lwrist",
                "lhand",
            ],
        ),
        // A BVH bone carries its start joint's rotation: "Spine" turns with LowerBack's
        // channels, "LeftHand" (the forearm) with LeftForeArm's.
        (
            "cmu_style.bvh",
            vec![
                "Spine",
                "Spine1",
                "LeftShoulder",
                "LeftArm",
                "LeftForeArm",
                "LeftHand",
                "LeftHand_end",
            ],
        ),
        (
            "mixamo_style.bvh",
            vec![
                "mixamorig:Spine1",
                "mixamorig:Spine2",
                "mixamorig:LeftShoulder",
                "mixamorig:LeftArm",
                "mixamorig:LeftForeArm",
                "mixamorig:LeftHand",
                "mixamorig:LeftHand_end",
            ],
        ),
        (
            "lafan1_style.bvh",
            vec![
                "Spine1",
                "Spine2",
                "LeftShoulder",
                "LeftArm",
                "LeftForeArm",
                // LAFAN1's hand is a joint without an End Site: the arm ends at the wrist.
                "LeftHand",
            ],
        ),
    ];
    let all = layouts();
    for (file, names) in want {
        let s = &all.iter().find(|(f, _)| *f == file).unwrap().1;
        let a = arm_by_name(s, Side::Left).unwrap_or_else(|e| panic!("{file}: {e}"));
        assert_eq!(chain_names(s, &a), names, "{file}");
        let r = arm_by_name(s, Side::Right).unwrap();
        let right: Vec<String> = names
            .iter()
            .map(|n| {
                n.replacen("Left", "Right", 1)
                    .replacen("lclav", "rclav", 1)
                    .replacen("lhum", "rhum", 1)
                    .replacen("lrad", "rrad", 1)
                    .replacen("lwr", "rwr", 1)
                    .replacen("lhand", "rhand", 1)
            })
            .collect();
        assert_eq!(chain_names(s, &r), right, "{file}");
        // One spine for both arms; in BVH the thorax's bones toward each clavicle are twins
        // (both carry the rotation of the BVH joint they leave).
        assert_eq!(
            a.spine[..2],
            r.spine[..2],
            "{file}: one spine for both arms"
        );
        let head_of = |j: usize| s.bones[j - 1].twin_of.unwrap_or(j - 1);
        assert_eq!(head_of(a.spine[2]), head_of(r.spine[2]), "{file}");
    }
}

/// Every bone renamed `b1`, `b2`, …: no convention's names are left to go by.
fn renamed(mut s: Skeleton) -> Skeleton {
    for (n, b) in s.bones.iter_mut().enumerate() {
        b.name = format!("b{}", n + 1);
    }
    s
}

#[test]
fn the_rest_pose_gives_the_chain_the_names_give() {
    for (file, s) in layouts() {
        for side in [Side::Left, Side::Right] {
            let by_name = arm_by_name(&s, side).unwrap_or_else(|e| panic!("{file}: {e}"));
            let anonymous = renamed(s.clone());
            assert!(arm_by_name(&anonymous, side).is_err(), "{file}");
            let found = arm_from_hierarchy(&anonymous, side);
            // The rest pose finds the wrist point and all above it; the hand bones below are
            // the children most in line with the forearm, as by name.
            assert_eq!(found, Ok(by_name), "{file} {side:?}");
            assert_eq!(arm(&anonymous, side), Ok(by_name), "{file} {side:?}");
        }
    }
}

#[test]
fn the_head_turns_on_the_neck_bones_of_each_convention() {
    let want: [(&str, Vec<&str>); 4] = [
        ("walker.asf", vec!["lowerneck", "upperneck", "head"]),
        ("cmu_style.bvh", vec!["Neck1", "Head", "Head_end"]),
        (
            "mixamo_style.bvh",
            vec!["mixamorig:Head", "mixamorig:HeadTop_End"],
        ),
        ("lafan1_style.bvh", vec!["Head", "Head_end"]),
    ];
    let all = layouts();
    for (file, names) in want {
        let s = &all.iter().find(|(f, _)| *f == file).unwrap().1;
        let h = head(s).unwrap_or_else(|| panic!("{file}: no head"));
        let got: Vec<&str> = h.iter().map(|&j| s.joint_names()[j]).collect();
        assert_eq!(got, names, "{file}");
    }
}

#[test]
fn a_skeleton_without_arms_says_what_it_looked_for() {
    let (mut s, _) = default_library();
    // Cut the arms off above the clavicles: every bone below the thorax's children gone.
    let thorax = s.bone_index("thorax").unwrap() + 1;
    for b in &mut s.bones {
        if b.name.contains("clavicle") {
            b.parent = 0;
        }
    }
    let e = arm(&s, Side::Left).unwrap_err().to_string();
    assert!(e.contains("three spine bones"), "{e}");
    assert!(thorax > 0);
    let mut legs_only = renamed(default_library().0);
    legs_only.bones.retain(|b| b.parent == 0);
    let e = arm_by_name(&legs_only, Side::Left).unwrap_err().to_string();
    assert!(e.contains("no left wrist") && e.contains("lradius"), "{e}");
}

/// The chain read from a frame: its points are where forward kinematics puts those joints,
/// also on BVH skeletons (three-dof elbows, the chain starting above rigid bones), and a
/// solve written back into the frame puts the hand where the chain has it.
#[test]
fn chains_read_on_any_skeleton_place_the_hand_where_the_frame_does() {
    let mut in_cone = 0;
    for (file, s) in layouts() {
        let m = turned_rest_pose(&s);
        let lp = fk::local_poses(&s, &m);
        let poses = fk::forward(&s, &lp);
        for side in [Side::Left, Side::Right] {
            let mut chain =
                ArmChain::from_pose(&s, &lp, 0, side).unwrap_or_else(|e| panic!("{file}: {e}"));
            for (k, &j) in chain.joints().iter().enumerate() {
                let d = chain.start_positions()[k].distance(poses.position(0, j).as_dvec3());
                assert!(
                    d < 1e-5,
                    "{file} {side:?}: point {k} (joint {j}) off by {d} m"
                );
            }
            let hand = chain.start_positions()[8];
            // Nearer the shoulder than the hand is, and off to one side: in reach by folding.
            let shoulder = chain.start_positions()[4];
            let target = hand + 0.25 * (shoulder - hand) + DVec3::new(0.03, 0.04, 0.03);
            let out = chain.solve(target, &IkOptions::default());
            assert_eq!(
                out.status,
                ReachStatus::Converged,
                "{file} {side:?}: {out:?}, reach {} from the shoulder {}, elbow {} in {:?}",
                chain.reach(),
                chain.start_positions()[4].distance(target),
                chain.elbow_angle().to_degrees(),
                chain.elbow_limits()
            );
            let (lo, hi) = chain.elbow_limits();
            assert!(chain.elbow_angle() >= lo - 1e-9 && chain.elbow_angle() <= hi + 1e-9);
            if s.bones[chain.bones()[5]].dofs.len() == 3 {
                // BVH: the human elbow's range, and the human shoulder's cone, kept.
                assert_eq!(
                    (lo.to_degrees(), hi.to_degrees()),
                    HUMAN_ELBOW_DEG,
                    "{file}"
                );
                let cone = chain.shoulder_cone().expect("a human shoulder cone");
                let axes = [cone.a_pos, cone.a_neg, cone.b_pos, cone.b_neg].map(f64::to_degrees);
                for (a, b) in axes.iter().zip(HUMAN_SHOULDER_DEG) {
                    assert!((a - b).abs() < 1e-9, "{file}: {axes:?}");
                }
                let arm = chain.humerus_axis_direction(&chain.angles()[4]);
                let start = chain.humerus_axis_direction(&chain.start_angles()[4]);
                if cone.contains(start, 0.0) {
                    assert!(
                        cone.contains(arm, 1e-6),
                        "{file} {side:?}: the upper arm left the cone"
                    );
                    in_cone += 1;
                }
            }
            // Written into the frame as dof angles (what a motion stores), the hand is there.
            let sol = walkreach::ik::solution(&s, &chain, out, target);
            let mut frame = lp.clone();
            let offsets = s.channel_offsets();
            let mut values = m.values.clone();
            for b in &sol.bones {
                let o = offsets[b.bone];
                values[o..o + b.amc.len()].copy_from_slice(&b.amc);
            }
            let moved = walkreach::Motion {
                values,
                ..m.clone()
            };
            let after = fk::motion_poses(&s, &moved);
            let h = after.position(0, *sol.joints.last().unwrap()).as_dvec3();
            assert!(
                h.distance(target) < 2e-3,
                "{file} {side:?}: hand {} mm off",
                h.distance(target) * 1e3
            );
            sol.apply_to_poses(&mut frame, 0);
            let h = fk::forward(&s, &frame)
                .position(0, *sol.joints.last().unwrap())
                .as_dvec3();
            assert!(h.distance(target) < 2e-3, "{file} {side:?}");
        }
    }
    // Every BVH chain here started inside the human shoulder cone and stayed in it.
    assert_eq!(in_cone, 6);
}

/// The default library written as BVH (CMU's conversion layout) and read back as BVH clips:
/// the walk-and-reach puts the hand on the target, the thorax's twins (the neck and the other
/// shoulder, which share its BVH joint) turn with it, and the BVH written out holds the reach.
#[test]
fn a_walk_and_reach_on_bvh_clips_puts_the_hand_on_the_target() {
    let (texts, lib) = library_as_bvh();
    let b = WalkLibrary::of(lib.skeleton.clone(), &lib.motions);
    for target in [DVec3::new(0.4, 1.0, 3.0), DVec3::new(-0.5, 0.9, 2.5)] {
        let r = reach_with(&b, target, &ReachParams::default()).unwrap();
        assert_eq!(r.result, ReachResult::Reached, "{target}: {}", r.message);
        let sol = r.solution.as_ref().unwrap();
        let hand = *sol.joints.last().unwrap();
        let last = r.motion.frames - 1;
        let poses = fk::forward(&b.s, &r.motion);
        let h = poses.position(last, hand).as_dvec3();
        assert!(
            h.distance(target) < 2e-3,
            "{target}: hand {} mm off",
            h.distance(target) * 1e3
        );
        // The thorax's BVH joint (Spine1) turns its three children as one.
        let j = r.motion.joints;
        let local = |name: &str| r.motion.local[last * j + b.s.bone_index(name).unwrap() + 1];
        for twin in ["Neck", "RightShoulder"] {
            assert!(
                local(twin).angle_between(local("LeftShoulder")) < 1e-9,
                "{twin}"
            );
        }
        // Written as BVH on the clips' hierarchy and read back: the hand is on the target.
        let m = fk::to_motion(&b.s, &r.motion, "reach");
        let text = walkreach::bvh::write_bvh(
            &parse_bvh("walk_normal.bvh", &texts[4].1).unwrap(),
            lib.units,
            &m,
        );
        let back = parse_bvh("reach.bvh", &text).unwrap().import(lib.units);
        let q = fk::motion_poses(&back.skeleton, &back.motion);
        let hb = q.position(last, hand).as_dvec3();
        assert!(
            hb.distance(target) < 5e-3,
            "{target}: read back, hand {} mm off",
            hb.distance(target) * 1e3
        );
    }
}

/// Joints picked by hand come first: a limb is found from its pick as from a name, the report
/// says what each pick gives, and a pick the skeleton cannot use is refused in words.
#[test]
fn picked_joints_override_the_names_and_say_what_they_give() {
    use walkreach::roles::{legs, RoleJoints, RolesReport};
    let (mut s, _) = default_library();
    let right = arm(&s, Side::Right).unwrap();
    let [l, r] = legs(&s).unwrap();
    // The right forearm's end picked as the left wrist: the left arm is that chain.
    s.roles = RoleJoints {
        left_wrist: Some(right.radius),
        left_ankle: Some(r.tibia),
        head_top: Some(s.joint_index("upperneck").unwrap()),
        ..RoleJoints::default()
    };
    assert_eq!(arm(&s, Side::Left).unwrap().radius, right.radius);
    assert_eq!(legs(&s).unwrap()[0], r);
    assert_eq!(legs(&s).unwrap()[1], r);
    let h = head(&s).unwrap();
    let names: Vec<&str> = h.iter().map(|&j| s.joint_names()[j]).collect();
    assert_eq!(names, ["lowerneck", "upperneck"]);
    let report = RolesReport::of(&s);
    assert_eq!(report.left_arm.key, Some(right.radius));
    assert_eq!(report.left_leg.key, Some(r.tibia));
    assert!(report.right_leg.error.is_none() && report.right_leg.key == Some(r.tibia));
    assert_ne!(report.right_leg.key, Some(l.tibia));
    // A thigh picked as a "wrist" has no three spine bones above its clavicle: words.
    s.roles.left_wrist = Some(l.femur);
    let report = RolesReport::of(&s);
    let e = report.left_arm.error.unwrap();
    assert!(e.contains("three spine bones"), "{e}");
    // A toe tip picked as an ankle has no foot below it.
    s.roles.left_ankle = Some(l.toes);
    let e = legs(&s).unwrap_err().to_string();
    assert!(
        e.contains("left foot") && e.contains("picked as the ankle"),
        "{e}"
    );
    // Joints the skeleton does not have are refused before they are stored.
    for bad in [0, s.joint_count(), 10_000] {
        let picks = RoleJoints {
            right_ankle: Some(bad),
            ..RoleJoints::default()
        };
        let e = picks.check(&s).unwrap_err();
        assert!(
            e.contains("right ankle") && e.contains("not a bone's end"),
            "{e}"
        );
    }
    assert!(RoleJoints::default().check(&s).is_ok());
}

/// Seeded targets the tests above were not tuned on, in front of the body at hand heights:
/// the default library read as BVH reaches them as the same library read as ASF does (the
/// chain's model differs: a hinge set in the bend plane and a human shoulder cone instead of
/// CMU's limits, so at most one may differ), and every hand that reaches is on its target.
#[test]
fn seeded_targets_are_reached_on_bvh_as_on_asf() {
    use rand::{Rng, SeedableRng};
    let (s, ms) = default_library();
    let asf = WalkLibrary::of(s, &ms);
    let (_, lib) = library_as_bvh();
    let bvh = WalkLibrary::of(lib.skeleton.clone(), &lib.motions);
    let reach_on = |b: &WalkLibrary, target: DVec3| {
        let r = reach_with(b, target, &ReachParams::default()).unwrap();
        let hand = r.solution.as_ref().map(|s| *s.joints.last().unwrap());
        let off = hand.map(|h| {
            let poses = fk::forward(&b.s, &r.motion);
            poses
                .position(r.motion.frames - 1, h)
                .as_dvec3()
                .distance(target)
        });
        (r.result, off)
    };
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(12);
    let (mut on_asf, mut on_bvh) = (0, 0);
    for _ in 0..8 {
        let target = DVec3::new(
            rng.random_range(-0.6..0.6),
            rng.random_range(0.75..1.35),
            rng.random_range(1.8..3.5),
        );
        let (a, _) = reach_on(&asf, target);
        let (b, off) = reach_on(&bvh, target);
        on_asf += (a == ReachResult::Reached) as usize;
        if b == ReachResult::Reached {
            on_bvh += 1;
            let off = off.unwrap();
            assert!(off < 2e-3, "{target}: the hand is {} mm off", off * 1e3);
        }
    }
    println!("seeded targets reached: {on_asf} of 8 on ASF, {on_bvh} of 8 on BVH");
    assert!(on_asf >= 6, "the ASF library reached {on_asf} of 8");
    assert!(on_bvh + 1 >= on_asf, "BVH reached {on_bvh}, ASF {on_asf}");
}

/// A skeleton with one arm found reaches with that one when either hand may; asked for the
/// missing hand, it says what it looked for.
#[test]
fn either_hand_reaches_with_the_arm_there_is() {
    let (mut s, ms) = default_library();
    let femur = s.joint_index("lfemur").unwrap();
    // The left "wrist" at the left knee: no arm chain above it.
    s.roles.left_wrist = Some(femur);
    let b = WalkLibrary::of(s, &ms);
    let target = DVec3::new(-0.3, 1.0, 2.5);
    let r = reach_with(&b, target, &ReachParams::default()).unwrap();
    assert_eq!(r.result, ReachResult::Reached, "{}", r.message);
    assert_eq!(r.solution.as_ref().unwrap().side, Side::Right);
    let left = ReachParams {
        hand: walkreach::reach::Hand::Left,
        ..ReachParams::default()
    };
    let e = reach_with(&b, target, &left).unwrap_err().to_string();
    assert!(
        e.contains("left arm") && e.contains("three spine bones"),
        "{e}"
    );
}
