//! BVH import (issue 12 §1): the layouts people meet (CMU conversions, Mixamo, LAFAN1) parse,
//! convert, and move under the core's FK exactly as under an independent BVH FK written here;
//! every malformed file is a typed error on the right line; no input panics.
//!
//! The fixtures under `tests/data/bvh/` are written by [`write_bvh_fixtures`] from the models
//! below (hand-chosen proportions, angles from a closed formula): run
//! `cargo test --release -p walkreach --test bvh -- --ignored write_bvh_fixtures` after
//! changing a model. [`fixtures_are_their_models`] checks the files on disk still match.
#![allow(clippy::disallowed_methods)] // native-only test code: the standard library's math is fine here

mod common;

use common::mutate;
use glam::{DMat3, DQuat, DVec3};
use proptest::prelude::*;
use walkreach::amc::MAX_FRAMES;
use walkreach::bvh::channel_name;
use walkreach::fk::{local_poses, motion_poses, world_frame};
use walkreach::skeleton::Channel;
use walkreach::{parse_bvh, Bvh, BvhImport, BvhWarning, ParseErrorKind as K, Units};

// ---------------------------------------------------------------------------------------------
// A BVH written from Rust, and its forward kinematics computed independently of the crate.

#[derive(Clone)]
struct MJoint {
    name: String,
    parent: Option<usize>,
    offset: DVec3,
    channels: Vec<&'static str>,
    end_site: bool,
}

#[derive(Clone)]
struct Model {
    joints: Vec<MJoint>,
    frame_time: &'static str,
    /// One row per frame, every joint's channels in file order, already rounded as printed.
    frames: Vec<Vec<f64>>,
    crlf: bool,
    indent: &'static str,
}

/// What the file will hold for `x`: six decimals.
fn r6(x: f64) -> f64 {
    format!("{x:.6}").parse().unwrap()
}

fn v3(a: [f64; 3]) -> DVec3 {
    DVec3::new(r6(a[0]), r6(a[1]), r6(a[2]))
}

const ROT_ZYX: [&str; 3] = ["Zrotation", "Yrotation", "Xrotation"];
const ROT_ZXY: [&str; 3] = ["Zrotation", "Xrotation", "Yrotation"];
const POS: [&str; 3] = ["Xposition", "Yposition", "Zposition"];

fn six(rot: [&'static str; 3]) -> Vec<&'static str> {
    POS.iter().chain(rot.iter()).copied().collect()
}

impl Model {
    fn new(root: &str, channels: Vec<&'static str>, frame_time: &'static str) -> Model {
        Model {
            joints: vec![MJoint {
                name: root.into(),
                parent: None,
                offset: DVec3::ZERO,
                channels,
                end_site: false,
            }],
            frame_time,
            frames: Vec::new(),
            crlf: false,
            indent: "  ",
        }
    }

    fn add(&mut self, parent: usize, name: &str, offset: [f64; 3], ch: &[&'static str]) -> usize {
        self.joints.push(MJoint {
            name: name.into(),
            parent: Some(parent),
            offset: v3(offset),
            channels: ch.to_vec(),
            end_site: false,
        });
        self.joints.len() - 1
    }

    fn end(&mut self, parent: usize, offset: [f64; 3]) {
        self.joints.push(MJoint {
            name: String::new(),
            parent: Some(parent),
            offset: v3(offset),
            channels: Vec::new(),
            end_site: true,
        });
    }

    /// A chain of joints under `parent`, each with channels `ch`, ending in an End Site if given.
    fn chain(
        &mut self,
        parent: usize,
        links: &[(&str, [f64; 3])],
        ch: &[&'static str],
        end: Option<[f64; 3]>,
    ) -> usize {
        let mut at = parent;
        for (name, off) in links {
            at = self.add(at, name, *off, ch);
        }
        if let Some(e) = end {
            self.end(at, e);
        }
        at
    }

    fn channel_count(&self) -> usize {
        self.joints.iter().map(|j| j.channels.len()).sum()
    }

    /// `n` frames: the root's positions from `root_pos`, other joints' positions equal to their
    /// OFFSET (the LAFAN1 habit), rotations from a closed formula, 4–32 degrees.
    fn fill(&mut self, n: usize, root_pos: impl Fn(usize) -> [f64; 3]) {
        self.frames.clear();
        for f in 0..n {
            let mut row = Vec::with_capacity(self.channel_count());
            for (k, j) in self.joints.iter().enumerate() {
                for (c, name) in j.channels.iter().enumerate() {
                    let axis = "XYZ".find(&name[..1]).unwrap();
                    let v = if name.ends_with("position") {
                        if j.parent.is_none() {
                            root_pos(f)[axis]
                        } else {
                            j.offset[axis]
                        }
                    } else {
                        let amp = 4.0 + ((k * 7 + c * 11) % 29) as f64;
                        amp * (0.45 * f as f64 + 0.9 * k as f64 + 1.7 * c as f64).sin()
                    };
                    row.push(r6(v));
                }
            }
            self.frames.push(row);
        }
    }

    fn children(&self, k: usize) -> Vec<usize> {
        (0..self.joints.len())
            .filter(|&c| self.joints[c].parent == Some(k))
            .collect()
    }

    fn render(&self) -> String {
        let mut order = Vec::new();
        let mut lines = vec!["HIERARCHY".to_string()];
        self.render_joint(0, 0, &mut lines, &mut order);
        assert_eq!(
            order,
            (0..self.joints.len()).collect::<Vec<_>>(),
            "models must add joints in file (depth-first) order"
        );
        lines.push("MOTION".into());
        lines.push(format!("Frames: {}", self.frames.len()));
        lines.push(format!("Frame Time: {}", self.frame_time));
        for row in &self.frames {
            let vals: Vec<String> = row.iter().map(|v| format!("{v:.6}")).collect();
            lines.push(vals.join(" "));
        }
        let eol = if self.crlf { "\r\n" } else { "\n" };
        let mut out = lines.join(eol);
        out.push_str(eol);
        out
    }

    fn render_joint(&self, k: usize, depth: usize, out: &mut Vec<String>, order: &mut Vec<usize>) {
        order.push(k);
        let j = &self.joints[k];
        let pad = self.indent.repeat(depth);
        let inner = self.indent.repeat(depth + 1);
        out.push(match (j.parent, j.end_site) {
            (None, _) => format!("ROOT {}", j.name),
            (_, true) => format!("{pad}End Site"),
            _ => format!("{pad}JOINT {}", j.name),
        });
        out.push(format!("{pad}{{"));
        let o = j.offset;
        out.push(format!("{inner}OFFSET {:.6} {:.6} {:.6}", o.x, o.y, o.z));
        if !j.end_site {
            out.push(format!(
                "{inner}CHANNELS {} {}",
                j.channels.len(),
                j.channels.join(" ")
            ));
        }
        for c in self.children(k) {
            self.render_joint(c, depth + 1, out, order);
        }
        out.push(format!("{pad}}}"));
    }

    /// BVH forward kinematics, file units: world = parent_world · T(t) · R, R the rotation
    /// channels multiplied in listed order; t = OFFSET + position channels for the root,
    /// position channels in place of the OFFSET for other joints.
    fn fk(&self, f: usize) -> Vec<DVec3> {
        let n = self.joints.len();
        let mut wr = vec![DMat3::IDENTITY; n];
        let mut wp = vec![DVec3::ZERO; n];
        let mut at = 0;
        for (k, j) in self.joints.iter().enumerate() {
            let mut t = j.offset;
            let mut r = DMat3::IDENTITY;
            for (i, ch) in j.channels.iter().enumerate() {
                let v = self.frames[f][at + i];
                let axis = "XYZ".find(&ch[..1].to_uppercase()).unwrap();
                if ch.to_lowercase().ends_with("position") {
                    if j.parent.is_none() {
                        t[axis] += v;
                    } else {
                        t[axis] = v;
                    }
                } else {
                    r *= rotation_matrix(axis, v);
                }
            }
            at += j.channels.len();
            match j.parent {
                None => {
                    wp[k] = t;
                    wr[k] = r;
                }
                Some(p) => {
                    wp[k] = wp[p] + wr[p] * t;
                    wr[k] = wr[p] * r;
                }
            }
        }
        wp
    }
}

/// The elementary rotation about axis 0/1/2 by `deg` degrees, written out (column-major).
fn rotation_matrix(axis: usize, deg: f64) -> DMat3 {
    let (s, c) = deg.to_radians().sin_cos();
    match axis {
        0 => DMat3::from_cols(
            DVec3::new(1.0, 0.0, 0.0),
            DVec3::new(0.0, c, s),
            DVec3::new(0.0, -s, c),
        ),
        1 => DMat3::from_cols(
            DVec3::new(c, 0.0, -s),
            DVec3::new(0.0, 1.0, 0.0),
            DVec3::new(s, 0.0, c),
        ),
        _ => DMat3::from_cols(
            DVec3::new(c, s, 0.0),
            DVec3::new(-s, c, 0.0),
            DVec3::new(0.0, 0.0, 1.0),
        ),
    }
}

// ---------------------------------------------------------------------------------------------
// The three layouts.

/// CMU BVH conversion layout: Hips with zero-length LHipJoint / RHipJoint / LowerBack under it,
/// ZYX rotations on every joint, lengths in ASF units (inches / 0.45), 120 fps, LF, spaces.
fn cmu_model() -> Model {
    let mut m = Model::new("Hips", six(ROT_ZYX), "0.008333");
    let r = &ROT_ZYX[..];
    for side in [1.0, -1.0] {
        let (s, hip) = if side > 0.0 {
            ("Left", "LHipJoint")
        } else {
            ("Right", "RHipJoint")
        };
        m.chain(
            0,
            &[
                (hip, [0.0, 0.0, 0.0]),
                (&format!("{s}UpLeg"), [1.6 * side, -1.9, 0.9]),
                (&format!("{s}Leg"), [2.5 * side, -7.5, 0.0]),
                (&format!("{s}Foot"), [0.0, -7.6, 0.0]),
                (&format!("{s}ToeBase"), [0.0, -0.6, 2.2]),
            ],
            r,
            Some([0.0, 0.0, 1.0]),
        );
    }
    let spine1 = m.chain(
        0,
        &[
            ("LowerBack", [0.0, 0.0, 0.0]),
            ("Spine", [0.0, 2.3, -0.1]),
            ("Spine1", [0.0, 2.3, 0.0]),
        ],
        r,
        None,
    );
    m.chain(
        spine1,
        &[
            ("Neck", [0.0, 0.0, 0.0]),
            ("Neck1", [0.0, 1.8, 0.1]),
            ("Head", [0.0, 1.8, -0.1]),
        ],
        r,
        Some([0.0, 1.9, 0.2]),
    );
    for side in [1.0, -1.0] {
        let s = if side > 0.0 { "Left" } else { "Right" };
        m.chain(
            spine1,
            &[
                (&format!("{s}Shoulder"), [0.0, 0.0, 0.0]),
                (&format!("{s}Arm"), [3.1 * side, 1.5, 0.0]),
                (&format!("{s}ForeArm"), [5.0 * side, 0.0, 0.0]),
                (&format!("{s}Hand"), [3.5 * side, 0.0, 0.0]),
            ],
            r,
            Some([1.2 * side, 0.0, 0.0]),
        );
    }
    m.fill(6, |f| {
        let f = f as f64;
        [0.05 * f, 17.8 + 0.2 * (0.5 * f).sin(), 0.19 * f]
    });
    m
}

/// Mixamo layout: `mixamorig:` names, centimetres, ZXY rotations, 30 fps, CRLF and tabs;
/// `HeadTop_End`'s End Site sits on the joint itself (a zero OFFSET).
fn mixamo_model() -> Model {
    let mut m = Model::new("mixamorig:Hips", six(ROT_ZXY), "0.0333333");
    m.crlf = true;
    m.indent = "\t";
    let r = &ROT_ZXY[..];
    let spine2 = m.chain(
        0,
        &[
            ("mixamorig:Spine", [0.0, 9.5, -1.0]),
            ("mixamorig:Spine1", [0.0, 11.0, 0.0]),
            ("mixamorig:Spine2", [0.0, 12.5, 0.0]),
        ],
        r,
        None,
    );
    m.chain(
        spine2,
        &[
            ("mixamorig:Neck", [0.0, 14.5, 1.0]),
            ("mixamorig:Head", [0.0, 9.0, 2.5]),
            ("mixamorig:HeadTop_End", [0.0, 18.0, 3.0]),
        ],
        r,
        Some([0.0, 0.0, 0.0]),
    );
    for side in [1.0, -1.0] {
        let s = if side > 0.0 { "Left" } else { "Right" };
        m.chain(
            spine2,
            &[
                (&format!("mixamorig:{s}Shoulder"), [6.0 * side, 10.5, 0.5]),
                (&format!("mixamorig:{s}Arm"), [12.0 * side, 0.0, 0.0]),
                (&format!("mixamorig:{s}ForeArm"), [27.0 * side, 0.0, 0.0]),
                (&format!("mixamorig:{s}Hand"), [26.0 * side, 0.0, 0.0]),
            ],
            r,
            Some([9.0 * side, 0.0, 0.0]),
        );
    }
    for side in [1.0, -1.0] {
        let s = if side > 0.0 { "Left" } else { "Right" };
        m.chain(
            0,
            &[
                (&format!("mixamorig:{s}UpLeg"), [9.0 * side, -6.5, 0.0]),
                (&format!("mixamorig:{s}Leg"), [0.0, -42.5, 0.5]),
                (&format!("mixamorig:{s}Foot"), [0.0, -41.5, -2.0]),
                (&format!("mixamorig:{s}ToeBase"), [0.0, -8.0, 12.0]),
                (&format!("mixamorig:{s}Toe_End"), [0.0, 0.0, 8.0]),
            ],
            r,
            Some([0.0, 0.0, 2.0]),
        );
    }
    m.fill(5, |f| {
        let f = f as f64;
        [1.0 * f, 97.0 + 1.5 * (0.8 * f).sin(), 4.5 * f]
    });
    m
}

/// LAFAN1 layout: 22 joints, positions and ZYX rotations on every joint (positions equal to
/// the OFFSETs), centimetres, 30 fps, tabs, LF; End Sites on the toes and head only, so the
/// hands are leaves without one.
fn lafan1_model() -> Model {
    let mut m = Model::new("Hips", six(ROT_ZYX), "0.033333");
    m.indent = "\t";
    let c = six(ROT_ZYX);
    for side in [1.0, -1.0] {
        let s = if side > 0.0 { "Left" } else { "Right" };
        m.chain(
            0,
            &[
                (&format!("{s}UpLeg"), [9.5 * side, -4.0, 0.0]),
                (&format!("{s}Leg"), [0.0, -43.5, 0.0]),
                (&format!("{s}Foot"), [0.0, -42.5, 0.0]),
                (&format!("{s}Toe"), [0.0, -7.0, 13.0]),
            ],
            &c,
            Some([0.0, 0.0, 6.0]),
        );
    }
    let spine2 = m.chain(
        0,
        &[
            ("Spine", [0.0, 8.0, -1.0]),
            ("Spine1", [0.0, 11.0, 0.0]),
            ("Spine2", [0.0, 12.0, 0.0]),
        ],
        &c,
        None,
    );
    m.chain(
        spine2,
        &[("Neck", [0.0, 19.0, 1.0]), ("Head", [0.0, 10.0, 2.0])],
        &c,
        Some([0.0, 17.0, 0.0]),
    );
    for side in [1.0, -1.0] {
        let s = if side > 0.0 { "Left" } else { "Right" };
        m.chain(
            spine2,
            &[
                (&format!("{s}Shoulder"), [4.0 * side, 14.0, 0.0]),
                (&format!("{s}Arm"), [13.0 * side, 0.0, 0.0]),
                (&format!("{s}ForeArm"), [28.0 * side, 0.0, 0.0]),
                (&format!("{s}Hand"), [25.0 * side, 0.0, 0.0]),
            ],
            &c,
            None,
        );
    }
    m.fill(8, |f| {
        let f = f as f64;
        [0.5 * f, 96.0 + 2.0 * (0.7 * f).sin(), 4.0 * f]
    });
    m
}

fn fixtures() -> [(&'static str, Model, Units); 3] {
    [
        ("cmu_style.bvh", cmu_model(), Units::CmuConversion),
        ("mixamo_style.bvh", mixamo_model(), Units::Centimetres),
        ("lafan1_style.bvh", lafan1_model(), Units::Centimetres),
    ]
}

fn fixture_path(name: &str) -> std::path::PathBuf {
    std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/bvh")
        .join(name)
}

fn read_fixture(name: &str) -> String {
    std::fs::read_to_string(fixture_path(name)).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// Core FK (full precision) of an import: frames × joints.
fn core_positions(imp: &BvhImport) -> Vec<Vec<DVec3>> {
    let lp = local_poses(&imp.skeleton, &imp.motion);
    let n = lp.joints;
    (0..lp.frames)
        .map(|f| {
            let mut g = vec![DQuat::IDENTITY; n];
            let mut p = vec![DVec3::ZERO; n];
            world_frame(
                &imp.skeleton,
                lp.root[f],
                &lp.local[f * n..(f + 1) * n],
                &mut g,
                &mut p,
            );
            p
        })
        .collect()
}

/// The largest distance (metres) between the core's FK of `bvh` and the model's own.
fn fk_error(model: &Model, bvh: &Bvh, units: Units) -> f64 {
    let imp = bvh.import(units);
    let m = units.metres_per_unit();
    let core = core_positions(&imp);
    assert_eq!(core.len(), model.frames.len());
    let mut worst: f64 = 0.0;
    for (f, frame) in core.iter().enumerate() {
        let expect = model.fk(f);
        assert_eq!(frame.len(), expect.len());
        for (a, b) in frame.iter().zip(&expect) {
            assert!(a.is_finite(), "frame {f}: a NaN or infinite joint");
            worst = worst.max((*a - *b * m).length());
        }
    }
    worst
}

// ---------------------------------------------------------------------------------------------
// Fixtures.

#[test]
#[ignore = "writes tests/data/bvh/*.bvh from the models; run after changing a model"]
fn write_bvh_fixtures() {
    std::fs::create_dir_all(fixture_path("")).unwrap();
    for (name, model, _) in fixtures() {
        std::fs::write(fixture_path(name), model.render()).unwrap();
    }
}

#[test]
fn fixtures_are_their_models() {
    for (name, model, _) in fixtures() {
        assert!(
            read_fixture(name) == model.render(),
            "{name} differs from its model: run \
             `cargo test --release -p walkreach --test bvh -- --ignored write_bvh_fixtures`"
        );
    }
    assert!(read_fixture("mixamo_style.bvh").contains("\r\n\t\tOFFSET"));
    assert!(read_fixture("lafan1_style.bvh").contains("\n\tJOINT LeftUpLeg"));
    assert!(!read_fixture("cmu_style.bvh").contains('\r'));
}

#[test]
fn fixtures_parse_with_their_counts_and_rates() {
    // (file, joints without End Sites, End Sites, channels, frames, fps)
    let expect = [
        ("cmu_style.bvh", 25, 5, 6 + 24 * 3, 6, 120.0),
        ("mixamo_style.bvh", 25, 5, 6 + 24 * 3, 5, 30.0),
        ("lafan1_style.bvh", 22, 3, 22 * 6, 8, 30.0),
    ];
    for (name, joints, ends, channels, frames, fps) in expect {
        let b = parse_bvh(name, &read_fixture(name)).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(b.joints.len() - b.end_site_count(), joints, "{name}");
        assert_eq!(b.end_site_count(), ends, "{name}");
        assert_eq!(b.channel_count(), channels, "{name}");
        assert_eq!(b.frames, frames, "{name}");
        assert!((b.fps() - fps).abs() < 0.01, "{name}: {} fps", b.fps());
        assert_eq!(b.values.len(), frames * channels);
        let s = b.to_skeleton(Units::Centimetres);
        assert_eq!(s.joint_count(), b.joints.len(), "{name}");
        assert_eq!(s.joint_names()[1..].len(), b.joints.len() - 1);
    }
}

#[test]
fn units_guess_picks_each_fixtures_unit() {
    for (name, _, units) in fixtures() {
        let b = parse_bvh(name, &read_fixture(name)).unwrap();
        let (guess, why) = Units::guess(&b);
        assert_eq!(guess, units, "{name}: {why}");
        assert!(why.contains("within a human's"), "{name}: {why}");
    }
}

#[test]
fn units_guess_covers_metres_and_inches() {
    for (units, scale) in [
        (Units::Metres, 0.01),
        (Units::Inches, 1.0 / 2.54),
        (Units::Centimetres, 1.0),
        (Units::CmuConversion, 0.45 / 2.54),
    ] {
        let mut m = mixamo_model();
        for j in &mut m.joints {
            j.offset = (j.offset * scale).map(r6);
        }
        m.fill(3, |_| [0.0, 97.0 * scale, 0.0]);
        let b = parse_bvh("scaled.bvh", &m.render()).unwrap();
        let (guess, why) = Units::guess(&b);
        assert_eq!(guess, units, "{why}");
    }
}

#[test]
fn units_guess_says_when_nothing_fits() {
    // A 4-unit-tall figure: as metres 4 m, too tall; as cm 4 cm, far too short.
    let text = "HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 1 Yrotation\nEnd Site\n{\nOFFSET 0 4 0\n}\n}\n\
                MOTION\nFrames: 1\nFrame Time: 0.1\n0\n";
    let b = parse_bvh("tall.bvh", text).unwrap();
    let (guess, why) = Units::guess(&b);
    assert_eq!(guess, Units::Metres, "{why}");
    assert!(why.contains("closest"), "{why}");
}

#[test]
fn units_parse_takes_the_flag_values() {
    assert_eq!(Units::parse("cm"), Some(Units::Centimetres));
    assert_eq!(Units::parse("M"), Some(Units::Metres));
    assert_eq!(Units::parse("in"), Some(Units::Inches));
    assert_eq!(Units::parse("cmu"), Some(Units::CmuConversion));
    assert_eq!(Units::parse("metres"), Some(Units::Metres));
    assert_eq!(Units::parse("furlongs"), None);
    for u in Units::ALL {
        assert_eq!(Units::parse(u.short_name()), Some(u));
    }
    assert!((Units::CmuConversion.metres_per_unit() - 0.056444).abs() < 1e-6);
}

#[test]
fn core_fk_equals_bvh_fk_on_every_fixture() {
    for (name, model, units) in fixtures() {
        let b = parse_bvh(name, &read_fixture(name)).unwrap();
        let err = fk_error(&model, &b, units);
        assert!(err < 1e-6, "{name}: core FK is {err} m off the BVH's");
    }
}

#[test]
fn core_poses_buffer_agrees_in_f32() {
    let (name, model, units) = ("mixamo_style.bvh", mixamo_model(), Units::Centimetres);
    let imp = parse_bvh(name, &read_fixture(name)).unwrap().import(units);
    let poses = motion_poses(&imp.skeleton, &imp.motion);
    for f in 0..poses.frames {
        for (j, p) in model.fk(f).iter().enumerate() {
            let d = (poses.position(f, j).as_dvec3() - *p * 0.01).length();
            assert!(d < 1e-5, "frame {f} joint {j}: {d} m");
        }
    }
}

#[test]
fn every_rotation_order_and_channel_placement_matches() {
    let orders = [
        ["Xrotation", "Yrotation", "Zrotation"],
        ["Xrotation", "Zrotation", "Yrotation"],
        ["Yrotation", "Xrotation", "Zrotation"],
        ["Yrotation", "Zrotation", "Xrotation"],
        ["Zrotation", "Xrotation", "Yrotation"],
        ["Zrotation", "Yrotation", "Xrotation"],
    ];
    for (i, o) in orders.iter().enumerate() {
        // Root: rotations before positions, in this order; then a three-joint chain.
        let root: Vec<&'static str> = o.iter().chain(POS.iter().rev()).copied().collect();
        let mut m = Model::new("r", root, "0.01");
        let next = orders[(i + 1) % 6];
        let a = m.add(0, "a", [0.0, 10.0, 2.0], o);
        let b = m.add(a, "b", [5.0, 3.0, -1.0], &next);
        m.end(b, [0.0, 0.0, 7.0]);
        m.add(a, "b2", [-4.0, 2.0, 1.0], &o[..2]);
        m.fill(7, |f| [f as f64, 3.0, -2.0 * f as f64]);
        let bvh = parse_bvh("orders.bvh", &m.render()).unwrap();
        let err = fk_error(&m, &bvh, Units::Metres);
        assert!(err < 1e-9, "order {o:?}: {err} m");
    }
}

#[test]
fn bones_carry_their_parents_rotations() {
    let b = parse_bvh("mixamo_style.bvh", &read_fixture("mixamo_style.bvh")).unwrap();
    let s = b.to_skeleton(Units::Centimetres);
    let bone = |n: &str| &s.bones[s.bone_index(n).unwrap()];
    // Under the root: no dofs (the root's rotation is the Skeleton root's).
    assert!(bone("mixamorig:Spine").dofs.is_empty());
    assert!(bone("mixamorig:LeftUpLeg").dofs.is_empty());
    // Spine2's three children each carry Spine2's ZXY, reversed for `compose`.
    for n in [
        "mixamorig:Neck",
        "mixamorig:LeftShoulder",
        "mixamorig:RightShoulder",
    ] {
        assert_eq!(
            bone(n).dofs,
            vec![Channel::Ry, Channel::Rx, Channel::Rz],
            "{n}"
        );
        assert_eq!(
            s.parents[s.joint_index(n).unwrap()],
            s.joint_index("mixamorig:Spine2")
        );
        assert!(bone(n)
            .limits
            .iter()
            .all(|l| l.0.is_infinite() && l.1.is_infinite()));
    }
    assert_eq!(
        s.root.order,
        vec![
            Channel::Tx,
            Channel::Ty,
            Channel::Tz,
            Channel::Ry,
            Channel::Rx,
            Channel::Rz
        ]
    );
    assert_eq!(s.joint_names()[0], "root");
    assert!(s.bone_index("mixamorig:HeadTop_End_end").is_some());
    // The copies hold the same values.
    let mo = b.to_motion(Units::Centimetres);
    let off = s.channel_offsets();
    let (neck, left) = (
        s.bone_index("mixamorig:Neck").unwrap(),
        s.bone_index("mixamorig:LeftShoulder").unwrap(),
    );
    for f in 0..mo.frames {
        let row = mo.frame(f);
        assert_eq!(row[off[neck]..off[neck] + 3], row[off[left]..off[left] + 3]);
    }
    assert_eq!(mo.channels, s.channel_count());
    assert!((mo.fps - 30.0).abs() < 1e-3);
}

#[test]
fn zero_length_offsets_give_finite_bones() {
    // CMU: LHipJoint, RHipJoint, LowerBack, Neck and the shoulders sit on their parents;
    // Mixamo: HeadTop_End's End Site sits on its joint.
    for (name, _, units) in fixtures() {
        let s = parse_bvh(name, &read_fixture(name))
            .unwrap()
            .to_skeleton(units);
        for b in &s.bones {
            assert!(b.length.is_finite() && b.length >= 0.0, "{name} {}", b.name);
            assert!(
                (b.direction.length() - 1.0).abs() < 1e-12,
                "{name} {}: direction {}",
                b.name,
                b.direction
            );
        }
    }
    let cmu = parse_bvh("c.bvh", &read_fixture("cmu_style.bvh"))
        .unwrap()
        .to_skeleton(Units::CmuConversion);
    let lhip = &cmu.bones[cmu.bone_index("LHipJoint").unwrap()];
    assert_eq!((lhip.length, lhip.direction), (0.0, DVec3::Y));
    // Under a non-root parent, a zero bone takes its parent bone's direction.
    let neck = &cmu.bones[cmu.bone_index("Neck").unwrap()];
    let spine1 = &cmu.bones[cmu.bone_index("Spine1").unwrap()];
    assert_eq!((neck.length, neck.direction), (0.0, spine1.direction));
    let mix = parse_bvh("m.bvh", &read_fixture("mixamo_style.bvh"))
        .unwrap()
        .to_skeleton(Units::Centimetres);
    let top = &mix.bones[mix.bone_index("mixamorig:HeadTop_End_end").unwrap()];
    let top_parent = &mix.bones[mix.bone_index("mixamorig:HeadTop_End").unwrap()];
    assert_eq!((top.length, top.direction), (0.0, top_parent.direction));
}

#[test]
fn lengths_and_root_are_in_metres() {
    let b = parse_bvh("c.bvh", &read_fixture("cmu_style.bvh")).unwrap();
    let s = b.to_skeleton(Units::CmuConversion);
    let leg = &s.bones[s.bone_index("LeftLeg").unwrap()];
    let expect = DVec3::new(2.5, -7.5, 0.0).length() * 0.0254 / 0.45;
    assert!((leg.length - expect).abs() < 1e-12);
    assert!((s.length_to_metres() - 0.0254 / 0.45).abs() < 1e-15);
    let mo = b.to_motion(Units::CmuConversion);
    // Frame 0: Yposition 17.8 units.
    assert!((mo.frame(0)[1] - 17.8 * 0.0254 / 0.45).abs() < 1e-9);
}

// ---------------------------------------------------------------------------------------------
// Position channels on non-root joints, and the root's OFFSET.

#[test]
fn lafan1_positions_equal_to_offsets_warn_of_nothing() {
    let b = parse_bvh("l.bvh", &read_fixture("lafan1_style.bvh")).unwrap();
    assert_eq!(b.import(Units::Centimetres).warnings, vec![]);
    let s = b.to_skeleton(Units::Centimetres);
    let fore = &s.bones[s.bone_index("LeftForeArm").unwrap()];
    assert!((fore.length - 0.28).abs() < 1e-12);
}

#[test]
fn a_moving_joint_is_reported_with_its_largest_change() {
    let mut m = lafan1_model();
    let k = m
        .joints
        .iter()
        .position(|j| j.name == "LeftForeArm")
        .unwrap();
    let at: usize = m.joints[..k].iter().map(|j| j.channels.len()).sum();
    m.frames[3][at] = r6(m.frames[3][at] + 0.5); // Xposition +5 mm in frame 4
    m.frames[5][at + 1] = r6(m.frames[5][at + 1] - 0.2); // Yposition -2 mm in frame 6
    let b = parse_bvh("moving.bvh", &m.render()).unwrap();
    let w = b.warnings(Units::Centimetres);
    assert_eq!(w.len(), 1, "{w:?}");
    match &w[0] {
        BvhWarning::JointMoves {
            joint,
            largest_change_m,
            frame,
        } => {
            assert_eq!((joint.as_str(), *frame), ("LeftForeArm", 4));
            assert!((largest_change_m - 0.005).abs() < 1e-9);
        }
        other => panic!("{other:?}"),
    }
    assert!(w[0].to_string().contains("LeftForeArm"), "{}", w[0]);
    assert!(w[0].to_string().contains("5.0 mm"), "{}", w[0]);
    // The bone keeps the first frame's place: FK matches the model in every other frame.
    let imp = b.import(Units::Centimetres);
    let core = core_positions(&imp);
    for f in [0, 1, 2, 4, 6, 7] {
        for (a, e) in core[f].iter().zip(m.fk(f)) {
            assert!((*a - e * 0.01).length() < 1e-6, "frame {f}");
        }
    }
}

#[test]
fn positions_that_are_not_the_offset_shape_the_bone_and_warn() {
    let mut m = lafan1_model();
    let k = m.joints.iter().position(|j| j.name == "Spine").unwrap();
    let at: usize = m.joints[..k].iter().map(|j| j.channels.len()).sum();
    // Spine's position channels say (0, 10, -1) every frame; its OFFSET says (0, 8, -1).
    for row in &mut m.frames {
        row[at + 1] = 10.0;
    }
    let b = parse_bvh("p.bvh", &m.render()).unwrap();
    let imp = b.import(Units::Centimetres);
    let spine = &imp.skeleton.bones[imp.skeleton.bone_index("Spine").unwrap()];
    assert!((spine.length - DVec3::new(0.0, 10.0, -1.0).length() * 0.01).abs() < 1e-12);
    assert!(matches!(
        imp.warnings.as_slice(),
        [BvhWarning::PositionNotOffset { joint, difference_m }]
            if joint == "Spine" && (difference_m - 0.02).abs() < 1e-9
    ));
    assert!(fk_error(&m, &b, Units::Centimetres) < 1e-6);
}

#[test]
fn the_root_offset_is_added_to_its_positions() {
    let mut m = mixamo_model();
    m.joints[0].offset = DVec3::new(1.0, 2.0, 3.0);
    let b = parse_bvh("root_offset.bvh", &m.render()).unwrap();
    assert!(fk_error(&m, &b, Units::Centimetres) < 1e-6);
    assert_eq!(b.warnings(Units::Centimetres), vec![]);
    // A root OFFSET that the first frame's positions repeat is worth a warning.
    m.joints[0].offset = v3([1.0, 97.0, 0.0]);
    let b = parse_bvh("repeated.bvh", &m.render()).unwrap();
    let w = b.warnings(Units::Centimetres);
    assert!(
        matches!(w.as_slice(), [BvhWarning::RootOffsetRepeated { offset_m }]
            if (offset_m.y - 0.97).abs() < 1e-9),
        "{w:?}"
    );
    assert!(fk_error(&m, &b, Units::Centimetres) < 1e-6);
}

// ---------------------------------------------------------------------------------------------
// Syntax that varies between writers.

/// Lines: 1 HIERARCHY … 16 MOTION, 17 Frames, 18 Frame Time, 19–20 the frames (9 values).
const SMALL: &str = "HIERARCHY
ROOT Hips
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT Chest
  {
    OFFSET 0 10 0
    CHANNELS 3 Zrotation Xrotation Yrotation
    End Site
    {
      OFFSET 0 10 0
    }
  }
}
MOTION
Frames: 2
Frame Time: 0.033333
0 90 0 0 0 0 10 20 30
0 91 1 5 0 0 11 21 31
";

/// SMALL with line `n` (1-based) replaced by `with`.
fn small_with(n: usize, with: &str) -> String {
    SMALL
        .lines()
        .enumerate()
        .map(|(i, l)| if i + 1 == n { with } else { l })
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn braces_case_line_endings_and_spacing_do_not_matter() {
    let base = parse_bvh("small.bvh", SMALL).unwrap();
    let variant = "\u{feff}hierarchy\r\nroot Hips {\r  offset\t0 0 0\n\
         \tchannels 6 XPOSITION yposition Zposition zrotation Xrotation YROTATION\r\n\
         JOINT Chest{ OFFSET 0 10 0 CHANNELS 3\nZrotation Xrotation Yrotation\n\
         End Site{OFFSET 0 10 0}}\r\n}\n\nmotion\r\nframes:2\rFRAME TIME:   0.033333\r\n\
         0\t90 0 0 0 0 10 20 30   \r\n\n   0 91 1 5 0 0 11 21 31";
    let b = parse_bvh("small.bvh", variant).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(b.values, base.values);
    assert_eq!(b.frame_time, base.frame_time);
    let strip = |b: &Bvh| -> Vec<_> {
        b.joints
            .iter()
            .map(|j| (j.name.clone(), j.parent, j.offset, j.channels.clone()))
            .collect()
    };
    assert_eq!(strip(&b), strip(&base));
    assert_eq!(base.joints[2].name, "Chest_end");
    assert_eq!(channel_name(base.joints[0].channels[3]), "Zrotation");
}

#[test]
fn end_site_names_stay_unique() {
    let text = SMALL.replace("JOINT Chest", "JOINT Hips_end").replace(
        "    End Site",
        "    JOINT Hips_end_end\n    {\n      OFFSET 0 1 0\n    }\n    End Site",
    );
    let b = parse_bvh("names.bvh", &text).unwrap_or_else(|e| panic!("{e}"));
    let names: Vec<&str> = b.joints.iter().map(|j| j.name.as_str()).collect();
    assert_eq!(names, ["Hips", "Hips_end", "Hips_end_end", "Hips_end_end2"]);
}

#[test]
fn deep_nesting_does_not_overflow_the_stack() {
    // As deep as the joint limit allows (every joint nested in the last); deeper is refused.
    let t = nested_bvh(walkreach::limits::MAX_BONES + 1);
    let e = parse_bvh("deep.bvh", &nested_bvh(20_000)).unwrap_err();
    assert!(matches!(e.kind, K::TooLarge { .. }), "{e}");
    let depth = walkreach::limits::MAX_BONES + 1;
    let b = parse_bvh("deep.bvh", &t).unwrap();
    let imp = b.import(Units::Metres);
    assert_eq!(imp.skeleton.joint_count(), depth);
    let p = core_positions(&imp);
    assert!(p[0].iter().all(|v| v.is_finite()));
    // Unclosed at that depth: an error, not a crash.
    let cut = t.find("}\n").unwrap();
    let e = parse_bvh("deep.bvh", &t[..cut]).unwrap_err();
    assert!(matches!(e.kind, K::UnclosedBrace { .. }), "{e}");
}

/// A BVH of `depth` joints, each nested in the one before.
fn nested_bvh(depth: usize) -> String {
    let mut t = String::from(
        "HIERARCHY\nROOT j0\n{\nOFFSET 0 0 0\nCHANNELS 3 Zrotation Xrotation Yrotation\n",
    );
    for k in 1..depth {
        t.push_str(&format!(
            "JOINT j{k}\n{{\nOFFSET 0 1 0\nCHANNELS 1 Xrotation\n"
        ));
    }
    t.push_str(&"}\n".repeat(depth));
    let frame = vec!["1"; 3 + depth - 1].join(" ");
    t.push_str(&format!("MOTION\nFrames: 1\nFrame Time: 0.01\n{frame}\n"));
    t
}

// ---------------------------------------------------------------------------------------------
// Errors: the kind and the line.

fn err(text: &str) -> walkreach::ParseError {
    match parse_bvh("bad.bvh", text) {
        Ok(_) => panic!("parsed:\n{text}"),
        Err(e) => {
            assert_eq!(e.file, "bad.bvh");
            e
        }
    }
}

#[test]
fn a_missing_or_extra_value_names_the_frame_and_the_count() {
    let e = err(&small_with(20, "0 91 1 5 0 0 11 21"));
    assert_eq!(e.line, 20);
    assert_eq!(
        e.kind,
        K::FrameValueCount {
            frame: 2,
            found: 8,
            expected: 9
        }
    );
    assert!(e
        .to_string()
        .contains("frame 2 has 8 values, the hierarchy's channels need 9"));
    let e = err(&small_with(19, "0 90 0 0 0 0 10 20 30 40"));
    assert_eq!(e.line, 19);
    assert!(matches!(
        e.kind,
        K::FrameValueCount {
            frame: 1,
            found: 10,
            expected: 9
        }
    ));
}

#[test]
fn a_frames_count_that_disagrees_with_the_lines_is_an_error() {
    let e = err(&small_with(17, "Frames: 3"));
    assert_eq!(
        (e.line, e.kind),
        (
            20,
            K::FrameCountMismatch {
                declared: 3,
                found: 2
            }
        )
    );
    let e = err(&small_with(17, "Frames: 1"));
    assert_eq!(
        (e.line, e.kind),
        (
            20,
            K::FrameCountMismatch {
                declared: 1,
                found: 2
            }
        )
    );
    let e = err(&small_with(17, "Frames: 0"));
    assert_eq!(e.line, 17);
    assert!(matches!(e.kind, K::Expected { .. }));
    let e = err(&small_with(17, "Frames: many"));
    assert!(matches!(e.kind, K::Expected { .. }) && e.line == 17);
}

#[test]
fn absurd_sizes_are_refused_before_reading_on() {
    let e = err(&small_with(17, &format!("Frames: {}", MAX_FRAMES + 1)));
    assert_eq!(e.line, 17);
    assert_eq!(
        e.kind,
        K::TooManyFrames {
            found: MAX_FRAMES + 1,
            max: MAX_FRAMES
        }
    );
    let e = err(&small_with(5, "CHANNELS 7 Xposition"));
    assert!(matches!(e.kind, K::Expected { .. }) && e.line == 5, "{e}");
    let e = err(&small_with(5, "CHANNELS 99999999999999999999999"));
    assert!(matches!(e.kind, K::Expected { .. }) && e.line == 5, "{e}");
}

#[test]
fn non_finite_numbers_are_refused() {
    for (line, with) in [
        (19, "0 90 0 nan 0 0 10 20 30"),
        (19, "0 90 0 0 inf 0 10 20 30"),
        (20, "0 91 1 5 0 0 11 21 1e999"),
        (8, "    OFFSET 0 1e400 0"),
        (4, "  OFFSET NaN 0 0"),
        (12, "      OFFSET 0 10 zero"),
        (18, "Frame Time: nan"),
    ] {
        let e = err(&small_with(line, with));
        assert_eq!(e.line, line, "{with}: {e}");
        assert!(matches!(e.kind, K::NotANumber { .. }), "{with}: {e}");
    }
    let e = err(&small_with(19, "0 90 0 nan 0 0 10 20 30"));
    assert!(e.to_string().contains("Zrotation in frame 1"), "{e}");
}

#[test]
fn zero_or_negative_frame_time_is_refused() {
    for with in ["Frame Time: 0", "Frame Time: -0.033", "Frame Time: 0.00001"] {
        let e = err(&small_with(18, with));
        assert_eq!(e.line, 18, "{with}");
        assert!(matches!(e.kind, K::BadFrameTime { .. }), "{with}: {e}");
    }
    let e = err(&small_with(18, "0 90 0 0 0 0 10 20 30"));
    assert!(matches!(e.kind, K::Expected { .. }) && e.line == 18, "{e}");
}

#[test]
fn duplicate_joint_names_are_refused() {
    let e = err(&small_with(6, "  JOINT Hips"));
    assert_eq!(
        (e.line, e.kind),
        (
            6,
            K::DuplicateJoint {
                name: "Hips".into()
            }
        )
    );
}

#[test]
fn unclosed_braces_name_the_joint_and_its_line() {
    // Chest's '}' is gone: the next '}' closes Chest, and MOTION arrives inside Hips.
    let e = err(&small_with(14, ""));
    assert_eq!(
        (e.line, e.kind),
        (
            16,
            K::UnclosedBrace {
                joint: "Hips".into(),
                opened: 2
            }
        )
    );
    // Cut inside the End Site: found at the last line.
    let cut: String = SMALL.lines().take(12).collect::<Vec<_>>().join("\n");
    let e = err(&cut);
    assert_eq!(
        (e.line, e.kind),
        (
            12,
            K::UnclosedBrace {
                joint: "Chest_end".into(),
                opened: 10
            }
        )
    );
    // A stray '}' after the root closes.
    let e = err(&small_with(16, "}"));
    assert!(matches!(e.kind, K::Expected { .. }) && e.line == 16, "{e}");
}

#[test]
fn a_missing_motion_section_is_refused() {
    let cut: String = SMALL.lines().take(15).collect::<Vec<_>>().join("\n");
    let e = err(&cut);
    assert_eq!(
        (e.line, e.kind),
        (
            15,
            K::MissingSection {
                name: "MOTION".into()
            }
        )
    );
    // MOTION without its Frames / Frame Time lines.
    let cut: String = SMALL.lines().take(16).collect::<Vec<_>>().join("\n");
    let e = err(&cut);
    assert!(matches!(e.kind, K::Expected { .. }) && e.line == 16, "{e}");
}

#[test]
fn other_structural_errors_have_their_kinds_and_lines() {
    assert_eq!(err("").kind, K::Empty);
    assert_eq!(err(" \r\n\t\n").kind, K::Empty);
    let e = err("HIERARCHY\n\nROOT\n{");
    assert!(matches!(e.kind, K::Expected { .. }) && e.line == 3, "{e}");
    let e = err(&small_with(1, "HEIRARCHY"));
    assert!(matches!(e.kind, K::Expected { .. }) && e.line == 1, "{e}");
    let e = err(&small_with(
        9,
        "    CHANNELS 3 Zrotation Wrotation Yrotation",
    ));
    assert_eq!(
        (e.line, e.kind),
        (
            9,
            K::UnknownChannel {
                name: "Wrotation".into()
            }
        )
    );
    let e = err(&small_with(
        9,
        "    CHANNELS 3 Zrotation Zrotation Yrotation",
    ));
    assert!(matches!(e.kind, K::Expected { .. }) && e.line == 9, "{e}");
    // No OFFSET in Chest: reported at its closing brace.
    let e = err(&small_with(8, ""));
    assert!(matches!(e.kind, K::Expected { .. }) && e.line == 14, "{e}");
    // CHANNELS inside an End Site.
    let e = err(&small_with(12, "      CHANNELS 1 Xrotation"));
    assert!(matches!(e.kind, K::Expected { .. }) && e.line == 12, "{e}");
    // A second ROOT.
    let two = SMALL.replacen("MOTION", "ROOT Other\n{\n}\nMOTION", 1);
    let e = err(&two);
    assert!(matches!(e.kind, K::Expected { .. }) && e.line == 16, "{e}");
    // Garbage in the body.
    let e = err(&small_with(7, "  (("));
    assert!(matches!(e.kind, K::Expected { .. }) && e.line == 7, "{e}");
}

// ---------------------------------------------------------------------------------------------
// Hostile input.

fn line_count(text: &str) -> usize {
    let t = text.strip_prefix('\u{feff}').unwrap_or(text);
    t.replace("\r\n", "\n")
        .replace('\r', "\n")
        .lines()
        .count()
        .max(1)
}

/// Parses and, when that succeeds, imports under the guessed unit; no panic either way, and an
/// error's line is inside the file.
fn survive(text: &str) -> Result<(), TestCaseError> {
    match parse_bvh("fuzz.bvh", text) {
        Ok(b) => {
            let (units, _) = Units::guess(&b);
            let imp = b.import(units);
            prop_assert_eq!(imp.motion.channels, imp.skeleton.channel_count());
            let _ = motion_poses(&imp.skeleton, &imp.motion);
        }
        Err(e) => {
            let n = line_count(text);
            prop_assert!(
                e.line >= 1 && e.line <= n,
                "line {} of {}: {}",
                e.line,
                n,
                e
            );
        }
    }
    Ok(())
}

fn junk() -> impl Strategy<Value = String> {
    prop_oneof![
        "[ -~]{0,20}",
        Just("nan".to_string()),
        Just("1e999".to_string()),
        Just("-1e300 1e300 1e300".to_string()),
        Just("{".to_string()),
        Just("}".to_string()),
        Just("End Site".to_string()),
        Just("JOINT x".to_string()),
        Just("CHANNELS 6 Xposition".to_string()),
        Just("MOTION".to_string()),
        Just("Frames: 999999999999999999999".to_string()),
        Just("Frame Time: 0".to_string()),
        Just("\r".to_string()),
    ]
}

fn token() -> impl Strategy<Value = &'static str> {
    prop::sample::select(vec![
        "HIERARCHY",
        "ROOT",
        "JOINT",
        "End",
        "Site",
        "{",
        "}",
        "OFFSET",
        "CHANNELS",
        "0",
        "1",
        "3",
        "6",
        "-1e300",
        "Xposition",
        "Zrotation",
        "yrotation",
        "MOTION",
        "Frames:",
        "Frame Time:",
        "0.01",
        "\n",
        "\r",
        "\r\n",
        "a",
        "b",
    ])
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    #[test]
    fn arbitrary_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..600)) {
        survive(&String::from_utf8_lossy(&bytes))?;
    }

    #[test]
    fn token_soup_never_panics(toks in proptest::collection::vec(token(), 0..120)) {
        survive(&toks.join(" "))?;
        survive(&format!("HIERARCHY\nROOT r\n{{\n{}", toks.join(" ")))?;
    }

    #[test]
    fn mutated_fixtures_never_panic(
        which in 0usize..4,
        ops in proptest::collection::vec((any::<u8>(), any::<usize>(), junk()), 1..6),
    ) {
        let text = match which {
            0 => read_fixture("cmu_style.bvh"),
            1 => read_fixture("mixamo_style.bvh"),
            2 => read_fixture("lafan1_style.bvh"),
            _ => SMALL.to_string(),
        };
        survive(&mutate(&text, &ops))?;
    }
}
