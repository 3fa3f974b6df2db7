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

#[test]
fn three_tasks_make_one_continuous_motion() {
    let (s, ms) = default_library();
    let lib = WalkLibrary::of(s, &ms);
    let limit = source_steps(&lib, &ms);
    let scene = Scene::new(vec![
        walk(&[(0.0, 0.0), (0.0, 2.5), (1.0, 4.0)]),
        Task::Reach {
            target: [1.8, 1.0, 7.5],
            hand: Hand::Auto,
            path: None,
        },
        Task::Stand { seconds: 1.5 },
        walk(&[(1.7, 7.6), (1.9, 9.0), (3.0, 10.5)]),
    ]);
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
    let e = plan(&lib, &Scene::new(vec![Task::Stand { seconds: 1.0 }])).unwrap_err();
    assert!(
        e.to_string()
            .starts_with("task 1 (stand): a scene cannot begin with a stand"),
        "{e}"
    );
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
