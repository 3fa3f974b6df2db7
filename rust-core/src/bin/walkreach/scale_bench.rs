//! `walkreach scale-bench`: how the graph build's cost grows with the library (issue 12 §5).
//! A seeded long library (`synth --minutes`) is cut to each size in turn (whole clips, the
//! last one shortened) and built with the default options; each row is the median of `runs`
//! builds, with the process's peak resident memory so far (rows run from small to large, so
//! it is the peak of the largest build yet).

use super::{median, Clock, Failure, Machine};
use std::process::ExitCode;
use walkreach::graph::{self, GraphParams, Observer};
use walkreach::{synth, Motion};

#[derive(clap::Args)]
pub struct ScaleBenchArgs {
    /// Library sizes in frames at 30 fps.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "1000,2000,4000,8000,12000,18000"
    )]
    frames: Vec<usize>,
    /// Builds per size (the median is reported).
    #[arg(long, default_value_t = 3)]
    runs: usize,
    /// Seed of the synthetic library.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    #[arg(long)]
    json: bool,
}

/// The first `frames` frames of the library's clips, in order.
fn cut(clips: &[Motion], frames: usize) -> Vec<Motion> {
    let mut out = Vec::new();
    let mut left = frames;
    for m in clips {
        if left == 0 {
            break;
        }
        let n = m.frames.min(left);
        let mut c = m.clone();
        c.frames = n;
        c.values.truncate(n * m.channels);
        out.push(c);
        left -= n;
    }
    out
}

/// Peak resident memory of this process so far (VmHWM), MiB.
fn peak_mib() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb / 1024.0)
}

pub fn run(a: &ScaleBenchArgs) -> Result<ExitCode, Failure> {
    let most = a.frames.iter().copied().max().unwrap_or(0);
    if most == 0 || most > 200_000 {
        return Err(Failure(format!(
            "--frames must be sizes from 1 to 200000 frames, not {:?}",
            a.frames
        )));
    }
    let lib = synth::long_library(most as f64 / synth::LONG_FPS + 14.0, a.seed);
    let motions: Vec<Motion> = lib.clips.iter().map(|c| c.motion.clone()).collect();
    let p = GraphParams::default();
    let Machine { cpu, cores } = Machine::here();
    let mut rows = Vec::new();
    let mut sizes = a.frames.clone();
    sizes.sort_unstable();
    for &frames in &sizes {
        let ms = cut(&motions, frames);
        let clips: Vec<_> = ms.iter().map(|m| (&lib.skeleton, m)).collect();
        let mut runs = Vec::new();
        for _ in 0..a.runs.max(1) {
            let mut clock = Clock(std::time::Instant::now());
            let an = graph::analyse(&clips, &p, &mut clock)?;
            let mg = an.graph(p.threshold_cm, &mut clock)?;
            let t = an.timings.with_graph(&mg.timings);
            runs.push((clock.now_ms(), t, an.minima.len(), mg.stats.transitions));
        }
        let total = median(runs.iter().map(|r| r.0).collect());
        let at = runs.iter().position(|r| r.0 == total).unwrap_or(0);
        let (_, t, minima, transitions) = runs[at];
        rows.push(Row {
            frames,
            clips: ms.len(),
            total_ms: total,
            distance_ms: t.distance,
            minima_ms: t.minima,
            blend_ms: t.blend,
            prune_ms: t.prune,
            minima,
            transitions,
            peak_mib: peak_mib(),
        });
    }
    if a.json {
        let report = Report {
            cpu: &cpu,
            cores,
            runs: a.runs,
            seed: a.seed,
            rows: &rows,
        };
        println!("{}", serde_json::to_string_pretty(&report)?);
        return Ok(ExitCode::SUCCESS);
    }
    println!("| frames (30 fps) | clips | build (median of {}) | distance | minima | blend + prune | minima found | transitions at 5 cm | peak memory |", a.runs);
    println!("|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    for r in &rows {
        println!(
            "| {} | {} | {:.0} ms | {:.0} ms | {:.0} ms | {:.0} ms | {} | {} | {} |",
            r.frames,
            r.clips,
            r.total_ms,
            r.distance_ms,
            r.minima_ms,
            r.blend_ms + r.prune_ms,
            r.minima,
            r.transitions,
            r.peak_mib.map_or("–".into(), |m| format!("{m:.0} MiB"))
        );
    }
    println!(
        "\nnative, {cpu}, {cores} cores, synthetic library seed {}",
        a.seed
    );
    Ok(ExitCode::SUCCESS)
}

/// One library size's build: the median run's times (ms), what it found, the peak memory.
#[derive(serde::Serialize)]
struct Row {
    frames: usize,
    clips: usize,
    total_ms: f64,
    distance_ms: f64,
    minima_ms: f64,
    blend_ms: f64,
    prune_ms: f64,
    minima: usize,
    transitions: usize,
    peak_mib: Option<f64>,
}

/// `scale-bench --json`.
#[derive(serde::Serialize)]
struct Report<'a> {
    cpu: &'a str,
    cores: usize,
    runs: usize,
    seed: u64,
    rows: &'a [Row],
}
