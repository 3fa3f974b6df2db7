//! The FABRIK arm solver for the page: one [`IkArm`] per skeleton, pose and side.
//!
//! Built from plain data (ASF text and an AMC frame, or one frame of channel values), so it
//! needs nothing of the [`crate::Library`]. Answers cross as JSON strings (NaN as `null`),
//! bulk numbers as `Float64Array`s. Bad input is an error status or a thrown `Error` with a
//! message, never a trap. Each method's doc comment gives its shapes.
//!
//! ```ts
//! const arm = IkArm.from_texts('walker.asf', asfText, 'idle.amc', amcText, 0, 'left');
//! const r = JSON.parse(arm.solve(x, y, z));      // {status, success, iterations, …, points, bones}
//! const t = JSON.parse(arm.trace(x, y, z));      // {…, steps: [{kind, iteration, label, points}]}
//! const targets = arm.random_targets(1000, 1);   // Float64Array, x y z per target
//! const b = JSON.parse(arm.bench_targets(targets, 1000)); // {success_rate, mean_us, median_us, …}
//! ```

use walkreach::ik::{self, report, ArmChain, DVec3, IkOptions, Side};
use walkreach::{local_poses, parse_amc, parse_asf, Motion, Skeleton};
use wasm_bindgen::prelude::*;
use wasm_bindgen::JsCast;

/// The arm chain of one skeleton, pose and side, with the solver's options.
#[wasm_bindgen]
pub struct IkArm {
    skeleton: Skeleton,
    chain: ArmChain,
    options: IkOptions,
}

fn side_of(side: &str) -> Result<Side, JsError> {
    match side {
        "left" | "l" => Ok(Side::Left),
        "right" | "r" => Ok(Side::Right),
        other => Err(crate::js_msg(&format!(
            "side must be \"left\" or \"right\", not \"{other}\""
        ))),
    }
}

/// `performance.now` of the global scope (window or worker), as a callable.
fn performance_now() -> Option<(js_sys::Function, JsValue)> {
    let performance = js_sys::Reflect::get(&js_sys::global(), &"performance".into()).ok()?;
    let now = js_sys::Reflect::get(&performance, &"now".into())
        .ok()?
        .dyn_into::<js_sys::Function>()
        .ok()?;
    Some((now, performance))
}

impl IkArm {
    /// The arm of `side` in frame `frame` of a parsed clip (for a `Library` method that
    /// builds one from a clip it holds).
    pub(crate) fn from_motion(
        skeleton: Skeleton,
        motion: &Motion,
        frame: usize,
        side: &str,
    ) -> Result<IkArm, JsError> {
        let side = side_of(side)?;
        if frame >= motion.frames {
            return Err(crate::js_msg(&format!(
                "frame {frame} is not in {} ({} frames)",
                motion.file, motion.frames
            )));
        }
        let one = Motion {
            name: motion.name.clone(),
            file: motion.file.clone(),
            fps: motion.fps,
            frames: 1,
            channels: motion.channels,
            values: motion.frame(frame).to_vec(),
        };
        let poses = local_poses(&skeleton, &one);
        let chain = ArmChain::from_pose(&skeleton, &poses, 0, side)
            .map_err(|e| crate::js_msg(&e.to_string()))?;
        Ok(IkArm {
            skeleton,
            chain,
            options: IkOptions::default(),
        })
    }

    fn target(x: f64, y: f64, z: f64) -> DVec3 {
        DVec3::new(x, y, z)
    }

    fn targets_of(flat: &[f64]) -> Result<Vec<DVec3>, JsError> {
        if !flat.len().is_multiple_of(3) {
            return Err(crate::js_msg(&format!(
                "targets must be x, y, z per target: {} numbers is not a multiple of 3",
                flat.len()
            )));
        }
        Ok(flat
            .chunks_exact(3)
            .map(|c| DVec3::new(c[0], c[1], c[2]))
            .collect())
    }

    /// A clock in microseconds: the caller's `now()` (milliseconds, like
    /// `performance.now`), else the global `performance.now`.
    fn clock(now: Option<js_sys::Function>) -> Result<impl FnMut() -> f64, JsError> {
        let (f, this) = match now {
            Some(f) => (f, JsValue::UNDEFINED),
            None => performance_now().ok_or_else(|| {
                crate::js_msg("no clock: pass now() or run where performance.now exists")
            })?,
        };
        Ok(move || {
            f.call0(&this)
                .ok()
                .and_then(|v| v.as_f64())
                .unwrap_or(f64::NAN)
                * 1e3
        })
    }
}

#[wasm_bindgen]
impl IkArm {
    /// The arm of `side` ("left" | "right") in frame `frame` of an AMC clip of the ASF.
    /// Throws an `Error` naming file and line for a bad file, or naming the missing bone
    /// or frame.
    pub fn from_texts(
        asf_name: &str,
        asf_text: &str,
        amc_name: &str,
        amc_text: &str,
        frame: u32,
        side: &str,
    ) -> Result<IkArm, JsError> {
        let skeleton = parse_asf(asf_name, asf_text).map_err(|e| crate::js_msg(&e.to_string()))?;
        let motion = parse_amc(amc_name, amc_text, &skeleton, 120.0)
            .map_err(|e| crate::js_msg(&e.to_string()))?;
        IkArm::from_motion(skeleton, &motion, frame as usize, side)
    }

    /// The arm of `side` in one frame given as channel values, in the skeleton's channel
    /// order (the root's, then each bone's dofs in ASF order), radians and metres as the
    /// core holds AMC frames; an empty array is the rest pose (every value 0).
    pub fn from_values(
        asf_name: &str,
        asf_text: &str,
        values: &[f64],
        side: &str,
    ) -> Result<IkArm, JsError> {
        let skeleton = parse_asf(asf_name, asf_text).map_err(|e| crate::js_msg(&e.to_string()))?;
        let channels = skeleton.channel_count();
        let values = if values.is_empty() {
            vec![0.0; channels]
        } else {
            values.to_vec()
        };
        if values.len() != channels {
            return Err(crate::js_msg(&format!(
                "{asf_name} has {channels} channels; {} values were given",
                values.len()
            )));
        }
        if let Some(i) = values.iter().position(|v| !v.is_finite()) {
            return Err(crate::js_msg(&format!(
                "value {i} of the pose is not a finite number"
            )));
        }
        let motion = Motion {
            name: "pose".into(),
            file: "pose".into(),
            fps: 120.0,
            frames: 1,
            channels,
            values,
        };
        IkArm::from_motion(skeleton, &motion, 0, side)
    }

    /// Σd: the chain's length from the root to the hand's end, metres.
    pub fn reach(&self) -> f64 {
        self.chain.reach()
    }

    /// The solver's options as JSON (see `set_options`).
    pub fn options(&self) -> String {
        serde_json::to_string(&report::OptionsReport::of(&self.options)).unwrap_or_default()
    }

    /// Changes some options: a JSON object with any of the keys `options()` lists (others
    /// are refused, as are values of the wrong type or out of range). Throws and keeps the
    /// options as they were on a bad key or value.
    pub fn set_options(&mut self, json: &str) -> Result<(), JsError> {
        let given: report::OptionsReport =
            serde_json::from_str(json).map_err(|e| crate::js_msg(&format!("options: {e}")))?;
        self.options = given.apply(&self.options).map_err(|e| crate::js_msg(&e))?;
        Ok(())
    }

    /// The chain as JSON, enough to build the same chain elsewhere (a three.js bone
    /// hierarchy): `{side, reach, rootPosition: [x, y, z], rootRotation: [x, y, z, w],
    /// startPoints: [[x, y, z] × 9], links: [{name, bone, length, direction: [x, y, z]
    /// (global rest frame), axis: [x, y, z, w] (the ASF axis frame C), dofs: ["rx", …],
    /// lo: [rad …], hi: [rad …] (the ranges the solver holds each dof to, with these
    /// options), startAngles: [rad …], startLocal: [x, y, z, w], solved: bool} × 8],
    /// tolerance_m}`. Link k is bone k of the chain (lowerback … lhand), placed at point k,
    /// ending at point k + 1; its local rotation is C·M(angles)·C⁻¹, M composed with the
    /// first dof applied first. The wrist and hand are not solved (they keep their start).
    pub fn chain_json(&self) -> String {
        serde_json::to_string(&report::ChainReport::of(
            &self.skeleton,
            &self.chain,
            &self.options,
        ))
        .unwrap_or_default()
    }

    /// Solves one reach from the start pose. JSON: `{status: "converged" | "unreachable" |
    /// "stalled" | "capped" | "invalid-target", success, iterations, polishSteps, errorM
    /// (null for an invalid target), target, points: [[x, y, z] × 9] (root first, metres),
    /// bones: [{name, bone, local: [x, y, z, w], global: [x, y, z, w], amc: [values in the
    /// bone's dof order, radians]} × 8]}`. A NaN or infinite target is the status
    /// "invalid-target" with the start pose, never a throw.
    pub fn solve(&mut self, x: f64, y: f64, z: f64) -> String {
        let target = IkArm::target(x, y, z);
        let out = self.chain.solve(target, &self.options);
        let sol = ik::solution(&self.skeleton, &self.chain, out, target);
        serde_json::to_string(&report::SolveReport::solved(&out, [x, y, z], &sol))
            .unwrap_or_default()
    }

    /// Solves one reach and answers only |hand − target| in metres (NaN for a NaN or
    /// infinite target): the cheap call for timing loops. `points()` has the chain after.
    pub fn solve_error(&mut self, x: f64, y: f64, z: f64) -> f64 {
        self.chain
            .solve(IkArm::target(x, y, z), &self.options)
            .error_m
    }

    /// The chain's nine points after the last solve (the start before any): x, y, z each.
    pub fn points(&self) -> Vec<f64> {
        self.chain
            .positions()
            .iter()
            .flat_map(|p| p.to_array())
            .collect()
    }

    /// The teaching trace of one reach: the fields of `solve`'s answer but `bones`, and
    /// `steps: [{kind: "start" | "forward" | "backward" | "best" | "least-squares",
    /// iteration, label ("start", "backward 1 (arm alone)", "forward 2", "backward 2", …,
    /// "least squares 1", …), errorM, points: [[x, y, z] × 9]}]`: the start, each forward
    /// pass (the hand on the target), each backward pass (the root back in place), the best
    /// pose when the last pass was not it, each least-squares step. The first step is the
    /// start pose, the last the solution.
    pub fn trace(&mut self, x: f64, y: f64, z: f64) -> String {
        let target = IkArm::target(x, y, z);
        let (out, steps) = self.chain.solve_traced(target, &self.options);
        serde_json::to_string(&report::SolveReport::traced(
            &out,
            [x, y, z],
            &self.chain,
            &steps,
        ))
        .unwrap_or_default()
    }

    /// `n` random reachable targets, seeded (the same on every platform): the hand
    /// positions of random poses inside the solver's model (every dof in its range, the
    /// humerus in its cone), by forward kinematics. x, y, z per target, metres.
    /// Throws for more than a million targets.
    pub fn random_targets(&self, n: u32, seed: u32) -> Result<Vec<f64>, JsError> {
        check_count(n)?;
        Ok(
            ik::random_targets(&self.chain, n as usize, seed as u64, &self.options)
                .iter()
                .flat_map(|t| t.to_array())
                .collect(),
        )
    }

    /// Times solves of `targets` (x, y, z each) in wasm: one pass over all of them timed as
    /// a batch (`batch_mean_us`; and success, iterations, errors), then each target alone,
    /// solved again and again until `min_us` microseconds have passed (browsers round
    /// `performance.now()` to 5–100 µs: 1000 gives per-target times to a few per cent), for
    /// the per-target `median_us`, `mean_us`, `p99_us`. `now`: a clock in milliseconds
    /// (default `performance.now`). JSON: `{solves, median_us, mean_us, p99_us,
    /// timed_solves, batch_mean_us, success_rate, median_iterations,
    /// max_converged_error_m}`. Throws for a length that is not a multiple of 3 or when
    /// there is no clock.
    pub fn bench_targets(
        &mut self,
        targets: &[f64],
        min_us: f64,
        now: Option<js_sys::Function>,
    ) -> Result<String, JsError> {
        let targets = IkArm::targets_of(targets)?;
        check_min_us(min_us)?;
        let clock = IkArm::clock(now)?;
        let r = ik::bench_chain(&mut self.chain, &targets, &self.options, min_us, clock);
        Ok(bench_json(&r))
    }

    /// `bench_targets` on `random_targets(n, seed)` (at most a million).
    pub fn bench(
        &mut self,
        n: u32,
        seed: u32,
        min_us: f64,
        now: Option<js_sys::Function>,
    ) -> Result<String, JsError> {
        check_count(n)?;
        check_min_us(min_us)?;
        let targets = ik::random_targets(&self.chain, n as usize, seed as u64, &self.options);
        let clock = IkArm::clock(now)?;
        let r = ik::bench_chain(&mut self.chain, &targets, &self.options, min_us, clock);
        Ok(bench_json(&r))
    }
}

/// Most targets `random_targets` and `bench` make (24 MB of them).
const MAX_TARGETS: u32 = 1_000_000;

fn check_count(n: u32) -> Result<(), JsError> {
    if n > MAX_TARGETS {
        return Err(crate::js_msg(&format!(
            "{n} targets is more than {MAX_TARGETS}"
        )));
    }
    Ok(())
}

/// The longest a bench times one target (µs): one second. A bench's `min_us` past it (or not
/// a number) would time each target for ever.
const MAX_MIN_US: f64 = 1.0e6;

fn check_min_us(min_us: f64) -> Result<(), JsError> {
    if !(0.0..=MAX_MIN_US).contains(&min_us) {
        return Err(crate::js_msg(&format!(
            "min_us is {min_us}: a bench times each target for 0 to {MAX_MIN_US} µs"
        )));
    }
    Ok(())
}

fn bench_json(r: &ik::BenchReport) -> String {
    serde_json::to_string(r).unwrap_or_default()
}
