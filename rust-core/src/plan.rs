//! The locomotion planner (the paper's §4.1, eq. 1–2): the graph walk whose root path best
//! follows a path drawn on the floor, found by branch and bound.
//!
//! A walk w = [e1 … en] is scored f(w) = Σ g(w, e), where g sums over the frames of e the
//! floor distance |p′(s) − p(s)| between the walk's root p′ and the target path's point p(s) at
//! the same arc length s (the root's travelled floor distance by that frame). g ≥ 0, so f only
//! grows along a walk: a partial walk whose f already reaches the best complete walk's f is
//! cut. Children are tried in order of their own g (greedy), so a good bound comes early.
//!
//! As Kovar et al. did, the search looks a horizon ahead (`horizon_s` of frames), commits the
//! first `commit_s` of the best walk found, and searches again from there, until the walk's
//! arc length reaches the path's length. Expansions and time are capped; at a cap the best
//! walk so far is returned with a note.
//!
//! Two departures from the letter of eq. 2, both measured on the default library, where eq. 2
//! alone planned a 6 m path as a ten-minute walk that stood, stopped and started again:
//! * a pace floor ([`Target`]): the compared path point moves with the root but never slower
//!   than `min_speed`, so standing still costs; walks faster than it are scored by eq. 2;
//! * no stopping mid-path: once a walk has set off, it takes an edge that ends standing only
//!   where the stand is within [`STOP_NEAR_END`] of the path's end (a short horizon cannot see
//!   that a walk which stops at a corner it cannot yet turn will have to start again).
//!
//! The search runs on a [`PlanGraph`]: the pruned motion graph reduced to what the search
//! needs (each edge's root track on the floor and the floor transform it applies), so tests can
//! also build small graphs by hand.

use crate::graph::distance::FloorTransform;
use crate::graph::{Analysis, MotionGraph, Observer};
use crate::LocalPoses;
use petgraph::graph::EdgeIndex;
use serde::Serialize;
use thiserror::Error;

/// Floor distance between two points: √(dx² + dz²). (Not `hypot`, whose guard against
/// overflow the planner cannot need, and which took a third of its time.)
#[inline]
pub fn dist(a: (f64, f64), b: (f64, f64)) -> f64 {
    let (dx, dz) = (a.0 - b.0, a.1 - b.1);
    (dx * dx + dz * dz).sqrt()
}

/// Paths longer than this are refused (a planner for rooms and yards, not cities).
pub const MAX_PATH_M: f64 = 1000.0;

#[derive(Debug, Clone, PartialEq, Error)]
pub enum PlanError {
    #[error("the path is empty: draw a path on the floor (at least two points)")]
    Empty,
    #[error("the path has one point: it needs at least two distinct points")]
    OnePoint,
    #[error("path point {index} is not a finite number ({x}, {z})")]
    NotFinite { index: usize, x: f64, z: f64 },
    #[error("the path is {length:.0} m long; walkreach plans paths up to {max:.0} m", max = MAX_PATH_M)]
    TooLong { length: f64 },
    #[error("the motion graph has no walk to search: build a graph with transitions first")]
    NoGraph,
    #[error("{what}")]
    BadParameter { what: String },
}

/// A polyline on the floor, parameterised by arc length.
#[derive(Debug, Clone, PartialEq)]
pub struct FloorPath {
    pub points: Vec<(f64, f64)>,
    /// Arc length at each point.
    pub cum: Vec<f64>,
    /// 1 / length of each segment (index k: the segment ending at point k; 0 unused).
    inv: Vec<f64>,
}

impl FloorPath {
    /// Checks and prepares a path: finite points, at least two distinct, at most [`MAX_PATH_M`].
    /// Repeated consecutive points are dropped.
    pub fn new(points: &[(f64, f64)]) -> Result<FloorPath, PlanError> {
        if points.is_empty() {
            return Err(PlanError::Empty);
        }
        if let Some((index, &(x, z))) = points
            .iter()
            .enumerate()
            .find(|(_, p)| !(p.0.is_finite() && p.1.is_finite()))
        {
            return Err(PlanError::NotFinite { index, x, z });
        }
        let mut pts: Vec<(f64, f64)> = vec![points[0]];
        for &p in &points[1..] {
            let q = *pts.last().unwrap();
            if dist(p, q) > 1e-9 {
                pts.push(p);
            }
        }
        if pts.len() < 2 {
            return Err(PlanError::OnePoint);
        }
        let mut cum = vec![0.0];
        for w in pts.windows(2) {
            cum.push(cum.last().unwrap() + dist(w[1], w[0]));
        }
        let length = *cum.last().unwrap();
        if length > MAX_PATH_M {
            return Err(PlanError::TooLong { length });
        }
        let inv = std::iter::once(0.0)
            .chain(cum.windows(2).map(|w| 1.0 / (w[1] - w[0])))
            .collect();
        Ok(FloorPath {
            points: pts,
            cum,
            inv,
        })
    }

    pub fn length(&self) -> f64 {
        *self.cum.last().unwrap()
    }

    /// The point at arc length s (clamped to the ends).
    pub fn at(&self, s: f64) -> (f64, f64) {
        self.at_from(s, self.cum.partition_point(|&c| c <= s)).0
    }

    /// [`FloorPath::at`], searching forward from segment `seg` (which must not be past the
    /// segment of `s`: a cursor returned by an earlier call for a smaller `s`, or 1), and the
    /// cursor for the next call. The same point as `at`, to the bit.
    #[inline]
    pub fn at_from(&self, s: f64, seg: usize) -> ((f64, f64), usize) {
        let n = self.points.len();
        if s <= 0.0 {
            return (self.points[0], seg);
        }
        if s >= self.length() {
            return (self.points[n - 1], seg);
        }
        // The first k with cum[k] > s.
        let mut k = seg.clamp(1, n - 1);
        while k < n - 1 && self.cum[k] <= s {
            k += 1;
        }
        let (a, b) = (self.points[k - 1], self.points[k]);
        let t = (s - self.cum[k - 1]) * self.inv[k];
        ((a.0 + (b.0 - a.0) * t, a.1 + (b.1 - a.1) * t), k)
    }

    /// Direction of the first segment as a heading atan2(dx, dz).
    pub fn start_heading(&self) -> f64 {
        let (a, b) = (self.points[0], self.points[1]);
        (b.0 - a.0).atan2(b.1 - a.1)
    }
}

/// What a walk is scored against: eq. 2 with a pace floor. Frame k of the walk is compared with
/// the path's point at arc length s*_k = max(s_k, s*_{k−1} + pace) (s*_0 = −∞, so the first
/// frame, at the path's start, is compared with it), where s_k is the arc length the root has
/// travelled: the compared point moves along the path with the root, but never
/// slower than `pace`. With `pace` 0, s* = s and this is the paper's g exactly.
///
/// Why: eq. 2 has no clock. A root that stands still on the path has deviation 0 for as long as
/// it stands, so on a library with idle, start and stop clips the cheapest horizon is the one
/// that does not move (a 6 m path gave a 10-minute walk), and a root that stands a little off
/// the path (at a corner it cannot yet turn) pays less per horizon than any way of turning.
/// With the floor, a root that stops falls behind its compared point at once; a root that
/// walks faster than `pace` catches up and is scored by eq. 2 again. The floor carries no
/// credit: walking fast earlier does not buy standing later.
#[derive(Debug, Clone, Copy)]
pub struct Target<'a> {
    pub path: &'a FloorPath,
    /// The slowest the compared point moves along the path (m per frame).
    pub pace: f64,
    /// Root steps below this (m per frame) are standing: a walk that has set off
    /// ([`SET_OFF`]) takes an edge that ends standing only where the stand is within
    /// [`STOP_NEAR_END`] of the path's end. 0 turns the rule off.
    pub stand: f64,
    /// A place to get to instead of the path's end ([`Goal`]); `None` for a plain walk.
    pub goal: Option<&'a dyn Goal>,
}

/// Where a walk ends when it is not the path's end: the manipulation planner's placements.
/// The search asks at the end of every branch it plays whole; a walk is complete only where
/// [`Goal::reached`] says so (not at the path's end, which it may pass: the compared point
/// stays at the end, so passing it costs more with every frame), and it may stop wherever
/// [`Goal::may_stop`] allows (not near the path's end, as a plain walk does), and after such a
/// stop it sets off again rather than stand on. (Methods take `&self`: a goal that keeps
/// records does so in a cell.)
pub trait Goal: std::fmt::Debug {
    /// Whether a walk that has just played all of edge `edge`, placed by `place`, is complete
    /// there (for the manipulation planner: FABRIK converged at that placement). Called with
    /// the same arguments again when the walk is replayed.
    fn reached(&self, g: &PlanGraph, edge: usize, place: &FloorTransform) -> bool;
    /// Whether a walk may come to a stand at the end of edge `edge` placed by `place`.
    fn may_stop(&self, g: &PlanGraph, edge: usize, place: &FloorTransform) -> bool;
}

impl<'a> Target<'a> {
    /// Scoring by eq. 2 alone.
    pub fn exact(path: &'a FloorPath) -> Target<'a> {
        Target {
            path,
            pace: 0.0,
            stand: 0.0,
            goal: None,
        }
    }

    /// Whether a walk whose arc is `arc` after all of `edge` has come to its end: it set off and
    /// has come to a stand within [`STOP_NEAR_END`] of the path's end (it would not set off
    /// again to cover the last few centimetres).
    fn stops_here(&self, edge: &PlanEdge, arc: f64) -> bool {
        edge.end_step < self.stand && arc >= SET_OFF && self.path.length() - arc <= STOP_NEAR_END
    }

    /// Whether a walk in state `st` may go on with edge `e`: no stopping mid-path (except
    /// where the goal allows it).
    fn allows(&self, g: &PlanGraph, st: &State, e: usize) -> bool {
        let edge = &g.edges[e];
        if edge.end_step >= self.stand || st.arc < SET_OFF {
            return true;
        }
        match self.goal {
            None => self.path.length() - st.arc <= edge.length + STOP_NEAR_END,
            // Toward a goal, a walk stops only where the goal allows, and does not stand on
            // where it stopped (a placement that failed): it sets off again.
            Some(goal) => !st.standing && goal.may_stop(g, e, &st.place),
        }
    }

    /// The compared arc length after a frame that brought the root's arc to `arc`, when the
    /// previous frame's compared arc was `ahead`.
    pub fn advance(&self, ahead: f64, arc: f64) -> f64 {
        arc.max(ahead + self.pace)
    }
}

/// One searchable edge: its root's floor positions in its own coordinates and what it does
/// to the placement of what follows.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanEdge {
    pub from: usize,
    pub to: usize,
    pub track: Vec<(f64, f64)>,
    /// Heading (atan2(dx, dz) of the root's forward axis) at the first frame.
    pub heading: f64,
    pub after: FloorTransform,
    /// The motion-graph edges this stands for, in order (empty in hand-built test graphs).
    pub source: Vec<EdgeIndex>,
    /// Floor distance the root covers over the track (m); set by [`PlanEdge::measure`].
    pub length: f64,
    /// The root's floor step into the track's last frame (m; ∞ for one-frame tracks).
    pub end_step: f64,
    /// The root's floor step into each frame of the track from the one before (0 for the
    /// first): a rigid placement keeps them, so the search adds them up instead of measuring
    /// placed frames.
    pub steps: Vec<f64>,
}

impl PlanEdge {
    /// An edge with its lengths measured.
    pub fn new(
        from: usize,
        to: usize,
        track: Vec<(f64, f64)>,
        heading: f64,
        after: FloorTransform,
        source: Vec<EdgeIndex>,
    ) -> PlanEdge {
        PlanEdge {
            from,
            to,
            track,
            heading,
            after,
            source,
            length: 0.0,
            end_step: 0.0,
            steps: Vec::new(),
        }
        .measure()
    }

    /// Fills `length`, `end_step` and `steps` from the track.
    pub fn measure(mut self) -> PlanEdge {
        self.steps = std::iter::once(0.0)
            .chain(self.track.windows(2).map(|w| dist(w[1], w[0])))
            .collect();
        self.length = self.steps.iter().sum();
        self.end_step = if self.track.len() > 1 {
            self.steps[self.steps.len() - 1]
        } else {
            f64::INFINITY
        };
        self
    }

    /// Appends `next` (which starts where this edge ends) to this edge.
    pub fn append(&mut self, next: &PlanEdge) {
        let place = self.after;
        self.track
            .extend(next.track.iter().map(|&(x, z)| place.apply(x, z)));
        self.after = next.after.then(&place);
        self.source.extend(next.source.iter().copied());
        self.to = next.to;
    }

    /// Whether the root stands (moves slower than [`STANDING_SPEED`]) at the edge's end.
    pub fn ends_standing(&self, fps: f64) -> bool {
        self.end_step < STANDING_SPEED / fps
    }
}

/// Root floor speeds below this (m/s) count as standing.
pub const STANDING_SPEED: f64 = 0.25;
/// A walk counts as set off once its root has travelled this far (m).
pub const SET_OFF: f64 = 0.3;
/// A walk may come to a stand only where that leaves it within this of the path's end (m).
pub const STOP_NEAR_END: f64 = 0.5;

/// What the search sees of a motion graph.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanGraph {
    pub edges: Vec<PlanEdge>,
    /// Node → its out-edges, in a fixed order.
    pub out: Vec<Vec<usize>>,
    /// Edges a walk may start with.
    pub starts: Vec<usize>,
}

impl PlanGraph {
    /// The longest floor step between consecutive frames of any walk (m): within each
    /// edge's track and across each edge into each of its successors.
    pub fn max_step(&self) -> f64 {
        let mut m: f64 = 0.0;
        for e in &self.edges {
            for w in e.track.windows(2) {
                m = m.max(dist(w[1], w[0]));
            }
            let Some(&last) = e.track.last() else {
                continue;
            };
            for &n in &self.out[e.to] {
                if let Some(&first) = self.edges[n].track.first() {
                    let p = e.after.apply(first.0, first.1);
                    m = m.max(dist(p, last));
                }
            }
        }
        m + 1e-9
    }
}

/// A lower bound on the g still to come for a walk at deviation `d` with up to
/// `frames` counted frames left and `remaining` metres of path: each frame the root moves at
/// most `step` and its compared point at most `shrink − step`, so the deviation shrinks by at
/// most `shrink` a frame, and the walk cannot finish the path in fewer than remaining/step
/// frames.
fn remaining_bound(d: f64, frames: usize, remaining: f64, step: f64, shrink: f64) -> f64 {
    let r = (frames as f64).min((remaining / step).floor()).max(0.0);
    let m = r.min((d / shrink).floor());
    m * d - shrink * m * (m + 1.0) / 2.0
}

/// The root's heading in a frame: its forward axis (+z) turned by its rotation, on the floor.
pub fn heading_of(q: glam::DQuat) -> f64 {
    let f = q * glam::DVec3::Z;
    f.x.atan2(f.z)
}

impl PlanGraph {
    /// The pruned graph's kept edges, with chains through choiceless nodes (one way out)
    /// merged into single edges: the search branches only where there is a choice.
    pub fn new(analysis: &Analysis, mg: &MotionGraph) -> PlanGraph {
        PlanGraph::thinned(analysis, mg, 0, 0)
    }

    /// [`PlanGraph::new`] keeping, between each pair of clips, only transitions at least
    /// `gap` frames apart in both clips (the lowest-cost first), then the largest strongly
    /// connected part of what is left.
    pub fn thinned(analysis: &Analysis, mg: &MotionGraph, gap: usize, dwell: usize) -> PlanGraph {
        let mut drop = vec![false; mg.graph.edge_count()];
        if gap > 0 {
            let mut tr: Vec<(f64, usize, usize, usize, usize, usize)> = Vec::new();
            for e in mg.graph.edge_indices() {
                if let crate::graph::Edge::Transition { index } = mg.graph[e] {
                    if mg.kept_edges[e.index()] {
                        let c = &mg.transitions[index].candidate;
                        tr.push((c.rms, c.from, c.to, c.i, c.j, e.index()));
                    }
                }
            }
            tr.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.5.cmp(&b.5)));
            let mut kept: Vec<(usize, usize, usize, usize)> = Vec::new();
            for &(_, a, b, i, j, e) in &tr {
                let near = kept.iter().any(|&(ka, kb, ki, kj)| {
                    ka == a && kb == b && ki.abs_diff(i) < gap && kj.abs_diff(j) < gap
                });
                if near {
                    drop[e] = true;
                } else {
                    kept.push((a, b, i, j));
                }
            }
        }
        let mut edges = Vec::new();
        let mut out = vec![Vec::new(); mg.graph.node_count()];
        for e in mg.graph.edge_indices() {
            if !mg.kept_edges[e.index()] || drop[e.index()] {
                continue;
            }
            let (a, b) = mg.graph.edge_endpoints(e).unwrap();
            let f = mg.edge_frames(analysis, e);
            let track = f.root.iter().map(|p| (p.x, p.z)).collect();
            let heading = heading_of(f.local[0]);
            out[a.index()].push(edges.len());
            edges.push(PlanEdge::new(
                a.index(),
                b.index(),
                track,
                heading,
                mg.edge_transform(e),
                vec![e],
            ));
        }
        let is_clip =
            |e: &PlanEdge| matches!(mg.graph[e.source[0]], crate::graph::Edge::Clip { .. });
        let starts = (0..edges.len()).filter(|&e| is_clip(&edges[e])).collect();
        if dwell > 0 {
            // After a transition, play at least `dwell` frames of the target clip: extend each
            // transition edge along its target clip's edges.
            let mut clip_out = vec![None; out.len()];
            for (i, e) in edges.iter().enumerate() {
                if is_clip(e) {
                    clip_out[e.from] = Some(i);
                }
            }
            for i in 0..edges.len() {
                if is_clip(&edges[i]) {
                    continue;
                }
                let want = edges[i].track.len() + dwell;
                let mut m = edges[i].clone();
                while m.track.len() < want {
                    let Some(n) = clip_out[m.to] else { break };
                    m.append(&edges[n]);
                }
                edges[i] = m.measure();
            }
        }
        PlanGraph { edges, out, starts }.merged().pruned()
    }

    /// The largest strongly connected part: every walk in it can go on for ever.
    pub fn pruned(&self) -> PlanGraph {
        let mut dg = petgraph::graph::DiGraph::<(), ()>::new();
        for _ in 0..self.out.len() {
            dg.add_node(());
        }
        for e in &self.edges {
            dg.add_edge((e.from as u32).into(), (e.to as u32).into(), ());
        }
        let sccs = petgraph::algo::kosaraju_scc(&dg);
        let mut inside = vec![false; self.out.len()];
        if let Some(big) = sccs.iter().max_by_key(|c| c.len()) {
            for n in big {
                inside[n.index()] = true;
            }
        }
        let mut id_of = vec![usize::MAX; self.edges.len()];
        let mut edges = Vec::new();
        let mut out = vec![Vec::new(); self.out.len()];
        for (i, e) in self.edges.iter().enumerate() {
            if inside[e.from] && inside[e.to] {
                id_of[i] = edges.len();
                out[e.from].push(edges.len());
                edges.push(e.clone());
            }
        }
        let starts = self
            .starts
            .iter()
            .map(|&s| id_of[s])
            .filter(|&s| s != usize::MAX)
            .collect();
        PlanGraph { edges, out, starts }
    }

    /// Merges each edge with its successors while they end at a node with one way out.
    /// The merged edges replace the originals; starts are kept (as their merged versions).
    pub fn merged(&self) -> PlanGraph {
        let choiceless = |n: usize| self.out[n].len() == 1;
        let mut edges: Vec<PlanEdge> = Vec::new();
        let mut out = vec![Vec::new(); self.out.len()];
        let mut id_of = vec![usize::MAX; self.edges.len()];
        // Every edge is kept (merged forward): those leaving a choiceless node are reached
        // only inside their predecessors' merges, or as starts.
        for (i, e) in self.edges.iter().enumerate() {
            let mut m = e.clone();
            let mut guard = 0;
            while choiceless(m.to) && guard < self.edges.len() {
                m.append(&self.edges[self.out[m.to][0]]);
                guard += 1;
                if m.to == e.from {
                    break; // a loop of choiceless nodes
                }
            }
            id_of[i] = edges.len();
            out[m.from].push(edges.len());
            edges.push(m.measure());
        }
        let starts = self.starts.iter().map(|&s| id_of[s]).collect();
        PlanGraph { edges, out, starts }
    }
}

/// Options of the search.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlanParams {
    /// Frame rate of the graph's edges.
    pub fps: f64,
    /// How far each search looks ahead (s).
    pub horizon_s: f64,
    /// How much of each search's best walk is kept (s).
    pub commit_s: f64,
    /// Cap on expansions over the whole plan.
    pub max_expansions: u64,
    /// Cap on time (ms, by the observer's clock) over the whole plan.
    pub max_ms: f64,
    /// The pace floor of [`Target`] (m/s): the compared path point moves at least this fast.
    /// 0 scores by eq. 2 alone.
    pub min_speed: f64,
}

impl Default for PlanParams {
    fn default() -> Self {
        PlanParams {
            fps: 30.0,
            horizon_s: 2.0,
            commit_s: 1.0,
            max_expansions: 2_000_000,
            max_ms: 10_000.0,
            min_speed: 0.5,
        }
    }
}

/// Search statistics.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct SearchStats {
    /// Walks extended by one edge (children evaluated).
    pub expanded: u64,
    /// Walks abandoned because their f reached the best complete walk's.
    pub cut: u64,
    /// Horizon searches whose prefix was committed.
    pub committed_steps: u64,
    pub ms: f64,
}

/// The planned walk.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    pub edges: Vec<usize>,
    /// Places the first edge's coordinates in the world.
    pub start: FloorTransform,
    /// f(w) over the frames up to the path's end.
    pub f: f64,
    pub mean_deviation_cm: f64,
    pub max_deviation_cm: f64,
    /// Arc length the root travels over the frames kept.
    pub arc_length: f64,
    /// Frames of the walk up to where it reaches the path's end.
    pub frames: usize,
    pub stats: SearchStats,
    pub notes: Vec<String>,
    /// Whether the walk ends at its [`Goal`] (false for a plain walk, which ends at the
    /// path's end).
    pub reached_goal: bool,
}

/// Where a walk stands after its last edge.
#[derive(Debug, Clone, Copy)]
struct State {
    node: usize,
    place: FloorTransform,
    last: (f64, f64),
    arc: f64,
    /// The compared arc length s* of the last frame (see [`Target`]).
    ahead: f64,
    /// The path segment of `ahead` (a cursor for [`FloorPath::at_from`]).
    seg: usize,
    /// The last edge ended standing.
    standing: bool,
    frames: usize,
    f: f64,
    done: bool,
}

/// Where one search stops: a walk is complete when it has `frames` frames or reaches the
/// path's end.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Horizon {
    pub frames: usize,
}

impl Horizon {
    pub fn frames(frames: usize) -> Horizon {
        Horizon { frames }
    }

    fn reached(&self, s: &State) -> bool {
        s.done || s.frames >= self.frames
    }
}

/// Plays edge `e` from `st`: adds g over its frames, counting frames only until the horizon
/// `h` is reached (and so only until the arc length reaches the path's length).
fn step(g: &PlanGraph, t: &Target, st: &State, e: usize, h: Horizon) -> State {
    step_capped(g, t, st, e, h, f64::INFINITY)
}

/// [`step`] that gives up once f reaches `cap`: such a walk is cut anyway, so the rest of
/// its frames need not be scored (the returned f is then only known to be ≥ cap).
fn step_capped(g: &PlanGraph, t: &Target, st: &State, e: usize, h: Horizon, cap: f64) -> State {
    let edge = &g.edges[e];
    let mut s = *st;
    let len = t.path.length();
    let mut whole = true;
    let place = st.place.applier();
    for (k, &(x, z)) in edge.track.iter().enumerate() {
        if h.reached(&s) {
            whole = false;
            break;
        }
        s.frame(t, edge, k, place.apply(x, z));
        if s.arc >= len && t.goal.is_none() {
            s.done = true;
        }
        if s.f >= cap {
            whole = false;
            break;
        }
    }
    s.standing = edge.end_step < t.stand;
    if whole {
        match t.goal {
            Some(goal) => s.done = goal.reached(g, e, &st.place),
            None => s.done |= t.stops_here(edge, s.arc),
        }
    }
    s.place = edge.after.then_applied(&st.place, &place);
    s.node = edge.to;
    s
}

/// The placement that puts edge `e`'s first frame at the path's start, facing along it.
fn start_place(g: &PlanGraph, path: &FloorPath, e: usize) -> FloorTransform {
    let edge = &g.edges[e];
    let theta = path.start_heading() - edge.heading;
    let r = FloorTransform {
        theta,
        x0: 0.0,
        z0: 0.0,
    };
    let (x, z) = r.apply(edge.track[0].0, edge.track[0].1);
    let p0 = path.points[0];
    FloorTransform {
        theta,
        x0: p0.0 - x,
        z0: p0.1 - z,
    }
}

fn start_state(g: &PlanGraph, path: &FloorPath, e: usize) -> State {
    State::at_start(g.edges[e].from, start_place(g, path, e), path)
}

impl State {
    /// Before a walk's first frame: at `node`, its first edge placed by `place`, at the path's
    /// start.
    fn at_start(node: usize, place: FloorTransform, path: &FloorPath) -> State {
        State {
            node,
            place,
            last: path.points[0],
            arc: 0.0,
            ahead: f64::NEG_INFINITY,
            seg: 1,
            standing: false,
            frames: 0,
            f: 0.0,
            done: false,
        }
    }

    /// Plays frame `k` of `edge`, whose root is placed at `p`: the arc, the compared point and
    /// f move on. Returns the frame's g, |p′ − p| (the one place both the search and
    /// [`evaluate`] score a frame, so they agree to the bit).
    #[inline]
    fn frame(&mut self, t: &Target, edge: &PlanEdge, k: usize, p: (f64, f64)) -> f64 {
        self.arc += if k == 0 {
            dist(p, self.last)
        } else {
            edge.steps[k]
        };
        self.last = p;
        self.frames += 1;
        self.ahead = t.advance(self.ahead, self.arc);
        let (q, seg) = t.path.at_from(self.ahead, self.seg);
        self.seg = seg;
        let d = dist(p, q);
        self.f += d;
        d
    }
}

/// The best walk of one horizon: edges from `from` (or from any start when `None`) until
/// the horizon `h` is reached. Iterative depth-first branch and bound.
fn search_horizon(
    g: &PlanGraph,
    t: &Target,
    from: Option<(State, &[usize])>,
    h: Horizon,
    max_step: f64,
    stats: &mut SearchStats,
    budget: &mut dyn FnMut(&SearchStats) -> bool,
) -> Option<(Vec<usize>, State)> {
    // The children of every walk on the stack, in one pool: each level is a range of it,
    // sorted by g, with a cursor.
    type Child = (f64, usize, State);
    struct Level {
        start: usize,
        next: usize,
    }
    let by_g = |a: &Child, b: &Child| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1));
    let expand = |pool: &mut Vec<Child>, st: &State, edges: &[usize], h: Horizon, cap: f64| {
        let start = pool.len();
        for &e in edges {
            if t.allows(g, st, e) {
                let n = step_capped(g, t, st, e, h, cap);
                pool.push((n.f - st.f, e, n));
            }
        }
        pool[start..].sort_by(by_g);
        start
    };
    let mut pool: Vec<Child> = Vec::with_capacity(256);
    match from {
        Some((st, _)) => {
            expand(&mut pool, &st, &g.out[st.node], h, f64::INFINITY);
        }
        None => {
            for &e in &g.starts {
                let s0 = start_state(g, t.path, e);
                let n = step(g, t, &s0, e, h);
                pool.push((n.f, e, n));
            }
            pool.sort_by(by_g);
        }
    }
    stats.expanded += 1;
    let mut stack = vec![Level { start: 0, next: 0 }];
    let mut walk: Vec<usize> = Vec::new();
    // A first bound: the previous search's walk beyond what it committed (`seed`), played
    // on and finished greedily. Only a bound: the search below still looks at every walk.
    let mut best: Option<(f64, Vec<usize>, State)> = None;
    if let Some((st0, seed)) = from {
        let mut st = st0;
        let mut w = Vec::new();
        let mut ok = true;
        for &e in seed {
            if h.reached(&st) {
                break;
            }
            if g.edges[e].from != st.node || !t.allows(g, &st, e) {
                ok = false;
                break;
            }
            st = step(g, t, &st, e, h);
            w.push(e);
        }
        while ok && !h.reached(&st) {
            let next = g.out[st.node]
                .iter()
                .filter(|&&e| t.allows(g, &st, e))
                .map(|&e| (step(g, t, &st, e, h), e))
                .min_by(|a, b| a.0.f.total_cmp(&b.0.f).then(a.1.cmp(&b.1)));
            match next {
                Some((n, e)) => {
                    st = n;
                    w.push(e);
                }
                None => ok = false,
            }
        }
        if ok && !w.is_empty() {
            best = Some((st.f - st0.f, w, st));
        }
    }
    let base = from.map_or(0.0, |s| s.0.f);
    let path = t.path;
    let shrink = max_step + max_step.max(t.pace);
    while let Some(top) = stack.last_mut() {
        if top.next >= pool.len() {
            pool.truncate(top.start);
            stack.pop();
            walk.pop();
            continue;
        }
        let (_, e, child) = pool[top.next];
        top.next += 1;
        let bound = best.as_ref().map_or(f64::INFINITY, |b| b.0);
        if child.f - base >= bound {
            // Children are sorted by g: the rest of this level is no better.
            stats.cut += (pool.len() - top.next + 1) as u64;
            top.next = pool.len();
            continue;
        }
        let complete = h.reached(&child);
        if !complete && bound.is_finite() {
            let q = path.at_from(child.ahead, child.seg).0;
            let d = dist(child.last, q);
            let lb = remaining_bound(
                d,
                h.frames - child.frames,
                path.length() - child.arc,
                max_step,
                shrink,
            );
            if child.f - base + lb >= bound {
                stats.cut += 1;
                continue;
            }
        }
        if complete {
            let mut w = walk.clone();
            w.push(e);
            best = Some((child.f - base, w, child));
            continue;
        }
        if !budget(stats) {
            break;
        }
        let start = expand(&mut pool, &child, &g.out[child.node], h, base + bound);
        stats.expanded += 1;
        if pool.len() == start {
            continue;
        }
        walk.push(e);
        stack.push(Level { start, next: start });
    }
    best.map(|(_, w, st)| (w, st))
}

/// Plans a walk along `path` on `g`. The observer's clock enforces `max_ms`.
pub fn plan(
    g: &PlanGraph,
    path: &FloorPath,
    p: &PlanParams,
    obs: &mut dyn Observer,
) -> Result<Plan, PlanError> {
    plan_to(g, path, p, None, obs)
}

/// A walk may pass the path's end by this much (m) looking for its [`Goal`].
pub const GOAL_OVERSHOOT_M: f64 = 1.5;

/// [`plan`] toward a [`Goal`]: the walk follows `path` until the goal says it is complete
/// (or, with no goal, until the path's end).
pub fn plan_to(
    g: &PlanGraph,
    path: &FloorPath,
    p: &PlanParams,
    goal: Option<&dyn Goal>,
    obs: &mut dyn Observer,
) -> Result<Plan, PlanError> {
    let bad = |what: String| Err(PlanError::BadParameter { what });
    if !(p.fps.is_finite() && p.fps > 0.0) {
        return bad(format!("the frame rate must be above 0, not {}", p.fps));
    }
    if !(p.horizon_s.is_finite() && p.horizon_s > 0.0 && p.horizon_s <= 30.0) {
        return bad(format!(
            "the horizon must be above 0 and at most 30 s, not {}",
            p.horizon_s
        ));
    }
    if !(p.commit_s.is_finite() && p.commit_s > 0.0 && p.commit_s <= p.horizon_s) {
        return bad(format!(
            "the commit time must be above 0 and at most the horizon, not {}",
            p.commit_s
        ));
    }
    if !(p.min_speed.is_finite() && (0.0..=5.0).contains(&p.min_speed)) {
        return bad(format!(
            "the pace floor must be between 0 and 5 m/s, not {}",
            p.min_speed
        ));
    }
    if g.starts.is_empty() {
        return Err(PlanError::NoGraph);
    }
    let target = Target {
        path,
        pace: p.min_speed / p.fps,
        stand: STANDING_SPEED / p.fps,
        goal,
    };
    let t = &target;
    let t0 = obs.now_ms();
    let horizon = ((p.horizon_s * p.fps).round() as usize).max(1);
    let commit = ((p.commit_s * p.fps).round() as usize).max(1);
    let mut stats = SearchStats::default();
    let mut notes = Vec::new();
    let mut capped = false;
    let mut edges: Vec<usize> = Vec::new();
    let mut state: Option<State> = None;
    let mut seed: Vec<usize> = Vec::new();
    let mut start = FloorTransform::IDENTITY;
    let max_step = g.max_step();
    // Frames and arc of the whole walk grow as prefixes are committed.
    // A walk that has not finished after this many frames makes no progress worth waiting
    // for (the path at a tenth of a slow walk's speed).
    // A walk toward a goal gives up sooner: once it could have walked the path and the
    // overshoot at the pace floor (or 0.25 m/s), and 2 s more.
    let max_frames = match goal {
        None => (path.length() / 0.1 * p.fps).ceil() as usize + horizon,
        Some(_) => ((path.length() + GOAL_OVERSHOOT_M) / p.min_speed.max(0.25) * p.fps
            + 2.0 * p.fps)
            .ceil() as usize,
    };
    let mut clock_check = 0u32;
    let mut reached_goal = false;
    loop {
        let counted = state.map_or(0, |s| s.frames);
        if counted > max_frames {
            notes.push(if goal.is_some() {
                format!(
                    "the walk found no goal after {:.0} s ({:.1} m walked of a {:.1} m path)",
                    counted as f64 / p.fps,
                    state.map_or(0.0, |s| s.arc),
                    path.length()
                )
            } else {
                format!(
                    "the walk makes no progress: {:.1} m of {:.1} m after {:.0} s",
                    state.map_or(0.0, |s| s.arc),
                    path.length(),
                    counted as f64 / p.fps
                )
            });
            break;
        }
        if stats.expanded >= p.max_expansions || obs.now_ms() - t0 > p.max_ms {
            notes.push(format!(
                "search capped ({} expansions, {:.0} ms): the walk stops short of the path's end",
                stats.expanded,
                obs.now_ms() - t0
            ));
            break;
        }
        let h = Horizon::frames(counted + horizon);
        let c = Horizon::frames(counted + commit);
        let mut over = false;
        let max_exp = p.max_expansions;
        let max_ms = p.max_ms;
        let mut budget = |st: &SearchStats| {
            if st.expanded >= max_exp {
                over = true;
                return false;
            }
            clock_check += 1;
            if clock_check.is_multiple_of(256) && obs.now_ms() - t0 > max_ms {
                over = true;
                return false;
            }
            true
        };
        let found = search_horizon(
            g,
            t,
            state.map(|s| (s, seed.as_slice())),
            h,
            max_step,
            &mut stats,
            &mut budget,
        );
        let Some((walk, end)) = found else {
            notes.push("the search found no walk within its budget".into());
            break;
        };
        if over && !capped {
            capped = true;
            notes.push(format!(
                "search capped ({} expansions, {:.0} ms): the walk is the best found so far",
                stats.expanded,
                obs.now_ms() - t0
            ));
        }
        // Replay the walk, committing its edges until the commit horizon is reached, but not
        // an edge whose tail runs past the frames this search scored (unless it is the first):
        // where such an edge leads was never looked at.
        let mut st = match state {
            Some(s) => s,
            None => {
                start = start_place(g, path, walk[0]);
                start_state(g, path, walk[0])
            }
        };
        let mut took = 0;
        for &e in &walk {
            let next = step(g, t, &st, e, Horizon::frames(usize::MAX));
            if took > 0 && !end.done && next.frames > end.frames {
                break;
            }
            st = next;
            edges.push(e);
            took += 1;
            if c.reached(&st) {
                break;
            }
        }
        stats.committed_steps += 1;
        obs.progress("plan", (st.arc / path.length()).min(1.0));
        if st.done {
            reached_goal = goal.is_some();
            break;
        }
        if goal.is_some() && st.arc > path.length() + GOAL_OVERSHOOT_M {
            notes.push(format!(
                "the walk passed the path's end by {GOAL_OVERSHOOT_M} m without reaching its goal"
            ));
            break;
        }
        if capped {
            // Out of budget: keep the rest of the best walk found, then stop.
            edges.extend(walk.iter().skip(took));
            notes.push("the walk stops short of the path's end".into());
            break;
        }
        seed = walk[took..].to_vec();
        state = Some(st);
    }
    stats.ms = obs.now_ms() - t0;
    let mut plan = Plan {
        edges,
        start,
        f: 0.0,
        mean_deviation_cm: 0.0,
        max_deviation_cm: 0.0,
        arc_length: 0.0,
        frames: 0,
        stats,
        notes,
        reached_goal,
    };
    evaluate(g, t, &mut plan);
    Ok(plan)
}

/// Recomputes f, deviations, arc length and frames of a plan's walk from scratch.
pub fn evaluate(g: &PlanGraph, t: &Target, plan: &mut Plan) {
    let path = t.path;
    let mut max = 0.0f64;
    let mut st = State::at_start(0, plan.start, path);
    'outer: for &e in &plan.edges {
        let edge = &g.edges[e];
        let placer = st.place.applier();
        for (k, &(x, z)) in edge.track.iter().enumerate() {
            max = max.max(st.frame(t, edge, k, placer.apply(x, z)));
            if st.arc >= path.length() && t.goal.is_none() {
                break 'outer;
            }
        }
        if t.goal.is_none() && t.stops_here(edge, st.arc) {
            break;
        }
        st.place = edge.after.then(&st.place);
    }
    let (sum, n, arc) = (st.f, st.frames, st.arc);
    plan.f = sum;
    plan.mean_deviation_cm = if n > 0 { sum / n as f64 * 100.0 } else { 0.0 };
    plan.max_deviation_cm = max * 100.0;
    plan.arc_length = arc;
    plan.frames = n;
}

/// The planned walk as one continuous motion in world coordinates, cut where it reaches
/// the path's end (or comes to a stand near it).
pub fn synthesize(analysis: &Analysis, mg: &MotionGraph, g: &PlanGraph, plan: &Plan) -> LocalPoses {
    let walk: Vec<EdgeIndex> = plan
        .edges
        .iter()
        .flat_map(|&e| g.edges[e].source.iter().copied())
        .collect();
    let mut m = mg.play_from(analysis, &walk, plan.start);
    m.frames = m.frames.min(plan.frames);
    m.root.truncate(m.frames);
    m.local.truncate(m.frames * m.joints);
    m
}

/// Exhaustive search of one horizon from the path's start (the test oracle for
/// branch and bound): the lowest f over every walk that completes horizon `h`.
pub fn exhaustive_first_horizon(
    g: &PlanGraph,
    t: &Target,
    h: Horizon,
) -> Option<(f64, Vec<usize>)> {
    let path = t.path;
    let mut best: Option<(f64, Vec<usize>)> = None;
    let mut stack: Vec<(State, Vec<usize>)> = g
        .starts
        .iter()
        .map(|&e| {
            let s0 = start_state(g, path, e);
            (step(g, t, &s0, e, h), vec![e])
        })
        .collect();
    while let Some((st, w)) = stack.pop() {
        if h.reached(&st) {
            if best
                .as_ref()
                .is_none_or(|b| st.f < b.0 || (st.f == b.0 && w < b.1))
            {
                best = Some((st.f, w));
            }
            continue;
        }
        for &e in g.out[st.node].iter().filter(|&&e| t.allows(g, &st, e)) {
            let mut w2 = w.clone();
            w2.push(e);
            stack.push((step(g, t, &st, e, h), w2));
        }
    }
    best
}

/// The first horizon's best walk by branch and bound (for the property test).
pub fn branch_and_bound_first_horizon(
    g: &PlanGraph,
    t: &Target,
    h: Horizon,
) -> Option<(f64, Vec<usize>)> {
    let mut stats = SearchStats::default();
    search_horizon(g, t, None, h, g.max_step(), &mut stats, &mut |_| true).map(|(w, st)| (st.f, w))
}
