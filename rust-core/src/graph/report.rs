//! The motion graph as the page's inspector reads it: one `serde` report, serialised straight
//! from these structs (a library of ten minutes has over a million nodes, edges and
//! transitions: no intermediate JSON tree).

use super::{Analysis, Edge, GraphParams, GraphStats, MotionGraph, Timings};
use serde::Serialize;

/// A built graph's report. `clip_ids[n]`: the caller's id of the analysis's source clip `n`.
#[derive(Serialize)]
pub struct GraphReport<'a> {
    pub clips: Vec<ClipReport<'a>>,
    pub params: &'a GraphParams,
    pub notes: &'a [String],
    /// Why the threshold gives no graph, if it does not.
    pub error: Option<&'a str>,
    /// Where the threshold was chosen for the one asked: what and why.
    pub threshold_note: Option<&'a str>,
    pub frames: usize,
    pub minima: usize,
    pub overview: OverviewReport,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stats: Option<GraphStats>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub nodes: Option<Vec<NodeReport>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub edges: Option<Vec<EdgeReport>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub transitions: Option<Vec<TransitionReport>>,
    pub timings_ms: Timings,
}

#[derive(Serialize)]
pub struct ClipReport<'a> {
    pub id: u32,
    pub name: &'a str,
    pub frames: usize,
}

#[derive(Serialize)]
pub struct OverviewReport {
    pub size: usize,
    pub scale: f64,
}

#[derive(Serialize)]
pub struct NodeReport {
    pub clip: usize,
    pub frame: usize,
    pub kept: bool,
}

#[derive(Serialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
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

#[derive(Serialize)]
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
