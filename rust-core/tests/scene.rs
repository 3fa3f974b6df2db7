//! Scenes (issue 14 §1, §4): a scene file read and written back is the same scene and plans
//! to the same motion; several tasks make one continuous motion, with no jump between tasks
//! larger than the source clips' own largest frame-to-frame change; files that are not scenes,
//! newer scenes and bad tasks are refused in words.
#![allow(clippy::disallowed_methods)] // native-only test code: the standard library's math is fine here

mod common;
use common::*;
use walkreach::fk::{local_poses, resample, LocalPoses};
use walkreach::graph::Silent;
use walkreach::reach::{Hand, ReachResult};
use walkreach::scene::plan::{plan_scene, SceneParams, ScenePlan};
use walkreach::scene::{Scene, SceneError, Task};

fn plan(lib: &WalkLibrary, scene: &Scene) -> Result<ScenePlan, SceneError> {
    plan_scene(
        &lib.s,
        &lib.an,
        &lib.mg,
        &lib.pg,
        scene,
        &SceneParams::default(),
        &mut Silent,
    )
}

/// The largest frame-to-frame change of the root (m) and of any joint's local rotation (rad)
/// over frames [from, to) of `m`.
fn largest_steps(m: &LocalPoses, from: usize, to: usize) -> (f64, f64) {
    let (mut root, mut joint) = (0.0f64, 0.0f64);
    for f in from.max(1)..to {
        root = root.max(m.root[f].distance(m.root[f - 1]));
        for j in 0..m.joints {
            let (a, b) = (m.local[(f - 1) * m.joints + j], m.local[f * m.joints + j]);
            joint = joint.max(a.angle_between(b));
        }
    }
    (root, joint)
}

/// The source clips' own largest steps at the working rate (30 fps).
fn source_steps(lib: &WalkLibrary, ms: &[walkreach::Motion]) -> (f64, f64) {
    ms.iter().fold((0.0, 0.0), |(r, j), m| {
        let lp = resample(&local_poses(&lib.s, m), 30.0);
        let (a, b) = largest_steps(&lp, 0, lp.frames);
        (r.f64_max(a), j.f64_max(b))
    })
}

trait Max {
    fn f64_max(self, o: f64) -> f64;
}
impl Max for f64 {
    fn f64_max(self, o: f64) -> f64 {
        self.max(o)
    }
}

/// Checks the seams between `p`'s tasks against the source clips' steps.
fn seams_hold(p: &ScenePlan, limit: (f64, f64), what: &str) {
    for (k, t) in p.tasks.iter().enumerate().skip(1) {
        assert_eq!(t.from, p.tasks[k - 1].to, "{what}: tasks tile the motion");
        let (root, joint) = largest_steps(&p.motion, t.from, t.from + 1);
        assert!(
            root <= limit.0 + 1e-9,
            "{what}: task {} starts {root} m from the last frame (clips: {})",
            k + 1,
            limit.0
        );
        assert!(
            joint <= limit.1 + 1e-9,
            "{what}: task {} turns a joint {joint} rad (clips: {})",
            k + 1,
            limit.1
        );
    }
    assert_eq!(p.tasks.last().unwrap().to, p.motion.frames, "{what}");
    assert!(
        p.motion.root.iter().all(|r| r.is_finite()) && p.motion.local.iter().all(|q| q.is_finite())
    );
}

fn walk(points: &[(f64, f64)]) -> Task {
    Task::Walk {
        path: points.iter().map(|&(x, z)| [x, z]).collect(),
    }
}

/// The docs' example: a walk, a reach where the walk ends, a stand, a walk on.
fn walk_reach_stand_walk() -> Scene {
    Scene::new(vec![
        walk(&[(0.0, 0.0), (0.0, 2.5), (1.0, 4.0)]),
        Task::Reach {
            target: [1.8, 1.0, 7.5],
            hand: Hand::Auto,
            path: None,
        },
        Task::Stand { seconds: 1.5 },
        walk(&[(1.7, 7.6), (1.9, 9.0), (3.0, 10.5)]),
    ])
}

#[test]
fn three_tasks_make_one_continuous_motion() {
    let (s, ms) = default_library();
    let lib = WalkLibrary::of(s, &ms);
    let limit = source_steps(&lib, &ms);
    let scene = walk_reach_stand_walk();
    let p = plan(&lib, &scene).unwrap();
    assert_eq!(p.tasks.len(), 4);
    seams_hold(&p, limit, "walk, reach, stand, walk");
    let r = p.tasks[1].reach.unwrap();
    assert_eq!(r.result, ReachResult::Reached);
    assert!(r.error_mm.unwrap() < 10.0, "{r:?}");
    // The stand lasts its time and stands.
    let stand = &p.tasks[2];
    assert!((stand.to - stand.from) as f64 >= 1.5 * 30.0);
    let moved = p.motion.root[stand.to - 1].distance(p.motion.root[stand.from]);
    assert!(moved < 0.15, "the stand moved {moved} m");
    // The last walk follows its path.
    assert!(
        p.tasks[3].mean_deviation_cm.unwrap() < 15.0,
        "{:?}",
        p.tasks[3]
    );
}

#[test]
fn a_scene_saved_and_opened_again_plans_to_the_same_motion() {
    let (s, ms) = default_library();
    let lib = WalkLibrary::of(s, &ms);
    let scene = Scene::new(vec![
        walk(&[(0.0, 0.0), (0.5, 3.0)]),
        Task::Stand { seconds: 1.0 },
        walk(&[(0.5, 3.0), (-1.0, 5.0)]),
    ]);
    let text = scene.to_json();
    let again = Scene::read("s.walkreach.json", &text).unwrap();
    assert_eq!(again, scene);
    let (a, b) = (plan(&lib, &scene).unwrap(), plan(&lib, &again).unwrap());
    assert_eq!(a, b);
    // To the bit.
    assert!(a
        .motion
        .root
        .iter()
        .zip(&b.motion.root)
        .all(|(x, y)| x.to_array().map(f64::to_bits) == y.to_array().map(f64::to_bits)));
}

#[test]
fn seeded_scenes_of_walks_are_continuous() {
    // Walks along the seeded suite's paths, each moved on to start where the last ended and
    // turned the way the character faces there is not asked: the scene's paths are as drawn.
    let (s, ms) = default_library();
    let lib = WalkLibrary::of(s, &ms);
    let limit = source_steps(&lib, &ms);
    let suite = walkreach::plan::suite::suite(6, 11);
    for (k, pair) in suite.chunks(2).enumerate() {
        // The second path goes on from the first's end, set off the way the first ended.
        let a = &pair[0].points;
        let end = *a.last().unwrap();
        let before = a[a.len() - 2];
        let d = ((end.0 - before.0), (end.1 - before.1));
        let n = d.0.hypot(d.1);
        let b: Vec<(f64, f64)> = (0..5)
            .map(|i| {
                let t = i as f64 * 0.8;
                (
                    end.0 + d.0 / n * t + 0.2 * (i as f64).powi(2) * d.1 / n,
                    end.1 + d.1 / n * t - 0.2 * (i as f64).powi(2) * d.0 / n,
                )
            })
            .collect();
        let scene = Scene::new(vec![walk(a), walk(&b)]);
        let p = plan(&lib, &scene).unwrap();
        seams_hold(&p, limit, &format!("seeded scene {k}"));
        assert_eq!(
            plan(&lib, &scene).unwrap(),
            p,
            "seeded scene {k}: deterministic"
        );
    }
}

#[test]
fn files_that_are_not_scenes_or_are_newer_or_bad_are_refused_in_words() {
    let good = Scene::new(vec![walk(&[(0.0, 0.0), (0.0, 2.0)])]).to_json();
    let cases: Vec<(String, &str)> = vec![
        ("{\"points\": [[0, 0], [0, 2]]}".into(), "not a walkreach scene"),
        ("{\"format\": \"walkreach scene\", \"version\": 7, \"tasks\": [], \"clips\": 3}".into(), "newer walkreach (scene version 7)"),
        (good.replace("\"tasks\"", "\"taskz\""), "unknown field `taskz`"),
        // A long message keeps where it went wrong.
        (good.replace("\"tasks\"", "\"taskz\""), "at line 4 column 9"),
        ("{\"format\": \"walkreach scene\",\n \"version\": 1,\n \"tasks\": [".into(), "line 3 column"),
        (good.replace("\"walk\"", "\"fly\""), "unknown variant `fly`"),
        ("{\"format\": \"walkreach scene\", \"version\": 1, \"tasks\": [{\"stand\": {\"seconds\": -1}}]}".into(), "task 1 (stand): a stand lasts more than 0"),
        ("{\"format\": \"walkreach scene\", \"version\": 1, \"tasks\": [{\"walk\": {\"path\": [[0, 0]]}}]}".into(), "task 1 (walk): a path needs 2"),
        ("{\"format\": \"walkreach scene\", \"version\": 1, \"tasks\": []}".into(), "no tasks"),
    ];
    for (text, words) in cases {
        let e = Scene::read("x.walkreach.json", &text)
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("x.walkreach.json: ") && e.contains(words),
            "{words}: {e}"
        );
    }
    // Planned, a task that cannot be done names itself.
    let (s, ms) = default_library();
    let lib = WalkLibrary::of(s, &ms);
    let far = Scene::new(vec![
        walk(&[(0.0, 0.0), (0.0, 2.0)]),
        Task::Reach {
            target: [0.0, 4.0, 3.0],
            hand: Hand::Auto,
            path: None,
        },
    ]);
    let e = plan(&lib, &far).unwrap_err().to_string();
    assert!(e.starts_with("task 2 (reach): "), "{e}");
}

/// Checks that each task's pieces tile its frames, in order, one piece per motion-graph edge
/// its walk plays (as many frames as the graph plays of it, named by the graph's clips), and a
/// reach's own frames as one last piece.
fn pieces_hold(lib: &WalkLibrary, p: &ScenePlan, what: &str) {
    use walkreach::graph::Edge;
    use walkreach::scene::plan::PieceKind;
    let name = |c: usize| lib.an.clips[c].name.as_str();
    for (k, t) in p.tasks.iter().enumerate() {
        let what = format!("{what}, task {} ({})", k + 1, t.kind);
        let pieces = &t.pieces;
        assert!(!pieces.is_empty(), "{what}: no pieces");
        assert_eq!(
            pieces[0].from, t.from,
            "{what}: the first piece starts the task"
        );
        assert_eq!(
            pieces.last().unwrap().to,
            t.to,
            "{what}: the last piece ends it"
        );
        for w in pieces.windows(2) {
            assert_eq!(w[0].to, w[1].from, "{what}: pieces are contiguous: {w:?}");
        }
        assert!(
            pieces.iter().all(|x| x.from < x.to),
            "{what}: an empty piece"
        );
        let edges = walkreach::plan::source_edges(&lib.pg, &t.edges);
        let played: Vec<_> = pieces
            .iter()
            .filter(|x| x.kind != PieceKind::Reach)
            .collect();
        let reach = pieces.iter().filter(|x| x.kind == PieceKind::Reach).count();
        if t.kind == "reach" {
            assert_eq!(reach, 1, "{what}: one reach piece");
            let last = pieces.last().unwrap();
            assert_eq!(last.kind, PieceKind::Reach, "{what}: the reach comes last");
            let hand = format!("{:?}", t.reach.unwrap().hand.unwrap()).to_lowercase();
            assert_eq!(last.label, format!("reach ({hand} hand)"), "{what}");
        } else {
            assert_eq!(reach, 0, "{what}: a reach piece");
        }
        // What the pieces should be, from the edges: each transition one piece, each run of
        // clip edges that goes on in the same clip (one edge's end frame the next one's start)
        // one piece; a reach's walk is cut at the placement, inside its last piece.
        #[allow(clippy::type_complexity)]
        let mut want: Vec<(
            PieceKind,
            String,
            Option<usize>,
            Option<usize>,
            usize,
            Option<[usize; 2]>,
        )> = Vec::new();
        for &e in &edges {
            let frames = lib.mg.edge_frames(&lib.an, e).frames;
            match lib.mg.graph[e] {
                Edge::Clip { clip, start, end } => {
                    assert_eq!(end - start, frames);
                    match want.last_mut() {
                        Some(w) if w.2 == Some(clip) && w.5.is_some_and(|s| s[1] == start) => {
                            w.4 += frames;
                            w.5 = Some([w.5.unwrap()[0], end]);
                        }
                        _ => want.push((
                            PieceKind::Clip,
                            name(clip).to_string(),
                            Some(clip),
                            None,
                            frames,
                            Some([start, end]),
                        )),
                    }
                }
                Edge::Transition { index } => {
                    let c = &lib.mg.transitions[index].candidate;
                    let label = format!("{} → {}", name(c.from), name(c.to));
                    want.push((
                        PieceKind::Transition,
                        label,
                        None,
                        Some(index),
                        frames,
                        None,
                    ));
                }
            }
        }
        if t.kind == "reach" {
            assert!(
                played.len() <= want.len(),
                "{what}: more pieces than runs of edges"
            );
        } else {
            assert_eq!(
                played.len(),
                want.len(),
                "{what}: one piece per run of edges"
            );
        }
        for (n, (x, w)) in played.iter().zip(&want).enumerate() {
            assert_eq!(
                (x.kind, &x.label, x.clip, x.transition),
                (w.0, &w.1, w.2, w.3),
                "{what}: piece {n}"
            );
            let cut = t.kind == "reach" && n + 1 == played.len();
            if cut {
                assert!(x.to - x.from <= w.4, "{what}: piece {n} {x:?}");
                if let (Some(s), Some(ws)) = (x.source, w.5) {
                    assert_eq!(
                        (s[0], s[1] - s[0]),
                        (ws[0], x.to - x.from),
                        "{what}: piece {n}"
                    );
                }
            } else {
                assert_eq!(x.to - x.from, w.4, "{what}: piece {n} {x:?}");
                assert_eq!(x.source, w.5, "{what}: piece {n}");
            }
        }
    }
}

#[test]
fn each_task_is_tiled_by_the_clips_and_transitions_it_plays() {
    let (s, ms) = default_library();
    let lib = WalkLibrary::of(s, &ms);
    // Walk, reach (stopped), stand, walk.
    let scene = walk_reach_stand_walk();
    let p = plan(&lib, &scene).unwrap();
    pieces_hold(&lib, &p, "walk, reach, stand, walk");
    // Runs of a clip's edges are one piece: the walks have fewer pieces than edges.
    let first_walk = &p.tasks[0];
    let edges = walkreach::plan::source_edges(&lib.pg, &first_walk.edges).len();
    assert!(
        first_walk.pieces.len() < edges,
        "{} pieces for {edges} edges",
        first_walk.pieces.len()
    );
    // Both clips and transitions are played, and named by the graph's clips.
    let kinds: std::collections::HashSet<_> = p
        .tasks
        .iter()
        .flat_map(|t| t.pieces.iter().map(|x| x.kind))
        .collect();
    assert_eq!(kinds.len(), 3, "{kinds:?}");
    // The summary carries them.
    let json = serde_json::to_value(p.summary()).unwrap();
    let first = &json["tasks"][0]["pieces"][0];
    assert!(
        ["clip", "transition"].contains(&first["kind"].as_str().unwrap()),
        "{first}"
    );
    assert_eq!(first["from"], 0, "{first}");
    // Seeded scenes of walks.
    // (Each second path is walked to from where the first ended.)
    let suite = walkreach::plan::suite::suite(4, 12);
    let mut planned = 0;
    for (k, pair) in suite.chunks(2).enumerate() {
        let scene = Scene::new(vec![walk(&pair[0].points), walk(&pair[1].points)]);
        if let Ok(p) = plan(&lib, &scene) {
            pieces_hold(&lib, &p, &format!("seeded scene {k}"));
            planned += 1;
        }
    }
    assert!(planned >= 1, "no seeded scene planned");
}

/// The scene planned as the graph plays it, its feet not held (`reach.plant_feet` false).
fn plan_raw(lib: &WalkLibrary, scene: &Scene) -> Result<ScenePlan, SceneError> {
    let params = SceneParams {
        reach: walkreach::reach::ReachParams {
            plant_feet: false,
            ..SceneParams::default().reach
        },
        ..SceneParams::default()
    };
    plan_scene(
        &lib.s,
        &lib.an,
        &lib.mg,
        &lib.pg,
        scene,
        &params,
        &mut Silent,
    )
}

/// A stand, then a walk from where it ends.
fn stand_then_walk() -> Scene {
    Scene::new(vec![
        Task::Stand { seconds: 1.0 },
        walk(&[(0.0, 0.0), (0.0, 3.0), (1.0, 5.0)]),
    ])
}

#[test]
fn a_scene_can_begin_with_a_stand_at_the_origin_facing_z() {
    use walkreach::plan::{heading_of, STANDING_SPEED};
    let (s, ms) = default_library();
    let lib = WalkLibrary::of(s, &ms);
    let limit = source_steps(&lib, &ms);
    // The stand alone: a stand does not depend on what follows it.
    let alone = plan_raw(&lib, &Scene::new(vec![Task::Stand { seconds: 1.0 }])).unwrap();
    let end = alone.tasks[0].end.unwrap().root(&lib.pg);
    // A walk drawn from where it ends. (Drawn from the origin, the walk first goes back to
    // it: the library sets off from idle through the start clip's first, slow frames, and
    // the stand that can set off ends 10 cm on. That walk is the held-feet test's.)
    let scene = Scene::new(vec![
        Task::Stand { seconds: 1.0 },
        walk(&[end, (0.0, 3.0), (1.0, 5.0)]),
    ]);
    // Held feet or not, the stand is the same walk of standing edges.
    for (what, p) in [
        ("held", plan(&lib, &scene).unwrap()),
        ("raw", plan_raw(&lib, &scene).unwrap()),
    ] {
        assert_eq!(p.tasks.len(), 2, "{what}");
        seams_hold(&p, limit, &format!("stand, walk ({what})"));
        pieces_hold(&lib, &p, &format!("stand, walk ({what})"));
        let stand = &p.tasks[0];
        assert_eq!(stand.kind, "stand");
        assert_eq!(
            (stand.from, &stand.edges, stand.end),
            (0, &alone.tasks[0].edges, alone.tasks[0].end),
            "{what}"
        );
        assert!(stand.to >= 30, "{what}: the stand lasts 1 s: {stand:?}");
        assert!(stand.stats.is_none() && !stand.edges.is_empty(), "{what}");
        // It starts at the origin, facing +z, as a first walk starts on its path's start.
        let r0 = p.motion.root[0];
        assert!(
            r0.x.abs() < 1e-9 && r0.z.abs() < 1e-9,
            "{what}: starts at {r0}"
        );
        let facing = heading_of(p.motion.local[0]);
        assert!(
            facing.abs() < 1e-9,
            "{what}: starts facing {facing} rad from +z"
        );
        // The root stands: its floor speed, over the stand and over each half second of it,
        // is a standing pace (single frames sway faster with the idle's weight shifts).
        let floor = |f: usize| (p.motion.root[f].x, p.motion.root[f].z);
        let speed = |a: usize, b: usize| {
            let (x, y) = (floor(a), floor(b));
            (x.0 - y.0).hypot(x.1 - y.1) * 30.0 / (b - a) as f64
        };
        let whole = speed(0, stand.to - 1);
        let half = (0..stand.to - 15)
            .map(|f| speed(f, f + 15))
            .fold(0.0, f64::max);
        println!(
            "{what}: the stand's root: {whole:.3} m/s over it, at most {half:.3} m/s over 0.5 s"
        );
        assert!(
            whole <= STANDING_SPEED && half <= STANDING_SPEED,
            "{what}: the stand's root moves {whole} m/s (at most {half} over 0.5 s)"
        );
        // The walk goes on from it and follows its path.
        let w = &p.tasks[1];
        assert!(w.mean_deviation_cm.unwrap() < 15.0, "{what}: {w:?}");
    }
    // Raw, the stand's frames are the stand alone's.
    let raw = plan_raw(&lib, &scene).unwrap();
    let n = alone.motion.frames;
    assert_eq!(raw.motion.root[..n], alone.motion.root[..]);
    assert_eq!(
        raw.motion.local[..n * raw.motion.joints],
        alone.motion.local[..]
    );
    assert_eq!(plan(&lib, &scene).unwrap(), plan(&lib, &scene).unwrap());
    // A longer stand alone, and a stand between walks after one at the start (the walk between
    // long enough to start and stop again: 2.9 m from standing does not arrive standing, and a
    // stand cannot begin mid-stride).
    let p = plan(&lib, &Scene::new(vec![Task::Stand { seconds: 2.0 }])).unwrap();
    assert!(p.motion.frames >= 60, "{}", p.motion.frames);
    let p = plan(
        &lib,
        &Scene::new(vec![
            Task::Stand { seconds: 1.0 },
            walk(&[end, (0.5, 4.0)]),
            Task::Stand { seconds: 1.0 },
            walk(&[(0.5, 4.0), (-1.0, 6.0)]),
        ]),
    )
    .unwrap();
    seams_hold(&p, limit, "stand, walk, stand, walk");
    pieces_hold(&lib, &p, "stand, walk, stand, walk");
}

/// The default library's walks alone: no idle, no start or stop (so no stand, and a reach
/// happens on the move).
fn walks_alone() -> WalkLibrary {
    let (s, ms) = default_library();
    let walks: Vec<_> = LIBRARY_CLIPS
        .iter()
        .zip(ms)
        .filter(|(n, _)| !["idle", "start", "stop"].contains(n))
        .map(|(_, m)| m)
        .collect();
    WalkLibrary::of(s, &walks)
}

#[test]
fn a_reach_on_the_move_keeps_its_hand_on_the_target_and_the_feet_are_not_held() {
    use walkreach::scene::plan::PieceKind;
    let lib = walks_alone();
    let scene = Scene::new(vec![
        walk(&[(0.0, 0.0), (0.0, 3.0)]),
        Task::Reach {
            target: [0.5, 1.0, 5.0],
            hand: Hand::Auto,
            path: None,
        },
    ]);
    let p = plan(&lib, &scene).unwrap();
    let raw = plan_raw(&lib, &scene).unwrap();
    // Held, the legs walking on under the hand would lower the root (14 mm here) and the hand
    // with it: the scene keeps the graph's motion, and says why.
    assert!(p.feet.is_none());
    assert_eq!(p.motion, raw.motion);
    // Its summary says so: no cleanup, the skate of the motion as the graph plays it.
    let sum = p.summary();
    assert!(sum.cleanup.is_none());
    assert!(sum.skate.is_some() && sum.skate == sum.raw_skate);
    let reach = &p.tasks[1];
    assert!(reach.pieces.iter().any(|x| x.kind == PieceKind::Reach));
    assert!(reach.reach.unwrap().error_mm.unwrap() < 1.0, "{reach:?}");
    assert!(
        reach.notes.iter().any(|n| n.starts_with(
            "the scene's feet are not held where they land: holding them would lower the body"
        )),
        "{:?}",
        reach.notes
    );
}

#[test]
fn a_scene_cannot_begin_with_a_stand_on_a_graph_that_cannot_stand() {
    let lib = walks_alone();
    let e = plan(&lib, &Scene::new(vec![Task::Stand { seconds: 1.0 }]))
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("task 1 (stand): the character cannot begin by standing for 1.0 s"),
        "{e}"
    );
}

/// The joints the footskate cleanup may turn: the legs' (thigh, shin, foot).
const LEG_JOINTS: [&str; 6] = ["lfemur", "ltibia", "lfoot", "rfemur", "rtibia", "rfoot"];

#[test]
fn the_feet_of_a_scene_are_held_where_they_land_and_skate_less() {
    use walkreach::quality::{skate, FootJoints};
    use walkreach::scene::plan::PieceKind;
    let (s, ms) = default_library();
    let lib = WalkLibrary::of(s, &ms);
    let limit = source_steps(&lib, &ms);
    let legs: Vec<usize> = LEG_JOINTS
        .iter()
        .map(|n| lib.s.joint_index(n).unwrap())
        .collect();
    let joints = FootJoints::of(&lib.s).unwrap();
    let mut scenes = vec![
        ("the docs' example".to_string(), walk_reach_stand_walk()),
        ("stand, walk".into(), stand_then_walk()),
    ];
    let suite = walkreach::plan::suite::suite(6, 11);
    for (k, pair) in suite.chunks(2).enumerate() {
        scenes.push((
            format!("seeded scene {k}"),
            Scene::new(vec![walk(&pair[0].points), walk(&pair[1].points)]),
        ));
    }
    for (what, scene) in &scenes {
        let held = plan(&lib, scene).unwrap();
        let raw = plan_raw(&lib, scene).unwrap();
        assert!(raw.feet.is_none(), "{what}: not asked");
        let feet = held.feet.as_ref().expect("the feet held");
        // The same tasks, frames and pieces: only the poses change.
        assert_eq!(held.tasks, raw.tasks, "{what}");
        assert_eq!(held.motion.frames, raw.motion.frames, "{what}");
        let raw_skate = skate(&walkreach::fk::forward(&lib.s, &raw.motion), &joints);
        assert_eq!(
            feet.raw_skate,
            Some(raw_skate),
            "{what}: measured on the raw motion"
        );
        let s = held.skate.unwrap();
        // The summary (`walkreach scene --json`, the page's) carries both and the cleanup;
        // unheld, the two are the motion's one measure.
        let (hs, rs) = (held.summary(), raw.summary());
        assert_eq!(
            (hs.skate, hs.raw_skate, hs.cleanup),
            (Some(s), Some(raw_skate), Some(feet.cleanup)),
            "{what}"
        );
        assert_eq!(
            (rs.skate, rs.raw_skate, rs.cleanup),
            (Some(raw_skate), Some(raw_skate), None),
            "{what}"
        );
        println!(
            "{what} ({} frames): skate {:.2} → {:.2} cm/s weighted contact speed, sliding {:.1} % \
             → {:.1} % of frames; feet moved up to {:.1} cm, the root lowered up to {:.1} mm",
            held.motion.frames,
            raw_skate.contact_speed_cm_s,
            s.contact_speed_cm_s,
            raw_skate.sliding_share * 100.0,
            s.sliding_share * 100.0,
            feet.cleanup.max_offset_m * 100.0,
            feet.cleanup.max_root_drop_m * 1000.0,
        );
        // Measured: 0.31–0.45 of the raw contact speed, 0.14–0.33 of its sliding share.
        assert!(
            s.contact_speed_cm_s <= 0.6 * raw_skate.contact_speed_cm_s,
            "{what}: {s:?} against {raw_skate:?}"
        );
        assert!(
            s.sliding_share <= 0.5 * raw_skate.sliding_share,
            "{what}: {s:?} against {raw_skate:?}"
        );
        // Only the legs and the root's height change: the root's floor path, which the search
        // fitted to the paths, and every other joint (a reach's arm, spine and head) are the
        // graph's and the reach's to the bit; the root only comes down, within what is said.
        for f in 0..held.motion.frames {
            let (a, b) = (held.motion.root[f], raw.motion.root[f]);
            assert!(
                a.x == b.x && a.z == b.z,
                "{what}: frame {f} root moved on the floor"
            );
            assert!(
                a.y <= b.y && b.y - a.y <= feet.cleanup.max_root_drop_m + 1e-12,
                "{what}: frame {f} root {} → {}",
                b.y,
                a.y
            );
            for j in (0..held.motion.joints).filter(|j| !legs.contains(j)) {
                let k = f * held.motion.joints + j;
                assert!(
                    held.motion.local[k] == raw.motion.local[k],
                    "{what}: frame {f} joint {j} turned"
                );
            }
        }
        // A reach's hand, held on its target, comes down only with the root: over the reach's
        // own frames (the body stands still there, both feet held where they are) by at most
        // FABRIK's tolerance, 1 mm (measured: not at all).
        for t in &held.tasks {
            for piece in t.pieces.iter().filter(|x| x.kind == PieceKind::Reach) {
                let drop = (piece.from..piece.to)
                    .map(|f| raw.motion.root[f].y - held.motion.root[f].y)
                    .fold(0.0, f64::max);
                println!(
                    "{what}: the hand comes down {:.2} mm in its reach",
                    drop * 1000.0
                );
                assert!(drop <= 1e-3, "{what}: the hand comes down {drop} m");
            }
        }
        // The seams hold as the graph's: one cleanup over the whole motion holds a foot
        // planted across a seam in one place, so the bound on the raw motion's seams holds.
        seams_hold(&held, limit, what);
        seams_hold(&raw, limit, &format!("{what} (raw)"));
        // The same inputs, the same motion to the bit.
        let again = plan(&lib, scene).unwrap();
        assert_eq!(again.motion.digest(), held.motion.digest(), "{what}");
        assert_eq!(again, held, "{what}");
    }
}

mod format {
    use walkreach::info::GraphOptions;
    use walkreach::scene::{sha256_hex, ClipKind, Scene, SceneClip, SceneGraph, Task, VERSION};

    /// The example of docs/scene-format.md as version 1 wrote it.
    const V1: &str = r#"{
  "format": "walkreach scene",
  "version": 1,
  "tasks": [
    {"walk":  {"path": [[0, 0], [0, 2.5], [1, 4]]}},
    {"reach": {"target": [1.8, 1.0, 7.5], "hand": "auto"}},
    {"stand": {"seconds": 1.5}},
    {"walk":  {"path": [[1.7, 7.6], [1.9, 9.0], [3.0, 10.5]]}}
  ]
}"#;

    const ASF: &str = ":version 1.10\n:name user\n";

    fn clip(name: &str, kind: ClipKind, text: Option<&str>) -> SceneClip {
        SceneClip {
            name: name.into(),
            kind,
            sha256: sha256_hex(text.unwrap_or(name)),
            fps: None,
            units: None,
            skeleton: None,
            embedded: text.map(str::to_string),
        }
    }

    /// A version-2 scene with its graph and clips: a referenced library skeleton and clip, and
    /// an embedded user skeleton and clip, and a BVH.
    fn v2() -> Scene {
        let mut s = Scene::new(vec![Task::Walk {
            path: vec![[0.0, 0.0], [0.0, 2.0]],
        }]);
        s.graph = Some(SceneGraph {
            clips: vec!["walk".into(), "mine".into()],
            options: GraphOptions {
                fps: Some(30.0),
                window: Some(10),
                threshold_cm: Some(6.5),
                weights: None,
                auto_threshold: Some(false),
            },
        });
        let mut amc = clip("walk.amc", ClipKind::Amc, None);
        amc.skeleton = Some("walker.asf".into());
        let mut mine = clip("mine.amc", ClipKind::Amc, Some("1\nroot 0 0 0 0 0 0\n"));
        mine.skeleton = Some("user.asf".into());
        mine.fps = Some(60.0);
        let mut bvh = clip("take.bvh", ClipKind::Bvh, None);
        bvh.units = Some("cmu".into());
        s.clips = Some(vec![
            clip("walker.asf", ClipKind::Asf, None),
            amc,
            clip("user.asf", ClipKind::Asf, Some(ASF)),
            mine,
            bvh,
        ]);
        s
    }

    fn refused(text: &str, words: &str) {
        let e = Scene::read("x.walkreach.json", text)
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("x.walkreach.json: ") && e.contains(words),
            "{words}: {e}"
        );
    }

    #[test]
    fn a_version_1_file_still_opens_as_it_was() {
        let s = Scene::read("old.walkreach.json", V1).unwrap();
        assert_eq!((s.version, &s.graph, &s.clips), (1, &None, &None));
        assert_eq!(s.tasks.len(), 4);
        let text = s.to_json();
        assert!(
            text.contains("\"version\": 1") && !text.contains("graph"),
            "{text}"
        );
        assert_eq!(Scene::read("again", &text).unwrap(), s);
        // A new scene is version 2.
        assert_eq!(Scene::new(s.tasks.clone()).version, 2);
        assert_eq!(VERSION, 2);
    }

    #[test]
    fn a_version_2_scene_reads_back_as_itself() {
        let s = v2();
        let text = s.to_json();
        let again = Scene::read("s.walkreach.json", &text).unwrap();
        assert_eq!(again, s);
        // Absent fields are not written.
        assert!(
            !text.contains("null") && !text.contains("weights"),
            "{text}"
        );
        let v: serde_json::Value = serde_json::from_str(&text).unwrap();
        assert_eq!(v["clips"][1]["kind"], "amc");
        assert_eq!(v["clips"][4]["units"], "cmu");
        assert_eq!(v["graph"]["options"]["threshold_cm"], 6.5);
        // A version-2 file without graph or clips is read too.
        let bare = Scene::new(s.tasks.clone());
        assert_eq!(Scene::read("b", &bare.to_json()).unwrap(), bare);
    }

    #[test]
    fn sha256_is_the_standard_digest_in_lowercase_hex() {
        assert_eq!(
            sha256_hex(""),
            "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855"
        );
        assert_eq!(
            sha256_hex("abc"),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
        );
        // Of the text's UTF-8.
        assert_eq!(
            sha256_hex("é"),
            "4a99557e4033c3539de2eb65472017cad5f9557f7a0625a09f1c3f6e2ba69c4c"
        );
    }

    #[test]
    fn a_newer_file_or_version_2_fields_in_a_version_1_file_are_refused() {
        let newer = v2().to_json().replace("\"version\": 2", "\"version\": 3");
        refused(&newer, "written by a newer walkreach (scene version 3)");
        let with = |field: &str| {
            V1.replacen(
                "\"tasks\"",
                &format!(
                    "\"{field}\": {},\n  \"tasks\"",
                    if field == "graph" {
                        r#"{"clips": [], "options": {}}"#
                    } else {
                        "[]"
                    }
                ),
                1,
            )
        };
        refused(
            &with("graph"),
            "\"graph\" is a field of scene version 2 on; this file says version 1",
        );
        refused(&with("clips"), "\"clips\" is a field of scene version 2 on");
        // Even null.
        refused(
            &V1.replacen("\"tasks\"", "\"clips\": null, \"tasks\"", 1),
            "\"clips\" is a field",
        );
        // The same fields in version 2 are read.
        let ok = with("graph").replace("\"version\": 1", "\"version\": 2");
        assert!(Scene::read("x", &ok).unwrap().graph.is_some());
        // Unknown fields stay refused, at every level.
        refused(
            &V1.replacen("\"tasks\"", "\"clipz\": [], \"tasks\"", 1),
            "unknown field `clipz`",
        );
        let s = v2().to_json();
        refused(
            &s.replacen("\"kind\": \"asf\"", "\"kind\": \"asf\", \"size\": 3", 1),
            "unknown field `size`",
        );
        refused(
            &s.replacen("\"window\": 10", "\"windows\": 10", 1),
            "unknown field `windows`",
        );
        refused(
            &s.replacen("\"kind\": \"asf\"", "\"kind\": \"fbx\"", 1),
            "unknown variant `fbx`",
        );
    }

    #[test]
    fn each_bad_clip_or_graph_setting_is_refused_naming_it() {
        type Edit = fn(&mut Scene);
        let cases: Vec<(Edit, &str)> = vec![
            (|s| s.clips.as_mut().unwrap()[0].sha256 = "ABC".into(), "clip 1 ('walker.asf'): \"sha256\" must be 64 lowercase hex digits, not 'ABC'"),
            (|s| s.clips.as_mut().unwrap()[0].sha256 = s.clips.as_ref().unwrap()[0].sha256.to_uppercase(), "must be 64 lowercase hex digits"),
            (|s| s.clips.as_mut().unwrap()[2].embedded = Some(":version 1.10\n:name other\n".into()), "clip 3 ('user.asf'): the embedded text's SHA-256 is"),
            (|s| s.clips.as_mut().unwrap()[1].name = String::new(), "clip 2 (''): the name is empty"),
            (|s| s.clips.as_mut().unwrap()[1].name = "n".repeat(300), "the name is 300 characters long; names are at most 256 characters"),
            (|s| s.clips.as_mut().unwrap()[1].name = "walker.asf".into(), "clip 2 ('walker.asf'): the list names this clip twice"),
            (|s| s.clips.as_mut().unwrap()[3].fps = Some(0.5), "clip 4 ('mine.amc'): \"fps\": the frame rate must be between 1 and 10000 fps, not 0.5"),
            (|s| s.clips.as_mut().unwrap()[3].fps = Some(1e5), "not 100000"),
            (|s| s.clips.as_mut().unwrap()[4].fps = Some(30.0), "clip 5 ('take.bvh'): \"fps\" is for AMC files, not BVH"),
            (|s| s.clips.as_mut().unwrap()[4].units = Some("mm".into()), "clip 5 ('take.bvh'): \"units\" is 'mm', not one of cm, m, in, cmu"),
            (|s| s.clips.as_mut().unwrap()[1].units = Some("cm".into()), "clip 2 ('walk.amc'): \"units\" is for BVH files"),
            (|s| s.clips.as_mut().unwrap()[1].skeleton = Some("user.amc".into()), "clip 2 ('walk.amc'): its \"skeleton\" 'user.amc' is not an ASF of the list"),
            (|s| s.clips.as_mut().unwrap()[1].skeleton = Some("mine.amc".into()), "its \"skeleton\" 'mine.amc' is not an ASF"),
            (|s| s.clips.as_mut().unwrap()[4].skeleton = Some("walker.asf".into()), "\"skeleton\" is for AMC files"),
            (|s| {
                let c = s.clips.as_ref().unwrap()[0].clone();
                *s.clips.as_mut().unwrap() = (0..4097).map(|i| SceneClip { name: format!("{i}.asf"), ..c.clone() }).collect();
            }, "\"clips\" lists 4097 clips; a scene lists at most 4096"),
            (|s| s.graph.as_mut().unwrap().clips[1] = "walk".into(), "\"graph.clips\" names 'walk' twice"),
            (|s| s.graph.as_mut().unwrap().clips[0] = String::new(), "\"graph.clips\" clip 1: the name is empty"),
            (|s| s.graph.as_mut().unwrap().options.threshold_cm = Some(0.0), "\"graph.options.threshold_cm\": a threshold is more than 0 and at most 50 cm, not 0"),
            (|s| s.graph.as_mut().unwrap().options.fps = Some(0.0), "\"graph.options.fps\": the working rate must be between 1"),
            (|s| s.graph.as_mut().unwrap().options.window = Some(1), "\"graph.options.window\": a window is 2 frames or more, not 1"),
            (|s| s.graph.as_mut().unwrap().options.weights = Some(vec![1.0, -1.0]), "\"graph.options.weights\": weight 1 is -1"),
        ];
        for (edit, words) in cases {
            let mut s = v2();
            edit(&mut s);
            refused(&s.to_json(), words);
        }
    }
}
