//! The search's view of a motion graph: each edge's root track on the floor and the floor
//! transform it applies, with choiceless chains merged and the largest strongly connected part
//! kept.

use super::dist;
use super::target::STANDING_SPEED;
use crate::graph::distance::FloorTransform;
use crate::graph::{Analysis, MotionGraph};
use crate::num::Det;
use petgraph::graph::EdgeIndex;

/// One searchable edge: its root's floor positions in its own coordinates and what it does
/// to the placement of what follows.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PlanEdge {
    pub from: usize,
    pub to: usize,
    pub track: Vec<(f64, f64)>,
    /// Heading (atan2(dx, dz) of the root's forward axis) at the first frame.
    pub heading: f64,
    /// The heading at the last frame (in the track's coordinates, as `heading`).
    pub end_heading: f64,
    pub after: FloorTransform,
    /// The motion-graph edges this stands for, in order (empty in hand-built test graphs,
    /// and in a graph sent to a worker that only searches).
    #[serde(skip)]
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
    /// An edge with its lengths measured, its end heading that of what follows it when that
    /// starts at heading 0 (set it with [`PlanEdge::ending_at`] where the track's frames say).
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
            end_heading: heading + after.theta,
            after,
            source,
            length: 0.0,
            end_step: 0.0,
            steps: Vec::new(),
        }
        .measure()
    }

    /// The edge with its last frame's heading `end_heading`.
    pub fn ending_at(self, end_heading: f64) -> PlanEdge {
        PlanEdge {
            end_heading,
            ..self
        }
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
        self.end_heading = next.end_heading + place.theta;
        self.source.extend(next.source.iter().copied());
        self.to = next.to;
    }

    /// Whether the root stands (moves slower than [`STANDING_SPEED`]) at the edge's end.
    pub fn ends_standing(&self, fps: f64) -> bool {
        self.end_step < STANDING_SPEED / fps
    }
}
/// What the search sees of a motion graph.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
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
        for (i, e) in self.edges.iter().enumerate() {
            for w in e.track.windows(2) {
                m = m.max(dist(w[1], w[0]));
            }
            for d in self.junctions(i) {
                m = m.max(d);
            }
        }
        m + 1e-9
    }

    /// The floor steps from edge `e`'s last frame into the first frame of each edge that can
    /// follow it (placed by `e`'s transform), in the order of its successor's out-edges.
    pub fn junctions(&self, e: usize) -> impl Iterator<Item = f64> + '_ {
        let edge = &self.edges[e];
        let last = edge.track.last().copied();
        self.out[edge.to].iter().filter_map(move |&n| {
            let (last, first) = (last?, *self.edges[n].track.first()?);
            Some(dist(edge.after.apply(first.0, first.1), last))
        })
    }
}
/// The root's heading in a frame: its forward axis (+z) turned by its rotation, on the floor.
pub fn heading_of(q: glam::DQuat) -> f64 {
    let f = q * glam::DVec3::Z;
    f.x.datan2(f.z)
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
            let (root, first, last) = mg.edge_root(analysis, e);
            let track = root.iter().map(|p| (p.x, p.z)).collect();
            let heading = heading_of(first);
            let end_heading = heading_of(last);
            out[a.index()].push(edges.len());
            edges.push(
                PlanEdge::new(
                    a.index(),
                    b.index(),
                    track,
                    heading,
                    mg.edge_transform(e),
                    vec![e],
                )
                .ending_at(end_heading),
            );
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

    /// The largest strongly connected part (as [`crate::graph::largest_cycle_component`] picks
    /// it for the motion graph): every walk in it can go on for ever.
    pub fn pruned(&self) -> PlanGraph {
        let mut dg = petgraph::graph::DiGraph::<(), ()>::new();
        for _ in 0..self.out.len() {
            dg.add_node(());
        }
        for e in &self.edges {
            dg.add_edge((e.from as u32).into(), (e.to as u32).into(), ());
        }
        let inside = crate::graph::largest_cycle_component(&dg)
            .unwrap_or_else(|| vec![false; self.out.len()]);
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
