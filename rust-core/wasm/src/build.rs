//! Graph builds: in one call ([`Library::build_graph`]), or with the distance pass shared by
//! the page's workers ([`GraphJob`]): the core worker prepares the clips
//! ([`Library::graph_start`]), each helper makes the same pass from the job's bytes
//! ([`DistanceWorker`]) and answers batches with result bytes, the core worker runs its own
//! share, feeds the rest in and finishes ([`Library::graph_finish`]). The analysis is the one
//! a single call makes, to the bit, however many workers ran it.
//!
//! Ownership: a `GraphJob` belongs to the JavaScript that started it and is consumed by
//! `graph_finish` (or dropped with `free()`); it owns copies of its clips at the working
//! rate, so clips removed meanwhile do not change it (the page's queue runs one request at a
//! time, so nothing is removed meanwhile there; a skeleton removed meanwhile is refused at
//! `graph_finish`, in words).

use crate::{js_err, JsObserver, Library};
use walkreach::footskate::{CleanParams, FootCleanup};
use walkreach::graph::{self, BatchResult, DistancePass, GraphParams, Observer, Prepared};
use wasm_bindgen::prelude::*;

/// A graph build whose distance pass runs a batch at a time, anywhere (see the module docs).
#[wasm_bindgen]
pub struct GraphJob {
    prepared: Prepared,
    results: Vec<BatchResult>,
    build: BuildOf,
    /// When the pass began (performance.now()), for its wall time.
    pass_start: f64,
}

/// What a build is of: its clips (library ids), their skeleton and the options asked for.
struct BuildOf {
    clip_ids: Vec<u32>,
    skeleton: usize,
    params: GraphParams,
    auto: bool,
}

/// A helper's side: the distance pass made again from a job's bytes.
#[wasm_bindgen]
pub struct DistanceWorker {
    pass: DistancePass,
}

#[wasm_bindgen]
impl DistanceWorker {
    /// From [`GraphJob::pass_bytes`].
    #[wasm_bindgen(constructor)]
    pub fn new(bytes: &[u8]) -> Result<DistanceWorker, JsError> {
        Ok(DistanceWorker {
            pass: DistancePass::from_bytes(bytes).map_err(js_err)?,
        })
    }

    /// Batch `b` of the pass: its result as bytes for [`GraphJob::feed`].
    pub fn run(&self, b: usize) -> Result<Vec<u8>, JsError> {
        if b >= self.pass.batches() {
            return Err(crate::js_msg(&format!(
                "the distance pass has no batch {b}"
            )));
        }
        let mut obs = JsObserver::new(None);
        self.pass.run_batch(b, &mut obs).to_bytes().map_err(js_err)
    }
}

#[wasm_bindgen]
impl GraphJob {
    /// Batches of the distance pass.
    pub fn batches(&self) -> usize {
        self.prepared.pass().batches()
    }

    /// Entries of D in batch `b` (to report progress in proportion to work; 0 past the last).
    pub fn batch_entries(&self, b: usize) -> usize {
        if b < self.batches() {
            self.prepared.pass().batch_entries(b)
        } else {
            0
        }
    }

    /// The pass for a helper ([`DistanceWorker::new`]): the clips' joint positions at the
    /// working rate and the pass's settings.
    pub fn pass_bytes(&self) -> Result<Vec<u8>, JsError> {
        self.prepared.pass_bytes().map_err(js_err)
    }

    /// Runs batch `b` here and keeps its result.
    pub fn run_batch(&mut self, b: usize) -> Result<(), JsError> {
        if b >= self.batches() {
            return Err(crate::js_msg(&format!(
                "the distance pass has no batch {b}"
            )));
        }
        let mut obs = JsObserver::new(None);
        let r = self.prepared.pass().run_batch(b, &mut obs);
        self.results.push(r);
        Ok(())
    }

    /// Keeps a batch's result from a helper ([`DistanceWorker::run`]).
    pub fn feed(&mut self, bytes: &[u8]) -> Result<(), JsError> {
        let r = BatchResult::from_bytes(bytes).map_err(js_err)?;
        self.results.push(r);
        Ok(())
    }

    /// Whether batch `b` has its result here.
    pub fn has(&self, b: usize) -> bool {
        self.results.iter().any(|r| r.batch() == b)
    }

    /// Adds a note to the build's report (how it went, in words).
    pub fn note(&mut self, text: String) {
        self.prepared.note(text);
    }
}

#[wasm_bindgen]
impl Library {
    /// Builds the motion graph over `clip_ids` (one skeleton) in this worker. `params_json`:
    /// `{"fps": 30, "window": 10, "threshold_cm": 5, "weights": [..] | null, "auto_threshold":
    /// false}` (all optional; with `auto_threshold`, a threshold that keeps under a fifth of the
    /// frames is replaced by the smallest that keeps half: see `graph::ThresholdChoice`).
    /// `progress(stage, fraction)` is called during the build. Returns [`Library::graph_json`].
    pub fn build_graph(
        &mut self,
        clip_ids: Vec<u32>,
        params_json: &str,
        progress: Option<js_sys::Function>,
    ) -> Result<String, JsError> {
        let job = self.graph_start(clip_ids, params_json, progress.clone())?;
        let mut obs = JsObserver::new(progress.as_ref());
        let analysis = job.prepared.run(&mut obs);
        self.install(job.build, analysis, &mut obs)
    }

    /// A build whose distance pass runs a batch at a time ([`GraphJob`]): the clips checked,
    /// resampled and through FK (`progress` as for [`Library::build_graph`]).
    pub fn graph_start(
        &self,
        clip_ids: Vec<u32>,
        params_json: &str,
        progress: Option<js_sys::Function>,
    ) -> Result<GraphJob, JsError> {
        let o =
            walkreach::info::GraphOptions::from_json(params_json).map_err(|e| crate::js_msg(&e))?;
        let params = o.params();
        let mut clips = Vec::new();
        for &id in &clip_ids {
            let c = self.clip(id)?;
            clips.push((self.skeleton_at(c.skeleton), &c.motion));
        }
        let skeleton = clip_ids
            .first()
            .map(|&id| self.clip(id).map(|c| c.skeleton))
            .transpose()?
            .unwrap_or(0);
        let mut obs = JsObserver::new(progress.as_ref());
        let prepared = Prepared::new(&clips, &params, &mut obs).map_err(js_err)?;
        let pass_start = obs.now_ms();
        Ok(GraphJob {
            prepared,
            results: Vec::new(),
            build: BuildOf {
                clip_ids,
                skeleton,
                params,
                auto: o.auto_threshold.unwrap_or(false),
            },
            pass_start,
        })
    }

    /// Finishes a [`GraphJob`] once every batch has its result (refused, in words, if one
    /// is missing): the minima merged, the graph made as [`Library::build_graph`] makes it.
    /// Returns [`Library::graph_json`].
    pub fn graph_finish(
        &mut self,
        job: GraphJob,
        progress: Option<js_sys::Function>,
    ) -> Result<String, JsError> {
        let mut obs = JsObserver::new(progress.as_ref());
        let wall = obs.now_ms() - job.pass_start;
        if self
            .skeletons
            .get(job.build.skeleton)
            .is_none_or(Option::is_none)
        {
            return Err(crate::js_msg(
                "the clips' skeleton was removed while their graph was being built",
            ));
        }
        let analysis = job
            .prepared
            .finish(job.results, wall, &mut obs)
            .map_err(js_err)?;
        self.install(job.build, analysis, &mut obs)
    }
}

impl Library {
    /// Makes the analysis the current build: the threshold chosen where asked, the graph, the
    /// feet's cleanup. Returns [`Library::graph_json`].
    fn install(
        &mut self,
        build: BuildOf,
        mut analysis: graph::Analysis,
        obs: &mut JsObserver,
    ) -> Result<String, JsError> {
        let BuildOf {
            clip_ids,
            skeleton,
            params: mut p,
            auto,
        } = build;
        // Where the threshold asked for keeps too little, the smallest that keeps half.
        let mut threshold_note = None;
        if auto {
            let choice = analysis.choose_threshold(p.threshold_cm);
            if choice.changed() {
                threshold_note = Some(choice.to_string());
                if choice.has_graph() {
                    p.threshold_cm = choice.threshold_cm;
                    analysis.params.threshold_cm = choice.threshold_cm;
                }
            }
        }
        let (graph, graph_error) = match analysis.graph(p.threshold_cm, obs) {
            Ok(g) => (Some(g), None),
            Err(e) => (None, Some(e.to_string())),
        };
        self.generation += 1;
        let feet = FootCleanup::new(
            self.skeleton_at(skeleton),
            &analysis,
            CleanParams::default(),
        )
        .map_err(|e| e.to_string());
        self.built = Some(crate::Built {
            clip_ids,
            skeleton,
            analysis,
            graph,
            graph_error,
            threshold_note,
            walk: None,
            feet,
            search: None,
        });
        self.graph_json()
    }
}
