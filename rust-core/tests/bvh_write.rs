//! BVH export (issue 12 §3): a motion written on the hierarchy it was read from reads back to the
//! same joint positions (within 0.1 mm), with the same joints, channel orders and frame rate,
//! and carries what was changed in it.

use glam::DVec3;
use walkreach::bvh::{write_bvh, Units};
use walkreach::{fk, parse_bvh, Motion, Skeleton};

fn fixture(name: &str) -> String {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/bvh")
        .join(name);
    std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

fn positions(s: &Skeleton, m: &Motion) -> Vec<DVec3> {
    let p = fk::motion_poses(s, m);
    p.positions.iter().map(|v| v.as_dvec3()).collect()
}

/// The largest distance between the same joint in the same frame of two motions (m).
fn worst(a: (&Skeleton, &Motion), b: (&Skeleton, &Motion)) -> f64 {
    let (p, q) = (positions(a.0, a.1), positions(b.0, b.1));
    p.iter()
        .zip(&q)
        .map(|(x, y)| x.distance(*y))
        .fold(0.0, f64::max)
}

#[test]
fn each_layout_round_trips_to_the_same_joint_positions() {
    for (name, units) in [
        ("cmu_style.bvh", Units::CmuConversion),
        ("mixamo_style.bvh", Units::Centimetres),
        ("lafan1_style.bvh", Units::Centimetres),
    ] {
        let b = parse_bvh(name, &fixture(name)).unwrap();
        let imp = b.import(units);
        let text = write_bvh(&b, units, &imp.motion);
        let back = parse_bvh("back.bvh", &text).unwrap_or_else(|e| panic!("{name}: {e}\n{text}"));
        assert_eq!(back.frames, b.frames, "{name}");
        assert_eq!(back.fps(), b.fps(), "{name}");
        let names = |x: &walkreach::Bvh| {
            x.joints
                .iter()
                .map(|j| (j.name.clone(), j.parent, j.channels.clone(), j.end_site))
                .collect::<Vec<_>>()
        };
        assert_eq!(names(&back), names(&b), "{name}: the hierarchy");
        let again = back.import(units);
        let d = worst(
            (&imp.skeleton, &imp.motion),
            (&again.skeleton, &again.motion),
        );
        assert!(d < 1e-4, "{name}: {d} m");
    }
}

#[test]
fn a_changed_motion_is_written_as_changed() {
    let name = "mixamo_style.bvh";
    let b = parse_bvh(name, &fixture(name)).unwrap();
    let imp = b.import(Units::Centimetres);
    // Turn the left knee's bone (the one ending at the left foot carries LeftLeg's rotation) and
    // move the root: the written file carries both.
    let mut m = imp.motion.clone();
    let s = &imp.skeleton;
    let foot = s.bone_index("mixamorig:LeftFoot").unwrap();
    let at = s.channel_offsets()[foot];
    for f in 0..m.frames {
        m.values[f * m.channels + at] += 0.3;
        m.values[f * m.channels] += 0.5;
    }
    let text = write_bvh(&b, Units::Centimetres, &m);
    let back = parse_bvh("back.bvh", &text)
        .unwrap()
        .import(Units::Centimetres);
    let d = worst((s, &m), (&back.skeleton, &back.motion));
    assert!(d < 1e-4, "{d} m");
    assert!(
        worst((s, &m), (s, &imp.motion)) > 0.05,
        "the change is there"
    );
}

#[test]
fn the_frame_time_follows_the_motion_rate() {
    let name = "lafan1_style.bvh";
    let b = parse_bvh(name, &fixture(name)).unwrap();
    let m = Motion {
        fps: 60.0,
        ..b.to_motion(Units::Centimetres)
    };
    let text = write_bvh(&b, Units::Centimetres, &m);
    assert!(text.contains("Frame Time: 0.0166667"), "{text}");
    assert_eq!(parse_bvh("x.bvh", &text).unwrap().fps(), 60.0);
}
