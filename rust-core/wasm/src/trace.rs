//! The search's step-through (issue 13 §3): a plain walk planned with its search recorded
//! (`walkreach::plan::trace`), kept here with the graph it was searched on, and read a page at a
//! time so that a large search crosses to the page in pieces.
//!
//! Ownership: the trace belongs to the library's search graph; a new graph, threshold or trace
//! replaces it, and a page asked of a trace that is gone is refused in words.

use crate::{js_err, walk_request, JsObserver, Library};
use walkreach::plan::trace::{walk_records, HorizonTrace, SearchTrace, EVENT};
use walkreach::plan::{self, PlanGraph};
use wasm_bindgen::prelude::*;

/// Walks a horizon records when the options name no cap.
const DEFAULT_WALKS: u32 = 200_000;

/// [`Library::trace_walks`]: a page of walks, each table taken once.
#[wasm_bindgen]
pub struct TraceWalksOut {
    records: Vec<f64>,
    points: Vec<f32>,
}

#[wasm_bindgen]
impl TraceWalksOut {
    pub fn take_records(&mut self) -> Vec<f64> {
        std::mem::take(&mut self.records)
    }
    pub fn take_points(&mut self) -> Vec<f32> {
        std::mem::take(&mut self.points)
    }
}

#[wasm_bindgen]
impl Library {
    /// Plans a plain walk along `points` (as [`Library::plan_walk`]) with its search recorded,
    /// each horizon up to the options' `trace_walks` walks (default 200,000), and keeps the
    /// record for [`Library::trace_events`] and [`Library::trace_walks`]. The walk is the one
    /// `plan_walk` plans (recording changes nothing the search does). Returns the record's
    /// summary (`TraceSummary` as JSON). The motion is not made: the walk shown stays.
    pub fn trace_search(
        &mut self,
        points: Vec<f64>,
        params_json: &str,
        progress: Option<js_sys::Function>,
    ) -> Result<String, JsError> {
        let (o, floor) = walk_request(&points, params_json)?;
        let b = self.built.as_mut().ok_or_else(crate::no_graph)?;
        b.motion_graph()?;
        let mut p = o.params(b.analysis.params.fps);
        if p.trace_walks == 0 {
            p.trace_walks = DEFAULT_WALKS;
        }
        // One thread: the record then holds no work done in vain beside another's.
        p.threads = 1;
        let mut obs = JsObserver::new(progress.as_ref());
        b.make_search(&mut obs);
        let skeleton = crate::skeleton_in(&self.skeletons, b.skeleton);
        let (an, mg, sg) = b.search_parts();
        let plan = match (&o.reach, floor) {
            (Some(reach), floor) => {
                // The manipulation planner's search: the walk it kept (toward a placement where
                // FABRIK converges; where none did, the walk on past the target).
                use walkreach::reach::plan_reach;
                let (rp, target) = (reach.params(p, o.plant_feet()), reach.target());
                let (g, tables) = (&sg.graph, &sg.reach);
                plan_reach(
                    skeleton,
                    an,
                    mg,
                    g,
                    tables,
                    target,
                    floor.as_ref(),
                    &rp,
                    &mut obs,
                )
                .map_err(js_err)?
                .walk
            }
            (None, Some(floor)) => {
                plan::plan_with(&sg.graph, &sg.reach, &floor, &p, None, &mut obs).map_err(js_err)?
            }
            // (FloorPath::new refuses an empty path before this.)
            (None, None) => {
                return Err(crate::js_msg("the path is empty: draw a path on the floor"))
            }
        };
        let trace = plan.trace.expect("a trace was asked for");
        let summary = trace.summary(&plan.edges, &plan.stats);
        b.search.as_mut().expect("made by make_search").trace = Some(*trace);
        serde_json::to_string(&summary).map_err(js_err)
    }

    /// Events `from .. from + count` of horizon `horizon` of the last record, [`EVENT`] numbers
    /// each (`walkreach::plan::trace::Event::record`); fewer at the log's end.
    pub fn trace_events(
        &self,
        horizon: usize,
        from: usize,
        count: usize,
    ) -> Result<Vec<f64>, JsError> {
        let (_, h) = self.traced(horizon)?;
        let events = &h.log.events;
        let range = from.min(events.len())..from.saturating_add(count).min(events.len());
        let mut out = Vec::with_capacity(range.len() * EVENT);
        for e in &events[range] {
            out.extend(e.record());
        }
        Ok(out)
    }

    /// Walks `from .. from + count` of horizon `horizon` of the last record, with their last
    /// edge's root track on the floor simplified to within `tolerance_m` metres (0 to 1), as
    /// `walkreach::plan::trace::walk_records` gives them; fewer at the log's end.
    pub fn trace_walks(
        &self,
        horizon: usize,
        from: usize,
        count: usize,
        tolerance_m: f64,
    ) -> Result<TraceWalksOut, JsError> {
        if !(0.0..=1.0).contains(&tolerance_m) {
            return Err(crate::js_msg(&format!(
                "tolerance_m is {tolerance_m}: a walk's track is drawn to within 0 to 1 m"
            )));
        }
        let (g, h) = self.traced(horizon)?;
        let n = h.log.walks.len();
        let range = from.min(n)..from.saturating_add(count).min(n);
        let (records, points) = walk_records(g, &h.log, range, tolerance_m);
        Ok(TraceWalksOut { records, points })
    }
}

impl Library {
    /// The last record's graph and horizon `horizon`, or why there is none.
    fn traced(&self, horizon: usize) -> Result<(&PlanGraph, &HorizonTrace), JsError> {
        let sg = self
            .built
            .as_ref()
            .and_then(|b| b.search.as_ref())
            .filter(|sg| sg.trace.is_some())
            .ok_or_else(|| {
                crate::js_msg(
                    "no recorded search on this graph: record one first (Step through the search)",
                )
            })?;
        let trace: &SearchTrace = sg.trace.as_ref().expect("filtered");
        let h = trace.horizons.get(horizon).ok_or_else(|| {
            crate::js_msg(&format!(
                "the recorded search has {} horizons, not a horizon {horizon}",
                trace.horizons.len()
            ))
        })?;
        Ok((&sg.graph, h))
    }
}
