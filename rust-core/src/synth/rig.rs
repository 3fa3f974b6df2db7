//! The "walker" skeleton: CMU's bone names, hierarchy and degrees of freedom, with
//! proportions of our own (an adult about 1.75 m tall), built as ASF text and read back with
//! [`parse_asf`] so the skeleton is exactly what the written file says.
//!
//! Rest pose as in CMU: legs straight down, arms out sideways in a T with the palms down,
//! facing +z with +x to the left. Most bones use `axis 0 0 0` (their dofs rotate about the
//! world axes of that rest pose: rx bends the legs and spine forward and back, rz sideways,
//! ry twists). The forearm, wrist, hand and finger bones point sideways in the T, so their
//! axes are turned to make `radius rx` the elbow hinge (+ flexes), `wrist ry` the forearm
//! twist and `hand rx` / `fingers rx` the palm-ward flexion, matching what those dofs mean
//! in CMU files.

use crate::asf::{parse_asf, write_asf};
use crate::skeleton::Skeleton;
use glam::DVec3;
use std::fmt::Write;

/// ASF `length` multiplier, as in CMU: a file length unit is 0.0254 / 0.45 m.
pub(crate) const LENGTH_MULTIPLIER: f64 = 0.45;
pub(crate) const SKELETON_NAME: &str = "walker";
pub(crate) const SKELETON_FILE: &str = "walker.asf";

/// Height of the sole points (heel, ball, toe tip joint centres) above the floor when the
/// foot is flat: joint centres sit inside the foot, not on its underside.
pub(crate) const SOLE_HEIGHT: f64 = 0.02;

struct BoneSpec {
    name: &'static str,
    /// Rest offset from the parent's end point, metres (direction × length).
    offset: [f64; 3],
    axis: [f64; 3],
    /// (dof, lo°, hi°).
    dofs: &'static [(&'static str, f64, f64)],
}

const fn b(
    name: &'static str,
    offset: [f64; 3],
    axis: [f64; 3],
    dofs: &'static [(&'static str, f64, f64)],
) -> BoneSpec {
    BoneSpec {
        name,
        offset,
        axis,
        dofs,
    }
}

const NO_AXIS: [f64; 3] = [0.0, 0.0, 0.0];
const SPINE: &[(&str, f64, f64)] = &[
    ("rx", -25.0, 45.0),
    ("ry", -35.0, 35.0),
    ("rz", -30.0, 30.0),
];
const NECK: &[(&str, f64, f64)] = &[
    ("rx", -40.0, 50.0),
    ("ry", -50.0, 50.0),
    ("rz", -35.0, 35.0),
];
const TIBIA: &[(&str, f64, f64)] = &[("rx", -5.0, 150.0)];
const FOOT: &[(&str, f64, f64)] = &[("rx", -45.0, 60.0), ("rz", -35.0, 35.0)];
const TOES: &[(&str, f64, f64)] = &[("rx", -75.0, 35.0)];
const RADIUS: &[(&str, f64, f64)] = &[("rx", -5.0, 150.0)];
const WRIST: &[(&str, f64, f64)] = &[("ry", -90.0, 90.0)];
const HAND: &[(&str, f64, f64)] = &[("rx", -70.0, 80.0), ("rz", -40.0, 40.0)];
const FINGERS: &[(&str, f64, f64)] = &[("rx", -10.0, 90.0)];
const THUMB: &[(&str, f64, f64)] = &[("rx", -45.0, 45.0), ("rz", -45.0, 45.0)];

/// Bones in CMU's order (ids 1…30). Left is +x.
const BONES: &[BoneSpec] = &[
    b("lhipjoint", [0.088, -0.060, 0.0], NO_AXIS, &[]),
    b(
        "lfemur",
        [0.0, -0.425, 0.0],
        NO_AXIS,
        &[
            ("rx", -130.0, 40.0),
            ("ry", -60.0, 60.0),
            ("rz", -40.0, 50.0),
        ],
    ),
    b("ltibia", [0.0, -0.420, 0.0], NO_AXIS, TIBIA),
    b("lfoot", [0.0, -0.055, 0.135], NO_AXIS, FOOT),
    b("ltoes", [0.0, 0.0, 0.055], NO_AXIS, TOES),
    b("rhipjoint", [-0.088, -0.060, 0.0], NO_AXIS, &[]),
    b(
        "rfemur",
        [0.0, -0.425, 0.0],
        NO_AXIS,
        &[
            ("rx", -130.0, 40.0),
            ("ry", -60.0, 60.0),
            ("rz", -50.0, 40.0),
        ],
    ),
    b("rtibia", [0.0, -0.420, 0.0], NO_AXIS, TIBIA),
    b("rfoot", [0.0, -0.055, 0.135], NO_AXIS, FOOT),
    b("rtoes", [0.0, 0.0, 0.055], NO_AXIS, TOES),
    b("lowerback", [0.0, 0.150, -0.015], NO_AXIS, SPINE),
    b("upperback", [0.0, 0.160, 0.0], NO_AXIS, SPINE),
    b("thorax", [0.0, 0.170, 0.015], NO_AXIS, SPINE),
    b("lowerneck", [0.0, 0.075, 0.020], NO_AXIS, NECK),
    b("upperneck", [0.0, 0.075, 0.008], NO_AXIS, NECK),
    b("head", [0.0, 0.130, 0.0], NO_AXIS, NECK),
    b(
        "lclavicle",
        [0.170, -0.025, -0.010],
        NO_AXIS,
        &[("ry", -25.0, 25.0), ("rz", -15.0, 30.0)],
    ),
    b(
        "lhumerus",
        [0.295, 0.0, 0.0],
        NO_AXIS,
        &[
            ("rx", -90.0, 90.0),
            ("ry", -90.0, 90.0),
            ("rz", -110.0, 60.0),
        ],
    ),
    b("lradius", [0.245, 0.0, 0.0], [0.0, 0.0, -90.0], RADIUS),
    b("lwrist", [0.035, 0.0, 0.0], [0.0, 0.0, -90.0], WRIST),
    b("lhand", [0.075, 0.0, 0.0], [0.0, 90.0, 0.0], HAND),
    b("lfingers", [0.060, 0.0, 0.0], [0.0, 90.0, 0.0], FINGERS),
    b("lthumb", [0.028, 0.0, 0.028], NO_AXIS, THUMB),
    b(
        "rclavicle",
        [-0.170, -0.025, -0.010],
        NO_AXIS,
        &[("ry", -25.0, 25.0), ("rz", -30.0, 15.0)],
    ),
    b(
        "rhumerus",
        [-0.295, 0.0, 0.0],
        NO_AXIS,
        &[
            ("rx", -90.0, 90.0),
            ("ry", -90.0, 90.0),
            ("rz", -60.0, 110.0),
        ],
    ),
    b("rradius", [-0.245, 0.0, 0.0], [0.0, 0.0, 90.0], RADIUS),
    b("rwrist", [-0.035, 0.0, 0.0], [0.0, 0.0, 90.0], WRIST),
    b("rhand", [-0.075, 0.0, 0.0], [0.0, -90.0, 0.0], HAND),
    b("rfingers", [-0.060, 0.0, 0.0], [0.0, -90.0, 0.0], FINGERS),
    b("rthumb", [-0.028, 0.0, 0.028], NO_AXIS, THUMB),
];

/// CMU's hierarchy.
const HIERARCHY: &[&str] = &[
    "root lhipjoint rhipjoint lowerback",
    "lhipjoint lfemur",
    "lfemur ltibia",
    "ltibia lfoot",
    "lfoot ltoes",
    "rhipjoint rfemur",
    "rfemur rtibia",
    "rtibia rfoot",
    "rfoot rtoes",
    "lowerback upperback",
    "upperback thorax",
    "thorax lowerneck lclavicle rclavicle",
    "lowerneck upperneck",
    "upperneck head",
    "lclavicle lhumerus",
    "lhumerus lradius",
    "lradius lwrist",
    "lwrist lhand lthumb",
    "lhand lfingers",
    "rclavicle rhumerus",
    "rhumerus rradius",
    "rradius rwrist",
    "rwrist rhand rthumb",
    "rhand rfingers",
];

/// The ASF text of the walker skeleton (before normalisation by a write/read round trip).
fn asf_text() -> String {
    let to_file = LENGTH_MULTIPLIER / crate::skeleton::METRES_PER_INCH;
    let mut o = String::new();
    let _ = writeln!(o, ":version 1.10\n:name {SKELETON_NAME}\n:units\n  mass 1.0\n  length {LENGTH_MULTIPLIER}\n  angle deg");
    let _ = writeln!(
        o,
        ":documentation\n  walkreach synthetic walker: CMU bone names and dofs, proportions of an adult about 1.75 m tall"
    );
    let _ = writeln!(
        o,
        ":root\n  order TX TY TZ RX RY RZ\n  axis XYZ\n  position 0 0 0\n  orientation 0 0 0"
    );
    let _ = writeln!(o, ":bonedata");
    for (i, bone) in BONES.iter().enumerate() {
        let v = DVec3::from_array(bone.offset);
        let d = v.normalize();
        let _ = writeln!(o, "  begin\n    id {}\n    name {}", i + 1, bone.name);
        let _ = writeln!(o, "    direction {} {} {}", d.x, d.y, d.z);
        let _ = writeln!(o, "    length {}", v.length() * to_file);
        let a = bone.axis;
        let _ = writeln!(o, "    axis {} {} {} XYZ", a[0], a[1], a[2]);
        if !bone.dofs.is_empty() {
            let names: Vec<&str> = bone.dofs.iter().map(|d| d.0).collect();
            let _ = writeln!(o, "    dof {}", names.join(" "));
            for (k, (_, lo, hi)) in bone.dofs.iter().enumerate() {
                let head = if k == 0 { "    limits" } else { "          " };
                let _ = writeln!(o, "{head} ({lo} {hi})");
            }
        }
        let _ = writeln!(o, "  end");
    }
    let _ = writeln!(o, ":hierarchy\n  begin");
    for line in HIERARCHY {
        let _ = writeln!(o, "    {line}");
    }
    let _ = writeln!(o, "  end");
    o
}

/// The walker skeleton. Read back through `write_asf → parse_asf` until it is a fixed point
/// (unit conversions and re-normalised directions settle within a pass or two), so writing
/// it and parsing the file gives exactly this skeleton.
pub(crate) fn walker() -> Skeleton {
    let mut s = parse_asf(SKELETON_FILE, &asf_text()).expect("the walker ASF parses");
    for _ in 0..8 {
        let next = parse_asf(SKELETON_FILE, &write_asf(&s)).expect("write_asf output parses");
        if next == s {
            break;
        }
        s = next;
    }
    s
}

/// Joint and channel indices and the leg and foot geometry the gait model needs.
#[derive(Debug, Clone)]
pub(crate) struct Rig {
    pub skeleton: Skeleton,
    pub offsets: Vec<usize>,
    /// Per side (0 = left, 1 = right): the bone indices of hipjoint, femur, tibia, foot, toes.
    pub leg: [[usize; 5]; 2],
    /// Per side: clavicle, humerus, radius, wrist, hand, fingers, thumb.
    pub arm: [[usize; 7]; 2],
    /// lowerback, upperback, thorax, lowerneck, upperneck, head.
    pub spine: [usize; 6],
    pub thigh: f64,
    pub shank: f64,
    /// Per side: hip joint centre in the root frame.
    pub hip: [DVec3; 2],
    pub foot: FootGeometry,
}

/// The foot as a rigid body in its rest frame, relative to the ankle (tibia end).
#[derive(Debug, Clone, Copy)]
pub(crate) struct FootGeometry {
    /// Ankle → ball (the foot bone).
    pub ball: DVec3,
    /// Ball → toe tip (the toes bone).
    pub toe: DVec3,
    /// Ankle → heel contact point (not a joint; the heel pad at sole height).
    pub heel: DVec3,
    /// Ankle height above the floor with the foot flat.
    pub ankle_height: f64,
}

impl Rig {
    pub(crate) fn new() -> Rig {
        let skeleton = walker();
        let bi = |n: &str| {
            skeleton
                .bone_index(n)
                .unwrap_or_else(|| panic!("walker has {n}"))
        };
        let side = |p: &str| {
            [
                bi(&format!("{p}hipjoint")),
                bi(&format!("{p}femur")),
                bi(&format!("{p}tibia")),
                bi(&format!("{p}foot")),
                bi(&format!("{p}toes")),
            ]
        };
        let arm = |p: &str| {
            [
                bi(&format!("{p}clavicle")),
                bi(&format!("{p}humerus")),
                bi(&format!("{p}radius")),
                bi(&format!("{p}wrist")),
                bi(&format!("{p}hand")),
                bi(&format!("{p}fingers")),
                bi(&format!("{p}thumb")),
            ]
        };
        let leg = [side("l"), side("r")];
        let spine = [
            bi("lowerback"),
            bi("upperback"),
            bi("thorax"),
            bi("lowerneck"),
            bi("upperneck"),
            bi("head"),
        ];
        let vec_of = |b: usize| skeleton.bones[b].direction * skeleton.bones[b].length;
        let hip = [vec_of(leg[0][0]), vec_of(leg[1][0])];
        let ball = vec_of(leg[0][3]);
        let toe = vec_of(leg[0][4]);
        let ankle_height = SOLE_HEIGHT - ball.y;
        // The heel pad: at sole height, as far behind the ankle as the ankle is above the sole.
        let heel = DVec3::new(0.0, -(ankle_height - SOLE_HEIGHT), -0.055);
        let thigh = skeleton.bones[leg[0][1]].length;
        let shank = skeleton.bones[leg[0][2]].length;
        Rig {
            offsets: skeleton.channel_offsets(),
            arm: [arm("l"), arm("r")],
            leg,
            spine,
            thigh,
            shank,
            hip,
            foot: FootGeometry {
                ball,
                toe,
                heel,
                ankle_height,
            },
            skeleton,
        }
    }
}
