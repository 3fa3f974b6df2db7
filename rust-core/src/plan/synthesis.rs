//! From a planned walk to its score and its motion.

use super::walk::State;
use super::{Plan, PlanGraph, Target};
use crate::graph::{Analysis, MotionGraph};
use crate::LocalPoses;
use petgraph::graph::EdgeIndex;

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
