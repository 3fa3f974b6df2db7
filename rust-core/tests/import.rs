//! ASF/AMC import: the format's features and every way a file can be wrong.

mod common;
use common::*;
use walkreach::{parse_amc, parse_asf, ParseErrorKind as K, Skeleton};

fn tiny() -> Skeleton {
    parse_asf("tiny.asf", TINY_ASF).expect("tiny skeleton parses")
}

/// Parses a changed TINY_ASF and returns (line, kind) of the error.
fn asf_err(text: &str) -> (usize, K) {
    let e = parse_asf("bad.asf", text).expect_err("should fail");
    assert_eq!(e.file, "bad.asf");
    (e.line, e.kind)
}

fn amc_err(text: &str) -> (usize, K) {
    let e = parse_amc("bad.amc", text, &tiny(), 120.0).expect_err("should fail");
    assert_eq!(e.file, "bad.amc");
    // The message a person reads names file and line.
    assert!(
        e.to_string()
            .starts_with(&format!("bad.amc, line {}: ", e.line)),
        "{e}"
    );
    (e.line, e.kind)
}

fn line_of(text: &str, needle: &str) -> usize {
    text.lines()
        .position(|l| l.contains(needle))
        .expect("needle")
        + 1
}

#[test]
fn tiny_skeleton_reads_every_field() {
    let s = tiny();
    assert_eq!(s.name, "tiny");
    assert_eq!(s.joint_names(), ["root", "hip", "thigh", "shin", "spine"]);
    assert_eq!(s.parents, [None, Some(0), Some(1), Some(2), Some(0)]);
    assert!(
        (s.bones[1].length - 10.0 * 0.0254).abs() < 1e-12,
        "length 1.0 means inches"
    );
    assert_eq!(s.bones[1].limits.len(), 3);
    assert!((s.bones[1].limits[0].0 - (-160f64).to_radians()).abs() < 1e-12);
    assert!((s.bones[2].limits[0].1 - 170f64.to_radians()).abs() < 1e-12);
    assert_eq!(s.bones[3].limits[0], (f64::NEG_INFINITY, f64::INFINITY));
    assert_eq!(s.channel_count(), 6 + 3 + 1 + 1);
}

#[test]
fn amc_bones_in_any_order_and_three_digit_exponents() {
    let s = tiny();
    let m = parse_amc("tiny.amc", TINY_AMC, &s, 120.0).unwrap();
    assert_eq!(m.frames, 2);
    let f1 = m.frame(1);
    assert!((f1[0] - 1.0 * 0.0254).abs() < 1e-12, "root tx in metres");
    assert!((f1[4] - 90f64.to_radians()).abs() < 1e-12, "root ry");
    assert!((f1[6] - (-90f64).to_radians()).abs() < 1e-12, "thigh rx");
    assert!((f1[9] - 90f64.to_radians()).abs() < 1e-12, "shin rx");
    assert!(f1[10].abs() < 1e-15 && f1[10] != 0.0, "1.5e-014 read");
}

#[test]
fn crlf_tabs_and_odd_whitespace_read_the_same() {
    let messy_asf = TINY_ASF
        .replace('\n', "  \r\n")
        .replace("   order", "\t order")
        .replace("  end", " end");
    let messy_amc = TINY_AMC.replace('\n', "\r\n").replace(' ', "  ");
    let s = parse_asf("tiny.asf", &messy_asf).unwrap();
    assert_eq!(s, tiny());
    let a = parse_amc("m.amc", &messy_amc, &s, 120.0).unwrap();
    let b = parse_amc("m.amc", TINY_AMC, &s, 120.0).unwrap();
    assert_eq!(a.values, b.values);
}

#[test]
fn radians_unit_is_honoured() {
    let asf = TINY_ASF
        .replace("angle deg", "angle rad")
        .replace("(-160.0 20.0)", "(-2.5 0.5)");
    let s = parse_asf("r.asf", &asf).unwrap();
    assert!((s.bones[1].limits[0].0 + 2.5).abs() < 1e-12);
    let amc = TINY_AMC
        .replace(":DEGREES\n", "")
        .replace("shin 90", "shin 1.25");
    let m = parse_amc("r.amc", &amc, &s, 120.0).unwrap();
    assert!((m.frame(1)[9] - 1.25).abs() < 1e-12);
}

#[test]
fn empty_files() {
    assert_eq!(asf_err(""), (1, K::Empty));
    assert_eq!(asf_err("  \n\n # only a comment\n").1, K::Empty);
    assert_eq!(amc_err("").1, K::Empty);
}

#[test]
fn truncated_frame_names_frame_and_missing_bones() {
    let text = TINY_AMC.trim_end().rsplit_once('\n').unwrap().0.to_string() + "\n";
    let (line, kind) = amc_err(&text);
    assert_eq!(
        kind,
        K::TruncatedFrame {
            frame: 2,
            missing: "thigh".into()
        }
    );
    assert_eq!(
        line,
        text.lines().count(),
        "a file that ends mid-frame: its last line"
    );
    // A frame that the next frame number cuts short: the short frame's number line.
    let text = TINY_AMC.replacen("thigh 0 0 0\n", "", 1);
    assert_eq!(
        amc_err(&text),
        (
            4,
            K::TruncatedFrame {
                frame: 1,
                missing: "thigh".into()
            }
        )
    );
    // A frame cut after its number line.
    let (_, kind) = amc_err(&format!("{}3\n", TINY_AMC));
    assert!(
        matches!(kind, K::TruncatedFrame { frame: 3, .. }),
        "{kind:?}"
    );
}

#[test]
fn non_number_is_reported_with_bone_and_frame() {
    let text = TINY_AMC.replace("shin 90", "shin 9o");
    let (line, kind) = amc_err(&text);
    assert_eq!(line, line_of(&text, "shin 9o"));
    assert_eq!(
        kind,
        K::NotANumber {
            what: "shin rx in frame 2".into(),
            found: "9o".into()
        }
    );
    let (_, kind) = amc_err(&TINY_AMC.replace("shin 90", "shin nan"));
    assert!(matches!(kind, K::NotANumber { .. }), "NaN is refused");
    let (_, kind) = amc_err(&TINY_AMC.replace("shin 90", "shin inf"));
    assert!(matches!(kind, K::NotANumber { .. }), "inf is refused");
}

#[test]
fn wrong_value_count() {
    let text = TINY_AMC.replace("thigh -90 0 0", "thigh -90 0");
    let (line, kind) = amc_err(&text);
    assert_eq!(line, line_of(&text, "thigh -90 0"));
    assert_eq!(
        kind,
        K::WrongValueCount {
            bone: "thigh".into(),
            expected: 3,
            found: 2
        }
    );
}

#[test]
fn amc_bone_not_in_asf() {
    let text = TINY_AMC.replace("spine 0\n", "spine 0\nlhumerus 1 2 3\n");
    let (line, kind) = amc_err(&text);
    assert_eq!(line, line_of(&text, "lhumerus"));
    assert_eq!(
        kind,
        K::UnknownBone {
            name: "lhumerus".into()
        }
    );
}

#[test]
fn bone_repeated_in_a_frame_and_frame_numbers_out_of_sequence() {
    let text = TINY_AMC.replace("spine 0\n", "spine 0\nspine 1\n");
    assert_eq!(
        amc_err(&text).1,
        K::RepeatedBoneInFrame {
            name: "spine".into()
        }
    );
    let text = TINY_AMC.replace("\n2\n", "\n5\n");
    let (line, kind) = amc_err(&text);
    assert_eq!(line, 9);
    assert!(matches!(kind, K::Expected { .. }), "{kind:?}");
}

#[test]
fn bone_missing_from_hierarchy() {
    let text = TINY_ASF.replace("    thigh shin\n", "");
    let (_, kind) = asf_err(&text);
    assert_eq!(
        kind,
        K::MissingFromHierarchy {
            name: "shin".into()
        }
    );
}

#[test]
fn bone_repeated_in_hierarchy() {
    let text = TINY_ASF.replace("    thigh shin\n", "    thigh shin\n    spine shin\n");
    let (line, kind) = asf_err(&text);
    assert_eq!(line, line_of(&text, "spine shin"));
    assert_eq!(
        kind,
        K::RepeatedInHierarchy {
            name: "shin".into()
        }
    );
}

#[test]
fn hierarchy_cycle() {
    // hip ← thigh ← shin ← hip: detached from the root and circular.
    let text = TINY_ASF.replace("    root hip spine\n", "    root spine\n    shin hip\n");
    let (_, kind) = asf_err(&text);
    assert!(
        matches!(kind, K::Cycle { ref path } if path.contains("hip") && path.contains("shin")),
        "{kind:?}"
    );
}

#[test]
fn unknown_section_and_missing_sections() {
    let text = TINY_ASF.replace(":documentation", ":skin");
    let (line, kind) = asf_err(&text);
    assert_eq!(line, line_of(&text, ":skin"));
    assert_eq!(
        kind,
        K::UnknownSection {
            name: ":skin".into()
        }
    );
    let no_bones =
        TINY_ASF.split(":bonedata").next().unwrap().to_string() + ":hierarchy\n begin\n end\n";
    assert_eq!(
        asf_err(&no_bones).1,
        K::MissingSection {
            name: ":bonedata".into()
        }
    );
    let no_hier = TINY_ASF.split(":hierarchy").next().unwrap();
    assert_eq!(
        asf_err(no_hier).1,
        K::MissingSection {
            name: ":hierarchy".into()
        }
    );
}

#[test]
fn other_asf_mistakes_are_caught() {
    let cases = [
        (
            TINY_ASF.replace(
                "length 10\n     axis 0 0 0 XYZ\n    dof rx\n",
                "length ten\n     axis 0 0 0 XYZ\n    dof rx\n",
            ),
            "length ten",
        ),
        (
            TINY_ASF.replace("direction 1 0 0", "direction 1 0"),
            "direction 1 0",
        ),
        (TINY_ASF.replace("axis 0 0 0  XYZ", "axis 0 0 0 XYQ"), "XYQ"),
        (TINY_ASF.replace("dof rz", "dof rw"), "dof rw"),
        (TINY_ASF.replace("dof rz", "dof l"), "dof l"),
        (
            TINY_ASF.replace("(-10.0 170.0)", "(170.0 -10.0)"),
            "(170.0 -10.0)",
        ),
        (TINY_ASF.replace("name spine", "name thigh"), "id 4"),
        (
            TINY_ASF.replace("    root hip spine", "    root hip spine pelvis"),
            "pelvis",
        ),
        (
            TINY_ASF.replace("     id 1\n", "     id 1\n     colour red\n"),
            "colour",
        ),
    ];
    for (text, needle) in cases {
        let e = parse_asf("bad.asf", &text).expect_err(needle);
        let expected_line = line_of(&text, needle);
        // The duplicate-name case points at the bone's `begin`, one line above `id 4`.
        assert!(
            e.line == expected_line || e.line + 1 == expected_line,
            "{needle}: {e}"
        );
    }
}

#[test]
fn absurd_frame_rates_are_refused() {
    for fps in [0.0, -5.0, f64::NAN, f64::INFINITY, 1e9] {
        let e = parse_amc("x.amc", TINY_AMC, &tiny(), fps).expect_err("fps");
        assert!(matches!(e.kind, K::Invalid { .. }));
    }
}

#[test]
fn a_written_amc_states_its_frame_rate_and_reads_back_at_it() {
    let s = tiny();
    let m = parse_amc("t.amc", TINY_AMC, &s, 120.0).unwrap();
    let at_30 = walkreach::Motion {
        fps: 30.0,
        ..m.clone()
    };
    let text = walkreach::write_amc(&s, &at_30);
    assert_eq!(text.lines().nth(1), Some("# fps: 30"));
    // Whatever rate the caller assumes, the file's own wins.
    let back = parse_amc("t.amc", &text, &s, 120.0).unwrap();
    assert_eq!(back.fps, 30.0);
    for (a, b) in back.values.iter().zip(&m.values) {
        assert!((a - b).abs() < 1e-9, "{a} against {b}");
    }
    // Files without the line (CMU's) are read at the caller's rate.
    assert_eq!(m.fps, 120.0);
    // A stated rate that is not one is refused on its line.
    for bad in ["fast", "0", "-30", "1e9", "nan"] {
        let text = TINY_AMC.replacen(
            ":FULLY-SPECIFIED",
            &format!("# fps: {bad}\n:FULLY-SPECIFIED"),
            1,
        );
        let line = line_of(&text, "# fps:");
        let (at, kind) = amc_err(&text);
        assert_eq!(at, line, "{bad}");
        assert!(
            matches!(kind, K::NotANumber { .. } | K::Invalid { .. }),
            "{bad}: {kind:?}"
        );
    }
    // Other comments, and the line once frames have begun, change nothing.
    let text = TINY_AMC.replacen(
        ":FULLY-SPECIFIED",
        "# fps is not stated here\n:FULLY-SPECIFIED",
        1,
    );
    assert_eq!(parse_amc("t.amc", &text, &s, 120.0).unwrap().fps, 120.0);
}

#[test]
fn cmu_skeletons_and_clips_parse() {
    let Some(dir) = cmu_or_skip("cmu_skeletons_and_clips_parse") else {
        return;
    };
    for (asf, clips, bones) in [
        ("16.asf", &["16_15.amc", "16_58.amc"][..], 30),
        ("02.asf", &["02_01.amc"][..], 30),
    ] {
        let s = parse_asf(asf, &read(&dir, asf)).unwrap();
        assert_eq!(s.bones.len(), bones, "{asf}");
        assert_eq!(s.channel_count(), 62, "{asf}: 6 root + 56 bone dofs");
        for clip in clips {
            let m = parse_amc(clip, &read(&dir, clip), &s, 120.0).unwrap();
            assert!(m.frames > 100);
        }
    }
    let s = parse_asf("16.asf", &read(&dir, "16.asf")).unwrap();
    let m = parse_amc("16_15.amc", &read(&dir, "16_15.amc"), &s, 120.0).unwrap();
    assert_eq!(m.frames, 471);
    assert!((m.duration() - 471.0 / 120.0).abs() < 1e-12);
}

#[test]
fn every_cmu_file_parses_and_crlf_copies_read_the_same() {
    let Some(dir) = cmu_or_skip("every_cmu_file_parses") else {
        return;
    };
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".amc"))
        .collect();
    names.sort();
    for n in &names {
        let asf = format!("{}.asf", n.split('_').next().unwrap());
        let s = parse_asf(&asf, &read(&dir, &asf)).unwrap();
        let text = read(&dir, n);
        let m = parse_amc(n, &text, &s, 120.0).unwrap_or_else(|e| panic!("{e}"));
        if n == "16_15.amc" {
            let crlf = parse_amc(n, &text.replace('\n', "\r\n"), &s, 120.0).unwrap();
            assert_eq!(crlf.values, m.values);
        }
    }
    assert!(names.len() >= 50);
}
