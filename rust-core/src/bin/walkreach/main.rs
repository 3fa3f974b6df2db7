//! `walkreach`: the shell's view of the core. People read stderr; machines read `--json` on stdout.

use clap::{CommandFactory, FromArgMatches, Subcommand};
use clips::{read, ClipArgs};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use walkreach::graph::{self, GraphParams, Observer};
use walkreach::{fk, library, synth, write_amc, write_asf, Motion, Skeleton};

/// `println!` that ends the program quietly when stdout is closed (`walkreach … --json | head`)
/// instead of panicking, and says so on any other write error.
macro_rules! println {
    () => {
        println!("")
    };
    ($($t:tt)*) => {{
        use std::io::Write as _;
        if let Err(e) = writeln!(std::io::stdout(), $($t)*) {
            if e.kind() == std::io::ErrorKind::BrokenPipe {
                std::process::exit(0);
            }
            eprintln!("error: cannot write to stdout: {e}");
            std::process::exit(1);
        }
    }};
}

// After the macro, so that every module's `println!` is it.
mod clips;
mod feet;
mod inspect;
mod plan_bench;
mod scale_bench;
mod scene;
mod skate;

#[derive(clap::Parser)]
#[command(
    name = "walkreach",
    version,
    about = "Motion-graph walking and FABRIK reaching for ASF/AMC motion capture"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Reports kind, bones, frames, duration and frame rate of each ASF/AMC file.
    ///
    /// An AMC is read against --asf, else the listed ASF of its subject (16_15.amc → 16.asf),
    /// else the only listed ASF.
    Inspect {
        files: Vec<PathBuf>,
        #[arg(long)]
        asf: Option<PathBuf>,
        /// Capture rate of the AMC files (not stored in them).
        #[arg(long, default_value_t = 120.0)]
        source_fps: f64,
        #[arg(long)]
        json: bool,
    },
    /// Forward kinematics to a NumPy .npy float32 array [frames, joints, 3] in metres (Y up).
    ///
    /// Joints: root first, then the ASF's bones in file order, each at its end point.
    Fk {
        /// One clip: --asf S --amc C, or --bvh C.
        #[command(flatten)]
        clips: ClipArgs,
        #[arg(long, default_value_t = 120.0)]
        source_fps: f64,
        /// Output rate: every n-th frame when it divides the source rate, else interpolated.
        #[arg(long)]
        fps: Option<f64>,
        #[arg(long)]
        out: PathBuf,
        /// Print the joint order (one name a line; JSON with --json).
        #[arg(long)]
        joints: bool,
        #[arg(long)]
        json: bool,
    },
    /// Kovar's windowed point-cloud distance between two clips, as RMS metres.
    ///
    /// Writes float32 [FA, FB] (frames at the working rate); NaN where a window does not fit.
    Distance {
        /// Exactly two clips: A (rows) then B (columns).
        #[command(flatten)]
        clips: ClipArgs,
        #[command(flatten)]
        graph: GraphArgs,
        #[arg(long)]
        out: PathBuf,
        #[arg(long)]
        json: bool,
    },
    /// Builds the motion graph and reports its size before and after pruning, with timings.
    Graph {
        #[command(flatten)]
        clips: ClipArgs,
        #[command(flatten)]
        graph: GraphArgs,
        #[arg(long)]
        json: bool,
    },
    /// Plans a walk along a floor path (`{"points": [[x, z], …]}` in metres) through the motion graph.
    Plan {
        #[command(flatten)]
        clips: ClipArgs,
        #[arg(long)]
        path: PathBuf,
        #[command(flatten)]
        graph: GraphArgs,
        #[command(flatten)]
        search: PlanArgs,
        /// Writes the walk on the same skeleton at the working rate: AMC, or BVH for a .bvh name
        /// (on --bvh clips: their hierarchy, channel orders and units).
        #[arg(long)]
        out: Option<PathBuf>,
        #[arg(long)]
        json: bool,
        /// Records the search and writes it as JSON: every horizon's walks and events, as the
        /// page's step-through shows them (docs/algorithms.md §10). The walk is the same.
        #[arg(long)]
        trace: Option<PathBuf>,
        /// Walks each horizon of --trace records at most (the rest is counted, not recorded).
        #[arg(long, default_value_t = 200_000)]
        trace_walks: u32,
    },
    /// Walks to a target (along --path, else straight toward it) and reaches it with FABRIK.
    Reach {
        #[command(flatten)]
        clips: ClipArgs,
        /// The target X,Y,Z in metres (Y up; the floor is Y = 0).
        #[arg(long, allow_hyphen_values = true)]
        target: String,
        /// A floor path to walk (as `plan --path`); without one, a direct approach.
        #[arg(long)]
        path: Option<PathBuf>,
        #[arg(long, value_enum, default_value_t = HandArg::Auto)]
        hand: HandArg,
        /// Ease the arm back after the hold.
        #[arg(long)]
        give_back: bool,
        #[command(flatten)]
        graph: GraphArgs,
        #[command(flatten)]
        search: PlanArgs,
        /// Writes the whole motion as AMC, or BVH for a .bvh name on --bvh clips (its last frames
        /// hold the hand at the target).
        #[arg(long)]
        out: Option<PathBuf>,
        #[arg(long)]
        json: bool,
    },
    /// Plans a scene's tasks (walk, reach, stand) in order into one motion (docs/scene-format.md).
    Scene(scene::SceneArgs),
    /// Times graph construction (fast and brute force) and prints a Markdown table row set.
    Bench {
        #[command(flatten)]
        clips: ClipArgs,
        #[command(flatten)]
        graph: GraphArgs,
        /// Repetitions (the median is reported).
        #[arg(long, default_value_t = 9)]
        runs: usize,
        #[arg(long)]
        json: bool,
    },
    /// The planner benchmark: named paths and the random suite, the default search (timed)
    /// beside exact branch and bound and several threads; a JSON report (tools/plan_bench.py).
    PlanBench {
        #[command(flatten)]
        clips: ClipArgs,
        #[command(flatten)]
        graph: GraphArgs,
        #[command(flatten)]
        search: PlanArgs,
        #[command(flatten)]
        bench: plan_bench::PlanBenchArgs,
    },
    /// How the graph build's time and memory grow with the library: a synthetic library of
    /// many minutes cut to each size (a Markdown table, or --json).
    ScaleBench(scale_bench::ScaleBenchArgs),
    /// How much each clip's feet skate: the weighted contact speed (Zhang et al. 2018) and the
    /// share of frames in which a planted foot slides.
    Skate(skate::SkateArgs),
    /// Writes the default clip library (skeleton, AMC clips, manifest.json, README.md). Deterministic.
    Synth {
        #[arg(long)]
        out: PathBuf,
        #[arg(long)]
        json: bool,
        /// Instead of the default library, about this many minutes of seeded walking at 30 fps
        /// (straight walks, veers and turns in clips of 8–14 s), for scale tests and benchmarks.
        #[arg(long)]
        minutes: Option<f64>,
        /// The seed of `--minutes`.
        #[arg(long, default_value_t = 1, requires = "minutes")]
        seed: u64,
    },
}

#[derive(clap::Args, Clone)]
struct GraphArgs {
    /// Capture rate of the AMC files.
    #[arg(long, default_value_t = 120.0)]
    source_fps: f64,
    /// Working rate: clips are resampled as `fk --fps` does.
    #[arg(long, default_value_t = 30.0)]
    fps: f64,
    /// Window k in frames at the working rate (default: a third of a second).
    #[arg(long)]
    window: Option<usize>,
    /// Transition threshold, RMS cm, or `auto`: the default where it keeps a fifth of the
    /// frames or more, else the smallest that keeps half (the choice is printed).
    #[arg(long, visible_alias = "threshold", default_value = "5", value_parser = parse_threshold)]
    threshold_cm: Threshold,
    /// Use the brute-force O(N²·k·J) distance (the test oracle).
    #[arg(long)]
    naive: bool,
    /// One weight per joint (none: all 1); not an option of the shell, but a scene file's
    /// graph settings may give them (`walkreach scene`).
    #[arg(skip)]
    weights: Option<Vec<f64>>,
}

/// `--threshold-cm`: a number of cm, or chosen from the clips.
#[derive(Debug, Clone, Copy)]
enum Threshold {
    Auto,
    Cm(f64),
    /// `auto` from this threshold rather than the default (a scene file's settings ask it).
    AutoFrom(f64),
}

fn parse_threshold(s: &str) -> Result<Threshold, String> {
    if s.eq_ignore_ascii_case("auto") {
        return Ok(Threshold::Auto);
    }
    s.parse::<f64>()
        .map(Threshold::Cm)
        .map_err(|_| format!("'{s}' is neither a number of cm nor 'auto'"))
}

/// Options of the locomotion search.
#[derive(clap::Args, Debug, Clone)]
struct PlanArgs {
    /// How far each search looks ahead (s) [default: 3 for plan and bench, 2 for reach].
    #[arg(long)]
    horizon_s: Option<f64>,
    /// How much of each search's best walk is kept (s).
    #[arg(long, default_value_t = 1.0)]
    commit_s: f64,
    /// Cap on expansions over the whole plan.
    #[arg(long, default_value_t = 2_000_000)]
    max_expansions: u64,
    /// Pace floor (m/s): the path point a frame is compared with moves at least this fast,
    /// so standing still costs (0: the paper's eq. 2 alone).
    #[arg(long, default_value_t = 0.5)]
    min_speed: f64,
    /// Search a thinned graph: between two clips, only transitions at least this many frames
    /// apart (0: every transition of the pruned graph).
    #[arg(long, default_value_t = 0)]
    thin_gap: usize,
    /// After a transition, play at least this many frames of the target clip (0: none).
    #[arg(long, default_value_t = 0)]
    dwell: usize,
    /// Exact branch and bound: each horizon's best walk (the default settles for one within
    /// the tolerance, much faster).
    #[arg(long, conflicts_with_all = ["tolerance_cm", "tolerance_share"])]
    exact: bool,
    /// How much worse than each horizon's best walk the search may settle for (cm of mean
    /// deviation over the horizon).
    #[arg(long, default_value_t = walkreach::plan::DEFAULT_TOLERANCE_CM)]
    tolerance_cm: f64,
    /// … or this share of the horizon's best f, whichever is larger (0.05: 5 %).
    #[arg(long, default_value_t = walkreach::plan::DEFAULT_TOLERANCE_SHARE)]
    tolerance_share: f64,
    /// Threads the search runs on (0: every core). The walk is the same for any number.
    #[arg(long, default_value_t = 1)]
    threads: usize,
    /// A task of a horizon stops after this many expansions and ends its horizon, whose
    /// weaker guarantee is printed (0: no cap; --exact has none).
    #[arg(long, default_value_t = walkreach::plan::DEFAULT_TASK_CAP)]
    task_cap: u64,
    /// Play the walk as the motion graph does, its feet not held where they land (no
    /// footskate cleanup).
    #[arg(long)]
    raw_feet: bool,
    /// End where the walk's arc length reaches the path's, not standing at its end (the
    /// default where the library can stand).
    #[arg(long)]
    no_arrive: bool,
}

impl PlanArgs {
    /// The search's options; `horizon_s`: the command's own default horizon.
    fn params(&self, fps: f64, horizon_s: f64) -> walkreach::plan::PlanParams {
        let p = walkreach::plan::PlanParams {
            fps,
            horizon_s: self.horizon_s.unwrap_or(horizon_s),
            commit_s: self.commit_s,
            max_expansions: self.max_expansions,
            min_speed: self.min_speed,
            tolerance_cm: self.tolerance_cm,
            tolerance_share: self.tolerance_share,
            threads: self.threads,
            task_cap: self.task_cap,
            arrive: !self.no_arrive,
            ..walkreach::plan::PlanParams::default()
        };
        if self.exact {
            p.exact()
        } else {
            p
        }
    }

    /// The search's view of the graph, thinned as asked.
    fn graph(&self, an: &graph::Analysis, mg: &graph::MotionGraph) -> walkreach::plan::PlanGraph {
        walkreach::plan::PlanGraph::thinned(an, mg, self.thin_gap, self.dwell)
    }
}

impl GraphArgs {
    fn params(&self) -> GraphParams {
        GraphParams {
            fps: self.fps,
            window: self
                .window
                .unwrap_or_else(|| ((self.fps / 3.0).round() as usize).max(2)),
            threshold_cm: match self.threshold_cm {
                Threshold::Cm(t) | Threshold::AutoFrom(t) => t,
                Threshold::Auto => graph::DEFAULT_THRESHOLD_CM,
            },
            naive: self.naive,
            weights: self.weights.clone(),
            ..GraphParams::default()
        }
    }
}

/// Wall-clock observer for the shell.
struct Clock(std::time::Instant);
impl Observer for Clock {
    fn now_ms(&mut self) -> f64 {
        self.0.elapsed().as_secs_f64() * 1000.0
    }
}

/// Loads the clips and analyses them (distances, minima) with `g`'s options, timed by `clock`.
fn load_analysis(
    clips: &ClipArgs,
    g: &GraphArgs,
    clock: &mut Clock,
) -> Result<(Skeleton, graph::Analysis), Failure> {
    let (s, ms) = clips.load(g.source_fps)?;
    let pairs: Vec<(&Skeleton, &Motion)> = ms.iter().map(|m| (&s, m)).collect();
    let an = graph::analyse(&pairs, &g.params(), clock)?;
    Ok((s, an))
}

/// Loads the clips and builds their motion graph with `g`'s options, timed by `clock`.
fn load_graph(
    clips: &ClipArgs,
    g: &GraphArgs,
    clock: &mut Clock,
) -> Result<(Skeleton, graph::Analysis, graph::MotionGraph), Failure> {
    let (s, an) = load_analysis(clips, g, clock)?;
    let (mg, _) = graph_at(&an, g, clock)?;
    Ok((s, an, mg))
}

/// The graph at `g`'s threshold; for `auto`, at the one chosen, which is said on stderr.
fn graph_at(
    an: &graph::Analysis,
    g: &GraphArgs,
    clock: &mut Clock,
) -> Result<(graph::MotionGraph, Option<graph::ThresholdChoice>), Failure> {
    match g.threshold_cm {
        Threshold::Cm(t) => Ok((an.graph(t, clock)?, None)),
        Threshold::Auto | Threshold::AutoFrom(_) => {
            let asked = match g.threshold_cm {
                Threshold::AutoFrom(t) => t,
                _ => graph::DEFAULT_THRESHOLD_CM,
            };
            let choice = an.choose_threshold(asked);
            if !choice.has_graph() {
                return Err(Failure(format!("no graph: {choice}")));
            }
            eprintln!("threshold: {choice}");
            Ok((an.graph(choice.threshold_cm, clock)?, Some(choice)))
        }
    }
}

#[derive(clap::ValueEnum, Debug, Clone, Copy)]
enum HandArg {
    Left,
    Right,
    Auto,
}

struct ReachArgs<'a> {
    clips: &'a ClipArgs,
    target: &'a str,
    path: Option<&'a Path>,
    hand: HandArg,
    give_back: bool,
    g: &'a GraphArgs,
    search: &'a PlanArgs,
    out: Option<&'a Path>,
    json: bool,
}

fn parse_target(t: &str) -> Result<glam::DVec3, Failure> {
    let v: Vec<f64> = t
        .split(',')
        .map(|x| x.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|e| Failure(format!("--target {t}: expected X,Y,Z in metres ({e})")))?;
    if v.len() != 3 {
        return Err(Failure(format!(
            "--target {t}: expected three numbers X,Y,Z, got {}",
            v.len()
        )));
    }
    Ok(glam::DVec3::new(v[0], v[1], v[2]))
}

fn reach_cmd(a: ReachArgs) -> Result<ExitCode, Failure> {
    use walkreach::reach;
    let target = parse_target(a.target)?;
    let floor = a.path.map(read_floor_path).transpose()?;
    let gp = a.g.params();
    let mut clock = Clock(std::time::Instant::now());
    let (s, an, mg) = load_graph(a.clips, a.g, &mut clock)?;
    let t_graph = clock.now_ms();
    let params = reach::ReachParams {
        plan: a.search.params(gp.fps, reach::REACH_HORIZON_S),
        hand: match a.hand {
            HandArg::Left => reach::Hand::Left,
            HandArg::Right => reach::Hand::Right,
            HandArg::Auto => reach::Hand::Auto,
        },
        give_back: a.give_back,
        plant_feet: !a.search.raw_feet,
        ..reach::ReachParams::default()
    };
    let pg = a.search.graph(&an, &mg);
    let tables = walkreach::plan::Reach::new(&pg, params.plan.horizon_frames());
    let t_tables = clock.now_ms() - t_graph;
    let r = reach::plan_reach(
        &s,
        &an,
        &mg,
        &pg,
        &tables,
        target,
        floor.as_ref(),
        &params,
        &mut clock,
    )?;
    if let Some(out) = a.out {
        let name = out
            .file_stem()
            .map(|x| x.to_string_lossy().into_owned())
            .unwrap_or_default();
        let m = fk::to_motion(&s, &r.motion, &name);
        a.clips.write_motion(&s, &m, out)?;
    }
    let reached = r.result == reach::ReachResult::Reached;
    if a.json {
        let report = reach::report::ReachReport::new(&s, &an, &mg, &pg, &r, target, &params)?;
        let report = reach::report::ReachReport {
            walk: report.walk.with_timings(Some(t_graph), Some(t_tables)),
            ..report
        };
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        eprintln!("{}", r.message);
        eprintln!(
            "walk: {} frames to the placement, mean deviation {:.1} cm; {} FABRIK solves at \
             candidate placements; {} frames in all at {} fps",
            r.walk_frames, r.walk.mean_deviation_cm, r.tried, r.motion.frames, gp.fps
        );
        eprintln!(
            "ms: graph {:.1}, plan {:.1}, ik {:.2}",
            t_graph, r.walk.stats.ms, r.ik_ms
        );
        if let Some(out) = a.out {
            eprintln!("wrote {}", out.display());
        }
    }
    Ok(if reached {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(3)
    })
}

/// A failure worth one line on stderr.
pub struct Failure(pub String);

impl<E: std::fmt::Display> From<E> for Failure {
    fn from(e: E) -> Self {
        Failure(e.to_string())
    }
}

fn main() -> ExitCode {
    // As `Cli::parse()`, keeping the matches: `walkreach scene` asks which graph options were
    // given on the command line (a scene file's settings stand in for the others).
    let matches = Cli::command().get_matches();
    let cli = Cli::from_arg_matches(&matches)
        .map_err(|e| e.format(&mut Cli::command()))
        .unwrap_or_else(|e| e.exit());
    let result = match cli.command {
        Command::Inspect {
            files,
            asf,
            source_fps,
            json,
        } => inspect::inspect(&files, asf.as_deref(), source_fps, json),
        Command::Fk {
            clips,
            source_fps,
            fps,
            out,
            joints,
            json,
        } => fk_cmd(&clips, source_fps, fps, &out, joints, json),
        Command::Synth {
            out,
            json,
            minutes,
            seed,
        } => synth_cmd(&out, json, minutes.map(|m| (m, seed))),
        Command::Distance {
            clips,
            graph,
            out,
            json,
        } => distance_cmd(&clips, &graph, &out, json),
        Command::Graph { clips, graph, json } => graph_cmd(&clips, &graph, json),
        Command::Plan {
            clips,
            path,
            graph,
            search,
            out,
            json,
            trace,
            trace_walks,
        } => plan_cmd(
            &clips,
            &path,
            &graph,
            &search,
            out.as_deref(),
            json,
            trace.as_deref().map(|t| (t, trace_walks)),
        ),
        Command::Bench {
            clips,
            graph,
            runs,
            json,
        } => bench_cmd(&clips, &graph, runs, json),
        Command::PlanBench {
            clips,
            graph,
            search,
            bench,
        } => plan_bench::run(&clips, &graph, &search, &bench),
        Command::Skate(a) => skate::run(&a),
        Command::ScaleBench(a) => scale_bench::run(&a),
        Command::Scene(a) => {
            let m = matches
                .subcommand_matches("scene")
                .expect("the scene command's matches");
            let given =
                |id: &str| m.value_source(id) == Some(clap::parser::ValueSource::CommandLine);
            scene::run(
                &a,
                scene::Given {
                    fps: given("fps"),
                    window: given("window"),
                    threshold: given("threshold_cm"),
                },
            )
        }
        Command::Reach {
            clips,
            target,
            path,
            hand,
            give_back,
            graph,
            search,
            out,
            json,
        } => reach_cmd(ReachArgs {
            clips: &clips,
            target: &target,
            path: path.as_deref(),
            hand,
            give_back,
            g: &graph,
            search: &search,
            out: out.as_deref(),
            json,
        }),
    };
    match result {
        Ok(code) => code,
        Err(Failure(msg)) => {
            eprintln!("error: {msg}");
            ExitCode::FAILURE
        }
    }
}

fn fk_cmd(
    clips: &ClipArgs,
    source_fps: f64,
    fps: Option<f64>,
    out: &Path,
    joints: bool,
    json: bool,
) -> Result<ExitCode, Failure> {
    if clips.count() != 1 {
        return Err(Failure(format!(
            "fk writes one clip: give one --amc or one --bvh ({} given)",
            clips.count()
        )));
    }
    let (s, ms) = clips.load(source_fps)?;
    let m = &ms[0];
    let mut lp = fk::local_poses(&s, m);
    if let Some(f) = fps {
        check_fps(f, m.fps)?;
        lp = fk::resample(&lp, f);
    }
    let poses = fk::forward(&s, &lp);
    write_npy(
        out,
        &poses.position_buffer(),
        &[poses.frames as u64, poses.joints as u64, 3],
    )?;
    let names = s.joint_names();
    if json {
        /// What `fk --json` wrote.
        #[derive(serde::Serialize)]
        struct Written<'a> {
            out: String,
            frames: usize,
            joints: usize,
            fps: f64,
            #[serde(skip_serializing_if = "Option::is_none")]
            joint_names: Option<&'a [&'a str]>,
        }
        let v = Written {
            out: out.display().to_string(),
            frames: poses.frames,
            joints: poses.joints,
            fps: poses.fps,
            joint_names: joints.then_some(&names[..]),
        };
        println!("{}", serde_json::to_string_pretty(&v)?);
    } else {
        if joints {
            for n in &names {
                println!("{n}");
            }
        }
        eprintln!(
            "wrote {}: {} frames × {} joints × 3 (float32, metres) at {} fps",
            out.display(),
            poses.frames,
            poses.joints,
            poses.fps
        );
    }
    Ok(ExitCode::SUCCESS)
}

fn write_npy(out: &Path, data: &[f32], shape: &[u64]) -> Result<(), Failure> {
    use npyz::WriterBuilder;
    let file = std::fs::File::create(out)
        .map_err(|e| Failure(format!("{}: cannot write: {e}", out.display())))?;
    let mut w = npyz::WriteOptions::new()
        .default_dtype()
        .shape(shape)
        .writer(std::io::BufWriter::new(file))
        .begin_nd()?;
    w.extend(data.iter().copied())?;
    w.finish()?;
    Ok(())
}

fn synth_cmd(out: &Path, json: bool, long: Option<(f64, u64)>) -> Result<ExitCode, Failure> {
    let lib = match long {
        None => synth::default_library(),
        Some((minutes, _)) if !(minutes.is_finite() && minutes > 0.0 && minutes <= 120.0) => {
            return Err(Failure(format!(
                "--minutes must be above 0 and at most 120, not {minutes}"
            )))
        }
        Some((minutes, seed)) => synth::long_library(minutes * 60.0, seed),
    };
    std::fs::create_dir_all(out)
        .map_err(|e| Failure(format!("{}: cannot create: {e}", out.display())))?;
    let write = |name: &str, text: &str| -> Result<(), Failure> {
        let p = out.join(name);
        std::fs::write(&p, text).map_err(|e| Failure(format!("{}: cannot write: {e}", p.display())))
    };
    write(&lib.skeleton.file, &write_asf(&lib.skeleton))?;
    let mut clips = Vec::new();
    for c in &lib.clips {
        let file = format!("{}.amc", c.name);
        write(&file, &write_amc(&lib.skeleton, &c.motion))?;
        clips.push(library::ManifestClip {
            name: c.name.clone(),
            file,
            fps: c.motion.fps,
            frames: c.motion.frames,
            description: c.description.clone(),
        });
    }
    let total: f64 = lib.clips.iter().map(|c| c.motion.duration()).sum();
    let manifest = library::Manifest {
        skeleton: lib.skeleton.file.clone(),
        clips,
    };
    write(
        "manifest.json",
        &(serde_json::to_string_pretty(&manifest)? + "\n"),
    )?;
    write("README.md", &synth::library_readme(&lib))?;
    if json {
        println!("{}", serde_json::to_string_pretty(&manifest)?);
    } else {
        eprintln!(
            "wrote {} clips ({total:.1} s of motion) and {} to {}",
            manifest.clips.len(),
            manifest.skeleton,
            out.display()
        );
    }
    Ok(ExitCode::SUCCESS)
}

fn distance_cmd(
    clips: &ClipArgs,
    g: &GraphArgs,
    out: &Path,
    json: bool,
) -> Result<ExitCode, Failure> {
    if clips.count() != 2 {
        return Err(Failure(format!(
            "distance compares exactly two clips: give --amc A --amc B or --bvh A B ({} given)",
            clips.count()
        )));
    }
    // The analysis validates the options and resamples; its clouds are rebuilt here.
    let (_, an) = load_analysis(clips, g, &mut Clock(std::time::Instant::now()))?;
    let p = &an.params;
    if an.clips.len() != 2 {
        return Err(Failure(an.notes.join("; ")));
    }
    let clouds: Vec<graph::distance::Cloud> = an
        .clips
        .iter()
        .map(|c| graph::distance::Cloud::new(&c.poses, &an.weights))
        .collect();
    let (a, b) = (&clouds[0], &clouds[1]);
    let d = if p.naive {
        graph::distance::naive_block(a, b, p.window, &an.weights)
    } else {
        let mut d = vec![0f32; a.frames * b.frames];
        graph::distance::distance_block(
            a,
            b,
            p.window,
            an.weights.iter().sum(),
            0..a.frames,
            &mut d,
        );
        d
    };
    write_npy(out, &d, &[a.frames as u64, b.frames as u64])?;
    let finite: Vec<f32> = d.iter().copied().filter(|v| v.is_finite()).collect();
    let min = finite.iter().copied().fold(f32::INFINITY, f32::min);
    if json {
        println!(
            "{}",
            serde_json::to_string_pretty(&DistanceWritten {
                out: out.display().to_string(),
                rows: a.frames,
                cols: b.frames,
                fps: p.fps,
                window: p.window,
                min_rms_m: min,
            })?
        );
    } else {
        eprintln!(
            "wrote {}: {} × {} RMS metres (float32) at {} fps, window {}; closest windows {:.2} cm",
            out.display(),
            a.frames,
            b.frames,
            p.fps,
            p.window,
            min * 100.0
        );
    }
    Ok(ExitCode::SUCCESS)
}

/// What `distance --json` wrote: a rows × cols matrix of RMS metres, and its smallest value.
#[derive(serde::Serialize)]
struct DistanceWritten {
    out: String,
    rows: usize,
    cols: usize,
    fps: f64,
    window: usize,
    min_rms_m: f32,
}

/// `graph --json`: the build's parameters (the threshold used), counts, times, notes, and the
/// threshold's choice when `--threshold auto` made it.
#[derive(serde::Serialize)]
struct GraphBuilt<'a> {
    params: &'a GraphParams,
    stats: graph::GraphStats,
    timings_ms: graph::Timings,
    notes: &'a [String],
    threshold_choice: Option<ThresholdChosen<'a>>,
}

#[derive(serde::Serialize)]
struct ThresholdChosen<'a> {
    choice: &'a graph::ThresholdChoice,
    why: String,
}

fn graph_cmd(clips: &ClipArgs, g: &GraphArgs, json: bool) -> Result<ExitCode, Failure> {
    let mut p = g.params();
    let mut clock = Clock(std::time::Instant::now());
    let (_, an) = load_analysis(clips, g, &mut clock)?;
    let (mg, choice) = graph_at(&an, g, &mut clock)?;
    p.threshold_cm = mg.threshold_cm;
    let t = an.timings.with_graph(&mg.timings);
    let st = mg.stats;
    for n in &an.notes {
        eprintln!("note: {n}");
    }
    if json {
        println!(
            "{}",
            serde_json::to_string_pretty(&GraphBuilt {
                params: &p,
                stats: st,
                timings_ms: t,
                notes: &an.notes,
                threshold_choice: choice.as_ref().map(|c| ThresholdChosen {
                    choice: c,
                    why: c.to_string(),
                }),
            })?
        );
    } else {
        eprintln!(
            "{} clips, {} frames at {} fps, window {}, threshold {} cm",
            st.clips, st.frames, p.fps, p.window, p.threshold_cm
        );
        eprintln!(
            "{} local minima, {} candidates under the threshold, {} transitions",
            st.minima, st.candidates, st.transitions
        );
        eprintln!("before pruning: {} nodes, {} edges; largest strongly connected component: {} nodes, {} edges ({} transitions), {} of the {} frames ({:.0} %)", st.nodes_before, st.edges_before, st.nodes_after, st.edges_after, st.transitions_after, st.frames_after, st.frames, 100.0 * st.frames_after as f64 / st.frames.max(1) as f64);
        eprintln!(
            "ms: fk {:.1}, distance {:.1}, minima {:.1}, blend {:.1}, prune {:.1}, total {:.1}",
            t.fk, t.distance, t.minima, t.blend, t.prune, t.total
        );
    }
    Ok(ExitCode::SUCCESS)
}

/// The machine a benchmark runs on, as its report names it.
#[derive(serde::Serialize)]
struct Machine {
    cpu: String,
    cores: usize,
}

impl Machine {
    fn here() -> Machine {
        let cpu = std::fs::read_to_string("/proc/cpuinfo")
            .ok()
            .and_then(|c| {
                c.lines()
                    .find(|l| l.starts_with("model name"))
                    .map(|l| l.split(':').nth(1).unwrap_or("").trim().to_string())
            })
            .unwrap_or_else(|| "unknown CPU".into());
        let cores = std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(1);
        Machine { cpu, cores }
    }
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    v[v.len() / 2]
}

/// `graph-bench --json`: the build's median time, fast and brute force, on this machine.
#[derive(serde::Serialize)]
struct BenchMeasured<'a> {
    clips: usize,
    frames: usize,
    fast_ms: f64,
    naive_ms: f64,
    speedup: f64,
    cpu: &'a str,
    cores: usize,
    runs: usize,
}

fn bench_cmd(
    clips: &ClipArgs,
    g: &GraphArgs,
    runs: usize,
    json: bool,
) -> Result<ExitCode, Failure> {
    let (s, ms) = clips.load(g.source_fps)?;
    let clips: Vec<(&Skeleton, &Motion)> = ms.iter().map(|m| (&s, m)).collect();
    let runs = runs.max(1);
    let time = |naive: bool, runs: usize| -> Result<(f64, graph::GraphStats), Failure> {
        let p = GraphParams {
            naive,
            ..g.params()
        };
        let mut times = Vec::new();
        let mut stats = None;
        for _ in 0..runs {
            let mut clock = Clock(std::time::Instant::now());
            let an = graph::analyse(&clips, &p, &mut clock)?;
            let mg = an.graph(p.threshold_cm, &mut clock)?;
            times.push(clock.now_ms());
            stats = Some(mg.stats);
        }
        Ok((median(times), stats.unwrap()))
    };
    let (fast, st) = time(false, runs)?;
    let (slow, _) = time(true, runs.min(3))?;
    let Machine { cpu, cores } = Machine::here();
    if json {
        println!(
            "{}",
            serde_json::to_string_pretty(&BenchMeasured {
                clips: st.clips,
                frames: st.frames,
                fast_ms: fast,
                naive_ms: slow,
                speedup: slow / fast,
                cpu: &cpu,
                cores,
                runs,
            })?
        );
    } else {
        println!("| graph build, {} clips, {} frames at {} fps | fast (median of {runs}) | brute force | speed-up |", st.clips, st.frames, g.fps);
        println!("|---|---|---|---|");
        println!(
            "| native, {cpu}, {cores} cores | {fast:.1} ms | {slow:.1} ms | {:.1}× |",
            slow / fast
        );
    }
    Ok(ExitCode::SUCCESS)
}

/// A path file: `{"points": [[x, z], …]}` (metres on the floor).
/// Reads a path file; a file that is not one is named with the line and column where it
/// stops being one.
fn read_path(p: &Path) -> Result<Vec<(f64, f64)>, Failure> {
    walkreach::plan::parse_path_file(&read(p)?).map_err(|e| {
        Failure(format!(
            "{}: not a path file ({{\"points\": [[x, z], …]}}): {e}",
            p.display()
        ))
    })
}

/// A `{"points": …}` file as a checked floor path (its errors name the file).
fn read_floor_path(p: &Path) -> Result<walkreach::plan::FloorPath, Failure> {
    walkreach::plan::FloorPath::new(&read_path(p)?)
        .map_err(|e| Failure(format!("{}: {e}", p.display())))
}

/// An output rate `--fps` for clips captured at `source_fps`: above 0, at most the source rate.
fn check_fps(fps: f64, source_fps: f64) -> Result<(), Failure> {
    if fps.is_finite() && fps > 0.0 && fps <= source_fps {
        Ok(())
    } else {
        Err(Failure(format!(
            "--fps must be above 0 and at most the source rate ({source_fps}), not {fps}"
        )))
    }
}

fn plan_cmd(
    clips: &ClipArgs,
    path: &Path,
    g: &GraphArgs,
    search: &PlanArgs,
    out: Option<&Path>,
    json: bool,
    trace: Option<(&Path, u32)>,
) -> Result<ExitCode, Failure> {
    use walkreach::plan;
    let floor = read_floor_path(path)?;
    let p = g.params();
    let mut clock = Clock(std::time::Instant::now());
    let (s, an, mg) = load_graph(clips, g, &mut clock)?;
    let t_graph = clock.now_ms();
    let pg = search.graph(&an, &mg);
    let params = plan::PlanParams {
        trace_walks: match trace {
            Some((_, 0)) => return Err(Failure("--trace-walks must be at least 1".into())),
            Some((_, n)) => n,
            None => 0,
        },
        ..search.params(p.fps, walkreach::plan::DEFAULT_HORIZON_S)
    };
    // The search's tables, once per graph and horizon (the page keeps them with the graph).
    let reach = plan::Reach::new(&pg, params.horizon_frames());
    let t_tables = clock.now_ms() - t_graph;
    let result = plan::plan_with(&pg, &reach, &floor, &params, None, &mut clock)?;
    if let (Some((file, _)), Some(t)) = (trace, &result.trace) {
        let text = serde_json::to_string(t)?;
        std::fs::write(file, text).map_err(|e| {
            Failure(format!(
                "{}: could not write the trace: {e}",
                file.display()
            ))
        })?;
        let walks: usize = t.horizons.iter().map(|h| h.log.walks.len()).sum();
        let short = t.horizons.iter().filter(|h| !h.complete()).count();
        eprintln!(
            "trace: {} horizons, {walks} walks recorded{} ({})",
            t.horizons.len(),
            match short {
                0 => String::new(),
                n => format!(", {n} horizon(s) cut short at {} walks", t.cap),
            },
            file.display()
        );
    }
    let held = feet::cleanup(&s, &an, search.raw_feet);
    let feet = feet::walk(&s, &an, &mg, &pg, &result, held.as_ref());
    let motion = &feet.motion;
    if let Some(out) = out {
        let m = fk::to_motion(
            &s,
            motion,
            &out.file_stem()
                .map(|x| x.to_string_lossy().into_owned())
                .unwrap_or_default(),
        );
        clips.write_motion(&s, &m, out)?;
    }
    for n in &result.notes {
        eprintln!("note: {n}");
    }
    if json {
        println!(
            "{}",
            serde_json::to_string_pretty(
                &plan::report::WalkReport::new(&an, &mg, &pg, &result, floor.length())
                    .with_motion(&feet)
                    .with_timings(Some(t_graph), Some(t_tables))
            )?
        );
    } else {
        eprintln!(
            "walk of {} edges, {} frames ({:.1} s at {} fps), {:.2} m of a {:.2} m path",
            result.edges.len(),
            result.frames,
            result.frames as f64 / p.fps,
            p.fps,
            result.arc_length,
            floor.length()
        );
        eprintln!(
            "deviation: mean {:.1} cm, max {:.1} cm (the last {} m: {:.1}, {:.1}); f(w) = {:.2}",
            result.mean_deviation_cm,
            result.max_deviation_cm,
            plan::END_M,
            result.end_mean_deviation_cm,
            result.end_max_deviation_cm,
            result.f
        );
        eprintln!(
            "search: {} expanded, {} cut, {} commits, {:.1} ms on {} thread(s) (graph {:.1} ms, \
             tables {:.1} ms)",
            result.stats.expanded,
            result.stats.cut,
            result.stats.committed_steps,
            result.stats.ms,
            result.stats.threads,
            t_graph,
            t_tables
        );
        eprintln!("guarantee: {}", result.stats.guarantee);
        if let Some(line) = feet::line(&feet) {
            eprintln!("{line}");
        }
        eprintln!("{}", feet::end_line(&feet, p.fps));
        if let Some(out) = out {
            eprintln!(
                "wrote {} ({} frames at {} fps)",
                out.display(),
                motion.frames,
                p.fps
            );
        }
    }
    Ok(ExitCode::SUCCESS)
}
