//! From a planned walk to its score and its motion.

use super::walk::State;
use super::{Plan, PlanGraph, Target};
use crate::graph::{Analysis, MotionGraph};
use crate::LocalPoses;
use petgraph::graph::EdgeIndex;

/// The end of the path whose fit [`Plan`] reports apart: the frames compared with its last
/// this many metres (the end of a path is part of the path).
pub const END_M: f64 = 2.0;

/// One frame of a walk as it is scored: the arc length s* of the path point it is compared
/// with, and its deviation g (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrameFit {
    pub compared_arc: f64,
    pub deviation: f64,
}

/// Every frame of a plan's walk, scored as the search scores it, and the walk's arc length.
pub fn frame_fits(g: &PlanGraph, t: &Target, plan: &Plan) -> (Vec<FrameFit>, f64) {
    let path = t.path;
    let mut out = Vec::new();
    let mut st = State::at_start(0, plan.start, path);
    'outer: for &e in &plan.edges {
        let edge = &g.edges[e];
        let placer = st.place.applier();
        for (k, &(x, z)) in edge.track.iter().enumerate() {
            let deviation = st.frame(t, edge, k, placer.apply(x, z));
            out.push(FrameFit {
                compared_arc: st.ahead,
                deviation,
            });
            if st.arc >= path.length() && t.goal.is_none() {
                break 'outer;
            }
        }
        if t.goal.is_none() && t.stops_here(edge, st.arc) {
            break;
        }
        st.place = edge.after.then(&st.place);
    }
    (out, st.arc)
}

/// Recomputes f, deviations, arc length and frames of a plan's walk from scratch.
pub fn evaluate(g: &PlanGraph, t: &Target, plan: &mut Plan) {
    let (fits, arc) = frame_fits(g, t, plan);
    let n = fits.len();
    // Summed in frame order, as the search sums f.
    plan.f = fits.iter().fold(0.0, |f, x| f + x.deviation);
    plan.mean_deviation_cm = if n > 0 {
        plan.f / n as f64 * 100.0
    } else {
        0.0
    };
    plan.max_deviation_cm = fits.iter().map(|x| x.deviation).fold(0.0, f64::max) * 100.0;
    let end = t.path.length() - END_M;
    let tail: Vec<f64> = fits
        .iter()
        .filter(|x| x.compared_arc >= end)
        .map(|x| x.deviation)
        .collect();
    plan.end_mean_deviation_cm = if tail.is_empty() {
        0.0
    } else {
        tail.iter().sum::<f64>() / tail.len() as f64 * 100.0
    };
    plan.end_max_deviation_cm = tail.iter().copied().fold(0.0, f64::max) * 100.0;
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
