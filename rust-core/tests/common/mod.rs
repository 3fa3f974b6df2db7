//! Shared helpers for the integration tests.
#![allow(clippy::disallowed_methods)] // native-only test code: the standard library's math is fine here
#![allow(dead_code)]

use std::path::PathBuf;

/// `../shared/clips/cmu` beside the repository, if present. Tests that need it call
/// [`cmu_or_skip`] and return early with a plain line when it is missing.
pub fn cmu_dir() -> Option<PathBuf> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../shared/clips/cmu");
    dir.join("16.asf").exists().then_some(dir)
}

pub fn cmu_or_skip(test: &str) -> Option<PathBuf> {
    let d = cmu_dir();
    if d.is_none() {
        println!("skipped {test}: ../shared/clips/cmu not found (the CMU clips are not in this checkout)");
    }
    d
}

pub fn read(dir: &std::path::Path, name: &str) -> String {
    std::fs::read_to_string(dir.join(name)).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// CMU subject 16's skeleton and its walks `16_{n}.amc` for n in `range` (120 fps).
pub fn cmu_walks(
    dir: &std::path::Path,
    range: std::ops::RangeInclusive<u32>,
) -> (walkreach::Skeleton, Vec<walkreach::Motion>) {
    let s = walkreach::parse_asf("16.asf", &read(dir, "16.asf")).unwrap();
    let ms = range
        .map(|n| {
            let f = format!("16_{n}.amc");
            walkreach::parse_amc(&f, &read(dir, &f), &s, 120.0).unwrap()
        })
        .collect();
    (s, ms)
}

/// The skeleton of a BVH test file (`tests/data/bvh`) in `units`.
pub fn bvh_skeleton(name: &str, units: walkreach::Units) -> walkreach::Skeleton {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/bvh")
        .join(name);
    walkreach::parse_bvh(name, &std::fs::read_to_string(p).unwrap())
        .unwrap()
        .to_skeleton(units)
}

/// One frame of `s`: its rest pose turned a little at every dof (a bent arm, a leant spine),
/// inside the file's limits (an ASF's) so that an arm chain starts from this very pose, the root
/// 1 m above the origin.
pub fn turned_rest_pose(s: &walkreach::Skeleton) -> walkreach::Motion {
    let mut m = walkreach::Motion {
        name: "pose".into(),
        file: "pose".into(),
        fps: 30.0,
        frames: 1,
        channels: s.channel_count(),
        values: vec![0.0; s.channel_count()],
    };
    for (i, v) in m.values.iter_mut().enumerate() {
        *v = 0.15 * ((i as f64 * 1.7).sin());
    }
    for (b, o) in s.bones.iter().zip(s.channel_offsets()) {
        for (k, &(lo, hi)) in b.limits.iter().enumerate() {
            m.values[o + k] = m.values[o + k].clamp(lo, hi);
        }
    }
    for (k, c) in s.root.order.iter().enumerate() {
        if !c.is_rotation() {
            m.values[k] = if *c == walkreach::skeleton::Channel::Ty {
                1.0
            } else {
                0.0
            };
        }
    }
    m
}

/// The analysis of clips `ms` on `s` and their pruned motion graph at 5 cm (default options).
pub fn graph_of(
    s: &walkreach::Skeleton,
    ms: &[walkreach::Motion],
) -> (walkreach::graph::Analysis, walkreach::graph::MotionGraph) {
    use walkreach::graph::{analyse, GraphParams, Silent};
    let clips: Vec<_> = ms.iter().map(|m| (s, m)).collect();
    let an = analyse(&clips, &GraphParams::default(), &mut Silent).unwrap();
    let mg = an.graph(5.0, &mut Silent).unwrap();
    (an, mg)
}

/// The clips of the default library (`public/clips`, made by `walkreach synth`).
pub const LIBRARY_CLIPS: [&str; 10] = [
    "idle",
    "start",
    "stop",
    "walk_slow",
    "walk_normal",
    "walk_fast",
    "veer_left",
    "veer_right",
    "turn_left_90",
    "turn_right_90",
];

/// `public/clips` of this checkout.
pub fn library_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../public/clips")
}

/// The default library's skeleton and its [`LIBRARY_CLIPS`] (120 fps AMC).
pub fn default_library() -> (walkreach::Skeleton, Vec<walkreach::Motion>) {
    let dir = library_dir();
    let s = walkreach::parse_asf("walker.asf", &read(&dir, "walker.asf")).unwrap();
    let ms = LIBRARY_CLIPS
        .iter()
        .map(|n| {
            let f = format!("{n}.amc");
            walkreach::parse_amc(&f, &read(&dir, &f), &s, 120.0).unwrap()
        })
        .collect();
    (s, ms)
}

/// A tiny valid skeleton: root → hip (no dof) → thigh (rx ry rz) → shin (rx), and root → spine (rz).
pub const TINY_ASF: &str = "\
# a comment
:version 1.10
:name tiny
:units
  mass 1.0
  length 1.0
  angle deg
:documentation
  two legs are too many
:root
   order TX TY TZ RX RY RZ
   axis XYZ
   position 0 0 0
   orientation 0 0 0
:bonedata
  begin
     id 1
     name hip
     direction 1 0 0
     length 3
     axis 0 0 0  XYZ
  end
  begin
     id 2
     name thigh
     direction 0 -1 0
     length 10
     axis 0 0 0 XYZ
    dof rx ry rz
    limits (-160.0 20.0)
           (-70.0 70.0)
           (-60.0 70.0)
  end
  begin
     id 3
     name shin
     direction 0 -1 0
     length 10
     axis 0 0 0 XYZ
    dof rx
    limits (-10.0 170.0)
  end
  begin
     id 4
     name spine
     direction 0 1 0
     length 5
     axis 0 0 0 XYZ
    dof rz
    limits (-inf inf)
  end
:hierarchy
  begin
    root hip spine
    hip thigh
    thigh shin
  end
";

/// Two frames for [`TINY_ASF`].
pub const TINY_AMC: &str = "\
#!OML:ASF tiny.asf
:FULLY-SPECIFIED
:DEGREES
1
root 0 20 0 0 0 0
thigh 0 0 0
shin 0
spine 0
2
shin 90
spine 1.5e-014
root 1 20 0 0 90 0
thigh -90 0 0
";

/// The test oracle for the planner: every walk of horizon `h` from every start, played with
/// the search's own scoring; the least f and its walk (ties: the lexicographically least walk).
pub fn exhaustive_first_horizon(
    g: &walkreach::plan::PlanGraph,
    t: &walkreach::plan::Target,
    h: walkreach::plan::Horizon,
) -> Option<(f64, Vec<usize>)> {
    let walks = walkreach::plan::Walks::new(g, t);
    let mut best: Option<(f64, Vec<usize>)> = None;
    let mut stack: Vec<(walkreach::plan::WalkAt, Vec<usize>)> = g
        .starts
        .iter()
        .map(|&e| (walks.start(e, h), vec![e]))
        .collect();
    while let Some((at, w)) = stack.pop() {
        if walks.complete(&at, h) {
            if best
                .as_ref()
                .is_none_or(|b| at.f() < b.0 || (at.f() == b.0 && w < b.1))
            {
                best = Some((at.f(), w));
            }
            continue;
        }
        for e in walks.next_edges(&at) {
            let mut w2 = w.clone();
            w2.push(e);
            stack.push((walks.play(&at, e, h), w2));
        }
    }
    best
}

/// The README's four paths and `n` seeded ones.
pub fn paths(n: usize) -> Vec<(String, Vec<(f64, f64)>)> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../tools/paths");
    let mut out: Vec<(String, Vec<(f64, f64)>)> = ["line", "corner", "s", "circle"]
        .iter()
        .map(|name| {
            let v: serde_json::Value =
                serde_json::from_str(&read(&dir, &format!("{name}.json"))).unwrap();
            let pts = v["points"]
                .as_array()
                .unwrap()
                .iter()
                .map(|p| (p[0].as_f64().unwrap(), p[1].as_f64().unwrap()))
                .collect();
            (name.to_string(), pts)
        })
        .collect();
    out.extend(
        walkreach::plan::suite::suite(n, 1)
            .into_iter()
            .map(|sp| (sp.name, sp.points)),
    );
    out
}

/// A library's graph, its search graph and what holding its feet needs.
pub struct WalkLibrary {
    pub s: walkreach::Skeleton,
    pub an: walkreach::graph::Analysis,
    pub mg: walkreach::graph::MotionGraph,
    pub pg: walkreach::plan::PlanGraph,
    pub feet: walkreach::footskate::FootCleanup,
}

impl WalkLibrary {
    pub fn of(s: walkreach::Skeleton, ms: &[walkreach::Motion]) -> WalkLibrary {
        use walkreach::footskate::{CleanParams, FootCleanup};
        let (an, mg) = graph_of(&s, ms);
        let pg = walkreach::plan::PlanGraph::new(&an, &mg);
        let feet = FootCleanup::new(&s, &an, CleanParams::default()).unwrap();
        WalkLibrary {
            s,
            an,
            mg,
            pg,
            feet,
        }
    }
}

/// Mutations of a valid file for the hostile-input tests: per op, delete, duplicate or replace
/// a line, or splice junk into its middle.
pub fn mutate(text: &str, ops: &[(u8, usize, String)]) -> String {
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    for (op, at, junk) in ops {
        if lines.is_empty() {
            break;
        }
        let i = at % lines.len();
        match op % 4 {
            0 => {
                lines.remove(i);
            }
            1 => {
                let l = lines[i].clone();
                lines.insert(i, l);
            }
            2 => lines[i] = junk.clone(),
            _ => {
                let at = lines[i]
                    .char_indices()
                    .nth(lines[i].chars().count() / 2)
                    .map_or(0, |c| c.0);
                lines[i].insert_str(at, junk);
            }
        }
    }
    lines.join("\n")
}
