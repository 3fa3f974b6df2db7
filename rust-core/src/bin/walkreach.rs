//! `walkreach`: the shell's view of the core. People read stderr; machines read `--json` on stdout.

use clap::{Parser, Subcommand};
use serde_json::{json, Value};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use walkreach::{fk, library, parse_amc, parse_asf, synth, write_amc, write_asf, Skeleton};

#[derive(Parser)]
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
        #[arg(long)]
        asf: PathBuf,
        #[arg(long)]
        amc: PathBuf,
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
    /// Writes the default clip library (skeleton, AMC clips, manifest.json, README.md). Deterministic.
    Synth {
        #[arg(long)]
        out: PathBuf,
        #[arg(long)]
        json: bool,
    },
}

/// A failure worth one line on stderr.
struct Failure(String);

impl<E: std::fmt::Display> From<E> for Failure {
    fn from(e: E) -> Self {
        Failure(e.to_string())
    }
}

fn file_name(p: &Path) -> String {
    p.file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| p.display().to_string())
}

fn read(p: &Path) -> Result<String, Failure> {
    let bytes =
        std::fs::read(p).map_err(|e| Failure(format!("{}: cannot read: {e}", p.display())))?;
    String::from_utf8(bytes).map_err(|e| Failure(format!("{}: not a text file ({e})", p.display())))
}

fn load_asf(p: &Path) -> Result<Skeleton, Failure> {
    Ok(parse_asf(&file_name(p), &read(p)?)?)
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Inspect {
            files,
            asf,
            source_fps,
            json,
        } => inspect(&files, asf.as_deref(), source_fps, json),
        Command::Fk {
            asf,
            amc,
            source_fps,
            fps,
            out,
            joints,
            json,
        } => fk_cmd(&asf, &amc, source_fps, fps, &out, joints, json),
        Command::Synth { out, json } => synth_cmd(&out, json),
    };
    match result {
        Ok(code) => code,
        Err(Failure(msg)) => {
            eprintln!("error: {msg}");
            ExitCode::FAILURE
        }
    }
}

fn inspect(
    files: &[PathBuf],
    asf: Option<&Path>,
    fps: f64,
    json: bool,
) -> Result<ExitCode, Failure> {
    if files.is_empty() {
        return Err(Failure("inspect needs at least one file".into()));
    }
    let explicit = asf.map(load_asf).transpose()?;
    let is_asf = |p: &PathBuf| p.extension().is_some_and(|e| e.eq_ignore_ascii_case("asf"));
    // Skeletons of the listed ASF files, by path, for pairing.
    let listed: Vec<(&PathBuf, Result<Skeleton, Failure>)> = files
        .iter()
        .filter(|p| is_asf(p))
        .map(|p| (p, load_asf(p)))
        .collect();
    let mut reports = Vec::new();
    let mut failed = 0;
    for p in files {
        let name = file_name(p);
        let report: Result<Value, Failure> = if is_asf(p) {
            let (_, s) = listed.iter().find(|(q, _)| *q == p).expect("listed");
            match s {
                Ok(s) => Ok(json!({
                    "file": name, "kind": "asf", "name": s.name, "bones": s.bones.len(),
                    "joints": s.joint_count(), "dofs": s.channel_count(),
                })),
                Err(Failure(m)) => Err(Failure(m.clone())),
            }
        } else {
            let subject = name.split('_').next().unwrap_or("").to_string();
            let ok_listed: Vec<&Skeleton> =
                listed.iter().filter_map(|(_, s)| s.as_ref().ok()).collect();
            let skel = explicit.as_ref().or_else(|| {
                listed
                    .iter()
                    .find(|(q, _)| {
                        q.file_stem()
                            .is_some_and(|s| s.to_string_lossy() == subject)
                    })
                    .and_then(|(_, s)| s.as_ref().ok())
                    .or(if ok_listed.len() == 1 {
                        Some(ok_listed[0])
                    } else {
                        None
                    })
            });
            match skel {
                None => Err(Failure(format!("{name}: an AMC needs its skeleton: give --asf S.asf or list the .asf"))),
                Some(s) => read(p).and_then(|text| {
                    let m = parse_amc(&name, &text, s, fps)?;
                    Ok(json!({
                        "file": name, "kind": "amc", "skeleton": s.file, "bones": s.bones.iter().filter(|b| !b.dofs.is_empty()).count() + 1,
                        "frames": m.frames, "fps": m.fps, "duration": m.duration(),
                    }))
                }),
            }
        };
        match report {
            Ok(v) => {
                if !json {
                    if v["kind"] == "asf" {
                        eprintln!(
                            "{name}: ASF skeleton '{}', {} bones, {} joints",
                            v["name"].as_str().unwrap_or(""),
                            v["bones"],
                            v["joints"]
                        );
                    } else {
                        eprintln!(
                            "{name}: AMC on {}, {} frames, {:.3} s at {} fps, {} bones animated",
                            v["skeleton"].as_str().unwrap_or(""),
                            v["frames"],
                            v["duration"].as_f64().unwrap_or(0.0),
                            v["fps"],
                            v["bones"]
                        );
                    }
                }
                reports.push(json!({"ok": true, "info": v}));
            }
            Err(Failure(m)) => {
                failed += 1;
                eprintln!("error: {m}");
                reports.push(json!({"ok": false, "file": name, "error": m}));
            }
        }
    }
    if json {
        println!(
            "{}",
            serde_json::to_string_pretty(&json!({ "files": reports }))?
        );
    }
    Ok(if failed > 0 {
        ExitCode::FAILURE
    } else {
        ExitCode::SUCCESS
    })
}

fn fk_cmd(
    asf: &Path,
    amc: &Path,
    source_fps: f64,
    fps: Option<f64>,
    out: &Path,
    joints: bool,
    json: bool,
) -> Result<ExitCode, Failure> {
    let s = load_asf(asf)?;
    let m = parse_amc(&file_name(amc), &read(amc)?, &s, source_fps)?;
    let mut lp = fk::local_poses(&s, &m);
    if let Some(f) = fps {
        if !(f.is_finite() && f > 0.0 && f <= source_fps) {
            return Err(Failure(format!(
                "--fps must be above 0 and at most the source rate ({source_fps}), not {f}"
            )));
        }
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
        let mut v = json!({"out": out.display().to_string(), "frames": poses.frames, "joints": poses.joints, "fps": poses.fps});
        if joints {
            v["joint_names"] = json!(names);
        }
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

fn synth_cmd(out: &Path, json: bool) -> Result<ExitCode, Failure> {
    let lib = synth::default_library();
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
