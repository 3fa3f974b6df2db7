//! BVH export of ASF/AMC motion (issue 12 §3): an ASF skeleton becomes a BVH hierarchy of one
//! joint per bone (CMU's conversion names), and the file reads back to the same joint positions
//! within 0.1 mm, at the same rate, with its legs found again by name.

mod common;

use glam::DVec3;
use walkreach::bvh::{write_skeleton_bvh, SkeletonLayout, Units};
use walkreach::roles;
use walkreach::{fk, parse_bvh, Motion, Skeleton};

/// The largest distance (m) between the skeleton's joints and the BVH joints the layout puts
/// them at, over every frame.
fn worst_after_round_trip(s: &Skeleton, m: &Motion, units: Units) -> (f64, Skeleton, Motion) {
    let text = write_skeleton_bvh(s, units, m);
    let b = parse_bvh("back.bvh", &text).unwrap_or_else(|e| panic!("{e}\n{text}"));
    assert_eq!(b.frames, m.frames);
    assert_eq!(b.fps(), m.fps, "Frame Time gives the motion's rate back");
    let back = b.import(units);
    assert!(back.warnings.is_empty(), "{:?}", back.warnings);
    let layout = SkeletonLayout::new(s, units);
    let (p, q) = (
        fk::motion_poses(s, m),
        fk::motion_poses(&back.skeleton, &back.motion),
    );
    let mut worst: f64 = 0.0;
    for f in 0..m.frames {
        for j in 0..s.joint_count() {
            let a: DVec3 = p.position(f, j).as_dvec3();
            let c: DVec3 = q.position(f, layout.joint_of[j]).as_dvec3();
            worst = worst.max(a.distance(c));
        }
    }
    (worst, back.skeleton, back.motion)
}

#[test]
fn the_default_library_round_trips_through_bvh_in_metres_and_centimetres() {
    let (s, ms) = common::default_library();
    for units in [Units::Metres, Units::Centimetres] {
        for m in &ms {
            let (d, _, _) = worst_after_round_trip(&s, m, units);
            assert!(d < 1e-4, "{} in {units}: {} mm", m.name, d * 1000.0);
        }
    }
}

#[test]
fn cmu_clips_round_trip_through_bvh() {
    let Some(dir) = common::cmu_or_skip("cmu_clips_round_trip_through_bvh") else {
        return;
    };
    let (s, ms) = common::cmu_walks(&dir, 15..=16);
    for m in &ms {
        let (d, _, _) = worst_after_round_trip(&s, m, Units::Metres);
        assert!(d < 1e-4, "{}: {} mm", m.name, d * 1000.0);
    }
}

#[test]
fn the_hierarchy_has_a_joint_per_bone_named_as_cmu_converts_them() {
    let (s, ms) = common::default_library();
    let layout = SkeletonLayout::new(&s, Units::Metres);
    let b = &layout.bvh;
    assert_eq!(b.joints[0].name, "Hips");
    let leaves = (1..s.joint_count())
        .filter(|&j| !s.bones.iter().any(|x| x.parent == j))
        .count();
    assert_eq!(b.joints.len(), 1 + s.bones.len() + leaves);
    assert_eq!(b.end_site_count(), leaves);
    // The hip joint sits at the root (OFFSET 0); the knee joint one femur below the hip.
    let hip = b.joint_index("LHipJoint").expect("LHipJoint");
    assert_eq!(b.joints[hip].offset, DVec3::ZERO);
    let knee = b.joint_index("LeftLeg").expect("LeftLeg");
    let femur = &s.bones[s.bone_index("lfemur").unwrap()];
    assert!((b.joints[knee].offset - femur.direction * femur.length).length() < 1e-12);
    // Every joint but End Sites turns, ZYX; the root moves first.
    for j in &b.joints {
        let names: Vec<&str> = j.channels.iter().map(|c| c.name()).collect();
        match (j.parent, j.end_site) {
            (None, _) => assert_eq!(names, ["tx", "ty", "tz", "rz", "ry", "rx"]),
            (Some(_), true) => assert!(names.is_empty()),
            (Some(_), false) => assert_eq!(names, ["rz", "ry", "rx"], "{}", j.name),
        }
    }
    // The file is read back as it was written, joint for joint.
    let text = write_skeleton_bvh(&s, Units::Metres, &ms[0]);
    let back = parse_bvh("back.bvh", &text).unwrap();
    let shape = |x: &walkreach::Bvh| {
        x.joints
            .iter()
            .map(|j| (j.name.clone(), j.parent, j.channels.clone(), j.end_site))
            .collect::<Vec<_>>()
    };
    assert_eq!(shape(&back), shape(b));
}

#[test]
fn the_legs_are_found_again_by_name_on_the_exported_hierarchy() {
    let (s, ms) = common::default_library();
    let legs = roles::legs_by_name(&s).unwrap();
    let (_, back_s, _) = worst_after_round_trip(&s, &ms[0], Units::Metres);
    let back = roles::legs_by_name(&back_s).expect("BVH names for the legs");
    let layout = SkeletonLayout::new(&s, Units::Metres);
    for side in 0..2 {
        let (a, b) = (legs[side], back[side]);
        for (x, y) in [
            (a.femur, b.femur),
            (a.tibia, b.tibia),
            (a.foot, b.foot),
            (a.toes, b.toes),
        ] {
            assert_eq!(layout.joint_of[x], y, "side {side}");
        }
    }
}

#[test]
fn the_exported_file_is_guessed_to_be_in_its_units() {
    let (s, ms) = common::default_library();
    for units in [Units::Metres, Units::Centimetres] {
        let text = write_skeleton_bvh(&s, units, &ms[0]);
        let b = parse_bvh("back.bvh", &text).unwrap();
        assert_eq!(Units::guess(&b).0, units);
    }
}

#[test]
fn names_bvh_cannot_hold_or_that_repeat_are_made_unique() {
    let (mut s, ms) = common::default_library();
    // A bone named like another's conversion, and one with a space.
    let lfemur = s.bone_index("lfemur").unwrap();
    let (head, rfemur) = (
        s.bone_index("head").unwrap(),
        s.bone_index("rfemur").unwrap(),
    );
    s.bones[head].name = "LeftUpLeg".into();
    s.bones[rfemur].name = "right thigh".into();
    let layout = SkeletonLayout::new(&s, Units::Metres);
    let names: Vec<&str> = layout.bvh.joints.iter().map(|j| j.name.as_str()).collect();
    let mut sorted = names.clone();
    sorted.sort();
    sorted.dedup();
    assert_eq!(sorted.len(), names.len(), "unique: {names:?}");
    assert_eq!(names[layout.joint_of[s.bones[lfemur].parent]], "LeftUpLeg");
    assert!(names.iter().all(|n| !n.contains(' ')), "{names:?}");
    let (d, _, _) = worst_after_round_trip(&s, &ms[0], Units::Metres);
    assert!(d < 1e-4, "{} mm", d * 1000.0);
}
