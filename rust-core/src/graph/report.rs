//! The motion graph as the page's inspector reads it: one `serde` report, serialised straight
//! from these structs (a library of ten minutes has over a million nodes, edges and
//! transitions: no intermediate JSON tree).

use super::{Analysis, Edge, GraphParams, GraphStats, MotionGraph, Timings};
use serde::Serialize;

/// `Library.graph_json` parsed. Without a graph at this threshold, `error` says why, and
/// `stats`, `nodes`, `edges`, `transitions` are absent.
#[derive(Serialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[cfg_attr(feature = "ts", ts(rename = "GraphJson"))]
pub struct GraphReport<'a> {
    pub clips: Vec<ClipReport<'a>>,
    pub params: &'a GraphParams,
    /// Clips left out (shorter than the window).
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
    #[serde(skip_serializing_if = "Option::is_none")]
    #[cfg_attr(feature = "ts", ts(optional))]
    pub nodes: Option<Vec<NodeReport>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    #[cfg_attr(feature = "ts", ts(optional))]
    pub edges: Option<Vec<EdgeReport>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    #[cfg_attr(feature = "ts", ts(optional))]
    pub transitions: Option<Vec<TransitionReport>>,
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

/// A node: about to play frame `frame` of clip `clip`.
#[derive(Serialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[cfg_attr(feature = "ts", ts(rename = "GraphNode"))]
pub struct NodeReport {
    pub clip: usize,
    pub frame: usize,
    /// In the largest strongly connected component.
    pub kept: bool,
}

/// An edge: frames `start…end` of one clip between consecutive nodes, or transition
/// `transition` (an index into `GraphJson.transitions`).
#[derive(Serialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[cfg_attr(feature = "ts", ts(rename = "GraphEdge"))]
pub enum EdgeReport {
    Clip {
        from: usize,
        to: usize,
        clip: usize,
        start: usize,
        end: usize,
        kept: bool,
    },
    Transition {
        from: usize,
        to: usize,
        transition: usize,
        kept: bool,
    },
}

/// A transition A_i → B_j: `from`/`to` index `GraphJson.clips`; `i`, `j` are frames.
#[derive(Serialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[cfg_attr(feature = "ts", ts(rename = "GraphTransition"))]
pub struct TransitionReport {
    pub from: usize,
    pub i: usize,
    pub to: usize,
    pub j: usize,
    pub rms_cm: f64,
    pub kept: bool,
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
        let mut report = GraphReport {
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
            stats: None,
            nodes: None,
            edges: None,
            transitions: None,
            timings_ms: an.timings,
        };
        if let Some(g) = graph {
            report.timings_ms = an.timings.with_graph(&g.timings);
            report.stats = Some(g.stats);
            report.nodes = Some(
                g.graph
                    .node_indices()
                    .map(|n| NodeReport {
                        clip: g.graph[n].clip,
                        frame: g.graph[n].frame,
                        kept: g.kept_nodes[n.index()],
                    })
                    .collect(),
            );
            let mut kept_transition = vec![false; g.transitions.len()];
            report.edges = Some(
                g.graph
                    .edge_indices()
                    .map(|e| {
                        let (a, z) = g.graph.edge_endpoints(e).expect("an edge of the graph");
                        let (from, to, kept) = (a.index(), z.index(), g.kept_edges[e.index()]);
                        match g.graph[e] {
                            Edge::Clip { clip, start, end } => EdgeReport::Clip {
                                from,
                                to,
                                clip,
                                start,
                                end,
                                kept,
                            },
                            Edge::Transition { index } => {
                                kept_transition[index] = kept;
                                EdgeReport::Transition {
                                    from,
                                    to,
                                    transition: index,
                                    kept,
                                }
                            }
                        }
                    })
                    .collect(),
            );
            report.transitions = Some(
                g.transitions
                    .iter()
                    .zip(&kept_transition)
                    .map(|(t, &kept)| {
                        let c = &t.candidate;
                        TransitionReport {
                            from: c.from,
                            i: c.i,
                            to: c.to,
                            j: c.j,
                            rms_cm: c.rms * 100.0,
                            kept,
                        }
                    })
                    .collect(),
            );
        }
        report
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
        NodeReport::decl(&cfg),
        EdgeReport::decl(&cfg),
        TransitionReport::decl(&cfg),
        GraphParams::decl(&cfg),
        GraphStats::decl(&cfg),
        Timings::decl(&cfg),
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
