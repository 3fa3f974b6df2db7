//! The `walkreach` binary as a shell user meets it: exit codes, stderr words, JSON, files.
#![allow(clippy::disallowed_methods)] // native-only test code: the standard library's math is fine here

mod common;
use common::*;
use serde_json::json;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn walkreach(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_walkreach"))
        .args(args)
        .output()
        .expect("runs")
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("walkreach-cli-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn write(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.to_string_lossy().into_owned()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn json(o: &Output) -> serde_json::Value {
    serde_json::from_slice(&o.stdout).unwrap_or_else(|e| {
        panic!(
            "stdout is JSON: {e}\n{}",
            String::from_utf8_lossy(&o.stdout)
        )
    })
}

fn read_npy(path: &str) -> (Vec<u64>, Vec<f32>) {
    let bytes = std::fs::read(path).unwrap();
    let npy = npyz::NpyFile::new(&bytes[..]).unwrap();
    let shape = npy.shape().to_vec();
    (shape, npy.into_vec::<f32>().unwrap())
}

#[test]
fn inspect_reports_each_file_and_fails_on_any_bad_one() {
    let d = tmp("inspect");
    let asf = write(&d, "tiny.asf", TINY_ASF);
    let good = write(&d, "tiny_01.amc", TINY_AMC);
    let bad = write(&d, "tiny_02.amc", &TINY_AMC.replace("shin 90", "shin x"));
    let o = walkreach(&["inspect", &asf, &good, "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v = json(&o);
    assert_eq!(v["files"][0]["info"]["kind"], "asf");
    assert_eq!(v["files"][0]["info"]["bones"], 4);
    assert_eq!(v["files"][1]["info"]["frames"], 2);
    assert_eq!(v["files"][1]["info"]["fps"], 120.0);

    let o = walkreach(&["inspect", &asf, &bad, &good]);
    assert_eq!(o.status.code(), Some(1));
    let e = stderr(&o);
    assert!(
        e.contains("tiny_02.amc, line 10: expected a number for shin rx in frame 2, found 'x'"),
        "{e}"
    );
    assert!(
        e.contains("tiny_01.amc: AMC on tiny.asf, 2 frames"),
        "the good file is still reported: {e}"
    );

    let o = walkreach(&["inspect", &good]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("needs its skeleton"), "{}", stderr(&o));
}

#[test]
fn inspect_cmu_clip() {
    let Some(dir) = cmu_or_skip("inspect_cmu_clip") else {
        return;
    };
    let asf = dir.join("16.asf");
    let amc = dir.join("16_15.amc");
    let o = walkreach(&[
        "inspect",
        asf.to_str().unwrap(),
        amc.to_str().unwrap(),
        "--json",
    ]);
    assert!(o.status.success());
    let v = json(&o);
    assert_eq!(v["files"][1]["info"]["frames"], 471);
    assert_eq!(v["files"][1]["info"]["bones"], 29);
    assert!((v["files"][1]["info"]["duration"].as_f64().unwrap() - 3.925).abs() < 1e-9);
}

#[test]
fn fk_writes_npy_in_metres_with_joint_order() {
    let d = tmp("fk");
    let asf = write(&d, "tiny.asf", TINY_ASF);
    let amc = write(&d, "tiny.amc", TINY_AMC);
    let out = d.join("p.npy").to_string_lossy().into_owned();
    let o = walkreach(&[
        "fk", "--asf", &asf, "--amc", &amc, "--out", &out, "--joints",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        String::from_utf8_lossy(&o.stdout),
        "root\nhip\nthigh\nshin\nspine\n"
    );
    let (shape, data) = read_npy(&out);
    assert_eq!(shape, [2, 5, 3]);
    // Frame 0, joint 3 (shin end) is at (3, 0, 0) inches.
    let at = (3 * 3) as usize;
    assert!((data[at] - 3.0 * 0.0254).abs() < 1e-6 && data[at + 1].abs() < 1e-6);
}

#[test]
fn fk_resamples_cmu_clip_and_matches_the_library() {
    let Some(dir) = cmu_or_skip("fk_resamples_cmu_clip") else {
        return;
    };
    let d = tmp("fk-cmu");
    let (asf, amc) = (dir.join("16.asf"), dir.join("16_15.amc"));
    let (asf, amc) = (asf.to_str().unwrap(), amc.to_str().unwrap());
    let out = d.join("p.npy").to_string_lossy().into_owned();
    let o = walkreach(&[
        "fk", "--asf", asf, "--amc", amc, "--fps", "30", "--out", &out,
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let (shape, data) = read_npy(&out);
    assert_eq!(shape, [118, 31, 3]);
    let s = walkreach::parse_asf("16.asf", &read(&dir, "16.asf")).unwrap();
    let m = walkreach::parse_amc("16_15.amc", &read(&dir, "16_15.amc"), &s, 120.0).unwrap();
    let p = walkreach::motion_poses(&s, &m);
    for (f, j) in [(0usize, 0usize), (10, 5), (117, 30)] {
        let q = p.position(f * 4, j);
        let k = (f * 31 + j) * 3;
        assert_eq!([data[k], data[k + 1], data[k + 2]], [q.x, q.y, q.z]);
    }
    let o = walkreach(&[
        "fk", "--asf", asf, "--amc", amc, "--fps", "50", "--out", &out,
    ]);
    assert!(o.status.success());
    assert_eq!(
        read_npy(&out).0,
        [196, 31, 3],
        "t = k/50 s for t ≤ 470/120 s"
    );
}

#[test]
fn fk_failures_exit_non_zero_with_words() {
    let d = tmp("fk-bad");
    let asf = write(&d, "tiny.asf", TINY_ASF);
    let amc = write(
        &d,
        "tiny.amc",
        &TINY_AMC.replace("thigh 0 0 0", "thigh 0 0"),
    );
    let out = d.join("p.npy").to_string_lossy().into_owned();
    let o = walkreach(&["fk", "--asf", &asf, "--amc", &amc, "--out", &out]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains(
            "tiny.amc, line 6: bone 'thigh' has 3 degrees of freedom, but this line gives 2 values"
        ),
        "{}",
        stderr(&o)
    );
    assert!(!Path::new(&out).exists(), "no output on failure");
    let o = walkreach(&[
        "fk",
        "--asf",
        "/nonexistent.asf",
        "--amc",
        &amc,
        "--out",
        &out,
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("/nonexistent.asf: cannot read"),
        "{}",
        stderr(&o)
    );
    let good = write(&d, "good.amc", TINY_AMC);
    for fps in ["0", "-3", "NaN", "1000"] {
        let o = walkreach(&[
            "fk",
            "--asf",
            &asf,
            "--amc",
            &good,
            &format!("--fps={fps}"),
            "--out",
            &out,
        ]);
        assert_eq!(o.status.code(), Some(1), "--fps {fps}");
        assert!(stderr(&o).contains("--fps must be"), "{}", stderr(&o));
    }
}

fn b8_args(dir: &Path) -> Vec<String> {
    let mut v = vec![
        "--asf".to_string(),
        dir.join("16.asf").to_string_lossy().into_owned(),
    ];
    for n in [
        "16_15", "16_16", "16_21", "16_22", "16_31", "16_32", "16_47", "16_58",
    ] {
        v.push("--amc".into());
        v.push(dir.join(format!("{n}.amc")).to_string_lossy().into_owned());
    }
    v
}

#[test]
fn distance_writes_the_matrix_with_nan_outside_windows() {
    let Some(dir) = cmu_or_skip("distance_writes_the_matrix") else {
        return;
    };
    let d = tmp("distance");
    let out = d.join("d.npy").to_string_lossy().into_owned();
    let (asf, a, b) = (
        dir.join("16.asf"),
        dir.join("16_15.amc"),
        dir.join("16_16.amc"),
    );
    let args = [
        "distance",
        "--asf",
        asf.to_str().unwrap(),
        "--amc",
        a.to_str().unwrap(),
        "--amc",
        b.to_str().unwrap(),
        "--out",
        &out,
        "--json",
    ];
    let o = walkreach(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let (shape, data) = read_npy(&out);
    assert_eq!(shape[0], 118);
    let cols = shape[1] as usize;
    assert!(data[0].is_nan(), "j < k−1 has no window");
    assert!(data[9].is_finite());
    assert!(
        data[(118 - 9) * cols + 50].is_nan(),
        "i > FA−k has no window"
    );
    // --naive gives the same matrix within 1e-4 m.
    let naive_out = d.join("n.npy").to_string_lossy().into_owned();
    let mut nargs = args.to_vec();
    nargs[8] = &naive_out;
    nargs.push("--naive");
    assert!(walkreach(&nargs).status.success());
    let (_, naive) = read_npy(&naive_out);
    let worst = data
        .iter()
        .zip(&naive)
        .filter(|(x, _)| x.is_finite())
        .map(|(x, y)| (x - y).abs())
        .fold(0f32, f32::max);
    assert!(worst < 1e-4, "{worst}");
    // One clip is not a pair.
    let o = walkreach(&[
        "distance",
        "--asf",
        asf.to_str().unwrap(),
        "--amc",
        a.to_str().unwrap(),
        "--out",
        &out,
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("exactly two clips"));
}

#[test]
fn graph_reports_counts_and_stage_timings() {
    let Some(dir) = cmu_or_skip("graph_reports_counts") else {
        return;
    };
    let mut args = vec!["graph".to_string()];
    args.extend(b8_args(&dir));
    args.push("--json".into());
    let argv: Vec<&str> = args.iter().map(String::as_str).collect();
    let o = walkreach(&argv);
    assert!(o.status.success(), "{}", stderr(&o));
    let v = json(&o);
    let st = &v["stats"];
    assert_eq!(st["clips"], 8);
    assert!(st["frames"].as_u64().unwrap() > 800);
    assert!(
        st["nodes_after"].as_u64().unwrap() > 0
            && st["nodes_after"].as_u64() <= st["nodes_before"].as_u64()
    );
    assert!(st["transitions"].as_u64().unwrap() >= st["transitions_after"].as_u64().unwrap());
    for stage in ["fk", "distance", "minima", "blend", "prune", "total"] {
        assert!(v["timings_ms"][stage].as_f64().unwrap() >= 0.0, "{stage}");
    }
    assert!(v["timings_ms"]["total"].as_f64().unwrap() > 0.0);
    // A threshold with nothing under it: words and exit 1.
    let mut bad: Vec<&str> = argv[..argv.len() - 1].to_vec();
    bad.extend(["--threshold-cm", "0.01"]);
    let o = walkreach(&bad);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("no transitions under 0.01 cm: raise the threshold"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn synth_writes_a_deterministic_library_that_inspect_reads() {
    let (a, b) = (tmp("synth-a"), tmp("synth-b"));
    for d in [&a, &b] {
        let o = walkreach(&["synth", "--out", d.to_str().unwrap()]);
        assert!(o.status.success(), "{}", stderr(&o));
    }
    let manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(a.join("manifest.json")).unwrap()).unwrap();
    let clips = manifest["clips"].as_array().unwrap();
    assert!(clips.len() >= 10);
    let mut seconds = 0.0;
    let mut args = vec![
        "inspect".to_string(),
        a.join(manifest["skeleton"].as_str().unwrap())
            .to_string_lossy()
            .into_owned(),
    ];
    for c in clips {
        let f = c["file"].as_str().unwrap();
        assert_eq!(
            std::fs::read(a.join(f)).unwrap(),
            std::fs::read(b.join(f)).unwrap(),
            "{f} differs between runs"
        );
        seconds += c["frames"].as_f64().unwrap() / c["fps"].as_f64().unwrap();
        args.push(a.join(f).to_string_lossy().into_owned());
    }
    assert!(seconds >= 40.0, "{seconds} s of motion");
    for name in LIBRARY_CLIPS {
        assert!(clips.iter().any(|c| c["name"] == name), "{name} missing");
    }
    args.push("--json".into());
    let argv: Vec<&str> = args.iter().map(String::as_str).collect();
    let o = walkreach(&argv);
    assert!(o.status.success(), "{}", stderr(&o));
    let v = json(&o);
    for (f, c) in v["files"].as_array().unwrap()[1..].iter().zip(clips) {
        assert_eq!(f["info"]["frames"], c["frames"]);
    }
    assert!(std::fs::read_to_string(a.join("README.md"))
        .unwrap()
        .contains("walkreach synth --out"));
}

fn library_args() -> Vec<String> {
    let dir = library_dir();
    let mut a = vec![
        "--asf".to_string(),
        dir.join("walker.asf").display().to_string(),
    ];
    for n in LIBRARY_CLIPS {
        a.push("--amc".into());
        a.push(dir.join(format!("{n}.amc")).display().to_string());
    }
    a
}

#[test]
fn reach_walks_to_a_target_and_writes_an_amc_that_ends_on_it() {
    let dir = tmp("reach");
    let out = dir.join("reach.amc").display().to_string();
    let mut args: Vec<String> = vec!["reach".into()];
    args.extend(library_args());
    args.extend(["--target", "0.4,1.0,3", "--out", &out, "--json"].map(String::from));
    let o = walkreach(&args.iter().map(String::as_str).collect::<Vec<_>>());
    assert!(o.status.success(), "{}", stderr(&o));
    // The report the page gets: the walk's fields, and the reach's under "reach".
    let j = json(&o);
    let r = &j["reach"];
    assert_eq!(r["result"], "Reached");
    assert_eq!(r["status"], "Converged");
    assert!(r["error_mm"].as_f64().unwrap() < 1.0, "{j}");
    assert!(r["placement"].as_u64().unwrap() > 0);
    assert!(r["iterations"].as_u64().is_some() && r["ik_ms"].is_number());
    assert!(!r["trace"].as_array().unwrap().is_empty());
    assert!(j["timings_ms"]["graph"].is_number() && j["timings_ms"]["plan"].is_number());
    assert_eq!(j["frames"], j["motion_frames"]);
    assert!(j["edges"]
        .as_array()
        .unwrap()
        .iter()
        .all(|e| e["kind"].is_string()));
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(text.contains(":DEGREES"));
    // Out of reach: a status, words, a non-zero exit.
    let mut args: Vec<String> = vec!["reach".into()];
    args.extend(library_args());
    args.extend(["--target", "0,4,3", "--json"].map(String::from));
    let o = walkreach(&args.iter().map(String::as_str).collect::<Vec<_>>());
    assert!(!o.status.success());
    assert_eq!(json(&o)["reach"]["result"], "OutOfReach");
    // A NaN or malformed target: words, non-zero.
    for t in ["nan,1,2", "1,2", "a,b,c", "0,-1,3"] {
        let mut args: Vec<String> = vec!["reach".into()];
        args.extend(library_args());
        args.extend(["--target", t].map(String::from));
        let o = walkreach(&args.iter().map(String::as_str).collect::<Vec<_>>());
        assert!(!o.status.success(), "{t}");
        let e = stderr(&o);
        assert!(e.contains("target"), "{t}: {e}");
    }
}

#[test]
fn a_closed_stdout_ends_the_program_quietly() {
    // `walkreach … --json | head` closes the pipe early: no panic, no backtrace.
    let dir = library_dir();
    let (reader, writer) = std::io::pipe().unwrap();
    drop(reader);
    let o = Command::new(env!("CARGO_BIN_EXE_walkreach"))
        .args([
            "inspect",
            &dir.join("walker.asf").display().to_string(),
            "--json",
        ])
        .stdout(writer)
        .output()
        .expect("runs");
    let e = stderr(&o);
    assert!(!e.contains("panicked"), "{e}");
    assert!(o.status.success(), "{:?} {e}", o.status);
}

#[test]
fn skate_measures_each_clip_and_names_a_missing_foot_bone() {
    let mut args: Vec<String> = vec!["skate".into()];
    args.extend(library_args());
    args.push("--json".into());
    let o = walkreach(&args.iter().map(String::as_str).collect::<Vec<_>>());
    assert!(o.status.success(), "{}", stderr(&o));
    let v = json(&o);
    let clips = v["clips"].as_array().unwrap();
    assert_eq!(clips.len(), LIBRARY_CLIPS.len());
    for c in clips {
        let s = &c["skate"];
        let speed = s["contact_speed_cm_s"].as_f64().unwrap();
        let share = s["sliding_share"].as_f64().unwrap();
        assert!(speed.is_finite() && speed >= 0.0, "{c}");
        assert!((0.0..=1.0).contains(&share), "{c}");
        // At 30 fps, 8 s of idle (240 frames) give 239 steps; its feet stay planted.
        if c["clip"] == "idle" {
            assert_eq!(s["frames"], 239);
            assert!(speed < 0.05 && share == 0.0, "{c}");
        }
    }
    // A skeleton without feet: the bone it lacks and the file, non-zero.
    let d = tmp("skate-bad");
    let asf = write(&d, "tiny.asf", TINY_ASF);
    let amc = write(&d, "tiny.amc", TINY_AMC);
    let o = walkreach(&["skate", "--asf", &asf, "--amc", &amc]);
    assert_eq!(o.status.code(), Some(1));
    let e = stderr(&o);
    assert!(
        e.contains("tiny.asf")
            && e.contains("no bone for the left thigh")
            && e.contains("lfemur, LeftLeg, LeftKnee"),
        "{e}"
    );
}

fn bvh_fixture(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/bvh")
        .join(name)
        .to_string_lossy()
        .into_owned()
}

#[test]
fn bvh_files_are_read_wherever_clips_are() {
    let (cmu, mixamo) = (
        bvh_fixture("cmu_style.bvh"),
        bvh_fixture("mixamo_style.bvh"),
    );
    // inspect: the hierarchy, the rate from Frame Time, and the units guessed.
    let o = walkreach(&["inspect", &cmu, &mixamo, "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v = json(&o);
    let info = &v["files"][1]["info"];
    assert_eq!(
        (
            &info["kind"],
            &info["joints"],
            &info["frames"],
            &info["fps"]
        ),
        (&json!("bvh"), &json!(30), &json!(5), &json!(30.0))
    );
    assert_eq!(v["files"][0]["info"]["units"], "cmu");
    assert_eq!(info["units"], "cm");
    // fk: the BVH's own joint positions, in metres, in the BVH's joint order.
    let d = tmp("bvh");
    let out = d.join("m.npy").to_string_lossy().into_owned();
    let o = walkreach(&["fk", "--bvh", &mixamo, "--out", &out, "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("as centimetres that is 1.73 m"),
        "{}",
        stderr(&o)
    );
    let (shape, values) = read_npy(&out);
    assert_eq!(shape, vec![5, 30, 3]);
    let b = walkreach::parse_bvh("m", &std::fs::read_to_string(&mixamo).unwrap()).unwrap();
    for f in 0..5 {
        for (k, p) in b.frame_positions(f).unwrap().iter().enumerate() {
            let at = (f * 30 + k) * 3;
            let got = glam::DVec3::new(
                values[at] as f64,
                values[at + 1] as f64,
                values[at + 2] as f64,
            );
            assert!(got.distance(*p * 0.01) < 1e-5, "frame {f} joint {k}");
        }
    }
    // --units overrides the guess.
    let o = walkreach(&["fk", "--bvh", &mixamo, "--units", "m", "--out", &out]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("metres as given"), "{}", stderr(&o));
    let (_, metres) = read_npy(&out);
    assert!((metres[3 * 3 + 1] - 100.0 * values[3 * 3 + 1]).abs() < 1e-3);
    let o = walkreach(&["fk", "--bvh", &mixamo, "--units", "furlongs", "--out", &out]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("cm, m, in or cmu"), "{}", stderr(&o));
}

#[test]
fn bvh_files_of_two_skeletons_or_with_an_asf_are_refused_in_words() {
    let (cmu, mixamo) = (
        bvh_fixture("cmu_style.bvh"),
        bvh_fixture("mixamo_style.bvh"),
    );
    let o = walkreach(&["graph", "--bvh", &cmu, &mixamo]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains(
            "mixamo_style.bvh, line 2: this file's skeleton is not the one of cmu_style.bvh"
        ),
        "{}",
        stderr(&o)
    );
    let o = walkreach(&["fk", "--asf", &cmu, "--bvh", &cmu, "--out", "x.npy"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let o = walkreach(&["fk", "--bvh", &cmu, &cmu, "--out", "x.npy"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("fk writes one clip"), "{}", stderr(&o));
    // A malformed one: file and line.
    let d = tmp("bvh-bad");
    let text = std::fs::read_to_string(&cmu).unwrap();
    let bad = write(
        &d,
        "bad.bvh",
        &text.replacen("OFFSET 2.500000", "OFFSET two", 1),
    );
    let o = walkreach(&["inspect", &bad]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("bad.bvh, line 16: expected a number for the OFFSET of 'LeftLeg'"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn graph_threshold_auto_says_what_it_chose_and_why() {
    let lib = library_args();
    let mut args: Vec<&str> = vec!["graph"];
    args.extend(lib.iter().map(String::as_str));
    // The default library at 5 cm keeps plenty: auto keeps 5 cm and says so.
    let mut auto = args.clone();
    auto.extend(["--threshold", "auto", "--json"]);
    let o = walkreach(&auto);
    assert!(o.status.success(), "{}", stderr(&o));
    let v = json(&o);
    assert_eq!(v["threshold_choice"]["choice"]["reason"]["kind"], "asked");
    assert_eq!(v["params"]["threshold_cm"], 5.0);
    assert!(
        stderr(&o).contains("threshold: the transitions under 5 cm keep"),
        "{}",
        stderr(&o)
    );
    let kept = v["stats"]["frames_after"].as_u64().unwrap();
    assert_eq!(
        v["threshold_choice"]["choice"]["kept_frames"].as_u64(),
        Some(kept)
    );
    // Without auto, a number is used as given and the kept frames are reported.
    let mut low = args.clone();
    low.extend(["--threshold-cm", "0.5"]);
    let o = walkreach(&low);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("threshold 0.5 cm"), "{}", stderr(&o));
    let mut bad = args.clone();
    bad.extend(["--threshold", "fast"]);
    let o = walkreach(&bad);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("neither a number of cm nor 'auto'"),
        "{}",
        stderr(&o)
    );
}

/// The CMU-style fixture's hierarchy with `seconds` of a periodic gait-like motion at 120 fps,
/// walking along +Z at 1.3 m/s: long and repetitive enough for a motion graph.
fn long_bvh(seconds: f64) -> String {
    let text = std::fs::read_to_string(bvh_fixture("cmu_style.bvh")).unwrap();
    let head = &text[..text.find("MOTION").unwrap()];
    let channels = walkreach::parse_bvh("x", &text).unwrap().channel_count();
    let frames = (seconds * 120.0) as usize;
    let mut out = format!("{head}MOTION\nFrames: {frames}\nFrame Time: 0.008333\n");
    for f in 0..frames {
        let t = f as f64 / 120.0;
        let mut row = vec![0.0, 17.0, t * 23.0];
        row.extend(
            (3..channels).map(|k| 15.0 * (std::f64::consts::TAU * t / 1.1 + 0.7 * k as f64).sin()),
        );
        let row: Vec<String> = row.iter().map(|v| format!("{v:.4}")).collect();
        out.push_str(&row.join(" "));
        out.push('\n');
    }
    out
}

#[test]
fn a_walk_planned_on_bvh_clips_is_written_as_bvh_on_their_hierarchy() {
    let d = tmp("bvh-plan");
    let clip = write(&d, "gait.bvh", &long_bvh(4.0));
    let path = write(&d, "line.json", r#"{"points": [[0, 0], [0, 2]]}"#);
    let out = d.join("walk.bvh").display().to_string();
    let o = walkreach(&[
        "plan", "--bvh", &clip, "--path", &path, "--out", &out, "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let frames = json(&o)["frames"].as_u64().unwrap() as usize;
    let walk = walkreach::parse_bvh("walk.bvh", &std::fs::read_to_string(&out).unwrap()).unwrap();
    let source =
        walkreach::parse_bvh("gait.bvh", &std::fs::read_to_string(&clip).unwrap()).unwrap();
    assert_eq!(walk.frames, frames);
    assert_eq!(walk.fps(), 30.0);
    let shape = |b: &walkreach::Bvh| {
        b.joints
            .iter()
            .map(|j| (j.name.clone(), j.parent, j.channels.clone(), j.offset))
            .collect::<Vec<_>>()
    };
    assert_eq!(shape(&walk), shape(&source));
    // From an ASF skeleton, BVH export writes a joint per bone (in metres) that reads back to
    // the AMC's joint positions.
    let lib = library_args();
    let asf_out = d.join("asf.bvh").display().to_string();
    let amc_out = d.join("asf.amc").display().to_string();
    for out in [&asf_out, &amc_out] {
        let mut args: Vec<&str> = vec!["plan"];
        args.extend(lib.iter().map(String::as_str));
        args.extend(["--path", &path, "--out", out]);
        let o = walkreach(&args);
        assert!(o.status.success(), "{}", stderr(&o));
    }
    let asf = library_dir().join("walker.asf");
    let s = walkreach::parse_asf("walker.asf", &std::fs::read_to_string(asf).unwrap()).unwrap();
    let amc = walkreach::parse_amc(
        "asf.amc",
        &std::fs::read_to_string(&amc_out).unwrap(),
        &s,
        120.0,
    )
    .unwrap();
    let walk =
        walkreach::parse_bvh("asf.bvh", &std::fs::read_to_string(&asf_out).unwrap()).unwrap();
    assert_eq!(walk.joints[0].name, "Hips");
    assert_eq!((walk.frames, walk.fps()), (amc.frames, amc.fps));
    let back = walk.import(walkreach::Units::Metres);
    let layout = walkreach::bvh::SkeletonLayout::new(&s, walkreach::Units::Metres);
    let (p, q) = (
        walkreach::fk::motion_poses(&s, &amc),
        walkreach::fk::motion_poses(&back.skeleton, &back.motion),
    );
    for f in 0..amc.frames {
        for j in 0..s.joint_count() {
            let e = p.position(f, j).distance(q.position(f, layout.joint_of[j]));
            assert!(e < 2e-4, "frame {f} joint {j}: {e} m");
        }
    }
}

#[test]
fn a_path_file_that_is_not_one_is_named_with_where_it_goes_wrong() {
    let d = tmp("bad-paths");
    let lib = library_args();
    for (name, text, words) in [
        ("notjson.json", "points: 0 0", "line 1 column 1"),
        (
            "triple.json",
            "{\"points\": [[0, 0], [1, 2, 3]]}",
            "line 1 column",
        ),
        (
            "extra.json",
            "{\"points\": [[0, 0], [0, 2]], \"speed\": 1}",
            "unknown field `speed`",
        ),
        (
            "words.json",
            "{\"points\": [[0, 0], [\"a\", 2]]}",
            "invalid type",
        ),
    ] {
        let path = write(&d, name, text);
        let mut args: Vec<&str> = vec!["plan"];
        args.extend(lib.iter().map(String::as_str));
        args.extend(["--path", &path]);
        let o = walkreach(&args);
        assert_eq!(o.status.code(), Some(1), "{name}");
        let e = stderr(&o);
        assert!(
            e.contains(name) && e.contains("not a path file") && e.contains(words),
            "{name}: {e}"
        );
    }
}

#[test]
fn a_search_of_no_expansions_is_refused_in_words() {
    // It once exited 0 and wrote a walk `inspect` could not read.
    let d = tmp("no-expansions");
    let path = write(&d, "p.json", "{\"points\": [[0, 0], [0, 3]]}");
    let out = d.join("w.amc").display().to_string();
    let mut args: Vec<String> = vec!["plan".into()];
    args.extend(library_args());
    args.extend(["--path", &path, "--max-expansions", "0", "--out", &out].map(String::from));
    let o = walkreach(&args.iter().map(String::as_str).collect::<Vec<_>>());
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("at least one expansion"),
        "{}",
        stderr(&o)
    );
    assert!(!Path::new(&out).exists());
}

#[test]
fn files_past_the_size_limit_are_refused_without_reading_them_whole() {
    // A sparse file larger than the limit (no disk used), and an endless device.
    let d = tmp("too-large");
    let big = d.join("big.asf");
    let f = std::fs::File::create(&big).unwrap();
    f.set_len(walkreach::limits::MAX_FILE_BYTES as u64 + 4096)
        .unwrap();
    let mut files = vec![big.display().to_string()];
    if Path::new("/dev/zero").exists() {
        files.push("/dev/zero".into());
    }
    let amc = write(&d, "tiny.amc", TINY_AMC);
    for file in &files {
        let o = walkreach(&["inspect", "--asf", file, &amc]);
        assert_eq!(o.status.code(), Some(1), "{file}");
        assert!(
            stderr(&o).contains("larger than 256.0 MiB, the most walkreach reads from one file"),
            "{file}: {}",
            stderr(&o)
        );
    }
}

#[test]
fn scene_plans_its_tasks_into_one_motion_and_refuses_a_bad_file_in_words() {
    let d = tmp("scene");
    let scene = write(
        &d,
        "s.walkreach.json",
        &json!({
            "format": "walkreach scene",
            "version": 1,
            "tasks": [
                {"walk": {"path": [[0, 0], [0, 2.5], [1, 4]]}},
                {"stand": {"seconds": 1}},
                {"walk": {"path": [[1, 4.2], [1.5, 6], [3, 7]]}}
            ]
        })
        .to_string(),
    );
    let out = d.join("s.amc").display().to_string();
    let mut args: Vec<String> = vec!["scene".into(), scene.clone()];
    args.extend(library_args());
    args.extend(["--out".into(), out.clone(), "--json".into()]);
    let o = walkreach(&args.iter().map(String::as_str).collect::<Vec<_>>());
    assert!(o.status.success(), "{}", stderr(&o));
    let v = json(&o);
    let tasks = v["tasks"].as_array().unwrap();
    assert_eq!(tasks.len(), 3);
    assert_eq!(tasks[1]["kind"], "stand");
    assert_eq!(tasks[2]["to"], v["frames"]);
    // The motion written is the scene's, and inspect reads it.
    let asf = library_dir().join("walker.asf").display().to_string();
    let o = walkreach(&["inspect", &asf, &out, "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(json(&o)["files"][1]["info"]["frames"], v["frames"]);
    // A newer scene and a foreign file: exit 1, the file named.
    for (name, text, words) in [
        (
            "new.walkreach.json",
            "{\"format\": \"walkreach scene\", \"version\": 9, \"tasks\": []}",
            "newer walkreach",
        ),
        (
            "path.json",
            "{\"points\": [[0, 0], [0, 2]]}",
            "not a walkreach scene",
        ),
    ] {
        let file = write(&d, name, text);
        let mut args: Vec<String> = vec!["scene".into(), file];
        args.extend(library_args());
        let o = walkreach(&args.iter().map(String::as_str).collect::<Vec<_>>());
        assert_eq!(o.status.code(), Some(1), "{name}");
        assert!(
            stderr(&o).contains(name) && stderr(&o).contains(words),
            "{name}: {}",
            stderr(&o)
        );
    }
}

/// A version-2 scene of a walk and a stand that lists the default library's clips, each
/// carried in the file where `embed` says so; `graph`: its graph settings, if any.
fn library_scene(embed: impl Fn(&str) -> bool, graph: Option<serde_json::Value>) -> String {
    use walkreach::scene::sha256_hex;
    let dir = library_dir();
    let clip = |name: &str, kind: &str| {
        let text = read(&dir, name);
        let mut c = json!({"name": name, "kind": kind, "sha256": sha256_hex(&text)});
        if kind == "amc" {
            c["skeleton"] = json!("walker.asf");
        }
        if embed(name) {
            c["embedded"] = json!(text);
        }
        c
    };
    let mut clips = vec![clip("walker.asf", "asf")];
    clips.extend(
        LIBRARY_CLIPS
            .iter()
            .map(|n| clip(&format!("{n}.amc"), "amc")),
    );
    let mut s = json!({
        "format": "walkreach scene",
        "version": 2,
        "tasks": [
            {"walk": {"path": [[0, 0], [0, 2.5], [1, 4]]}},
            {"stand": {"seconds": 1}}
        ],
        "clips": clips,
    });
    if let Some(g) = graph {
        s["graph"] = g;
    }
    s.to_string()
}

/// `walkreach scene FILE ARGS… --json`.
fn scene_cmd(file: &str, args: &[String]) -> Output {
    let mut all: Vec<&str> = vec!["scene", file];
    all.extend(args.iter().map(String::as_str));
    all.push("--json");
    walkreach(&all)
}

#[test]
fn a_scene_refuses_clip_files_other_than_those_it_was_saved_with() {
    let d = tmp("scene-hashes");
    // The scene lists walk_normal.amc with another file's hash.
    let text = library_scene(|_| false, None);
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let other = walkreach::scene::sha256_hex("another take");
    let have = walkreach::scene::sha256_hex(&read(&library_dir(), "walk_normal.amc"));
    for c in v["clips"].as_array_mut().unwrap() {
        if c["name"] == "walk_normal.amc" {
            c["sha256"] = json!(other);
        }
    }
    let bad = write(&d, "bad.walkreach.json", &v.to_string());
    let o = scene_cmd(&bad, &library_args());
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("walk_normal.amc")
            && e.contains(&have[..12])
            && e.contains(&other[..12])
            && e.contains("the scene was saved with other clips"),
        "{e}"
    );
    // With the hashes of the files given, it plans.
    let good = write(&d, "good.walkreach.json", &text);
    let o = scene_cmd(&good, &library_args());
    assert!(o.status.success(), "{}", stderr(&o));
    // Its summary says how the feet skate, held and as the graph plays them, and what the
    // cleanup did.
    let j = json(&o);
    let speed = |k: &str| j[k]["contact_speed_cm_s"].as_f64().unwrap_or(f64::NAN);
    assert!(
        speed("skate") >= 0.0 && speed("skate") < speed("raw_skate"),
        "{j}"
    );
    assert!(j["cleanup"]["max_offset_m"].as_f64().is_some(), "{j}");
}

#[test]
fn a_scene_that_carries_its_clips_is_planned_on_them_without_clip_files() {
    let d = tmp("scene-embedded");
    let file = write(&d, "e.walkreach.json", &library_scene(|_| true, None));
    let o = scene_cmd(&file, &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    let carried = json(&o);
    // The same motion, to the bit, as on the same files given.
    let o = scene_cmd(&file, &library_args());
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(carried["motion_digest"], json(&o)["motion_digest"]);
    assert_eq!(carried["tasks"].as_array().unwrap().len(), 2);
    // A clip only referenced, and no files: refused, saying which and how to give it.
    let file = write(
        &d,
        "r.walkreach.json",
        &library_scene(|n| n != "idle.amc", None),
    );
    let o = scene_cmd(&file, &[]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("the scene references default-library clip idle.amc")
            && stderr(&o).contains("--amc"),
        "{}",
        stderr(&o)
    );
    // A scene without clips, and no files.
    let file = write(
        &d,
        "n.walkreach.json",
        r#"{"format": "walkreach scene", "version": 2, "tasks": [{"walk": {"path": [[0, 0], [0, 2]]}}]}"#,
    );
    let o = scene_cmd(&file, &[]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("no clips"), "{}", stderr(&o));
}

#[test]
fn a_scenes_graph_settings_are_used_unless_the_command_line_gives_them() {
    let d = tmp("scene-graph");
    let digest = |file: &str, extra: &[&str]| {
        let mut args = library_args();
        args.extend(extra.iter().map(|s| s.to_string()));
        let o = scene_cmd(file, &args);
        assert!(o.status.success(), "{}", stderr(&o));
        (json(&o)["motion_digest"].clone(), stderr(&o))
    };
    let plain = write(&d, "p.walkreach.json", &library_scene(|_| false, None));
    let (base, _) = digest(&plain, &[]);
    let settings = json!({"clips": [], "options": {"threshold_cm": 8}});
    let eight = write(
        &d,
        "8.walkreach.json",
        &library_scene(|_| false, Some(settings)),
    );
    let (from_file, said) = digest(&eight, &[]);
    assert_ne!(from_file, base, "the scene's threshold changes the graph");
    assert!(
        said.contains("graph settings from the scene: threshold 8 cm"),
        "{said}"
    );
    // As the same threshold given on the command line.
    assert_eq!(digest(&plain, &["--threshold-cm", "8"]).0, from_file);
    // The command line's own wins.
    let (given, said) = digest(&eight, &["--threshold-cm", "5"]);
    assert_eq!(given, base);
    assert!(!said.contains("threshold 8"), "{said}");
    // The graph's clips, by name: built on fewer clips, another motion; a clip not given is
    // refused.
    let some = json!({
        "clips": ["idle", "start", "stop", "walk_slow", "walk_normal", "walk_fast", "veer_left", "veer_right"],
        "options": {}
    });
    let fewer = write(
        &d,
        "f.walkreach.json",
        &library_scene(|_| false, Some(some)),
    );
    assert_ne!(digest(&fewer, &[]).0, base);
    let missing = json!({"clips": ["idle", "moonwalk"], "options": {}});
    let file = write(
        &d,
        "m.walkreach.json",
        &library_scene(|_| false, Some(missing)),
    );
    let o = scene_cmd(&file, &library_args());
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("built on clip moonwalk, which is not among the clips given"),
        "{}",
        stderr(&o)
    );
}
