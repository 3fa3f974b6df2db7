//! Where a command's clips come from: an ASF skeleton and its AMC clips, or BVH files (each
//! holding its skeleton and one clip; all of one skeleton).

use super::Failure;
use std::path::{Path, PathBuf};
use walkreach::bvh::{read_library, write_bvh, write_skeleton_bvh, Units};
use walkreach::{parse_amc, parse_asf, parse_bvh, write_amc, Motion, Skeleton};

/// A skeleton and the clips to build a motion graph from.
#[derive(clap::Args, Debug)]
pub struct ClipArgs {
    /// ASF skeleton of the --amc clips.
    #[arg(long, requires = "amc", conflicts_with = "bvh")]
    pub asf: Option<PathBuf>,
    /// AMC clips on the --asf skeleton.
    #[arg(long, num_args = 1.., requires = "asf")]
    pub amc: Vec<PathBuf>,
    /// BVH files, instead of --asf/--amc: each a skeleton and a clip, all of one skeleton.
    /// Their frame rate is their own `Frame Time` (--source-fps is for AMC).
    #[arg(long, num_args = 1.., required_unless_present = "asf")]
    pub bvh: Vec<PathBuf>,
    /// Length unit of the BVH files: cm, m, in, or cmu (CMU's BVH conversions: 0.056444 m).
    /// Without it, guessed from the standing height (the guess is printed).
    #[arg(long, value_parser = parse_units, requires = "bvh")]
    pub units: Option<Units>,
}

pub fn parse_units(s: &str) -> Result<Units, String> {
    Units::parse(s).ok_or_else(|| format!("'{s}' is not a unit: cm, m, in or cmu"))
}

impl ClipArgs {
    /// The skeleton and clips (AMC clips captured at `source_fps`). For BVH, the units and
    /// whatever the conversion approximated are said on stderr.
    pub fn load(&self, source_fps: f64) -> Result<(Skeleton, Vec<Motion>), Failure> {
        match &self.asf {
            Some(asf) => load_clips(asf, &self.amc, source_fps),
            None => {
                let texts = self
                    .bvh
                    .iter()
                    .map(|p| Ok((file_name(p), read(p)?)))
                    .collect::<Result<Vec<_>, Failure>>()?;
                let files: Vec<(&str, &str)> = texts
                    .iter()
                    .map(|(n, t)| (n.as_str(), t.as_str()))
                    .collect();
                let lib = read_library(&files, self.units)?;
                eprintln!("BVH lengths in {}", lib.units_reason);
                for (file, w) in &lib.warnings {
                    eprintln!("warning: {file}: {w}");
                }
                Ok((lib.skeleton, lib.motions))
            }
        }
    }

    /// Writes `m` (a motion on the loaded skeleton `s`) to `out`: BVH for a `.bvh` name, on the
    /// hierarchy of the first --bvh file in its units, or from an ASF a joint per bone in metres
    /// ([`SkeletonLayout`](walkreach::bvh::SkeletonLayout)); else AMC.
    pub fn write_motion(&self, s: &Skeleton, m: &Motion, out: &Path) -> Result<(), Failure> {
        let is_bvh = out
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("bvh"));
        let text = if !is_bvh {
            write_amc(s, m)
        } else {
            match self.bvh.first() {
                Some(first) => {
                    let layout = parse_bvh(&file_name(first), &read(first)?)?;
                    let units = self.units.unwrap_or_else(|| Units::guess(&layout).0);
                    write_bvh(&layout, units, m)
                }
                None => write_skeleton_bvh(s, Units::Metres, m),
            }
        };
        std::fs::write(out, text)
            .map_err(|e| Failure(format!("{}: cannot write: {e}", out.display())))
    }

    /// The number of clips given.
    pub fn count(&self) -> usize {
        self.amc.len().max(self.bvh.len())
    }
}

/// An ASF and its AMC clips captured at `fps`.
pub fn load_clips(
    asf: &Path,
    amcs: &[PathBuf],
    fps: f64,
) -> Result<(Skeleton, Vec<Motion>), Failure> {
    let s = load_asf(asf)?;
    let ms = amcs
        .iter()
        .map(|p| Ok(parse_amc(&file_name(p), &read(p)?, &s, fps)?))
        .collect::<Result<Vec<_>, Failure>>()?;
    Ok((s, ms))
}

/// The file's name, as errors name it.
pub fn file_name(p: &Path) -> String {
    p.file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| p.display().to_string())
}

/// A text file's contents, read no further than [`walkreach::limits::MAX_FILE_BYTES`] (a device
/// such as /dev/zero, or a file too large for walkreach, is refused once past it).
pub fn read(p: &Path) -> Result<String, Failure> {
    use std::io::Read;
    let cannot = |e: std::io::Error| Failure(format!("{}: cannot read: {e}", p.display()));
    let limit = walkreach::limits::MAX_FILE_BYTES;
    let mut bytes = Vec::new();
    std::fs::File::open(p)
        .and_then(|f| f.take(limit as u64 + 1).read_to_end(&mut bytes))
        .map_err(cannot)?;
    if bytes.len() > limit {
        return Err(Failure(format!(
            "{}: larger than {}, the most walkreach reads from one file",
            p.display(),
            walkreach::limits::bytes(limit)
        )));
    }
    String::from_utf8(bytes).map_err(|e| Failure(format!("{}: not a text file ({e})", p.display())))
}

pub fn load_asf(p: &Path) -> Result<Skeleton, Failure> {
    Ok(parse_asf(&file_name(p), &read(p)?)?)
}
