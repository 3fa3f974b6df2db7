//! The readers' fuzz harness (issue 14 §3): structure-aware mutations of real files, fed to
//! every reader, each answer checked — a value whose numbers are finite (and finite as the
//! `f32` the page draws), or an error naming a line inside the file in a message of bounded
//! length; never a panic. Shared by `examples/fuzz_readers.rs` (a million inputs a target,
//! `scripts/fuzz.sh`) and `tests/fuzz_regression.rs` (a few thousand, in every `cargo test`),
//! included into each with `#[path]`.

#![allow(dead_code)]

use rand::{Rng, RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::path::{Path, PathBuf};
use walkreach::{fk, parse_amc, parse_asf, parse_bvh, ParseError, Skeleton, Units};

/// What a reader is fed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Target {
    Asf,
    Amc,
    Bvh,
    Path,
    Scene,
}

impl Target {
    pub const ALL: [Target; 5] = [
        Target::Asf,
        Target::Amc,
        Target::Bvh,
        Target::Path,
        Target::Scene,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Target::Asf => "asf",
            Target::Amc => "amc",
            Target::Bvh => "bvh",
            Target::Path => "path",
            Target::Scene => "scene",
        }
    }

    pub fn parse(name: &str) -> Option<Target> {
        Target::ALL.into_iter().find(|t| t.name() == name)
    }
}

/// The real files mutated: the default library's walker (ASF and its clips), the BVH test files,
/// the hostile regression files, a path; and CMU's files beside the project when they are there
/// (read, never copied).
pub struct Seeds {
    pub asf: Vec<String>,
    /// (AMC text, index into `skeletons`).
    pub amc: Vec<(String, usize)>,
    pub skeletons: Vec<Skeleton>,
    pub bvh: Vec<String>,
    pub path: Vec<String>,
    pub scene: Vec<String>,
}

fn read_dir(dir: &Path, ext: &str) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .map(|d| d.flatten().map(|e| e.path()).collect())
        .unwrap_or_default();
    v.retain(|p| p.extension().is_some_and(|e| e == ext));
    v.sort();
    v
}

/// The start of a clip: the header and its first `frames` frames (so a mutated clip parses in
/// microseconds, and a million of them in minutes).
fn first_frames(text: &str, frames: usize) -> String {
    let mut out = String::new();
    let mut seen = 0;
    for line in text.lines() {
        let t = line.trim();
        if !t.is_empty() && t.bytes().all(|b| b.is_ascii_digit()) {
            seen += 1;
            if seen > frames {
                break;
            }
        }
        out.push_str(line);
        out.push('\n');
    }
    out
}

/// The first `frames` frames of a BVH (its MOTION's `Frames:` line set to match).
fn first_bvh_frames(text: &str, frames: usize) -> String {
    let Some(at) = text.find("Frame Time") else {
        return text.to_string();
    };
    let end = text[at..].find('\n').map_or(text.len(), |k| at + k + 1);
    let (head, body) = text.split_at(end);
    let rows: Vec<&str> = body
        .lines()
        .filter(|l| !l.trim().is_empty())
        .take(frames)
        .collect();
    let head = match head.find("Frames:") {
        Some(k) => {
            let line_end = head[k..].find('\n').map_or(head.len(), |e| k + e);
            format!("{}Frames: {}{}", &head[..k], rows.len(), &head[line_end..])
        }
        None => head.to_string(),
    };
    format!("{head}{}\n", rows.join("\n"))
}

impl Seeds {
    /// `root`: the crate's directory (`CARGO_MANIFEST_DIR`).
    pub fn load(root: &Path) -> Seeds {
        let clips = root.join("../public/clips");
        let hostile = root.join("tests/data/hostile");
        let bvh_dir = root.join("tests/data/bvh");
        let read = |p: &Path| std::fs::read_to_string(p).unwrap_or_default();
        let mut asf = Vec::new();
        let mut amc = Vec::new();
        let mut skeletons = Vec::new();
        let mut add_library = |dir: &Path, asf_name: &str, clip_names: Option<&[&str]>| {
            let text = read(&dir.join(asf_name));
            let Ok(s) = parse_asf(asf_name, &text) else {
                return;
            };
            asf.push(text);
            let at = skeletons.len();
            skeletons.push(s);
            let files = match clip_names {
                Some(names) => names.iter().map(|n| dir.join(n)).collect(),
                None => read_dir(dir, "amc"),
            };
            for p in files {
                amc.push((first_frames(&read(&p), 3), at));
            }
        };
        add_library(&clips, "walker.asf", None);
        let cmu = root.join("../../shared/clips/cmu");
        if cmu.join("16.asf").exists() {
            add_library(&cmu, "16.asf", Some(&["16_08.amc", "16_15.amc"]));
        }
        for p in read_dir(&hostile, "asf") {
            asf.push(read(&p));
        }
        let tiny = skeletons.len();
        if let Ok(s) = parse_asf("tiny.asf", &read(&hostile.join("units_before_root.asf"))) {
            skeletons.push(s);
            for p in read_dir(&hostile, "amc") {
                amc.push((read(&p), tiny));
            }
        }
        let bvh = read_dir(&bvh_dir, "bvh")
            .iter()
            .map(|p| first_bvh_frames(&read(p), 3))
            .collect();
        let path = vec![
            r#"{"points": [[0, 0], [1.5, 0.25], [3, 1], [4, 3]]}"#.to_string(),
            r#"{"points": [[-2, 1e-3], [2, 0]]}"#.to_string(),
        ];
        let scene = vec![
            walkreach::scene::Scene::new(vec![
                walkreach::scene::Task::Walk {
                    path: vec![[0.0, 0.0], [0.0, 2.5], [1.0, 4.0]],
                },
                walkreach::scene::Task::Reach {
                    target: [1.8, 1.0, 7.5],
                    hand: walkreach::reach::Hand::Auto,
                    path: Some(vec![[1.0, 4.0], [1.5, 7.0]]),
                },
                walkreach::scene::Task::Stand { seconds: 1.5 },
            ])
            .to_json(),
            r#"{"format": "walkreach scene", "version": 1, "tasks": [{"reach": {"target": [0, 1, 2], "hand": "left"}}]}"#.to_string(),
            // Version 2: the graph's settings and a clip list, one clip embedded.
            {
                use walkreach::scene::{sha256_hex, ClipKind, SceneClip, SceneGraph};
                let mut s = walkreach::scene::Scene::new(vec![walkreach::scene::Task::Walk {
                    path: vec![[0.0, 0.0], [0.0, 2.5]],
                }]);
                let text = "1\nroot 0 0 0 0 0 0\n";
                s.graph = Some(SceneGraph {
                    clips: vec!["walk".into(), "mine".into()],
                    options: walkreach::info::GraphOptions {
                        fps: Some(30.0),
                        threshold_cm: Some(5.0),
                        weights: Some(vec![1.0, 0.5]),
                        ..Default::default()
                    },
                });
                let clip = |name: &str, kind, embedded: Option<&str>| SceneClip {
                    name: name.into(),
                    kind,
                    sha256: sha256_hex(embedded.unwrap_or(name)),
                    fps: None,
                    units: None,
                    skeleton: None,
                    embedded: embedded.map(str::to_string),
                };
                let mut mine = clip("mine.amc", ClipKind::Amc, Some(text));
                mine.skeleton = Some("walker.asf".into());
                mine.fps = Some(120.0);
                let mut bvh = clip("take.bvh", ClipKind::Bvh, None);
                bvh.units = Some("cm".into());
                s.clips = Some(vec![clip("walker.asf", ClipKind::Asf, None), mine, bvh]);
                s.to_json()
            },
        ];
        Seeds {
            asf,
            amc,
            skeletons,
            bvh,
            path,
            scene,
        }
    }
}

/// Numbers that break readers: limits of integers and floats, tiny and huge, signs, not numbers.
const NUMBERS: &[&str] = &[
    "0",
    "-0",
    "1",
    "-1",
    "1e308",
    "-1e308",
    "1e-320",
    "1e-300",
    "1e300",
    "nan",
    "inf",
    "-inf",
    "9223372036854775807",
    "-9223372036854775808",
    "18446744073709551616",
    "4294967296",
    "1e6",
    "0.0001",
    "99999999999999999999999999",
    "1e999",
    "0x10",
    "1,5",
    "--1",
    ".",
    "e5",
];

/// Words from the formats, to put where they do not belong.
const WORDS: &[&str] = &[
    ":root",
    ":bonedata",
    ":hierarchy",
    ":units",
    "begin",
    "end",
    "root",
    "dof",
    "limits",
    "(-inf",
    "inf)",
    "(",
    ")",
    "axis",
    "XYZ",
    "direction",
    "length",
    "HIERARCHY",
    "ROOT",
    "JOINT",
    "End",
    "Site",
    "{",
    "}",
    "OFFSET",
    "CHANNELS",
    "MOTION",
    "Frames:",
    "Frame Time:",
    "Xposition",
    "Zrotation",
    "\"points\"",
    "[",
    "]",
    ",",
    "null",
    "true",
    "\u{feff}",
    "\0",
];

/// One mutation of `text` (byte-level or structural); `other` is another seed for splicing.
fn mutate_once(rng: &mut ChaCha8Rng, text: &mut Vec<u8>, other: &[u8]) {
    let len = text.len();
    let at = |rng: &mut ChaCha8Rng, n: usize| if n == 0 { 0 } else { rng.random_range(0..n) };
    match rng.random_range(0..12u32) {
        // A byte flipped, inserted or deleted.
        0 => {
            if len > 0 {
                let k = at(rng, len);
                text[k] ^= 1 << rng.random_range(0..8);
            }
        }
        1 => {
            let k = at(rng, len + 1);
            text.insert(k, rng.random());
        }
        2 => {
            if len > 0 {
                let k = at(rng, len);
                let n = rng.random_range(1..=16.min(len - k));
                text.drain(k..k + n);
            }
        }
        // A number token replaced by one that breaks readers.
        3..=5 => {
            let starts: Vec<usize> = (0..len)
                .filter(|&k| {
                    (text[k].is_ascii_digit() || text[k] == b'-')
                        && (k == 0 || text[k - 1].is_ascii_whitespace())
                })
                .collect();
            if let Some(&k) = starts.get(at(rng, starts.len())) {
                let end = (k..len)
                    .find(|&e| text[e].is_ascii_whitespace())
                    .unwrap_or(len);
                let with = NUMBERS[at(rng, NUMBERS.len())];
                text.splice(k..end, with.bytes());
            }
        }
        // A word of the formats put somewhere.
        6 => {
            let k = at(rng, len + 1);
            let w = WORDS[at(rng, WORDS.len())];
            text.splice(k..k, format!(" {w} ").into_bytes());
        }
        // Lines duplicated, deleted, swapped.
        7..=9 => {
            let mut lines: Vec<Vec<u8>> = text.split(|&b| b == b'\n').map(|l| l.to_vec()).collect();
            let n = lines.len();
            if n > 1 {
                let (i, j) = (at(rng, n), at(rng, n));
                match rng.random_range(0..3u32) {
                    0 => {
                        let copies = if rng.random_bool(0.1) { 200 } else { 1 };
                        for _ in 0..copies {
                            lines.insert(j, lines[i].clone());
                        }
                    }
                    1 => {
                        lines.remove(i);
                    }
                    _ => lines.swap(i, j),
                }
                *text = lines.join(&b'\n');
            }
        }
        // Cut short.
        10 => {
            let k = at(rng, len + 1);
            text.truncate(k);
        }
        // Spliced with another seed.
        _ => {
            if !other.is_empty() {
                let k = at(rng, len + 1);
                let (a, b) = (at(rng, other.len()), at(rng, other.len()));
                let (a, b) = (a.min(b), a.max(b).min(a + 4096));
                text.splice(k..k, other[a..b].iter().copied());
            }
        }
    }
}

/// One input for `target`: a seed with 1–8 mutations, or now and then random bytes. For AMC,
/// the skeleton it is read against.
pub fn input(rng: &mut ChaCha8Rng, seeds: &Seeds, target: Target) -> (String, usize) {
    let (pool, skeleton): (Vec<&str>, Vec<usize>) = match target {
        Target::Asf => (seeds.asf.iter().map(String::as_str).collect(), vec![]),
        Target::Amc => seeds.amc.iter().map(|(t, s)| (t.as_str(), *s)).unzip(),
        Target::Bvh => (seeds.bvh.iter().map(String::as_str).collect(), vec![]),
        Target::Path => (seeds.path.iter().map(String::as_str).collect(), vec![]),
        Target::Scene => (seeds.scene.iter().map(String::as_str).collect(), vec![]),
    };
    let k = rng.random_range(0..pool.len());
    let other = pool[rng.random_range(0..pool.len())].as_bytes();
    let mut text = if rng.random_bool(0.02) {
        let mut b = vec![0u8; rng.random_range(0..512)];
        rng.fill_bytes(&mut b);
        b
    } else {
        pool[k].as_bytes().to_vec()
    };
    for _ in 0..rng.random_range(1..=8) {
        mutate_once(rng, &mut text, other);
    }
    (
        String::from_utf8_lossy(&text).into_owned(),
        skeleton.get(k).copied().unwrap_or(0),
    )
}

/// The longest error message a reader may give (the file's name and line, the words, and at
/// most a few clipped tokens).
pub const MAX_MESSAGE: usize = 1200;

/// Lines of `text` as the BVH reader counts them: a lone CR ends a line too (old Mac files).
fn bvh_lines(text: &str) -> usize {
    let b = text.as_bytes();
    let ends = (0..b.len())
        .filter(|&i| b[i] == b'\n' || (b[i] == b'\r' && b.get(i + 1) != Some(&b'\n')))
        .count();
    let tail = !b.is_empty() && !matches!(b[b.len() - 1], b'\n' | b'\r');
    ends + usize::from(tail)
}

fn check_error(e: &ParseError, lines: usize) -> Result<(), String> {
    let lines = lines.max(1);
    if e.line == 0 || e.line > lines {
        return Err(format!(
            "error names line {} of a {lines}-line file: {e}",
            e.line
        ));
    }
    let m = e.to_string();
    if m.len() > MAX_MESSAGE {
        return Err(format!(
            "a {}-byte message: {}…",
            m.len(),
            &m[..200.min(m.len())]
        ));
    }
    Ok(())
}

/// Forward kinematics of a clip's first frames: every position finite in `f32`.
fn check_poses(s: &Skeleton, m: &walkreach::Motion) -> Result<(), String> {
    if m.values.iter().any(|v| !v.is_finite()) {
        return Err("a channel value is not finite".into());
    }
    let mut head = m.clone();
    head.frames = m.frames.min(4);
    head.values.truncate(head.frames * head.channels);
    let p = fk::forward(s, &fk::local_poses(s, &head));
    if p.positions.iter().any(|v| !v.is_finite()) {
        return Err("a joint position is not finite (in f32)".into());
    }
    Ok(())
}

/// Feeds `text` to `target`'s reader and checks what it answers.
pub fn run(seeds: &Seeds, target: Target, text: &str, skeleton: usize) -> Result<(), String> {
    match target {
        Target::Asf => match parse_asf("f.asf", text) {
            Ok(s) => {
                if s.bones.len() > walkreach::limits::MAX_BONES {
                    return Err(format!("{} bones read", s.bones.len()));
                }
                let rest = walkreach::Motion {
                    name: "rest".into(),
                    file: "rest".into(),
                    fps: 30.0,
                    frames: 1,
                    channels: s.channel_count(),
                    values: vec![0.0; s.channel_count()],
                };
                check_poses(&s, &rest)
            }
            Err(e) => check_error(&e, text.lines().count()),
        },
        Target::Amc => {
            let s = &seeds.skeletons[skeleton];
            match parse_amc("f.amc", text, s, 120.0) {
                Ok(m) => {
                    if m.frames * s.joint_count() > walkreach::limits::MAX_POSE_CELLS {
                        return Err(format!("{} frames read", m.frames));
                    }
                    check_poses(s, &m)
                }
                Err(e) => check_error(&e, text.lines().count()),
            }
        }
        Target::Bvh => match parse_bvh("f.bvh", text) {
            Ok(b) => {
                for units in Units::ALL {
                    let s = b.to_skeleton(units);
                    let m = b.to_motion(units);
                    check_poses(&s, &m)?;
                }
                Ok(())
            }
            Err(e) => check_error(&e, bvh_lines(text)),
        },
        Target::Scene => match walkreach::scene::Scene::read("f.walkreach.json", text) {
            // What it reads it writes and reads back as the same scene.
            Ok(scene) => match walkreach::scene::Scene::read("again", &scene.to_json()) {
                Ok(again) if again == scene => Ok(()),
                Ok(_) => Err("read back as another scene".into()),
                Err(e) => Err(format!("its own file refused: {e}")),
            },
            Err(e) => {
                let m = e.to_string();
                if m.len() > MAX_MESSAGE {
                    return Err(format!("a {}-byte message", m.len()));
                }
                Ok(())
            }
        },
        Target::Path => match walkreach::plan::parse_path_file(text) {
            Ok(points) => match walkreach::plan::FloorPath::new(&points) {
                Ok(p) if !p.length().is_finite() => Err("a path of infinite length".into()),
                _ => Ok(()),
            },
            Err(_) => Ok(()),
        },
    }
}

/// A seeded generator for input `i` of `target` (the same inputs on every machine).
pub fn rng(seed: u64, target: Target, i: u64) -> ChaCha8Rng {
    let mut r = ChaCha8Rng::seed_from_u64(seed ^ ((target as u64) << 56));
    r.set_stream(i);
    r
}

/// Runs input `i` under `catch_unwind`: a panic is a finding too.
pub fn run_caught(
    seeds: &Seeds,
    target: Target,
    text: &str,
    skeleton: usize,
) -> Result<(), String> {
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        run(seeds, target, text, skeleton)
    })) {
        Ok(r) => r,
        Err(p) => Err(format!(
            "panic: {}",
            p.downcast_ref::<String>()
                .map(String::as_str)
                .or_else(|| p.downcast_ref::<&str>().copied())
                .unwrap_or("?")
        )),
    }
}
