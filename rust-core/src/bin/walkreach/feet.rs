//! The feet of a planned walk: held where they land (footskate cleanup) unless `--raw-feet`,
//! and the plan's line about them.

use walkreach::footskate::{CleanParams, FootCleanup};
use walkreach::graph::{Analysis, MotionGraph};
use walkreach::plan::{self, Ending, Plan, PlanGraph, Synthesized};
use walkreach::Skeleton;

/// What holding the feet needs of a graph: `None` if `raw` (or the skeleton has no legs to
/// hold them with). Made once per graph: it finds every clip's plants.
pub fn cleanup(s: &Skeleton, an: &Analysis, raw: bool) -> Option<FootCleanup> {
    if raw {
        None
    } else {
        FootCleanup::new(s, an, CleanParams::default()).ok()
    }
}

/// `plan`'s walk, its feet held if `feet` is given.
pub fn walk(
    s: &Skeleton,
    an: &Analysis,
    mg: &MotionGraph,
    pg: &PlanGraph,
    plan: &Plan,
    feet: Option<&FootCleanup>,
) -> Synthesized {
    plan::synthesize_walk(an, mg, pg, plan, s, feet)
}

/// The plan's feet line: the skate, and before the cleanup when it ran.
pub fn line(w: &Synthesized) -> Option<String> {
    let sk = w.skate?;
    let mut line = format!(
        "feet: weighted contact speed {:.2} cm/s, a planted foot slides in {:.1} % of frames",
        sk.contact_speed_cm_s,
        100.0 * sk.sliding_share
    );
    if let (Some(raw), Some(c)) = (w.raw_skate, w.cleanup) {
        line += &format!(
            " (as the graph plays it: {:.2} cm/s, {:.1} %; feet moved up to {:.1} cm, root \
             lowered up to {:.1} cm)",
            raw.contact_speed_cm_s,
            100.0 * raw.sliding_share,
            100.0 * c.max_offset_m,
            100.0 * c.max_root_drop_m
        );
    }
    Some(line)
}

/// The plan's end line: how the walk's motion ends.
pub fn end_line(w: &Synthesized, fps: f64) -> String {
    match w.ending {
        Ending::Standing {
            moved_m,
            turned_deg,
            settle_s,
        } => format!(
            "end: standing at the path's end, facing {turned_deg:.0}° from the way it ends (its \
             last {settle_s:.1} s shifted {:.0} cm onto it)",
            moved_m * 100.0
        ),
        Ending::DoubleSupport { shift } => format!(
            "end: both feet on the floor, {:.2} s {} the walk reaches the path's end",
            shift.unsigned_abs() as f64 / fps,
            if shift < 0 { "before" } else { "after" }
        ),
        Ending::Goal => "end: at the goal".into(),
        Ending::PathEnd => "end: where the walk reaches the path's end".into(),
    }
}
