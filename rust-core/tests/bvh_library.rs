//! Several BVH files as one library (issue 12 §1): one skeleton shared by every file or a worded
//! error at the joint that differs; the units guessed once or given; whole frame rates.

use walkreach::bvh::{read_library, Units};
use walkreach::{parse_bvh, ParseErrorKind as K};

fn fixture(name: &str) -> String {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/bvh")
        .join(name);
    std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

#[test]
fn files_of_one_skeleton_make_one_library() {
    let cmu = fixture("cmu_style.bvh");
    let lib = read_library(&[("a.bvh", &cmu), ("b.bvh", &cmu)], None).unwrap();
    assert_eq!(lib.motions.len(), 2);
    assert_eq!(lib.units, Units::CmuConversion);
    assert!(lib.units_reason.contains("1.56 m"), "{}", lib.units_reason);
    let one = parse_bvh("a.bvh", &cmu)
        .unwrap()
        .import(Units::CmuConversion);
    assert_eq!(lib.skeleton, one.skeleton);
    assert_eq!(lib.motions[0].values, one.motion.values);
    assert_eq!(lib.motions[1].name, "b");
    // Given units win over the guess, and scale the bones.
    let cm = read_library(&[("a.bvh", &cmu)], Some(Units::Centimetres)).unwrap();
    assert_eq!(cm.units, Units::Centimetres);
    assert!(cm.units_reason.contains("as given"), "{}", cm.units_reason);
    let ratio = lib.skeleton.bones[2].length / cm.skeleton.bones[2].length;
    assert!((ratio - Units::CmuConversion.metres_per_unit() / 0.01).abs() < 1e-9);
}

#[test]
fn a_file_of_another_skeleton_is_refused_at_the_joint_that_differs() {
    let cmu = fixture("cmu_style.bvh");
    let mixamo = fixture("mixamo_style.bvh");
    let e = read_library(&[("cmu.bvh", &cmu), ("mixamo.bvh", &mixamo)], None).unwrap_err();
    assert_eq!((e.file.as_str(), e.line), ("mixamo.bvh", 2));
    assert!(
        matches!(&e.kind, K::SkeletonDiffers { first, joint, .. }
            if first == "cmu.bvh" && joint == "mixamorig:Hips"),
        "{e}"
    );
    // A bone 1 cm longer (the CMU units are 5.6 cm, so 0.18 of one) at LeftLeg, line 14.
    let longer = cmu.replacen("OFFSET 2.500000 -7.500000", "OFFSET 2.500000 -7.680000", 1);
    let e = read_library(&[("a.bvh", &cmu), ("b.bvh", &longer)], None).unwrap_err();
    assert_eq!((e.file.as_str(), e.line), ("b.bvh", 14));
    assert!(
        matches!(&e.kind, K::SkeletonDiffers { joint, what, .. }
            if joint == "LeftLeg" && what.contains("mm")),
        "{e}"
    );
    // Under a millimetre is the same bone.
    let rounded = cmu.replacen("OFFSET 2.500000 -7.500000", "OFFSET 2.500000 -7.500010", 1);
    assert!(read_library(&[("a.bvh", &cmu), ("b.bvh", &rounded)], None).is_ok());
    // A joint fewer: the End Site under the left toe gone.
    let fewer = cmu.replacen(
        "            End Site\n            {\n              OFFSET 0.000000 0.000000 1.000000\n            }\n",
        "",
        1,
    );
    assert_ne!(fewer, cmu);
    let e = read_library(&[("a.bvh", &cmu), ("b.bvh", &fewer)], None).unwrap_err();
    assert!(matches!(e.kind, K::SkeletonDiffers { .. }), "{e}");
    assert_eq!(e.file, "b.bvh");
}

#[test]
fn an_unreadable_file_or_none_is_an_error_not_a_panic() {
    let cmu = fixture("cmu_style.bvh");
    let bad = cmu.replacen("Frame Time: 0.008333", "Frame Time: -1", 1);
    let e = read_library(&[("a.bvh", &cmu), ("bad.bvh", &bad)], None).unwrap_err();
    assert_eq!(e.file, "bad.bvh");
    assert!(matches!(e.kind, K::BadFrameTime { .. }), "{e}");
    assert!(read_library(&[], None).is_err());
}

#[test]
fn frame_times_written_to_a_few_decimals_are_whole_rates() {
    let cmu = fixture("cmu_style.bvh");
    let at = |ft: &str| {
        parse_bvh(
            "x.bvh",
            &cmu.replacen("Frame Time: 0.008333", &format!("Frame Time: {ft}"), 1),
        )
        .unwrap()
        .fps()
    };
    assert_eq!(at("0.008333"), 120.0);
    assert_eq!(at("0.0333333"), 30.0);
    assert_eq!(at("0.033333"), 30.0);
    assert_eq!(at("0.0166667"), 60.0);
    assert_eq!(at("0.0125"), 80.0);
    // A rate that is not whole stays as it is.
    assert!((at("0.03") - 100.0 / 3.0).abs() < 1e-9);
    assert!((at("0.0083") - 1.0 / 0.0083).abs() < 1e-9);
}

/// A file whose joint has other channels than the first file's (here the same three rotations
/// in another order; found by scripts/fuzz-wasm.mjs with a count that differs, which made the
/// values land past the skeleton's) is refused at that joint: its motion would turn other
/// degrees of freedom.
#[test]
fn a_file_whose_channels_differ_is_refused_at_the_joint() {
    let cmu = fixture("cmu_style.bvh");
    let line = cmu
        .lines()
        .position(|l| l.trim() == "CHANNELS 3 Zrotation Yrotation Xrotation")
        .unwrap();
    let other: String = cmu
        .lines()
        .enumerate()
        .map(|(i, l)| {
            if i == line {
                l.replace(
                    "Zrotation Yrotation Xrotation",
                    "Xrotation Yrotation Zrotation",
                )
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    let e = read_library(&[("a.bvh", &cmu), ("b.bvh", &other)], None).unwrap_err();
    assert!(matches!(e.kind, K::SkeletonDiffers { .. }), "{e}");
    assert!(e.to_string().contains("its channels there are 'Zrotation Yrotation Xrotation', here 'Xrotation Yrotation Zrotation'"), "{e}");
    assert_eq!(e.file, "b.bvh");
    // Its joint's keyword stands on the line above its CHANNELS.
    assert!(e.line <= line + 1, "{e}");
}
