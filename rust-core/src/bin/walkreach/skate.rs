//! `walkreach skate`: how much each clip's feet skate (walkreach::quality), at the working rate.

use super::{check_fps, ClipArgs, Failure};
use std::process::ExitCode;
use walkreach::{fk, quality};

/// Options of `skate`.
#[derive(clap::Args)]
pub struct SkateArgs {
    #[command(flatten)]
    clips: ClipArgs,
    /// Capture rate of the AMC files.
    #[arg(long, default_value_t = 120.0)]
    source_fps: f64,
    /// Rate the feet are measured at (as `fk --fps`).
    #[arg(long, default_value_t = 30.0)]
    fps: f64,
    #[arg(long)]
    json: bool,
}

pub fn run(a: &SkateArgs) -> Result<ExitCode, Failure> {
    let (s, ms) = a.clips.load(a.source_fps)?;
    for m in &ms {
        check_fps(a.fps, m.fps)?;
    }
    let in_file = |e: quality::QualityError| Failure(format!("{}: {e}", s.file));
    let feet = quality::FootJoints::of(&s).map_err(in_file)?;
    let points = quality::FootPoints::of(&s).map_err(in_file)?;
    let mut rows = Vec::new();
    for m in &ms {
        let poses = fk::forward(&s, &fk::resample(&fk::local_poses(&s, m), a.fps));
        let sk = quality::skate(&poses, &feet);
        let plants = quality::plants(&poses, &points, &quality::PlantParams::default());
        if !a.json {
            eprintln!(
                "{}: weighted contact speed {:.2} cm/s, a planted foot slides in {:.1} % of {} frames; \
                 plants: {} left, {} right",
                m.name,
                sk.contact_speed_cm_s,
                100.0 * sk.sliding_share,
                sk.frames,
                plants.left.len(),
                plants.right.len()
            );
        }
        rows.push(ClipSkate {
            clip: m.name.clone(),
            skate: sk,
            plants,
        });
    }
    if a.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&SkateReport {
                fps: a.fps,
                clips: rows,
            })?
        );
    }
    Ok(ExitCode::SUCCESS)
}

/// `skate --json`: each clip's skate and plants at the working rate.
#[derive(serde::Serialize)]
struct SkateReport {
    fps: f64,
    clips: Vec<ClipSkate>,
}

#[derive(serde::Serialize)]
struct ClipSkate {
    clip: String,
    skate: walkreach::quality::Skate,
    plants: walkreach::quality::Plants,
}
