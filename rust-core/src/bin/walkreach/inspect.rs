//! `walkreach inspect`: what each file is (ASF skeleton, AMC clip, BVH file), one line each on
//! stderr and, with `--json`, one typed report per file on stdout.

use crate::clips::{file_name, load_asf, read};
use crate::Failure;
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use walkreach::{parse_amc, Skeleton};

/// What a file is.
#[derive(Serialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
enum FileInfo {
    Asf {
        file: String,
        name: String,
        bones: usize,
        joints: usize,
        dofs: usize,
    },
    Amc {
        file: String,
        /// The ASF it was read with.
        skeleton: String,
        /// Bones with dofs, and the root.
        bones: usize,
        frames: usize,
        fps: f64,
        duration: f64,
    },
    Bvh {
        file: String,
        joints: usize,
        end_sites: usize,
        channels: usize,
        frames: usize,
        fps: f64,
        duration: f64,
        units: &'static str,
        units_reason: String,
    },
}

impl FileInfo {
    /// The line people read.
    fn line(&self) -> String {
        match self {
            FileInfo::Asf { file, name, bones, joints, .. } => {
                format!("{file}: ASF skeleton '{name}', {bones} bones, {joints} joints")
            }
            FileInfo::Amc { file, skeleton, bones, frames, fps, duration } => format!(
                "{file}: AMC on {skeleton}, {frames} frames, {duration:.3} s at {fps} fps, {bones} bones animated"
            ),
            FileInfo::Bvh { file, joints, end_sites, frames, fps, duration, units_reason, .. } => format!(
                "{file}: BVH, {joints} joints ({end_sites} end sites), {frames} frames, {duration:.3} s at {fps} fps; lengths in {units_reason}"
            ),
        }
    }
}

/// One file's entry in `--json`: its report, or why it could not be read.
#[derive(Serialize)]
#[serde(untagged)]
enum Entry {
    Read {
        ok: bool,
        info: FileInfo,
    },
    Failed {
        ok: bool,
        file: String,
        error: String,
    },
}

#[derive(Serialize)]
struct Report {
    files: Vec<Entry>,
}

pub fn inspect(
    files: &[PathBuf],
    asf: Option<&Path>,
    fps: f64,
    json: bool,
) -> Result<ExitCode, Failure> {
    if files.is_empty() {
        return Err(Failure("inspect needs at least one file".into()));
    }
    let explicit = asf.map(load_asf).transpose()?;
    let has = |p: &PathBuf, ext: &str| p.extension().is_some_and(|e| e.eq_ignore_ascii_case(ext));
    let is_asf = |p: &PathBuf| has(p, "asf");
    let is_bvh = |p: &PathBuf| has(p, "bvh");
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
        let report: Result<FileInfo, Failure> = if is_bvh(p) {
            inspect_bvh(p)
        } else if is_asf(p) {
            let (_, s) = listed.iter().find(|(q, _)| *q == p).expect("listed");
            match s {
                Ok(s) => Ok(FileInfo::Asf {
                    file: name.clone(),
                    name: s.name.clone(),
                    bones: s.bones.len(),
                    joints: s.joint_count(),
                    dofs: s.channel_count(),
                }),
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
                None => Err(Failure(format!(
                    "{name}: an AMC needs its skeleton: give --asf S.asf or list the .asf"
                ))),
                Some(s) => read(p).and_then(|text| {
                    let m = parse_amc(&name, &text, s, fps)?;
                    Ok(FileInfo::Amc {
                        file: name.clone(),
                        skeleton: s.file.clone(),
                        bones: s.bones.iter().filter(|b| !b.dofs.is_empty()).count() + 1,
                        frames: m.frames,
                        fps: m.fps,
                        duration: m.duration(),
                    })
                }),
            }
        };
        match report {
            Ok(info) => {
                if !json {
                    eprintln!("{}", info.line());
                }
                reports.push(Entry::Read { ok: true, info });
            }
            Err(Failure(m)) => {
                failed += 1;
                eprintln!("error: {m}");
                reports.push(Entry::Failed {
                    ok: false,
                    file: name,
                    error: m,
                });
            }
        }
    }
    if json {
        println!(
            "{}",
            serde_json::to_string_pretty(&Report { files: reports })?
        );
    }
    Ok(if failed > 0 {
        ExitCode::FAILURE
    } else {
        ExitCode::SUCCESS
    })
}

/// `inspect`'s report of a BVH file: its hierarchy, frames and rate, and the units guessed.
fn inspect_bvh(p: &Path) -> Result<FileInfo, Failure> {
    let name = file_name(p);
    let b = walkreach::parse_bvh(&name, &read(p)?)?;
    let (units, why) = walkreach::Units::guess(&b);
    Ok(FileInfo::Bvh {
        file: name,
        joints: b.joints.len(),
        end_sites: b.end_site_count(),
        channels: b.channel_count(),
        frames: b.frames,
        fps: b.fps(),
        duration: b.frames as f64 * b.frame_time,
        units: units.short_name(),
        units_reason: why,
    })
}
