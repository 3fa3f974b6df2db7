//! A scene planned task by task into one motion: each task's search goes on from where the
//! last task's walk ended ([`plan::Continue`]: its first edge leaves the node the last edge
//! ends at, placed there), so the motion has no seam the graph would not have; a reach eases
//! the arm back to the walk's pose before the next task sets off. A scene may begin with a
//! stand: standing edges from a start that stands, at the origin facing +z.
//!
//! Then the feet of the whole motion are held where they land (the footskate cleanup of a
//! plain walk, `crate::footskate`), once over all the tasks' frames so that a foot planted
//! across a seam is held in one place: see [`HeldFeet`].

use super::{Scene, SceneError, Task};
use crate::fk::LocalPoses;
use crate::footskate::{CleanParams, CleanReport, FootCleanup};
use crate::graph::distance::FloorTransform;
use crate::graph::{Analysis, Edge, MotionGraph, Observer};
use crate::plan::{self, walk_edges, Continue, FloorPath, Plan, PlanGraph, PlanParams};
use crate::quality::{self, Plants, Skate};
use crate::reach::{self, ReachParams, ReachResult};
use crate::skeleton::Skeleton;
use glam::DVec3;
use petgraph::graph::EdgeIndex;

/// How a scene's tasks are planned: the walks' search, and the reaches' (whose own search
/// options are `reach.plan`). `reach.plant_feet` (true by default) says whether the scene's
/// whole motion has its feet held where they land ([`HeldFeet`]); each reach itself is planned
/// on the walk as the graph plays it, the feet held afterwards with the rest of the scene.
#[derive(Debug, Clone, Default)]
pub struct SceneParams {
    pub walk: PlanParams,
    pub reach: ReachParams,
}

impl SceneParams {
    /// The default search for walks and for reaches (their shorter horizon) at the graph's
    /// rate `fps`: what `walkreach scene` and the page use unless told otherwise.
    pub fn at(fps: f64) -> SceneParams {
        SceneParams {
            walk: PlanParams {
                fps,
                ..PlanParams::default()
            },
            reach: ReachParams {
                plan: PlanParams {
                    fps,
                    horizon_s: reach::REACH_HORIZON_S,
                    ..PlanParams::default()
                },
                ..ReachParams::default()
            },
        }
    }
}

/// One task as planned (`walkreach scene --json` writes these).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[cfg_attr(feature = "ts", ts(rename = "SceneTaskPlan"))]
pub struct TaskPlan {
    pub kind: &'static str,
    /// The frames of the scene's motion that are this task's: [from, to).
    pub from: usize,
    pub to: usize,
    /// The graph's edges its walk plays (a reach's walk up to its placement).
    pub edges: Vec<usize>,
    /// Its search's numbers (none for a stand).
    pub stats: Option<plan::SearchStats>,
    /// How well its walk followed its path (none for a stand).
    pub mean_deviation_cm: Option<f64>,
    pub max_deviation_cm: Option<f64>,
    /// A reach's outcome.
    pub reach: Option<TaskReach>,
    pub notes: Vec<String>,
    /// What the task's frames play, in order: one piece per motion-graph edge its walk plays
    /// (a clip's frames, or a transition's blend), and a reach's own frames as one last piece.
    /// The pieces tile [from, to) exactly, for the page's timeline.
    pub pieces: Vec<ScenePiece>,
    /// Where the next task goes on from: the last edge its walk plays, and its place.
    #[serde(skip)]
    #[cfg_attr(feature = "ts", ts(skip))]
    pub end: Option<Continue>,
}

/// A stretch of a task's frames that plays one thing: frames [from, to) of the scene's motion.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct ScenePiece {
    pub kind: PieceKind,
    /// In words: the clip's name, "A → B" for a transition from clip A to clip B, or
    /// "reach (right hand)".
    pub label: String,
    pub from: usize,
    pub to: usize,
    /// A clip piece's clip: its index among the graph's clips (`Analysis::clips`).
    pub clip: Option<usize>,
    /// A clip piece's frames of its clip, [start, end) at the working rate: the run of the
    /// graph's clip edges it plays (the graph cuts a clip into an edge between each pair of
    /// transition points, so one stretch of a clip is often many edges, one piece).
    pub source: Option<[usize; 2]>,
    /// A transition piece's transition: its index into `MotionGraph::transitions`.
    pub transition: Option<usize>,
}

/// What a [`ScenePiece`] plays.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "lowercase")]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[cfg_attr(feature = "ts", ts(rename = "ScenePieceKind"))]
pub enum PieceKind {
    /// Frames of a clip as captured.
    Clip,
    /// A transition's blended frames.
    Transition,
    /// A reach's frames after its walk: the hand reaching, holding and giving back (the legs
    /// stand, or walk on under it on the move).
    Reach,
}

/// The pieces of a walk played from scene frame `from`: one per motion-graph edge of `edges`,
/// each as many frames as [`MotionGraph::play_from`] appends of it, the walk cut after
/// `until` frames (a reach's walk ends at its placement; `None`: played whole).
fn walk_pieces(
    an: &Analysis,
    mg: &MotionGraph,
    edges: &[EdgeIndex],
    from: usize,
    until: Option<usize>,
) -> Vec<ScenePiece> {
    let end = until.map_or(usize::MAX, |u| from + u);
    let mut pieces = Vec::with_capacity(edges.len());
    let mut at = from;
    for &e in edges {
        if at >= end {
            break;
        }
        let to = (at + mg.edge_frame_count(an, e)).min(end);
        if let Edge::Clip { clip, start, .. } = mg.graph[e] {
            // The clip going on where the last piece left it: the same piece, longer.
            if let Some(last) = pieces.last_mut().filter(|p: &&mut ScenePiece| {
                p.clip == Some(clip) && p.to == at && p.source.is_some_and(|s| s[1] == start)
            }) {
                last.to = to;
                last.source = last.source.map(|s| [s[0], start + (to - at)]);
                at = to;
                continue;
            }
        }
        let (kind, label, clip, transition, source) = match mg.graph[e] {
            Edge::Clip { clip, start, .. } => (
                PieceKind::Clip,
                an.clips[clip].name.clone(),
                Some(clip),
                None,
                Some([start, start + (to - at)]),
            ),
            Edge::Transition { index } => {
                let c = &mg.transitions[index].candidate;
                (
                    PieceKind::Transition,
                    format!("{} → {}", an.clips[c.from].name, an.clips[c.to].name),
                    None,
                    Some(index),
                    None,
                )
            }
        };
        pieces.push(ScenePiece {
            kind,
            label,
            from: at,
            to,
            clip,
            source,
            transition,
        });
        at = to;
    }
    pieces
}

/// How a reach task's reach went.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[cfg_attr(feature = "ts", ts(rename = "SceneTaskReach"))]
pub struct TaskReach {
    pub result: ReachResult,
    pub hand: Option<crate::ik::Side>,
    /// The hand's distance from the target when it holds it (mm).
    pub error_mm: Option<f64>,
}

/// A planned scene: the whole motion (world coordinates) and each task's part of it.
#[derive(Debug, Clone, PartialEq)]
pub struct ScenePlan {
    pub motion: LocalPoses,
    pub tasks: Vec<TaskPlan>,
    /// How the feet were held (`None`: not asked, a skeleton without the leg bones, or holding
    /// them would have lowered a reach's hand, which that reach's notes say; the motion is
    /// then as the graph plays it).
    pub feet: Option<HeldFeet>,
    /// How much the feet of `motion` skate (`quality::skate`; `None`: a skeleton whose feet
    /// the measure cannot find).
    pub skate: Option<Skate>,
}

/// The footskate cleanup of a scene's whole motion (`crate::footskate`, as a plain walk's):
/// the plants held, carried from the source clips over every task's frames as one motion's
/// (a plant that spans two tasks is one plant, held in one place), what the cleanup did, and
/// how much the feet skated before it (after it: [`ScenePlan::skate`]).
#[derive(Debug, Clone, PartialEq)]
pub struct HeldFeet {
    pub plants: Plants,
    pub cleanup: CleanReport,
    /// The skate of the motion as the graph plays it (`None`: a skeleton whose feet the
    /// measure cannot find).
    pub raw_skate: Option<Skate>,
}

/// What `walkreach scene --json` writes and the page's core answers: the motion's rate, length
/// and digest ([`LocalPoses::digest`], 16 hex digits), each task's plan, and the feet.
#[derive(Debug, Clone, serde::Serialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct SceneSummary<'a> {
    pub fps: f64,
    pub frames: usize,
    pub seconds: f64,
    pub motion_digest: String,
    pub tasks: &'a [TaskPlan],
    /// How much the feet of the motion skate, and of the motion as the graph plays it (the
    /// same where the feet are not held); null on a skeleton without feet. As a plain walk's
    /// report (`plan::WalkReport`).
    pub skate: Option<Skate>,
    pub raw_skate: Option<Skate>,
    /// What the footskate cleanup did; null where the feet are not held (not asked, or not
    /// kept under a reach on the move: its notes say why).
    pub cleanup: Option<CleanReport>,
}

impl ScenePlan {
    pub fn summary(&self) -> SceneSummary<'_> {
        SceneSummary {
            fps: self.motion.fps,
            frames: self.motion.frames,
            seconds: self.motion.frames as f64 / self.motion.fps,
            motion_digest: format!("{:016x}", self.motion.digest()),
            tasks: &self.tasks,
            skate: self.skate,
            raw_skate: self.feet.as_ref().map_or(self.skate, |f| f.raw_skate),
            cleanup: self.feet.as_ref().map(|f| f.cleanup),
        }
    }
}

/// A path moved on so that it starts where the character stands: `root` is put before it where
/// its first point is more than 5 cm from there.
fn from_here(path: &[[f64; 2]], root: Option<(f64, f64)>) -> Vec<(f64, f64)> {
    let mut points: Vec<(f64, f64)> = path.iter().map(|p| (p[0], p[1])).collect();
    if let Some(r) = root {
        if plan::dist(r, points[0]) > 0.05 {
            points.insert(0, r);
        }
    }
    points
}

/// Appends `m`'s frames to `motion`.
fn append(motion: &mut LocalPoses, m: &LocalPoses) {
    motion.frames += m.frames;
    motion.root.extend_from_slice(&m.root);
    motion.local.extend_from_slice(&m.local);
}

/// Plans `scene` on the graph `pg` (made from `mg` of `an`, on `skeleton`): its tasks in
/// order, each from where the last ended, into one motion at the graph's rate; then, where
/// `params.reach.plant_feet` asks (the default), the whole motion's feet are held where they
/// land ([`HeldFeet`]).
#[allow(clippy::too_many_arguments)]
pub fn plan_scene(
    skeleton: &Skeleton,
    an: &Analysis,
    mg: &MotionGraph,
    pg: &PlanGraph,
    scene: &Scene,
    params: &SceneParams,
    obs: &mut dyn Observer,
) -> Result<ScenePlan, SceneError> {
    let mut motion = LocalPoses {
        fps: params.walk.fps,
        frames: 0,
        joints: skeleton.joint_count(),
        root: Vec::new(),
        local: Vec::new(),
    };
    let mut tasks = Vec::with_capacity(scene.tasks.len());
    let mut at: Option<Continue> = None;
    let reach_tables = scene
        .tasks
        .iter()
        .any(|t| matches!(t, Task::Reach { .. }))
        .then(|| plan::Reach::new(pg, params.reach.plan.horizon_frames()));
    // The cleanup's legs and the source clips' plants, and each frame's plant flags carried
    // from them, task by task.
    let feet = params
        .reach
        .plant_feet
        .then(|| FootCleanup::new(skeleton, an, CleanParams::default()).ok())
        .flatten();
    let mut flags: Vec<[bool; 2]> = Vec::new();
    // Appends the flags of `edges` played, over `frames` frames (the last edge's last flags
    // kept where the edges play fewer).
    let carry = |flags: &mut Vec<[bool; 2]>, edges: &[EdgeIndex], frames: usize| {
        if let Some(feet) = &feet {
            let mut f = feet.walk_flags(an, mg, edges, frames);
            let last = f.last().copied().unwrap_or([false; 2]);
            f.resize(frames, last);
            flags.extend_from_slice(&f);
        }
    };
    for (i, task) in scene.tasks.iter().enumerate() {
        let fail = |why: String| SceneError::Plan {
            task: i + 1,
            kind: task.kind(),
            why,
        };
        let from = motion.frames;
        let here = at.map(|c| c.root(pg));
        let planned = match task {
            Task::Walk { path } => {
                let path =
                    FloorPath::new(&from_here(path, here)).map_err(|e| fail(e.to_string()))?;
                let p = PlanParams {
                    start: at,
                    ..params.walk.clone()
                };
                let r = plan::plan(pg, &path, &p, obs).map_err(|e| fail(e.to_string()))?;
                let edges = walk_edges(pg, &r);
                let played = mg.play_from(an, &edges, r.start);
                append(&mut motion, &played);
                carry(&mut flags, &edges, played.frames);
                at = Continue::after_walk(pg, &r.edges, r.start);
                let mut t = walked(task, &r, None);
                t.pieces = walk_pieces(an, mg, &edges, from, None);
                // A walk that did not arrive standing reaches the path's end inside its last
                // edge; the scene plays that edge whole, so that the next task goes on from
                // where it ends (its deviations are those of the frames up to the path's end).
                if played.frames > r.frames {
                    let past = played.frames - r.frames;
                    t.notes.push(format!(
                        "walked on {past} frames ({:.2} s) past the path's end: the walk's last \
                         edge is played whole, for the next task to go on from its end",
                        past as f64 / params.walk.fps
                    ));
                }
                t
            }
            Task::Stand { seconds } => {
                let (edges, place) =
                    stand(pg, at, seconds * params.walk.fps, params.walk.fps).map_err(fail)?;
                let source = plan::source_edges(pg, &edges);
                let played = mg.play_from(an, &source, place);
                append(&mut motion, &played);
                carry(&mut flags, &source, played.frames);
                at = Continue::after_walk(pg, &edges, place);
                let pieces = walk_pieces(an, mg, &source, from, None);
                TaskPlan {
                    kind: task.kind(),
                    from,
                    to: 0,
                    edges,
                    stats: None,
                    mean_deviation_cm: None,
                    max_deviation_cm: None,
                    reach: None,
                    notes: Vec::new(),
                    pieces,
                    end: None,
                }
            }
            Task::Reach { target, hand, path } => {
                let path = match path {
                    Some(p) => {
                        Some(FloorPath::new(&from_here(p, here)).map_err(|e| fail(e.to_string()))?)
                    }
                    None => None,
                };
                let rp = ReachParams {
                    plan: PlanParams {
                        start: at,
                        ..params.reach.plan.clone()
                    },
                    hand: *hand,
                    from: here.unwrap_or(params.reach.from),
                    give_back: true,
                    plant_feet: false,
                    ..params.reach.clone()
                };
                let tables = reach_tables
                    .as_ref()
                    .expect("made for a scene with a reach");
                let target = DVec3::from_array(*target);
                let r = reach::plan_reach(
                    skeleton,
                    an,
                    mg,
                    pg,
                    tables,
                    target,
                    path.as_ref(),
                    &rp,
                    obs,
                )
                .map_err(|e| fail(e.to_string()))?;
                if r.result != ReachResult::Reached {
                    return Err(fail(r.message.clone()));
                }
                if r.on_the_move && i + 1 < scene.tasks.len() {
                    return Err(fail(
                        "the target was reached only on the move, mid-stride; a task after such \
                         a reach cannot go on from there yet (move the target where the \
                         character can stop to reach it)"
                            .into(),
                    ));
                }
                append(&mut motion, &r.motion);
                // The reach's walk carries its plants; stopped, the legs then hold the
                // placement frame still through the reach, so both feet stand where they are
                // (held there, they stay: nothing moves them); on the move the legs walk on.
                let walk = walk_edges(pg, &r.walk);
                if r.on_the_move {
                    carry(&mut flags, &walk, r.motion.frames);
                } else {
                    carry(&mut flags, &walk, r.walk_frames);
                    if feet.is_some() {
                        flags.resize(motion.frames, [true; 2]);
                    }
                }
                at = Continue::after_walk(pg, &r.walk.edges, r.walk.start);
                let sol = r.solution.as_ref();
                let mut t = walked(
                    task,
                    &r.walk,
                    Some(TaskReach {
                        result: r.result,
                        hand: sol.map(|s| s.side),
                        error_mm: sol.map(|s| s.error_m * 1000.0),
                    }),
                );
                // The reach's motion is its walk as the graph plays it, cut at the placement
                // (`walk_frames`), then the reach: the walk's pieces up to there, and the rest
                // one piece (on the move the legs walk on under it).
                t.pieces = walk_pieces(an, mg, &walk, from, Some(r.walk_frames));
                let reach_from = t.pieces.last().map_or(from, |p| p.to);
                if reach_from < motion.frames {
                    t.pieces.push(ScenePiece {
                        kind: PieceKind::Reach,
                        label: match sol.map(|s| s.side) {
                            Some(crate::ik::Side::Left) => "reach (left hand)".into(),
                            Some(crate::ik::Side::Right) => "reach (right hand)".into(),
                            None => "reach".into(),
                        },
                        from: reach_from,
                        to: motion.frames,
                        clip: None,
                        source: None,
                        transition: None,
                    });
                }
                t
            }
        };
        debug_assert!(
            planned.pieces.first().is_none_or(|p| p.from == from)
                && planned.pieces.windows(2).all(|w| w[0].to == w[1].from)
                && planned.pieces.last().is_none_or(|p| p.to == motion.frames),
            "a task's pieces tile its frames"
        );
        tasks.push(TaskPlan {
            from,
            to: motion.frames,
            end: at,
            ..planned
        });
    }
    let feet = feet.and_then(|feet| {
        debug_assert_eq!(flags.len(), motion.frames, "a plant flag per frame");
        held(
            skeleton,
            &feet,
            &flags,
            &mut motion,
            &mut tasks,
            params.reach.ik.tolerance_m,
        )
    });
    let skate = skate_of(skeleton, &motion);
    Ok(ScenePlan {
        motion,
        tasks,
        feet,
        skate,
    })
}

/// How much the feet of `motion` skate (`None`: a skeleton whose feet the measure cannot find).
fn skate_of(skeleton: &Skeleton, motion: &LocalPoses) -> Option<Skate> {
    let joints = quality::FootJoints::of(skeleton).ok()?;
    Some(quality::skate(
        &crate::fk::forward(skeleton, motion),
        &joints,
    ))
}

/// Holds the feet of a scene's whole `motion` through the plants of its frames' `flags`
/// (carried from the source clips), measuring the skate before and after. One cleanup over the
/// whole motion rather than one a task: a cleanup starts each plant at no offset and eases
/// each foot back to none after its last, so a foot planted across a seam, held by two, would
/// jump back there by what the first had held it (up to 10 cm).
///
/// The cleanup turns only the legs and lowers the root where a held foot is beyond the leg's
/// reach; a reach's arm was solved on the walk as the graph plays it, so a lowered root takes
/// its hand down with it. Stopped, the body stands still through the reach, both feet held
/// where they are, and the root is not lowered there (the docs' example: 0 mm); on the move
/// the legs walk on under the hand and the root comes down by up to 2 cm (measured on the
/// default library's walks). So where the root comes down more than `tolerance` (the reach's
/// FABRIK tolerance) over a reach's own frames, the cleanup is not kept: the motion stays as
/// the graph plays it (`None`), and that reach's notes say why.
fn held(
    skeleton: &Skeleton,
    feet: &FootCleanup,
    flags: &[[bool; 2]],
    motion: &mut LocalPoses,
    tasks: &mut [TaskPlan],
    tolerance: f64,
) -> Option<HeldFeet> {
    let plants = feet.plants_of(flags, motion.fps);
    let cleaned = feet.clean(skeleton, motion, &plants);
    for t in tasks.iter_mut() {
        let lowered = t
            .pieces
            .iter()
            .filter(|x| x.kind == PieceKind::Reach)
            .flat_map(|x| x.from..x.to)
            .map(|f| motion.root[f].y - cleaned.motion.root[f].y)
            .fold(0.0, f64::max);
        if lowered > tolerance {
            t.notes.push(format!(
                "the scene's feet are not held where they land: holding them would lower the \
                 body {:.1} mm under this reach's hand (more than FABRIK's {:.1} mm tolerance), \
                 taking the hand off the target; the motion is played as the graph plays it",
                lowered * 1000.0,
                tolerance * 1000.0
            ));
            return None;
        }
    }
    let raw_skate = skate_of(skeleton, motion);
    *motion = cleaned.motion;
    Some(HeldFeet {
        plants: cleaned.plants,
        cleanup: cleaned.report,
        raw_skate,
    })
}

/// A walking task's plan, before its frames are known.
fn walked(task: &Task, r: &Plan, reach: Option<TaskReach>) -> TaskPlan {
    TaskPlan {
        kind: task.kind(),
        from: 0,
        to: 0,
        edges: r.edges.clone(),
        stats: Some(r.stats),
        mean_deviation_cm: Some(r.mean_deviation_cm),
        max_deviation_cm: Some(r.max_deviation_cm),
        reach,
        notes: r.notes.clone(),
        pieces: Vec::new(),
        end: None,
    }
}

/// Standing edges from `c` for at least `frames` frames, ending where the character can set
/// off again: the fewest frames past `frames` (ties: the first in the graph's order) over walks
/// of edges whose root moves at a standing pace, that end at a node with an edge that walks. A
/// stand that ended anywhere would leave the next walk waiting, standing, for a way to set off.
/// Returns the edges and where the first is placed.
///
/// With no `c` (a scene that begins with a stand) the stand starts as a plain first walk does,
/// with any start edge of the graph ([`PlanGraph::starts`]) that stands, its first frame's root
/// at the origin facing +z (as a first walk is placed on its path's start facing along it,
/// [`origin_place`]): the same search over those edges, the first in the graph's order of
/// the fewest frames.
fn stand(
    g: &PlanGraph,
    c: Option<Continue>,
    frames: f64,
    fps: f64,
) -> Result<(Vec<usize>, FloorTransform), String> {
    use std::cmp::Reverse;
    use std::collections::{BinaryHeap, HashSet};
    let slow = plan::STANDING_SPEED / fps;
    let standing = |e: usize| {
        let edge = &g.edges[e];
        edge.length <= slow * edge.track.len().max(1) as f64
    };
    let sets_off = |after: usize| g.out[g.edges[after].to].iter().any(|&e| !standing(e));
    // Walks by frames played; each (edge, frames) once. Longer than 3 s past the stand asked
    // for is not looked at.
    let need = frames.ceil() as usize;
    let most = need + (3.0 * fps) as usize;
    let mut walks: Vec<(usize, Option<usize>)> = Vec::new();
    let mut heap = BinaryHeap::new();
    let mut seen = HashSet::new();
    let firsts = c.map_or(g.starts.as_slice(), |c| c.edges(g));
    for &e in firsts.iter().filter(|&&e| standing(e)) {
        walks.push((e, None));
        heap.push(Reverse((g.edges[e].track.len(), walks.len() - 1)));
    }
    while let Some(Reverse((played, at))) = heap.pop() {
        let (e, _) = walks[at];
        if !seen.insert((e, played)) {
            continue;
        }
        if played >= need && sets_off(e) {
            let mut edges = Vec::new();
            let mut k = Some(at);
            while let Some(i) = k {
                edges.push(walks[i].0);
                k = walks[i].1;
            }
            edges.reverse();
            let place = c.map_or_else(|| origin_place(g, edges[0]), |c| c.place(g));
            return Ok((edges, place));
        }
        for &next in g.out[g.edges[e].to].iter().filter(|&&n| standing(n)) {
            let total = played + g.edges[next].track.len();
            if total <= most {
                walks.push((next, Some(at)));
                heap.push(Reverse((total, walks.len() - 1)));
            }
        }
    }
    Err(match c {
        Some(_) => format!(
            "the character cannot stand here for {:.1} s and set off again: no walk of standing \
             edges from where the last task ended does",
            frames / fps
        ),
        None => format!(
            "the character cannot begin by standing for {:.1} s and set off again: no walk of \
             standing edges from a start edge of the graph does (begin with a walk)",
            frames / fps
        ),
    })
}

/// The place of a scene's first edge `e` when no path says where it starts (a first stand):
/// its first frame's root at the origin, facing +z (heading 0), as [`plan::plan`] places a
/// first walk's edge on its path's start facing along the path.
fn origin_place(g: &PlanGraph, e: usize) -> FloorTransform {
    let edge = &g.edges[e];
    let theta = -edge.heading;
    let turned = FloorTransform {
        theta,
        x0: 0.0,
        z0: 0.0,
    };
    let (x, z) = edge
        .track
        .first()
        .map_or((0.0, 0.0), |&(x, z)| turned.apply(x, z));
    FloorTransform {
        theta,
        x0: -x,
        z0: -z,
    }
}
