//! The one binding module: exports the walkreach core to JavaScript with wasm-bindgen.
//!
//! Calls are coarse: a whole file in, a whole clip's poses out as one `Float32Array`
//! (frames × joints × 7: position x y z in metres, Y up, then world rotation quaternion
//! x y z w). Metadata crosses as JSON strings. Errors are thrown as JS `Error`s whose
//! message names the file and line. The contract is written out in `docs/wasm-api.md`.
//!
//! Ownership: the worker holds one [`Library`] for the page's life; every buffer returned
//! is a fresh copy owned by JavaScript (safe to transfer to the page).

mod build;
mod bvh;
mod heap;
pub mod ik;
mod pool;
mod scene;
mod trace;
use std::sync::Mutex;
use walkreach::footskate::FootCleanup;
use walkreach::graph::{self, Analysis, MotionGraph, Observer};
use walkreach::{fk, parse_amc, parse_asf, Motion, Poses, Skeleton};
use wasm_bindgen::prelude::*;
use wasm_bindgen::JsCast;

static PANIC_MESSAGE: Mutex<Option<String>> = Mutex::new(None);

/// Records a panic's message so the worker can report it after the trap
/// (instead of logging to the console and leaving a dead page).
#[wasm_bindgen]
pub fn install_panic_hook() {
    std::panic::set_hook(Box::new(|info| {
        let msg = match info.payload().downcast_ref::<&str>() {
            Some(s) => s.to_string(),
            None => info
                .payload()
                .downcast_ref::<String>()
                .cloned()
                .unwrap_or_else(|| "unknown panic".into()),
        };
        let at = info
            .location()
            .map(|l| format!(" at {}:{}", l.file(), l.line()))
            .unwrap_or_default();
        if let Ok(mut m) = PANIC_MESSAGE.lock() {
            *m = Some(format!("{msg}{at}"));
        }
    }));
}

/// The last panic's message, once.
#[wasm_bindgen]
pub fn take_panic_message() -> Option<String> {
    PANIC_MESSAGE.lock().ok().and_then(|mut m| m.take())
}

/// Panics on purpose, so tests can check that the page survives a crashed core.
#[wasm_bindgen]
pub fn debug_panic() {
    panic!("debug_panic was called (a deliberate crash for testing)");
}

/// Clips longer than this get a pooled pair matrix.
const PAIR_FULL_MAX: usize = 4096;
/// Cells a side of a pooled pair matrix.
const PAIR_POOLED: usize = 1024;

fn pair_shape(na: usize, nb: usize) -> [f64; 4] {
    if na <= PAIR_FULL_MAX && nb <= PAIR_FULL_MAX {
        return [na as f64, nb as f64, 1.0, 1.0];
    }
    let side = |n: usize| {
        if n > PAIR_POOLED {
            (PAIR_POOLED, n as f64 / PAIR_POOLED as f64)
        } else {
            (n, 1.0)
        }
    };
    let ((r, rs), (c, cs)) = (side(na), side(nb));
    [r as f64, c as f64, rs, cs]
}

#[wasm_bindgen]
pub fn core_version() -> String {
    env!("CARGO_PKG_VERSION").to_string()
}

struct Clip {
    skeleton: usize,
    motion: Motion,
    poses: Poses,
}

/// [`Library::graph_tables`]: each table taken once (JavaScript then owns the array).
#[wasm_bindgen]
pub struct GraphTablesOut(graph::report::GraphTables);

#[wasm_bindgen]
impl GraphTablesOut {
    pub fn take_nodes(&mut self) -> Vec<u32> {
        std::mem::take(&mut self.0.nodes)
    }
    pub fn take_edges(&mut self) -> Vec<u32> {
        std::mem::take(&mut self.0.edges)
    }
    pub fn take_transitions(&mut self) -> Vec<u32> {
        std::mem::take(&mut self.0.transitions)
    }
    pub fn take_rms_cm(&mut self) -> Vec<f64> {
        std::mem::take(&mut self.0.rms_cm)
    }
}

/// Skeletons and clips parsed so far.
#[wasm_bindgen]
#[derive(Default)]
pub struct Library {
    /// By id; `None` once removed (ids are never reused).
    skeletons: Vec<Option<Skeleton>>,
    /// By id; `None` once removed (ids are never reused).
    clips: Vec<Option<Clip>>,
    /// The last graph build: its clips (library ids), analysis and graph.
    built: Option<Built>,
    /// Counts graph builds and re-thresholds (a plan in progress is bound to one graph).
    generation: u64,
    /// The BVH skeletons read so far, for later files of the same skeleton.
    bvh_sources: Vec<bvh::BvhSource>,
}

struct Built {
    clip_ids: Vec<u32>,
    skeleton: usize,
    analysis: Analysis,
    graph: Option<MotionGraph>,
    /// Why the current threshold gives no graph, if it does not.
    graph_error: Option<String>,
    /// The build's threshold where it was chosen for the one asked ("auto_threshold"): what was
    /// chosen and why, in words. Cleared when the threshold is moved.
    threshold_note: Option<String>,
    /// The last planned walk on this graph, as a motion at the working rate.
    walk: Option<Walked>,
    /// The legs and the clips' foot plants that footskate cleanup needs, or why this skeleton
    /// has none.
    feet: Result<FootCleanup, String>,
    /// The search's view of the graph and its tables, made at the first plan on this graph.
    search: Option<SearchGraph>,
}

/// A planned walk's motion, and the plants its feet were held through (none: not cleaned).
struct Walked {
    motion: walkreach::LocalPoses,
    plants: Option<walkreach::quality::Plants>,
}

/// What every plan on one graph shares: the search graph and its reachable-set tables
/// (tens of milliseconds to make, once per graph rather than once per plan).
struct SearchGraph {
    graph: walkreach::plan::PlanGraph,
    reach: walkreach::plan::Reach,
    /// The last search recorded on it (`trace::trace_search`).
    trace: Option<walkreach::plan::trace::SearchTrace>,
}

pub(crate) use walkreach::plan::report::WalkOptions;

/// The options of `plan_walk`, read from JSON (an unknown field or a wrong type refused, in
/// words).
pub(crate) fn walk_options(params_json: &str) -> Result<WalkOptions, JsError> {
    WalkOptions::from_json(params_json).map_err(|e| crate::js_msg(&e))
}

/// A walk's options and its path (`points`: x, z pairs), read and checked: a walk-and-reach
/// may come without a path (a direct approach), any other walk needs one.
pub(crate) fn walk_request(
    points: &[f64],
    params_json: &str,
) -> Result<(WalkOptions, Option<walkreach::plan::FloorPath>), JsError> {
    let o = walk_options(params_json)?;
    let pts = floor_points(points)?;
    let floor = if o.reach.is_some() && pts.is_empty() {
        None
    } else {
        Some(walkreach::plan::FloorPath::new(&pts).map_err(js_err)?)
    };
    Ok((o, floor))
}

/// A walk-and-reach (`plan_walk` with a `reach` option): its
/// [`walkreach::reach::report::ReachReport`] as JSON, and the whole body's motion.
#[allow(clippy::too_many_arguments)]
fn reach_json(
    skeleton: &walkreach::Skeleton,
    an: &Analysis,
    mg: &MotionGraph,
    pg: &walkreach::plan::PlanGraph,
    tables: &walkreach::plan::Reach,
    floor: Option<&walkreach::plan::FloorPath>,
    reach: &walkreach::plan::report::ReachOptions,
    plan: walkreach::plan::PlanParams,
    plant_feet: bool,
    tables_ms: Option<f64>,
    obs: &mut JsObserver,
) -> Result<(String, walkreach::LocalPoses), JsError> {
    use walkreach::reach::{self as r, report::ReachReport};
    let (p, target) = (reach.params(plan, plant_feet), reach.target());
    let res =
        r::plan_reach(skeleton, an, mg, pg, tables, target, floor, &p, obs).map_err(js_err)?;
    let mut report = ReachReport::new(skeleton, an, mg, pg, &res, target, &p).map_err(js_err)?;
    report.walk = report.walk.with_timings(None, tables_ms);
    let text = serde_json::to_string(&report).map_err(js_err)?;
    Ok((text, res.motion))
}

/// `performance.now()` for timings and a JS callback `(stage, fraction) => void` for progress.
struct JsObserver<'a> {
    performance: Option<js_sys::Function>,
    target: JsValue,
    progress: Option<&'a js_sys::Function>,
    last: f64,
}

impl<'a> JsObserver<'a> {
    fn new(progress: Option<&'a js_sys::Function>) -> Self {
        let target = js_sys::Reflect::get(&js_sys::global(), &"performance".into())
            .unwrap_or(JsValue::UNDEFINED);
        let performance = js_sys::Reflect::get(&target, &"now".into())
            .ok()
            .and_then(|f| f.dyn_into::<js_sys::Function>().ok());
        JsObserver {
            performance,
            target,
            progress,
            last: -1.0,
        }
    }
}

impl Observer for JsObserver<'_> {
    fn now_ms(&mut self) -> f64 {
        match &self.performance {
            Some(f) => f
                .call0(&self.target)
                .ok()
                .and_then(|v| v.as_f64())
                .unwrap_or(0.0),
            None => js_sys::Date::now(),
        }
    }
    fn progress(&mut self, stage: &str, fraction: f64) {
        // At most a hundred messages a stage.
        if (fraction - self.last).abs() < 0.01 && fraction < 1.0 {
            return;
        }
        self.last = fraction;
        if let Some(f) = self.progress {
            let _ = f.call2(&JsValue::NULL, &stage.into(), &fraction.into());
        }
    }
}

fn js_err(e: impl std::fmt::Display) -> JsError {
    js_msg(&e.to_string())
}

/// Every error the boundary throws, its message clipped to a length a page shows
/// ([`walkreach::error::clip_message`]): arguments echoed in it cannot make it megabytes long.
pub(crate) fn js_msg(message: &str) -> JsError {
    JsError::new(&walkreach::error::clip_message(message))
}

#[wasm_bindgen]
impl Library {
    #[wasm_bindgen(constructor)]
    pub fn new() -> Library {
        Library::default()
    }

    /// Parses an ASF; returns its skeleton id.
    pub fn add_skeleton(&mut self, file_name: &str, text: &str) -> Result<u32, JsError> {
        let s = parse_asf(file_name, text).map_err(js_err)?;
        self.skeletons.push(Some(s));
        Ok((self.skeletons.len() - 1) as u32)
    }

    /// Parses an AMC against a skeleton and runs forward kinematics; returns its clip id.
    pub fn add_clip(
        &mut self,
        skeleton: u32,
        file_name: &str,
        text: &str,
        source_fps: f64,
    ) -> Result<u32, JsError> {
        let s = self.skeleton(skeleton)?;
        let motion = parse_amc(file_name, text, s, source_fps).map_err(js_err)?;
        let poses = fk::motion_poses(s, &motion);
        self.clips.push(Some(Clip {
            skeleton: skeleton as usize,
            motion,
            poses,
        }));
        Ok((self.clips.len() - 1) as u32)
    }

    /// Removes a clip: its motion and poses are freed, its id is not used again. A graph
    /// already built with it keeps its own copy until the next build.
    pub fn remove_clip(&mut self, clip: u32) -> Result<(), JsError> {
        self.clip(clip)?;
        self.clips[clip as usize] = None;
        Ok(())
    }

    /// `{"skeletons": n, "clips": n, "heap_bytes": n}`: how many of each the library holds now
    /// (not removed), and the bytes this instance's allocator holds.
    pub fn census(&self) -> String {
        let census = walkreach::info::Census {
            skeletons: self.skeletons.iter().flatten().count(),
            clips: self.clips.iter().flatten().count(),
            heap_bytes: Some(heap::live_bytes()),
        };
        serde_json::to_string(&census).unwrap_or_default()
    }

    /// The roles the planners find on skeleton `skeleton` (legs, arms, head), with the joints
    /// picked by hand: [`walkreach::roles::RolesReport`] as JSON.
    pub fn skeleton_roles(&self, skeleton: u32) -> Result<String, JsError> {
        let s = self.skeleton(skeleton)?;
        serde_json::to_string(&walkreach::roles::RolesReport::of(s)).map_err(js_err)
    }

    /// Sets the joints picked by hand for skeleton `skeleton`'s roles
    /// ([`walkreach::roles::RoleJoints`] as JSON: each limb's wrist, ankle or head top, null
    /// to find it from the names and the rest pose), and returns [`Library::skeleton_roles`].
    /// Throws, changing nothing, for a joint the skeleton does not have. Plans use the new
    /// roles at once; a graph built before keeps the feet it found until it is built again.
    pub fn set_skeleton_roles(
        &mut self,
        skeleton: u32,
        picked_json: &str,
    ) -> Result<String, JsError> {
        let picked: walkreach::roles::RoleJoints =
            serde_json::from_str(picked_json).map_err(|e| crate::js_msg(&format!("roles: {e}")))?;
        let s = self.skeleton(skeleton)?;
        picked.check(s).map_err(|e| crate::js_msg(&e))?;
        if let Some(Some(s)) = self.skeletons.get_mut(skeleton as usize) {
            s.roles = picked;
        }
        self.skeleton_roles(skeleton)
    }

    /// Removes a skeleton that no clip and no built graph uses (with its BVH source).
    pub fn remove_skeleton(&mut self, skeleton: u32) -> Result<(), JsError> {
        let name = &self.skeleton(skeleton)?.file;
        let id = skeleton as usize;
        if self.clips.iter().flatten().any(|c| c.skeleton == id) {
            return Err(crate::js_msg(&format!(
                "{name}: clips still use this skeleton; remove them first"
            )));
        }
        if self.built.as_ref().is_some_and(|b| b.skeleton == id) {
            return Err(crate::js_msg(&format!(
                "{name}: the graph is built on this skeleton; build another first"
            )));
        }
        self.skeletons[id] = None;
        self.bvh_sources.retain(|s| !s.is_of(id));
        Ok(())
    }

    /// `{"name", "file", "joints": [...], "parents": [...], "lengths": [...]}`.
    pub fn skeleton_info(&self, skeleton: u32) -> Result<String, JsError> {
        let s = self.skeleton(skeleton)?;
        serde_json::to_string(&walkreach::info::SkeletonInfo::of(s)).map_err(js_err)
    }

    /// `{"name", "file", "skeleton", "frames", "fps", "duration"}`.
    pub fn clip_info(&self, clip: u32) -> Result<String, JsError> {
        let c = self.clip(clip)?;
        serde_json::to_string(&walkreach::info::ClipInfo::of(&c.motion, c.skeleton)).map_err(js_err)
    }

    /// frames × joints × 7 floats (see the module docs).
    pub fn clip_pose_buffer(&self, clip: u32) -> Result<Vec<f32>, JsError> {
        Ok(self.clip(clip)?.poses.to_buffer())
    }

    /// The clip's footprints: [`footprints_json`].
    pub fn clip_footprints(&self, clip: u32) -> Result<String, JsError> {
        let c = self.clip(clip)?;
        footprints_json(self.skeleton_at(c.skeleton), &c.poses, None)
    }
}

#[wasm_bindgen]
impl Library {
    /// Re-thresholds the last build (no distances recomputed). Returns [`Library::graph_json`].
    pub fn set_threshold(&mut self, threshold_cm: f64) -> Result<String, JsError> {
        self.generation += 1;
        let b = self.built.as_mut().ok_or_else(no_graph)?;
        let mut obs = JsObserver::new(None);
        b.walk = None;
        b.search = None;
        b.threshold_note = None;
        match b.analysis.graph(threshold_cm, &mut obs) {
            Ok(g) => {
                b.graph = Some(g);
                b.graph_error = None;
            }
            Err(e) => {
                b.graph = None;
                b.graph_error = Some(e.to_string());
            }
        }
        b.analysis.params.threshold_cm = threshold_cm;
        self.graph_json()
    }

    /// The last build's summary as JSON: `{clips: [{id, name, frames}], params, timings_ms,
    /// notes, error: string|null, threshold_note: string|null, frames (all clips', at the
    /// working rate, also without a graph), minima, stats, overview: {size, scale}}`
    /// (`graph::report::GraphReport`). `error` says why the current threshold gives no graph
    /// (the analysis is still there to re-threshold). Its nodes, edges and transitions:
    /// [`Library::graph_tables`].
    pub fn graph_json(&self) -> Result<String, JsError> {
        let b = self.built()?;
        let report = graph::report::GraphReport::new(
            &b.analysis,
            b.graph.as_ref(),
            &b.clip_ids,
            b.graph_error.as_deref(),
            b.threshold_note.as_deref(),
        );
        serde_json::to_string(&report).map_err(js_err)
    }

    /// The last build's nodes, edges and transitions as typed arrays
    /// (`graph::report::GraphTables`); `undefined` when the threshold gives no graph.
    pub fn graph_tables(&self) -> Result<Option<GraphTablesOut>, JsError> {
        let b = self.built()?;
        Ok(b.graph
            .as_ref()
            .map(|g| GraphTablesOut(graph::report::GraphTables::new(g))))
    }

    /// Plans a walk along a floor path through the last graph. `points`: x0, z0, x1, z1, …
    /// (metres). `params_json`: `{"horizon_s": 2, "commit_s": 1, "max_expansions": …,
    /// "max_ms": …}` (all optional). `progress(stage, fraction)` as for builds. Returns
    /// `{edges: [{kind: "clip", clip, start, end} | {kind: "transition", from, i, to, j,
    /// rms_cm}], f, mean_deviation_cm, max_deviation_cm, arc_length_m, path_length_m,
    /// frames, fps, stats: {expanded, cut, committed_steps, ms}, notes}`; the motion is
    /// then in [`Library::walk_poses`] and [`Library::walk_amc`]. Throws on a bad path
    /// ("the path is empty: …") or when no graph is built.
    pub fn plan_walk(
        &mut self,
        points: Vec<f64>,
        params_json: &str,
        progress: Option<js_sys::Function>,
    ) -> Result<String, JsError> {
        use walkreach::plan;
        let (o, floor) = walk_request(&points, params_json)?;
        let b = self
            .built
            .as_mut()
            .ok_or_else(|| crate::js_msg("no motion graph yet: build one first"))?;
        b.motion_graph()?;
        let p = o.params(b.analysis.params.fps);
        let mut obs = JsObserver::new(progress.as_ref());
        let tables_ms = b.make_search(&mut obs);
        let (an, mg, sg) = b.search_parts();
        if let Some(reach) = &o.reach {
            let skeleton = skeleton_in(&self.skeletons, b.skeleton);
            let (text, motion) = reach_json(
                skeleton,
                an,
                mg,
                &sg.graph,
                &sg.reach,
                floor.as_ref(),
                reach,
                p,
                o.plant_feet(),
                tables_ms,
                &mut obs,
            )?;
            b.walk = Some(Walked {
                motion,
                plants: None,
            });
            return Ok(text);
        }
        let Some(floor) = floor else {
            return Err(crate::js_msg(
                "the path is empty: draw a path on the floor (at least two points)",
            ));
        };
        let result =
            plan::plan_with(&sg.graph, &sg.reach, &floor, &p, None, &mut obs).map_err(js_err)?;
        let skeleton = skeleton_in(&self.skeletons, b.skeleton);
        b.walk_reply(skeleton, &result, floor.length(), tables_ms, o.plant_feet())
    }

    /// The last planned walk as a pose buffer (frames × joints × 7, world coordinates).
    pub fn walk_poses(&self) -> Result<Vec<f32>, JsError> {
        let (b, w) = self.walk()?;
        Ok(fk::forward(self.skeleton_at(b.skeleton), &w.motion).to_buffer())
    }

    /// The last planned walk's footprints: [`footprints_json`] (the plants its feet were held
    /// through, or those found in its motion).
    pub fn walk_footprints(&self) -> Result<String, JsError> {
        let (b, w) = self.walk()?;
        let s = self.skeleton_at(b.skeleton);
        footprints_json(s, &fk::forward(s, &w.motion), w.plants.as_ref())
    }

    /// The last planned walk as AMC text on the graph's skeleton (at the working rate, stated
    /// in the file's `# fps:` line).
    pub fn walk_amc(&self, name: &str) -> Result<String, JsError> {
        let (b, w) = self.walk()?;
        let s = self.skeleton_at(b.skeleton);
        Ok(walkreach::write_amc(s, &fk::to_motion(s, &w.motion, name)))
    }

    /// The last planned walk as BVH text (`Frame Time` at the working rate): on the hierarchy of
    /// the graph's skeleton's first BVH file (its channel orders and units), or, for an ASF
    /// skeleton, on a joint per bone in metres ([`walkreach::bvh::SkeletonLayout`]).
    pub fn walk_bvh(&self, name: &str) -> Result<String, JsError> {
        let (b, w) = self.walk()?;
        let s = self.skeleton_at(b.skeleton);
        let motion = fk::to_motion(s, &w.motion, name);
        Ok(match self.bvh_source(b.skeleton) {
            Some(source) => source.write(&motion),
            None => walkreach::bvh::write_skeleton_bvh(s, walkreach::bvh::Units::Metres, &motion),
        })
    }

    /// The overview image of the whole distance matrix: size × size RMS metres (NaN: no window).
    pub fn graph_overview(&self) -> Result<Vec<f32>, JsError> {
        Ok(self.built()?.analysis.overview.cells.clone())
    }

    /// The D matrix of graph clips a (rows) and b (columns), RMS metres, row-major with the
    /// shape [`Library::pair_matrix_shape`] gives: a.frames × b.frames, or — when a clip is
    /// longer than 4096 frames — min-pooled to at most 1024 a side (never the whole matrix).
    /// The minima of that pair are in [`Library::pair_minima`] (in frames).
    pub fn pair_matrix(&self, a: usize, b: usize) -> Result<Vec<f32>, JsError> {
        let (an, ca, cb) = self.pair_clips(a, b)?;
        let cloud_a = graph::distance::Cloud::new(&ca.poses, &an.weights);
        let cloud_b = graph::distance::Cloud::new(&cb.poses, &an.weights);
        let (na, nb) = (cloud_a.frames, cloud_b.frames);
        let [rows, cols, rs, cs] = pair_shape(na, nb);
        let (rows, cols) = (rows as usize, cols as usize);
        let mut out = vec![f32::NAN; rows * cols];
        let mut r0 = 0;
        while r0 < na {
            let r1 = (r0 + 256).min(na);
            let mut strip = vec![0f32; (r1 - r0) * nb];
            graph::distance::distance_block(
                &cloud_a,
                &cloud_b,
                an.params.window,
                an.weights.iter().sum(),
                r0..r1,
                &mut strip,
            );
            for i in r0..r1 {
                let r = ((i as f64 / rs) as usize).min(rows - 1);
                for j in 0..nb {
                    let v = strip[(i - r0) * nb + j];
                    let c = ((j as f64 / cs) as usize).min(cols - 1);
                    let cell = &mut out[r * cols + c];
                    if v.is_finite() && (cell.is_nan() || v < *cell) {
                        *cell = v;
                    }
                }
            }
            r0 = r1;
        }
        Ok(out)
    }

    /// `[rows, cols, frames per row, frames per column]` of [`Library::pair_matrix`].
    pub fn pair_matrix_shape(&self, a: usize, b: usize) -> Result<Vec<f64>, JsError> {
        let (_, ca, cb) = self.pair_clips(a, b)?;
        Ok(pair_shape(ca.local.frames, cb.local.frames).to_vec())
    }

    /// Cell (i, j) of the pair (a, b), explained: the windows' points, the aligning floor
    /// motion and the closed form's terms (`walkreach::graph::cell::DistanceCell` as JSON).
    pub fn distance_cell(&self, a: usize, b: usize, i: usize, j: usize) -> Result<String, JsError> {
        let an = &self.built()?.analysis;
        let cell = graph::cell::DistanceCell::of(an, a, b, i, j).map_err(js_err)?;
        serde_json::to_string(&cell).map_err(js_err)
    }

    /// Every local minimum (below 50 cm) between graph clips a and b: `[[i, j, rms_cm], …]`.
    pub fn pair_minima(&self, a: usize, b: usize) -> Result<String, JsError> {
        let an = &self.built()?.analysis;
        let v: Vec<[f64; 3]> = an
            .minima
            .iter()
            .filter(|c| c.from == a && c.to == b)
            .map(|c| [c.i as f64, c.j as f64, c.rms * 100.0])
            .collect();
        Ok(serde_json::to_string(&v).unwrap_or_default())
    }

    /// Plays transition `index`: `context` frames of the source clip before it, the k blended
    /// frames, `context` frames of the target after it — one continuous motion at the working
    /// rate, as a pose buffer (frames × joints × 7). [`Library::transition_info`] says where
    /// each part starts.
    pub fn transition_poses(&self, index: usize, context: usize) -> Result<Vec<f32>, JsError> {
        let (b, lp) = self.transition_motion(index, context)?;
        Ok(fk::forward(self.skeleton_at(b.skeleton), &lp).to_buffer())
    }

    /// `{"fps", "frames", "blend_start", "blend_end", "alpha", "rms_cm", "from", "to", "i", "j"}` for
    /// [`Library::transition_poses`] with the same arguments.
    pub fn transition_info(&self, index: usize, context: usize) -> Result<String, JsError> {
        let (b, lp) = self.transition_motion(index, context)?;
        let g = b.graph.as_ref().unwrap();
        let c = g.transitions[index].candidate;
        let before = context.min(c.i);
        let info = walkreach::info::TransitionInfo {
            fps: lp.fps,
            frames: lp.frames,
            blend_start: before,
            blend_end: before + b.analysis.params.window,
            alpha: (0..b.analysis.params.window)
                .map(|p| graph::blend_weight(p, b.analysis.params.window))
                .collect(),
            rms_cm: c.rms * 100.0,
            from: c.from,
            to: c.to,
            i: c.i,
            j: c.j,
            theta: c.transform.theta,
            x0: c.transform.x0,
            z0: c.transform.z0,
        };
        serde_json::to_string(&info).map_err(js_err)
    }
}

/// Where the feet of `poses` are planted (walkreach::quality): `[{"left", "frames": {"start",
/// "end"}, "heel": [x, z], "toe": [x, z]}]` of `plants`, or of the plants found in `poses` if
/// none are given; `[]` on a skeleton without foot bones.
fn footprints_json(
    s: &Skeleton,
    poses: &Poses,
    plants: Option<&walkreach::quality::Plants>,
) -> Result<String, JsError> {
    use walkreach::quality;
    let prints = match quality::FootPoints::of(s) {
        Ok(feet) => match plants {
            Some(plants) => quality::footprints(poses, &feet, plants),
            None => {
                let plants = quality::plants(poses, &feet, &quality::PlantParams::default());
                quality::footprints(poses, &feet, &plants)
            }
        },
        Err(_) => Vec::new(),
    };
    serde_json::to_string(&prints).map_err(js_err)
}

/// A path as the page sends it: x0, z0, x1, z1, … (metres).
fn floor_points(points: &[f64]) -> Result<Vec<(f64, f64)>, JsError> {
    if !points.len().is_multiple_of(2) {
        return Err(crate::js_msg("path points come as x, z pairs"));
    }
    Ok(points.chunks(2).map(|c| (c[0], c[1])).collect())
}

impl Built {
    /// Makes the search graph and its tables if this graph has none yet: the time it took
    /// (ms), or `None` if they were there. The tables are for the default horizon: a longer
    /// one gets a weaker bound, never a wrong walk.
    fn make_search(&mut self, obs: &mut dyn Observer) -> Option<f64> {
        use walkreach::plan;
        let mg = self.graph.as_ref()?;
        if self.search.is_some() {
            return None;
        }
        let t0 = obs.now_ms();
        let graph = plan::PlanGraph::new(&self.analysis, mg);
        let reach = plan::Reach::new(&graph, search_frames(self.analysis.params.fps));
        self.search = Some(SearchGraph {
            graph,
            reach,
            trace: None,
        });
        Some(obs.now_ms() - t0)
    }

    /// The analysis, motion graph and search graph (after [`Built::make_search`]).
    fn search_parts(&self) -> (&Analysis, &MotionGraph, &SearchGraph) {
        let mg = self.graph.as_ref().expect("a graph to search");
        let sg = self.search.as_ref().expect("made by make_search");
        (&self.analysis, mg, sg)
    }

    /// A plain walk's reply: its report as JSON; its motion (its feet held where they land if
    /// `plant_feet` and the skeleton has legs) becomes the last walk.
    fn walk_reply(
        &mut self,
        skeleton: &Skeleton,
        result: &walkreach::plan::Plan,
        path_length_m: f64,
        tables_ms: Option<f64>,
        plant_feet: bool,
    ) -> Result<String, JsError> {
        let (an, mg, sg) = self.search_parts();
        let feet = self.feet.as_ref().ok().filter(|_| plant_feet);
        let w = walkreach::plan::synthesize_walk(an, mg, &sg.graph, result, skeleton, feet);
        let report =
            walkreach::plan::report::WalkReport::new(an, mg, &sg.graph, result, path_length_m)
                .with_motion(&w)
                .with_timings(None, tables_ms);
        let text = serde_json::to_string(&report).map_err(js_err)?;
        self.walk = Some(Walked {
            motion: w.motion,
            plants: w.plants,
        });
        Ok(text)
    }

    /// The motion graph to walk on, or why there is none.
    fn motion_graph(&self) -> Result<&MotionGraph, JsError> {
        self.graph.as_ref().ok_or_else(|| {
            crate::js_msg(&format!(
                "no motion graph to walk on: {}",
                self.graph_error.clone().unwrap_or_default()
            ))
        })
    }
}

/// Frames of the search tables made for a graph at `fps`: the default horizon's.
fn search_frames(fps: f64) -> usize {
    walkreach::plan::PlanParams {
        fps,
        ..walkreach::plan::PlanParams::default()
    }
    .horizon_frames()
}

fn no_graph() -> JsError {
    crate::js_msg("no graph built yet")
}

impl Library {
    /// The last graph build.
    fn built(&self) -> Result<&Built, JsError> {
        self.built.as_ref().ok_or_else(no_graph)
    }

    fn built_mut(&mut self) -> Result<&mut Built, JsError> {
        self.built.as_mut().ok_or_else(no_graph)
    }

    /// The last build and its planned walk.
    fn walk(&self) -> Result<(&Built, &Walked), JsError> {
        let no_walk = || crate::js_msg("no walk planned yet");
        let b = self.built.as_ref().ok_or_else(no_walk)?;
        Ok((b, b.walk.as_ref().ok_or_else(no_walk)?))
    }

    /// Graph clips a and b of the last build.
    fn pair_clips(
        &self,
        a: usize,
        b: usize,
    ) -> Result<(&Analysis, &graph::GraphClip, &graph::GraphClip), JsError> {
        let an = &self.built()?.analysis;
        match (an.clips.get(a), an.clips.get(b)) {
            (Some(ca), Some(cb)) => Ok((an, ca, cb)),
            _ => Err(crate::js_msg("no such clip in the graph")),
        }
    }

    fn transition_motion(
        &self,
        index: usize,
        context: usize,
    ) -> Result<(&Built, walkreach::LocalPoses), JsError> {
        let b = self.built()?;
        let g = b
            .graph
            .as_ref()
            .ok_or_else(|| crate::js_msg(b.graph_error.clone().unwrap_or_default().as_str()))?;
        let t = g
            .transitions
            .get(index)
            .ok_or_else(|| crate::js_msg(&format!("no transition {index}")))?;
        let c = t.candidate;
        let an = &b.analysis;
        let (a, z) = (&an.clips[c.from].local, &an.clips[c.to].local);
        let before = graph::slice(a, c.i.saturating_sub(context), c.i);
        // `context` is the caller's: added with care (a u32 wraps in wasm32).
        let after = graph::slice(z, c.j + 1, (c.j + 1).saturating_add(context).min(z.frames));
        let mut lp = walkreach::LocalPoses {
            fps: a.fps,
            frames: 0,
            joints: a.joints,
            root: Vec::new(),
            local: Vec::new(),
        };
        let id = graph::distance::FloorTransform::IDENTITY;
        graph::append_placed(&mut lp, &before, &id);
        graph::append_placed(&mut lp, &an.blend(&c).0, &id);
        graph::append_placed(&mut lp, &after, &t.transform);
        Ok((b, lp))
    }

    fn skeleton(&self, id: u32) -> Result<&Skeleton, JsError> {
        match self.skeletons.get(id as usize) {
            Some(Some(s)) => Ok(s),
            Some(None) => Err(crate::js_msg(&format!("skeleton {id} was removed"))),
            None => Err(crate::js_msg(&format!("no skeleton with id {id}"))),
        }
    }
    fn clip(&self, id: u32) -> Result<&Clip, JsError> {
        match self.clips.get(id as usize) {
            Some(Some(c)) => Ok(c),
            Some(None) => Err(crate::js_msg(&format!("clip {id} was removed"))),
            None => Err(crate::js_msg(&format!("no clip with id {id}"))),
        }
    }
    /// A skeleton that a clip or the built graph holds: never removed while they do
    /// ([`Library::remove_skeleton`] refuses).
    pub(crate) fn skeleton_at(&self, id: usize) -> &Skeleton {
        skeleton_in(&self.skeletons, id)
    }
}

/// [`Library::skeleton_at`] on the field alone, for use beside a borrow of another field.
pub(crate) fn skeleton_in(skeletons: &[Option<Skeleton>], id: usize) -> &Skeleton {
    skeletons[id]
        .as_ref()
        .expect("a skeleton in use is not removed")
}

#[cfg(test)]
mod tests {
    use super::pair_shape;

    #[test]
    fn pair_matrices_of_long_clips_are_pooled() {
        assert_eq!(pair_shape(300, 4096), [300.0, 4096.0, 1.0, 1.0]);
        let [r, c, rs, cs] = pair_shape(10_000, 300);
        assert_eq!((r, c, cs), (1024.0, 300.0, 1.0));
        assert!((rs - 10_000.0 / 1024.0).abs() < 1e-12);
        // Never more cells than the 4096² a full matrix of the longest allowed clips has.
        let [r, c, _, _] = pair_shape(50_000, 50_000);
        assert!(r * c <= 1024.0 * 1024.0);
    }
}
