//! `walkreach scene SCENE.json`: plans a scene's tasks in order into one motion
//! (docs/scene-format.md) and writes it as AMC, or BVH on BVH clips.

use crate::clips::{read, ClipArgs};
use crate::{load_graph, Clock, Failure, GraphArgs, PlanArgs};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use walkreach::graph::Observer;
use walkreach::scene::plan::{plan_scene, SceneParams};
use walkreach::scene::Scene;
use walkreach::{fk, reach};

/// The command's arguments.
#[derive(clap::Args)]
pub struct SceneArgs {
    /// The scene file (`.walkreach.json`, docs/scene-format.md).
    pub scene: PathBuf,
    #[command(flatten)]
    pub clips: ClipArgs,
    #[command(flatten)]
    pub graph: GraphArgs,
    #[command(flatten)]
    pub search: PlanArgs,
    /// Writes the whole motion as AMC, or BVH for a .bvh name on --bvh clips.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Prints each task's plan as JSON.
    #[arg(long)]
    pub json: bool,
}

pub fn run(a: &SceneArgs) -> Result<ExitCode, Failure> {
    let scene = Scene::read(&a.scene.display().to_string(), &read(&a.scene)?)?;
    let gp = a.graph.params();
    let mut clock = Clock(std::time::Instant::now());
    let (s, an, mg) = load_graph(&a.clips, &a.graph, &mut clock)?;
    let t_graph = clock.now_ms();
    let pg = a.search.graph(&an, &mg);
    let params = SceneParams {
        walk: a.search.params(gp.fps, walkreach::plan::DEFAULT_HORIZON_S),
        reach: reach::ReachParams {
            plan: a.search.params(gp.fps, reach::REACH_HORIZON_S),
            ..SceneParams::at(gp.fps).reach
        },
    };
    let p = plan_scene(&s, &an, &mg, &pg, &scene, &params, &mut clock)?;
    if let Some(out) = &a.out {
        write(&a.clips, &s, &p.motion, out)?;
    }
    if a.json {
        println!("{}", serde_json::to_string_pretty(&p.summary())?);
    } else {
        for (i, t) in p.tasks.iter().enumerate() {
            let dev = t
                .mean_deviation_cm
                .map(|d| format!(", mean deviation {d:.1} cm"))
                .unwrap_or_default();
            let reach = t
                .reach
                .map(|r| match r.hand {
                    Some(h) => format!(", {:?} with the {h:?} hand", r.result),
                    None => format!(", {:?}", r.result),
                })
                .unwrap_or_default();
            eprintln!(
                "task {} ({}): frames {}–{} ({:.2} s){dev}{reach}",
                i + 1,
                t.kind,
                t.from,
                t.to,
                (t.to - t.from) as f64 / gp.fps
            );
        }
        eprintln!(
            "{} frames at {} fps; graph {:.0} ms, scene {:.0} ms",
            p.motion.frames,
            gp.fps,
            t_graph,
            clock.now_ms() - t_graph
        );
        if let Some(out) = &a.out {
            eprintln!("wrote {}", out.display());
        }
    }
    Ok(ExitCode::SUCCESS)
}

fn write(
    clips: &ClipArgs,
    s: &walkreach::Skeleton,
    m: &fk::LocalPoses,
    out: &Path,
) -> Result<(), Failure> {
    let name = out
        .file_stem()
        .map(|x| x.to_string_lossy().into_owned())
        .unwrap_or_default();
    clips.write_motion(s, &fk::to_motion(s, m, &name), out)
}
