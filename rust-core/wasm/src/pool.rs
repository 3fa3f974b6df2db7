//! A plain walk planned by a pool of workers: the core worker's [`Library`] runs the plan a
//! wave of tasks at a time ([`PlanJob`]), and helper workers, each with a [`SearchWorker`]
//! made from the library's search graph, run the wave's tasks. Everything crosses as bytes
//! (`plan::Session`'s postcard encoding: every number to the bit), so the walk is the one the
//! library plans alone, whatever the number of workers. No shared memory: this works on any
//! static host, without cross-origin isolation.
//!
//! Ownership: a `PlanJob` belongs to the JavaScript that started it and must be handed back
//! to [`Library::plan_finish`] (which consumes it) or dropped with `free()`. It is bound to
//! the graph it began on: once the graph is rebuilt or re-thresholded, it is refused.

use crate::{floor_points, js_err, search_frames, walk_options, JsObserver, Library};
use walkreach::plan::{self, PlanGraph, Reach, Session, Wave, Worker};

/// The most entries a helper's bound tables may hold ([`Reach::new`]: nodes × frames).
const MAX_REACH_CELLS: usize = 32_000_000;
use wasm_bindgen::prelude::*;
use wasm_bindgen::JsCast;

/// A walk being planned a wave at a time (see the module docs).
#[wasm_bindgen]
pub struct PlanJob {
    session: Session,
    /// The graph generation it began on.
    generation: u64,
    path_length_m: f64,
    tables_ms: Option<f64>,
    /// Hold the feet where they land (the plan's `plant_feet` option).
    plant_feet: bool,
}

/// The helper's side: the search graph and its tables, and the plan whose tasks it runs.
#[wasm_bindgen]
pub struct SearchWorker {
    graph: PlanGraph,
    reach: Reach,
    plan: Option<Worker>,
}

#[wasm_bindgen]
impl SearchWorker {
    /// From [`Library::search_graph_bytes`]: the graph, and tables made here for `frames`
    /// frames (as the library made its own).
    #[wasm_bindgen(constructor)]
    pub fn new(graph: &[u8], frames: usize) -> Result<SearchWorker, JsError> {
        let graph = PlanGraph::from_bytes(graph).map_err(js_err)?;
        // The bound's tables are nodes × (frames + 1) entries: held to a size a worker holds
        // (a 30 s horizon at 30 fps on 10,000 nodes is 9 M).
        let cells = graph.out.len().saturating_mul(frames.saturating_add(1));
        if cells > MAX_REACH_CELLS {
            return Err(crate::js_msg(&format!(
                "a search of {frames} frames on {} nodes needs {cells} table entries, more than {MAX_REACH_CELLS}",
                graph.out.len()
            )));
        }
        let reach = Reach::new(&graph, frames);
        Ok(SearchWorker {
            graph,
            reach,
            plan: None,
        })
    }

    /// Takes up the plan of [`Library::plan_worker_bytes`].
    pub fn begin(&mut self, plan: &[u8]) -> Result<(), JsError> {
        self.plan = Some(Worker::from_bytes(&self.graph, plan).map_err(js_err)?);
        Ok(())
    }

    /// Task `i` of the wave (bytes of [`Library::plan_next`]): what it found, as bytes for
    /// [`Library::plan_feed`].
    pub fn run(&self, wave: &[u8], i: usize) -> Result<Vec<u8>, JsError> {
        let worker = self
            .plan
            .as_ref()
            .ok_or_else(|| crate::js_msg("this search worker has no plan: begin one first"))?;
        let wave = worker.wave_from_bytes(&self.graph, wave).map_err(js_err)?;
        if i >= wave.len() {
            return Err(crate::js_msg(&format!("the wave has no task {i}")));
        }
        worker
            .run(&self.graph, &self.reach, &wave, i)
            .to_bytes()
            .map_err(js_err)
    }
}

#[wasm_bindgen]
impl Library {
    /// The search graph of the last build as bytes for [`SearchWorker::new`] (making it and
    /// its tables if this graph has none yet), with [`Library::search_frames`].
    pub fn search_graph_bytes(&mut self) -> Result<Vec<u8>, JsError> {
        let b = self.built_mut()?;
        b.motion_graph()?;
        b.make_search(&mut JsObserver::new(None));
        let (_, _, sg) = b.search_parts();
        sg.graph.to_bytes().map_err(js_err)
    }

    /// Counts the library's graph changes (builds and re-thresholds): a new count, a new
    /// search graph for the helpers.
    pub fn graph_generation(&self) -> f64 {
        self.generation as f64
    }

    /// Frames of the search tables every worker makes.
    pub fn search_frames(&self) -> Result<usize, JsError> {
        Ok(search_frames(self.built()?.analysis.params.fps))
    }

    /// Starts a plain walk along `points` (x0, z0, x1, z1, … metres) with `params_json` as
    /// for [`Library::plan_walk`] (no `reach`), to be planned `width` tasks at a time.
    pub fn plan_start(
        &mut self,
        points: Vec<f64>,
        params_json: &str,
        width: usize,
    ) -> Result<PlanJob, JsError> {
        let o = walk_options(params_json)?;
        if o.reach.is_some() {
            return Err(crate::js_msg(
                "a walk-and-reach is planned in one worker: use plan_walk",
            ));
        }
        let path = plan::FloorPath::new(&floor_points(&points)?).map_err(js_err)?;
        let generation = self.generation;
        let b = self.built_mut()?;
        b.motion_graph()?;
        let mut obs = JsObserver::new(None);
        let p = plan::PlanParams {
            threads: width.max(1),
            ..o.params(b.analysis.params.fps)
        };
        let tables_ms = b.make_search(&mut obs);
        let (_, _, sg) = b.search_parts();
        let path_length_m = path.length();
        let session = Session::new(&sg.graph, path, &p, &mut obs).map_err(js_err)?;
        Ok(PlanJob {
            session,
            generation,
            path_length_m,
            tables_ms,
            plant_feet: o.plant_feet(),
        })
    }

    /// The job's plan as bytes for [`SearchWorker::begin`].
    pub fn plan_worker_bytes(&self, job: &PlanJob) -> Result<Vec<u8>, JsError> {
        job.session.worker().to_bytes().map_err(js_err)
    }

    /// The next wave's tasks as bytes (run task i of it with [`SearchWorker::run`] or
    /// [`Library::plan_run_task`]), or `undefined` once the plan is complete.
    /// `progress(stage, fraction)` as for [`Library::plan_walk`].
    pub fn plan_next(
        &self,
        job: &mut PlanJob,
        progress: Option<js_sys::Function>,
    ) -> Result<Option<Vec<u8>>, JsError> {
        let sg = self.job_search(job)?;
        let mut obs = JsObserver::new(progress.as_ref());
        match job.session.next(&sg.graph, &sg.reach, &mut obs) {
            Some(wave) => Ok(Some(wave.to_bytes().map_err(js_err)?)),
            None => Ok(None),
        }
    }

    /// How many tasks the wave holds.
    pub fn wave_len(wave: &[u8]) -> Result<usize, JsError> {
        Ok(Wave::from_bytes(wave).map_err(js_err)?.len())
    }

    /// Task `i` of `wave` run in this worker (as a [`SearchWorker`] would).
    pub fn plan_run_task(&self, job: &PlanJob, wave: &[u8], i: usize) -> Result<Vec<u8>, JsError> {
        let sg = self.job_search(job)?;
        let wave = job
            .session
            .worker()
            .wave_from_bytes(&sg.graph, wave)
            .map_err(js_err)?;
        if i >= wave.len() {
            return Err(crate::js_msg(&format!("the wave has no task {i}")));
        }
        job.session
            .worker()
            .run(&sg.graph, &sg.reach, &wave, i)
            .to_bytes()
            .map_err(js_err)
    }

    /// What the last wave's tasks found: an array of their bytes, in task order.
    pub fn plan_feed(&self, job: &mut PlanJob, found: js_sys::Array) -> Result<(), JsError> {
        self.job_search(job)?;
        let mut results = Vec::with_capacity(found.length() as usize);
        for v in found.iter() {
            let bytes = v
                .dyn_into::<js_sys::Uint8Array>()
                .map_err(|_| crate::js_msg("a task's result must be a Uint8Array"))?;
            let g = &self.job_search(job)?.graph;
            results.push(
                job.session
                    .worker()
                    .found_from_bytes(g, &bytes.to_vec())
                    .map_err(js_err)?,
            );
        }
        job.session.feed(results);
        Ok(())
    }

    /// The walk (once [`Library::plan_next`] returned `undefined`): the reply of
    /// [`Library::plan_walk`]; its motion becomes the last walk.
    pub fn plan_finish(&mut self, job: PlanJob) -> Result<String, JsError> {
        self.job_search(&job)?;
        // (The field, not `built_mut`: the skeleton is borrowed beside it.)
        let b = self.built.as_mut().ok_or_else(crate::no_graph)?;
        let (_, _, sg) = b.search_parts();
        let result = job
            .session
            .finish(&sg.graph, &sg.reach, &mut JsObserver::new(None));
        let skeleton = crate::skeleton_in(&self.skeletons, b.skeleton);
        b.walk_reply(
            skeleton,
            &result,
            job.path_length_m,
            job.tables_ms,
            job.plant_feet,
        )
    }
}

impl Library {
    /// The search graph `job` began on, unless the graph has changed since.
    fn job_search(&self, job: &PlanJob) -> Result<&crate::SearchGraph, JsError> {
        if job.generation != self.generation {
            return Err(crate::js_msg(
                "the motion graph changed while the walk was planned: plan again",
            ));
        }
        let b = self.built()?;
        b.search
            .as_ref()
            .ok_or_else(|| crate::js_msg("the motion graph changed while the walk was planned"))
    }
}
