//! Forward kinematics: conventions checked by hand, by an independent oracle and by invariants.
#![allow(clippy::disallowed_methods)] // native-only test code: the standard library's math is fine here

mod common;
use common::*;
use glam::{DMat3, DVec3};
use proptest::prelude::*;
use walkreach::skeleton::{compose, Channel};
use walkreach::{fk, motion_poses, parse_amc, parse_asf, Motion, Skeleton};

fn tiny() -> Skeleton {
    parse_asf("tiny.asf", TINY_ASF).unwrap()
}

#[test]
fn compose_is_rz_ry_rx_with_column_vectors() {
    let (a, b, c) = (0.3f64, -0.7f64, 1.1f64);
    let rx =
        DMat3::from_cols_array(&[1.0, 0.0, 0.0, 0.0, a.cos(), a.sin(), 0.0, -a.sin(), a.cos()]);
    let ry =
        DMat3::from_cols_array(&[b.cos(), 0.0, -b.sin(), 0.0, 1.0, 0.0, b.sin(), 0.0, b.cos()]);
    let rz =
        DMat3::from_cols_array(&[c.cos(), c.sin(), 0.0, -c.sin(), c.cos(), 0.0, 0.0, 0.0, 1.0]);
    let hand = rz * ry * rx;
    let q = compose([(Channel::Rx, a), (Channel::Ry, b), (Channel::Rz, c)]);
    let v = DVec3::new(0.2, -0.5, 0.9);
    assert!((q * v - hand * v).length() < 1e-12);
}

/// The tiny skeleton's frames, worked by hand (length unit 1.0: inches → metres × 0.0254).
#[test]
fn two_bone_leg_by_hand() {
    let s = tiny();
    let m = parse_amc("tiny.amc", TINY_AMC, &s, 120.0).unwrap();
    let p = motion_poses(&s, &m);
    let inch = 0.0254f32;
    let close = |a: glam::Vec3, b: [f32; 3]| (a - glam::Vec3::from(b) * inch).length() < 1e-5;
    // Frame 0: rest. root (0,20,0); hip +3 x; thigh end 10 down; shin 10 further down.
    assert!(close(p.position(0, 0), [0.0, 20.0, 0.0]));
    assert!(close(p.position(0, 1), [3.0, 20.0, 0.0]));
    assert!(close(p.position(0, 2), [3.0, 10.0, 0.0]));
    assert!(close(p.position(0, 3), [3.0, 0.0, 0.0]));
    assert!(close(p.position(0, 4), [0.0, 25.0, 0.0]));
    // Frame 1: root at x=1 turned 90° about y (so +x → −z); thigh rx −90° swings the leg
    // forward (−y → +z in the root frame → +x after the turn); shin rx 90° bends it back down.
    // hip: root + Ry(90)·(3,0,0) = (1,20,−3).
    assert!(close(p.position(1, 1), [1.0, 20.0, -3.0]));
    // thigh: Ry(90)·Rx(−90)·(0,−10,0) = Ry(90)·(0,0,10) = (10,0,0).
    assert!(
        close(p.position(1, 2), [11.0, 20.0, -3.0]),
        "{:?}",
        p.position(1, 2) / inch
    );
    // shin: Ry(90)·Rx(−90)·Rx(90)·(0,−10,0) = (0,−10,0).
    assert!(
        close(p.position(1, 3), [11.0, 10.0, -3.0]),
        "{:?}",
        p.position(1, 3) / inch
    );
}

/// Golden positions from `tools/fk_oracle.py` (an independent matrix implementation).
const GOLDEN_16_15: &[(usize, &str, [f64; 3])] = &[
    (0, "root", [0.069390, 0.974220, -1.519530]),
    (0, "ltibia", [0.101349, 0.082414, -1.249154]),
    (0, "rtoes", [0.064274, 0.037238, -1.624570]),
    (0, "head", [0.071311, 1.618553, -1.501575]),
    (0, "lwrist", [0.854069, 1.428873, -1.536392]),
    (0, "rfingers", [-0.186920, 0.801233, -1.256649]),
    (200, "root", [0.034239, 0.970348, 0.292290]),
    (200, "ltibia", [0.076155, 0.097075, 0.067723]),
    (200, "rtoes", [-0.031076, 0.115053, 0.826764]),
    (200, "head", [0.025138, 1.613486, 0.324705]),
    (200, "lwrist", [0.320001, 0.858355, 0.499903]),
    (200, "rfingers", [-0.180883, 0.717458, 0.364680]),
    (470, "lfoot", [0.027074, 0.031177, 2.767082]),
];
const GOLDEN_02_01: &[(usize, &str, [f64; 3])] = &[
    (0, "root", [0.588117, 0.942893, -1.698995]),
    (0, "lfoot", [0.580152, 0.076317, -1.248763]),
    (0, "rhand", [0.320685, 0.896962, -1.353067]),
    (0, "head", [0.567494, 1.557365, -1.687655]),
    (100, "root", [0.533272, 0.966397, -0.733496]),
    (100, "lfoot", [0.609830, 0.110281, -0.911946]),
    (100, "rhand", [0.311454, 0.753289, -0.706398]),
    (100, "head", [0.520624, 1.578049, -0.777259]),
];

fn load(dir: &std::path::Path, asf: &str, amc: &str) -> (Skeleton, Motion) {
    let s = parse_asf(asf, &read(dir, asf)).unwrap();
    let m = parse_amc(amc, &read(dir, amc), &s, 120.0).unwrap();
    (s, m)
}

#[test]
fn golden_positions_of_cmu_clips() {
    let Some(dir) = cmu_or_skip("golden_positions_of_cmu_clips") else {
        return;
    };
    for (asf, amc, golden) in [
        ("16.asf", "16_15.amc", GOLDEN_16_15),
        ("02.asf", "02_01.amc", GOLDEN_02_01),
    ] {
        let (s, m) = load(&dir, asf, amc);
        let p = motion_poses(&s, &m);
        for (f, joint, want) in golden {
            let j = s.joint_index(joint).unwrap();
            let got = p.position(*f, j).as_dvec3();
            assert!(
                (got - DVec3::from(*want)).length() < 1e-4,
                "{amc} frame {f} {joint}: {got:?} vs {want:?}"
            );
        }
        // Sanity of units: CMU root height while walking ≈ 0.95 m.
        let h = (0..p.frames).map(|f| p.position(f, 0).y).sum::<f32>() / p.frames as f32;
        assert!((0.85..1.05).contains(&h), "{amc}: root height {h}");
    }
}

fn assert_bone_lengths_constant(s: &Skeleton, p: &walkreach::Poses, what: &str) {
    for f in 0..p.frames {
        for (b, bone) in s.bones.iter().enumerate() {
            let d = (p.position(f, b + 1) - p.position(f, bone.parent)).length() as f64;
            assert!(
                (d - bone.length).abs() < 1e-5,
                "{what} frame {f} {}: {d} vs {}",
                bone.name,
                bone.length
            );
        }
    }
}

#[test]
fn bone_lengths_constant_over_every_frame_of_real_clips() {
    let Some(dir) = cmu_or_skip("bone_lengths_constant") else {
        return;
    };
    for (asf, amc) in [
        ("16.asf", "16_15.amc"),
        ("16.asf", "16_47.amc"),
        ("02.asf", "02_06.amc"),
    ] {
        let (s, m) = load(&dir, asf, amc);
        assert_bone_lengths_constant(&s, &motion_poses(&s, &m), amc);
    }
}

#[test]
fn fk_is_deterministic() {
    let Some(dir) = cmu_or_skip("fk_is_deterministic") else {
        return;
    };
    let (s, m) = load(&dir, "16.asf", "16_15.amc");
    let a = motion_poses(&s, &m).to_buffer();
    let b = motion_poses(&s, &m).to_buffer();
    assert!(a.iter().zip(&b).all(|(x, y)| x.to_bits() == y.to_bits()));
    let (s2, m2) = load(&dir, "16.asf", "16_15.amc");
    assert_eq!(motion_poses(&s2, &m2).to_buffer().len(), a.len());
    assert!(motion_poses(&s2, &m2)
        .to_buffer()
        .iter()
        .zip(&a)
        .all(|(x, y)| x.to_bits() == y.to_bits()));
}

#[test]
fn resampling_by_a_divisor_keeps_every_nth_frame() {
    let Some(dir) = cmu_or_skip("resampling_by_a_divisor") else {
        return;
    };
    let (s, m) = load(&dir, "16.asf", "16_15.amc");
    let full = motion_poses(&s, &m);
    let lp = fk::resample(&fk::local_poses(&s, &m), 30.0);
    assert_eq!(lp.frames, 471usize.div_ceil(4));
    let p = fk::forward(&s, &lp);
    for f in 0..p.frames {
        for j in 0..p.joints {
            assert_eq!(p.position(f, j), full.position(f * 4, j));
        }
    }
}

#[test]
fn resampling_at_other_rates_interpolates() {
    let Some(dir) = cmu_or_skip("resampling_at_other_rates") else {
        return;
    };
    let (s, m) = load(&dir, "16.asf", "16_15.amc");
    let full = motion_poses(&s, &m);
    let lp = fk::resample(&fk::local_poses(&s, &m), 50.0);
    // t = k/50 for every t ≤ 470/120.
    assert_eq!(lp.frames, (470.0f64 * 50.0 / 120.0).floor() as usize + 1);
    let p = fk::forward(&s, &lp);
    assert_bone_lengths_constant(&s, &p, "50 fps");
    // Frame 5 at 50 fps is t = 0.1 s = source frame 12 exactly.
    for j in 0..p.joints {
        assert!((p.position(5, j) - full.position(12, j)).length() < 1e-5);
    }
    // Frame 1 is t = 0.02 s = source frame 2.4: between frames 2 and 3.
    let (a, b, mid) = (full.position(2, 0), full.position(3, 0), p.position(1, 0));
    assert!((mid - a.lerp(b, 0.4)).length() < 1e-5);
}

proptest! {
    /// Any angles: bone lengths are kept and the root's children hang off the root.
    #[test]
    fn random_poses_keep_bone_lengths(vals in proptest::collection::vec(-3.2f64..3.2, 11), t in proptest::collection::vec(-5.0f64..5.0, 3)) {
        let s = tiny();
        let mut row = vals.clone();
        row[0] = t[0]; row[1] = t[1]; row[2] = t[2];
        let m = Motion { name: "p".into(), file: "p.amc".into(), fps: 120.0, frames: 1, channels: 11, values: row };
        let p = motion_poses(&s, &m);
        assert_bone_lengths_constant(&s, &p, "random");
        prop_assert!((p.position(0, 0).as_dvec3() - DVec3::new(t[0], t[1], t[2])).length() < 1e-5);
    }
}

#[test]
fn decompose_inverts_compose_for_every_order() {
    use walkreach::skeleton::decompose;
    let orders = [
        [Channel::Rx, Channel::Ry, Channel::Rz],
        [Channel::Rx, Channel::Rz, Channel::Ry],
        [Channel::Ry, Channel::Rx, Channel::Rz],
        [Channel::Ry, Channel::Rz, Channel::Rx],
        [Channel::Rz, Channel::Rx, Channel::Ry],
        [Channel::Rz, Channel::Ry, Channel::Rx],
    ];
    for order in orders {
        let angles = [0.4, -1.1, 2.3];
        let q = compose(order.iter().copied().zip(angles));
        let back = decompose(q, &order);
        for (a, b) in angles.iter().zip(&back) {
            assert!((a - b).abs() < 1e-9, "{order:?}: {angles:?} → {back:?}");
        }
    }
    let q = compose([(Channel::Rx, 0.7), (Channel::Rz, -0.2)]);
    let back = decompose(q, &[Channel::Rx, Channel::Rz]);
    assert!((back[0] - 0.7).abs() < 1e-9 && (back[1] + 0.2).abs() < 1e-9);
    assert!((decompose(compose([(Channel::Ry, -2.5)]), &[Channel::Ry])[0] + 2.5).abs() < 1e-9);
}

#[test]
fn to_motion_inverts_local_poses_on_real_clips() {
    let Some(dir) = cmu_or_skip("to_motion_inverts_local_poses") else {
        return;
    };
    let (s, m) = load(&dir, "16.asf", "16_15.amc");
    let lp = fk::local_poses(&s, &m);
    let back = fk::to_motion(&s, &lp, "16_15");
    let a = motion_poses(&s, &m);
    let b = motion_poses(&s, &back);
    let worst = a
        .positions
        .iter()
        .zip(&b.positions)
        .map(|(p, q)| (*p - *q).length())
        .fold(0f32, f32::max);
    assert!(worst < 1e-5, "{worst}");
    // And through the AMC text.
    let text = walkreach::write_amc(&s, &back);
    let again = parse_amc("x.amc", &text, &s, 120.0).unwrap();
    let c = motion_poses(&s, &again);
    let worst = a
        .positions
        .iter()
        .zip(&c.positions)
        .map(|(p, q)| (*p - *q).length())
        .fold(0f32, f32::max);
    assert!(worst < 1e-4, "{worst}");
}
