//! The motion graph as the page's inspector reads it: a `serde` summary, and the nodes, edges
//! and transitions as flat tables of numbers (a library of ten minutes has over a million of
//! them).

use super::{Analysis, Edge, GraphParams, GraphStats, MotionGraph, Timings};
use serde::Serialize;

/// `Library.graph_json` parsed: the build's summary. Its nodes, edges and transitions cross
/// as [`GraphTables`] (typed arrays). Without a graph at this threshold, `error` says why and
/// `stats` is absent.
#[derive(Serialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[cfg_attr(feature = "ts", ts(rename = "GraphJson"))]
pub struct GraphReport<'a> {
    pub clips: Vec<ClipReport<'a>>,
    pub params: &'a GraphParams,
    /// Clips left out (shorter than the window), and how the build went.
    pub notes: &'a [String],
    /// Why the threshold gives no graph, if it does not.
    pub error: Option<&'a str>,
    /// Where the threshold was chosen for the one asked: what and why.
    pub threshold_note: Option<&'a str>,
    /// Frames of all graph clips at the working rate (also when there is no graph).
    pub frames: usize,
    pub minima: usize,
    pub overview: OverviewReport,
    #[serde(skip_serializing_if = "Option::is_none")]
    #[cfg_attr(feature = "ts", ts(optional))]
    pub stats: Option<GraphStats>,
    pub timings_ms: Timings,
}

/// A clip of the graph. `id` is the core clip id it was built from. Frames at the working rate.
#[derive(Serialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[cfg_attr(feature = "ts", ts(rename = "GraphClip"))]
pub struct ClipReport<'a> {
    pub id: u32,
    pub name: &'a str,
    pub frames: usize,
}

/// The overview image: `size` × `size` cells, `scale` frames per cell.
#[derive(Serialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[cfg_attr(feature = "ts", ts(rename = "GraphOverview"))]
pub struct OverviewReport {
    pub size: usize,
    pub scale: f64,
}

/// The graph's nodes, edges and transitions as flat tables of numbers, for the page: a library
/// of ten minutes has over a million of them, and typed arrays cross to the page without a
/// parse or a copy (`web/src/graph-tables.ts` reads them). Clip numbers index
/// `GraphJson.clips`; frames are at the working rate; `kept`: 1 if in the largest strongly
/// connected component.
#[derive(Debug, Default)]
pub struct GraphTables {
    /// [`GraphTables::NODE`] numbers a node (about to play that frame): clip, frame, kept, its
    /// component (0: the one kept, then by size) and what pruning saw at it
    /// ([`super::prune::NodeRole`]: 0 kept, 1 dead end, 2 in a sink, 3 in another component).
    pub nodes: Vec<u32>,
    /// [`GraphTables::EDGE`] numbers an edge: from node, to node, kind (0: frames start…end of
    /// clip `what`; 1: transition number `what`, start = end = 0), what, start, end, kept.
    pub edges: Vec<u32>,
    /// [`GraphTables::TRANSITION`] numbers a transition A_i → B_j: from clip, i, to clip, j,
    /// kept.
    pub transitions: Vec<u32>,
    /// Each transition's RMS distance, cm.
    pub rms_cm: Vec<f64>,
}

impl GraphTables {
    pub const NODE: usize = 5;
    pub const EDGE: usize = 7;
    pub const TRANSITION: usize = 5;

    pub fn new(g: &MotionGraph) -> GraphTables {
        // Frames, nodes and edges are bounded far below 2³² by the library's limits.
        let n = |v: usize| v as u32;
        let mut t = GraphTables::default();
        for node in g.graph.node_indices() {
            let w = &g.graph[node];
            let i = node.index();
            t.nodes.extend([
                n(w.clip),
                n(w.frame),
                n(g.kept_nodes[i] as usize),
                g.pruning.component[i],
                g.pruning.role[i] as u32,
            ]);
        }
        let mut kept_transition = vec![false; g.transitions.len()];
        for e in g.graph.edge_indices() {
            let (a, z) = g.graph.edge_endpoints(e).expect("an edge of the graph");
            let kept = g.kept_edges[e.index()];
            let (kind, what, start, end) = match g.graph[e] {
                Edge::Clip { clip, start, end } => (0, clip, start, end),
                Edge::Transition { index } => {
                    kept_transition[index] = kept;
                    (1, index, 0, 0)
                }
            };
            t.edges.extend([
                n(a.index()),
                n(z.index()),
                kind,
                n(what),
                n(start),
                n(end),
                n(kept as usize),
            ]);
        }
        for (tr, &kept) in g.transitions.iter().zip(&kept_transition) {
            let c = &tr.candidate;
            t.transitions
                .extend([n(c.from), n(c.i), n(c.to), n(c.j), n(kept as usize)]);
            t.rms_cm.push(c.rms * 100.0);
        }
        t
    }
}

impl<'a> GraphReport<'a> {
    pub fn new(
        an: &'a Analysis,
        graph: Option<&'a MotionGraph>,
        clip_ids: &[u32],
        error: Option<&'a str>,
        threshold_note: Option<&'a str>,
    ) -> GraphReport<'a> {
        let clips = an
            .clips
            .iter()
            .map(|c| ClipReport {
                id: clip_ids[c.source],
                name: &c.name,
                frames: c.local.frames,
            })
            .collect();
        GraphReport {
            clips,
            params: &an.params,
            notes: &an.notes,
            error,
            threshold_note,
            frames: an.frames(),
            minima: an.minima.len(),
            overview: OverviewReport {
                size: an.overview.size,
                scale: an.overview.scale,
            },
            stats: graph.map(|g| g.stats),
            timings_ms: match graph {
                Some(g) => an.timings.with_graph(&g.timings),
                None => an.timings,
            },
        }
    }
}

/// The TypeScript declarations of this report, as `web/src/core/generated/graph.ts` holds them
/// (`tests/ts_types.rs` checks the file is current).
#[cfg(feature = "ts")]
pub fn typescript() -> String {
    use ts_rs::TS;
    let cfg = ts_rs::Config::default();
    let decls = [
        GraphReport::decl(&cfg),
        ClipReport::decl(&cfg),
        OverviewReport::decl(&cfg),
        GraphParams::decl(&cfg),
        GraphStats::decl(&cfg),
        super::prune::PruneCounts::decl(&cfg),
        Timings::decl(&cfg),
        super::cell::DistanceCell::decl(&cfg),
        super::distance::DistanceTerms::decl(&cfg),
    ];
    declarations("rust-core/src/graph/report.rs", &decls)
}

/// A generated TypeScript file: a header naming `source` and how to rewrite it, then each
/// declaration exported.
#[cfg(feature = "ts")]
pub fn declarations(source: &str, decls: &[String]) -> String {
    let mut out = format!(
        "// Generated from {source} by ts-rs: do not edit. To rewrite it:\n\
         // WALKREACH_WRITE_TS=1 cargo test -p walkreach --test ts_types\n\n"
    );
    for d in decls {
        out.push_str("export ");
        out.push_str(d);
        out.push_str("\n\n");
    }
    out.truncate(out.trim_end().len());
    out.push('\n');
    out
}
