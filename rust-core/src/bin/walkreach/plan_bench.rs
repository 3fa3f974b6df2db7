//! `walkreach plan-bench`: the planner benchmark. Plans named paths (the README's) and the
//! seeded random suite on one graph, with the default search on one thread (median of `runs`
//! timed runs), exact branch and bound beside it, and the default search on `--threads`
//! threads if that is not 1; writes one JSON report that `tools/plan_bench.py` turns into the
//! README's tables.

use super::{
    load_graph, median, read_path, ClipArgs, Clock, Failure, GraphArgs, Machine, PlanArgs,
};
use serde::Serialize;
use std::path::PathBuf;
use walkreach::graph::Observer;
use walkreach::plan::{self, suite, FloorPath, Plan, PlanParams, Reach};

/// Options of `plan-bench`.
#[derive(clap::Args)]
pub struct PlanBenchArgs {
    /// Named paths to plan (`{"points": …}` files, e.g. tools/paths/*.json).
    #[arg(long = "path")]
    paths: Vec<PathBuf>,
    /// Random drawn-like paths of plan::suite to plan as well (seeds from 1).
    #[arg(long, default_value_t = 50)]
    suite: usize,
    /// Timed runs of the default search per named path (the median is reported).
    #[arg(long, default_value_t = 5)]
    runs: usize,
    /// Timed runs per random path.
    #[arg(long, default_value_t = 1)]
    suite_runs: usize,
    /// Cap on exact search per path (ms): past it the exact walk is the best found so far.
    #[arg(long, default_value_t = 20_000.0)]
    exact_ms: f64,
    /// Where to write the JSON report.
    #[arg(long)]
    out: PathBuf,
}

#[derive(Serialize)]
struct Report {
    machine: Machine,
    graph: GraphInfo,
    params: PlanParams,
    paths: Vec<PathReport>,
}

#[derive(Serialize)]
struct GraphInfo {
    clips: usize,
    frames: usize,
    nodes: usize,
    edges: usize,
    starts: usize,
    graph_ms: f64,
    tables_ms: f64,
    tables_mb: f64,
}

#[derive(Serialize)]
struct PathReport {
    name: String,
    /// The suite's kind, or "named".
    kind: String,
    length_m: f64,
    default: Run,
    exact: Run,
    /// The default search on several threads (same walk), if asked.
    threads: Option<Run>,
}

#[derive(Serialize)]
struct Run {
    f: f64,
    mean_cm: f64,
    max_cm: f64,
    end_mean_cm: f64,
    end_max_cm: f64,
    walk_s: f64,
    /// Median over the timed runs.
    ms: f64,
    expanded: u64,
    cut: u64,
    threads: usize,
    /// What the search promised (with the horizons stopped at the task cap).
    guarantee: plan::Guarantee,
    /// How much the walk's feet skate (walkreach::quality), if the skeleton has feet: as
    /// played (held unless --raw-feet), and as the graph plays it.
    skate: Option<walkreach::quality::Skate>,
    raw_skate: Option<walkreach::quality::Skate>,
    notes: Vec<String>,
    /// The notes but the one that says the walk could not arrive ([`plan::NO_STAND`]): what
    /// says the search fell short (caps).
    search_notes: Vec<String>,
    /// How the walk's motion ends.
    ending: plan::Ending,
    /// Edges, for comparing walks across runs.
    edges: Vec<usize>,
}

impl Run {
    fn of(p: &Plan, ms: f64, fps: f64, feet: &plan::Synthesized) -> Run {
        Run {
            skate: feet.skate,
            raw_skate: feet.raw_skate,
            f: p.f,
            mean_cm: p.mean_deviation_cm,
            max_cm: p.max_deviation_cm,
            end_mean_cm: p.end_mean_deviation_cm,
            end_max_cm: p.end_max_deviation_cm,
            walk_s: p.frames as f64 / fps,
            ms,
            expanded: p.stats.expanded,
            cut: p.stats.cut,
            threads: p.stats.threads,
            guarantee: p.stats.guarantee,
            notes: p.notes.clone(),
            search_notes: p
                .notes
                .iter()
                .filter(|n| n.as_str() != plan::NO_STAND)
                .cloned()
                .collect(),
            ending: feet.ending,
            edges: p.edges.clone(),
        }
    }
}

pub fn run(
    clips: &ClipArgs,
    g: &GraphArgs,
    search: &PlanArgs,
    b: &PlanBenchArgs,
) -> Result<std::process::ExitCode, Failure> {
    let mut clock = Clock(std::time::Instant::now());
    let (s, an, mg) = load_graph(clips, g, &mut clock)?;
    let graph_ms = clock.now_ms();
    let pg = search.graph(&an, &mg);
    let held = crate::feet::cleanup(&s, &an, search.raw_feet);
    let many = search.params(g.params().fps, plan::DEFAULT_HORIZON_S);
    let params = PlanParams {
        threads: 1,
        ..many.clone()
    };
    let t0 = clock.now_ms();
    let reach = Reach::new(&pg, params.horizon_frames());
    let tables_ms = clock.now_ms() - t0;
    // (name, kind, points)
    type Named = (String, String, Vec<(f64, f64)>);
    let mut named: Vec<Named> = Vec::new();
    for p in &b.paths {
        let stem = p
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        named.push((stem, "named".into(), read_path(p)?));
    }
    for sp in suite::suite(b.suite, 1) {
        named.push((sp.name, sp.kind.name().into(), sp.points));
    }
    let fps = params.fps;
    let mut out = Vec::new();
    for (name, kind, points) in named {
        let path = FloorPath::new(&points).map_err(|e| Failure(format!("{name}: {e}")))?;
        let mut plan_timed = |p: &PlanParams, runs: usize| -> Result<Run, Failure> {
            let mut times = Vec::new();
            let mut first: Option<Plan> = None;
            for _ in 0..runs.max(1) {
                let r = plan::plan_with(&pg, &reach, &path, p, None, &mut clock)?;
                times.push(r.stats.ms);
                first.get_or_insert(r);
            }
            let r = first.expect("one run at least");
            let feet = crate::feet::walk(&s, &an, &mg, &pg, &r, held.as_ref());
            Ok(Run::of(&r, median(times), fps, &feet))
        };
        let runs = if kind == "named" {
            b.runs
        } else {
            b.suite_runs
        };
        let default = plan_timed(&params, runs)?;
        let exact = plan_timed(
            &PlanParams {
                max_ms: b.exact_ms,
                max_expansions: u64::MAX,
                ..params.clone().exact()
            },
            1,
        )?;
        let threads = if many.threads == 1 {
            None
        } else {
            Some(plan_timed(&many, runs)?)
        };
        eprintln!(
            "{name}: default {:.1}/{:.1} cm in {:.0} ms ({:.0}× real time), exact {:.1}/{:.1} cm in \
             {:.0} ms{}",
            default.mean_cm,
            default.max_cm,
            default.ms,
            default.walk_s * 1000.0 / default.ms.max(1e-3),
            exact.mean_cm,
            exact.max_cm,
            exact.ms,
            threads
                .as_ref()
                .map(|t| format!(", {} threads {:.0} ms", t.threads, t.ms))
                .unwrap_or_default()
        );
        out.push(PathReport {
            name,
            kind,
            length_m: path.length(),
            default,
            exact,
            threads,
        });
    }
    let report = Report {
        machine: Machine::here(),
        graph: GraphInfo {
            clips: an.clips.len(),
            frames: an.clips.iter().map(|c| c.local.frames).sum(),
            nodes: pg.out.len(),
            edges: pg.edges.len(),
            starts: pg.starts.len(),
            graph_ms,
            tables_ms,
            tables_mb: reach.bytes() as f64 / 1e6,
        },
        params,
        paths: out,
    };
    let text = serde_json::to_string_pretty(&report)?;
    std::fs::write(&b.out, text)
        .map_err(|e| Failure(format!("{}: cannot write: {e}", b.out.display())))?;
    eprintln!("wrote {}", b.out.display());
    Ok(std::process::ExitCode::SUCCESS)
}
