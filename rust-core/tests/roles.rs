//! Leg roles by convention (issue 12 §2, the legs): CMU's ASF bone names and the joint names of
//! BVH files in the CMU-conversion, Mixamo and LAFAN1 layouts give the same four bones a leg.

mod common;
use common::*;
use walkreach::bvh::Units;
use walkreach::quality::{FootJoints, FootPoints};
use walkreach::roles::{legs, legs_by_name, legs_from_hierarchy};
use walkreach::Skeleton;

fn names(s: &Skeleton, joints: [usize; 4]) -> [String; 4] {
    joints.map(|j| s.joint_names()[j].to_string())
}

#[test]
fn asf_legs_are_femur_tibia_foot_toes() {
    let (s, _) = default_library();
    let [l, r] = legs(&s).unwrap();
    assert_eq!(
        names(&s, [l.femur, l.tibia, l.foot, l.toes]),
        ["lfemur", "ltibia", "lfoot", "ltoes"]
    );
    assert_eq!(
        names(&s, [r.femur, r.tibia, r.foot, r.toes]),
        ["rfemur", "rtibia", "rfoot", "rtoes"]
    );
}

#[test]
fn bvh_legs_are_the_bones_ending_at_knee_ankle_ball_and_toe_tip() {
    for (file, units, want) in [
        (
            "cmu_style.bvh",
            Units::CmuConversion,
            ["LeftLeg", "LeftFoot", "LeftToeBase", "LeftToeBase_end"],
        ),
        (
            "mixamo_style.bvh",
            Units::Centimetres,
            [
                "mixamorig:LeftLeg",
                "mixamorig:LeftFoot",
                "mixamorig:LeftToeBase",
                "mixamorig:LeftToe_End",
            ],
        ),
        (
            "lafan1_style.bvh",
            Units::Centimetres,
            ["LeftLeg", "LeftFoot", "LeftToe", "LeftToe_end"],
        ),
    ] {
        let s = bvh_skeleton(file, units);
        let [l, r] = legs(&s).unwrap_or_else(|e| panic!("{file}: {e}"));
        assert_eq!(
            names(&s, [l.femur, l.tibia, l.foot, l.toes]),
            want,
            "{file}"
        );
        let right = want.map(|n| n.replace("Left", "Right"));
        assert_eq!(
            names(&s, [r.femur, r.tibia, r.foot, r.toes]),
            right,
            "{file}"
        );
        // The skate measure and the plants use them: the ball and toe tip, the ankle.
        assert_eq!(
            FootJoints::of(&s).unwrap().0,
            [l.foot, l.toes, r.foot, r.toes]
        );
        assert_eq!(FootPoints::of(&s).unwrap().left, [l.tibia, l.foot, l.toes]);
        // The thigh runs from the hip to the knee: down, about as long as the shank.
        let (thigh, shank) = (&s.bones[l.femur - 1], &s.bones[l.tibia - 1]);
        assert!(
            thigh.direction.y < -0.8 && shank.direction.y < -0.8,
            "{file}"
        );
        assert!((thigh.length / shank.length - 1.0).abs() < 0.3, "{file}");
    }
}

#[test]
fn cmu_asf_legs_are_found_too() {
    let Some(dir) = cmu_or_skip("cmu_asf_legs_are_found_too") else {
        return;
    };
    let s = walkreach::parse_asf("16.asf", &read(&dir, "16.asf")).unwrap();
    let [l, _] = legs(&s).unwrap();
    assert_eq!(
        names(&s, [l.femur, l.tibia, l.foot, l.toes]),
        ["lfemur", "ltibia", "lfoot", "ltoes"]
    );
}

/// Every bone renamed `b1`, `b2`, …: no convention's names are left to go by.
fn renamed(mut s: Skeleton) -> Skeleton {
    for (n, b) in s.bones.iter_mut().enumerate() {
        b.name = format!("b{}", n + 1);
    }
    s
}

/// The rest pose gives the legs the names give, on every layout here, and a skeleton whose
/// names say nothing gets them from it.
#[test]
fn legs_from_the_rest_pose_are_those_the_names_give() {
    let mut skeletons = vec![
        ("walker.asf".to_string(), default_library().0),
        (
            "cmu_style.bvh".into(),
            bvh_skeleton("cmu_style.bvh", Units::CmuConversion),
        ),
        (
            "mixamo_style.bvh".into(),
            bvh_skeleton("mixamo_style.bvh", Units::Centimetres),
        ),
        (
            "lafan1_style.bvh".into(),
            bvh_skeleton("lafan1_style.bvh", Units::Centimetres),
        ),
    ];
    if let Some(dir) = cmu_or_skip("legs_from_the_rest_pose (CMU 16.asf)") {
        let s = walkreach::parse_asf("16.asf", &read(&dir, "16.asf")).unwrap();
        skeletons.push(("16.asf".into(), s));
    }
    for (file, s) in skeletons {
        let by_name = legs_by_name(&s).unwrap_or_else(|e| panic!("{file}: {e}"));
        assert_eq!(legs_from_hierarchy(&s), Some(by_name), "{file}");
        let anonymous = renamed(s);
        assert!(legs_by_name(&anonymous).is_err(), "{file}");
        assert_eq!(legs(&anonymous).unwrap(), by_name, "{file} renamed");
        assert!(FootJoints::of(&anonymous).is_ok(), "{file} renamed");
    }
}

/// A skeleton with no legs in its rest pose (every bone level) keeps the names' message.
#[test]
fn no_legs_by_name_or_pose_says_what_it_looked_for() {
    let mut s = renamed(default_library().0);
    for b in &mut s.bones {
        b.direction = glam::DVec3::X;
    }
    assert_eq!(legs_from_hierarchy(&s), None);
    let e = legs(&s).unwrap_err().to_string();
    assert!(e.contains("no bone for the left thigh"), "{e}");
}
