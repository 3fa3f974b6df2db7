//! The FABRIK arm as the IK bench page reads it (`IkArm` in the wasm boundary, issue 12 §6):
//! the chain, a solve, a traced solve, the solver's options and a timing run, as `serde`
//! structs; the TypeScript types are generated from them (`web/src/core/generated/ik.ts`).
//! Keys keep the page's names (camelCase where it has them).

use super::{
    ArmChain, IkOptions, Outcome, ReachSolution, ReachStatus, SpineMode, TraceKind, TraceStep,
    ARM_BONES, ARM_SOLVED_BONES,
};
use crate::skeleton::Skeleton;
use glam::{DQuat, DVec3};
use serde::{Deserialize, Serialize};

/// How a solve ended, as the bench page names it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[cfg_attr(feature = "ts", ts(rename = "IkStatus"))]
pub enum Status {
    Converged,
    Unreachable,
    Stalled,
    Capped,
    InvalidTarget,
}

impl From<ReachStatus> for Status {
    fn from(s: ReachStatus) -> Status {
        match s {
            ReachStatus::Converged => Status::Converged,
            ReachStatus::Unreachable => Status::Unreachable,
            ReachStatus::Stalled => Status::Stalled,
            ReachStatus::Capped => Status::Capped,
            ReachStatus::InvalidTarget => Status::InvalidTarget,
        }
    }
}

/// What a traced step shows, as the bench page names it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[cfg_attr(feature = "ts", ts(rename = "IkStepKind"))]
pub enum StepKind {
    Start,
    Forward,
    Backward,
    Best,
    LeastSquares,
}

impl From<TraceKind> for StepKind {
    fn from(k: TraceKind) -> StepKind {
        match k {
            TraceKind::Start => StepKind::Start,
            TraceKind::Forward => StepKind::Forward,
            TraceKind::Backward => StepKind::Backward,
            TraceKind::Best => StepKind::Best,
            TraceKind::LeastSquares => StepKind::LeastSquares,
        }
    }
}

fn points(p: &[DVec3]) -> Vec<[f64; 3]> {
    p.iter().map(|v| v.to_array()).collect()
}

fn finite(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}

/// A bone of a solved chain.
#[derive(Debug, Clone, Serialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[cfg_attr(feature = "ts", ts(rename = "IkBone"))]
pub struct BoneReport {
    pub name: String,
    pub bone: usize,
    /// Local and global rotations, x y z w.
    pub local: [f64; 4],
    pub global: [f64; 4],
    /// Values in the bone's dof order, radians (as an AMC holds them).
    pub amc: Vec<f64>,
}

/// A solve: how it ended, the target, the chain's nine points (root first, metres), and (for
/// `solve`) its bones.
#[derive(Debug, Clone, Serialize)]
#[serde(rename_all = "camelCase")]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[cfg_attr(feature = "ts", ts(rename = "IkSolve"))]
pub struct SolveReport {
    pub status: Status,
    pub success: bool,
    pub iterations: usize,
    pub polish_steps: usize,
    /// |hand − target| (m); null for an invalid target.
    pub error_m: Option<f64>,
    pub target: [f64; 3],
    pub points: Vec<[f64; 3]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    #[cfg_attr(feature = "ts", ts(optional))]
    pub bones: Option<Vec<BoneReport>>,
    /// The traced solve's steps: the start, each forward and backward pass, the best pose
    /// when the last pass was not it, each least-squares step; the last is the solution.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[cfg_attr(feature = "ts", ts(optional))]
    pub steps: Option<Vec<StepReport>>,
}

/// One step of a traced solve.
#[derive(Debug, Clone, Serialize)]
#[serde(rename_all = "camelCase")]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[cfg_attr(feature = "ts", ts(rename = "IkStep"))]
pub struct StepReport {
    pub kind: StepKind,
    pub iteration: usize,
    /// "start", "backward 1 (arm alone)", "forward 2", …, "least squares 1", …
    pub label: String,
    pub error_m: Option<f64>,
    pub points: Vec<[f64; 3]>,
}

impl SolveReport {
    fn of(out: &Outcome, target: [f64; 3], p: &[DVec3]) -> SolveReport {
        SolveReport {
            status: out.status.into(),
            success: out.status.is_success(),
            iterations: out.iterations,
            polish_steps: out.polish_steps,
            error_m: finite(out.error_m),
            target,
            points: points(p),
            bones: None,
            steps: None,
        }
    }

    /// A solve's report with its bones.
    pub fn solved(out: &Outcome, target: [f64; 3], sol: &ReachSolution) -> SolveReport {
        SolveReport {
            bones: Some(
                sol.bones
                    .iter()
                    .map(|b| BoneReport {
                        name: b.name.clone(),
                        bone: b.bone,
                        local: b.local.to_array(),
                        global: b.global.to_array(),
                        amc: b.amc.clone(),
                    })
                    .collect(),
            ),
            ..SolveReport::of(out, target, &sol.positions)
        }
    }

    /// A traced solve's report: the chain after it, and its steps.
    pub fn traced(
        out: &Outcome,
        target: [f64; 3],
        chain: &ArmChain,
        steps: &[TraceStep],
    ) -> SolveReport {
        SolveReport {
            steps: Some(
                steps
                    .iter()
                    .map(|s| StepReport {
                        kind: s.kind.into(),
                        iteration: s.iteration,
                        label: s.label.clone(),
                        error_m: finite(s.error_m),
                        points: points(&s.points),
                    })
                    .collect(),
            ),
            ..SolveReport::of(out, target, chain.positions())
        }
    }
}

/// One bone of the chain, enough to build it elsewhere (a three.js bone hierarchy): its local
/// rotation is C·M(angles)·C⁻¹, M composed with the first dof applied first.
#[derive(Debug, Clone, Serialize)]
#[serde(rename_all = "camelCase")]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[cfg_attr(feature = "ts", ts(rename = "ChainLink"))]
pub struct LinkReport {
    pub name: String,
    pub bone: usize,
    pub length: f64,
    /// In the global rest frame.
    pub direction: [f64; 3],
    /// The ASF axis frame C, x y z w.
    pub axis: [f64; 4],
    /// The rotation dofs in the bone's order.
    #[cfg_attr(feature = "ts", ts(type = "Array<\"rx\" | \"ry\" | \"rz\">"))]
    pub dofs: Vec<&'static str>,
    /// The ranges the solver holds each dof to, with these options (radians).
    pub lo: Vec<f64>,
    pub hi: Vec<f64>,
    pub start_angles: Vec<f64>,
    pub start_local: [f64; 4],
    /// Whether the solver turns it (the wrist and hand keep their start).
    pub solved: bool,
}

/// The chain: link k is bone k of the chain, placed at point k and ending at point k + 1.
#[derive(Debug, Clone, Serialize)]
#[serde(rename_all = "camelCase")]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[cfg_attr(feature = "ts", ts(rename = "ChainJson"))]
pub struct ChainReport {
    #[cfg_attr(feature = "ts", ts(type = "\"left\" | \"right\""))]
    pub side: &'static str,
    pub reach: f64,
    pub root_position: [f64; 3],
    pub root_rotation: [f64; 4],
    pub start_points: Vec<[f64; 3]>,
    pub links: Vec<LinkReport>,
    #[serde(rename = "tolerance_m")]
    pub tolerance_m: f64,
}

impl ChainReport {
    pub fn of(skeleton: &Skeleton, chain: &ArmChain, options: &IkOptions) -> ChainReport {
        let (lo, hi) = chain.ranges(options);
        let start = chain.start_positions();
        let bones = chain.bones();
        let locals = chain.start_locals();
        let links = (0..ARM_BONES)
            .map(|k| {
                let bone = &skeleton.bones[bones[k]];
                let rot: Vec<&'static str> = bone
                    .dofs
                    .iter()
                    .filter(|c| c.is_rotation())
                    .take(3)
                    .map(|c| c.name())
                    .collect();
                let n = rot.len();
                let solved = k < ARM_SOLVED_BONES;
                LinkReport {
                    name: bone.name.clone(),
                    bone: bones[k],
                    length: bone.length,
                    direction: bone.direction.normalize_or_zero().to_array(),
                    axis: bone.axis_rotation.to_array(),
                    lo: lo[k][..n].to_vec(),
                    hi: hi[k][..n].to_vec(),
                    start_angles: if solved {
                        chain.start_angles()[k][..n].to_vec()
                    } else {
                        Vec::new()
                    },
                    start_local: locals[k].to_array(),
                    dofs: rot,
                    solved,
                }
            })
            .collect();
        ChainReport {
            side: match chain.side() {
                super::Side::Left => "left",
                super::Side::Right => "right",
            },
            reach: chain.reach(),
            root_position: start[0].to_array(),
            root_rotation: quat(chain.root_rotation()),
            start_points: points(start),
            links,
            tolerance_m: options.tolerance_m,
        }
    }
}

fn quat(q: DQuat) -> [f64; 4] {
    q.to_array()
}

/// The solver's options as the bench page reads and sets them (every field optional when
/// set: those given change, the others stay).
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[cfg_attr(feature = "ts", ts(rename = "IkOptionsJson", optional_fields))]
pub struct OptionsReport {
    pub tolerance_m: Option<f64>,
    pub max_iterations: Option<usize>,
    pub stall_fraction: Option<f64>,
    pub stall_iterations: Option<usize>,
    pub spine_cap_deg: Option<f64>,
    pub clavicle_cap_deg: Option<f64>,
    pub shoulder_cone: Option<bool>,
    #[cfg_attr(feature = "ts", ts(as = "Option<SpineName>"))]
    pub spine: Option<String>,
    pub widen_limits_to_start: Option<bool>,
    pub polish_steps: Option<usize>,
    pub crawl_fraction: Option<f64>,
}

impl OptionsReport {
    /// Every option of `o`.
    pub fn of(o: &IkOptions) -> OptionsReport {
        OptionsReport {
            tolerance_m: Some(o.tolerance_m),
            max_iterations: Some(o.max_iterations),
            stall_fraction: Some(o.stall_fraction),
            stall_iterations: Some(o.stall_iterations),
            spine_cap_deg: Some(o.spine_cap_deg),
            clavicle_cap_deg: Some(o.clavicle_cap_deg),
            shoulder_cone: Some(o.shoulder_cone),
            spine: Some(
                match o.spine {
                    SpineMode::Coherent => "coherent",
                    SpineMode::PerBone => "per-bone",
                }
                .into(),
            ),
            widen_limits_to_start: Some(o.widen_limits_to_start),
            polish_steps: Some(o.polish_steps),
            crawl_fraction: Some(o.crawl_fraction),
        }
    }

    /// `o` with the options given here; an option out of its range is refused in words (and
    /// nothing is changed).
    pub fn apply(&self, o: &IkOptions) -> Result<IkOptions, String> {
        let mut o = *o;
        let bad = |k: &str, want: &str| format!("option {k} must be {want}");
        let pick = |v: Option<f64>, k: &str, want: &str, ok: &dyn Fn(f64) -> bool| match v {
            Some(x) if !(x.is_finite() && ok(x)) => Err(bad(k, want)),
            _ => Ok(v),
        };
        let count = |v: Option<usize>, k: &str, want: &str, ok: &dyn Fn(usize) -> bool| match v {
            Some(x) if !ok(x) => Err(bad(k, want)),
            _ => Ok(v),
        };
        let unit = |x: f64| (0.0..1.0).contains(&x);
        if let Some(x) = pick(self.tolerance_m, "tolerance_m", "a positive number", &|x| {
            x > 0.0
        })? {
            o.tolerance_m = x;
        }
        if let Some(x) = count(
            self.max_iterations,
            "max_iterations",
            "an integer 1…10000",
            &|x| (1..=10_000).contains(&x),
        )? {
            o.max_iterations = x;
        }
        if let Some(x) = pick(
            self.stall_fraction,
            "stall_fraction",
            "a number in [0, 1)",
            &unit,
        )? {
            o.stall_fraction = x;
        }
        if let Some(x) = count(
            self.stall_iterations,
            "stall_iterations",
            "an integer ≥ 1",
            &|x| x >= 1,
        )? {
            o.stall_iterations = x;
        }
        if let Some(x) = pick(
            self.spine_cap_deg,
            "spine_cap_deg",
            "a number ≥ 0",
            &|x| x >= 0.0,
        )? {
            o.spine_cap_deg = x;
        }
        if let Some(x) = pick(
            self.clavicle_cap_deg,
            "clavicle_cap_deg",
            "a number ≥ 0",
            &|x| x >= 0.0,
        )? {
            o.clavicle_cap_deg = x;
        }
        if let Some(x) = self.shoulder_cone {
            o.shoulder_cone = x;
        }
        if let Some(x) = self.widen_limits_to_start {
            o.widen_limits_to_start = x;
        }
        if let Some(s) = &self.spine {
            o.spine = match s.as_str() {
                "coherent" => SpineMode::Coherent,
                "per-bone" => SpineMode::PerBone,
                _ => return Err(bad("spine", "\"coherent\" or \"per-bone\"")),
            };
        }
        if let Some(x) = count(
            self.polish_steps,
            "polish_steps",
            "an integer 0…10000",
            &|x| x <= 10_000,
        )? {
            o.polish_steps = x;
        }
        if let Some(x) = pick(
            self.crawl_fraction,
            "crawl_fraction",
            "a number in [0, 1)",
            &unit,
        )? {
            o.crawl_fraction = x;
        }
        Ok(o)
    }
}

/// The spine's mode as the options name it (for the TypeScript type only).
#[cfg(feature = "ts")]
#[derive(ts_rs::TS)]
#[ts(rename_all = "kebab-case")]
#[allow(dead_code)]
enum SpineName {
    Coherent,
    PerBone,
}

/// The TypeScript declarations of these structs and of the timing report, as
/// `web/src/core/generated/ik.ts` holds them (`tests/ts_types.rs` checks the file).
#[cfg(feature = "ts")]
pub fn typescript() -> String {
    use ts_rs::TS;
    let cfg = ts_rs::Config::default();
    let decls = [
        SolveReport::decl(&cfg),
        StepReport::decl(&cfg),
        BoneReport::decl(&cfg),
        Status::decl(&cfg),
        StepKind::decl(&cfg),
        ChainReport::decl(&cfg),
        LinkReport::decl(&cfg),
        OptionsReport::decl(&cfg),
        SpineName::decl(&cfg),
        super::BenchReport::decl(&cfg),
    ];
    crate::graph::report::declarations("rust-core/src/ik/report.rs", &decls)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn read(json: &str) -> Result<OptionsReport, String> {
        serde_json::from_str(json).map_err(|e| e.to_string())
    }

    #[test]
    fn the_options_read_back_as_they_were_written() {
        let o = IkOptions {
            spine: SpineMode::PerBone,
            polish_steps: 7,
            ..IkOptions::default()
        };
        let text = serde_json::to_string(&OptionsReport::of(&o)).unwrap();
        assert_eq!(read(&text).unwrap().apply(&IkOptions::default()), Ok(o));
        // Only the options given change.
        let some = read(r#"{"tolerance_m": 0.002}"#)
            .unwrap()
            .apply(&o)
            .unwrap();
        assert_eq!(
            some,
            IkOptions {
                tolerance_m: 0.002,
                ..o
            }
        );
    }

    #[test]
    fn options_out_of_range_or_unknown_are_refused_in_words() {
        let o = IkOptions::default();
        for (json, words) in [
            (
                r#"{"tolerance_m": -1}"#,
                "option tolerance_m must be a positive number",
            ),
            (
                r#"{"max_iterations": 0}"#,
                "option max_iterations must be an integer 1…10000",
            ),
            (
                r#"{"stall_fraction": 1}"#,
                "option stall_fraction must be a number in [0, 1)",
            ),
            (
                r#"{"spine": "wobbly"}"#,
                "option spine must be \"coherent\" or \"per-bone\"",
            ),
            (
                r#"{"polish_steps": 20000}"#,
                "option polish_steps must be an integer 0…10000",
            ),
        ] {
            assert_eq!(
                read(json).unwrap().apply(&o),
                Err(words.to_string()),
                "{json}"
            );
        }
        let e = read(r#"{"tolerance": 1}"#).unwrap_err();
        assert!(e.contains("unknown field `tolerance`"), "{e}");
        let e = read(r#"{"shoulder_cone": "yes"}"#).unwrap_err();
        assert!(e.contains("invalid type"), "{e}");
    }
}
