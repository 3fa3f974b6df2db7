//! From a planned walk to its score and its motion.

use super::walk::State;
use super::{Plan, PlanGraph, Target};
use crate::footskate::{CleanReport, FootCleanup};
use crate::graph::{Analysis, MotionGraph};
use crate::quality::{self, Plants, Skate};
use crate::{LocalPoses, Skeleton};
use petgraph::graph::EdgeIndex;
use serde::Serialize;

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
    let end = t.path.length() - END_M;
    let (f, n, max) = totals(fits.iter());
    let (end_sum, end_n, end_max) = totals(fits.iter().filter(|x| x.compared_arc >= end));
    plan.f = f;
    plan.mean_deviation_cm = mean_cm(f, n);
    plan.max_deviation_cm = max * 100.0;
    plan.end_mean_deviation_cm = mean_cm(end_sum, end_n);
    plan.end_max_deviation_cm = end_max * 100.0;
    plan.arc_length = arc;
    plan.frames = n;
}

/// The sum (in frame order, as the search sums f), count and max of some frames' deviations.
fn totals<'a>(fits: impl Iterator<Item = &'a FrameFit>) -> (f64, usize, f64) {
    fits.fold((0.0, 0, 0.0), |(sum, n, max), x| {
        (sum + x.deviation, n + 1, f64::max(max, x.deviation))
    })
}

/// A mean deviation in cm (0 over no frames).
fn mean_cm(sum: f64, n: usize) -> f64 {
    if n > 0 {
        sum / n as f64 * 100.0
    } else {
        0.0
    }
}

/// The motion-graph edges a plan's walk plays, in order.
pub fn walk_edges(g: &PlanGraph, plan: &Plan) -> Vec<EdgeIndex> {
    source_edges(g, &plan.edges)
}

/// The motion-graph edges the search-graph edges `edges` stand for, in order.
pub fn source_edges(g: &PlanGraph, edges: &[usize]) -> Vec<EdgeIndex> {
    edges
        .iter()
        .flat_map(|&e| g.edges[e].source.iter().copied())
        .collect()
}

/// The planned walk as one continuous motion in world coordinates, cut where it reaches
/// the path's end (or comes to a stand near it), as the graph plays it (feet not held).
pub fn synthesize(analysis: &Analysis, mg: &MotionGraph, g: &PlanGraph, plan: &Plan) -> LocalPoses {
    let mut m = mg.play_from(analysis, &walk_edges(g, plan), plan.start);
    cut(&mut m, plan.frames);
    m
}

/// Keeps the first `frames` frames of `m`.
fn cut(m: &mut LocalPoses, frames: usize) {
    m.frames = m.frames.min(frames);
    m.root.truncate(m.frames);
    m.local.truncate(m.frames * m.joints);
}

/// How a planned walk's motion ends.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub enum Ending {
    /// Standing at the path's end, facing `turned_deg` from the way it ends: the plan arrived
    /// ([`super::Arrival`]), and the walk's last `settle_s` were shifted `moved_m` onto the end
    /// ([`super::settle`]).
    Standing {
        moved_m: f64,
        turned_deg: f64,
        settle_s: f64,
    },
    /// At the double support (both feet planted) nearest where the walk reaches the path's
    /// end: `shift` frames after it (before it if negative).
    DoubleSupport {
        #[cfg_attr(feature = "ts", ts(type = "number"))]
        shift: i64,
    },
    /// At the walk's goal (the manipulation planner's placement, [`super::Goal`]).
    Goal,
    /// Where the walk reaches the path's end (no double support within
    /// [`DOUBLE_SUPPORT_WITHIN_S`], or a skeleton without feet).
    PathEnd,
}

/// A walk that does not arrive standing ends at a double support at most this far (s) from
/// where it reaches the path's end (a stride's double supports are half a cycle apart, about
/// 0.5 s at a slow walk).
pub const DOUBLE_SUPPORT_WITHIN_S: f64 = 0.6;

/// A planned walk's motion, its feet held where they land or as the graph plays it, and how
/// much they skate either way.
#[derive(Debug, Clone, PartialEq)]
pub struct Synthesized {
    pub motion: LocalPoses,
    /// The plants the feet were held through (`None`: not held).
    pub plants: Option<Plants>,
    /// The skate of `motion`, and of the walk as the graph plays it (`None`: a skeleton
    /// without feet).
    pub skate: Option<Skate>,
    pub raw_skate: Option<Skate>,
    /// What the cleanup did (`None`: not held).
    pub cleanup: Option<CleanReport>,
    /// How the motion ends.
    pub ending: Ending,
}

/// [`synthesize`], then (given `feet`) the footskate cleanup of its plants carried from the
/// graph's clips; measured before and after. A walk that did not arrive standing ends at the
/// nearest double support ([`Ending`]).
pub fn synthesize_walk(
    analysis: &Analysis,
    mg: &MotionGraph,
    g: &PlanGraph,
    plan: &Plan,
    skeleton: &Skeleton,
    feet: Option<&FootCleanup>,
) -> Synthesized {
    let edges = walk_edges(g, plan);
    let mut raw = mg.play_from(analysis, &edges, plan.start);
    let within = (DOUBLE_SUPPORT_WITHIN_S * raw.fps).round() as usize;
    // How the motion ends; `None`: at a double support near the path's end (looked for
    // `within` frames either side).
    let ending = match plan.arrived {
        _ if plan.reached_goal => {
            cut(&mut raw, plan.frames);
            Some(Ending::Goal)
        }
        Some(a) => {
            cut(&mut raw, plan.frames);
            let (moved, settle_s) = super::settle(&mut raw, &a.arrival);
            Some(Ending::Standing {
                moved_m: moved,
                turned_deg: a.stand.turned.to_degrees(),
                settle_s,
            })
        }
        None => {
            cut(&mut raw, plan.frames + within);
            None
        }
    };
    let mut held = feet.map(|feet| {
        // The plants carried from the clips, over the frames kept.
        let plants = feet.walk_plants(analysis, mg, &edges, raw.frames);
        feet.clean(skeleton, &raw, &plants)
    });
    let ending = ending.unwrap_or_else(|| {
        // Found on the motion shown (held feet stand a few millimetres from where the graph
        // puts them).
        let shown = held.as_ref().map_or(&raw, |c| &c.motion);
        let both = quality::FootPoints::of(skeleton)
            .ok()
            .map(|points| quality::double_support(&crate::fk::forward(skeleton, shown), &points));
        let (frames, ending) = match both
            .as_ref()
            .and_then(|b| nearest_double_support(b, plan.frames, within))
        {
            Some(last) => (
                last + 1,
                Ending::DoubleSupport {
                    shift: last as i64 + 1 - plan.frames as i64,
                },
            ),
            None => (plan.frames, Ending::PathEnd),
        };
        cut(&mut raw, frames);
        if let Some(c) = &mut held {
            cut(&mut c.motion, frames);
            c.plants.truncate(frames);
        }
        ending
    });
    let joints = quality::FootJoints::of(skeleton).ok();
    let skate_of =
        |m: &LocalPoses| joints.map(|j| quality::skate(&crate::fk::forward(skeleton, m), &j));
    let raw_skate = skate_of(&raw);
    match held {
        Some(c) => Synthesized {
            skate: skate_of(&c.motion),
            raw_skate,
            motion: c.motion,
            plants: Some(c.plants),
            cleanup: Some(c.report),
            ending,
        },
        None => Synthesized {
            motion: raw,
            plants: None,
            skate: raw_skate,
            raw_skate,
            cleanup: None,
            ending,
        },
    }
}

/// The frame nearest `frames − 1` (the walk's last frame at the path's end), at most `within`
/// frames from it, where `both` says both feet are on the floor (the later of two equally
/// near).
fn nearest_double_support(both: &[bool], frames: usize, within: usize) -> Option<usize> {
    let end = frames.checked_sub(1)?;
    (0..=within).find_map(|d| {
        [end + d, end.wrapping_sub(d)]
            .into_iter()
            .find(|&f| both.get(f).copied().unwrap_or(false))
    })
}
