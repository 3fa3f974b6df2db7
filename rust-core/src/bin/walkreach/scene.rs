//! `walkreach scene SCENE.json`: plans a scene's tasks in order into one motion
//! (docs/scene-format.md) and writes it as AMC, or BVH on BVH clips.
//!
//! A version-2 scene says what it was planned on, and the command holds to it: clip files
//! given whose names the scene lists must be the files it lists (their SHA-256); without clip
//! files, the clips the scene carries are planned on; the graph is built on the clips the
//! scene's graph was built on, with its settings, where the command line does not set them.

use crate::clips::{file_name, parse_units, read, ClipArgs};
use crate::{graph_at, Clock, Failure, GraphArgs, PlanArgs, Threshold};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use walkreach::bvh::{read_library, write_bvh, write_skeleton_bvh, Units};
use walkreach::graph::{self, Observer};
use walkreach::scene::plan::{plan_scene, SceneParams};
use walkreach::scene::{sha256_hex, ClipKind, Scene, SceneClip};
use walkreach::{fk, parse_amc, parse_asf, parse_bvh, reach, write_amc, Motion, Skeleton};

/// The command's arguments.
#[derive(clap::Args)]
pub struct SceneArgs {
    /// The scene file (`.walkreach.json`, docs/scene-format.md).
    pub scene: PathBuf,
    /// ASF skeleton of the --amc clips. Without --asf/--amc or --bvh, the clips the scene
    /// carries (its embedded clips) are planned on.
    #[arg(long, requires = "amc", conflicts_with = "bvh")]
    pub asf: Option<PathBuf>,
    /// AMC clips on the --asf skeleton.
    #[arg(long, num_args = 1.., requires = "asf")]
    pub amc: Vec<PathBuf>,
    /// BVH files, instead of --asf/--amc: each a skeleton and a clip, all of one skeleton.
    /// Their frame rate is their own `Frame Time` (--source-fps is for AMC).
    #[arg(long, num_args = 1..)]
    pub bvh: Vec<PathBuf>,
    /// Length unit of the BVH files: cm, m, in, or cmu (CMU's BVH conversions: 0.056444 m).
    /// Without it, guessed from the standing height (the guess is printed).
    #[arg(long, value_parser = parse_units, requires = "bvh")]
    pub units: Option<Units>,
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

/// Which of the graph options were given on the command line (the others may come from the
/// scene file).
#[derive(Debug, Clone, Copy, Default)]
pub struct Given {
    pub fps: bool,
    pub window: bool,
    pub threshold: bool,
}

/// Where the clips come from: files named on the command line, or the scene's own.
enum Clips {
    Files(ClipArgs),
    /// The first embedded BVH (name, text) and its units, for writing BVH on its hierarchy.
    Embedded {
        bvh: Option<(String, String)>,
        units: Option<Units>,
    },
}

pub fn run(a: &SceneArgs, given: Given) -> Result<ExitCode, Failure> {
    let scene = Scene::read(&a.scene.display().to_string(), &read(&a.scene)?)?;
    let g = graph_args(&a.graph, &scene, given);
    let gp = g.params();
    let mut clock = Clock(std::time::Instant::now());
    let (clips, s, ms) = if a.asf.is_some() || !a.bvh.is_empty() {
        let args = ClipArgs {
            asf: a.asf.clone(),
            amc: a.amc.clone(),
            bvh: a.bvh.clone(),
            units: a.units,
        };
        same_files(&args, &scene)?;
        let (s, ms) = args.load(g.source_fps)?;
        (Clips::Files(args), s, ms)
    } else {
        embedded(&scene, g.source_fps)?
    };
    let ms = graph_clips(&scene, ms)?;
    let pairs: Vec<(&Skeleton, &Motion)> = ms.iter().map(|m| (&s, m)).collect();
    let an = graph::analyse(&pairs, &gp, &mut clock)?;
    let (mg, _) = graph_at(&an, &g, &mut clock)?;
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
        write(&clips, &s, &p.motion, out)?;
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

/// The graph options: the command line's, with the scene's settings (`graph.options`) for
/// those it does not give. What the scene set is said on stderr.
fn graph_args(cli: &GraphArgs, scene: &Scene, given: Given) -> GraphArgs {
    let mut g = cli.clone();
    let Some(o) = scene.graph.as_ref().map(|sg| &sg.options) else {
        return g;
    };
    let mut from_scene = Vec::new();
    if let (Some(f), false) = (o.fps, given.fps) {
        g.fps = f;
        from_scene.push(format!("{f} fps"));
    }
    if let (Some(w), false) = (o.window, given.window) {
        g.window = Some(w);
        from_scene.push(format!("window {w}"));
    }
    if !given.threshold {
        let auto = o.auto_threshold.unwrap_or(false);
        match (o.threshold_cm, auto) {
            (Some(t), false) => g.threshold_cm = Threshold::Cm(t),
            (Some(t), true) => g.threshold_cm = Threshold::AutoFrom(t),
            (None, true) => g.threshold_cm = Threshold::Auto,
            (None, false) => {}
        }
        if let Some(t) = o.threshold_cm {
            from_scene.push(format!("threshold {t} cm"));
        }
        if auto {
            from_scene.push("auto threshold".into());
        }
    }
    if let Some(w) = &o.weights {
        g.weights = Some(w.clone());
        from_scene.push(format!("{} joint weights", w.len()));
    }
    if !from_scene.is_empty() {
        eprintln!("graph settings from the scene: {}", from_scene.join(", "));
    }
    g
}

/// Refuses clip files whose names the scene lists but whose text is not the listed clip's (its
/// SHA-256): the scene was saved with other clips, and would plan to another motion.
fn same_files(args: &ClipArgs, scene: &Scene) -> Result<(), Failure> {
    let Some(listed) = &scene.clips else {
        return Ok(());
    };
    let files = args.asf.iter().chain(&args.amc).chain(&args.bvh);
    for p in files {
        let name = file_name(p);
        let Some(c) = listed.iter().find(|c| c.name == name) else {
            continue;
        };
        let have = sha256_hex(&read(p)?);
        if have != c.sha256 {
            return Err(Failure(format!(
                "{}: its SHA-256 is {}…, but the scene lists {name} with {}…: the scene was \
                 saved with other clips (give the files it was saved with, or save it again on \
                 these)",
                p.display(),
                &have[..12],
                &c.sha256[..12]
            )));
        }
    }
    Ok(())
}

/// The clips the scene carries, read as the files would be: an ASF and its AMC clips (each on
/// its `skeleton`, at its `fps` or `source_fps`), or BVH files (in their `units`). Every clip
/// the scene lists must be carried.
fn embedded(scene: &Scene, source_fps: f64) -> Result<(Clips, Skeleton, Vec<Motion>), Failure> {
    let listed = scene.clips.as_deref().unwrap_or_default();
    if listed.is_empty() {
        return Err(Failure(
            "no clips: give --asf and --amc, or --bvh (the scene carries none)".into(),
        ));
    }
    if let Some(c) = listed.iter().find(|c| c.embedded.is_none()) {
        let flag = match c.kind {
            ClipKind::Asf => "--asf",
            ClipKind::Amc => "--amc",
            ClipKind::Bvh => "--bvh",
        };
        return Err(Failure(format!(
            "the scene references default-library clip {} but does not carry it; give it with \
             {flag} (and the scene's other clips with --asf/--amc or --bvh)",
            c.name
        )));
    }
    let text = |c: &SceneClip| c.embedded.clone().unwrap_or_default();
    let of = |k: ClipKind| listed.iter().filter(move |c| c.kind == k);
    if of(ClipKind::Bvh).next().is_some() {
        if of(ClipKind::Amc).next().is_some() {
            return Err(Failure(
                "the scene carries both AMC and BVH clips; a graph is built on one skeleton: \
                 give the clips to plan on with --asf/--amc or --bvh"
                    .into(),
            ));
        }
        let bvhs: Vec<&SceneClip> = of(ClipKind::Bvh).collect();
        let units = bvhs[0].units.as_deref();
        if bvhs.iter().any(|c| c.units.as_deref() != units) {
            return Err(Failure(
                "the scene's BVH clips are in different units; give them with --bvh and --units"
                    .into(),
            ));
        }
        let units = units.and_then(Units::parse);
        let texts: Vec<(String, String)> = bvhs.iter().map(|c| (c.name.clone(), text(c))).collect();
        let files: Vec<(&str, &str)> = texts
            .iter()
            .map(|(n, t)| (n.as_str(), t.as_str()))
            .collect();
        let lib = read_library(&files, units)?;
        eprintln!("BVH lengths in {}", lib.units_reason);
        for (file, w) in &lib.warnings {
            eprintln!("warning: {file}: {w}");
        }
        let first = texts.into_iter().next();
        return Ok((
            Clips::Embedded { bvh: first, units },
            lib.skeleton,
            lib.motions,
        ));
    }
    // An AMC's skeleton: the one it names, else the list's only ASF.
    let asfs: Vec<&SceneClip> = of(ClipKind::Asf).collect();
    let skeleton_of = |c: &SceneClip| -> Result<&SceneClip, Failure> {
        match &c.skeleton {
            Some(n) => Ok(asfs
                .iter()
                .find(|a| &a.name == n)
                .expect("checked on reading")),
            None if asfs.len() == 1 => Ok(asfs[0]),
            None => Err(Failure(format!(
                "the scene's clip {} names no \"skeleton\", and the scene carries {} ASF files",
                c.name,
                asfs.len()
            ))),
        }
    };
    let amcs: Vec<&SceneClip> = of(ClipKind::Amc).collect();
    let Some(first) = amcs.first() else {
        return Err(Failure("the scene carries no AMC or BVH clips".into()));
    };
    let asf = skeleton_of(first)?;
    for c in &amcs {
        if skeleton_of(c)?.name != asf.name {
            return Err(Failure(format!(
                "the scene's AMC clips are on different skeletons ({} and {}); a graph is built \
                 on one: give the clips to plan on with --asf/--amc",
                asf.name,
                skeleton_of(c)?.name
            )));
        }
    }
    let s = parse_asf(&asf.name, &text(asf))?;
    let ms = amcs
        .iter()
        .map(|c| {
            Ok(parse_amc(
                &c.name,
                &text(c),
                &s,
                c.fps.unwrap_or(source_fps),
            )?)
        })
        .collect::<Result<Vec<_>, Failure>>()?;
    Ok((
        Clips::Embedded {
            bvh: None,
            units: None,
        },
        s,
        ms,
    ))
}

/// The clips the scene's graph was built on (`graph.clips`, by name: a clip's name, or its
/// file's), in that order; all of them where the scene does not say.
fn graph_clips(scene: &Scene, ms: Vec<Motion>) -> Result<Vec<Motion>, Failure> {
    let Some(names) = scene
        .graph
        .as_ref()
        .map(|g| &g.clips)
        .filter(|c| !c.is_empty())
    else {
        return Ok(ms);
    };
    let mut ms: Vec<Option<Motion>> = ms.into_iter().map(Some).collect();
    names
        .iter()
        .map(|n| {
            ms.iter_mut()
                .find(|m| m.as_ref().is_some_and(|m| &m.name == n || &m.file == n))
                .and_then(Option::take)
                .ok_or_else(|| {
                    Failure(format!(
                        "the scene's graph was built on clip {n}, which is not among the clips \
                         given: the scene was saved with other clips"
                    ))
                })
        })
        .collect()
}

fn write(clips: &Clips, s: &Skeleton, m: &fk::LocalPoses, out: &Path) -> Result<(), Failure> {
    let name = out
        .file_stem()
        .map(|x| x.to_string_lossy().into_owned())
        .unwrap_or_default();
    let motion = fk::to_motion(s, m, &name);
    match clips {
        Clips::Files(c) => c.write_motion(s, &motion, out),
        Clips::Embedded { bvh, units } => {
            let is_bvh = out
                .extension()
                .is_some_and(|e| e.eq_ignore_ascii_case("bvh"));
            let text = match (is_bvh, bvh) {
                (false, _) => write_amc(s, &motion),
                (true, Some((file, text))) => {
                    let layout = parse_bvh(file, text)?;
                    let units = units.unwrap_or_else(|| Units::guess(&layout).0);
                    write_bvh(&layout, units, &motion)
                }
                (true, None) => write_skeleton_bvh(s, Units::Metres, &motion),
            };
            std::fs::write(out, text)
                .map_err(|e| Failure(format!("{}: cannot write: {e}", out.display())))
        }
    }
}
