//! A planned walk as the page and the CLI report it, and the options a plan is asked with: one
//! set of `serde` structs (issue 12 §6). The wasm boundary's `plan_walk` and `walkreach plan
//! --json` serialise [`WalkReport`]; the page's TypeScript types are generated from these
//! structs (`web/src/core/generated/plan.ts`, see [`crate::reach::report::typescript`]).

use super::{Ending, Plan, PlanGraph, PlanParams, SearchStats, Synthesized};
use crate::footskate::CleanReport;
use crate::graph::{Analysis, Edge, MotionGraph};
use crate::quality::Skate;
use crate::reach::{Hand, REACH_HORIZON_S};
use serde::{Deserialize, Serialize};

/// One motion-graph edge of a planned walk. `clip`, `from`, `to` index the graph's clips (as
/// `GraphJson.clips` lists them), with their names; frames at the working rate.
#[derive(Debug, Clone, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub enum WalkEdge<'a> {
    Clip {
        clip: usize,
        clip_name: &'a str,
        start: usize,
        end: usize,
    },
    Transition {
        /// Index in the graph's transitions.
        transition: usize,
        from: usize,
        from_name: &'a str,
        i: usize,
        to: usize,
        to_name: &'a str,
        j: usize,
        rms_cm: f64,
    },
}

/// Where a plan's time went (ms): the graph build and the search's tables when this plan made
/// them (else null), and the search.
#[derive(Debug, Clone, Copy, Default, Serialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct PlanTimings {
    pub graph: Option<f64>,
    pub tables: Option<f64>,
    pub plan: f64,
}

/// A planned walk, as `Library.plan_walk` and `walkreach plan --json` report it.
#[derive(Debug, Clone, Serialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct WalkReport<'a> {
    pub edges: Vec<WalkEdge<'a>>,
    /// f(w) = Σ g(w, e): the summed floor distance (m) between the walk's root and the path.
    pub f: f64,
    pub mean_deviation_cm: f64,
    pub max_deviation_cm: f64,
    /// The same over the frames compared with the path's last 2 m.
    pub end_mean_deviation_cm: f64,
    pub end_max_deviation_cm: f64,
    /// Floor distance the walk's root travels (m).
    pub arc_length_m: f64,
    /// Length of the target path (m).
    pub path_length_m: f64,
    /// Frames of the walk up to where it reaches the path's end, at `fps` (the working rate).
    pub frames: usize,
    pub fps: f64,
    pub stats: SearchStats,
    /// The guarantee in words, e.g. "exact: each horizon's walk is the best walk of that
    /// horizon".
    pub guarantee: String,
    pub timings_ms: PlanTimings,
    /// E.g. "search capped (…): the walk is the best found so far".
    pub notes: &'a [String],
    /// How much the feet of the motion shown skate, and of the walk as the graph plays it (the
    /// same when the feet are not held); null on a skeleton without feet or for a
    /// walk-and-reach.
    pub skate: Option<Skate>,
    pub raw_skate: Option<Skate>,
    /// What the footskate cleanup did; null when it did not run.
    pub cleanup: Option<CleanReport>,
    /// How the motion ends; null for a walk-and-reach (its reach says).
    pub ending: Option<Ending>,
    /// Frames of the motion shown: a walk that ends at a double support ends a few frames
    /// before or after `frames`, where it reaches the path's end.
    pub motion_frames: usize,
}

impl<'a> WalkReport<'a> {
    /// The report of `plan` (searched on `pg`, made from `mg` of `an`) along a path
    /// `path_length_m` long, before its motion is made: no feet, no ending.
    pub fn new(
        an: &'a Analysis,
        mg: &MotionGraph,
        pg: &PlanGraph,
        plan: &'a Plan,
        path_length_m: f64,
    ) -> WalkReport<'a> {
        let name = |c: usize| an.clips.get(c).map_or("", |x| x.name.as_str());
        let edges = plan
            .edges
            .iter()
            .flat_map(|&e| pg.edges[e].source.iter().copied())
            .map(|e| match mg.graph[e] {
                Edge::Clip { clip, start, end } => WalkEdge::Clip {
                    clip,
                    clip_name: name(clip),
                    start,
                    end,
                },
                Edge::Transition { index } => {
                    let c = mg.transitions[index].candidate;
                    WalkEdge::Transition {
                        transition: index,
                        from: c.from,
                        from_name: name(c.from),
                        i: c.i,
                        to: c.to,
                        to_name: name(c.to),
                        j: c.j,
                        rms_cm: c.rms * 100.0,
                    }
                }
            })
            .collect();
        WalkReport {
            edges,
            f: plan.f,
            mean_deviation_cm: plan.mean_deviation_cm,
            max_deviation_cm: plan.max_deviation_cm,
            end_mean_deviation_cm: plan.end_mean_deviation_cm,
            end_max_deviation_cm: plan.end_max_deviation_cm,
            arc_length_m: plan.arc_length,
            path_length_m,
            frames: plan.frames,
            fps: an.params.fps,
            stats: plan.stats,
            guarantee: plan.stats.guarantee.to_string(),
            timings_ms: PlanTimings {
                plan: plan.stats.ms,
                ..PlanTimings::default()
            },
            notes: &plan.notes,
            skate: None,
            raw_skate: None,
            cleanup: None,
            ending: None,
            motion_frames: plan.frames,
        }
    }

    /// With what the walk's motion `w` measured: its feet and how it ends.
    pub fn with_motion(self, w: &Synthesized) -> WalkReport<'a> {
        WalkReport {
            skate: w.skate,
            raw_skate: w.raw_skate,
            cleanup: w.cleanup,
            ending: Some(w.ending),
            motion_frames: w.motion.frames,
            ..self
        }
    }

    /// With the graph's and the tables' times, where this plan made them.
    pub fn with_timings(mut self, graph: Option<f64>, tables: Option<f64>) -> WalkReport<'a> {
        self.timings_ms.graph = graph;
        self.timings_ms.tables = tables;
        self
    }
}

/// What a plan is asked with, as the page sends it (`Library.plan_walk`'s options): every field
/// optional, the core's defaults where absent.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(default, deny_unknown_fields)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[cfg_attr(feature = "ts", ts(rename = "WalkParamsIn", optional_fields))]
pub struct WalkOptions {
    /// How far each branch-and-bound search looks ahead (s; default 2, 4 for a reach).
    pub horizon_s: Option<f64>,
    /// How much of each search's best walk is kept before searching again (s; default 1).
    pub commit_s: Option<f64>,
    /// Cap on expansions over the whole plan.
    #[cfg_attr(feature = "ts", ts(as = "Option<f64>"))]
    pub max_expansions: Option<u64>,
    /// Cap on time over the whole plan (ms).
    pub max_ms: Option<f64>,
    /// Pace floor (m/s): the compared path point moves at least this fast (default 0.5).
    pub min_speed: Option<f64>,
    /// Exact branch and bound: the best walk of every horizon (default: within the tolerance).
    pub exact: Option<bool>,
    /// How much worse than each horizon's best walk the search may settle for (cm of mean
    /// deviation over the horizon; default 0.5).
    pub tolerance_cm: Option<f64>,
    /// In the default search, a task of a horizon stops after this many expansions and ends
    /// its horizon, with a weaker guarantee that is stated (0: no cap; default 5000).
    #[cfg_attr(feature = "ts", ts(as = "Option<f64>"))]
    pub task_cap: Option<u64>,
    /// Hold the feet where they land (footskate cleanup; default true).
    pub plant_feet: Option<bool>,
    /// End standing at the path's end where the library can stand (default true).
    pub arrive: Option<bool>,
    /// Walk, then reach this target (the path may then be empty: a direct approach).
    pub reach: Option<ReachOptions>,
    /// Workers that plan a plain walk (read by the page's core worker, not the core: the walk
    /// is the same for any number; 0 or absent: one per core the browser reports but one, 1 to
    /// 8).
    pub workers: Option<u32>,
    /// Record the search, each horizon up to this many walks (the step-through's trace; 0 or
    /// absent: not recorded).
    pub trace_walks: Option<u32>,
}

/// The reach of a walk-and-reach, as the page sends it.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[cfg_attr(feature = "ts", ts(rename = "ReachParamsIn"))]
pub struct ReachOptions {
    /// x, y, z in metres (y up, the floor at 0).
    pub target: [f64; 3],
    #[serde(default = "auto")]
    pub hand: Hand,
    /// Give the hand back to rest after the hold.
    #[serde(default)]
    #[cfg_attr(feature = "ts", ts(optional))]
    pub give_back: Option<bool>,
}

fn auto() -> Hand {
    Hand::Auto
}

impl ReachOptions {
    /// The manipulation planner's options: these, with the search's `plan` and whether the feet
    /// are held (the rest the planner's defaults).
    pub fn params(&self, plan: PlanParams, plant_feet: bool) -> crate::reach::ReachParams {
        crate::reach::ReachParams {
            plan,
            hand: self.hand,
            give_back: self.give_back.unwrap_or(false),
            plant_feet,
            ..crate::reach::ReachParams::default()
        }
    }

    /// The target.
    pub fn target(&self) -> glam::DVec3 {
        glam::DVec3::from_array(self.target)
    }
}

impl WalkOptions {
    /// Reads the options from JSON; an unknown field or a value of the wrong type is refused,
    /// in words.
    pub fn from_json(text: &str) -> Result<WalkOptions, String> {
        serde_json::from_str(text).map_err(|e| format!("walk options: {e}"))
    }

    /// The search's options: the defaults at the graph's rate `fps` (a reach's longer
    /// horizon), as these options set them.
    pub fn params(&self, fps: f64) -> PlanParams {
        let mut p = PlanParams {
            fps,
            ..PlanParams::default()
        };
        if self.reach.is_some() {
            p.horizon_s = REACH_HORIZON_S;
        }
        p.horizon_s = self.horizon_s.unwrap_or(p.horizon_s);
        p.commit_s = self.commit_s.unwrap_or(p.commit_s);
        p.max_expansions = self.max_expansions.unwrap_or(p.max_expansions);
        p.max_ms = self.max_ms.unwrap_or(p.max_ms);
        p.min_speed = self.min_speed.unwrap_or(p.min_speed);
        p.tolerance_cm = self.tolerance_cm.unwrap_or(p.tolerance_cm);
        p.task_cap = self.task_cap.unwrap_or(p.task_cap);
        p.arrive = self.arrive.unwrap_or(p.arrive);
        p.trace_walks = self.trace_walks.unwrap_or(0);
        if self.exact.unwrap_or(false) {
            p = p.exact();
        }
        p
    }

    /// Whether the feet are held where they land (the default).
    pub fn plant_feet(&self) -> bool {
        self.plant_feet.unwrap_or(true)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn no_options_are_the_core_defaults_and_a_reach_looks_further() {
        let o = WalkOptions::from_json("{}").unwrap();
        assert_eq!(
            o.params(30.0),
            PlanParams {
                fps: 30.0,
                ..PlanParams::default()
            }
        );
        assert!(o.plant_feet());
        let r = WalkOptions::from_json(r#"{"reach": {"target": [1, 1, 2]}}"#).unwrap();
        assert_eq!(r.params(30.0).horizon_s, REACH_HORIZON_S);
        assert_eq!(r.reach.as_ref().unwrap().hand, Hand::Auto);
        let e = WalkOptions::from_json(r#"{"exact": true, "horizon_s": 3}"#).unwrap();
        let p = e.params(30.0);
        assert_eq!((p.horizon_s, p.tolerance_cm), (3.0, 0.0));
    }

    #[test]
    fn unknown_or_mistyped_options_are_refused_in_words() {
        let e = WalkOptions::from_json(r#"{"horizon": 3}"#).unwrap_err();
        assert!(e.contains("unknown field `horizon`"), "{e}");
        let e = WalkOptions::from_json(r#"{"exact": "yes"}"#).unwrap_err();
        assert!(e.starts_with("walk options: invalid type"), "{e}");
        let e =
            WalkOptions::from_json(r#"{"reach": {"target": [1, 2], "hand": "left"}}"#).unwrap_err();
        assert!(e.contains("expected an array of length 3"), "{e}");
        let e = WalkOptions::from_json(r#"{"reach": {"target": [1, 2, 3], "hand": "third"}}"#)
            .unwrap_err();
        assert!(e.contains("unknown variant `third`"), "{e}");
    }
}
