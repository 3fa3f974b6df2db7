//! Hostile input found by fuzzing (issue 14 §3), kept as named files in `tests/data/hostile/`
//! and as generated files too large to keep: each class refused in words naming the limit and
//! the line, or read to finite values, never a panic, an overflow, a hang or a huge allocation.

mod common;
use common::*;
use walkreach::error::CLIP_CHARS;
use walkreach::limits::{MAX_BONES, MAX_FRAMES, MAX_POSE_CELLS};
use walkreach::{fk, parse_amc, parse_asf, parse_bvh, ParseErrorKind as K};

fn hostile(name: &str) -> String {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/hostile")
        .join(name);
    std::fs::read_to_string(p).unwrap()
}

fn tiny() -> walkreach::Skeleton {
    parse_asf("tiny.asf", TINY_ASF).unwrap()
}

/// `text` with the first value of its 1-based line `line` set to `value` (a BVH frame's root
/// Xposition).
fn first_value_set(text: &str, line: usize, value: &str) -> String {
    text.lines()
        .enumerate()
        .map(|(i, l)| match l.split_once(' ') {
            Some((_, rest)) if i + 1 == line => format!("{value} {rest}"),
            _ => l.to_string(),
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// The 1-based line of the first line of `text` that starts (trimmed) with `start`.
fn line_starting(text: &str, start: &str) -> usize {
    text.lines()
        .position(|l| l.trim_start().starts_with(start))
        .unwrap()
        + 1
}

#[test]
fn frame_numbers_that_overflow_when_counted_on_are_refused() {
    // Overflow checks are on in `cargo test`: adding 1 to the largest i64 panicked here.
    let text = hostile("frame_number_overflow.amc");
    let e = parse_amc("o.amc", &text, &tiny(), 120.0).unwrap_err();
    assert_eq!(e.line, line_starting(&text, "-9223372036854775808"), "{e}");
    assert!(
        e.to_string().contains("no frame after the largest number"),
        "{e}"
    );
}

#[test]
fn a_length_unit_that_makes_lengths_vanish_or_overflow_is_refused() {
    let text = hostile("tiny_length_unit.asf");
    let e = parse_asf("u.asf", &text).unwrap_err();
    assert_eq!(e.line, line_starting(&text, "length 1e-300"), "{e}");
    assert!(e.to_string().contains("between 1e-6 and 1e6"), "{e}");
}

#[test]
fn a_bone_longer_than_the_limit_is_refused_naming_it() {
    let text = hostile("huge_bone_length.asf");
    let e = parse_asf("b.asf", &text).unwrap_err();
    assert!(
        matches!(&e.kind, K::TooLarge { what, .. } if what == "bone 'thigh'"),
        "{e}"
    );
    assert!(e.to_string().contains("1000 m a bone"), "{e}");
}

#[test]
fn a_direction_whose_length_overflows_keeps_its_bone() {
    // |(1e200, 1e199, 0)| overflows f64; the bone must still point along it with its length.
    let s = parse_asf("d.asf", &hostile("huge_direction.asf")).unwrap();
    let hip = &s.bones[0];
    let want = glam::DVec3::new(1.0, 0.1, 0.0).normalize();
    assert!(hip.direction.distance(want) < 1e-12, "{:?}", hip.direction);
    let m = parse_amc("t.amc", TINY_AMC, &s, 120.0).unwrap();
    let p = fk::forward(&s, &fk::local_poses(&s, &m));
    assert!(p.positions.iter().all(|v| v.is_finite()));
    // The hip's end is 3 inches from the root, as its length says.
    let d = p.position(0, 1).distance(p.position(0, 0));
    assert!((d - 3.0 * 0.0254).abs() < 1e-6, "{d}");
}

#[test]
fn a_root_translation_past_the_limit_is_refused() {
    // Finite in f64, infinite once written into the f32 poses.
    let text = hostile("huge_root_translation.amc");
    let e = parse_amc("r.amc", &text, &tiny(), 120.0).unwrap_err();
    assert_eq!(e.line, line_starting(&text, "root 1e300"), "{e}");
    assert!(matches!(e.kind, K::TooLarge { .. }), "{e}");
}

#[test]
fn units_hold_for_the_whole_file_wherever_they_stand() {
    // `:units` after `:root` once changed nothing for the root (its position and orientation
    // were converted with the defaults); the two files are the same skeleton.
    let after = parse_asf("a.asf", &hostile("units_after_root.asf")).unwrap();
    let before = parse_asf("a.asf", &hostile("units_before_root.asf")).unwrap();
    assert_eq!(after.root, before.root);
    assert_eq!(after.bones, before.bones);
    // Length 2: metres = value / 2 × 0.0254; angle rad: the orientation is 0.5 rad.
    assert!((before.root.position.y - 2.0 / 2.0 * 0.0254).abs() < 1e-15);
    let (axis, angle) = before.root.axis_rotation.to_axis_angle();
    assert!((angle - 0.5).abs() < 1e-12 && (axis.x - 1.0).abs() < 1e-12);
}

/// A chain of `n` bones, root → b0 → b1 → …, none with dofs; `cycle` closes the last onto b0.
fn chain_asf(n: usize, cycle: bool) -> String {
    let mut t = String::from(":units\n  length 1\n  angle deg\n:root\n  order TX TY TZ RX RY RZ\n  axis XYZ\n  position 0 0 0\n  orientation 0 0 0\n:bonedata\n");
    for k in 0..n {
        t += &format!("  begin\n    name b{k}\n    direction 0 1 0\n    length 1\n    axis 0 0 0 XYZ\n  end\n");
    }
    t += ":hierarchy\n  begin\n";
    t += if cycle { "    root\n" } else { "    root b0\n" };
    for k in 1..n {
        t += &format!("    b{} b{k}\n", k - 1);
    }
    if cycle {
        t += &format!("    b{} b0\n", n - 1);
    }
    t += "  end\n";
    t
}

#[test]
fn a_skeleton_past_the_bone_limit_is_refused_where_it_passes_it() {
    // 100,000 chained bones (5.6 MB) once took the cycle check quadratic time; now the bone
    // past the limit is refused at its own line, before the rest is read.
    let text = chain_asf(100_000, false);
    let e = parse_asf("c.asf", &text).unwrap_err();
    assert!(matches!(e.kind, K::TooLarge { .. }), "{e}");
    assert_eq!(e.line, 10 + 6 * MAX_BONES, "{e}");
    assert!(e.to_string().contains(&format!("{MAX_BONES} bones")), "{e}");
    // At the limit, a chain reads; closed on itself, the cycle is named, shortened.
    assert_eq!(
        parse_asf("c.asf", &chain_asf(MAX_BONES, false))
            .unwrap()
            .bones
            .len(),
        MAX_BONES
    );
    let e = parse_asf("c.asf", &chain_asf(MAX_BONES, true)).unwrap_err();
    let K::Cycle { path } = &e.kind else {
        panic!("{e}")
    };
    assert!(
        path.contains(&format!("({MAX_BONES} bones)")) && path.len() < 200,
        "{path}"
    );
}

#[test]
fn a_clip_past_the_pose_limit_is_refused_before_it_is_read_in_full() {
    // Bones without dofs cost an AMC nothing but a frame number a frame, and FK frames × joints
    // cells: 1,000 such bones and a few thousand frames asked for gigabytes.
    let s = parse_asf("c.asf", &chain_asf(1000, false)).unwrap();
    let frames = MAX_POSE_CELLS / s.joint_count() + 10;
    let mut text = String::from(":FULLY-SPECIFIED\n:DEGREES\n");
    for f in 1..=frames {
        text += &format!("{f}\nroot 0 0 0 0 0 0\n");
    }
    let e = parse_amc("c.amc", &text, &s, 120.0).unwrap_err();
    assert!(matches!(e.kind, K::TooLarge { .. }), "{e}");
    let limit = MAX_POSE_CELLS / s.joint_count();
    assert_eq!(e.line, 3 + 2 * limit, "{e}");
    assert!(
        e.to_string()
            .contains(&format!("{limit} frames of this skeleton")),
        "{e}"
    );
    // The same in BVH: the Frames: line already says too much.
    let mut bvh = String::from("HIERARCHY\nROOT r\n{\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n");
    for k in 0..999 {
        bvh += &format!("  JOINT j{k}\n  {{\n    OFFSET 0 1 0\n    CHANNELS 0\n");
    }
    bvh += "    End Site\n    {\n      OFFSET 0 1 0\n    }\n";
    for _ in 0..999 {
        bvh += "  }\n";
    }
    bvh += &format!("}}\nMOTION\nFrames: {frames}\nFrame Time: 0.01\n");
    let e = parse_bvh("c.bvh", &bvh).unwrap_err();
    assert!(matches!(e.kind, K::TooLarge { .. }), "{e}");
    assert_eq!(e.line, line_starting(&bvh, "Frames:"), "{e}");
    // And past MAX_FRAMES on a small skeleton, in words.
    let e = parse_bvh(
        "f.bvh",
        &format!(
            "HIERARCHY\nROOT r\n{{\n  OFFSET 0 0 0\n  CHANNELS 3 Xposition Yposition Zposition\n  End Site\n  {{\n    OFFSET 0 1 0\n  }}\n}}\nMOTION\nFrames: {}\nFrame Time: 0.01\n",
            MAX_FRAMES + 1
        ),
    )
    .unwrap_err();
    assert!(e.to_string().contains(&MAX_FRAMES.to_string()), "{e}");
}

#[test]
fn a_bvh_skeleton_past_the_joint_limit_is_refused() {
    let mut bvh = String::from(
        "HIERARCHY\nROOT r\n{\n  OFFSET 0 0 0\n  CHANNELS 3 Zrotation Xrotation Yrotation\n",
    );
    for k in 0..5000 {
        bvh += &format!(
            "  JOINT j{k}\n  {{\n    OFFSET 0 1 0\n    CHANNELS 3 Zrotation Xrotation Yrotation\n"
        );
    }
    let e = parse_bvh("j.bvh", &bvh).unwrap_err();
    assert!(matches!(e.kind, K::TooLarge { .. }), "{e}");
    assert_eq!(e.line, 6 + 4 * MAX_BONES, "{e}");
}

#[test]
fn bvh_coordinates_past_the_limit_are_refused() {
    let text = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/bvh/cmu_style.bvh"),
    )
    .unwrap();
    let offset = text.replacen("OFFSET 0.000000", "OFFSET 3e300", 1);
    let e = parse_bvh("o.bvh", &offset).unwrap_err();
    assert!(matches!(e.kind, K::TooLarge { .. }), "{e}");
    // A root position in the first frame.
    let frame = line_starting(&text, "Frame Time") + 1;
    let e = parse_bvh("p.bvh", &first_value_set(&text, frame, "1e300")).unwrap_err();
    assert_eq!(e.line, frame, "{e}");
    assert!(matches!(e.kind, K::TooLarge { .. }), "{e}");
}

#[test]
fn error_messages_do_not_repeat_a_huge_token() {
    let token = "x".repeat(1 << 20);
    let s = tiny();
    let cases = [
        parse_asf("t.asf", &TINY_ASF.replace(":documentation", &token)).unwrap_err(),
        parse_asf(
            "t.asf",
            &TINY_ASF.replace("length 10", &format!("length {token}")),
        )
        .unwrap_err(),
        parse_amc(
            "t.amc",
            &TINY_AMC.replace("shin 0", &format!("{token} 0")),
            &s,
            120.0,
        )
        .unwrap_err(),
        parse_amc(
            "t.amc",
            &TINY_AMC.replace("shin 0", &format!("shin {token}")),
            &s,
            120.0,
        )
        .unwrap_err(),
        parse_bvh("t.bvh", &format!("HIERARCHY\nROOT {token}\n")).unwrap_err(),
        parse_asf(
            "t.asf",
            &TINY_ASF.replace("name thigh", &format!("name {token}")),
        )
        .unwrap_err(),
    ];
    for e in cases {
        let m = e.to_string();
        assert!(
            m.len() < 3 * CLIP_CHARS + 200,
            "{} bytes: {}",
            m.len(),
            &m[..200]
        );
        assert!(
            m.contains("bytes)") || m.contains("1048576 characters long"),
            "{m}"
        );
    }
}

#[test]
fn every_reader_refuses_a_file_past_the_size_limit_at_its_first_line() {
    let text = " ".repeat(walkreach::limits::MAX_FILE_BYTES + 1);
    let s = tiny();
    for e in [
        parse_asf("big.asf", &text).unwrap_err(),
        parse_amc("big.amc", &text, &s, 120.0).unwrap_err(),
        parse_bvh("big.bvh", &text).unwrap_err(),
    ] {
        assert_eq!(e.line, 1);
        assert_eq!(
            e.to_string(),
            format!(
                "{}, line 1: the file is 256.0 MiB (268435457 bytes); walkreach reads at most \
                 256.0 MiB (268435456 bytes)",
                e.file
            )
        );
    }
}

#[test]
fn a_capture_rate_that_resampling_would_multiply_is_refused() {
    // A short clip at a tiny rate grew by the ratio to the working rate: 100 frames at 0.0001
    // fps were 30 M frames at 30 fps.
    let s = tiny();
    let slow = format!("# fps: 0.0001\n{TINY_AMC}");
    let e = parse_amc("slow.amc", &slow, &s, 120.0).unwrap_err();
    assert!(e.to_string().contains("between 1 and 10000 fps"), "{e}");
    assert!(parse_amc("slow.amc", TINY_AMC, &s, 0.5).is_err());
    let bvh = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/bvh/cmu_style.bvh"),
    )
    .unwrap();
    let at = bvh.find("Frame Time:").unwrap();
    let end = at + bvh[at..].find('\n').unwrap();
    let e = parse_bvh(
        "slow.bvh",
        &format!("{}Frame Time: 100{}", &bvh[..at], &bvh[end..]),
    )
    .unwrap_err();
    assert!(matches!(e.kind, K::BadFrameTime { .. }), "{e}");
    // At the lowest rate, a clip whose poses at the working rate would pass the limit is
    // refused by the graph build, naming it, before it is resampled.
    let frames = MAX_POSE_CELLS / (30 * s.joint_count()) + 10;
    let m = walkreach::Motion {
        name: "long".into(),
        file: "long.amc".into(),
        fps: 1.0,
        frames,
        channels: s.channel_count(),
        values: vec![0.0; frames * s.channel_count()],
    };
    let e = walkreach::graph::analyse(
        &[(&s, &m)],
        &walkreach::graph::GraphParams::default(),
        &mut walkreach::graph::Silent,
    )
    .unwrap_err();
    assert!(e.to_string().contains("clip 'long' at 1 fps"), "{e}");
}

#[test]
fn json_arrays_are_held_to_their_limits_while_they_are_read() {
    use walkreach::limits::MAX_PATH_POINTS;
    use walkreach::scene::{Scene, MAX_TASKS};
    // A path file one point past the limit: refused where the point past it stands.
    let points = |n: usize| vec!["[0.5, 1.5]"; n].join(",\n");
    let text = format!("{{\"points\": [\n{}\n]}}", points(MAX_PATH_POINTS + 1));
    let err = walkreach::plan::parse_path_file(&text)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains(&format!("more than {MAX_PATH_POINTS} items")),
        "{err}"
    );
    // JSON's position: where the reader stands once the item past the limit is read (its
    // line, or the next when the item ends it).
    let line: usize = err
        .split("line ")
        .nth(1)
        .and_then(|r| r.split(' ').next())
        .unwrap()
        .parse()
        .unwrap();
    assert!(
        (MAX_PATH_POINTS + 2..=MAX_PATH_POINTS + 3).contains(&line),
        "{err}"
    );
    // At the limit it reads.
    let text = format!("{{\"points\": [\n{}\n]}}", points(MAX_PATH_POINTS));
    assert_eq!(
        walkreach::plan::parse_path_file(&text).unwrap().len(),
        MAX_PATH_POINTS
    );
    // A scene's walk path, and its task list.
    let walk = format!(
        "{{\"format\": \"walkreach scene\", \"version\": 2, \"tasks\": [{{\"walk\": {{\"path\": [\n{}\n]}}}}]}}",
        points(MAX_PATH_POINTS + 1)
    );
    let err = Scene::read("w.walkreach.json", &walk)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains(&format!("more than {MAX_PATH_POINTS} items")),
        "{err}"
    );
    let reach = walk.replace(
        "{\"walk\": {\"path\"",
        "{\"reach\": {\"target\": [1, 1, 1], \"path\"",
    );
    let err = Scene::read("r.walkreach.json", &reach)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains(&format!("more than {MAX_PATH_POINTS} items")),
        "{err}"
    );
    let stand = "{\"stand\": {\"seconds\": 1}}";
    let many = format!(
        "{{\"format\": \"walkreach scene\", \"version\": 2, \"tasks\": [\n{}\n]}}",
        vec![stand; 10 * MAX_TASKS + 1].join(",\n")
    );
    let err = Scene::read("m.walkreach.json", &many)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains(&format!("more than {} items", 10 * MAX_TASKS)),
        "{err}"
    );
    // Past the exact task limit but under the reading bound: the worded limit.
    let some = many.replacen(&format!(",\n{stand}"), "", 10 * MAX_TASKS - MAX_TASKS - 1);
    let err = Scene::read("s.walkreach.json", &some)
        .unwrap_err()
        .to_string();
    assert!(err.contains(&format!("at most {MAX_TASKS}")), "{err}");
}

#[test]
fn bvh_lengths_are_held_to_the_core_limits_once_their_unit_is_chosen() {
    use walkreach::bvh::{read_library, Units};
    let text = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/bvh/cmu_style.bvh"),
    )
    .unwrap();
    // 5,000 in the file's unit: 50 m a bone in cm, 5 km in metres.
    let offset = text.replacen("OFFSET 0.000000", "OFFSET 5000", 1);
    let offset_line = text
        .lines()
        .position(|l| l.contains("OFFSET 0.000000"))
        .unwrap()
        + 1;
    assert!(read_library(&[("o.bvh", &offset)], Some(Units::Centimetres)).is_ok());
    let e = read_library(&[("o.bvh", &offset)], Some(Units::Metres)).unwrap_err();
    assert!(matches!(e.kind, K::TooLarge { .. }), "{e}");
    assert!(e.to_string().contains("OFFSET"), "{e}");
    assert!(e.to_string().contains("check the units"), "{e}");
    // The joint's line: its ROOT keyword's, above the OFFSET changed.
    let root = line_starting(&text, "ROOT");
    assert!(root < offset_line, "the OFFSET changed is the root's");
    assert_eq!(e.line, root, "{e}");
    // A root position of 500,000 in the second frame: 5 km in cm, 500 km in metres.
    let frame = line_starting(&text, "Frame Time") + 2;
    let moved = first_value_set(&text, frame, "500000");
    assert!(read_library(&[("p.bvh", &moved)], Some(Units::Centimetres)).is_ok());
    let e = read_library(&[("p.bvh", &moved)], Some(Units::Metres)).unwrap_err();
    assert_eq!(e.line, frame, "{e}");
    assert!(e.to_string().contains("in frame 2"), "{e}");
}

#[test]
fn a_message_that_echoes_a_huge_argument_is_clipped_keeping_its_reason() {
    use walkreach::error::{clip_message, MESSAGE_CHARS};
    let m = format!(
        "{}.bvh: 'x' is not a unit: cm, m, in or cmu",
        "é".repeat(1 << 20)
    );
    let c = clip_message(&m);
    assert!(c.chars().count() <= MESSAGE_CHARS + 40, "{}", c.len());
    assert!(c.ends_with("is not a unit: cm, m, in or cmu"), "{c}");
    assert!(
        c.contains(&format!(
            "({} characters left out)",
            m.chars().count() - 2 * (MESSAGE_CHARS / 2 - 20)
        )),
        "{c}"
    );
    let short = "16.asf, line 3: expected a number";
    assert_eq!(clip_message(short), short);
}
