//! A scene planned task by task into one motion: each task's search goes on from where the
//! last task's walk ended ([`plan::Continue`]: its first edge leaves the node the last edge
//! ends at, placed there), so the motion has no seam the graph would not have; a reach eases
//! the arm back to the walk's pose before the next task sets off.

use super::{Scene, SceneError, Task};
use crate::fk::LocalPoses;
use crate::graph::{Analysis, Edge, MotionGraph, Observer};
use crate::plan::{self, walk_edges, Continue, FloorPath, Plan, PlanGraph, PlanParams};
use crate::reach::{self, ReachParams, ReachResult};
use crate::skeleton::Skeleton;
use glam::DVec3;
use petgraph::graph::EdgeIndex;

/// How a scene's tasks are planned: the walks' search, and the reaches' (whose own search
/// options are `reach.plan`).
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
        let (kind, label, clip, transition) = match mg.graph[e] {
            Edge::Clip { clip, .. } => (
                PieceKind::Clip,
                an.clips[clip].name.clone(),
                Some(clip),
                None,
            ),
            Edge::Transition { index } => {
                let c = &mg.transitions[index].candidate;
                (
                    PieceKind::Transition,
                    format!("{} → {}", an.clips[c.from].name, an.clips[c.to].name),
                    None,
                    Some(index),
                )
            }
        };
        pieces.push(ScenePiece {
            kind,
            label,
            from: at,
            to,
            clip,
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
}

/// What `walkreach scene --json` writes and the page's core answers: the motion's rate, length
/// and digest ([`LocalPoses::digest`], 16 hex digits), and each task's plan.
#[derive(Debug, Clone, serde::Serialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct SceneSummary<'a> {
    pub fps: f64,
    pub frames: usize,
    pub seconds: f64,
    pub motion_digest: String,
    pub tasks: &'a [TaskPlan],
}

impl ScenePlan {
    pub fn summary(&self) -> SceneSummary<'_> {
        SceneSummary {
            fps: self.motion.fps,
            frames: self.motion.frames,
            seconds: self.motion.frames as f64 / self.motion.fps,
            motion_digest: format!("{:016x}", self.motion.digest()),
            tasks: &self.tasks,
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
/// order, each from where the last ended, into one motion at the graph's rate.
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
                let Some(c) = at else {
                    return Err(fail(
                        "a scene cannot begin with a stand yet: walk somewhere first".into(),
                    ));
                };
                let edges =
                    stand(pg, c, seconds * params.walk.fps, params.walk.fps).map_err(fail)?;
                let place = c.place(pg);
                let source = plan::source_edges(pg, &edges);
                append(&mut motion, &mg.play_from(an, &source, place));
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
                let walk = walk_edges(pg, &r.walk);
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
    Ok(ScenePlan { motion, tasks })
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
fn stand(g: &PlanGraph, c: Continue, frames: f64, fps: f64) -> Result<Vec<usize>, String> {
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
    for &e in c.edges(g).iter().filter(|&&e| standing(e)) {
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
            return Ok(edges);
        }
        for &next in g.out[g.edges[e].to].iter().filter(|&&n| standing(n)) {
            let total = played + g.edges[next].track.len();
            if total <= most {
                walks.push((next, Some(at)));
                heap.push(Reverse((total, walks.len() - 1)));
            }
        }
    }
    Err(format!(
        "the character cannot stand here for {:.1} s and set off again: no walk of standing \
         edges from where the last task ended does",
        frames / fps
    ))
}
