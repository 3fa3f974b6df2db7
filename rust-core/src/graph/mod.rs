//! The motion graph of Kovar, Gleicher & Pighin (2002), as the paper's locomotion planner uses it.
//!
//! Building happens in two steps so the inspector's threshold slider is live:
//!
//! 1. [`analyse`]: clips → working rate → point clouds → D for every ordered clip pair
//!    (strips of rows, never the whole N × N) → every local minimum of D in its 3×3
//!    neighbourhood, with its floor transform. Expensive: O(N²·J).
//! 2. [`Analysis::graph`]: minima under the threshold become transitions A_i → B_j, each
//!    blended over k frames; nodes sit where transitions leave (A, i) or arrive (B, j+1) and
//!    at clip ends; edges are clip pieces between consecutive nodes plus the transitions;
//!    then the graph is pruned to its largest strongly connected component (Kosaraju,
//!    iterative: the wasm stack is small). Cheap: O(minima + nodes).
//!
//! ```text
//! clip A  ●──────●════════●───────●        ● node   ── clip piece
//!                 ╲ blend (k frames, aligned by the transition's floor transform)
//! clip B      ●────●──────●─────●          ══ piece that a transition leaves from
//! ```
//!
//! The formulas and conventions, in words: `docs/algorithms.md` §5–§7.

mod analyse;
pub mod cell;
pub mod distance;
mod pass;
pub mod prune;
pub mod report;
mod threshold;

pub use analyse::{analyse, Prepared};
pub use pass::{BatchResult, DistancePass};
pub use threshold::{ThresholdChoice, ThresholdReason};

use crate::fk::{LocalPoses, Poses};
use distance::FloorTransform;
use glam::DQuat;
use petgraph::graph::{DiGraph, EdgeIndex, NodeIndex};
use serde::Serialize;
use thiserror::Error;

/// The largest minimum value kept by [`analyse`] (RMS cm): the slider's range.
pub const MAX_THRESHOLD_CM: f64 = 50.0;
/// The overview image of the whole distance matrix is at most this many cells a side.
pub const OVERVIEW_MAX: usize = 512;
/// Rows of D computed at once.
const STRIP: usize = 256;

/// Options of the construction.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct GraphParams {
    /// Working rate (fps); clips are resampled as `walkreach fk --fps` does.
    pub fps: f64,
    /// Window k in frames at the working rate (Kovar: about 1/3 s).
    pub window: usize,
    /// Transition threshold, RMS cm.
    pub threshold_cm: f64,
    /// One weight per joint (root first, then the skeleton's bones); `None` (null) = all 1.
    pub weights: Option<Vec<f64>>,
    /// Within one clip, a transition must jump at least this far (s), or it is trivial.
    pub min_jump_s: f64,
    /// Use the brute-force distance (the test oracle).
    pub naive: bool,
}

impl Default for GraphParams {
    fn default() -> Self {
        GraphParams {
            fps: 30.0,
            window: 10,
            threshold_cm: DEFAULT_THRESHOLD_CM,
            weights: None,
            min_jump_s: 0.5,
            naive: false,
        }
    }
}

/// Default threshold: connects the default library and CMU subject 16's walks well.
pub const DEFAULT_THRESHOLD_CM: f64 = 5.0;

/// What went wrong, in words that say what to change.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum GraphError {
    #[error("no clips: add at least one clip")]
    NoClips,
    #[error("clips '{a}' and '{b}' are on different skeletons ({sa} and {sb}): a motion graph needs one skeleton")]
    DifferentSkeletons {
        a: String,
        b: String,
        sa: String,
        sb: String,
    },
    #[error("every clip is shorter than the window of {window} frames ({seconds:.2} s): lower the window")]
    AllTooShort { window: usize, seconds: f64 },
    #[error("all joint weights are zero: give at least one joint a positive weight")]
    ZeroWeights,
    #[error("{what}")]
    BadParameter { what: String },
    #[error("no transitions under {threshold_cm} cm: raise the threshold (the closest pair of windows is {nearest_cm:.1} cm apart)")]
    NoTransitions { threshold_cm: f64, nearest_cm: f64 },
    #[error("no transitions under {threshold_cm} cm: raise the threshold (no pair of windows matches within {max} cm)", max = MAX_THRESHOLD_CM)]
    NoCandidates { threshold_cm: f64 },
    /// Bytes that should hold a part of the distance pass do not (a worker out of step).
    #[error("the graph build's {what} could not be read: {why}")]
    Wire { what: &'static str, why: String },
    #[error("the transitions under {threshold_cm} cm form no cycle, so every walk would dead-end: raise the threshold or add clips")]
    NoCycle { threshold_cm: f64 },
}

impl From<crate::wire::WireError> for GraphError {
    fn from(e: crate::wire::WireError) -> GraphError {
        GraphError::Wire {
            what: e.what,
            why: e.why,
        }
    }
}

/// Clock and progress reporting, supplied by the caller (the core keeps no clock of its own:
/// `std::time::Instant` does not exist in the browser).
pub trait Observer {
    /// Milliseconds since any fixed moment.
    fn now_ms(&mut self) -> f64;
    /// `fraction` of `stage` done (0…1).
    fn progress(&mut self, _stage: &str, _fraction: f64) {}
}

/// An observer with no clock (timings read 0).
pub struct Silent;
impl Observer for Silent {
    fn now_ms(&mut self) -> f64 {
        0.0
    }
}

/// One clip at the working rate.
#[derive(Debug, Clone)]
pub struct GraphClip {
    pub name: String,
    /// Index of this clip in the list given to [`analyse`] (short clips are left out).
    pub source: usize,
    pub local: LocalPoses,
    pub poses: Poses,
    /// First frame of this clip in the concatenated frame numbering (overview image).
    pub offset: usize,
}

/// A local minimum of D: a possible transition from `from` frame `i` to `to` frame `j`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, serde::Deserialize)]
pub struct Candidate {
    pub from: usize,
    pub i: usize,
    pub to: usize,
    pub j: usize,
    /// RMS distance, metres.
    pub rms: f64,
    /// Maps `to`'s coordinates onto `from`'s so that their windows align.
    pub transform: FloorTransform,
}

/// A downsampled image of the whole distance matrix (min-pooled, so minima stay visible).
#[derive(Debug, Clone, Serialize)]
pub struct Overview {
    pub size: usize,
    /// Frames per cell.
    pub scale: f64,
    /// `size × size` RMS metres, NaN where no window fits.
    pub cells: Vec<f32>,
}

/// Milliseconds per stage of a build.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[cfg_attr(feature = "ts", ts(rename = "GraphTimings"))]
pub struct Timings {
    /// Forward kinematics at the working rate.
    pub fk: f64,
    /// The distance pass (wall time, split from the minima's in proportion to their work).
    pub distance: f64,
    /// Local minima and their floor transforms.
    pub minima: f64,
    /// Transitions' corrected transforms (their blended frames are made when played).
    pub blend: f64,
    /// The largest strongly connected component.
    pub prune: f64,
    pub total: f64,
}

impl Timings {
    /// The whole build: this analysis's stages plus a graph step's blend and prune.
    pub fn with_graph(self, graph: &Timings) -> Timings {
        Timings {
            blend: graph.blend,
            prune: graph.prune,
            total: self.total + graph.total,
            ..self
        }
    }
}

/// Step 1's result: everything that does not depend on the threshold.
#[derive(Debug, Clone)]
pub struct Analysis {
    pub params: GraphParams,
    pub weights: Vec<f64>,
    pub clips: Vec<GraphClip>,
    /// Clips left out because they are shorter than the window, with a note each.
    pub notes: Vec<String>,
    /// Every local minimum under [`MAX_THRESHOLD_CM`], sorted by (from, i, to, j).
    pub minima: Vec<Candidate>,
    pub overview: Overview,
    pub timings: Timings,
}

/// The nodes of `g`'s largest strongly connected component that holds a cycle (more than one
/// node, or one with an edge to itself), as a mask; ties go to the component with the lowest
/// node. `None` if `g` has no cycle. Kosaraju's algorithm: iterative, so a deep graph does not
/// overflow the (small, in wasm) stack.
pub fn largest_cycle_component<N, E>(g: &DiGraph<N, E>) -> Option<Vec<bool>> {
    let cyclic = |c: &Vec<NodeIndex>| c.len() > 1 || g.contains_edge(c[0], c[0]);
    let best = petgraph::algo::kosaraju_scc(g)
        .into_iter()
        .filter(cyclic)
        .max_by(|a, b| {
            a.len()
                .cmp(&b.len())
                .then_with(|| b.iter().min().cmp(&a.iter().min()))
        })?;
    let mut mask = vec![false; g.node_count()];
    for n in best {
        mask[n.index()] = true;
    }
    Some(mask)
}

/// A graph node: "about to play frame `frame` of clip `clip`" (frame = clip length: its end).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize)]
pub struct Node {
    pub clip: usize,
    pub frame: usize,
}

/// A graph edge.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum Edge {
    /// Frames [start, end) of a clip, as captured.
    Clip {
        clip: usize,
        start: usize,
        end: usize,
    },
    /// The k blended frames of transition `index` (into [`MotionGraph::transitions`]).
    Transition { index: usize },
}

/// A transition. Its blended frames are made when asked for ([`Analysis::blend`],
/// [`MotionGraph::edge_frames`]): a library of many minutes has hundreds of thousands of
/// transitions, and their frames would take gigabytes.
#[derive(Debug, Clone)]
pub struct Transition {
    pub candidate: Candidate,
    /// Places the target clip after the blend (the candidate's alignment, corrected so the
    /// target continues where the blend ends).
    pub transform: FloorTransform,
}

/// The root positions of a transition's blended frames (source clip's coordinates).
#[derive(Debug, Clone)]
pub struct BlendTrack {
    pub root: Vec<glam::DVec3>,
}

/// Counts for the inspector and the CLI.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct GraphStats {
    /// Frames of all graph clips at the working rate.
    pub frames: usize,
    pub clips: usize,
    /// Local minima of D (up to 50 cm).
    pub minima: usize,
    /// Minima under the threshold.
    pub candidates: usize,
    pub transitions: usize,
    pub nodes_before: usize,
    pub edges_before: usize,
    /// In the largest strongly connected component.
    pub nodes_after: usize,
    pub edges_after: usize,
    pub transitions_after: usize,
    /// Frames of the clips the kept component plays (at the working rate).
    pub frames_after: usize,
    /// What pruning removed: dead ends, sinks, the other components.
    pub pruning: prune::PruneCounts,
}

/// Step 2's result. The full graph is kept (for showing what pruning removed); `kept_*`
/// mark the largest strongly connected component.
#[derive(Debug, Clone)]
pub struct MotionGraph {
    pub threshold_cm: f64,
    pub graph: DiGraph<Node, Edge>,
    pub kept_nodes: Vec<bool>,
    pub kept_edges: Vec<bool>,
    /// Each node's component and what pruning saw at it (the step-through).
    pub pruning: prune::Pruning,
    pub transitions: Vec<Transition>,
    pub stats: GraphStats,
    pub timings: Timings,
}

/// Kovar's blend weight of the source clip at blended frame p of k.
pub fn blend_weight(p: usize, k: usize) -> f64 {
    let t = (p + 1) as f64 / k as f64;
    2.0 * t * t * t - 3.0 * t * t + 1.0
}

fn slerp_near(a: DQuat, b: DQuat, t: f64) -> DQuat {
    let b = if a.dot(b) < 0.0 { -b } else { b };
    a.slerp(b, t).normalize()
}

impl Analysis {
    /// The candidates under a threshold (RMS cm), in a fixed order.
    pub fn candidates(&self, threshold_cm: f64) -> impl Iterator<Item = &Candidate> {
        self.minima
            .iter()
            .filter(move |c| c.rms * 100.0 < threshold_cm)
    }

    /// The k blended frames of a transition: frame p blends A_{i+p} with the aligned
    /// B_{j−k+1+p}, A's weight α(p) = 2((p+1)/k)³ − 3((p+1)/k)² + 1; rotations by slerp
    /// (same hemisphere first), root height linearly. In A's coordinates.
    ///
    /// The root's floor position blends *steps* rather than positions (each frame moves by
    /// the α-weighted mix of A's and aligned B's steps), so the blend never moves faster than
    /// the data it mixes; blending positions adds (dα/dp)·(B − A) to every step, a visible
    /// lurch when the windows' root paths differ by centimetres. The returned transform is the
    /// window alignment corrected so that B continues exactly where the blend ends.
    pub fn blend(&self, c: &Candidate) -> (LocalPoses, FloorTransform) {
        let (track, corrected) = self.blend_track(c);
        let k = self.params.window;
        let a = &self.clips[c.from].local;
        let joints = a.joints;
        let mut local = Vec::with_capacity(k * joints);
        for p in 0..k {
            for jn in 0..joints {
                local.push(self.blend_rotation(c, p, jn));
            }
        }
        (
            LocalPoses {
                fps: a.fps,
                frames: k,
                joints,
                root: track.root,
                local,
            },
            corrected,
        )
    }

    /// Joint `jn`'s local rotation at blended frame `p` of a transition (the root's turned by
    /// the window alignment first): one entry of [`Analysis::blend`].
    pub fn blend_rotation(&self, c: &Candidate, p: usize, jn: usize) -> DQuat {
        let k = self.params.window;
        let (a, b) = (&self.clips[c.from].local, &self.clips[c.to].local);
        let joints = a.joints;
        let (fa, fb) = (c.i + p, c.j + 1 - k + p);
        let w = 1.0 - blend_weight(p, k);
        let qa = a.local[fa * joints + jn];
        let qb = b.local[fb * joints + jn];
        let qb = if jn == 0 {
            c.transform.rotation() * qb
        } else {
            qb
        };
        slerp_near(qa, qb, w)
    }

    /// The root path of a transition's blend and the corrected transform that places the target
    /// clip after it: what the planner needs of a transition, without blending every joint.
    pub fn blend_track(&self, c: &Candidate) -> (BlendTrack, FloorTransform) {
        let k = self.params.window;
        let (a, b) = (&self.clips[c.from].local, &self.clips[c.to].local);
        let t = c.transform;
        let s = c.j + 1 - k;
        let placed = |f: usize| {
            let p = b.root[f];
            let (x, z) = t.apply(p.x, p.z);
            glam::DVec3::new(x, p.y, z)
        };
        let mut root: Vec<glam::DVec3> = Vec::with_capacity(k);
        for p in 0..k {
            let (fa, fb) = (c.i + p, s + p);
            let w = 1.0 - blend_weight(p, k);
            let y = a.root[fa].y + (b.root[fb].y - a.root[fa].y) * w;
            let prev = if p > 0 {
                Some(root[p - 1])
            } else if fa > 0 && fb > 0 {
                Some(a.root[fa - 1])
            } else {
                None
            };
            let pos = match prev {
                Some(prev) => {
                    let step = (a.root[fa] - a.root[fa - 1]).lerp(placed(fb) - placed(fb - 1), w);
                    glam::DVec3::new(prev.x + step.x, y, prev.z + step.z)
                }
                None => {
                    let q = a.root[fa].lerp(placed(fb), w);
                    glam::DVec3::new(q.x, y, q.z)
                }
            };
            root.push(pos);
        }
        // B_j must land where the last blended frame is.
        let end = root[k - 1];
        let bj = placed(c.j);
        let corrected = FloorTransform {
            theta: t.theta,
            x0: t.x0 + end.x - bj.x,
            z0: t.z0 + end.z - bj.z,
        };
        (BlendTrack { root }, corrected)
    }

    /// Step 2: transitions under `threshold_cm`, blends, the graph, pruning.
    pub fn graph(
        &self,
        threshold_cm: f64,
        obs: &mut dyn Observer,
    ) -> Result<MotionGraph, GraphError> {
        if !(threshold_cm.is_finite() && threshold_cm > 0.0 && threshold_cm <= MAX_THRESHOLD_CM) {
            return Err(GraphError::BadParameter { what: format!("the threshold must be above 0 and at most {MAX_THRESHOLD_CM} cm, not {threshold_cm}") });
        }
        let t0 = obs.now_ms();
        let chosen: Vec<Candidate> = self.candidates(threshold_cm).copied().collect();
        if chosen.is_empty() {
            return Err(
                match self
                    .minima
                    .iter()
                    .map(|c| c.rms)
                    .fold(None, |m: Option<f64>, v| Some(m.map_or(v, |m| m.min(v))))
                {
                    Some(nearest) => GraphError::NoTransitions {
                        threshold_cm,
                        nearest_cm: nearest * 100.0,
                    },
                    None => GraphError::NoCandidates { threshold_cm },
                },
            );
        }
        let transitions: Vec<Transition> = crate::par::map(&chosen, |c| Transition {
            candidate: *c,
            transform: self.blend_track(c).1,
        });
        let t_blend = obs.now_ms();
        obs.progress("blend", 1.0);

        let graph = self.topology(&chosen);

        // Prune to the largest strongly connected component.
        let pruning = prune::Pruning::of(&graph).ok_or(GraphError::NoCycle { threshold_cm })?;
        let kept_nodes = pruning.kept();
        let kept_edges: Vec<bool> = graph
            .edge_indices()
            .map(|e| {
                let (a, b) = graph.edge_endpoints(e).unwrap();
                kept_nodes[a.index()] && kept_nodes[b.index()]
            })
            .collect();
        let t_prune = obs.now_ms();
        obs.progress("prune", 1.0);
        let transitions_after = graph
            .edge_indices()
            .filter(|e| kept_edges[e.index()] && matches!(graph[*e], Edge::Transition { .. }))
            .count();
        let stats = GraphStats {
            frames: self.frames(),
            clips: self.clips.len(),
            minima: self.minima.len(),
            candidates: chosen.len(),
            transitions: transitions.len(),
            nodes_before: graph.node_count(),
            edges_before: graph.edge_count(),
            nodes_after: kept_nodes.iter().filter(|k| **k).count(),
            edges_after: kept_edges.iter().filter(|k| **k).count(),
            transitions_after,
            frames_after: threshold::kept_clip_frames(&graph, &kept_nodes),
            pruning: pruning.counts,
        };
        let timings = Timings {
            blend: t_blend - t0,
            prune: t_prune - t_blend,
            total: t_prune - t0,
            ..Timings::default()
        };
        Ok(MotionGraph {
            threshold_cm,
            graph,
            kept_nodes,
            kept_edges,
            pruning,
            transitions,
            stats,
            timings,
        })
    }

    /// Frames of all the clips, at the working rate.
    pub fn frames(&self) -> usize {
        self.clips.iter().map(|c| c.local.frames).sum()
    }

    /// The graph's nodes and edges for the transitions `chosen` (edge `Transition { index: n }`
    /// is `chosen[n]`): nodes at clip starts and ends, transition departures (A, i) and
    /// arrivals (B, j+1); clip edges between a clip's consecutive nodes.
    fn topology(&self, chosen: &[Candidate]) -> DiGraph<Node, Edge> {
        let mut cuts: Vec<Vec<usize>> =
            self.clips.iter().map(|c| vec![0, c.local.frames]).collect();
        for c in chosen {
            cuts[c.from].push(c.i);
            cuts[c.to].push(c.j + 1);
        }
        let mut graph: DiGraph<Node, Edge> = DiGraph::new();
        let mut index: Vec<Vec<(usize, NodeIndex)>> = Vec::new();
        for (clip, frames) in cuts.iter_mut().enumerate() {
            frames.sort_unstable();
            frames.dedup();
            let ids: Vec<(usize, NodeIndex)> = frames
                .iter()
                .map(|&f| (f, graph.add_node(Node { clip, frame: f })))
                .collect();
            for w in ids.windows(2) {
                graph.add_edge(
                    w[0].1,
                    w[1].1,
                    Edge::Clip {
                        clip,
                        start: w[0].0,
                        end: w[1].0,
                    },
                );
            }
            index.push(ids);
        }
        let node_at = |clip: usize, frame: usize| -> NodeIndex {
            let ids = &index[clip];
            ids[ids
                .binary_search_by_key(&frame, |e| e.0)
                .expect("cut exists")]
            .1
        };
        for (n, c) in chosen.iter().enumerate() {
            graph.add_edge(
                node_at(c.from, c.i),
                node_at(c.to, c.j + 1),
                Edge::Transition { index: n },
            );
        }

        graph
    }
}

impl MotionGraph {
    /// The frames an edge plays, in its own clip's coordinates (transition: the source's).
    pub fn edge_frames(&self, analysis: &Analysis, e: EdgeIndex) -> LocalPoses {
        match self.graph[e] {
            Edge::Clip { clip, start, end } => slice(&analysis.clips[clip].local, start, end),
            Edge::Transition { index } => analysis.blend(&self.transitions[index].candidate).0,
        }
    }

    /// How many frames an edge plays: `edge_frames(analysis, e).frames`, without making them
    /// (a clip edge's span, a transition's window of blended frames).
    pub fn edge_frame_count(&self, analysis: &Analysis, e: EdgeIndex) -> usize {
        match self.graph[e] {
            Edge::Clip { start, end, .. } => end - start,
            Edge::Transition { .. } => analysis.params.window,
        }
    }

    /// An edge's root path and its root's local rotation at the first and last frame: what
    /// [`MotionGraph::edge_frames`] gives of the root, without blending the other joints.
    pub fn edge_root(&self, analysis: &Analysis, e: EdgeIndex) -> (Vec<glam::DVec3>, DQuat, DQuat) {
        match self.graph[e] {
            Edge::Clip { clip, start, end } => {
                let lp = &analysis.clips[clip].local;
                let j = lp.joints;
                (
                    lp.root[start..end].to_vec(),
                    lp.local[start * j],
                    lp.local[(end - 1) * j],
                )
            }
            Edge::Transition { index } => {
                let c = &self.transitions[index].candidate;
                let k = analysis.params.window;
                let (track, _) = analysis.blend_track(c);
                (
                    track.root,
                    analysis.blend_rotation(c, 0, 0),
                    analysis.blend_rotation(c, k - 1, 0),
                )
            }
        }
    }

    /// The last frame of an edge (one frame of [`MotionGraph::edge_frames`], without copying the
    /// rest).
    pub fn edge_last_frame(&self, analysis: &Analysis, e: EdgeIndex) -> LocalPoses {
        match self.graph[e] {
            Edge::Clip { clip, end, .. } => slice(&analysis.clips[clip].local, end - 1, end),
            Edge::Transition { index } => {
                let b = analysis.blend(&self.transitions[index].candidate).0;
                slice(&b, b.frames - 1, b.frames)
            }
        }
    }

    /// The floor transform an edge applies to what follows it (identity for clip pieces).
    pub fn edge_transform(&self, e: EdgeIndex) -> FloorTransform {
        match self.graph[e] {
            Edge::Clip { .. } => FloorTransform::IDENTITY,
            Edge::Transition { index } => self.transitions[index].transform,
        }
    }

    /// Plays a walk (consecutive edges) as one continuous motion: each edge's frames placed
    /// by the floor transforms composed so far. Panics if the edges do not connect.
    pub fn play(&self, analysis: &Analysis, walk: &[EdgeIndex]) -> LocalPoses {
        self.play_from(analysis, walk, FloorTransform::IDENTITY)
    }

    /// [`MotionGraph::play`] with the first edge placed by `place`.
    pub fn play_from(
        &self,
        analysis: &Analysis,
        walk: &[EdgeIndex],
        mut place: FloorTransform,
    ) -> LocalPoses {
        let joints = analysis.clips[0].local.joints;
        let mut out = LocalPoses {
            fps: analysis.params.fps,
            frames: 0,
            joints,
            root: Vec::new(),
            local: Vec::new(),
        };
        for (n, &e) in walk.iter().enumerate() {
            if n > 0 {
                let (_, prev_end) = self.graph.edge_endpoints(walk[n - 1]).unwrap();
                let (start, _) = self.graph.edge_endpoints(e).unwrap();
                assert_eq!(prev_end, start, "walk edges must connect");
            }
            let f = self.edge_frames(analysis, e);
            append_placed(&mut out, &f, &place);
            place = self.edge_transform(e).then(&place);
        }
        out
    }
}

/// Frames [start, end) of a clip.
pub fn slice(lp: &LocalPoses, start: usize, end: usize) -> LocalPoses {
    let j = lp.joints;
    LocalPoses {
        fps: lp.fps,
        frames: end - start,
        joints: j,
        root: lp.root[start..end].to_vec(),
        local: lp.local[start * j..end * j].to_vec(),
    }
}

/// Appends frames after moving them by a floor transform (root position and root rotation).
pub fn append_placed(out: &mut LocalPoses, f: &LocalPoses, place: &FloorTransform) {
    let r = place.rotation();
    for n in 0..f.frames {
        let p = f.root[n];
        let (x, z) = place.apply(p.x, p.z);
        out.root.push(glam::DVec3::new(x, p.y, z));
        let row = &f.local[n * f.joints..(n + 1) * f.joints];
        out.local.push(r * row[0]);
        out.local.extend_from_slice(&row[1..]);
    }
    out.frames += f.frames;
}
