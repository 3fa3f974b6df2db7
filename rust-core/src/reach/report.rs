//! A walk-and-reach as the page and the CLI report it (issue 12 §6): the walk's
//! [`WalkReport`] with a `reach` object, serialised by `Library.plan_walk` (with a reach) and
//! by `walkreach reach --json`; and the TypeScript declarations of every plan report, generated
//! from these structs into `web/src/core/generated/plan.ts` (`tests/ts_types.rs`).

use super::{Candidate, ReachParams, ReachPlan, ReachResult};
use crate::graph::{Analysis, MotionGraph};
use crate::ik::{ArmChain, ArmConstraints, IkError, ReachStatus, Side, TraceKind};
use crate::plan::report::WalkReport;
use crate::plan::PlanGraph;
use crate::skeleton::Skeleton;
use glam::DVec3;
use serde::Serialize;

/// A walk-and-reach: the walk's report (the walk cut at the placement, its frames the whole
/// motion's, its notes the reach's) and the reach. (In TypeScript, `WalkReport & { reach:
/// ReachPlan }`: the page's `WalkPlan`.)
#[derive(Debug, Clone, Serialize)]
pub struct ReachReport<'a> {
    #[serde(flatten)]
    pub walk: WalkReport<'a>,
    pub reach: ReachPart<'a>,
}

/// The `reach` part of a walk-and-reach.
#[derive(Debug, Clone, Serialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[cfg_attr(feature = "ts", ts(rename = "ReachPlan"))]
pub struct ReachPart<'a> {
    pub result: ReachResult,
    pub message: &'a str,
    /// x, y, z in metres.
    pub target: [f64; 3],
    /// The approach walked (the path, or the direct approach), x/z pairs.
    pub path: Vec<[f64; 2]>,
    /// Walk frame of the placement (the motion's frames up to it are the walk).
    pub placement: Option<usize>,
    /// The placement's time (s) and the root's world position there.
    pub placement_s: Option<f64>,
    pub placement_root: Option<[f64; 3]>,
    /// Frames of the motion: the walk up to the placement is [0, walk_frames); the reach starts
    /// at `reach_from` (the head turns first), the hand is on the target over
    /// [hold_from, hold_to).
    pub walk_frames: usize,
    pub reach_from: usize,
    pub hold_from: usize,
    pub hold_to: usize,
    pub hand: Option<Side>,
    pub status: Option<ReachStatus>,
    pub iterations: Option<usize>,
    pub error_mm: Option<f64>,
    /// The hand's solved world position.
    pub hand_position: Option<[f64; 3]>,
    /// Joint indices of the arm chain, root first, and their solved world positions.
    pub chain_joints: Option<Vec<usize>>,
    pub chain: Option<Vec<[f64; 3]>>,
    /// Placements tried (one per hand and 2 cm of floor; converged ones shown over failed).
    pub candidates: &'a [Candidate],
    /// FABRIK solves at placements, during the search and after.
    pub tried: usize,
    /// Σd of each chain tried (m).
    pub reach_m: &'a [(Side, f64)],
    /// FABRIK after the search (at the placement, and a fallback's), ms; the search's own
    /// solves are part of the walk's `stats.ms`.
    pub ik_ms: f64,
    /// Whether the legs walk on while the hand reaches.
    pub on_the_move: bool,
    /// How far the reach turns the thorax from the walk's pose at the placement (degrees).
    pub lean_deg: f64,
    /// FABRIK at the placement, pass by pass (the teaching view): the chain's nine points after
    /// the start, each forward and each backward pass, and any least-squares finishing step.
    pub trace: Vec<ReachTraceStep>,
}

/// One step of FABRIK's solve at the placement.
#[derive(Debug, Clone, Serialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct ReachTraceStep {
    /// "start", "backward 1 (arm alone)", "forward 2", "backward 2", …, "least squares 1", …
    pub label: String,
    pub kind: TraceKind,
    pub iteration: usize,
    pub error_mm: f64,
    pub points: Vec<[f64; 3]>,
    /// The shoulder's cone and the elbow's hinge at this step's pose (null after a forward
    /// pass, whose points are no pose).
    pub constraints: Option<StepConstraints>,
}

/// The arm's joint constraints at one FABRIK step ([`crate::ik::ArmConstraints`]): world unit
/// directions, angles in degrees.
#[derive(Debug, Clone, Serialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct StepConstraints {
    /// Null when the upper arm's limits give no cone.
    pub shoulder: Option<ShoulderConeStep>,
    pub elbow: ElbowHingeStep,
}

/// The humerus's elliptical cone at the shoulder ([`crate::ik::ShoulderCone`]).
#[derive(Debug, Clone, Serialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct ShoulderConeStep {
    pub axis: [f64; 3],
    /// The boundary, evenly round from the first semi-axis.
    pub boundary: Vec<[f64; 3]>,
    /// Toward +t1, −t1, +t2, −t2.
    pub semi_axes_deg: [f64; 4],
    /// Whether the solve holds the humerus to it.
    pub active: bool,
    pub humerus: [f64; 3],
    /// Outside the boundary by this much (negative: inside).
    pub excess_deg: f64,
}

/// The elbow's hinge and its range ([`crate::ik::ElbowHinge`]).
#[derive(Debug, Clone, Serialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct ElbowHingeStep {
    pub axis: [f64; 3],
    /// The range; null where the file gives no limit.
    pub lo_deg: Option<f64>,
    pub hi_deg: Option<f64>,
    pub angle_deg: f64,
    /// The forearm's direction swung over the range (a whole turn where it is open).
    pub arc: Vec<[f64; 3]>,
    pub forearm: [f64; 3],
}

impl From<&ArmConstraints> for StepConstraints {
    fn from(c: &ArmConstraints) -> StepConstraints {
        let deg = |a: f64| a.to_degrees();
        let finite = |a: f64| a.is_finite().then(|| a.to_degrees());
        let dirs = |v: &[DVec3]| v.iter().map(|d| d.to_array()).collect();
        StepConstraints {
            shoulder: c.shoulder.as_ref().map(|s| ShoulderConeStep {
                axis: s.axis.to_array(),
                boundary: dirs(&s.boundary),
                semi_axes_deg: s.semi_axes.map(deg),
                active: s.active,
                humerus: s.humerus.to_array(),
                excess_deg: deg(s.excess),
            }),
            elbow: ElbowHingeStep {
                axis: c.elbow.axis.to_array(),
                lo_deg: finite(c.elbow.lo),
                hi_deg: finite(c.elbow.hi),
                angle_deg: deg(c.elbow.angle),
                arc: dirs(&c.elbow.arc),
                forearm: c.elbow.forearm.to_array(),
            },
        }
    }
}

impl<'a> ReachReport<'a> {
    /// The report of `r`, planned on `pg` (made from `mg` of `an`) for `target` with `p`; its trace is
    /// FABRIK solved again, pass by pass, from the walk's own pose at the placement (the same
    /// solve: on the move, the motion's frame there already reaches).
    pub fn new(
        skeleton: &Skeleton,
        an: &'a Analysis,
        mg: &MotionGraph,
        pg: &PlanGraph,
        r: &'a ReachPlan,
        target: DVec3,
        p: &ReachParams,
    ) -> Result<ReachReport<'a>, IkError> {
        let sol = r.solution.as_ref();
        let trace = match (r.placement_pose.as_ref(), sol) {
            (Some(pose), Some(s)) => {
                let mut chain = ArmChain::from_pose(skeleton, pose, 0, s.side)?;
                let (_, steps) = chain.solve_traced(target, &p.ik);
                steps
                    .iter()
                    .map(|t| ReachTraceStep {
                        label: t.label.clone(),
                        kind: t.kind,
                        iteration: t.iteration,
                        error_mm: t.error_m * 1000.0,
                        points: t.points.iter().map(|q| q.to_array()).collect(),
                        constraints: t.constraints.as_ref().map(StepConstraints::from),
                    })
                    .collect()
            }
            _ => Vec::new(),
        };
        let fps = an.params.fps;
        let walk = WalkReport {
            frames: r.motion.frames,
            motion_frames: r.motion.frames,
            notes: &r.notes,
            ..WalkReport::new(an, mg, pg, &r.walk, r.path.length())
        };
        Ok(ReachReport {
            walk,
            reach: ReachPart {
                result: r.result,
                message: &r.message,
                target: target.to_array(),
                path: r.path.points.iter().map(|q| [q.0, q.1]).collect(),
                placement: r.placement,
                placement_s: r.placement.map(|k| k as f64 / fps),
                placement_root: r
                    .placement
                    .and_then(|k| r.motion.root.get(k))
                    .map(|q| q.to_array()),
                walk_frames: r.walk_frames,
                reach_from: r.reach_from,
                hold_from: r.hold_from,
                hold_to: r.hold_to,
                hand: sol.map(|s| s.side),
                status: sol.map(|s| s.status),
                iterations: sol.map(|s| s.iterations),
                error_mm: sol.map(|s| s.error_m * 1000.0),
                hand_position: sol.map(|s| s.hand().to_array()),
                chain_joints: sol.map(|s| s.joints.to_vec()),
                chain: sol.map(|s| s.positions.iter().map(|q| q.to_array()).collect()),
                candidates: &r.candidates,
                tried: r.tried,
                reach_m: &r.reach_m,
                ik_ms: r.ik_ms,
                on_the_move: r.on_the_move,
                lean_deg: r.lean_deg,
                trace,
            },
        })
    }
}

/// The TypeScript declarations of the plan reports and options, as
/// `web/src/core/generated/plan.ts` holds them (`tests/ts_types.rs` checks the file is current).
#[cfg(feature = "ts")]
pub fn typescript() -> String {
    use crate::footskate::CleanReport;
    use crate::plan::report::{PlanTimings, ReachOptions, WalkEdge, WalkOptions};
    use crate::plan::trace::{HorizonSummary, TraceSummary};
    use crate::plan::{Ending, Guarantee, SearchStats};
    use crate::quality::Skate;
    use crate::reach::Hand;
    use ts_rs::TS;
    let cfg = ts_rs::Config::default();
    let decls = [
        WalkReport::decl(&cfg),
        WalkEdge::decl(&cfg),
        PlanTimings::decl(&cfg),
        SearchStats::decl(&cfg),
        Guarantee::decl(&cfg),
        Skate::decl(&cfg),
        CleanReport::decl(&cfg),
        Ending::decl(&cfg),
        ReachPart::decl(&cfg),
        ReachTraceStep::decl(&cfg),
        StepConstraints::decl(&cfg),
        ShoulderConeStep::decl(&cfg),
        ElbowHingeStep::decl(&cfg),
        Candidate::decl(&cfg),
        ReachResult::decl(&cfg),
        ReachStatus::decl(&cfg),
        Side::decl(&cfg),
        TraceKind::decl(&cfg),
        WalkOptions::decl(&cfg),
        ReachOptions::decl(&cfg),
        Hand::decl(&cfg),
        TraceSummary::decl(&cfg),
        HorizonSummary::decl(&cfg),
        crate::scene::plan::SceneSummary::decl(&cfg),
        crate::scene::plan::TaskPlan::decl(&cfg),
        crate::scene::plan::TaskReach::decl(&cfg),
        crate::scene::plan::ScenePiece::decl(&cfg),
        crate::scene::plan::PieceKind::decl(&cfg),
        crate::scene::Scene::decl(&cfg),
        crate::scene::Task::decl(&cfg),
        crate::scene::SceneGraph::decl(&cfg),
        crate::scene::SceneClip::decl(&cfg),
        crate::scene::ClipKind::decl(&cfg),
    ];
    let out = crate::graph::report::declarations(
        "rust-core/src/plan/report.rs, rust-core/src/reach/report.rs and rust-core/src/scene/",
        &decls,
    );
    // The scene file's graph settings are the page's graph options, declared with the
    // library's types.
    let (header, body) = out.split_at(out.find("\n\n").expect("a header") + 2);
    format!("{header}import type {{ GraphParamsIn }} from './library';\n\n{body}")
}
